"""prlib.theory (Sec. 5.2): definitions on hand-made numbers, the W* bound, the
reuse-gain estimator against an analytic answer, the readings it honours (wall
rule, gain), bad input and determinism.  (The C14/C15 rules: test_claims_sec52.py.)"""
from math import erf, sqrt

import numpy as np
import pytest

from prlib import kernels, theory
from prlib.paper.config import QParams, Readings, ReuseParams
from prlib.domain import OFFICE, Domain, task_distribution
from prlib.streams import seeds

GAMMA = QParams().gamma
FOLLOW = ReuseParams(psi=1.0, nu=1.0)  # pi-reuse that follows the past policy at every step


def S(name, n):
    return seeds(7, f"test/{name}", n)


# ----------------------------------------------------------------- Definitions 6-8
def test_delta_similarity_is_strict_and_library_wise():
    # Definition 6: W_i > delta W*  (0.3 > 0.5 * 0.5, but not > 0.6 * 0.5)
    assert theory.delta_similar(0.3, 0.5, 0.5)
    assert not theory.delta_similar(0.3, 0.5, 0.6)
    # Definition 7: similar to the library iff similar to one of its policies
    assert theory.delta_similar_to_library([0.01, 0.3, 0.02], 0.5, 0.5)
    assert not theory.delta_similar_to_library([0.01, 0.2, 0.02], 0.5, 0.5)


def _blocks():
    """Four tasks in two 'rooms' {0, 1} and {2, 3}: a policy reused in its own room
    gives 0.4 of W* = 0.5, elsewhere 0.05; its own task 0.45."""
    W = np.full((4, 4), 0.05)
    W[:2, :2] = W[2:, 2:] = 0.2
    np.fill_diagonal(W, 0.45)
    return W, np.full(4, 0.5)


def test_a_library_with_one_room_per_policy_is_a_basis():
    W, Ws = _blocks()
    chk = theory.is_basis_library(W[[0, 2]], Ws, 0.25, own=[0, 2])
    assert chk.condition_i and chk.condition_ii and chk.is_basis
    assert chk.similar_pairs == [] and chk.uncovered == []
    assert chk.n_tasks_outside == 2
    assert chk.coverage[1] == pytest.approx(0.4)


def test_a_library_where_one_policy_is_delta_similar_to_another_is_not_a_basis():
    W, Ws = _blocks()
    chk = theory.is_basis_library(W[[0, 1, 2]], Ws, 0.25, own=[0, 1, 2])
    assert not chk.condition_i and not chk.is_basis
    # policy 0 is similar to policy 1 (W[1, 0] = 0.2 > 0.125) and vice versa
    assert sorted(chk.similar_pairs) == [(0, 1), (1, 0)]
    assert chk.condition_ii  # coverage is fine; only condition (i) fails


def test_a_library_missing_a_room_leaves_its_tasks_uncovered():
    W, Ws = _blocks()
    chk = theory.is_basis_library(W[[0]], Ws, 0.25, own=[0])
    assert chk.condition_i and not chk.condition_ii
    assert chk.uncovered == [2, 3]
    # at delta = 0.05 the other room's 0.05 > 0.025 covers it
    assert theory.is_basis_library(W[[0]], Ws, 0.05, own=[0]).condition_ii


def test_violations_within_z_standard_errors_do_not_count():
    W, Ws = _blocks()
    se = np.full((3, 4), 0.05)
    # 0.2 - 2 * 0.05 = 0.1 <= 0.125: within noise of the threshold, not a violation
    assert theory.is_basis_library(W[[0, 1, 2]], Ws, 0.25, own=[0, 1, 2], se=se, z=2.0).condition_i
    assert not theory.is_basis_library(W[[0, 1, 2]], Ws, 0.25, own=[0, 1, 2], se=se, z=0.0).condition_i


def test_similarity_asymmetry_counts_one_way_pairs():
    W = np.array([[0.5, 0.3, 0.0], [0.1, 0.5, 0.0], [0.0, 0.0, 0.5]])
    s = theory.similarity_asymmetry(W, np.full(3, 0.5), 0.5)  # threshold 0.25
    assert s["similar_pairs"] == 1 and s["one_way"] == 1 and s["one_way_fraction"] == 1.0
    W[1, 0] = 0.3
    assert theory.similarity_asymmetry(W, np.full(3, 0.5), 0.5)["one_way"] == 0


def test_similarity_asymmetry_beyond_noise_needs_both_directions_clear_of_the_threshold():
    # threshold 0.25; se 0.02, z 2: similar beyond noise iff W > 0.29, not similar iff W <= 0.21
    W = np.array([[0.5, 0.35, 0.35, 0.27],
                  [0.10, 0.5, 0.0, 0.0],
                  [0.24, 0.0, 0.5, 0.0],
                  [0.10, 0.0, 0.0, 0.5]])
    s = theory.similarity_asymmetry(W, np.full(4, 0.5), 0.5, se=0.02, z=2.0)
    # raw: pairs (0,1), (0,2), (0,3) all one way (0.35/0.35/0.27 > 0.25 > 0.10/0.24/0.10)
    assert (s["similar_pairs_raw"], s["one_way_raw"], s["one_way_fraction_raw"]) == (3, 3, 1.0)
    # beyond noise: (0,1) one way; (0,2) similar one way but 0.24 is within noise of 0.25;
    # (0,3): 0.27 is within noise, so the pair is not similar beyond noise at all
    assert (s["similar_pairs"], s["one_way"]) == (2, 1) and s["one_way_fraction"] == 0.5
    # z = 0 is the point-estimate reading
    s0 = theory.similarity_asymmetry(W, np.full(4, 0.5), 0.5, se=0.02, z=0.0)
    assert s0["one_way_fraction"] == s0["one_way_fraction_raw"] == 1.0


# ----------------------------------------------------------------- Eq. 5, asymmetry
def test_reuse_distance_and_asymmetry_on_hand_made_matrices():
    W = np.array([[0.5, 0.1], [0.3, 0.6]])
    D = theory.reuse_distance(W, np.array([0.5, 0.6]))
    assert D == pytest.approx(np.array([[0.0, 0.5], [0.2, 0.0]]))
    sym = np.array([[0.0, 0.2], [0.2, 0.0]])
    assert theory.asymmetry(sym)["relative"] == 0.0
    one_way = np.array([[0.0, 0.2], [0.0, 0.0]])
    a = theory.asymmetry(one_way, sd=0.01)
    assert a["relative"] == pytest.approx(1.0)
    assert a["max_abs_diff"] == pytest.approx(0.2)
    assert a["significant_fraction"] == 1.0  # 0.2 > 2 sqrt(2) 0.01
    assert theory.asymmetry(one_way, sd=0.1)["significant_fraction"] == 0.0  # 0.2 < 2 sqrt(2) 0.1
    rng = np.random.default_rng(0)
    x = rng.normal(size=50)
    assert theory.asymmetry(sym, replicate=(x, x + 0.01 * rng.normal(size=50)))["split_half_r"] > 0.99
    assert abs(theory.asymmetry(sym, replicate=(x, rng.normal(size=50)))["split_half_r"]) < 0.5


def test_distance_asymmetry_reads_the_replicate_both_ways():
    # W* = (0.5, 0.5); W_01 = 0.3, W_10 = 0.1: d_01 - d_10 = (0.5 - 0.3) - (0.5 - 0.1) = -0.2
    W = np.array([[0.5, 0.3, 0.1], [0.1, 0.5, 0.1], [0.2, 0.2, 0.5]])
    Ws = np.full(3, 0.5)
    rep = theory.Replicate(np.array([0, 0, 1]), np.array([1, 2, 2]),
                           np.array([[0.3, 0.1], [0.1, 0.2], [0.1, 0.2]]),
                           np.array([[0.31, 0.09], [0.1, 0.21], [0.12, 0.2]]), sd=0.01)
    a = theory.distance_asymmetry(W, Ws, rep)
    # the split-half pairs: first (-0.2, 0.1, 0.1), second (-0.22, 0.11, 0.08): strongly correlated
    assert a["split_half_r"] > 0.95
    assert a["max_abs_diff"] == pytest.approx(0.2)


# ----------------------------------------------------------------- Definition 10, Eq. 7
def test_eta_is_one_for_exact_estimates_and_falls_as_they_drift():
    assert theory.proper_execution(0.2, 0.2, 0.4, 0.4) == pytest.approx(1.0)
    # W^_max = 0.9 W_max: eta = 0.9; W^_Pi = 1.25 W_Pi: eta = 1 / 1.25 = 0.8; the smaller wins
    assert theory.proper_execution(0.18, 0.2, 0.4, 0.4) == pytest.approx(0.9)
    assert theory.proper_execution(0.2, 0.2, 0.5, 0.4) == pytest.approx(0.8)
    assert theory.proper_execution(0.18, 0.2, 0.5, 0.4) == pytest.approx(0.8)
    drift = np.linspace(1.0, 3.0, 9)
    eta = theory.proper_execution(0.2 * drift, 0.2, 0.4, 0.4)
    assert np.all(np.diff(eta) < 0) and eta[-1] == pytest.approx(1 / 3)
    # Eq. 7 holds at the returned eta and fails just above it
    Wh, W = 0.15, 0.2
    e = float(theory.proper_execution(Wh, W, 0.4, 0.4))
    assert Wh >= e * W - 1e-12 and e * Wh <= W
    assert not (Wh >= (e + 1e-3) * W)
    # a zero estimate of a positive value: no confidence; both zero: no limit
    assert theory.proper_execution(0.0, 0.2, 0.4, 0.4) == 0.0
    assert theory.proper_execution(0.0, 0.0, 0.4, 0.4) == 1.0
    assert np.isnan(theory.proper_execution(np.nan, 0.2, 0.4, 0.4))


def test_theorem3_bound_optimality_and_theorem2_level():
    bound, ok = theory.theorem3_bound([0.3, 0.1], [0.8, 0.8], 0.5, [0.5, 0.5])
    assert bound == pytest.approx([0.2, 0.2]) and ok.tolist() == [True, False]
    assert theory.optimality(0.45, 0.5) == pytest.approx(0.9)
    assert theory.theorem2_level(0.9, 0.25) == pytest.approx(0.45)
    assert theory.theorem2_level(0.9, 0.75) == pytest.approx(1.35)  # outside Definition 6's range


def test_eq8_counts_a_run_without_a_measurable_eta_as_a_failure():
    # run 0: eta 0.5, W_Omega 0.3 > 0.5 * 0.5 * 0.5 = 0.125; run 1: eta NaN would pass
    # trivially with eta = 0 (bound 0), but has no confidence
    eta = theory.proper_execution([0.1, 0.1], [0.2, np.nan], [0.4, 0.4], [0.4, 0.4])
    assert eta[0] == pytest.approx(0.5) and np.isnan(eta[1])
    bound, holds = theory.theorem3_runs([0.3, 0.3], eta, 0.5, [0.5, 0.5])
    assert bound[0] == pytest.approx(0.125) and np.isnan(bound[1])
    assert holds.tolist() == [True, False]
    assert theory.theorem3_bound([0.3, 0.3], 1.0, 0.5, [0.5, 0.5])[1].tolist() == [True, True]


def test_eta_exact_estimator_against_the_normal_distribution():
    # one pair noisy (se_pi = 0): eta >= 0.95 iff e in [-0.05 W, (1/0.95 - 1) W]
    W, sd, n = 0.3, 0.03, 20000
    eta = theory.eta_exact_estimator(W, sd, 0.4, 0.0, draws=n, seed=1)
    assert eta.shape == (n,) and np.all(eta <= 1)
    Phi = lambda x: 0.5 * (1 + erf(x / sqrt(2)))  # noqa: E731
    p = Phi((1 / 0.95 - 1) * W / sd) - Phi(-0.05 * W / sd)  # 0.392
    assert abs(np.mean(eta >= 0.95) - p) < 5 * np.sqrt(p * (1 - p) / n)
    assert np.all(theory.eta_exact_estimator([0.3, 0.2], 0.0, 0.4, 0.0, draws=3, seed=0) == 1.0)
    assert np.isnan(theory.eta_exact_estimator(0.3, np.nan, 0.4, 0.0, draws=3, seed=0)).all()


# ----------------------------------------------------------------- bad input
P0 = np.zeros((2, OFFICE.n_states), np.int8)


@pytest.mark.parametrize("call, name", [
    (lambda: theory.delta_similar(0.3, 0.5, 1.5), r"delta.*\[0\.0, 1\.0\]"),
    (lambda: theory.delta_similar(0.3, 0.5, -0.1), "delta"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 2.0, [0, 1]), "delta"),
    (lambda: theory.theorem3_bound(0.3, 1.2, 0.5, 0.5), "eta"),
    (lambda: theory.theorem3_bound(0.3, -0.1, 0.5, 0.5), "eta"),
    (lambda: theory.theorem2_level(1.5, 0.5), "eta"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(4), 0.5, [0, 1]), "W_star"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 0.5, [0]), "own"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 0.5, [0, 5]), "own"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 0.5, [0, 1], se=np.ones(3)), "se"),
    (lambda: theory.proper_execution(-0.1, 0.2, 0.4, 0.4), "W_max_hat"),
    (lambda: theory.proper_execution([0.1, 0.2], [0.1, 0.2, 0.3], 0.4, 0.4), "W_max_hat, W_max"),
    (lambda: theory.reuse_distance(np.ones((2, 3)), np.ones(2)), "W_own"),
    (lambda: theory.asymmetry(np.ones((2, 3))), "D"),
    (lambda: theory.asymmetry(np.ones((2, 2)), sd=0.1, z=-1), "z"),
    (lambda: theory.similarity_asymmetry(np.ones((2, 2)), np.ones(3), 0.5), "W_star"),
    (lambda: theory.similarity_asymmetry(np.ones((2, 2)), np.ones(2), 0.5, se=np.ones(3)), "se"),
    (lambda: theory.similarity_asymmetry(np.ones((2, 2)), np.ones(2), 0.5, z=-1), "z"),
    (lambda: theory.reuse_gains(P0, [0, 1], [(1, 1)], S("a", 1), 2, QParams(episodes=1)), "rows"),
    (lambda: theory.reuse_gains(P0, [0, 2], [(1, 1), (2, 1)], S("a", 2), 2, QParams(episodes=1)), "rows"),
    (lambda: theory.reuse_gains(np.zeros((1, 7), np.int8), [0], [(1, 1)], S("a", 1), 2), "policies"),
    (lambda: theory.reuse_gains(P0[:1], [0], [(0, 0)], S("a", 1), 2), "goal"),
    (lambda: theory.reuse_gains(P0[:1], [0], [(1, 1)], S("a", 1), 1, QParams(episodes=1)), "samples"),
    (lambda: theory.reuse_gains(P0[:1], [0], [(1, 1)], S("a", 1), 3, QParams(episodes=5)),
     r"seeds: expected 3 seeds"),
    (lambda: theory.policy_gain(P0, [(1, 1)], S("a", 1), 10), "goals"),
    (lambda: theory.policy_gain(P0[:1], [(1, 1)], S("a", 2), 10), "seeds"),
    (lambda: theory.policy_gain(P0[:1], [(1, 1)], S("a", 1), 1), r"episodes.*>= 2"),
    (lambda: theory.bfs_bound([(0, 0)]), "goal"),
    (lambda: theory.min_moves([(1, 1)], max_moves=0), r"max_moves.*>= 1"),
    (lambda: theory.min_moves([(1, 1)], bins=0), "bins"),
    (lambda: theory.transition_model(0, 1), r"samples.*>= 1"),
    (lambda: theory.transition_model(10, -1), r"seed.*>= 0"),
    (lambda: theory.value_iteration(np.ones((3, 4, 2)), [0]), "P"),
    (lambda: theory.value_iteration(np.ones((3, 4, 3)) / 3, [5]), "goal_states"),
    (lambda: theory.value_iteration(np.ones((3, 4, 3)) / 3, [0], gamma=1.5), "gamma"),
    (lambda: theory.replicate_pairs(4, 7, 0), r"pairs.*\[2, 6\]"),
    (lambda: theory.eta_exact_estimator(0.3, -0.1, 0.4, 0.0, 3, 0), "se_max"),
    (lambda: theory.eta_exact_estimator(0.3, 0.1, 0.4, 0.0, draws=0, seed=0), "draws"),
])
def test_bad_input_raises_value_error_naming_it(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# ----------------------------------------------------------------- the estimators
#: A two-cell corridor: start in (0, 0), goal (1, 0), policy East.  A move keeps
#: the robot in place unless x + 1 + u lands in [1, 2) and y + v in [0, 1), so
#: the robot retries from the same point with success p(x, y) = f(x) f(y), and
#: one episode gains E[p / (1 - gamma (1 - p))] (horizon 100: p >= 1/4, so the
#: truncation is below 1e-12).  Computed here by integration, not by the engine.
CORRIDOR = Domain.from_text("cc", name="corridor")


def _corridor_gain(gamma=GAMMA, n=2000):
    t = (np.arange(n) + 0.5) / n
    f = np.clip(np.minimum(t + 0.2, 1.2 - t) / 0.4, 0.0, 1.0)  # P(t + U(-.2,.2) in [0, 1))
    p = f[:, None] * f[None, :]
    return float(np.mean(p / (1 - gamma * (1 - p))))


def test_reuse_gain_estimator_is_unbiased_on_an_analytic_case():
    east = np.array([[1, 0]], np.int8)
    exact = _corridor_gain()
    # psi = 1, nu = 1: the past policy acts at every step, so the reuse gain is its gain
    W, se = theory.reuse_gains(east, [0], [(1, 0)], S("k1", 1), 20000, QParams(episodes=1), FOLLOW,
                               domain=CORRIDOR)
    assert abs(W[0] - exact) < 4.5 * se[0], (W[0], exact, se[0])
    # theta with K > 1 (alpha = 0: nothing learned, so every run has the same mean)
    W, se = theory.reuse_gains(east, [0], [(1, 0)], S("k500", 40), 40, QParams(alpha=0.0, episodes=500),
                               FOLLOW, domain=CORRIDOR)
    assert abs(W[0] - exact) < 4.5 * se[0], (W[0], exact, se[0])
    # and the planned optimal policy is East, with that gain
    opt = theory.optimal_gain([(1, 0)], 20000, 200, 5, S("opt", 1), domain=CORRIDOR)
    assert opt.policy[0, 0] == 1
    assert abs(opt.W[0] - exact) < 4.5 * opt.se[0]
    assert opt.upper[0] >= exact


def test_the_gain_reading_h_scales_every_gain_by_gamma():
    """gain = "h": a goal on the h-th action gains gamma**h, gamma times gamma**(h-1)."""
    east = np.array([[1, 0]], np.int8)
    h = Readings(gain="h")
    exact = GAMMA * _corridor_gain()
    W, se = theory.reuse_gains(east, [0], [(1, 0)], S("gain", 1), 20000, QParams(episodes=1), FOLLOW,
                               h, domain=CORRIDOR)
    assert abs(W[0] - exact) < 4.5 * se[0], (W[0], exact, se[0])
    # the same seeds under both readings: every episode's gain differs by the factor gamma
    a = theory.policy_gain(east, [(1, 0)], S("pg", 1), 500, domain=CORRIDOR)[0]
    b = theory.policy_gain(east, [(1, 0)], S("pg", 1), 500, readings=h, domain=CORRIDOR)[0]
    assert b[0] == pytest.approx(GAMMA * a[0], rel=1e-12)
    goals = [(3, 3), (10, 5)]
    assert theory.bfs_bound(goals, readings=h) == pytest.approx(GAMMA * theory.bfs_bound(goals), rel=1e-12)
    assert theory.gain_upper_bound(goals, readings=h) == pytest.approx(
        GAMMA * theory.gain_upper_bound(goals), rel=1e-12)
    P = theory.transition_model(20, 3, CORRIDOR)
    V1, p1 = theory.value_iteration(P, [1])
    Vh, ph = theory.value_iteration(P, [1], readings=h)
    assert np.array_equal(p1, ph) and Vh == pytest.approx(GAMMA * V1, rel=1e-12)


#: Three cells in a row, the middle one a wall: under the ``endpoint`` rule a move East
#: from x in (0.8, 1) can land beyond it, in cell 2; under ``path`` never.
JUMP = Domain.from_text("c-c", name="jump")


def test_the_wall_reading_decides_whether_a_move_jumps_a_one_cell_wall():
    """P(East from cell 0 lands in cell 2) under ``endpoint``: x + 1 + u >= 2 with x ~ U(0, 1),
    u ~ U(-0.2, 0.2) has probability int_0.8^1 (x - 0.8) / 0.4 dx = 0.05, and y + v must stay
    in the row: 1 - 2 int_0^0.2 (0.2 - y) / 0.4 dy = 0.9; together 0.045."""
    n = 20000
    P = theory.transition_model(n, 11, JUMP, Readings(wall="endpoint"))
    assert abs(P[0, 1, 2] - 0.045) < 4.5 * np.sqrt(0.045 * 0.955 / n), P[0, 1, 2]
    assert theory.transition_model(n, 11, JUMP)[0, 1, 2] == 0.0  # path (the default)
    assert np.allclose(P.sum(axis=2), 1.0)
    # and the valid bound follows the rule: 1 move suffices only when a wall can be jumped
    path = theory.min_moves([(2, 0)], max_moves=5, domain=JUMP)
    jump = theory.min_moves([(2, 0)], max_moves=5, domain=JUMP, readings=Readings(wall="endpoint"))
    assert path[0, :, :5].min() == 6  # unreachable within 5 moves under path
    assert jump[0, :, :5].min() == 1


@pytest.fixture(scope="module")
def office_opt():
    goals = [t.goal for t in task_distribution(50, seed=2013)[:3]]
    return goals, theory.optimal_gain(goals, 4000, 100, 11, S("office", 3))


def test_optimal_gain_lies_under_the_valid_upper_bound(office_opt):
    goals, opt = office_opt
    assert np.all(opt.W - 4 * opt.se <= opt.upper)
    assert np.all(opt.upper <= 1.0) and np.all(opt.W > 0.1)
    # the planned policy beats a policy that always goes North by a wide margin
    north = np.zeros((3, OFFICE.n_states), np.int8)
    Wn, _ = theory.policy_gain(north, goals, S("north", 3), 2000)
    assert np.all(Wn < opt.W - 0.05)


def test_min_moves_never_exceeds_the_moves_actually_taken(office_opt):
    """Follow the planned policy with the engine's own move from random points:
    every episode that reaches the goal takes at least min_moves of its start sub-cell."""
    goals, opt = office_opt
    bins = 5
    n = theory.min_moves(goals, bins=bins)
    rng = np.random.default_rng(0)
    st = np.array([7], np.uint64)
    w = OFFICE.width
    reached = 0
    for g, (gx, gy) in enumerate(goals):
        goal = gy * w + gx
        starts = OFFICE.free_states[OFFICE.free_states != goal]
        for _ in range(150):
            s = int(rng.choice(starts))
            x, y = s % w + rng.random(), s // w + rng.random()
            bound = n[g, int(y * bins), int(x * bins)]
            for k in range(1, 101):
                x, y = kernels.move(OFFICE.wall, x, y, int(opt.policy[g, s]), kernels.PATH, st)
                s = int(y) * w + int(x)
                if s == goal:
                    assert k >= bound, (goals[g], k, bound)
                    reached += 1
                    break
    assert reached > 300  # the check above ran on most episodes
    assert n.min() >= 1


def test_the_naive_bfs_bound_can_be_beaten():
    """A straight run of d cells sometimes takes d - 1 moves (a move is up to 1.2 long)."""
    d = 6
    dom = Domain.from_text("c" * (d + 1), name="line")
    st = np.array([1], np.uint64)
    rng = np.random.default_rng(1)
    short = 0
    for _ in range(2000):
        x, y = rng.random(), rng.random()
        for k in range(1, 100):
            x, y = kernels.move(dom.wall, x, y, 1, kernels.PATH, st)
            if int(x) == d:
                short += k < d
                break
    assert short > 0
    assert theory.min_moves([(d, 0)], domain=dom)[0, :, 0].min() < d  # the valid bound allows it


def _follow_in_python(wall, policy, goal, episodes, seed, horizon=100, gamma=GAMMA):
    """Gains of following ``policy`` on ``goal``, by a step loop written here, not the
    engine's: start uniform in a uniform free cell other than the goal, the engine's
    move only (the dynamics), gamma**(h-1) on reaching the goal with the h-th action."""
    w = wall.shape[1]
    free = np.flatnonzero(wall.ravel() == 0)
    starts = free[free != goal]
    rng = np.random.default_rng(seed)
    st = np.array([seed + 1], np.uint64)
    g = np.zeros(episodes)
    for e in range(episodes):
        s = int(rng.choice(starts))
        x, y = s % w + rng.random(), s // w + rng.random()
        for h in range(1, horizon + 1):
            x, y = kernels.move(wall, x, y, int(policy[s]), kernels.PATH, st)
            s = int(y) * w + int(x)
            if s == goal:
                g[e] = gamma ** (h - 1)
                break
    return g


def test_greedy_gain_and_psi_1_reuse_gain_match_an_independent_step_loop(office_opt):
    """policy_gain (W* here) and reuse_gains at psi = nu = 1 against _follow_in_python:
    checks the engine's start distribution, gain convention, horizon and pair indexing."""
    goals, opt = office_opt
    W, se = theory.reuse_gains(opt.policy, np.arange(3), goals, S("loop", 3), 20000,
                               QParams(episodes=1), FOLLOW)
    for i, (gx, gy) in enumerate(goals):
        g = _follow_in_python(OFFICE.wall, opt.policy[i], gy * OFFICE.width + gx, 8000, seed=20 + i)
        m, s = g.mean(), g.std(ddof=1) / np.sqrt(g.size)
        assert abs(W[i] - m) < 4.5 * np.hypot(se[i], s), (goals[i], W[i], m)
        assert abs(opt.W[i] - m) < 4.5 * np.hypot(opt.se[i], s), (goals[i], opt.W[i], m)


def test_reuse_gains_identical_on_one_and_two_threads(office_opt):
    goals, opt = office_opt
    q = QParams(episodes=1)
    args = (opt.policy, [0, 1, 2, 0], goals + [goals[1]])
    a = theory.reuse_gains(*args, S("thr", 4), 30, q, n_threads=1)
    b = theory.reuse_gains(*args, S("thr", 4), 30, q, n_threads=2)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    c = theory.reuse_gains(*args, S("other", 4), 30, q)
    assert not np.array_equal(a[0], c[0])


def test_the_reuse_gain_matrix_and_its_replicate_are_independent_estimates(office_opt):
    """W_ij from the matrix and from the replicate differ (fresh seeds), by about the
    noise of one K = 1 estimate; ``sd`` is their pooled standard deviation."""
    goals, opt = office_opt
    q = QParams(episodes=1)
    W, se = theory.reuse_gain_matrix(opt.policy, goals, S("matrix", 9), 400, q)
    assert W.shape == se.shape == (3, 3)
    # diagonal: a task's own optimal policy followed with psi_h = nu**(h-1) at the h-th step, the rest random
    assert np.all(np.diag(W) > W[~np.eye(3, dtype=bool)].max() - 0.05)
    pick = theory.replicate_pairs(3, 3, 0)
    assert pick.tolist() == [[0, 1], [0, 2], [1, 2]]  # every pair of three
    rep = theory.replicated_estimate(opt.policy, goals, W, pick, S("replicate", 6), 400, q)
    assert np.array_equal(rep.first, np.stack([W[pick[:, 0], pick[:, 1]], W[pick[:, 1], pick[:, 0]]], 1))
    assert not np.array_equal(rep.first, rep.second)
    assert 0.2 * se.mean() < rep.sd < 5 * se.max()


def test_transition_model_is_a_deterministic_function_of_its_seed():
    a = theory.transition_model(30, 4, CORRIDOR)
    assert np.array_equal(a, theory.transition_model(30, 4, CORRIDOR))
    assert not np.array_equal(a, theory.transition_model(30, 5, CORRIDOR))
    assert np.allclose(a.sum(axis=2), 1.0)


# ----------------------------------------------------------------- the experiments of notebook 05
TINY = dict(runs=2, n_tasks=8, episodes=100, deltas=[0.0, 0.25, 0.5], theory_deltas=[0.25, 0.5],
            gpi_deltas=[0.25],
            n_held_out=3, optimal_episodes=200, model_samples=10, replicate_pairs=5, confirm=20,
            learn_runs=2, theory_eval_episodes=50)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    import os

    from prlib import streams
    from prlib.paper import config
    from prlib.paper.experiments import sec52_theory as x

    old = os.environ.get("PRLIB_CACHE")
    os.environ["PRLIB_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    try:
        cfg = config.from_flat(TINY)
        with streams.recording() as names:
            th = x.theorems(cfg)
        out = {"cfg": cfg, "names": list(names), "th": th, "opt": x.optimal(cfg),
               "M": x.reuse_matrix(cfg), "audit": x.audit(cfg), "held": x.held_out(cfg),
               "run": x.plpr(cfg).select(x.plpr(cfg).indices(TINY["theory_deltas"]))}
    finally:
        if old is None:
            os.environ.pop("PRLIB_CACHE")
        else:
            os.environ["PRLIB_CACHE"] = old
    return out


def test_every_estimate_of_notebook_05_draws_its_own_named_stream(tiny):
    """The audit's re-estimates, the held-out runs and their re-estimates, W*'s evaluation
    and the reuse-gain matrix each draw a stream of their own, drawn once."""
    names = [n for n in tiny["names"] if n.startswith("sec52/")]
    assert len(names) == len(set(names))
    expected = {"sec52/optimal/held-out-tasks", "sec52/optimal/model", "sec52/optimal/evaluation",
                "sec52/reuse-matrix/matrix", "sec52/reuse-matrix/replicate-pairs",
                "sec52/reuse-matrix/replicate", "sec52/theorems/eta-exact"}
    for d in ("0.25", "0.5"):
        expected |= {f"sec52/audit/delta-{d}/{k}" for k in ("w-max-one", "w-max-learn", "w-pi")}
        expected |= {f"sec52/held-out/delta-{d}/{k}" for k in ("prq", "w-max-one", "w-max-learn", "w-pi")}
    assert set(names) == expected


def test_held_out_tasks_are_new_room_cells():
    from prlib.domain import held_out_tasks

    known = task_distribution(50, seed=2013)
    new = held_out_tasks(known, 15, 3)
    cells = {t.goal for t in new}
    assert len(cells) == 15 and not cells & {t.goal for t in known}
    assert all(t.room >= 0 for t in new)
    assert [t.goal for t in held_out_tasks(known, 15, 3)] == [t.goal for t in new]
    with pytest.raises(ValueError, match=r"n_held_out: must be an integer \[1, 136\]"):
        held_out_tasks(known, 10 ** 6, 3)


def test_the_audit_re_estimates_the_most_similar_members_learned_policy(tiny):
    """At every PRQ-Learning execution the reference W_max belongs to the library member
    (added before that position) whose optimal policy has the largest reuse gain there."""
    run, M, a = tiny["run"], tiny["M"], tiny["audit"]
    nd, ne, nt = run.added.shape
    for d in range(nd):
        for e in range(ne):
            pos, tid = run.members(d, e)
            assert a.member[d, e, 0] == -1 and np.isnan(a.W_max_learn[d, e, 0])
            for t in range(1, nt):
                lib = tid[pos < t]
                j = run.order[e, t]
                assert a.member[d, e, t] == lib[np.argmax(M.W[lib, j])]
    assert np.isfinite(a.W_max_learn[:, :, 1:]).all() and np.isfinite(a.W_pi_se[:, :, 1:]).all()


def test_the_theorems_result_is_consistent_with_its_inputs(tiny):
    th, run, a, h, opt = tiny["th"], tiny["run"], tiny["audit"], tiny["held"], tiny["opt"]
    # eta of position t >= 1 from PLPR's estimates and the audit's references (Eq. 7)
    e = theory.proper_execution(run.W_max[0, 1, 3], a.W_max_learn[0, 1, 3], run.W_omega[0, 1, 3], a.W_pi[0, 1, 3])
    assert th.eta[0, 1, 2] == pytest.approx(float(e))
    # Eq. 8 with each held-out run's own eta, delta = 0.5
    e3 = theory.proper_execution(h.W_max_hat[1], h.W_max_learn[1], h.W_pi_hat[1], h.W_pi[1])
    W_star = opt.W[opt.n_tasks:][None, :]
    assert np.allclose(th.bound[1], e3 * 0.5 * W_star, equal_nan=True)
    assert np.array_equal(th.holds[1], np.where(np.isnan(e3), False, h.W_omega[1] > e3 * 0.5 * W_star))
    assert th.eta_exact.shape == (200,) + th.eta.shape
    assert th.basis_i.dtype == bool and th.similar_pairs.shape == (2, TINY["runs"])
