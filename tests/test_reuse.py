"""pi-reuse (Table 1), the reuse gain (Definition 4, Eq. 3), PRQ-Learning
(Table 2), the one evaluation (prlib.reuse), the measurement of Fig. 3
(prlib.paper.experiments.sec61_pi_reuse) and the past policies of Fig. 4
(prlib.paper.experiments.sec62_prq).

Expected values come from the paper's rules, computed here by hand: at the h-th
step (h = 1 .. H) of a pi-reuse episode the past policy acts with probability
psi_h = psi nu**(h-1),
the greedy action of the new Q with (1 - psi_h)**2 and a uniform random one
with psi_h (1 - psi_h) (epsilon = 1 - psi_h, Sec. 6.1); PRQ-Learning samples
a policy from the softmax of Eq. 4 and keeps W_k as the running mean of the
gains of the episodes it chose k in.  Statistical checks are 5-sigma with
fixed seeds.
"""
import numba
import numpy as np
import pytest

from prlib import kernels, reuse, streams
from prlib.paper import config
from prlib.paper.config import PRQParams, QParams, Readings, ReuseParams
from prlib.domain import OFFICE, Domain, Task, task
from prlib.exploration import Strategy, q_learning
from prlib.paper.experiments import sec61_pi_reuse, sec62_prq
from prlib.library import PolicyLibrary
from prlib.results import run_seeds

N, E, S, W = 0, 1, 2, 3
OMEGA = "omega"

# One free cell c = (1, 1) walled in, the goal (4, 1) out of reach: every step starts in c.
BOX, BOX_GOAL, C = sec61_pi_reuse.box()
# Two free cells: the start (1, 1) and the goal (2, 1), one step East.
TWO_CELLS = Domain.from_text("----\n-rr-\n----")
TWO_GOAL = Task((2, 1), domain=TWO_CELLS)
# A 4 x 4 room with the goal in a corner: small enough to learn in a few hundred episodes.
ROOM = Domain.from_text("------\n-rrrr-\n-rrrr-\n-rrrr-\n-rrrr-\n------")
ROOM_GOAL = Task((4, 4), domain=ROOM)


def policy(d, a):
    return np.full(d.n_states, a, np.int8)


def greedy_east_Q(d, runs):
    Q = np.zeros((runs, d.n_states, 4))
    Q[:, :, E] = 1.0
    return Q


def random_policies(n, seed=0):
    return np.random.default_rng(seed).integers(0, 4, size=(n, OFFICE.n_states)).astype(np.int8)


def q(**kw):
    return QParams(**kw)


# ------------------------------------------------------------------ pi-reuse, Fig. 3
def test_choice_frequencies_per_step_match_the_three_probabilities():
    """Fig. 3: past N, greedy E, random uniform, so P(N) = psi_h + r/4,
    P(E) = (1 - psi_h)^2 + r/4, P(S) = P(W) = r/4 with r = psi_h (1 - psi_h),
    at every step h of H = 100; and the estimated sources match psi_h,
    (1 - psi_h)^2 and r."""
    n = 3000
    counts = sec61_pi_reuse.measure(ReuseParams(psi=1.0, nu=0.95), 100, run_seeds(11, n))
    psi_h = 0.95 ** np.arange(100)
    r = psi_h * (1 - psi_h)
    p = np.stack([psi_h + r / 4, (1 - psi_h) ** 2 + r / 4, r / 4, r / 4], axis=1)
    assert counts.sum(axis=1).tolist() == [n] * 100
    f = counts / n
    sd = np.sqrt(p * (1 - p) / n)
    assert np.all(np.abs(f - p) <= 5 * sd + 1e-12)
    m = sec61_pi_reuse.Sources(counts, n, psi_h, (1 - psi_h) ** 2, r)
    q_ = p[:, 2] + p[:, 3]  # the two actions only the random source takes
    sd_r = 2 * np.sqrt(q_ * (1 - q_) / n)
    sd_past = np.sqrt(p[:, 0] * (1 - p[:, 0]) / n) + sd_r / 4  # sd(a - b) <= sd(a) + sd(b)
    sd_new = np.sqrt(p[:, 1] * (1 - p[:, 1]) / n) + sd_r / 4
    assert np.all(np.abs(m.random - r) <= 5 * sd_r + 1e-12)
    assert np.all(np.abs(m.past - psi_h) <= 5 * sd_past + 1e-12)
    assert np.all(np.abs(m.new - (1 - psi_h) ** 2) <= 5 * sd_new + 1e-12)
    # h = 0: psi_0 = 1, the past policy always acts.
    assert counts[0].tolist() == [n, 0, 0, 0]


def test_the_measurement_reads_pi_reuse_itself():
    """The actions of the first steps, read from pi_reuse's own Q (horizon h
    against h + 1, same seeds), are the measurement's counts."""
    n = 500
    counts = sec61_pi_reuse.measure(ReuseParams(), 4, run_seeds(3, n))
    Q0 = greedy_east_Q(BOX, n)
    before = Q0[:, C]
    P = sec61_pi_reuse.PROBE
    for h in range(4):
        after = reuse.pi_reuse(policy(BOX, N), BOX_GOAL, ReuseParams(psi=1.0, nu=0.95), runs=n, seed=3,
                               q=q(alpha=P.alpha, gamma=P.gamma, episodes=1, horizon=h + 1), Q0=Q0).Q[:, C]
        assert (after != before).sum(axis=0).tolist() == counts[h].tolist()
        before = after


def test_the_measurement_does_not_depend_on_the_wall_or_gain_reading(monkeypatch):
    """The box never lets a move leave c nor reach the goal: both readings give the same counts
    (which is why the experiment does not read them)."""
    seeds = run_seeds(5, 300)
    a = sec61_pi_reuse.measure(ReuseParams(), 30, seeds)
    real = sec61_pi_reuse.learn
    monkeypatch.setattr(sec61_pi_reuse, "learn", lambda *args, **kw: real(
        *args[:4], Readings(wall="endpoint", gain="h"), *args[5:], **kw))
    assert np.array_equal(sec61_pi_reuse.measure(ReuseParams(), 30, seeds), a)


def test_sources_experiment_reads_psi_nu_horizon_and_runs(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    cfg = config.from_flat({"measure_runs": 50, "horizon": 12, "nu": 0.8})
    res = sec61_pi_reuse.sources(cfg)
    assert res.counts.shape == (12, 4) and res.runs == 50
    assert np.allclose(res.formula_past, 0.8 ** np.arange(12))
    assert sec61_pi_reuse.sources.path(cfg.with_readings(wall="endpoint")) == sec61_pi_reuse.sources.path(cfg)
    assert sec61_pi_reuse.sources.path(config.from_flat({"measure_runs": 51, "horizon": 12, "nu": 0.8})) \
        != sec61_pi_reuse.sources.path(cfg)


def test_probabilities_formula():
    p = reuse.pi_reuse_probabilities(ReuseParams(psi=0.8, nu=0.9), horizon=5)
    psi_h = 0.8 * 0.9 ** np.arange(5)
    assert np.allclose(p["past"], psi_h)
    assert np.allclose(p["new"], (1 - psi_h) ** 2)
    assert np.allclose(p["random"], psi_h * (1 - psi_h))
    assert np.allclose(p["past"] + p["new"] + p["random"], 1.0)


@pytest.mark.parametrize("eps", [0.0, 0.3, 0.7, 1.0])
def test_psi_0_is_egreedy_bit_identical(eps):
    """With psi = 0 no past-policy draw is made: the same streams as
    Q-learning with an epsilon-greedy rule of the same fixed epsilon."""
    past = random_policies(1)[0]
    a = reuse.pi_reuse(past, OMEGA, ReuseParams(psi=0.0, nu=0.95), eps=eps, runs=3, seed=5,
                       q=q(episodes=60))
    b = q_learning(OMEGA, Strategy("egreedy", kernels.EGREEDY, eps0=eps), runs=3, seed=5,
                   q=q(episodes=60))
    assert np.array_equal(a.gains, b.gains) and np.array_equal(a.steps, b.steps)
    assert np.array_equal(a.Q, b.Q)


def test_psi_0_with_eps_from_psi_is_1_greedy_statistically():
    """psi = 0 and epsilon = 1 - psi_h = 1: always greedy.  Its Q is that of
    a fully greedy run up to random tie-breaking: compare per-run mean gains
    on a small room, 5 standard errors."""
    a = reuse.pi_reuse(policy(ROOM, N), ROOM_GOAL, ReuseParams(psi=0.0), runs=40, seed=1,
                       q=q(episodes=100)).W
    b = q_learning(ROOM_GOAL, "1-greedy", runs=40, seed=2, q=q(episodes=100)).W
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    assert abs(a.mean() - b.mean()) <= 5 * se


def test_psi_1_nu_1_follows_the_past_policy_exactly():
    """psi_h = 1 at every step: only the past policy's action N is ever taken.
    Each step updates Q(c, N) <- (1 - alpha) Q(c, N) + alpha gamma max Q(c, .)
    with max Q(c, .) = Q(c, E) = 1 untouched, so after H steps
    Q(c, N) = gamma (1 - (1 - alpha)^H)."""
    H, alpha, gamma = 37, 0.1, 0.95
    res = reuse.pi_reuse(policy(BOX, N), BOX_GOAL, ReuseParams(psi=1.0, nu=1.0), runs=20, seed=2,
                         q=q(episodes=1, horizon=H, alpha=alpha, gamma=gamma), Q0=greedy_east_Q(BOX, 20))
    assert np.allclose(res.Q[:, C, N], gamma * (1 - (1 - alpha) ** H), rtol=1e-12)
    assert np.all(res.Q[:, C, E] == 1.0) and np.all(res.Q[:, C, S:] == 0.0)
    assert np.all(res.steps == H)


def test_psi_1_nu_1_ignores_the_new_q():
    """Following the past policy only, the gains cannot depend on Q."""
    past = random_policies(1, seed=4)[0]
    Q0 = np.random.default_rng(1).random((4, OFFICE.n_states, 4))
    kw = dict(runs=4, seed=9, q=q(alpha=0.0, episodes=200))
    a = reuse.pi_reuse(past, OMEGA, ReuseParams(psi=1.0, nu=1.0), **kw)
    b = reuse.pi_reuse(past, OMEGA, ReuseParams(psi=1.0, nu=1.0), Q0=Q0, **kw)
    assert np.array_equal(a.gains, b.gains) and np.array_equal(a.steps, b.steps)
    assert np.array_equal(b.Q, Q0)  # alpha = 0: Q never changes


def test_evaluate_policies_and_q_tables():
    """On two cells, East reaches the goal, West never does (it moves x by
    -1 + U(-0.2, 0.2), never to x >= 2): gain exactly 0.  Following a Q whose
    arg max is East equals following East."""
    s = TWO_GOAL.state
    pols = np.stack([policy(TWO_CELLS, W)] * 4 + [policy(TWO_CELLS, E)] * 4)
    g = reuse.evaluate(pols, s, run_seeds(1, 8), 500, domain=TWO_CELLS)
    assert g.shape == (8, 500)
    assert np.all(g[:4] == 0.0) and g[4:].mean() > 0.8
    gq = reuse.evaluate(greedy_east_Q(TWO_CELLS, 4), s, run_seeds(2, 4), 500, domain=TWO_CELLS)
    se = np.hypot(g[4:].std(ddof=1), gq.std(ddof=1)) / np.sqrt(2000)
    assert abs(gq.mean() - g[4:].mean()) <= 5 * se
    west = np.zeros((2, TWO_CELLS.n_states, 4)) + [0, 0, 0, 1]
    assert np.all(reuse.evaluate(west, s, run_seeds(3, 2), 100, domain=TWO_CELLS) == 0.0)


def test_evaluate_never_learns():
    """evaluate is alpha = 0: the same seeds give the same gains whatever Q's values beyond
    its arg max (a learning run would diverge)."""
    s = TWO_GOAL.state
    Q1 = greedy_east_Q(TWO_CELLS, 3)
    Q2 = 5 * Q1 + 0.1
    a = reuse.evaluate(Q1, s, run_seeds(4, 3), 300, domain=TWO_CELLS)
    b = reuse.evaluate(Q2, s, run_seeds(4, 3), 300, domain=TWO_CELLS)
    assert np.array_equal(a, b)


def test_most_useful_policy_picks_the_larger_reuse_gain():
    """Eq. 3 on two cells: reusing East (straight to the goal) beats North."""
    k, Wi = reuse.most_useful_policy([policy(TWO_CELLS, N), policy(TWO_CELLS, E)], TWO_GOAL,
                                     runs=3, q=q(episodes=30), seed=1)
    assert k == 1 and Wi[1] > Wi[0]


# ------------------------------------------------------------------ PRQ-Learning
def test_tau_0_choice_is_uniform():
    """tau = 0 for ever: P = 1/(n+1) for every policy, and the choices
    pass a chi-square test (4 degrees of freedom, 5-sigma-like bound)."""
    res = reuse.prq_learning(OMEGA, random_policies(4), runs=4, seed=3, q=q(episodes=500),
                             prq_params=PRQParams(tau0=0.0, dtau=0.0))
    assert np.allclose(res.extra["P_trace"], 0.2, rtol=0, atol=1e-15)
    counts = np.bincount(res.extra["chosen"].ravel(), minlength=5)
    n = counts.sum()
    chi2 = ((counts - n / 5) ** 2 / (n / 5)).sum()
    assert chi2 < 35.0  # P(chi2_4 > 35) ~ 5e-7


def test_p_sums_to_1_and_is_the_softmax_of_the_previous_w():
    """Eq. 4: episode k is chosen with P = softmax(tau_k W) of W after
    episode k - 1 (all 0 before the first), tau_k = tau0 + k dtau."""
    tau0, dtau = 0.5, 0.05
    res = reuse.prq_learning(OMEGA, random_policies(3), runs=3, seed=8, q=q(episodes=300),
                             prq_params=PRQParams(tau0=tau0, dtau=dtau))
    P, Wt = res.extra["P_trace"], res.extra["W_trace"]
    assert np.allclose(P.sum(axis=2), 1.0, rtol=0, atol=1e-12)
    W_before = np.concatenate([np.zeros_like(Wt[:, :1]), Wt[:, :-1]], axis=1)
    tau = tau0 + dtau * np.arange(300)[None, :, None]
    e = np.exp(tau * W_before)
    assert np.allclose(P, e / e.sum(axis=2, keepdims=True), rtol=1e-10, atol=1e-14)


def test_w_is_the_running_mean_of_the_chosen_episodes_gains():
    """Table 2: W_k <- (W_k U_k + R) / (U_k + 1): after each episode W_k is the
    mean gain of the episodes so far in which policy k was chosen (0 if none)."""
    res = reuse.prq_learning(OMEGA, random_policies(3, seed=2), runs=3, seed=4, q=q(episodes=400))
    g, ch, Wt = res.gains, res.extra["chosen"], res.extra["W_trace"]
    for r in range(3):
        for k in range(4):
            picked = (ch[r] == k).astype(float)
            n = np.cumsum(picked)
            expect = np.where(n > 0, np.cumsum(picked * g[r]) / np.maximum(n, 1), 0.0)
            assert np.allclose(Wt[r, :, k], expect, rtol=1e-12, atol=1e-15)
            assert res.extra["U_final"][r, k] == n[-1]
    assert np.array_equal(res.extra["W_final"], Wt[:, -1])


def test_an_empty_library_is_greedy_q_learning():
    """No past policy: Pi_Omega every episode, fully greedy; its gains match
    1-greedy Q-learning from scratch statistically (the streams differ by the
    policy draw), and W_0 is the running mean of all gains."""
    for empty in ([], PolicyLibrary(ROOM)):
        res = reuse.prq_learning(ROOM_GOAL, empty, runs=40, seed=6, q=q(episodes=100))
        assert np.all(res.extra["chosen"] == 0) and res.extra["W_trace"].shape == (40, 100, 1)
        assert np.allclose(res.extra["W_final"][:, 0], res.gains.mean(axis=1))
    b = q_learning(ROOM_GOAL, "1-greedy", runs=40, seed=7, q=q(episodes=100)).W
    a = res.W
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    assert abs(a.mean() - b.mean()) <= 5 * se


def test_the_first_k_episodes_do_not_depend_on_K():
    """What Fig. 5's checkpoints rely on: a run of K = 120 is the first 120
    episodes of a run of K = 300 with the same seed."""
    lib = random_policies(2, seed=5)
    a = reuse.prq_learning(OMEGA, lib, runs=2, seed=1, q=q(episodes=120))
    b = reuse.prq_learning(OMEGA, lib, runs=2, seed=1, q=q(episodes=300))
    assert np.array_equal(a.gains, b.gains[:, :120])
    assert np.array_equal(a.extra["W_trace"], b.extra["W_trace"][:, :120])


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_determinism_same_seed_and_threads():
    lib = random_policies(3, seed=6)
    runs = [reuse.prq_learning(OMEGA, lib, runs=4, seed=2, q=q(episodes=150), n_threads=t)
            for t in (1, 2, 2)]
    for r in runs[1:]:
        assert np.array_equal(r.gains, runs[0].gains) and np.array_equal(r.Q, runs[0].Q)
        assert np.array_equal(r.extra["P_trace"], runs[0].extra["P_trace"])
    assert not np.array_equal(reuse.prq_learning(OMEGA, lib, runs=4, seed=3, q=q(episodes=150)).gains,
                              runs[0].gains)
    p = [reuse.pi_reuse(lib[0], OMEGA, runs=4, seed=2, q=q(episodes=100), n_threads=t) for t in (1, 2)]
    assert np.array_equal(p[0].gains, p[1].gains) and np.array_equal(p[0].Q, p[1].Q)


def within_binomial(k, n, p, sigmas=5.0):
    return abs(k - n * p) <= sigmas * np.sqrt(n * p * (1 - p)) + 1e-9


def two_cells_reach_probabilities(first_action=None, n=1_000_000, seed=0):
    """P(each action reaches the goal (2, 1) of TWO_CELLS in one move), by Monte
    Carlo of the paper's dynamics (Sec. 6), from a uniform point of the start
    cell (1, 1), or from where ``first_action`` (one move from that point,
    never reaching the goal) leaves the robot.  On this map the only free
    cells are the start and its neighbour the goal, so a move is blocked
    exactly when it ends in a wall cell or off the map."""
    rng = np.random.default_rng(seed)
    dx, dy = np.array([0.0, 1.0, 0.0, -1.0]), np.array([-1.0, 0.0, 1.0, 0.0])

    def move(x, y, a):
        nx = x + dx[a] + rng.uniform(-0.2, 0.2, len(x))
        ny = y + dy[a] + rng.uniform(-0.2, 0.2, len(x))
        free = (np.floor(ny) == 1) & ((np.floor(nx) == 1) | (np.floor(nx) == 2))
        return np.where(free, nx, x), np.where(free, ny, y)

    x, y = 1 + rng.random(n), 1 + rng.random(n)
    if first_action is not None:
        x, y = move(x, y, first_action)
        assert not np.any((np.floor(x) == 2) & (np.floor(y) == 1))
    return np.array([np.mean(np.floor(move(x, y, a)[0]) == 2) for a in range(4)])


@pytest.mark.parametrize("psi,nu,H,past", [(0.3, 0.95, 1, E), (1.0, 0.3, 2, W)])
def test_prq_reuse_episodes_use_epsilon_1_minus_psi_h(psi, nu, H, past):
    """Table 2: an episode that picks a past policy is a pi-reuse episode with
    epsilon = 1 - psi_h (Sec. 6.1): at step h the past action w.p. psi_h, the
    greedy action w.p. (1 - psi_h)**2, a uniform one w.p. psi_h (1 - psi_h).

    TWO_CELLS, tau = 0 (each policy chosen w.p. 1/2) and a library of one
    policy.  Only E reaches the goal in one move (w.p. ~0.81; N, S ~0.0025),
    so Q learns E as its one greedy action within a few episodes.  We count
    the goals reached on the last step of the episodes that chose the past
    policy (chosen == 1, after a burn-in):
    * H = 1, psi_0 = 0.3, past E: P(E) = 0.3 + 0.7 (0.7 + 0.3/4);
    * H = 2, psi = 1, nu = 0.3, past W: step 0 is W (never reaches); at
      step 1 psi_1 = 0.3, P(E) = 0.7 (0.7 + 0.3/4) from where W left it.
    Plain greedy (P(E) = 1 - psi_h or 1), epsilon = 1 - psi (= 0 in the
    second case) and epsilon = psi_h predict other frequencies."""
    runs, K, burn_in = 200, 150, 30
    res = reuse.prq_learning(TWO_GOAL, [policy(TWO_CELLS, past)], runs=runs, seed=12,
                             q=q(episodes=K, horizon=H), reuse=ReuseParams(psi=psi, nu=nu),
                             prq_params=PRQParams(tau0=0.0, dtau=0.0), trace=False)
    s = TWO_CELLS.state((1, 1))
    assert np.all(res.Q[:, s].argmax(axis=1) == E)  # E is the greedy action of every run
    reuse_ep = res.extra["chosen"][:, burn_in:] == 1
    g, steps = res.gains[:, burn_in:][reuse_ep], res.steps[:, burn_in:][reuse_ep]
    n = len(g)
    assert n > 0.4 * runs * (K - burn_in)  # about half the episodes reuse the past policy
    reached = int(np.sum((g > 0) & (steps == H)))
    assert np.sum(g > 0) == reached  # with past W, step 0 never reaches the goal
    qr = two_cells_reach_probabilities(None if H == 1 else past)
    psi_h = psi * nu ** (H - 1)

    def p_reach(eps):  # past w.p. psi_h, else greedy (E) w.p. eps, else uniform
        p = (1 - psi_h) * np.full(4, (1 - eps) / 4)
        p[E] += (1 - psi_h) * eps
        p[past] += psi_h
        return p @ qr

    assert within_binomial(reached, n, p_reach(1 - psi_h)), reached / n
    for wrong in (1.0, 1 - psi, psi_h):  # greedy, psi instead of psi_h, the other convention
        if abs(wrong - (1 - psi_h)) > 0.1:
            assert not within_binomial(reached, n, p_reach(wrong)), wrong


# ------------------------------------------------------------------ Eq. 4's arg max reading
def choose(choice, W, tau, rng):
    """Eq. 4's choice (SAMPLE or ARGMAX) with tau from the gains W."""
    return kernels.choose_rule(W, np.zeros_like(W), choice, 0.0, 0, tau, rng)


def test_argmax_choice_ties_are_uniform_and_a_unique_max_always_wins():
    """kernels.choose_rule with ARGMAX (Eq. 4's arg max): with W = (0.1, 0.3, 0.3, 0.2, 0.3) the softmax's largest
    entries are the three 0.3's, each taken w.p. 1/3 (binomial, 5 sigma), never another;
    a unique largest W is always taken, whatever tau > 0."""
    rng = np.array([12345], np.uint64)
    Wt = np.array([0.1, 0.3, 0.3, 0.2, 0.3])
    n = 30000
    picks = np.array([choose(kernels.ARGMAX, Wt, 2.0, rng) for _ in range(n)])
    counts = np.bincount(picks, minlength=5)
    assert counts[0] == counts[3] == 0
    assert all(within_binomial(counts[j], n, 1 / 3) for j in (1, 2, 4)), counts
    for tau in (1e-6, 0.05, 3.0, 100.0):
        assert all(choose(kernels.ARGMAX, np.array([0.2, 0.1, 0.25, 0.0]), tau, rng) == 2
                   for _ in range(200))
    # tau = 0: every P equal, a tie of all: uniform over the four
    zero = np.bincount([choose(kernels.ARGMAX, np.array([0.2, 0.1, 0.25, 0.0]), 0.0, rng)
                        for _ in range(n)], minlength=4)
    assert all(within_binomial(c, n, 1 / 4) for c in zero), zero


def test_sample_choice_draws_from_the_softmax():
    """kernels.choose_rule with SAMPLE draws j w.p. exp(tau W_j) / sum_p exp(tau W_p) (5 sigma)."""
    rng = np.array([777], np.uint64)
    Wt, tau, n = np.array([0.0, 0.5, 1.0]), 2.0, 40000
    p = np.exp(tau * Wt) / np.exp(tau * Wt).sum()
    counts = np.bincount([choose(kernels.SAMPLE, Wt, tau, rng) for _ in range(n)], minlength=3)
    assert all(within_binomial(counts[j], n, p[j]) for j in range(3)), counts


def test_prq_argmax_reading_always_takes_a_largest_p():
    """eq4 = "argmax" in PRQ-Learning: every episode's chosen policy has the largest P it was
    chosen with, and the first episode (all W = 0, a tie of all) is uniform over the runs."""
    runs = 400
    res = reuse.prq_learning(OMEGA, random_policies(3, seed=9), runs=runs, seed=5, q=q(episodes=60),
                             readings=Readings(eq4="argmax"))
    P, ch = res.extra["P_trace"], res.extra["chosen"]
    taken = np.take_along_axis(P, ch[:, :, None], axis=2)[:, :, 0]
    assert np.all(taken == P.max(axis=2))
    first = np.bincount(ch[:, 0], minlength=4)
    assert all(within_binomial(c, runs, 1 / 4) for c in first), first


# ------------------------------------------------------------------ greedy W_Omega window
def exponential_window(g, w):
    """W_0 by hand: the mean of the first w gains, then each later gain weighs 1/w and every
    earlier value is multiplied by (1 - 1/w): W_n = (1 - 1/w)^(n - w) mean(g_1..g_w)
    + sum_{j = w+1}^{n} (1/w) (1 - 1/w)^(n - j) g_j (closed form, not the recurrence)."""
    g = np.asarray(g, dtype=float)
    out = np.zeros(len(g))
    for n in range(1, len(g) + 1):
        if n <= w:
            out[n - 1] = g[:n].mean()
        else:
            j = np.arange(w + 1, n + 1)
            out[n - 1] = (1 - 1 / w) ** (n - w) * g[:w].mean() + ((1 / w) * (1 - 1 / w) ** (n - j) * g[j - 1]).sum()
    return out


def test_greedy_w_omega_is_a_running_then_exponential_mean():
    """w_omega = "greedy": with an empty library every episode is Pi_Omega's, and W_0 after
    episode n is the mean of the first n gains up to w_window, then an exponential mean with
    weight 1/w_window on the newest gain (exponential_window, derived by hand from each
    episode's reported gain).  Two cells, the goal one step East: a gain is 1 when the first
    move reaches it, 0.95^(h-1) when the h-th does, so the gains vary and the two means part.
    Under Table 2's reading the same episodes give the plain running mean."""
    w = 7
    res = reuse.prq_learning(TWO_GOAL, [], runs=3, seed=2, q=q(episodes=60),
                             readings=Readings(w_omega="greedy", w_window=w))
    g = res.gains
    assert len(np.unique(g)) > 1 and np.all(g > 0)  # every episode reaches the goal, not all on step 1
    for r in range(3):
        assert np.allclose(res.extra["W_trace"][r, :, 0], exponential_window(g[r], w), rtol=1e-12, atol=1e-15)
    run = reuse.prq_learning(TWO_GOAL, [], runs=3, seed=2, q=q(episodes=60), readings=Readings())
    assert np.array_equal(run.gains, g)  # the reading does not change an empty library's episodes
    assert np.allclose(run.extra["W_trace"][:, :, 0], np.cumsum(g, axis=1) / np.arange(1, 61))
    assert not np.allclose(run.extra["W_trace"][:, -1, 0], res.extra["W_trace"][:, -1, 0])


def test_greedy_w_omega_window_leaves_the_library_running_means():
    """The window applies to W_0 only: the library policies' W stay Table 2's running means."""
    res = reuse.prq_learning(OMEGA, random_policies(2, seed=3), runs=2, seed=4, q=q(episodes=300),
                             readings=Readings(w_omega="greedy", w_window=5))
    g, ch, Wt = res.gains, res.extra["chosen"], res.extra["W_trace"]
    for r in range(2):
        for k in (1, 2):
            picked = (ch[r] == k).astype(float)
            n = np.cumsum(picked)
            assert np.allclose(Wt[r, :, k], np.where(n > 0, np.cumsum(picked * g[r]) / np.maximum(n, 1), 0.0))
        sel = ch[r] == 0
        assert np.allclose(Wt[r, sel, 0], exponential_window(g[r, sel], 5))


# ------------------------------------------------------------------ the past policies
SMALL = {"runs": 2, "episodes": 50, "past_episodes": 300, "past_runs": 2, "past_eval_episodes": 100,
         "past_check_episodes": 400, "past_check_runs": 2, "greedy_eval_episodes": 20,
         "checkpoints": [10, 30, 100], "lockin_runs": 3}


def test_past_policies_are_cached_and_keyed_by_what_they_read(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    cfg = config.from_flat(SMALL)
    a = sec62_prq.past(cfg)
    assert len(list(tmp_path.glob("sec62-past-*.npz"))) == 1
    assert a.policies.shape == (5, OFFICE.n_states) and a.run_gains.shape == (5, 2)
    assert a.goals.tolist() == [[15, 2], [3, 2], [3, 18], [20, 18], [20, 2]]
    assert np.all((0 <= a.gain) & (a.gain <= 1)) and np.all(a.gain_se > 0)
    # the kept policy is the best of the runs' on the choice episodes
    assert np.all(a.run_gains.max(axis=1) >= a.run_gains.min(axis=1))
    b = sec62_prq.past(cfg)  # from the file
    assert all(np.array_equal(x, y) for x, y in zip(a.arrays().values(), b.arrays().values()))
    # a setting it reads makes another file; one it does not read (eq4, K) does not
    sec62_prq.past(config.from_flat({**SMALL, "past_eval_episodes": 101}))
    assert len(list(tmp_path.glob("sec62-past-*.npz"))) == 2
    assert sec62_prq.past.path(config.from_flat({**SMALL, "episodes": 70}).with_readings(eq4="argmax")) \
        == sec62_prq.past.path(cfg)


def test_prq_experiments_share_the_l3_runs(tmp_path, monkeypatch):
    """Fig. 5's checkpoints rerun Fig. 4's L3 seeds (the experiment checks their gains agree);
    the lock-in runs have a stream of their own; the libraries are the paper's."""
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    cfg = config.from_flat(SMALL)
    r = sec62_prq.prq(cfg)
    assert r.members.tolist() == [[2, 3, 4, 0], [1, 2, 3, 4], [2, 3, 4, 5]]
    assert r.gains.shape == (3, 2, 50) and r.traces("L1")[0].shape == (2, 50, 4)
    assert r.labels("L3") == ["Π_Ω", "Π₂", "Π₃", "Π₄", "Π₅"]
    ck = sec62_prq.checkpoints(cfg)
    assert ck.episodes.tolist() == [10, 30] and ck.gain.shape == (2, 2)  # 100 > K is dropped
    with streams.recording() as names:
        lk = sec62_prq.lockin(cfg)
    assert lk.P_final.shape == (3, 5) and np.allclose(lk.P_final.sum(axis=1), 1.0)
    assert "sec62/lockin/L3" in names and not any(n.startswith("sec62/prq/") for n in names)
    with pytest.raises(ValueError, match="library"):
        r.of("L4")


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("make, param", [
    (lambda: ReuseParams(psi=-0.1), "psi"), (lambda: ReuseParams(psi=1.5), "psi"),
    (lambda: ReuseParams(nu=1.01), "nu"), (lambda: ReuseParams(nu=-1), "nu"),
    (lambda: QParams(alpha=2), "alpha"), (lambda: PRQParams(tau0=-1.0), "tau0"),
    (lambda: PRQParams(dtau=-0.05), "dtau"),
])
def test_bad_parameters_name_the_parameter(make, param):
    with pytest.raises(ValueError, match=param):
        make()


@pytest.mark.parametrize("kw, param", [({"eps": 2.0}, "eps"), ({"runs": 0}, "runs")])
def test_pi_reuse_bad_input_names_the_parameter(kw, param):
    with pytest.raises(ValueError, match=param):
        reuse.pi_reuse(policy(OFFICE, N), OMEGA, q=q(episodes=2), **kw)


def test_pi_reuse_rejects_a_policy_of_another_shape():
    with pytest.raises(ValueError, match="past_policy"):
        reuse.pi_reuse(np.zeros(100, np.int8), OMEGA, q=q(episodes=2))
    with pytest.raises(ValueError, match="past_policy"):
        reuse.pi_reuse(np.full(OFFICE.n_states, 4), OMEGA, q=q(episodes=2))


def test_prq_rejects_library_policies_that_do_not_fit():
    good = random_policies(2)
    with pytest.raises(ValueError, match=r"library\[1\]"):
        reuse.prq_learning(OMEGA, [good[0], good[1][:-1]], q=q(episodes=2))
    with pytest.raises(ValueError, match=r"library\[0\]"):
        reuse.prq_learning(OMEGA, [np.full(OFFICE.n_states, 9)], q=q(episodes=2))
    # A library of another map: the task is read on the library's map, where the office's
    # goal is no free cell; with the office given, the library is the one that does not fit.
    with pytest.raises(ValueError, match="on the map 'custom' is not a free cell"):
        reuse.prq_learning(OMEGA, PolicyLibrary(ROOM, [policy(ROOM, N)], [(4, 4)]), q=q(episodes=2))
    with pytest.raises(ValueError, match="library"):
        reuse.prq_learning(OMEGA, PolicyLibrary(ROOM, [policy(ROOM, N)], [(4, 4)]), q=q(episodes=2),
                           domain=OFFICE)
    with pytest.raises(ValueError, match="libraries"):
        reuse.prq(np.full(2, task(OMEGA).state), np.zeros(2), np.full((2, 1, OFFICE.n_states), 7),
                  np.ones(2), QParams(episodes=2))


def test_an_empty_library_where_one_is_needed():
    with pytest.raises(ValueError, match="library"):
        reuse.most_useful_policy([], OMEGA, q=q(episodes=2))
    with pytest.raises(ValueError, match="policies"):
        reuse.evaluate(np.zeros((0, OFFICE.n_states), np.int8), task(OMEGA).state, run_seeds(0, 1), 5)


def test_evaluate_rejects_bad_input():
    with pytest.raises(ValueError, match="policies"):
        reuse.evaluate(np.zeros((2, 10, 4)), task(OMEGA).state, run_seeds(0, 2), 5)
    with pytest.raises(ValueError, match="episodes"):
        reuse.evaluate(random_policies(1), task(OMEGA).state, run_seeds(0, 1), 0)
