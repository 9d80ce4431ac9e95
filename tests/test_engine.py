"""The engine (prlib.kernels, prlib.exploration): dynamics, gain, action
selection, determinism and bad input.

The jitted kernels are called directly from Python with a one-element uint64
state.  Expected values are derived by hand from the paper's rules (Sec. 6):
unit moves plus U(-0.2, 0.2) noise per coordinate, walls keep the robot in
place, reward 1 at the goal, gain gamma**(h-1) for a goal reached on the h-th
action, epsilon = probability of the greedy action.  Statistical checks use
5-sigma binomial tolerances with fixed seeds.
"""
import numba
import numpy as np
import pytest

from prlib import kernels
from prlib.paper.config import ExplorationParams, QParams
from prlib.domain import OFFICE, Domain, Task, task
from prlib.exploration import STRATEGY_NAMES, Strategy, acting, learn, q_learning, strategy, threads
from prlib.results import run_seeds

N, E, S, W = 0, 1, 2, 3


def rng(seed=1):
    r = np.empty(1, np.uint64)
    r[0] = seed
    return r


def within_binomial(k, n, p, sigmas=5.0):
    return abs(k - n * p) <= sigmas * np.sqrt(n * p * (1 - p)) + 1e-9


def frequencies(q, rule, eps=0.0, tau=0.0, n=20_000, seed=3):
    r = rng(seed)
    q = np.asarray(q, dtype=np.float64)
    return np.bincount([kernels.select_action(q, rule, eps, tau, r) for _ in range(n)],
                       minlength=4), n


def run_episode(d, goal, Q, H=100, past=None, psi=0.0, nu=1.0, rule=kernels.RANDOM, eps=0.0,
                tau=0.0, alpha=0.05, gamma=0.95, r=None):
    past = np.zeros(0, np.int8) if past is None else past
    return kernels.episode(kernels.World(d.wall, d.free_states, kernels.PATH),
                           kernels.Learning(H, alpha, gamma, 0),
                           acting(rule, eps, tau, psi, nu), Q, d.state(goal), past,
                           rng() if r is None else r)


# Two free cells: the start (1, 1) and the goal (2, 1), one step East; all else wall.
TWO_CELLS = Domain.from_text("----\n-rr-\n----")
ALWAYS_EAST = np.full(TWO_CELLS.n_states, E, np.int8)


# ------------------------------------------------------------------ dynamics
@pytest.mark.parametrize("a", [N, E, S, W])
def test_a_move_into_a_wall_keeps_the_position(a):
    d = Domain.from_text("---\n-r-\n---")  # one free cell, walled in
    r = rng(5)
    for _ in range(200):
        assert kernels.move(d.wall, 1.5, 1.5, a, kernels.PATH, r) == (1.5, 1.5)


@pytest.mark.parametrize("a", [N, W])
def test_a_move_off_the_map_keeps_the_position(a):
    d = Domain.from_text("rr\nrr")  # no border: off the grid counts as wall
    r = rng(6)
    for _ in range(200):
        assert kernels.move(d.wall, 0.5, 0.5, a, kernels.PATH, r) == (0.5, 0.5)
        assert kernels.move(d.wall, 1.5, 1.5, (a + 2) % 4, kernels.PATH, r) == (1.5, 1.5)


@pytest.mark.parametrize("a,dx,dy", [(N, 0, -1), (E, 1, 0), (S, 0, 1), (W, -1, 0)])
def test_unit_move_plus_uniform_noise(a, dx, dy):
    d = Domain.from_text("\n".join(["rrrrr"] * 5))
    r = rng(11 + a)
    n = 20_000
    noise = np.array([np.subtract(kernels.move(d.wall, 2.5, 2.5, a, kernels.PATH, r), (2.5 + dx, 2.5 + dy))
                      for _ in range(n)])
    assert np.all(np.abs(noise) < 0.2)  # in (-0.2, 0.2) on both coordinates
    assert noise.max() > 0.199 and noise.min() < -0.199  # the whole range is used
    # U(-0.2, 0.2): mean 0, variance 0.4**2 / 12; coordinates independent.
    se_mean = np.sqrt(0.04 / 3 / n)
    assert np.all(np.abs(noise.mean(axis=0)) < 5 * se_mean)
    assert np.allclose(noise.var(axis=0), 0.04 / 3, rtol=0.05)
    assert abs(np.corrcoef(noise.T)[0, 1]) < 5 / np.sqrt(n)
    # Uniform, not e.g. triangular: each tenth of the range holds 1/10 of the draws.
    counts = np.histogram(noise[:, 0], bins=10, range=(-0.2, 0.2))[0]
    assert all(within_binomial(c, n, 0.1) for c in counts)


def test_a_move_never_passes_through_a_wall():
    """Walls block the robot's motion (Sec. 6).  From x in (2.8, 3) a move East of
    1 + noise (noise up to +0.2) ends beyond the one-cell wall at x = 3, in cell 4:
    the robot would have crossed the wall.  Such a move must keep the robot in place.
    (The office has one-cell walls between rooms; about 0.8 % of random-walk steps
    there jump through one.)"""
    d = Domain.from_text("rrr-rr")
    r = rng(4)
    ends = [kernels.move(d.wall, 2.95, 0.5, E, kernels.PATH, r)[0] for _ in range(2000)]
    assert min(ends) >= 2.95 - 1e-12  # sanity: never moved backwards
    assert max(ends) < 3.0, f"{sum(e >= 4.0 for e in ends)} of 2000 moves jumped the wall"


def test_noise_accumulates_inside_a_cell():
    """The position is continuous: moving E then W does not return to the same point."""
    d = Domain.from_text("rrrrr")
    r = rng(2)
    x, y = 2.5, 0.5
    x1, y1 = kernels.move(d.wall, x, y, E, kernels.PATH, r)
    x2, y2 = kernels.move(d.wall, x1, y1, W, kernels.PATH, r)
    assert (x2, y2) != (x, y) and abs(x2 - x) < 0.4


def test_one_step_to_the_goal_probability_and_gain():
    """From (1, 1) East: the goal is reached iff x + 1 + noise lands in [2, 3) and
    y + noise stays in [1, 2).  With x, y uniform in the cell and U(-0.2, 0.2)
    noise each fails with probability 2 * 0.05, so P(goal in 1 step) = 0.9**2."""
    d, n, reached = TWO_CELLS, 4000, 0
    r = rng(9)
    for _ in range(n):
        Q = np.zeros((d.n_states, 4))
        g, steps = run_episode(d, (2, 1), Q, H=1, past=ALWAYS_EAST, psi=1.0, r=r)
        assert steps == 1
        assert g in (0.0, 1.0)
        reached += g == 1.0
    assert within_binomial(reached, n, 0.81)


def test_goal_is_terminal_and_its_reward_is_1():
    """Reaching the goal: Q(s, a) <- (1 - alpha) Q(s, a) + alpha * 1, the goal's own
    Q never enters the target (it is terminal)."""
    d, alpha, s = TWO_CELLS, 0.05, TWO_CELLS.state((1, 1))
    r = rng(10)
    seen = set()
    for _ in range(200):
        Q = np.zeros((d.n_states, 4))
        Q[s, E] = 0.5
        Q[d.state((2, 1))] = 10.0  # would leak into the target if the goal bootstrapped
        g, steps = run_episode(d, (2, 1), Q, H=1, past=ALWAYS_EAST, psi=1.0, alpha=alpha, r=r)
        if g == 1.0:
            assert Q[s, E] == pytest.approx((1 - alpha) * 0.5 + alpha * 1.0, abs=1e-15)
        else:  # blocked or stayed in the cell: bootstrap from Q(s, .), max 0.5
            assert Q[s, E] == pytest.approx((1 - alpha) * 0.5 + alpha * 0.95 * 0.5, abs=1e-15)
        seen.add(g)
    assert seen == {0.0, 1.0}


def test_q_moves_toward_1_at_the_goal():
    d, s = TWO_CELLS, TWO_CELLS.state((1, 1))
    Q = np.zeros((d.n_states, 4))
    r = rng(12)
    last = 0.0
    for _ in range(300):
        g, _ = run_episode(d, (2, 1), Q, H=1, past=ALWAYS_EAST, psi=1.0, r=r)
        assert Q[s, E] >= last - 1e-15 or g == 0.0
        last = Q[s, E]
    assert 0.5 < Q[s, E] < 1.0
    assert np.all(Q[:, [N, S, W]] == 0.0)


def test_gain_is_gamma_to_the_steps_minus_1():
    """Along a corridor, always East: reached on the h-th action => gain gamma**(h-1);
    not reached => gain 0 after exactly H actions."""
    d = Domain.from_text("-" * 12 + "\n-" + "r" * 10 + "-\n" + "-" * 12)
    east = np.full(d.n_states, E, np.int8)
    r, gamma = rng(13), 0.9
    gains, steps = [], []
    for H in (1, 3, 8, 20):
        for _ in range(300):
            g, n = run_episode(d, (10, 1), np.zeros((d.n_states, 4)), H=H, past=east,
                               psi=1.0, gamma=gamma, r=r)
            assert 1 <= n <= H
            if g > 0:
                assert g == pytest.approx(gamma ** (n - 1), rel=1e-12)
            else:
                assert n == H
            gains.append(g)
            steps.append(n)
    gains, steps = np.array(gains), np.array(steps)
    assert np.any(gains == 1.0)  # started next to the goal and stepped in
    assert np.any(gains == 0.0) and len(set(steps[gains > 0])) >= 8  # horizon cuts, many lengths


def test_unreachable_goal_gains_0_after_H_steps():
    d = Domain.from_text("rrr--r")  # the goal (5, 0) is cut off by a thick wall
    for H in (1, 5, 37):
        res = q_learning(Task((5, 0), domain=d), "random", runs=2, seed=1,
                         q=QParams(episodes=20, horizon=H))
        assert np.all(res.gains == 0.0) and np.all(res.steps == H)


def test_episodes_never_exceed_H_on_the_office():
    res = q_learning("omega", "egreedy", runs=3, seed=4, q=QParams(episodes=300, horizon=7))
    assert res.steps.min() >= 1 and res.steps.max() <= 7
    reached = res.gains > 0
    assert np.allclose(res.gains[reached], 0.95 ** (res.steps[reached] - 1), rtol=1e-12)
    assert np.all(res.steps[~reached] == 7)


def test_gamma_1_gain_is_the_success_rate():
    res = q_learning("omega", "random", runs=2, seed=5, q=QParams(episodes=200, gamma=1.0))
    assert set(np.unique(res.gains)) <= {0.0, 1.0}


def test_q_stays_in_0_1_and_walls_are_never_visited():
    """With rewards in {0, 1} and Q = 0 at the start, every Q-learning target is
    in [0, 1]; wall states are never visited, so their Q stays 0."""
    res = q_learning("omega", "1-greedy", runs=2, seed=6, q=QParams(episodes=300))
    assert (res.gains > 0).any()
    assert res.Q.max() <= 1.0 and res.Q.min() == 0.0
    assert np.all(res.Q[:, OFFICE.wall.ravel() == 1] == 0.0)  # walls are never visited


# ------------------------------------------------------------------ strategies
Q0 = np.zeros(4)
QS = np.array([0.0, 0.3, 0.1, 0.2])  # greedy action: E


@pytest.mark.parametrize("rule,eps,tau", [(kernels.RANDOM, 0, 0), (kernels.GREEDY, 0, 0),
                                          (kernels.EGREEDY, 0.0, 0), (kernels.EGREEDY, 0.7, 0),
                                          (kernels.EGREEDY, 1.0, 0), (kernels.BOLTZMANN, 0, 0),
                                          (kernels.BOLTZMANN, 0, 1e4)])
def test_with_q_0_every_strategy_is_uniform(rule, eps, tau):
    counts, n = frequencies(Q0, rule, eps, tau)
    assert all(within_binomial(c, n, 0.25) for c in counts)


def test_epsilon_1_is_greedy():
    counts, n = frequencies(QS, kernels.EGREEDY, eps=1.0)
    assert counts[E] == n


def test_epsilon_is_the_probability_of_the_greedy_action():
    """Paper's convention: greedy with probability eps, else uniform (which may
    also pick the greedy action): P(greedy) = eps + (1 - eps) / 4."""
    for eps in (0.0, 0.3, 0.8):
        counts, n = frequencies(QS, kernels.EGREEDY, eps=eps)
        assert within_binomial(counts[E], n, eps + (1 - eps) / 4)
        for a in (N, S, W):
            assert within_binomial(counts[a], n, (1 - eps) / 4)


def test_greedy_takes_the_arg_max_and_breaks_ties_at_random():
    counts, n = frequencies(QS, kernels.GREEDY)
    assert counts[E] == n
    counts, n = frequencies([0.5, 0.0, 0.5, 0.2], kernels.GREEDY)
    assert counts[E] == 0 and counts[W] == 0
    assert within_binomial(counts[N], n, 0.5)


def test_random_ignores_q():
    counts, n = frequencies(QS, kernels.RANDOM)
    assert all(within_binomial(c, n, 0.25) for c in counts)


@pytest.mark.parametrize("q", [QS, QS + 0.7, np.array([1.0, 0.99, 0.0, 0.995])])
def test_boltzmann_huge_tau_is_greedy_and_finite(q):
    counts, n = frequencies(q, kernels.BOLTZMANN, tau=1e4)
    assert counts[int(np.argmax(q))] == n


def test_boltzmann_tau_0_is_uniform():
    counts, n = frequencies(QS, kernels.BOLTZMANN, tau=0.0)
    assert all(within_binomial(c, n, 0.25) for c in counts)


def test_boltzmann_probabilities_are_the_softmax_of_tau_q():
    tau = 5.0
    p = np.exp(tau * QS) / np.exp(tau * QS).sum()  # P(a) = e^{tau Q} / sum e^{tau Q}, Sec. 6
    counts, n = frequencies(QS, kernels.BOLTZMANN, tau=tau, n=40_000)
    assert all(within_binomial(c, n, pa) for c, pa in zip(counts, p))


def test_strategy_schedules_are_the_papers():
    """Sec. 6: epsilon from 0, +0.0005 per episode; tau from 0, +5 per episode."""
    assert STRATEGY_NAMES == ("random", "1-greedy", "egreedy", "boltzmann")
    e, b = strategy("egreedy"), strategy("boltzmann")
    assert (e.rule, e.eps0, e.deps) == (kernels.EGREEDY, 0.0, 0.0005)
    assert (b.rule, b.tau0, b.dtau) == (kernels.BOLTZMANN, 0.0, 5.0)
    assert strategy("random").rule == kernels.RANDOM and strategy("1-greedy").rule == kernels.GREEDY
    assert strategy("egreedy", ExplorationParams(eps_step=0.01)).deps == 0.01


def test_egreedy_schedule_starts_random_and_ends_greedy():
    """eps = 0 in episode 0 means pure random: a fixed Q that prefers the wall
    (N from the top row of a corridor) must not change the first episodes."""
    d = Domain.from_text("-" * 7 + "\n-rrrrr-\n" + "-" * 7)
    goal = Task((5, 1), domain=d)
    q = QParams(episodes=1, horizon=50, alpha=0.0)
    seeds = run_seeds(3, 200)
    Q0 = np.zeros((200, d.n_states, 4))
    Q0[:, :, N] = 1.0  # greedy = bump into the wall for ever
    rand = learn(np.full(200, goal.state), seeds, strategy("random"), q, domain=d,
                 Q0=Q0)
    eps0 = learn(np.full(200, goal.state), seeds, Strategy("egreedy", kernels.EGREEDY, 0.0, 0.0), q,
                 domain=d, Q0=Q0)
    eps1 = learn(np.full(200, goal.state), seeds, Strategy("egreedy", kernels.EGREEDY, 1.0, 0.0), q,
                 domain=d, Q0=Q0)
    # A random walk from the corridor reaches the goal within 50 steps most times.
    assert (eps0.gains > 0).mean() > 0.5 and (rand.gains > 0).mean() > 0.5
    assert np.all(eps1.gains == 0.0)  # fully greedy never leaves the start cell



# One action, horizon 1, on TWO_CELLS: from a uniform point of the start cell
# (1, 1) the goal (2, 1) is reached with probability 0.9**2 = 0.81 by E (test
# above), 0.05**2 = 0.0025 by N or S (the noise must push both coordinates over
# the cell's far edges: P(u + noise >= 1) = 0.05 each) and never by W.  So the
# gain of a one-step episode tells (statistically) which action was taken.
P_REACH = np.array([0.0025, 0.81, 0.0025, 0.0])


def one_step_success(strategy, K, runs=4000, seed=21):
    """Per-episode fraction of successful one-step episodes of ``runs`` runs on
    TWO_CELLS with alpha = 0 and a fixed Q0 whose only greedy action is E."""
    d, goal = TWO_CELLS, TWO_CELLS.state((2, 1))
    Q0 = np.zeros((runs, d.n_states, 4))
    Q0[:, d.state((1, 1)), E] = 1.0
    res = learn(np.full(runs, goal), run_seeds(seed, runs), strategy,
                QParams(episodes=K, horizon=1, alpha=0.0), domain=d, Q0=Q0)
    assert np.array_equal(res.Q, Q0)  # alpha = 0: the greedy action stays E
    assert set(np.unique(res.gains)) <= {0.0, 1.0} and np.all(res.steps == 1)
    return (res.gains > 0).sum(axis=0), runs


@pytest.mark.parametrize("eps0,deps", [(0.0, 0.5), (0.25, 0.25)])
def test_egreedy_epsilon_grows_per_episode(eps0, deps):
    """Strategy schedule (Sec. 6): in episode k, epsilon = min(eps0 + k deps, 1)
    is the probability of the greedy action, so P(E) = eps + (1 - eps)/4 and
    P(N) = P(S) = (1 - eps)/4: with (0, 0.5) episode 0 is uniform, episode 1
    greedy half the time and episodes >= 2 always greedy."""
    K = 5
    reached, n = one_step_success(Strategy("egreedy", kernels.EGREEDY, eps0, deps), K)
    for k in range(K):
        eps = min(eps0 + k * deps, 1.0)
        p_action = np.array([(1 - eps) / 4, eps + (1 - eps) / 4, (1 - eps) / 4, (1 - eps) / 4])
        assert within_binomial(reached[k], n, p_action @ P_REACH), (k, eps, reached[k] / n)
    if eps0 == 0.0:  # the schedule really moves: episode 0 random, episode 2 greedy
        assert reached[0] < 0.3 * n and reached[2] > 0.75 * n


@pytest.mark.parametrize("tau0,dtau", [(0.0, 1.0), (1.0, 0.5)])
def test_boltzmann_tau_grows_per_episode(tau0, dtau):
    """In episode k, tau = tau0 + k dtau; with Q(start) = (0, 1, 0, 0)
    P(E) = e^tau / (e^tau + 3), each other action 1 / (e^tau + 3) (Sec. 6)."""
    K = 4
    reached, n = one_step_success(Strategy("boltzmann", kernels.BOLTZMANN, tau0=tau0, dtau=dtau), K)
    for k in range(K):
        tau = tau0 + k * dtau
        p_action = np.array([1.0, np.exp(tau), 1.0, 1.0]) / (np.exp(tau) + 3)
        assert within_binomial(reached[k], n, p_action @ P_REACH), (k, tau, reached[k] / n)


# ------------------------------------------------------------------ determinism
@pytest.mark.parametrize("name", list(STRATEGY_NAMES))
def test_same_seed_same_arrays(name):
    a = q_learning("omega", name, runs=3, seed=42, q=QParams(episodes=150))
    b = q_learning("omega", name, runs=3, seed=42, q=QParams(episodes=150))
    assert np.array_equal(a.gains, b.gains) and np.array_equal(a.steps, b.steps)
    assert np.array_equal(a.Q, b.Q)


@pytest.mark.parametrize("name", list(STRATEGY_NAMES))
def test_different_seeds_differ(name):
    a = q_learning("omega", name, runs=3, seed=42, q=QParams(episodes=150))
    b = q_learning("omega", name, runs=3, seed=43, q=QParams(episodes=150))
    assert not np.array_equal(a.steps, b.steps)


def test_runs_have_their_own_streams():
    a = q_learning("omega", "egreedy", runs=4, seed=8, q=QParams(episodes=150))
    assert len({r.tobytes() for r in a.steps}) == 4  # no two runs alike
    b = q_learning("omega", "egreedy", runs=2, seed=8, q=QParams(episodes=150))
    assert np.array_equal(a.steps[:2], b.steps)  # a run does not depend on how many run


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
@pytest.mark.parametrize("name", list(STRATEGY_NAMES))
def test_one_thread_and_two_threads_are_identical(name):
    with threads(1):
        a = q_learning("omega", name, runs=5, seed=2013, q=QParams(episodes=200))
    with threads(2):
        b = q_learning("omega", name, runs=5, seed=2013, q=QParams(episodes=200))
    c = q_learning("omega", name, runs=5, seed=2013, q=QParams(episodes=200), n_threads=1)
    for x in (b, c):
        assert np.array_equal(a.gains, x.gains) and np.array_equal(a.steps, x.steps)
        assert np.array_equal(a.Q, x.Q)


def test_learn_matches_q_learning():
    res = q_learning("omega1", "boltzmann", runs=3, seed=9, q=QParams(episodes=100))
    res2 = learn(np.full(3, task("omega1").state), run_seeds(9, 3), strategy("boltzmann"),
                 QParams(episodes=100))
    assert np.array_equal(res.gains, res2.gains) and np.array_equal(res.Q, res2.Q)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kw,param", [
    (dict(episodes=0), "episodes"), (dict(episodes=-5), "episodes"), (dict(episodes=2.5), "episodes"),
    (dict(horizon=0), "horizon"), (dict(horizon=-1), "horizon"),
    (dict(runs=0), "runs"), (dict(runs=-2), "runs"),
    (dict(alpha=-0.01), "alpha"), (dict(alpha=1.5), "alpha"), (dict(alpha=float("nan")), "alpha"),
    (dict(gamma=-0.5), "gamma"), (dict(gamma=1.01), "gamma"), (dict(gamma="x"), "gamma"),
    (dict(seed=-1), "seed"),
    (dict(task="nope"), "task"), (dict(task=(0, 0)), "goal"), (dict(task=(30, 2)), "goal"),
    (dict(strategy="softmax"), "strategy"),
])
def test_bad_input_names_the_parameter(kw, param):
    args = dict(task="omega", strategy="egreedy", runs=2, seed=1, episodes=10) | kw
    q_fields = {k: args.pop(k) for k in ("episodes", "horizon", "alpha", "gamma") if k in args}
    with pytest.raises(ValueError, match=rf"^{param}:"):
        q_learning(args.pop("task"), args.pop("strategy"), q=QParams(**q_fields), **args)


@pytest.mark.parametrize("kw,param", [(dict(alpha=2.0), "alpha"), (dict(gamma=-1.0), "gamma"),
                                      (dict(episodes=0), "episodes"), (dict(horizon=0), "horizon")])
def test_qparams_rejects(kw, param):
    with pytest.raises(ValueError, match=rf"^{param}:"):
        QParams(**kw)


def test_malformed_map_and_goal_in_a_wall():
    with pytest.raises(ValueError, match=r"^map:"):
        Domain.from_text("rrr\nrr")
    d = Domain.from_text("r-r")
    with pytest.raises(ValueError, match=r"^goal:"):
        q_learning((1, 0), domain=d, runs=1, q=QParams(episodes=1))


def test_goal_as_the_only_free_cell_is_rejected_not_a_hang():
    """A domain whose only free cell is the goal has no start state (episodes start
    in a free cell other than the goal): this must be a ValueError, not a kernel
    that never returns.  Run in a subprocess so the hang cannot block the suite."""
    import subprocess
    import sys

    code = ("from prlib.domain import Domain, Task\n"
            "from prlib.exploration import q_learning\n"
            "d = Domain.from_text('-r-')\n"
            "try:\n"
            "    q_learning(Task((1, 0), domain=d), 'random', runs=1)\n"
            "except ValueError as e:\n"
            "    print('ValueError', e)\n")
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=10).stdout
    except subprocess.TimeoutExpired:
        pytest.fail("q_learning did not return within 10 s (start_state loops for ever)")
    assert out.startswith("ValueError")


def test_bad_threads():
    with pytest.raises(ValueError, match=r"^threads:"):
        with threads(0):
            pass


def test_learn_rejects_mismatched_goals():
    with pytest.raises(ValueError, match=r"^goals:"):
        learn(np.zeros(3, np.int64), run_seeds(1, 2), strategy("random"), QParams())


def test_a_diagonal_move_does_not_cut_a_wall_corner():
    """From (1.1, 1.05) a move West ends in cell (0, 0) whenever the noise takes
    y below 1, but its straight path first enters the wall cell (0, 1) (it
    crosses x = 1 while y > 1): walls block the motion, so the robot stays."""
    d = Domain.from_text("rr\n-r")
    r = rng(9)
    ends = [kernels.move(d.wall, 1.1, 1.05, 3, kernels.PATH, r) for _ in range(2000)]
    assert all(e == (1.1, 1.05) for e in ends)
    # the same move from (1.5, 0.5), with nothing in the way, always succeeds
    assert all(kernels.move(d.wall, 1.5, 0.5, 3, kernels.PATH, r) != (1.5, 0.5) for _ in range(200))


def test_kernel_action_count_matches_the_domain():
    """The kernels unroll their action loops over the constant N_ACTIONS: it must be
    the domain's action set (N, E, S, W) and the length of the move tables."""
    from prlib import domain

    assert kernels.N_ACTIONS == len(domain.ACTIONS) == len(domain.MOVES) == len(kernels.DX)
    assert [(int(dx), int(dy)) for dx, dy in zip(kernels.DX, kernels.DY)] == list(domain.MOVES)


def test_a_start_position_stays_inside_its_cell():
    """c + u with u the largest double below 1 rounds to c + 1 for c >= 1; the
    kernels' start position must stay in cell c (found by hypothesis)."""
    u = np.nextafter(1.0, 0.0)
    assert 2.0 + u == 3.0  # the floating-point trap itself
    for c in (0, 1, 2, 17, 23):
        x = kernels.in_cell(c, u)
        assert c <= x < c + 1 and int(x) == c
        assert kernels.in_cell(c, 0.25) == c + 0.25
