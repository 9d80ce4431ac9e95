"""prlib.theory (Sec. 5.2): definitions on hand-made numbers, the W* bound, the
reuse-gain estimator against an analytic answer, bad input, determinism, and
the C14/C15 verdict rules."""
import numpy as np
import pytest

from prlib import claims, kernels, theory
from prlib.domain import OFFICE, Domain, task_distribution

GAMMA = 0.95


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
    rng = np.random.default_rng(0)
    x = rng.normal(size=50)
    assert theory.asymmetry(sym, replicate=(x, x + 0.01 * rng.normal(size=50)))["split_half_r"] > 0.99
    assert abs(theory.asymmetry(sym, replicate=(x, rng.normal(size=50)))["split_half_r"]) < 0.5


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


def test_theorem3_bound_and_optimality():
    bound, ok = theory.theorem3_bound([0.3, 0.1], [0.8, 0.8], 0.5, [0.5, 0.5])
    assert bound == pytest.approx([0.2, 0.2]) and ok.tolist() == [True, False]
    assert theory.optimality(0.45, 0.5) == pytest.approx(0.9)
    assert theory.basis_delta_theorem2(0.9, 0.25) == pytest.approx(0.45)


def test_theorem1_conditions_on_hand_made_numbers():
    lib = np.array([[1, 2, 3, 3, 3], [1, 1, 2, 2, 2]])
    c = theory.theorem1_conditions([0.99, 0.97], [0.99, 0.96], 0.0, lib, last=2)
    assert c["i"]["holds"] and c["ii"]["holds"] and not c["iii"]["holds"]
    assert c["iii"]["added_last"] == 0.0
    c = theory.theorem1_conditions([0.99, 0.5, np.nan], [0.99, 0.99, 0.99], 0.3, lib, last=4)
    # a NaN eta (not measurable) is a failure, not an exclusion: 1 proper execution of 3,
    # and the strict (every-execution) eta is 0
    assert not c["i"]["holds"] and c["i"]["fraction_proper"] == pytest.approx(1 / 3)
    assert c["i"]["eta_min"] == 0.0 and c["i"]["eta_nan"] == 1 and c["i"]["eta_median"] == pytest.approx(0.745)
    assert not c["ii"]["holds"] and c["iii"]["added_last"] == 1.5
    c = theory.theorem1_conditions([0.99, 0.5], [0.99, 0.99], 0.3, lib, last=4)
    assert c["i"]["eta_min"] == 0.5 and c["i"]["fraction_proper"] == 0.5


def test_eta_exact_estimator_against_the_normal_distribution():
    # one pair noisy (se_pi = 0): eta >= 0.95 iff e in [-0.05 W, (1/0.95 - 1) W]
    W, sd, n = 0.3, 0.03, 20000
    eta = theory.eta_exact_estimator(W, sd, 0.4, 0.0, draws=n, seed=1)
    assert eta.shape == (n,) and np.all(eta <= 1)
    from math import erf, sqrt
    Phi = lambda x: 0.5 * (1 + erf(x / sqrt(2)))
    p = Phi((1 / 0.95 - 1) * W / sd) - Phi(-0.05 * W / sd)  # 0.392
    assert abs(np.mean(eta >= 0.95) - p) < 5 * np.sqrt(p * (1 - p) / n)
    assert np.all(theory.eta_exact_estimator([0.3, 0.2], 0.0, 0.4, 0.0, draws=3) == 1.0)


def test_eq8_counts_a_run_without_a_measurable_eta_as_a_failure():
    # run 0: eta 0.5, W_Omega 0.3 > 0.5 * 0.5 * 0.5; run 1: eta NaN (W_max_learn NaN) would
    # pass trivially with eta = 0, but has no confidence
    one = lambda a, b: np.array([a, b], dtype=float).reshape(1, 1, 2, 1)
    held = {"W_max_hat": one(0.1, 0.1), "W_max_learn": one(0.2, np.nan), "W_pi_hat": one(0.4, 0.4),
            "W_pi": one(0.4, 0.4), "W_omega": one(0.3, 0.3)}
    t3 = theory.theorem3_arrays(held, [0.5, 0.5], [0.5])
    assert t3["bound"][0, 0, 0, 0] == pytest.approx(0.125) and np.isnan(t3["bound"][0, 0, 1, 0])
    assert t3["holds"].ravel().tolist() == [True, False]
    assert t3["holds_eta1"].ravel().tolist() == [True, True]  # 0.3 > 0.25: eta plays no part


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize("call, name", [
    (lambda: theory.delta_similar(0.3, 0.5, 1.5), "delta"),
    (lambda: theory.delta_similar(0.3, 0.5, -0.1), "delta"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 2.0, [0, 1]), "delta"),
    (lambda: theory.theorem3_bound(0.3, 1.2, 0.5, 0.5), "eta"),
    (lambda: theory.theorem3_bound(0.3, -0.1, 0.5, 0.5), "eta"),
    (lambda: theory.basis_delta_theorem2(1.5, 0.5), "eta"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(4), 0.5, [0, 1]), "W_star"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 0.5, [0]), "own"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 0.5, [0, 5]), "own"),
    (lambda: theory.is_basis_library(np.ones((2, 3)), np.ones(3), 0.5, [0, 1], se=np.ones(3)), "se"),
    (lambda: theory.proper_execution(-0.1, 0.2, 0.4, 0.4), "W_max_hat"),
    (lambda: theory.proper_execution([0.1, 0.2], [0.1, 0.2, 0.3], 0.4, 0.4), "W_max_hat, W_max"),
    (lambda: theory.reuse_distance(np.ones((2, 3)), np.ones(2)), "W_own"),
    (lambda: theory.asymmetry(np.ones((2, 3))), "D"),
    (lambda: theory.similarity_asymmetry(np.ones((2, 2)), np.ones(3), 0.5), "W_star"),
    (lambda: theory.reuse_gains(np.zeros((2, OFFICE.n_states), np.int8), [0, 1], [(1, 1)]), "rows"),
    (lambda: theory.reuse_gains(np.zeros((2, OFFICE.n_states), np.int8), [0, 2], [(1, 1), (2, 1)]), "rows"),
    (lambda: theory.reuse_gains(np.zeros((1, 7), np.int8), [0], [(1, 1)]), "policies"),
    (lambda: theory.reuse_gains(np.zeros((1, OFFICE.n_states), np.int8), [0], [(0, 0)]), "goal"),
    (lambda: theory.policy_gain(np.zeros((2, OFFICE.n_states), np.int8), [(1, 1)]), "goals"),
    (lambda: theory.bfs_bound([(1, 1)], gamma=5), r"gamma.*\[0\.0, 1\.0\]"),
    (lambda: theory.bfs_bound([(1, 1)], horizon=0), "horizon.*>= 1"),
    (lambda: theory.gain_upper_bound([(1, 1)], horizon=-1), "horizon.*>= 1"),
    (lambda: theory.min_moves([(1, 1)], max_moves=0), "max_moves"),
    (lambda: theory.theorem1_conditions([1.0], [1.0], 0.0, np.ones((1, 5)), last=5), r"last.*\[1, 4\]"),
    (lambda: theory.theorem1_conditions([1.0], [1.0], 0.0, np.ones((1, 5)), last=0), "last"),
    (lambda: theory.theorem1_conditions([1.0], [1.0], 0.0, np.ones((1, 5)), tol=1.0), "tol"),
    (lambda: theory.theorem1_conditions([1.0, 1.0], [1.0], 0.0, np.ones((1, 5))), "eta, optimal"),
    (lambda: theory.similarity_asymmetry(np.ones((2, 2)), np.ones(2), 0.5, se=np.ones(3)), "se"),
    (lambda: theory.similarity_asymmetry(np.ones((2, 2)), np.ones(2), 0.5, z=-1), "z"),
    (lambda: theory.eta_exact_estimator(0.3, -0.1, 0.4, 0.0), "se_max"),
    (lambda: theory.eta_exact_estimator(0.3, 0.1, 0.4, 0.0, draws=0), "draws"),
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
    W, se = theory.reuse_gains(east, [0], [(1, 0)], samples=20000, psi=1.0, nu=1.0,
                               seed=3, domain=CORRIDOR)
    assert abs(W[0] - exact) < 4.5 * se[0], (W[0], exact, se[0])
    # theta with K > 1 (alpha = 0: nothing learned, so every run has the same mean)
    W, se = theory.reuse_gains(east, [0], [(1, 0)], samples=40, K=500, psi=1.0, nu=1.0,
                               alpha=0.0, seed=4, domain=CORRIDOR)
    assert abs(W[0] - exact) < 4.5 * se[0], (W[0], exact, se[0])
    # and the planned optimal policy is East, with that gain
    opt = theory.optimal_gain([(1, 0)], episodes=20000, model_samples=200, seed=5, domain=CORRIDOR)
    assert opt.policy[0, 0] == 1
    assert abs(opt.W[0] - exact) < 4.5 * opt.se[0]
    assert opt.upper[0] >= exact


@pytest.fixture(scope="module")
def office_opt():
    goals = [t.goal for t in task_distribution(50, seed=2013)[:3]]
    return goals, theory.optimal_gain(goals, episodes=4000, model_samples=100, seed=11)


def test_optimal_gain_lies_under_the_valid_upper_bound(office_opt):
    goals, opt = office_opt
    assert np.all(opt.W - 4 * opt.se <= opt.upper)
    assert np.all(opt.upper <= 1.0) and np.all(opt.W > 0.1)
    # the planned policy beats a policy that always goes North by a wide margin
    north = np.zeros((3, OFFICE.n_states), np.int8)
    Wn, _ = theory.policy_gain(north, goals, episodes=2000, seed=12)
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
                x, y = kernels.move(OFFICE.wall, x, y, int(opt.policy[g, s]), st)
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
            x, y = kernels.move(dom.wall, x, y, 1, st)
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
            x, y = kernels.move(wall, x, y, int(policy[s]), st)
            s = int(y) * w + int(x)
            if s == goal:
                g[e] = gamma ** (h - 1)
                break
    return g


def test_greedy_gain_and_psi_1_reuse_gain_match_an_independent_step_loop(office_opt):
    """policy_gain (W* here) and reuse_gains at psi = nu = 1 against _follow_in_python:
    checks the engine's start distribution, gain convention, horizon and pair indexing."""
    goals, opt = office_opt
    W, se = theory.reuse_gains(opt.policy, np.arange(3), goals, samples=20000, psi=1.0, nu=1.0,
                               seed=13)
    for i, (gx, gy) in enumerate(goals):
        g = _follow_in_python(OFFICE.wall, opt.policy[i], gy * OFFICE.width + gx, 8000, seed=20 + i)
        m, s = g.mean(), g.std(ddof=1) / np.sqrt(g.size)
        assert abs(W[i] - m) < 4.5 * np.hypot(se[i], s), (goals[i], W[i], m)
        assert abs(opt.W[i] - m) < 4.5 * np.hypot(opt.se[i], s), (goals[i], opt.W[i], m)


def test_reuse_gains_identical_on_one_and_two_threads(office_opt):
    goals, opt = office_opt
    a = theory.reuse_gains(opt.policy, [0, 1, 2, 0], goals + [goals[1]], samples=30, seed=5,
                           n_threads=1)
    b = theory.reuse_gains(opt.policy, [0, 1, 2, 0], goals + [goals[1]], samples=30, seed=5,
                           n_threads=2)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    c = theory.reuse_gains(opt.policy, [0, 1, 2, 0], goals + [goals[1]], samples=30, seed=6)
    assert not np.array_equal(a[0], c[0])


# ----------------------------------------------------------------- verdict rules
def _c14(eta_holds, sym_holds, basis):
    cond = {"i": {"holds": eta_holds, "fraction_proper": 1.0 if eta_holds else 0.1,
                  "eta_median": 0.97 if eta_holds else 0.6, "eta_min": 0.9, "optimal_median": 0.97},
            "ii": {"holds": sym_holds, "one_way_fraction": 0.0 if sym_holds else 0.4},
            "iii": {"holds": False, "added_last": 0.0, "last": 10}}
    t2 = {"strict": {"eta": 0.0, "level": 0.0, "basis_fraction": 0.0},
          "median": {"eta": 0.8, "level": 0.4, "basis_fraction": basis}}
    return {0.25: {"conditions": cond, "basis_fraction": basis, "theorem2": t2}}


def test_c14_verdict_rules():
    assert claims.check_theorems_1_2(_c14(True, True, 1.0))["verdict"] == "reproduced"
    assert claims.check_theorems_1_2(_c14(True, True, 0.5))["verdict"] == "not reproduced"
    assert (claims.check_theorems_1_2(_c14(False, True, 1.0))["verdict"]
            == "reproduced under another reading")
    r = claims.check_theorems_1_2(_c14(False, False, 0.0))
    assert r["verdict"] == "not reproduced" and "premises hold at no" in r["evidence"]
    assert "strict η = 0.00: 2ηδ = 0.00-basis" in r["evidence"] and "median η = 0.80" in r["evidence"]


def test_c15_verdict_rules():
    v = lambda f, prem: {0.5: {"fraction": f, "fraction_eta1": f, "premise": prem, "eta_median": 0.9}}
    assert claims.check_theorem3(v(1.0, True))["verdict"] == "reproduced"
    assert claims.check_theorem3(v(0.96, False))["verdict"] == "reproduced under another reading"
    assert claims.check_theorem3(v(0.9, True))["verdict"] == "not reproduced"
