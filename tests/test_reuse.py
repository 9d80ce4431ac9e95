"""pi-reuse (Table 1), the reuse gain (Definition 4, Eq. 3), PRQ-Learning
(Table 2) and the past policies of Fig. 4 (prlib.reuse).

Expected values come from the paper's rules, computed here by hand: at step h
of a pi-reuse episode the past policy acts with probability psi_h = psi nu**h,
the greedy action of the new Q with (1 - psi_h)**2 and a uniform random one
with psi_h (1 - psi_h) (epsilon = 1 - psi_h, Sec. 6.1); PRQ-Learning samples
a policy from the softmax of Eq. 4 and keeps W_k as the running mean of the
gains of the episodes it chose k in.  Statistical checks are 5-sigma with
fixed seeds.
"""
import numba
import numpy as np
import pytest

from prlib import kernels, reuse
from prlib.domain import OFFICE, Domain, Task, task
from prlib.exploration import Strategy, q_learning
from prlib.library import PolicyLibrary

N, E, S, W = 0, 1, 2, 3
OMEGA = "omega"

# One free cell c = (1, 1) walled in, the goal (4, 1) out of reach: every step starts in c.
BOX = Domain.from_text(reuse.SOURCE_MAP)
BOX_GOAL = Task((4, 1), domain=BOX)
C = BOX.state((1, 1))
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


# ------------------------------------------------------------------ pi-reuse
def test_choice_frequencies_per_step_match_the_three_probabilities():
    """Fig. 3: past N, greedy E, random uniform, so P(N) = psi_h + r/4,
    P(E) = (1 - psi_h)^2 + r/4, P(S) = P(W) = r/4 with r = psi_h (1 - psi_h),
    at every step h of H = 100; and the estimated sources match psi_h,
    (1 - psi_h)^2 and r."""
    n = 3000
    m = reuse.measure_pi_reuse_sources(psi=1.0, nu=0.95, horizon=100, runs=n, seed=11)
    psi_h = 0.95 ** np.arange(100)
    r = psi_h * (1 - psi_h)
    p = np.stack([psi_h + r / 4, (1 - psi_h) ** 2 + r / 4, r / 4, r / 4], axis=1)
    assert m["counts"].sum(axis=1).tolist() == [n] * 100
    sd = np.sqrt(p * (1 - p) / n)
    assert np.all(np.abs(m["freq"] - p) <= 5 * sd + 1e-12)
    q = p[:, 2] + p[:, 3]  # the two actions only the random source takes
    sd_r = 2 * np.sqrt(q * (1 - q) / n)
    sd_past = np.sqrt(p[:, 0] * (1 - p[:, 0]) / n) + sd_r / 4  # sd(a - b) <= sd(a) + sd(b)
    sd_new = np.sqrt(p[:, 1] * (1 - p[:, 1]) / n) + sd_r / 4
    assert np.all(np.abs(m["random"] - r) <= 5 * sd_r + 1e-12)
    assert np.all(np.abs(m["past"] - psi_h) <= 5 * sd_past + 1e-12)
    assert np.all(np.abs(m["new"] - (1 - psi_h) ** 2) <= 5 * sd_new + 1e-12)
    # h = 0: psi_0 = 1, the past policy always acts.
    assert m["counts"][0].tolist() == [n, 0, 0, 0]


def test_the_measurement_reads_pi_reuse_itself():
    """The actions of the first steps, read from pi_reuse's own Q (horizon h
    against h + 1, same seed), are the measurement's counts."""
    n = 500
    m = reuse.measure_pi_reuse_sources(horizon=4, runs=n, seed=3)
    past = policy(BOX, N)
    Q0 = greedy_east_Q(BOX, n)
    before = Q0[:, C]
    for h in range(4):
        after = reuse.pi_reuse(past, BOX_GOAL, psi=1.0, nu=0.95, runs=n, seed=3, episodes=1,
                               horizon=h + 1, alpha=1e-3, Q0=Q0).Q[:, C]
        assert (after != before).sum(axis=0).tolist() == m["counts"][h].tolist()
        before = after


def test_probabilities_formula():
    p = reuse.pi_reuse_probabilities(psi=0.8, nu=0.9, horizon=5)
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
    a = reuse.pi_reuse(past, OMEGA, psi=0.0, nu=0.95, eps=eps, runs=3, seed=5, episodes=60)
    b = q_learning(OMEGA, Strategy("egreedy", kernels.EGREEDY, eps0=eps), runs=3, seed=5,
                   episodes=60)
    assert np.array_equal(a.gains, b.gains) and np.array_equal(a.steps, b.steps)
    assert np.array_equal(a.Q, b.Q)


def test_psi_0_with_eps_from_psi_is_1_greedy_statistically():
    """psi = 0 and epsilon = 1 - psi_h = 1: always greedy.  Its Q is that of
    a fully greedy run up to random tie-breaking: compare per-run mean gains
    on a small room, 5 standard errors."""
    a = reuse.pi_reuse(policy(ROOM, N), ROOM_GOAL, psi=0.0, runs=40, seed=1, episodes=100).W
    b = q_learning(ROOM_GOAL, "1-greedy", runs=40, seed=2, episodes=100).W
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    assert abs(a.mean() - b.mean()) <= 5 * se


def test_psi_1_nu_1_follows_the_past_policy_exactly():
    """psi_h = 1 at every step: only the past policy's action N is ever taken.
    Each step updates Q(c, N) <- (1 - alpha) Q(c, N) + alpha gamma max Q(c, .)
    with max Q(c, .) = Q(c, E) = 1 untouched, so after H steps
    Q(c, N) = gamma (1 - (1 - alpha)^H)."""
    H, alpha, gamma = 37, 0.1, 0.95
    res = reuse.pi_reuse(policy(BOX, N), BOX_GOAL, psi=1.0, nu=1.0, runs=20, seed=2,
                         episodes=1, horizon=H, alpha=alpha, gamma=gamma,
                         Q0=greedy_east_Q(BOX, 20))
    assert np.allclose(res.Q[:, C, N], gamma * (1 - (1 - alpha) ** H), rtol=1e-12)
    assert np.all(res.Q[:, C, E] == 1.0) and np.all(res.Q[:, C, S:] == 0.0)
    assert np.all(res.steps == H)


def test_psi_1_nu_1_ignores_the_new_q():
    """Following the past policy only, the gains cannot depend on Q."""
    past = random_policies(1, seed=4)[0]
    Q0 = np.random.default_rng(1).random((4, OFFICE.n_states, 4))
    a = reuse.pi_reuse(past, OMEGA, psi=1.0, nu=1.0, alpha=0.0, runs=4, seed=9, episodes=200)
    b = reuse.pi_reuse(past, OMEGA, psi=1.0, nu=1.0, alpha=0.0, runs=4, seed=9, episodes=200, Q0=Q0)
    assert np.array_equal(a.gains, b.gains) and np.array_equal(a.steps, b.steps)
    assert np.array_equal(b.Q, Q0)  # alpha = 0: Q never changes


def test_evaluate_policies_and_greedy_gain():
    """On two cells, East reaches the goal, West never does (it moves x by
    -1 + U(-0.2, 0.2), never to x >= 2): gain exactly 0.  The greedy gain of
    a Q whose arg max is East equals following East."""
    ev = reuse.evaluate_policies([policy(TWO_CELLS, W), policy(TWO_CELLS, E)], TWO_GOAL,
                                 runs=4, episodes=500, seed=1)
    assert ev["gains"].shape == (2, 2000)
    assert ev["mean"][0] == 0.0 and ev["mean"][1] > 0.8
    assert np.allclose(ev["mean"], ev["gains"].mean(axis=1))
    g = reuse.greedy_gain(greedy_east_Q(TWO_CELLS, 4), TWO_GOAL, episodes=500, seed=1)
    assert g.shape == (4,)
    assert abs(g.mean() - ev["mean"][1]) <= 5 * np.hypot(ev["se"][1], ev["se"][1])
    assert np.all(reuse.greedy_gain(np.zeros((2, TWO_CELLS.n_states, 4)) + [0, 0, 0, 1],
                                    TWO_GOAL, episodes=100) == 0.0)


def test_most_useful_policy_picks_the_larger_reuse_gain():
    """Eq. 3 on two cells: reusing East (straight to the goal) beats North."""
    k, Wi = reuse.most_useful_policy([policy(TWO_CELLS, N), policy(TWO_CELLS, E)], TWO_GOAL,
                                     runs=3, episodes=30, seed=1)
    assert k == 1 and Wi[1] > Wi[0]


# ------------------------------------------------------------------ PRQ-Learning
def test_tau_0_choice_is_uniform():
    """tau = 0 for ever: P = 1/(n+1) for every policy, and the choices
    pass a chi-square test (4 degrees of freedom, 5-sigma-like bound)."""
    res = reuse.prq_learning(OMEGA, random_policies(4), tau0=0.0, dtau=0.0, runs=4, seed=3,
                             episodes=500)
    assert np.allclose(res.extra["P_trace"], 0.2, rtol=0, atol=1e-15)
    counts = np.bincount(res.extra["chosen"].ravel(), minlength=5)
    n = counts.sum()
    chi2 = ((counts - n / 5) ** 2 / (n / 5)).sum()
    assert chi2 < 35.0  # P(chi2_4 > 35) ~ 5e-7


def test_p_sums_to_1_and_is_the_softmax_of_the_previous_w():
    """Eq. 4: episode k is chosen with P = softmax(tau_k W) of W after
    episode k - 1 (all 0 before the first), tau_k = tau0 + k dtau."""
    tau0, dtau = 0.5, 0.05
    res = reuse.prq_learning(OMEGA, random_policies(3), tau0=tau0, dtau=dtau, runs=3, seed=8,
                             episodes=300)
    P, Wt = res.extra["P_trace"], res.extra["W_trace"]
    assert np.allclose(P.sum(axis=2), 1.0, rtol=0, atol=1e-12)
    W_before = np.concatenate([np.zeros_like(Wt[:, :1]), Wt[:, :-1]], axis=1)
    tau = tau0 + dtau * np.arange(300)[None, :, None]
    e = np.exp(tau * W_before)
    assert np.allclose(P, e / e.sum(axis=2, keepdims=True), rtol=1e-10, atol=1e-14)


def test_w_is_the_running_mean_of_the_chosen_episodes_gains():
    """Table 2: W_k <- (W_k U_k + R) / (U_k + 1): after each episode W_k is the
    mean gain of the episodes so far in which policy k was chosen (0 if none)."""
    res = reuse.prq_learning(OMEGA, random_policies(3, seed=2), runs=3, seed=4, episodes=400)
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
        res = reuse.prq_learning(ROOM_GOAL, empty, runs=40, seed=6, episodes=100)
        assert np.all(res.extra["chosen"] == 0) and res.extra["W_trace"].shape == (40, 100, 1)
        assert np.allclose(res.extra["W_final"][:, 0], res.gains.mean(axis=1))
    b = q_learning(ROOM_GOAL, "1-greedy", runs=40, seed=7, episodes=100).W
    a = res.W
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    assert abs(a.mean() - b.mean()) <= 5 * se


def test_the_first_k_episodes_do_not_depend_on_K():
    """What prq_greedy_gains relies on: a run of K = 120 is the first 120
    episodes of a run of K = 300 with the same seed."""
    lib = random_policies(2, seed=5)
    a = reuse.prq_learning(OMEGA, lib, runs=2, seed=1, episodes=120)
    b = reuse.prq_learning(OMEGA, lib, runs=2, seed=1, episodes=300)
    assert np.array_equal(a.gains, b.gains[:, :120])
    assert np.array_equal(a.extra["W_trace"], b.extra["W_trace"][:, :120])


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_determinism_same_seed_and_threads():
    lib = random_policies(3, seed=6)
    runs = [reuse.prq_learning(OMEGA, lib, runs=4, seed=2, episodes=150, n_threads=t) for t in (1, 2, 2)]
    for r in runs[1:]:
        assert np.array_equal(r.gains, runs[0].gains) and np.array_equal(r.Q, runs[0].Q)
        assert np.array_equal(r.extra["P_trace"], runs[0].extra["P_trace"])
    assert not np.array_equal(reuse.prq_learning(OMEGA, lib, runs=4, seed=3, episodes=150).gains,
                              runs[0].gains)
    p = [reuse.pi_reuse(lib[0], OMEGA, runs=4, seed=2, episodes=100, n_threads=t) for t in (1, 2)]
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
    res = reuse.prq_learning(TWO_GOAL, [policy(TWO_CELLS, past)], tau0=0.0, dtau=0.0, psi=psi,
                             nu=nu, runs=runs, seed=12, episodes=K, horizon=H, trace=False)
    s = TWO_CELLS.state((1, 1))
    assert np.all(res.Q[:, s].argmax(axis=1) == E)  # E is the greedy action of every run
    reuse_ep = res.extra["chosen"][:, burn_in:] == 1
    g, steps = res.gains[:, burn_in:][reuse_ep], res.steps[:, burn_in:][reuse_ep]
    n = len(g)
    assert n > 0.4 * runs * (K - burn_in)  # about half the episodes reuse the past policy
    reached = int(np.sum((g > 0) & (steps == H)))
    assert np.sum(g > 0) == reached  # with past W, step 0 never reaches the goal
    q = two_cells_reach_probabilities(None if H == 1 else past)
    psi_h = psi * nu ** (H - 1)

    def p_reach(eps):  # past w.p. psi_h, else greedy (E) w.p. eps, else uniform
        p = (1 - psi_h) * np.full(4, (1 - eps) / 4)
        p[E] += (1 - psi_h) * eps
        p[past] += psi_h
        return p @ q

    assert within_binomial(reached, n, p_reach(1 - psi_h)), reached / n
    for wrong in (1.0, 1 - psi, psi_h):  # greedy, psi instead of psi_h, the other convention
        if abs(wrong - (1 - psi_h)) > 0.1:
            assert not within_binomial(reached, n, p_reach(wrong)), wrong


# ------------------------------------------------------------------ past policies
def test_past_policies_are_cached_and_make_a_library(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    kw = dict(seed=1, episodes=300, runs=2, eval_runs=2, eval_episodes=100, tasks=("omega1", "omega5"))
    a = reuse.past_policy_stats(**kw)
    files = list(tmp_path.glob("past_policies-*.npz"))
    assert len(files) == 1
    assert a["policies"].shape == (2, OFFICE.n_states) and a["run_gains"].shape == (2, 2)
    assert a["goals"].tolist() == [[15, 2], [20, 2]]
    assert np.all((0 <= a["gain"]) & (a["gain"] <= 1)) and np.all(a["gain_se"] > 0)
    b = reuse.past_policy_stats(**kw)  # from the file
    assert all(np.array_equal(a[k], b[k]) for k in a)
    reuse.past_policy_stats(**{**kw, "eval_episodes": 101})  # another key: another file
    assert len(list(tmp_path.glob("past_policies-*.npz"))) == 2
    lib = reuse.past_policies(**kw)
    assert isinstance(lib, PolicyLibrary) and len(lib) == 2
    assert np.array_equal(lib.policies, a["policies"])


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kw, param", [
    ({"psi": -0.1}, "psi"), ({"psi": 1.5}, "psi"), ({"nu": 1.01}, "nu"), ({"nu": -1}, "nu"),
    ({"eps": 2.0}, "eps"), ({"runs": 0}, "runs"), ({"alpha": 2}, "alpha"),
])
def test_pi_reuse_bad_input_names_the_parameter(kw, param):
    with pytest.raises(ValueError, match=param):
        reuse.pi_reuse(policy(OFFICE, N), OMEGA, episodes=2, **kw)


def test_pi_reuse_rejects_a_policy_of_another_shape():
    with pytest.raises(ValueError, match="past_policy"):
        reuse.pi_reuse(np.zeros(100, np.int8), OMEGA, episodes=2)
    with pytest.raises(ValueError, match="past_policy"):
        reuse.pi_reuse(np.full(OFFICE.n_states, 4), OMEGA, episodes=2)


@pytest.mark.parametrize("kw, param", [
    ({"tau0": -1.0}, "tau0"), ({"dtau": -0.05}, "dtau"), ({"psi": 2.0}, "psi"), ({"nu": 1.5}, "nu"),
])
def test_prq_bad_input_names_the_parameter(kw, param):
    with pytest.raises(ValueError, match=param):
        reuse.prq_learning(OMEGA, random_policies(2), episodes=2, **kw)


def test_prq_rejects_library_policies_that_do_not_fit():
    good = random_policies(2)
    with pytest.raises(ValueError, match=r"library\[1\]"):
        reuse.prq_learning(OMEGA, [good[0], good[1][:-1]], episodes=2)
    with pytest.raises(ValueError, match=r"library\[0\]"):
        reuse.prq_learning(OMEGA, [np.full(OFFICE.n_states, 9)], episodes=2)
    with pytest.raises(ValueError, match="library"):
        reuse.prq_learning(OMEGA, PolicyLibrary(ROOM, [policy(ROOM, N)], [(4, 4)]), episodes=2)
    with pytest.raises(ValueError, match="libraries"):
        reuse.prq(np.full(2, task(OMEGA).state), np.zeros(2), np.full((2, 1, OFFICE.n_states), 7),
                  np.ones(2),
                  reuse.QParams(episodes=2))


def test_an_empty_library_where_one_is_needed():
    with pytest.raises(ValueError, match="library"):
        reuse.most_useful_policy([], OMEGA, episodes=2)
    with pytest.raises(ValueError, match="policies"):
        reuse.evaluate_policies(PolicyLibrary(), OMEGA)
    with pytest.raises(ValueError, match="tasks"):
        reuse.past_policy_stats(tasks=())


def test_greedy_gain_rejects_a_q_of_another_shape():
    with pytest.raises(ValueError, match="Q"):
        reuse.greedy_gain(np.zeros((2, 10, 4)), OMEGA)
