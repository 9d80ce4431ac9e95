"""PLPR (Table 3, Eq. 6) and the Policy Library: the update rule, which W
counts in W_max, the greedy reading of W_Omega, files, domains, determinism."""
import numba
import numpy as np
import pytest

from prlib.domain import OFFICE, Domain, Task, task, task_distribution
from prlib.exploration import QParams, as_strategy, learn, threads
from prlib.library import (PLPRParams, PolicyLibrary, library_of, library_rooms, plpr,
                           plpr_step, plpr_update, room_counts, run_plpr, run_scratch,
                           task_orders)
from prlib.results import run_seeds
from prlib.reuse import evaluate_policies, prq

S = OFFICE.n_states
SMALL = PLPRParams(episodes=60)


def trained_policy(goal, episodes=3000, seed=11):
    """A good policy for ``goal``: epsilon-greedy Q-learning, one long run."""
    t = Task(goal)
    r = learn(np.array([t.state]), run_seeds(seed, 1), as_strategy("egreedy"),
              QParams(episodes=episodes))
    return r.policies()[0]


@pytest.fixture(scope="module")
def good():
    """Well-learned policies for three goals, in three different rooms."""
    return {g: trained_policy(g) for g in [(18, 1), (3, 18), (20, 18)]}


# ------------------------------------------------------------ Eq. 6 by hand
def test_delta0_never_adds_when_W_max_positive():
    W_omega = np.array([0.0, 0.01, 0.3, 1.0])
    for W_max in (1e-9, 0.05, 0.5, 2.0):
        assert not plpr_update(W_max, W_omega, 0.0).any()
    # even W_max = 0 does not beat 0 * W_Omega: the first policy stays alone
    assert not plpr_update(0.0, W_omega, 0.0).any()


def test_delta1_adds_exactly_when_W_max_below_W_omega():
    W_max = np.array([0.0, 0.1, 0.29999, 0.3, 0.31, 0.9])
    assert plpr_update(W_max, 0.3, 1.0).tolist() == [True, True, True, False, False, False]


def test_intermediate_delta_threshold_is_strict():
    # 0.5 * 0.25 = 0.125 exactly in binary floating point
    assert not plpr_update(0.125, 0.25, 0.5)
    assert plpr_update(0.1249, 0.25, 0.5)
    assert not plpr_update(0.1251, 0.25, 0.5)
    assert plpr_update([0.1, 0.2], [0.25, 0.25], [0.5, 0.9]).tolist() == [True, True]


@pytest.mark.parametrize("delta", [-0.01, 1.01, 2.0, float("nan"), float("inf")])
def test_delta_outside_unit_interval_is_refused(delta):
    with pytest.raises(ValueError, match="delta"):
        plpr_update(0.1, 0.2, delta)
    with pytest.raises(ValueError, match="delta"):
        plpr(PolicyLibrary(), "omega", delta, params=SMALL)
    with pytest.raises(ValueError, match="delta"):
        run_plpr(["omega"], deltas=(0.5, delta), executions=1, params=SMALL, progress=False)
    with pytest.raises(ValueError, match="delta"):
        plpr_step([PolicyLibrary()], [(18, 1)], [delta], [1], SMALL)


def test_params_are_validated():
    with pytest.raises(ValueError, match="w_omega"):
        PLPRParams(w_omega="best")
    with pytest.raises(ValueError, match="eval_episodes"):
        PLPRParams(eval_episodes=0)
    with pytest.raises(ValueError, match="nu"):
        PLPRParams(nu=1.5)


# ------------------------------------------------------------ W_max, W_Omega through PRQ
def test_empty_library_learns_from_scratch_and_stores():
    lib = PolicyLibrary()
    out = plpr(lib, "omega", 0.0, seed=3, params=SMALL)
    assert out["added"] and len(lib) == 1 and np.isnan(out["W_max"])
    assert tuple(lib.goals[0]) == task("omega").goal
    assert np.array_equal(lib.policies[0], out["policy"])


def test_W_max_is_over_library_policies_only(good):
    """W_max is the max of the library policies' W in PRQ (recomputed here
    from a separate PRQ call with the same seeds and libraries), never Pi_Omega's
    own W: in the sequences where W_Omega exceeds every library W, delta = 1
    must add, which it could not if W_Omega counted in W_max."""
    north = np.zeros(S, np.int8)  # always North: no use for a goal in a bottom room
    west = np.full(S, 3, np.int8)
    libs_spec = [[north], [north, west], [north, west, good[(18, 1)]], [good[(20, 18)]],
                 [north, good[(20, 18)], west]]
    goal = (20, 18)
    n = len(libs_spec)
    p = PLPRParams(episodes=400)
    seeds = run_seeds(5, n)
    libraries = [PolicyLibrary(OFFICE, np.stack(s), [(1, 1)] * len(s)) for s in libs_spec]
    out = plpr_step(libraries, [goal] * n, [1.0] * n, seeds, p)
    # the same PRQ runs, called directly
    m = max(len(s) for s in libs_spec)
    arr = np.zeros((n, m, S), np.int8)
    for i, s in enumerate(libs_spec):
        arr[i, :len(s)] = np.stack(s)
    sizes = np.array([len(s) for s in libs_spec])
    r = prq(np.full(n, Task(goal).state), seeds, arr, sizes, p.q, tau0=p.tau0, dtau=p.dtau,
            psi=p.psi, nu=p.nu)
    W = r.extra["W_final"]
    expect_max = np.array([W[i, 1:1 + sizes[i]].max() for i in range(n)])
    assert np.array_equal(out["W_max"], expect_max)
    assert np.array_equal(out["W_omega"], W[:, 0])
    assert np.array_equal(out["W_running"], W[:, 0])
    assert np.isnan(out["W_greedy"]).all()  # default reading: no evaluation
    above = W[:, 0] > expect_max
    # the construction has both cases: libraries of useless policies (new W larger)
    # and one holding the task's own good policy (its W larger)
    assert above[:3].all() and not above[3]
    assert out["added"].tolist() == above.tolist()
    assert [len(lib) for lib in libraries] == [len(s) + a for s, a in zip(libs_spec, above)]
    assert np.array_equal(libraries[0].policies[-1], out["policy"][0])
    assert tuple(libraries[0].goals[-1]) == goal


def test_greedy_reading_evaluates_the_learned_policy(good):
    """w_omega="greedy": W_Omega is the gain of the stored policy followed
    without learning; checked against reuse.evaluate_policies with other
    seeds (normal tolerance, 5 standard errors)."""
    p = PLPRParams(episodes=400, w_omega="greedy", eval_episodes=2000)
    lib = PolicyLibrary(OFFICE, np.stack([good[(3, 18)]]), [(3, 18)])
    goal = (20, 18)
    out = plpr_step([lib], [goal], [0.5], run_seeds(9, 1), p)
    assert out["W_omega"][0] == out["W_greedy"][0]
    assert out["W_running"][0] != out["W_greedy"][0]
    ev = evaluate_policies(out["policy"], Task(goal), runs=2, episodes=2000, seed=77)
    g = out["W_greedy"][0]
    se = np.sqrt(ev["se"][0] ** 2 + ev["gains"][0].std() ** 2 / p.eval_episodes)
    assert abs(g - ev["mean"][0]) < 5 * se
    assert out["added"][0] == (out["W_max"][0] < 0.5 * g)


def test_library_from_another_domain_is_refused_by_plpr_step():
    small = Domain.from_text("-----\n-rrr-\n-----")
    lib = PolicyLibrary(small, np.zeros((1, small.n_states), np.int8), [(1, 1)])
    with pytest.raises(ValueError, match="libraries\\[0\\].*domain"):
        plpr_step([lib], [(18, 1)], [0.5], [1], SMALL)


# ------------------------------------------------------------ the library object
def test_save_load_round_trip_is_bit_identical(tmp_path):
    rng = np.random.default_rng(0)
    pols = rng.integers(0, 4, size=(7, S)).astype(np.int8)
    goals = [t.goal for t in task_distribution(7, seed=1)]
    lib = PolicyLibrary(OFFICE, pols, goals)
    path = lib.save(tmp_path / "lib.npz", {"delta": 0.25})
    back = PolicyLibrary.load(path)
    assert back.policies.dtype == np.int8 and back.goals.dtype == np.int64
    assert back.policies.tobytes() == pols.tobytes()
    assert back.goals.tobytes() == np.asarray(goals, np.int64).tobytes()
    assert len(back) == 7
    empty = PolicyLibrary.load(PolicyLibrary().save(tmp_path / "empty.npz"))
    assert len(empty) == 0 and empty.policies.shape == (0, S)


def test_library_of_another_domain_is_refused(tmp_path):
    small = Domain.from_text("-----\n-rrr-\n-rcr-\n-----")
    lib = PolicyLibrary(small, np.zeros((2, small.n_states), np.int8), [(1, 1), (3, 2)])
    path = lib.save(tmp_path / "small.npz")
    with pytest.raises(ValueError, match=r"5x4 domain.*this domain is 24x21"):
        PolicyLibrary.load(path, OFFICE)
    assert len(PolicyLibrary.load(path, small)) == 2
    # same shape, other walls
    other = Domain.from_text("-----\n-rrr-\n-r-r-\n-----")
    with pytest.raises(ValueError, match="walls differ"):
        PolicyLibrary.load(path, other)
    # policies of another number of states
    with pytest.raises(ValueError, match="policies"):
        PolicyLibrary(OFFICE, np.zeros((1, small.n_states), np.int8), [(1, 1)])
    with pytest.raises(ValueError, match="policies"):
        PolicyLibrary(OFFICE, np.zeros((2, S // 2), np.int8), [(1, 1)])  # 2*252 = 504 states
    with pytest.raises(ValueError, match="policies"):
        PolicyLibrary(OFFICE, np.full((1, S), 4, np.int8), [(1, 1)])


def test_room_counts():
    g = [(1, 1), (2, 2), (8, 2), (5, 13), (20, 18)]  # room 0 twice, room 1, corridor, room 14
    counts = room_counts(PolicyLibrary(OFFICE, np.zeros((5, S), np.int8), g))
    assert OFFICE.room_of((5, 13)) == -1
    expect = np.zeros(OFFICE.n_rooms, int)
    for c in g:
        if OFFICE.room_of(c) >= 0:
            expect[OFFICE.room_of(c)] += 1
    assert counts.tolist() == expect.tolist() and counts.sum() == 4 and counts.max() == 2


# ------------------------------------------------------------ the Sec. 6.3 runner
TASKS = task_distribution(50, seed=2013)[:5]


def small_run(deltas=(0.0, 0.25, 1.0), n_threads=None, params=SMALL):
    return run_plpr(TASKS, deltas=deltas, executions=2, seed=4, params=params,
                    n_threads=n_threads, progress=False)


def test_runner_shapes_and_update_rule():
    r = small_run()
    assert r["gain"].shape == (3, 2, 5) and r["policy"].shape == (3, 2, 5, S)
    assert r["order"].shape == (2, 5)
    assert all(sorted(o) == list(range(5)) for o in r["order"])
    assert (r["lib_size"][0] == 1).all()  # delta = 0: only the first policy
    assert r["added"][:, :, 0].all()  # the first task is always stored
    assert np.array_equal(r["lib_size"], np.cumsum(r["added"], axis=-1))
    later = r["added"][:, :, 1:]
    rule = r["W_max"][:, :, 1:] < r["deltas"][:, None, None] * r["W_omega"][:, :, 1:]
    assert np.array_equal(later, rule)
    lib = library_of(r, 2, 1, TASKS)
    assert len(lib) == r["lib_size"][2, 1, -1]
    keep = np.nonzero(r["added"][2, 1])[0]
    assert [tuple(g) for g in lib.goals] == [TASKS[r["order"][1, t]].goal for t in keep]
    assert library_rooms(r, 2, TASKS).sum(axis=1).tolist() == r["lib_size"][2, :, -1].tolist()


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
@pytest.mark.parametrize("w_omega", ["running", "greedy"])
def test_deterministic_on_one_and_two_threads(w_omega):
    p = PLPRParams(episodes=60, w_omega=w_omega, eval_episodes=50)
    a = small_run(n_threads=1, params=p)
    with threads(2):
        b = small_run(n_threads=2, params=p)
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k


def test_a_deltas_results_do_not_depend_on_the_other_deltas():
    alone = small_run(deltas=(0.25,))
    together = small_run(deltas=(1.0, 0.25, 0.0))
    for k in ("gain", "W_max", "W_omega", "added", "lib_size", "policy"):
        assert np.array_equal(alone[k][0], together[k][1], equal_nan=True), k


def test_scratch_runner_uses_the_same_orders():
    s = run_scratch(TASKS, strategies=("random", "egreedy"), executions=2, seed=4, params=SMALL)
    assert s["gain"].shape == (2, 2, 5)
    assert np.array_equal(s["order"], task_orders(5, 2, 4))
    assert np.array_equal(s["order"], small_run(deltas=(0.5,))["order"])
    assert s["strategies"].tolist() == ["random", "egreedy"]


# ------------------------------------------------------------ the C10-C13 rules
def synthetic(sizes, end_gain, start_gain=0.15, executions=4, n_tasks=20, spread=0.01):
    """A run_plpr-like result: final sizes and start/end gains per delta, as asked."""
    deltas = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    rng = np.random.default_rng(0)
    lib = np.zeros((5, executions, n_tasks), np.int64)
    gain = np.zeros((5, executions, n_tasks))
    for d in range(5):
        lib[d] = np.linspace(1, sizes[d], n_tasks).round()
        gain[d, :, :10] = start_gain
        gain[d, :, 10:] = end_gain[d]
        gain[d] += rng.normal(0, spread, gain[d].shape)
    return {"deltas": deltas, "lib_size": lib, "gain": gain}


def scratch_like(levels, executions=4, n_tasks=20):
    rng = np.random.default_rng(1)
    g = np.array([np.full((executions, n_tasks), v) + rng.normal(0, 0.005, (executions, n_tasks))
                  for v in levels.values()])
    return {"gain": g, "strategies": np.array(list(levels))}


def rooms_like(one, executions=4, n_rooms=15):
    c = np.zeros((executions, n_rooms), int)
    c[:, :one] = 1
    return c


def test_plpr_claim_rules_on_synthetic_results():
    from prlib.claims import check_plpr

    paper = synthetic([1, 14, 25, 40, 48], [0.16, 0.25, 0.25, 0.25, 0.25])
    small = synthetic([1, 9, 15, 30, 40], [0.16, 0.25, 0.25, 0.25, 0.25])
    scratch = scratch_like({"random": 0.11, "1-greedy": 0.12, "egreedy": 0.12, "boltzmann": 0.12})
    rooms = {"default": rooms_like(12), "greedy": rooms_like(6)}
    v = {r["id"]: r["verdict"] for r in check_plpr({"default": paper, "greedy": small}, scratch, rooms)}
    assert v == {"C10": "reproduced", "C11": "reproduced", "C12": "reproduced", "C13": "reproduced"}
    # the default fails C10/C11, the alternative passes: "under another reading"
    v = {r["id"]: r["verdict"] for r in check_plpr({"default": small, "greedy": paper}, scratch,
                                                   {"default": rooms_like(6), "greedy": rooms_like(12)})}
    assert v["C10"] == v["C11"] == "reproduced under another reading"
    # neither passes
    v = {r["id"]: r["verdict"] for r in check_plpr({"default": small, "greedy": small}, scratch,
                                                   {"default": rooms_like(7), "greedy": rooms_like(7)})}
    assert v["C10"] == v["C11"] == "not reproduced"
    # C12: one delta >= 0.25 at 0.19 fails "more than 0.2"; a significant gap among them fails too
    low = synthetic([1, 14, 25, 40, 48], [0.16, 0.25, 0.25, 0.25, 0.19])
    gap = synthetic([1, 14, 25, 40, 48], [0.16, 0.22, 0.25, 0.25, 0.30])
    for bad in (low, gap):
        rec = check_plpr({"default": bad}, scratch, {"default": rooms_like(12)})
        assert rec[2]["id"] == "C12" and rec[2]["verdict"] == "not reproduced"
    # C13: a random baseline at 0.02 fails "all strategies"; without it the claim holds
    scratch2 = scratch_like({"random": 0.02, "1-greedy": 0.12, "egreedy": 0.12, "boltzmann": 0.12})
    rec = check_plpr({"default": paper}, scratch2, {"default": rooms_like(12)})[3]
    assert rec["verdict"] == "reproduced under another reading" and "without random" in rec["evidence"]
    # ... and a from-scratch strategy as good as delta = 0 fails it
    scratch3 = scratch_like({"random": 0.12, "1-greedy": 0.12, "egreedy": 0.16, "boltzmann": 0.12})
    assert check_plpr({"default": paper}, scratch3, {"default": rooms_like(12)})[3]["verdict"] == "not reproduced"


@pytest.mark.parametrize("goal, match", [((0, 0), "wall"), ((99, 99), "off the map"),
                                         ((1.5, 1), "two integers")])
def test_library_goals_are_free_cells(goal, match):
    with pytest.raises(ValueError, match=rf"^goal: .*{match}"):
        PolicyLibrary(OFFICE, np.zeros((1, S), np.int8), [goal])
    with pytest.raises(ValueError, match=rf"^goal: .*{match}"):
        PolicyLibrary(OFFICE).add(np.zeros(S, np.int8), goal)


def test_library_refuses_float_policies_and_foreign_files(tmp_path):
    with pytest.raises(ValueError, match="^policies: actions must be integers"):
        PolicyLibrary(OFFICE, np.full((1, S), 1.7), [(1, 1)])
    from prlib.results import ResultFileError, save_npz

    f = save_npz(tmp_path / "other.npz", {"gains": np.zeros(3)}, {})
    with pytest.raises(ResultFileError, match="not a policy library"):
        PolicyLibrary.load(f)


def test_plpr_step_and_run_scratch_bad_input():
    p = PLPRParams(episodes=5)
    with pytest.raises(ValueError, match="^goal: cell \\(25, 1\\) is off the map"):
        plpr_step([PolicyLibrary(OFFICE)], [(25, 1)], [0.5], run_seeds(1, 1), p)
    with pytest.raises(ValueError, match="^libraries"):
        plpr_step([], [], [], [], p)
    with pytest.raises(ValueError, match="^tasks"):
        run_scratch([], params=p)


def test_learn_refuses_non_integer_library_actions():
    """A float policy used to be cast to int8 before the check (1.7 became 1)."""
    with pytest.raises(ValueError, match="^library: actions must be integers"):
        learn(np.array([task("omega").state]), run_seeds(1, 1), as_strategy("random"),
              QParams(episodes=2), library=np.full((1, S), 1.7), past_index=np.array([0]),
              psi=1.0)
