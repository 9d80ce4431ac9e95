"""The jitted episode loops: the only compiled code of prlib.

One step function, one episode function, and two drivers that run many
independent runs in parallel (``prange`` over runs):

* :func:`learn_runs`  Q-learning with a fixed action-selection rule, optionally
  biased by a past policy: the baselines of Sec. 6 and pi-reuse (Table 1).
* :func:`prq_runs`    PRQ-Learning (Table 2): a softmax choice over the gains
  ``W`` of the library policies and of the policy being learned.

Each run owns a SplitMix64 stream seeded from its own 64-bit seed, so the
results do not depend on how many threads share the runs.

Conventions kept everywhere:

* The gain of an episode that reaches the goal on its h-th action
  (h = 1 .. H) is ``gamma ** (h - 1)`` (Eq. 1 with its sum starting at h = 0
  for the first action); an episode that does not reach the goal gains 0.
* Exploration rules use the paper's epsilon: the probability of acting
  *greedily* (Sec. 6).
* The goal is terminal: its Q-target is the reward alone.
"""
import numpy as np
from numba import njit, prange

# Action-selection rules (Sec. 6).
RANDOM, GREEDY, EGREEDY, BOLTZMANN = 0, 1, 2, 3
RULE_NAMES = ("random", "greedy", "egreedy", "boltzmann")

NOISE = 0.2  # U(-0.2, 0.2) on both coordinates after every move (Sec. 6)
DX = np.array([0.0, 1.0, 0.0, -1.0])  # N, E, S, W
DY = np.array([-1.0, 0.0, 1.0, 0.0])

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53


@njit(inline="always")
def _next(rng):
    """SplitMix64: advance the state in ``rng[0]`` and return 64 random bits."""
    rng[0] += _GOLDEN
    z = rng[0]
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(inline="always")
def uniform(rng):
    """A float in [0, 1) with 53 random bits."""
    return float(_next(rng) >> _S11) * _TO_UNIT


@njit(inline="always")
def randint(rng, n):
    """An integer in [0, n)."""
    return int(uniform(rng) * n)


@njit(inline="always")
def greedy_action(q, rng):
    """arg max of the row ``q``, ties broken uniformly at random."""
    best = q[0]
    n_best = 1
    for a in range(1, q.shape[0]):
        if q[a] > best:
            best = q[a]
            n_best = 1
        elif q[a] == best:
            n_best += 1
    if n_best == 1:
        for a in range(q.shape[0]):
            if q[a] == best:
                return a
    pick = randint(rng, n_best)
    for a in range(q.shape[0]):
        if q[a] == best:
            if pick == 0:
                return a
            pick -= 1
    return 0  # unreachable


@njit(inline="always")
def boltzmann_action(q, tau, rng):
    """P(a) proportional to exp(tau Q(s, a)) (Sec. 6), shifted by max Q for stability."""
    n = q.shape[0]
    best = q[0]
    for a in range(1, n):
        best = max(best, q[a])
    w = np.empty(n)
    total = 0.0
    for a in range(n):
        w[a] = np.exp(tau * (q[a] - best))
        total += w[a]
    u = uniform(rng) * total
    for a in range(n - 1):
        u -= w[a]
        if u < 0.0:
            return a
    return n - 1


@njit(inline="always")
def select_action(q, rule, eps, tau, rng):
    """One action of a rule; ``eps`` is the probability of the greedy action."""
    if rule == GREEDY:
        return greedy_action(q, rng)
    if rule == EGREEDY:
        if uniform(rng) < eps:
            return greedy_action(q, rng)
        return randint(rng, q.shape[0])
    if rule == BOLTZMANN:
        return boltzmann_action(q, tau, rng)
    return randint(rng, q.shape[0])


@njit(inline="always")
def start_state(free_cells, goal, rng):
    """A uniform free cell other than the goal (NOTES.md, start position)."""
    while True:
        s = free_cells[randint(rng, free_cells.shape[0])]
        if s != goal:
            return s


@njit(inline="always")
def move(wall, x, y, a, rng):
    """Unit move plus U(-0.2, 0.2) noise per coordinate; a move ending in a
    wall or off the map leaves the robot where it was (Sec. 6).  Returns the
    new position and whether it moved."""
    nx = x + DX[a] + (2.0 * uniform(rng) - 1.0) * NOISE
    ny = y + DY[a] + (2.0 * uniform(rng) - 1.0) * NOISE
    if nx < 0.0 or ny < 0.0:
        return x, y
    cx = int(nx)
    cy = int(ny)
    if cy >= wall.shape[0] or cx >= wall.shape[1] or wall[cy, cx]:
        return x, y
    return nx, ny


@njit
def episode(wall, free_cells, goal, Q, past, psi, nu, rule, eps, tau,
            eps_from_psi, H, alpha, gamma, rng):
    """One Q-learning episode (the inner loop of Table 1).

    At step h (h = 0 .. H-1) the past policy ``past`` is followed with
    probability psi_h = psi * nu**h; otherwise ``rule`` picks the action, with
    epsilon = 1 - psi_h when ``eps_from_psi`` (Sec. 6.1), else ``eps``.  With
    ``psi = 0`` this is a plain episode of the rule.  Q is updated in place
    after every step.  Returns (discounted gain, steps taken).
    """
    ncols = wall.shape[1]
    s = start_state(free_cells, goal, rng)
    x = (s % ncols) + uniform(rng)
    y = (s // ncols) + uniform(rng)
    psi_h = psi
    for h in range(H):
        if psi_h > 0.0 and uniform(rng) < psi_h:
            a = past[s]
        else:
            e = 1.0 - psi_h if eps_from_psi else eps
            a = select_action(Q[s], rule, e, tau, rng)
        x, y = move(wall, x, y, a, rng)
        s2 = int(y) * ncols + int(x)
        if s2 == goal:
            Q[s, a] = (1.0 - alpha) * Q[s, a] + alpha * 1.0
            return gamma ** h, h + 1
        best = Q[s2, 0]
        for b in range(1, Q.shape[1]):
            best = max(best, Q[s2, b])
        Q[s, a] = (1.0 - alpha) * Q[s, a] + alpha * gamma * best
        s = s2
        psi_h *= nu
    return 0.0, H


@njit(parallel=True, cache=True)
def learn_runs(seeds, goals, wall, free_cells, rule, eps0, deps, tau0, dtau,
               K, H, alpha, gamma, library, past_index, psi, nu, eps_from_psi,
               Q, gains, steps):
    """``len(seeds)`` independent learning runs of K episodes each.

    Run r learns task ``goals[r]`` starting from ``Q[r]`` (updated in place),
    reusing ``library[past_index[r]]`` with pi-reuse when ``past_index[r] >= 0``.
    In episode k, epsilon = min(eps0 + k deps, 1) and tau = tau0 + k dtau.
    Per-episode gains and steps are written to ``gains[r, k]``, ``steps[r, k]``.
    """
    for r in prange(seeds.shape[0]):
        rng = np.empty(1, dtype=np.uint64)
        rng[0] = seeds[r]
        p = past_index[r]
        past = library[max(p, 0)]
        run_psi = psi if p >= 0 else 0.0
        for k in range(K):
            eps = min(eps0 + k * deps, 1.0)
            tau = tau0 + k * dtau
            g, n = episode(wall, free_cells, goals[r], Q[r], past, run_psi, nu,
                           rule, eps, tau, eps_from_psi, H, alpha, gamma, rng)
            gains[r, k] = g
            steps[r, k] = n


@njit(inline="always")
def softmax(W, n, tau, out):
    """P(Pi_j) = exp(tau W_j) / sum_p exp(tau W_p) over j < n (Eq. 4)."""
    best = W[0]
    for j in range(1, n):
        best = max(best, W[j])
    total = 0.0
    for j in range(n):
        out[j] = np.exp(tau * (W[j] - best))
        total += out[j]
    for j in range(n):
        out[j] /= total


@njit(parallel=True, cache=True)
def prq_runs(seeds, goals, wall, free_cells, library, lib_size, tau0, dtau,
             K, H, psi, nu, alpha, gamma, Q, gains, steps, chosen, W, U,
             W_trace, P_trace):
    """PRQ-Learning (Table 2), one independent run per seed.

    Run r learns ``goals[r]`` reusing ``library[r, :lib_size[r]]``.  Index 0 of
    ``W``/``U`` is the policy being learned, index i the i-th library policy.
    Each episode samples Pi_k from the softmax of Eq. 4 (tau = tau0 + k dtau):
    k = 0 runs a fully greedy Q-learning episode, k > 0 a one-episode pi-reuse
    of that policy with epsilon = 1 - psi_h.  Then W_k <- (W_k U_k + R)/(U_k + 1),
    U_k <- U_k + 1.  ``W_trace[r, k]`` holds W after episode k and
    ``P_trace[r, k]`` the probabilities it was chosen with; pass arrays with
    0 episodes to skip the traces.
    """
    trace = W_trace.shape[1] > 0
    for r in prange(seeds.shape[0]):
        rng = np.empty(1, dtype=np.uint64)
        rng[0] = seeds[r]
        n = lib_size[r] + 1
        P = np.empty(n)
        for k in range(K):
            softmax(W[r], n, tau0 + k * dtau, P)
            u = uniform(rng)
            j = n - 1
            for i in range(n - 1):
                u -= P[i]
                if u < 0.0:
                    j = i
                    break
            if j == 0:
                g, m = episode(wall, free_cells, goals[r], Q[r], library[r, 0], 0.0, nu,
                               GREEDY, 1.0, 0.0, False, H, alpha, gamma, rng)
            else:
                g, m = episode(wall, free_cells, goals[r], Q[r], library[r, j - 1], psi, nu,
                               EGREEDY, 0.0, 0.0, True, H, alpha, gamma, rng)
            W[r, j] = (W[r, j] * U[r, j] + g) / (U[r, j] + 1.0)
            U[r, j] += 1.0
            gains[r, k] = g
            steps[r, k] = m
            chosen[r, k] = j
            if trace:
                for i in range(n):
                    W_trace[r, k, i] = W[r, i]
                    P_trace[r, k, i] = P[i]
