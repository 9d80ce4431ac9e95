"""Notebook 08 (beyond the paper): the maps, the choice rules of PRQ-Learning, the one PLPR
loop on any domain, the findings' arithmetic, and a held-out check of the committed
structure score."""
from __future__ import annotations

import json

import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

from prlib import kernels, streams
from prlib.paper import config
from prlib.paper.claims import beyond_structure as B
from prlib.paper.config import QParams, ReuseParams
from prlib.domain import OFFICE, ROOM, WALL, load_map, task, task_distribution
from prlib.paper.experiments import beyond_structure as BS
from prlib.paper.experiments import sec63_plpr
from prlib.library import PLPRRun, plpr_sequence
from prlib.maps import make_maps
from prlib.paper.paths import FIGURES
from prlib.reuse import prq, reuse_runs

SMALL = QParams(episodes=60)


def _components(dom) -> int:
    """4-connected components of the free cells (an independent flood fill)."""
    free = {(x, y) for y in range(dom.height) for x in range(dom.width) if not dom.wall[y, x]}
    n = 0
    while free:
        stack = [free.pop()]
        n += 1
        while stack:
            x, y = stack.pop()
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                if (x + dx, y + dy) in free:
                    free.remove((x + dx, y + dy))
                    stack.append((x + dx, y + dy))
    return n


# ------------------------------------------------------------------ maps
@pytest.mark.parametrize("name", sorted(make_maps.MAKERS))
def test_committed_maps_are_what_the_script_writes(name):
    assert (make_maps.HERE / f"{name}.txt").read_text() == make_maps.MAKERS[name]()


def test_office2x2():
    big = load_map("office2x2")
    assert big.n_states == 4 * OFFICE.n_states and big.shape == (42, 48)
    assert big.n_rooms == 4 * OFFICE.n_rooms
    sizes = sorted(np.bincount(big.rooms[big.rooms >= 0]))
    assert sizes == sorted(4 * list(np.bincount(OFFICE.rooms[OFFICE.rooms >= 0])))
    # each quarter is the office except the eight opened wall cells, which are doors
    for qy in (0, 21):
        for qx in (0, 24):
            diff = big.grid[qy:qy + 21, qx:qx + 24] != OFFICE.grid
            assert diff.sum() == 2 and set(big.grid[qy:qy + 21, qx:qx + 24][diff]) == {"d"}
    assert _components(big) == 1 and _components(OFFICE) == 1


def test_open_map_keeps_the_rooms_and_drops_the_walls():
    op = load_map("open")
    assert op.shape == OFFICE.shape
    inner = op.grid[1:-1, 1:-1]
    assert not (inner == WALL).any()
    assert (op.grid[0] == WALL).all() and (op.grid[:, 0] == WALL).all()
    assert np.array_equal(op.grid == ROOM, OFFICE.grid == ROOM)
    assert sorted(map(sorted, (op.room_cells(r) for r in range(op.n_rooms)))) == \
        sorted(map(sorted, (OFFICE.room_cells(r) for r in range(OFFICE.n_rooms))))
    # the same tasks as the office's: Fig. 6's rule sees the same room cells
    assert [t.goal for t in task_distribution(50, 2013, op)] == [t.goal for t in task_distribution(50, 2013)]


# ------------------------------------------------------------------ choice rules
def _pick(W, U, rule, c, k, seed=1, n=1):
    rng = np.array([seed], np.uint64)
    ch = kernels.CHOICE_RULES.index(rule)
    return np.array([kernels.choose_rule(np.asarray(W, float), np.asarray(U, float), ch, c, k, 0.0, rng)
                     for _ in range(n)])


def test_ucb1_by_hand():
    # unplayed policies first, in index order
    assert _pick([0.5, 0.4, 0.3], [3, 0, 0], "ucb1", 1.0, 3)[0] == 1
    # 0.5 + sqrt(2 ln 101 / 100) = 0.80 against 0.4 + sqrt(2 ln 101 / 1) = 3.44
    assert _pick([0.5, 0.4], [100, 1], "ucb1", 1.0, 101)[0] == 1
    # with c = 0 it is the arg max of W
    assert _pick([0.5, 0.4], [100, 1], "ucb1", 0.0, 101)[0] == 0


def test_thompson_and_eps_decay_frequencies():
    n = 20000
    # equal evidence: each of 4 policies w.p. 1/4 (5 sigma)
    counts = np.bincount(_pick([0.2] * 4, [10] * 4, "thompson", 0.5, 40, n=n), minlength=4)
    assert np.all(np.abs(counts / n - 0.25) < 5 * np.sqrt(0.25 * 0.75 / n)), counts
    # overwhelming evidence: the arg max of W
    assert set(_pick([0.2, 0.3, 0.1], [1e12] * 3, "thompson", 0.5, 40, n=200)) == {1}
    # decaying epsilon-greedy: a uniform policy w.p. eps = min(1, c n / (k + 1)) = 5*4/200 = 0.1
    picks = _pick([0.2, 0.3, 0.1, 0.0], [1] * 4, "eps-decay", 5.0, 199, n=n)
    p_other = 0.1 * 3 / 4
    assert abs((picks != 1).mean() - p_other) < 5 * np.sqrt(p_other * (1 - p_other) / n)
    assert set(_pick([0.2, 0.3], [1, 1], "fixed", 1.0, 5, n=50)) == {1}


def test_eq4_rules_are_the_eq4_readings_bit_for_bit():
    dom_pols = np.random.default_rng(0).integers(0, 4, (3, OFFICE.n_states)).astype(np.int8)
    n = 6
    args = (np.full(n, task("omega").state), streams.seeds(0, "rules", n),
            np.broadcast_to(dom_pols, (n,) + dom_pols.shape), np.full(n, 3), SMALL)
    for reading in ("sample", "argmax"):
        ref = prq(*args, readings=config.Readings(eq4=reading))
        got = prq(*args, rule=reading)
        assert np.array_equal(ref.gains, got.gains) and np.array_equal(ref.extra["chosen"], got.extra["chosen"])
    fixed = prq(*args, rule="fixed", rule_c=2)
    assert (fixed.extra["chosen"] == 2).all()
    ucb = prq(*args, rule="ucb1", rule_c=1.0)
    assert np.array_equal(ucb.extra["chosen"][:, :4], np.tile(np.arange(4), (n, 1)))


def test_bad_rules_are_refused():
    pols = np.zeros((1, 1, OFFICE.n_states), np.int8)
    with pytest.raises(ValueError, match="^rule: must be one of"):
        prq([task("omega").state], [1], pols, [1], SMALL, rule="softmax")
    with pytest.raises(ValueError, match="^rule_c: the policy 'fixed' reuses"):
        prq([task("omega").state], [1], pols, [1], SMALL, rule="fixed", rule_c=2)


# ------------------------------------------------------------------ plpr_sequence
def test_plpr_sequence_on_another_map():
    four = load_map("fourrooms")
    goals = [t.goal for t in task_distribution(8, 3, four, 1)]
    r = plpr_sequence(goals, [0.0, 1.0], 3, seed=5, domain=four, q=SMALL)
    assert isinstance(r, PLPRRun) and r.domain.name == "fourrooms"
    assert r.gain.shape == (2, 3, 8) and r.policy.shape == (2, 3, 8, four.n_states)
    assert (r.lib_size[0, :, -1] == 1).all()  # delta = 0 keeps the first policy only
    assert (r.omega_end[:, :, 0] == 1).all()  # the first task is learned from scratch
    for e in range(3):
        assert sorted(r.order[e]) == list(range(8))
        lib = r.library(1, e)
        assert lib.domain is r.domain and len(lib) == r.lib_size[1, e, -1]
    again = plpr_sequence(goals, [1.0], r.order, seed=5, domain=four, q=SMALL)
    assert np.array_equal(again.gain[0], r.gain[1]), "a delta's sequences do not depend on the others"
    with pytest.raises(ValueError, match="^runs: the number of executions, or their orders"):
        plpr_sequence(goals, [0.5], np.zeros((2, 8), int), domain=four, q=SMALL)


def test_sec63_experiment_is_plpr_sequence():
    cfg = config.load("smoke")
    o = sec63_plpr.orders(cfg)
    exp = sec63_plpr.plpr(cfg)
    mine = plpr_sequence(o.goals, cfg.plpr.deltas, o.order,
                         seeds=lambda name, n: streams.seeds(cfg.seed, f"sec63/plpr/{name}", n),
                         q=cfg.q, reuse=ReuseParams(psi=cfg.reuse.psi, nu=cfg.readings.nu_sec63),
                         prq_params=cfg.prq, readings=cfg.readings, exploration=cfg.exploration)
    for k in mine.arrays():
        assert np.array_equal(getattr(mine, k), getattr(exp, k), equal_nan=True), k


# ------------------------------------------------------------------ regret on PLPR's sequence
def _seq(rule=None, rule_c=0.0, deltas=(1.0,)):
    four = load_map("fourrooms")
    goals = [t.goal for t in task_distribution(6, 3, four, 1)]
    seeds = lambda name, n: streams.seeds(7, f"test/{name}", n)  # noqa: E731
    return plpr_sequence(goals, list(deltas), 2, seeds=seeds, domain=four, q=SMALL, rule=rule,
                         rule_c=rule_c), seeds


def test_regret_is_zero_for_a_rule_that_always_reuses_the_only_library_policy():
    # Always reusing policy 1 never chooses Pi_Omega, so W_Omega stays 0 (running reading) and
    # Eq. 6 never stores a second policy: policy 1 is the best in hindsight by construction, and
    # its comparator run must be the rule's own run, bit for bit (same task, seed and library).
    run, seeds = _seq(rule="fixed", rule_c=1)
    assert (run.lib_size == 1).all()
    fixed = BS.held_library_gains(run, 0, seeds, SMALL, ReuseParams(), config.PRQParams(), config.Readings())
    assert fixed.shape == (2, 6, 1)
    assert np.isnan(fixed[:, 0]).all()  # the first task meets an empty library
    assert np.array_equal(fixed[:, 1:, 0], run.gain[0, :, 1:])
    best, regret = BS.regret_of(run.gain[0], fixed)
    assert np.isnan(regret[:, 0]).all() and (regret[:, 1:] == 0).all()


def test_held_library_gains_are_the_held_library_with_a_fixed_choice():
    run, seeds = _seq()  # Eq. 4 at delta = 1: libraries of several policies
    fixed = BS.held_library_gains(run, 0, seeds, SMALL, ReuseParams(), config.PRQParams(), config.Readings())
    dom = run.domain
    for e in range(2):
        learn = seeds(f"delta-1/execution-{e}", 6)
        for t in range(1, 6):
            pos = np.nonzero(run.added[0, e, :t])[0]
            n = len(pos)
            assert np.isfinite(fixed[e, t, :n]).all() and np.isnan(fixed[e, t, n:]).all()
            state = dom.state(tuple(run.goals[run.order[e, t]]))
            lib = run.policy[0, e, pos][None]
            for j in range(n):  # the whole held library, rule fixed at j + 1 (no one-policy shortcut)
                r = prq([state], [learn[t]], lib, [n], SMALL, domain=dom, rule="fixed", rule_c=j + 1)
                assert r.W[0] == fixed[e, t, j]
    assert run.lib_size[0, :, -1].max() > 1, "the case must hold libraries of several policies"


def test_plpr_regret_numbers_by_hand():
    nan = np.nan
    # 2 rules x 3 executions x 3 tasks; libraries of up to 2 policies (none at t = 0)
    gain = np.array([[[.1, .2, .4], [.1, .3, .3], [.1, .2, .2]],
                     [[.1, .5, .1], [.1, .1, .1], [.1, .4, .6]]])
    fixed = np.full((2, 3, 3, 2), nan)
    fixed[:, :, 1, 0] = .3
    fixed[:, :, 2] = [.2, .5]
    best, regret = BS.regret_of(gain, fixed)
    seq = BS.BanditPLPR(np.array(["eq4-sample", "ucb1"]), 0.25, gain, np.ones_like(gain),
                        np.ones((2, 3)), fixed, best, regret)
    m = B.bandit_numbers_plpr(seq)
    # rule 0: regrets (t = 1, 2) per execution (.1, .1), (0, .2), (.1, .3): means .1, .1, .2
    per_exec = np.array([.1, .1, .2])
    se = per_exec.std(ddof=1) / np.sqrt(3)
    assert m["eq4-sample"]["regret"]["mean"] == pytest.approx(per_exec.mean())
    assert m["eq4-sample"]["regret_interval"] == pytest.approx([per_exec.mean() - B.Z * se,
                                                                per_exec.mean() + B.Z * se])
    assert m["eq4-sample"]["best_fixed"]["mean"] == pytest.approx(.4)
    assert m["eq4-sample"]["beats_library"] == 0.0
    # rule 1 beats every library policy on 3 of its 6 tasks met with a library (.5, .4 > .3; .6 > .5)
    assert m["ucb1"]["beats_library"] == pytest.approx(3 / 6)
    assert "regret per episode" in B.regret_table(seq).columns


def test_regret_of_by_hand_and_bad_shapes():
    nan = np.nan
    best, regret = BS.regret_of([[0.2, 0.3]], [[[nan, nan], [0.5, 0.1]]])
    assert np.isnan(best[0, 0]) and np.isnan(regret[0, 0])
    assert best[0, 1] == 0.5 and regret[0, 1] == pytest.approx(0.2)
    with pytest.raises(ValueError, match="^fixed: expected shape"):
        BS.regret_of([[0.2, 0.3]], [[0.5, 0.1]])
    run, seeds = _seq(deltas=(0.0,))
    with pytest.raises(ValueError, match="^d"):
        BS.held_library_gains(run, 1, seeds, SMALL, ReuseParams(), config.PRQParams(), config.Readings())
    with pytest.raises(ValueError, match="^chunk"):
        BS.held_library_gains(run, 0, seeds, SMALL, ReuseParams(), config.PRQParams(), config.Readings(), chunk=0)


# ------------------------------------------------------------------ findings' arithmetic
def test_fits():
    x = np.array([10.0, 100.0, 1000.0])
    a, b = B.power_fit(x, 3 * x ** 0.5)
    assert a == pytest.approx(3) and b == pytest.approx(0.5)
    a, b = B.line_fit([1, 2, 3], [2.5, 4.5, 6.5])
    assert a == pytest.approx(0.5) and b == pytest.approx(2.0)


# ------------------------------------------------------------------ held-out check
def test_held_out_office_score_at_quarter():
    """The office's structure score at delta = 0.25, recomputed from the public API (notebook
    04's orders, plpr_sequence, reuse_runs, scikit-learn) without notebook 08's code, equals
    the committed B7 value (same named streams, so to the last digit)."""
    path = FIGURES / "claims" / "08.json"
    if not path.exists():
        pytest.skip("notebook 08's claims are not committed yet")
    rec = next(r for r in json.loads(path.read_text()) if r["id"] == "B7")
    committed = rec["measured"]["office"]["δ = 0.25"]["ari"]["mean"]
    cfg = config.PAPER
    o = sec63_plpr.orders(cfg)
    run = plpr_sequence(o.goals, [0.25], o.order,
                        seeds=lambda name, n: streams.seeds(cfg.seed, f"sec63/plpr/{name}", n),
                        q=cfg.q, reuse=ReuseParams(psi=cfg.reuse.psi, nu=cfg.readings.nu_sec63),
                        prq_params=cfg.prq, readings=cfg.readings, exploration=cfg.exploration)
    rooms = [OFFICE.room_of(tuple(g)) for g in run.goals]
    states = np.array([OFFICE.state(tuple(g)) for g in run.goals])
    q0 = QParams(alpha=0.0, gamma=cfg.q.gamma, episodes=20, horizon=cfg.q.horizon)
    reuse = ReuseParams(psi=cfg.reuse.psi, nu=cfg.readings.nu_sec63)
    scores = []
    for e in range(run.order.shape[0]):
        lib = run.library(0, e)
        n, nt = len(lib), len(states)
        seeds = streams.seeds(cfg.seed, f"beyond/structure/score-office/delta-0.25/execution-{e}/screen", n * nt)
        W = reuse_runs(lib.policies, np.repeat(np.arange(n), nt), np.tile(states, n), seeds, q0, reuse,
                       cfg.readings).gains.mean(axis=1).reshape(n, nt)
        scores.append(adjusted_rand_score(rooms, W.argmax(axis=0)))
    assert round(float(np.mean(scores)), 4) == committed
