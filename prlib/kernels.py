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
  (h = 1 .. H) is ``gamma ** (h - 1 + gain_shift)``: ``gain_shift`` 0 is Eq. 1
  with its sum starting at h = 0 for the first action, 1 counts from h = 1 as
  Table 1 does (:class:`prlib.paper.config.Readings`, ``gain``); an episode that does
  not reach the goal gains 0.
* ``wall_rule`` is the rule of a move: how a wall blocks it (:data:`PATH` or
  :data:`ENDPOINT`, the ``wall`` reading) plus where its noise goes (:data:`XY`,
  :data:`ALONG` or :data:`AFTER`, the ``noise`` reading), e.g. ``ENDPOINT + AFTER``;
  :data:`PATH` and :data:`ENDPOINT` alone are today's ``xy`` noise.
* Exploration rules use the paper's epsilon: the probability of acting
  *greedily* (Sec. 6).
* The goal is terminal: its Q-target is the reward alone.
"""
import numpy as np
from numba import njit, prange

# Action-selection rules (Sec. 6).
RANDOM, GREEDY, EGREEDY, BOLTZMANN = 0, 1, 2, 3
RULE_NAMES = ("random", "greedy", "egreedy", "boltzmann")

# The readings the kernels honour (prlib.paper.config.Readings), as the ints they take.
PATH, ENDPOINT = 0, 1           # wall: the whole path of a move, or its end cell only
WALL_RULES = ("path", "endpoint")
GAIN_SHIFTS = ("h-1", "h")      # gain: gamma ** (h - 1 + shift)
XY, ALONG, AFTER = 0, 2, 4      # noise: added to the wall rule (bit flags above PATH/ENDPOINT)
NOISE_MODELS = ("xy", "along", "after")
NOISE_CODES = (XY, ALONG, AFTER)
SAMPLE, ARGMAX = 0, 1           # Eq. 4: draw from P, or take its arg max (ties at random)
EQ4_CHOICES = ("sample", "argmax")
# Other rules for PRQ-Learning's choice of a policy (notebook 08, beyond the paper): each
# takes one parameter ``c`` (see :func:`_choose`).
UCB1, THOMPSON, EPS_DECAY, FIXED = 2, 3, 4, 5
CHOICE_RULES = EQ4_CHOICES + ("ucb1", "thompson", "eps-decay", "fixed")

N_ACTIONS = 4  # N, E, S, W: a compile-time constant, so the action loops unroll
NOISE = 0.2  # U(-0.2, 0.2) added to a move's end (Sec. 6; where: the noise reading)
DX = np.array([0.0, 1.0, 0.0, -1.0])  # N, E, S, W
DY = np.array([-1.0, 0.0, 1.0, 0.0])

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53


# The random state is a uint64 carried by value through every helper
# (``st, u = uniform(st)``): held in a register, not re-read from memory around
# every Q write.  The array-taking functions at the end of the module are the
# interface for Python callers and tests.

@njit(inline="always")
def _next(st):
    """SplitMix64: the next state and 64 random bits."""
    st = st + _GOLDEN
    z = st
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return st, z ^ (z >> _S31)


@njit(inline="always")
def uniform(st):
    """A float in [0, 1) with 53 random bits."""
    st, z = _next(st)
    return st, float(z >> _S11) * _TO_UNIT


@njit(inline="always")
def randint(st, n):
    """An integer in [0, n)."""
    st, u = uniform(st)
    return st, int(u * n)


@njit(inline="always")
def greedy_action(Q, s, st):
    """arg max_a Q[s, a], ties broken uniformly at random.  (The helpers index
    Q[s, a] rather than take a row view: measurably faster in the hot loop.)"""
    best = Q[s, 0]
    n_best = 1
    for a in range(1, N_ACTIONS):
        if Q[s, a] > best:
            best = Q[s, a]
            n_best = 1
        elif Q[s, a] == best:
            n_best += 1
    pick = 0
    if n_best > 1:
        st, pick = randint(st, n_best)
    for a in range(N_ACTIONS):
        if Q[s, a] == best:
            if pick == 0:
                return st, a
            pick -= 1
    return st, 0  # unreachable


@njit(inline="always")
def _weight(tau, d):
    """exp(tau d) for d = x - max x <= 0, a softmax weight, for any tau >= 0 up to inf:
    the maximum weighs 1 (exactly exp(0) for a finite tau, where inf * 0 would be NaN),
    so as tau grows the softmax tends to the arg max, ties sharing it."""
    if d == 0.0:
        return 1.0
    return np.exp(tau * d)


@njit(inline="always")
def boltzmann_action(Q, s, tau, st):
    """P(a) proportional to exp(tau Q(s, a)) (Sec. 6), shifted by max Q for stability."""
    q = Q[s]
    n = N_ACTIONS
    best = q[0]
    for a in range(1, n):
        best = max(best, q[a])
    total = 0.0
    for a in range(n):
        total += _weight(tau, q[a] - best)
    st, u = uniform(st)
    u *= total
    for a in range(n - 1):
        u -= _weight(tau, q[a] - best)
        if u < 0.0:
            return st, a
    return st, n - 1


@njit(inline="always")
def _select(Q, s, rule, eps, tau, st):
    """One action of a rule; ``eps`` is the probability of the greedy action."""
    if rule == GREEDY:
        return greedy_action(Q, s, st)
    if rule == EGREEDY:
        st, u = uniform(st)
        if u < eps:
            return greedy_action(Q, s, st)
        return randint(st, N_ACTIONS)
    if rule == BOLTZMANN:
        return boltzmann_action(Q, s, tau, st)
    return randint(st, N_ACTIONS)


@njit(inline="always")
def _start(free_cells, goal, st):
    """A uniform cell of ``free_cells`` other than the goal (the start of an episode:
    the free or the room cells, the ``starts`` reading, docs/readings.md).
    The caller guarantees one exists (prlib.exploration.check_goals)."""
    while True:
        st, i = randint(st, free_cells.shape[0])
        if free_cells[i] != goal:
            return st, free_cells[i]


@njit(inline="always")
def in_cell(c, u):
    """The coordinate c + u for u in [0, 1), kept inside [c, c + 1): in floating
    point c + u rounds up to c + 1 when u is within half an ulp of 1."""
    x = c + u
    if x >= c + 1.0:
        x = np.nextafter(c + 1.0, -np.inf)
    return x


@njit(inline="always")
def _slab(p, d, lo, t0, t1):
    """Clip the parameter interval [t0, t1] of p + t d to lo <= p + t d < lo + 1."""
    if d == 0.0:
        if p < lo or p >= lo + 1.0:
            return 1.0, 0.0
        return t0, t1
    a = (lo - p) / d
    b = (lo + 1.0 - p) / d
    return max(t0, min(a, b)), min(t1, max(a, b))


@njit(inline="always")
def _crosses(x0, y0, x1, y1, cx, cy):
    """Whether the segment (x0, y0)-(x1, y1) passes through the inside of cell
    [cx, cx+1) x [cy, cy+1) (slab test; touching an edge or corner does not count)."""
    t0, t1 = _slab(x0, x1 - x0, cx, 0.0, 1.0)
    t0, t1 = _slab(y0, y1 - y0, cy, t0, t1)
    return t0 < t1


@njit(inline="always")
def _blocked(wall, x, y, nx, ny, path):
    """Whether a straight step from (x, y) to (nx, ny) is blocked: it ends in a wall
    cell or off the map, or, with ``path``, its straight path passes through a wall cell."""
    if nx < 0.0 or ny < 0.0:
        return True
    cx, cy = int(nx), int(ny)
    if cy >= wall.shape[0] or cx >= wall.shape[1] or wall[cy, cx]:
        return True
    sx, sy = int(x), int(y)
    if path and abs(cx - sx) + abs(cy - sy) > 1:
        # Only a path that ends beyond the 4-neighbours can cross a third cell.
        for gy in range(min(sy, cy), max(sy, cy) + 1):
            for gx in range(min(sx, cx), max(sx, cx) + 1):
                if wall[gy, gx] and _crosses(x, y, nx, ny, gx, gy):
                    return True
    return False


@njit(inline="always")
def _move(wall, x, y, a, wall_rule, st):
    """Unit move plus U(-0.2, 0.2) noise (Sec. 6).  Walls block the motion: a move
    that ends in a wall cell or off the map keeps the robot where it was, and so,
    under ``PATH``, does one whose straight path passes through a wall cell.  (A
    move is up to 1.2 long: checking the end point alone, ``ENDPOINT``, lets it
    jump a one-cell wall.)  The noise (two draws, u for x and v for y, under every
    reading, so the readings share their streams):

    * ``XY``: on both coordinates, together with the unit move, checked as one move;
    * ``ALONG``: only along the move's direction (x for E/W, y for N/S);
    * ``AFTER``: two stages, as the public re-implementation ``zhuyifengzju/Policy-Reuse``
      does: the unit move, blocked if it ends in a wall; then the noise on both
      coordinates from where the robot is, rejected alone if blocked.
    """
    st, u = uniform(st)
    st, v = uniform(st)
    ex = (2.0 * u - 1.0) * NOISE
    ey = (2.0 * v - 1.0) * NOISE
    path = (wall_rule & 1) == PATH
    noise = wall_rule - (wall_rule & 1)
    if noise == AFTER:
        mx = x + DX[a]
        my = y + DY[a]
        if not _blocked(wall, x, y, mx, my, path):
            x, y = mx, my
        nx = x + ex
        ny = y + ey
    else:
        if noise == ALONG:
            if DX[a] == 0.0:
                ex = 0.0
            else:
                ey = 0.0
        nx = x + DX[a] + ex
        ny = y + DY[a] + ey
    if _blocked(wall, x, y, nx, ny, path):
        return st, x, y
    return st, nx, ny


@njit(inline="always")
def _episode(wall, free_cells, goal, Q, past, psi, nu, rule, eps, tau,
             eps_from_psi, H, alpha, gamma, gain_shift, wall_rule, st):
    """One Q-learning episode (the inner loop of Table 1).

    At the h-th step (h = 1 .. H, as notebook 02 counts) the past policy ``past`` is
    followed with probability psi_h = psi * nu**(h-1); otherwise ``rule`` picks the action, with
    epsilon = 1 - psi_h when ``eps_from_psi`` (Sec. 6.1), else ``eps``.  With
    ``psi = 0`` this is a plain episode of the rule.  Q is updated in place
    after every step (``alpha = 0``: no learning).  Returns (state, discounted
    gain, steps taken).
    """
    ncols = wall.shape[1]
    st, s = _start(free_cells, goal, st)
    st, u = uniform(st)
    st, v = uniform(st)
    x = in_cell(s % ncols, u)
    y = in_cell(s // ncols, v)
    psi_h = psi
    for h in range(H):
        follow_past = False
        if psi_h > 0.0:
            st, u = uniform(st)
            follow_past = u < psi_h
        if follow_past:
            a = past[s]
        else:
            e = 1.0 - psi_h if eps_from_psi else eps
            st, a = _select(Q, s, rule, e, tau, st)
        st, x, y = _move(wall, x, y, a, wall_rule, st)
        s2 = int(y) * ncols + int(x)
        if s2 == goal:
            Q[s, a] = (1.0 - alpha) * Q[s, a] + alpha * 1.0
            return st, gamma ** (h + gain_shift), h + 1
        best = Q[s2, 0]
        for b in range(1, N_ACTIONS):
            best = max(best, Q[s2, b])
        Q[s, a] = (1.0 - alpha) * Q[s, a] + alpha * gamma * best
        s = s2
        psi_h *= nu
    return st, 0.0, H


@njit(parallel=True, cache=True)
def learn_runs(seeds, goals, wall, free_cells, rule, eps0, deps, tau0, dtau,
               K, H, alpha, gamma, gain_shift, wall_rule, library, past_index, psi, nu,
               eps_from_psi, Q, gains, steps):
    """``len(seeds)`` independent learning runs of K episodes each.

    Run r learns task ``goals[r]`` starting from ``Q[r]`` (updated in place),
    reusing ``library[past_index[r]]`` with pi-reuse when ``past_index[r] >= 0``.
    In episode k, epsilon = min(eps0 + k deps, 1) and tau = tau0 + k dtau.
    Per-episode gains and steps are written to ``gains[r, k]``, ``steps[r, k]``.
    """
    for r in prange(seeds.shape[0]):
        st = seeds[r]
        p = past_index[r]
        past = library[max(p, 0)]
        run_psi = psi if p >= 0 else 0.0
        for k in range(K):
            eps = min(eps0 + k * deps, 1.0)
            tau = tau0 + k * dtau
            st, g, n = _episode(wall, free_cells, goals[r], Q[r], past, run_psi, nu,
                                rule, eps, tau, eps_from_psi, H, alpha, gamma,
                                gain_shift, wall_rule, st)
            gains[r, k] = g
            steps[r, k] = n


@njit(inline="always")
def _draw(P, n, st):
    """An index j < n drawn with probability P[j]."""
    st, u = uniform(st)
    for i in range(n - 1):
        u -= P[i]
        if u < 0.0:
            return st, i
    return st, n - 1


@njit(inline="always")
def _arg_max(P, n, st):
    """arg max_j P[j] over j < n, ties broken uniformly at random."""
    best = P[0]
    n_best = 1
    for j in range(1, n):
        if P[j] > best:
            best = P[j]
            n_best = 1
        elif P[j] == best:
            n_best += 1
    pick = 0
    if n_best > 1:
        st, pick = randint(st, n_best)
    for j in range(n):
        if P[j] == best:
            if pick == 0:
                return st, j
            pick -= 1
    return st, 0  # unreachable


@njit(inline="always")
def softmax(W, n, tau, out):
    """P(Pi_j) = exp(tau W_j) / sum_p exp(tau W_p) over j < n (Eq. 4)."""
    best = W[0]
    for j in range(1, n):
        best = max(best, W[j])
    total = 0.0
    for j in range(n):
        out[j] = _weight(tau, W[j] - best)
        total += out[j]
    for j in range(n):
        out[j] /= total


@njit(inline="always")
def _normal(st):
    """A standard normal variate (Box-Muller, one of the pair)."""
    st, u = uniform(st)
    st, v = uniform(st)
    return st, np.sqrt(-2.0 * np.log(1.0 - u)) * np.cos(2.0 * np.pi * v)


@njit(inline="always")
def _choose(choice, c, W, U, n, k, tau, P, st):
    """The policy PRQ-Learning reuses in episode k (k = 0, 1, ...), of j < n (0: Pi_Omega).

    ``SAMPLE``/``ARGMAX``: Eq. 4 (P = softmax(tau W), drawn or its arg max).  The others
    (notebook 08, ours) leave in P the indicator of the policy chosen:
    ``UCB1`` (Auer, Cesa-Bianchi & Fischer 2002): every policy once in index order, then
    arg max W_j + c sqrt(2 ln k / U_j);  ``THOMPSON``: Gaussian Thompson sampling on the
    episode gains, arg max of W_j + c z_j / sqrt(U_j + 1), z_j standard normal;
    ``EPS_DECAY``: the decaying epsilon-greedy of Auer et al. (2002), a uniform policy
    with probability min(1, c n / (k + 1)), else arg max W;  ``FIXED``: always j = c
    (the reference "always reuse policy c").  Ties of an arg max are broken at random.
    """
    if choice == SAMPLE or choice == ARGMAX:
        softmax(W, n, tau, P)
        if choice == SAMPLE:
            return _draw(P, n, st)
        return _arg_max(P, n, st)
    j = 0
    if choice == FIXED:
        j = int(c)
    elif choice == UCB1:
        j = -1
        for i in range(n):
            if U[i] == 0.0:
                j = i
                break
        if j < 0:
            for i in range(n):
                P[i] = W[i] + c * np.sqrt(2.0 * np.log(k) / U[i])
            st, j = _arg_max(P, n, st)
    elif choice == THOMPSON:
        for i in range(n):
            st, z = _normal(st)
            P[i] = W[i] + c * z / np.sqrt(U[i] + 1.0)
        st, j = _arg_max(P, n, st)
    else:  # EPS_DECAY
        st, u = uniform(st)
        if u < min(1.0, c * n / (k + 1.0)):
            st, j = randint(st, n)
        else:
            st, j = _arg_max(W, n, st)
    for i in range(n):
        P[i] = 1.0 if i == j else 0.0
    return st, j


@njit(parallel=True, cache=True)
def prq_runs(seeds, goals, wall, free_cells, library, lib_size, tau0, dtau,
             K, H, psi, nu, alpha, gamma, gain_shift, wall_rule, choice, choice_c,
             w_window, Q, gains, steps, chosen, W, U, W_trace, P_trace):
    """PRQ-Learning (Table 2), one independent run per seed.

    Run r learns ``goals[r]`` reusing ``library[r, :lib_size[r]]``.  Index 0 of
    ``W``/``U`` is the policy being learned, index i the i-th library policy.
    Each episode picks Pi_k by the softmax P of Eq. 4 (tau = tau0 + k dtau):
    drawn from P (``choice == SAMPLE``) or its arg max, ties at random
    (``ARGMAX``); another rule of :data:`CHOICE_RULES` with parameter ``choice_c``
    replaces Eq. 4 (:func:`_choose`).  k = 0 runs a fully greedy Q-learning episode, k > 0 a
    one-episode pi-reuse of that policy with epsilon = 1 - psi_h.  Then
    W_k <- (W_k U_k + R)/(U_k + 1), U_k <- U_k + 1, except that with
    ``w_window > 0`` W_0 weighs the recent episodes of Pi_Omega: once U_0 >=
    w_window, W_0 <- W_0 + (R - W_0) / w_window (the ``greedy`` reading of W_Omega).
    ``W_trace[r, k]`` holds W after episode k and ``P_trace[r, k]`` the
    probabilities it was chosen with; pass arrays with 0 episodes to skip them.
    """
    trace = W_trace.shape[1] > 0
    for r in prange(seeds.shape[0]):
        st = seeds[r]
        n = lib_size[r] + 1
        P = np.empty(n)
        for k in range(K):
            st, j = _choose(choice, choice_c, W[r], U[r], n, k, tau0 + k * dtau, P, st)
            if j == 0:
                st, g, m = _episode(wall, free_cells, goals[r], Q[r], library[r, 0], 0.0, nu,
                                    GREEDY, 1.0, 0.0, False, H, alpha, gamma, gain_shift,
                                    wall_rule, st)
            else:
                st, g, m = _episode(wall, free_cells, goals[r], Q[r], library[r, j - 1], psi,
                                    nu, EGREEDY, 0.0, 0.0, True, H, alpha, gamma, gain_shift,
                                    wall_rule, st)
            if j == 0 and w_window > 0 and U[r, 0] >= w_window:
                W[r, 0] += (g - W[r, 0]) / w_window  # an exponential window of recent episodes
            else:
                W[r, j] = (W[r, j] * U[r, j] + g) / (U[r, j] + 1.0)  # Table 2
            U[r, j] += 1.0
            gains[r, k] = g
            steps[r, k] = m
            chosen[r, k] = j
            if trace:
                for i in range(n):
                    W_trace[r, k, i] = W[r, i]
                    P_trace[r, k, i] = P[i]


# --- array-state interface for Python callers (tests, theory): ``rng`` is a
# one-element uint64 array holding the state, advanced in place.

@njit(cache=True)
def move(wall, x, y, a, wall_rule, rng):
    """:func:`_move` from Python: returns the new position (x, y)."""
    rng[0], nx, ny = _move(wall, x, y, a, wall_rule, rng[0])
    return nx, ny


@njit
def choose(W, choice, tau, rng):
    """Eq. 4's choice from Python: the index drawn (or arg max) from softmax(tau W)."""
    n = W.shape[0]
    P = np.empty(n)
    softmax(W, n, tau, P)
    if choice == SAMPLE:
        rng[0], j = _draw(P, n, rng[0])
    else:
        rng[0], j = _arg_max(P, n, rng[0])
    return j


@njit
def choose_rule(W, U, choice, c, k, tau, rng):
    """:func:`_choose` from Python: the policy a rule of :data:`CHOICE_RULES` picks in
    episode k from the gains ``W`` and counts ``U``."""
    n = W.shape[0]
    P = np.empty(n)
    rng[0], j = _choose(choice, c, W, U, n, k, tau, P, rng[0])
    return j


@njit
def select_action(q, rule, eps, tau, rng):
    """:func:`_select` from Python: one action of ``rule`` for the Q row ``q`` (1-D)."""
    rng[0], a = _select(q.reshape(1, -1), 0, rule, eps, tau, rng[0])
    return a


@njit
def start_state(free_cells, goal, rng):
    """:func:`_start` from Python."""
    rng[0], s = _start(free_cells, goal, rng[0])
    return s


@njit(cache=True)
def start_position(free_cells, goal, ncols, rng):
    """An episode's start from Python, drawn exactly as :func:`_episode` draws it:
    a uniform cell of ``free_cells`` other than the goal, a uniform position inside it.
    Returns (x, y)."""
    st, s = _start(free_cells, goal, rng[0])
    st, u = uniform(st)
    st, v = uniform(st)
    rng[0] = st
    return in_cell(s % ncols, u), in_cell(s // ncols, v)


@njit
def episode(wall, free_cells, goal, Q, past, psi, nu, rule, eps, tau,
            eps_from_psi, H, alpha, gamma, gain_shift, wall_rule, rng):
    """:func:`_episode` from Python: returns (discounted gain, steps)."""
    rng[0], g, n = _episode(wall, free_cells, goal, Q, past, psi, nu, rule, eps, tau,
                            eps_from_psi, H, alpha, gamma, gain_shift, wall_rule, rng[0])
    return g, n


# ----------------------------------------------------------------- linear algebra without BLAS
# The models' linear algebra (prlib.transfer's successor representations, value iteration in
# prlib.theory.planning) feeds arg maxes and the greedy ties of GPI-guided learning, so its
# bits must not depend on the machine.  numpy's inv, solve and @ (and numba's np.dot) call
# BLAS/LAPACK, whose kernel, picked for the CPU, sums in an order of its own: the last bits
# then differ from one CPU to another.  Here every operation has a fixed order: plain loops,
# no BLAS call, no fastmath (so no reassociation and no fused multiply-add), the same bits on
# any CPU, BLAS build and thread count (tests/test_cross_machine.py).  A term whose
# coefficient is exactly 0 is skipped, which is part of that order: the models are sparse
# (a move reaches a few cells), so this also makes the loops cheap.

@njit(cache=True)
def matmul(A, B):
    """A @ B (n x m times m x p); entry (i, j) sums A[i, k] B[k, j] over k = 0 .. m-1 in order."""
    n, m = A.shape
    p = B.shape[1]
    C = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            a = A[i, k]
            if a != 0.0:
                for j in range(p):
                    C[i, j] += a * B[k, j]
    return C


@njit(cache=True)
def solve(A, B):
    """X with A X = B (A n x n, B n x p) by Gaussian elimination without pivoting, rows
    eliminated top to bottom, then back substitution.  For a matrix strictly diagonally
    dominant by rows, as I - gamma P_pi is (gamma < 1, the rows of P_pi sum to 1), no pivot
    is needed and the elimination is stable.  A and B are not modified."""
    n = A.shape[0]
    p = B.shape[1]
    U = A.copy()
    X = B.copy()
    last = np.zeros(n, np.int64)  # the last non-zero column of each row of U
    for i in range(n):
        last[i] = i
        for j in range(i + 1, n):
            if U[i, j] != 0.0:
                last[i] = j
    for k in range(n):
        for i in range(k + 1, n):
            if U[i, k] != 0.0:
                f = U[i, k] / U[k, k]
                U[i, k] = 0.0
                for j in range(k + 1, last[k] + 1):
                    U[i, j] -= f * U[k, j]
                last[i] = max(last[i], last[k])
                for j in range(p):
                    X[i, j] -= f * X[k, j]
    for i in range(n - 1, -1, -1):
        for j in range(p):
            s = X[i, j]
            for k in range(i + 1, last[i] + 1):
                s -= U[i, k] * X[k, j]
            X[i, j] = s / U[i, i]
    return X


@njit(cache=True)
def powers(x, n):
    """x ** k for k = 0 .. n-1, computed as the episode loops compute a gain, gamma ** h
    (numpy's ``x ** array`` depends on the CPU's SIMD loops)."""
    out = np.empty(n)
    for k in range(n):
        out[k] = x ** k
    return out
