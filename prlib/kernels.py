"""The jitted episode loops: the only compiled code of prlib.

One step function, one episode function (the inner loop of Table 1) and two
drivers, each running a block of independent runs:

* :func:`learn_runs`  Q-learning with a fixed action-selection rule, optionally
  biased by a past policy: the baselines of Sec. 6 and pi-reuse (Table 1).
* :func:`prq_runs`    PRQ-Learning (Table 2): Eq. 4's softmax choice over the
  gains ``W`` of the library policies and of the policy being learned.

Their parameters come in named tuples (:class:`World`, :class:`Learning`,
:class:`Acting`, :class:`Schedule`, :class:`PRQ`, and the per-run arrays
:class:`LearnRuns`, :class:`PRQRuns`), built by name in prlib.exploration and
prlib.reuse.  Each run owns a SplitMix64 stream seeded from its own 64-bit seed,
so the results do not depend on how the runs are split into blocks or threads
(:func:`prlib.exploration.in_parallel`).  The drivers release the GIL.

Compilation: the helpers are marked ``forceinline``, inlined by LLVM, which
compiles in a fraction of the time of numba's IR-level inlining and runs as
fast; :func:`_episode` is one function shared by both drivers, compiled once.
The helpers and :func:`_episode` carry no reference counting (see ``_inline``).
Every argument reaches the kernels with one type (the tuples fix them), so
each function has one specialization.

Conventions kept everywhere:

* The gain of an episode that reaches the goal on its h-th action
  (h = 1 .. H) is ``gamma ** (h - 1 + gain_shift)``: ``gain_shift`` 0 is Eq. 1
  with its sum starting at h = 0 for the first action, 1 counts from h = 1 as
  Table 1 does (:class:`prlib.settings.Readings`, ``gain``); an episode that does
  not reach the goal gains 0.
* ``wall_rule`` is the rule of a move: how a wall blocks it (:data:`PATH` or
  :data:`ENDPOINT`, the ``wall`` reading) plus where its noise goes (:data:`XY`,
  :data:`ALONG` or :data:`AFTER`, the ``noise`` reading), e.g. ``ENDPOINT + AFTER``;
  :data:`PATH` and :data:`ENDPOINT` alone are the ``xy`` noise.
* Exploration rules use the paper's epsilon: the probability of acting
  *greedily* (Sec. 6).
* tau is Eq. 4's: P proportional to exp(tau x), so a larger tau is greedier
  (tau = 0 is uniform, tau -> inf the arg max); it is the inverse of a temperature.
* The goal is terminal: its Q-target is the reward alone.
"""
from typing import NamedTuple

import numpy as np
from numba import njit

# Action-selection rules (Sec. 6).
RANDOM, GREEDY, EGREEDY, BOLTZMANN = 0, 1, 2, 3
RULE_NAMES = ("random", "greedy", "egreedy", "boltzmann")

# The readings the kernels honour (prlib.settings.Readings), as the ints they take.
PATH, ENDPOINT = 0, 1           # wall: the whole path of a move, or its end cell only
WALL_RULES = ("path", "endpoint")
GAIN_SHIFTS = ("h-1", "h")      # gain: gamma ** (h - 1 + shift)
XY, ALONG, AFTER = 0, 2, 4      # noise: added to the wall rule (bit flags above PATH/ENDPOINT)
NOISE_MODELS = ("xy", "along", "after")
NOISE_CODES = (XY, ALONG, AFTER)
SAMPLE, ARGMAX = 0, 1           # Eq. 4: draw from P, or take its arg max (ties at random)
EQ4_CHOICES = ("sample", "argmax")
# Other rules for PRQ-Learning's choice of a policy (notebook 08, beyond the paper), beside
# Eq. 4's: each takes one parameter ``c`` (see :func:`beyond_eq4`).
UCB1, THOMPSON, EPS_DECAY, FIXED = 2, 3, 4, 5
CHOICE_RULES = EQ4_CHOICES + ("ucb1", "thompson", "eps-decay", "fixed")

# N, E, S, W.  A constant of the module, so once LLVM has inlined the helpers the action
# loops unroll; an int64 rather than a Python int, which numba would type as the literal 4
# and compile every helper it is passed to once more for.
N_ACTIONS = np.int64(4)
NOISE = 0.2  # U(-0.2, 0.2) added to a move's end (Sec. 6; where: the noise reading)
DX = np.array([0.0, 1.0, 0.0, -1.0])  # N, E, S, W
DY = np.array([-1.0, 0.0, 1.0, 0.0])

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53

# The helpers and the episode loop neither allocate nor keep an array: they are compiled
# without reference counting (numba's ``_nrt=False``).  Under reference counting every
# inlined helper taking Q or the walls increfs and decrefs it on each call, an atomic pair
# per step that numba's pruning of such pairs misses behind the branches of an action's
# choice (its search stops after 15 blocks); the callers (the drivers, the Python
# interface) hold the arrays for the whole call.
_inline = njit(forceinline=True, error_model="numpy", _nrt=False)  # a helper, inlined by LLVM


# ---------------------------------------------------------------- the kernels' parameters
class World(NamedTuple):
    """The map and its dynamics (Sec. 6)."""
    wall: np.ndarray     # uint8 [y, x], 1 = wall (read-only, Domain.wall)
    starts: np.ndarray   # int64 cells an episode starts from (the ``starts`` reading)
    wall_rule: int       # PATH or ENDPOINT, plus XY, ALONG or AFTER


class Learning(NamedTuple):
    """Q-learning's step (Sec. 6): Q(s,a) <- (1 - alpha) Q(s,a) + alpha (r + gamma max Q(s',.))."""
    H: int               # the horizon: steps per episode at most
    alpha: float         # 0: no learning (a fixed policy evaluated)
    gamma: float
    gain_shift: int      # the ``gain`` reading: gamma ** (h - 1 + gain_shift)


class Acting(NamedTuple):
    """How an episode picks its actions (Table 1, Sec. 6): at the h-th step the past
    policy with probability psi_h = psi nu**(h-1), otherwise ``rule`` with epsilon =
    1 - psi_h if ``eps_from_psi`` (Sec. 6.1), else ``eps``.  psi = 0: no past policy."""
    rule: int            # RANDOM, GREEDY, EGREEDY or BOLTZMANN
    eps: float           # the probability of the greedy action (egreedy)
    tau: float           # Boltzmann: P(a) proportional to exp(tau Q(s,a)); larger is greedier
    psi: float
    nu: float
    eps_from_psi: bool


class Schedule(NamedTuple):
    """Per-episode growth of :class:`Acting`'s eps and tau in :func:`learn_runs` (Sec. 6):
    in episode k, eps = min(eps + k deps, 1) and tau = tau + k dtau."""
    deps: float
    dtau: float


class PRQ(NamedTuple):
    """PRQ-Learning's choice of a policy (Table 2) and its gains' update."""
    choice: int          # SAMPLE or ARGMAX (Eq. 4), or a rule beyond it (UCB1 ...)
    c: float             # the parameter of a rule beyond Eq. 4
    tau0: float          # Eq. 4's tau in episode k: tau0 + k dtau (larger is greedier)
    dtau: float
    w_window: int        # > 0: W_Omega weighs its last w_window episodes (``w_omega`` greedy)


class LearnRuns(NamedTuple):
    """The per-run arrays of :func:`learn_runs` (run r: row r of each)."""
    seeds: np.ndarray       # uint64: the run's stream
    goals: np.ndarray       # int64 goal states
    past_index: np.ndarray  # int64 row of the library reused with pi-reuse, -1: none
    Q: np.ndarray           # float64 runs x S x A, updated in place
    gains: np.ndarray       # float64 runs x K, the gain of every episode (out)
    steps: np.ndarray       # int32 runs x K, its steps (out)


class PRQRuns(NamedTuple):
    """The per-run arrays of :func:`prq_runs` (run r: row r of each)."""
    seeds: np.ndarray     # uint64
    goals: np.ndarray     # int64
    library: np.ndarray   # int8 runs x n x S: run r reuses library[r, :lib_size[r]]
    lib_size: np.ndarray  # int64
    Q: np.ndarray         # float64 runs x S x A
    gains: np.ndarray     # float64 runs x K (out)
    steps: np.ndarray     # int32 runs x K (out)
    chosen: np.ndarray    # int32 runs x K: the policy of each episode, 0 = Pi_Omega (out)
    W: np.ndarray         # float64 runs x n+1: the gains of Table 2, updated in place
    U: np.ndarray         # float64 runs x n+1: how often each policy was used
    W_trace: np.ndarray   # float64 runs x K x n+1: W after episode k (K = 0: not kept)
    P_trace: np.ndarray   # float64 runs x K x n+1: the P episode k was chosen with


# ---------------------------------------------------------------- random numbers
# The random state is a uint64 carried by value through every helper
# (``st, u = uniform(st)``): held in a register, not re-read from memory around
# every Q write.  The array-taking functions at the end of the module are the
# interface for Python callers and tests.

@_inline
def _next(st):
    """SplitMix64: the next state and 64 random bits."""
    st = st + _GOLDEN
    z = st
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return st, z ^ (z >> _S31)


@_inline
def uniform(st):
    """A float in [0, 1) with 53 random bits."""
    st, z = _next(st)
    return st, float(z >> _S11) * _TO_UNIT


@_inline
def randint(st, n):
    """An integer in [0, n)."""
    st, u = uniform(st)
    return st, int(u * n)


# The vectors of the kernels are rows of 2-d arrays (Q[s], W[r], P[r]), indexed X[i, j]:
# a row view would be a new array, reference-counted, in every step.

@_inline
def _index(i):
    """A row, column or cell index, never negative, as numba's unsigned type: numba reads a
    negative signed index from the end (Python's rule), a test and an add on every access
    of the hot loop, which an unsigned index skips."""
    return np.uint64(i)


@_inline
def arg_max(X, i, n, st):
    """arg max_j X[i, j] over j < n, ties broken uniformly at random (one draw, only on a tie)."""
    row = _index(i)
    best = X[row, 0]
    n_best = np.int64(1)  # typed int64 from the start: a literal 1 compiles randint once more
    for j in range(1, n):
        if X[row, j] > best:
            best = X[row, j]
            n_best = 1
        elif X[row, j] == best:
            n_best += 1
    pick = 0
    if n_best > 1:
        st, pick = randint(st, n_best)
    for j in range(n):
        if X[row, j] == best:
            if pick == 0:
                return st, j
            pick -= 1
    return st, 0  # unreachable


@_inline
def _weight(tau, d):
    """exp(tau d) for d = x - max x <= 0, a softmax weight, for any tau >= 0 up to inf:
    the maximum weighs 1 (exactly exp(0) for a finite tau, where inf * 0 would be NaN),
    so as tau grows the softmax tends to the arg max, ties sharing it."""
    if d == 0.0:
        return 1.0
    return np.exp(tau * d)


@_inline
def softmax(X, i, n, tau):
    """The softmax of Eq. 4 (and of Boltzmann, Sec. 6) over X[i, j], j < n, shifted by
    the maximum m so that no weight overflows: returns (m, Z), Z = sum_j exp(tau (X[i, j]
    - m)), and P_j = _weight(tau, X[i, j] - m) / Z.  A larger tau is greedier.  (The
    weights are recomputed where used: stored in an array, they would cost the hot loop
    a memory write that may alias Q.)"""
    row = _index(i)
    best = X[row, 0]
    for j in range(1, n):
        best = max(best, X[row, j])
    total = 0.0
    for j in range(n):
        total += _weight(tau, X[row, j] - best)
    return best, total


@_inline
def _normal(st):
    """A standard normal variate (Box-Muller, one of the pair)."""
    st, u = uniform(st)
    st, v = uniform(st)
    return st, np.sqrt(-2.0 * np.log(1.0 - u)) * np.cos(2.0 * np.pi * v)


# ---------------------------------------------------------------- an action, a move (Sec. 6)
@_inline
def boltzmann_action(Q, s, tau, st):
    """Boltzmann (Sec. 6): a drawn with P(a) proportional to exp(tau Q(s, a)) (:func:`softmax`)."""
    best, total = softmax(Q, s, N_ACTIONS, tau)
    st, u = uniform(st)
    u *= total
    row = _index(s)
    for a in range(N_ACTIONS - 1):
        u -= _weight(tau, Q[row, a] - best)
        if u < 0.0:
            return st, a
    return st, N_ACTIONS - 1


@_inline
def _select(Q, s, rule, eps, tau, st):
    """One action of ``rule`` in state s (Sec. 6); ``eps`` is the probability of the greedy
    action, ``tau`` Boltzmann's (P(a) proportional to exp(tau Q(s, a)), larger is greedier)."""
    if rule == GREEDY:
        return arg_max(Q, s, N_ACTIONS, st)
    if rule == EGREEDY:
        st, u = uniform(st)
        if u < eps:
            return arg_max(Q, s, N_ACTIONS, st)
        return randint(st, N_ACTIONS)
    if rule == BOLTZMANN:
        return boltzmann_action(Q, s, tau, st)
    return randint(st, N_ACTIONS)


@_inline
def _start(starts, goal, st):
    """A uniform cell of ``starts`` other than the goal (the start of an episode:
    the free or the room cells, the ``starts`` reading, docs/readings.md).
    The caller guarantees one exists (prlib.exploration.check_goals)."""
    while True:
        st, i = randint(st, starts.shape[0])
        if starts[i] != goal:
            return st, starts[i]


@_inline
def in_cell(c, u):
    """The coordinate c + u for u in [0, 1), kept inside [c, c + 1): in floating
    point c + u rounds up to c + 1 when u is within half an ulp of 1."""
    x = c + u
    if x >= c + 1.0:
        x = np.nextafter(c + 1.0, -np.inf)
    return x


@_inline
def _slab(p, d, lo, t0, t1):
    """Clip the parameter interval [t0, t1] of p + t d to lo <= p + t d < lo + 1."""
    if d == 0.0:
        if p < lo or p >= lo + 1.0:
            return 1.0, 0.0
        return t0, t1
    a = (lo - p) / d
    b = (lo + 1.0 - p) / d
    return max(t0, min(a, b)), min(t1, max(a, b))


@_inline
def _crosses(x0, y0, x1, y1, cx, cy):
    """Whether the segment (x0, y0)-(x1, y1) passes through the inside of cell
    [cx, cx+1) x [cy, cy+1) (slab test; touching an edge or corner does not count)."""
    t0, t1 = _slab(x0, x1 - x0, cx, 0.0, 1.0)
    t0, t1 = _slab(y0, y1 - y0, cy, t0, t1)
    return t0 < t1


@_inline
def _blocked(wall, x, y, nx, ny, path):
    """Whether a straight step from (x, y) to (nx, ny) is blocked: it ends in a wall
    cell or off the map, or, with ``path``, its straight path passes through a wall cell."""
    if nx < 0.0 or ny < 0.0:
        return True
    cx, cy = int(nx), int(ny)
    if cy >= wall.shape[0] or cx >= wall.shape[1] or wall[_index(cy), _index(cx)]:
        return True
    sx, sy = int(x), int(y)
    if path and abs(cx - sx) + abs(cy - sy) > 1:
        # Only a path that ends beyond the 4-neighbours can cross a third cell.
        for gy in range(min(sy, cy), max(sy, cy) + 1):
            for gx in range(min(sx, cx), max(sx, cx) + 1):
                if wall[gy, gx] and _crosses(x, y, nx, ny, gx, gy):
                    return True
    return False


@_inline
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


# ---------------------------------------------------------------- an episode (Table 1)
@_inline
def _steps(world, learning, act, Q, goal, past, st, s, x, y, rule, wall_rule):
    """The steps of :func:`_episode` from state s at (x, y), the inner loop of Table 1, acting
    with ``rule`` (``act``'s, :func:`_select`) and moving under ``wall_rule`` (the world's).
    At the h-th step (h = 1 .. H, as notebook 02 counts) psi_h = psi nu**(h-1).
    Q is updated in place after every step (alpha = 0: no learning)."""
    wall = world.wall
    ncols = wall.shape[1]
    alpha, gamma = learning.alpha, learning.gamma
    psi_h = act.psi
    for h in range(learning.H):
        follow_past = False
        if psi_h > 0.0:
            st, u = uniform(st)
            follow_past = u < psi_h
        if follow_past:
            a = past[_index(s)]
        else:
            e = 1.0 - psi_h if act.eps_from_psi else act.eps
            st, a = _select(Q, s, rule, e, act.tau, st)
        st, x, y = _move(wall, x, y, a, wall_rule, st)
        s2 = int(y) * ncols + int(x)
        i, j, i2 = _index(s), _index(a), _index(s2)  # Q's rows s, s2 and column a
        if s2 == goal:
            Q[i, j] = (1.0 - alpha) * Q[i, j] + alpha * 1.0
            return st, gamma ** (h + learning.gain_shift), h + 1
        best = Q[i2, 0]
        for b in range(1, N_ACTIONS):
            best = max(best, Q[i2, b])
        Q[i, j] = (1.0 - alpha) * Q[i, j] + alpha * gamma * best
        s = s2
        psi_h *= act.nu
    return st, 0.0, learning.H


# The rule and the dynamics of most episodes (epsilon-greedy: Sec. 6's baselines and every
# pi-reuse episode; the default readings' walls and noise), as int64 constants: see _episode.
_EGREEDY, _PATH_XY = np.int64(EGREEDY), np.int64(PATH + XY)


@njit(nogil=True, error_model="numpy", _nrt=False)
def _episode(world, learning, act, Q, goal, past, st):
    """One Q-learning episode (Table 1), acting as ``act`` says (:class:`Acting`; ``past`` is
    read only where psi > 0, else it may be empty): a start (:func:`_start`, a uniform
    position in the cell), then :func:`_steps`.  Returns (state, discounted gain (Eq. 1),
    steps taken).

    Epsilon-greedy under the default dynamics calls :func:`_steps` with that rule and wall
    rule as constants: LLVM inlines it there as a loop of its own without the other rules'
    branches and the registers they hold (a step some 7 % shorter); every other episode
    takes the same loop with the rule and the wall rule read at run time.  One loop in the
    source, the same operations in the same order in both, so the same results."""
    ncols = world.wall.shape[1]
    st, s = _start(world.starts, goal, st)
    st, u = uniform(st)
    st, v = uniform(st)
    x = in_cell(s % ncols, u)
    y = in_cell(s // ncols, v)
    if act.rule == EGREEDY and world.wall_rule == PATH + XY:
        return _steps(world, learning, act, Q, goal, past, st, s, x, y, _EGREEDY, _PATH_XY)
    return _steps(world, learning, act, Q, goal, past, st, s, x, y, act.rule, world.wall_rule)


@njit(nogil=True, cache=True, error_model="numpy")
def learn_runs(runs, world, learning, act, schedule, library):
    """Independent learning runs of K episodes each (K = ``runs.gains.shape[1]``),
    Q-learning with ``act`` (Sec. 6), and pi-reuse (Table 1) of
    ``library[runs.past_index[r]]`` where that is >= 0 (elsewhere psi = 0).
    In episode k, epsilon = min(act.eps + k deps, 1) and tau = act.tau + k dtau
    (:class:`Schedule`).  Fills ``runs.gains`` and ``runs.steps``, updates ``runs.Q``."""
    no_policy = np.empty(0, np.int8)
    for r in range(runs.seeds.shape[0]):
        st = runs.seeds[r]
        p = runs.past_index[r]
        past = library[p] if p >= 0 else no_policy
        psi = act.psi if p >= 0 else 0.0
        Q = runs.Q[r]  # one view per run, not one per episode
        for k in range(runs.gains.shape[1]):
            eps = min(act.eps + k * schedule.deps, 1.0)
            tau = act.tau + k * schedule.dtau
            k_act = Acting(act.rule, eps, tau, psi, act.nu, act.eps_from_psi)
            st, g, n = _episode(world, learning, k_act, Q, runs.goals[r], past, st)
            runs.gains[r, k] = g
            runs.steps[r, k] = n


# ---------------------------------------------------------------- a policy's choice (Table 2)
@_inline
def eq4_probabilities(W, r, n, tau, P):
    """Eq. 4: P(Pi_j) = exp(tau W_j) / sum_p exp(tau W_p) over j < n (row r of W, into
    row r of P).  A larger tau is greedier."""
    best, total = softmax(W, r, n, tau)
    for j in range(n):
        P[r, j] = _weight(tau, W[r, j] - best) / total


@_inline
def eq4(W, r, n, tau, argmax, P, st):
    """Eq. 4's choice: the index drawn from P = :func:`eq4_probabilities`, left in P[r],
    or with ``argmax`` its arg max (ties at random)."""
    eq4_probabilities(W, r, n, tau, P)
    if argmax:
        return arg_max(P, r, n, st)
    st, u = uniform(st)
    for j in range(n - 1):
        u -= P[r, j]
        if u < 0.0:
            return st, j
    return st, n - 1


@_inline
def beyond_eq4(choice, c, W, U, r, n, k, P, st):
    """A rule beyond the paper in place of Eq. 4 (notebook 08), for episode k (k = 0, 1, ...)
    of run r (row r of W, U and P), with parameter c; leaves in P[r] the indicator of the
    policy chosen.
    ``UCB1`` (Auer, Cesa-Bianchi & Fischer 2002): every policy once in index order, then
    arg max W_j + c sqrt(2 ln k / U_j);  ``THOMPSON``: Gaussian Thompson sampling on the
    episode gains, arg max of W_j + c z_j / sqrt(U_j + 1), z_j standard normal;
    ``EPS_DECAY``: the decaying epsilon-greedy of Auer et al. (2002), a uniform policy
    with probability min(1, c n / (k + 1)), else arg max W;  ``FIXED``: always j = c
    (the reference "always reuse policy c").  Ties of an arg max are broken at random."""
    j = 0
    if choice == FIXED:
        j = int(c)
    elif choice == UCB1:
        j = -1
        for i in range(n):
            if U[r, i] == 0.0:
                j = i
                break
        if j < 0:
            for i in range(n):
                P[r, i] = W[r, i] + c * np.sqrt(2.0 * np.log(k) / U[r, i])
            st, j = arg_max(P, r, n, st)
    elif choice == THOMPSON:
        for i in range(n):
            st, z = _normal(st)
            P[r, i] = W[r, i] + c * z / np.sqrt(U[r, i] + 1.0)
        st, j = arg_max(P, r, n, st)
    else:  # EPS_DECAY
        st, u = uniform(st)
        if u < min(1.0, c * n / (k + 1.0)):
            st, j = randint(st, n)
        else:
            st, j = arg_max(W, r, n, st)
    for i in range(n):
        P[r, i] = 1.0 if i == j else 0.0
    return st, j


@_inline
def choose_policy(prq, W, U, r, n, k, P, st):
    """The policy PRQ-Learning reuses in episode k of run r, of j < n (0: Pi_Omega): Eq. 4
    with tau = tau0 + k dtau (:func:`eq4`), or the rule beyond it that ``prq.choice``
    names (:func:`beyond_eq4`).  P[r] is left holding the probabilities chosen with."""
    if prq.choice == SAMPLE or prq.choice == ARGMAX:
        return eq4(W, r, n, prq.tau0 + k * prq.dtau, prq.choice == ARGMAX, P, st)
    return beyond_eq4(prq.choice, prq.c, W, U, r, n, k, P, st)


@njit(nogil=True, cache=True, error_model="numpy")
def prq_runs(runs, world, learning, prq, omega, reuse):
    """PRQ-Learning (Table 2), one independent run per seed, K = ``runs.gains.shape[1]``
    episodes each.  Run r learns ``runs.goals[r]`` reusing ``runs.library[r, :lib_size[r]]``;
    index 0 of W and U is Pi_Omega, the policy being learned, index i the i-th library
    policy.  Episode k picks Pi_k (:func:`choose_policy`), then runs one episode acting
    as ``omega`` (Pi_Omega: fully greedy Q-learning) or as ``reuse`` (a past policy: a
    one-episode pi-reuse, Table 1).  Then W_k <- (W_k U_k + R)/(U_k + 1), U_k <- U_k + 1,
    except that with ``prq.w_window > 0`` W_0 weighs the recent episodes of Pi_Omega:
    once U_0 >= w_window, W_0 <- W_0 + (R - W_0) / w_window (the ``greedy`` reading of
    W_Omega).  ``W_trace[r, k]`` holds W after episode k and ``P_trace[r, k]`` the
    probabilities it was chosen with (arrays with 0 episodes: not kept)."""
    trace = runs.W_trace.shape[1] > 0
    no_policy = np.empty(0, np.int8)
    W, U = runs.W, runs.U
    P = np.empty_like(W)
    for r in range(runs.seeds.shape[0]):
        st = runs.seeds[r]
        n = runs.lib_size[r] + 1
        Q = runs.Q[r]
        for k in range(runs.gains.shape[1]):
            st, j = choose_policy(prq, W, U, r, n, k, P, st)
            if j == 0:
                st, g, m = _episode(world, learning, omega, Q, runs.goals[r], no_policy, st)
            else:
                st, g, m = _episode(world, learning, reuse, Q, runs.goals[r], runs.library[r, j - 1],
                                    st)
            if j == 0 and prq.w_window > 0 and U[r, 0] >= prq.w_window:
                W[r, 0] += (g - W[r, 0]) / prq.w_window  # an exponential window of recent episodes
            else:
                W[r, j] = (W[r, j] * U[r, j] + g) / (U[r, j] + 1.0)  # Table 2
            U[r, j] += 1.0
            runs.gains[r, k] = g
            runs.steps[r, k] = m
            runs.chosen[r, k] = j
            if trace:
                for i in range(n):
                    runs.W_trace[r, k, i] = W[r, i]
                    runs.P_trace[r, k, i] = P[r, i]


# --- array-state interface for Python callers (tests, theory, the gymnasium environment):
# ``rng`` is a one-element uint64 array holding the state, advanced in place.

@njit(cache=True)
def move(wall, x, y, a, wall_rule, rng):
    """:func:`_move` from Python: returns the new position (x, y)."""
    rng[0], nx, ny = _move(wall, x, y, a, wall_rule, rng[0])
    return nx, ny


@njit(cache=True)
def moves(wall, x, y, a, wall_rule, rng):
    """:func:`_move` from Python for many positions ``x[i], y[i]`` (each moved once with
    action ``a``, in order, on one stream): the new positions (x, y) as two arrays."""
    nx = np.empty(x.shape[0])
    ny = np.empty(x.shape[0])
    st = rng[0]
    for i in range(x.shape[0]):
        st, nx[i], ny[i] = _move(wall, x[i], y[i], a, wall_rule, st)
    rng[0] = st
    return nx, ny


@njit
def choose_rule(W, U, choice, c, k, tau, rng):
    """:func:`choose_policy` from Python: the policy Eq. 4 (``SAMPLE``, ``ARGMAX``, with
    tau) or a rule beyond it (:data:`CHOICE_RULES`, with c) picks in episode k from the
    gains ``W`` and counts ``U``."""
    n = W.shape[0]
    P = np.empty((1, n))
    rng[0], j = choose_policy(PRQ(choice, c, tau, 0.0, 0), W.reshape(1, n), U.reshape(1, n), 0,
                              n, k, P, rng[0])
    return j


@njit
def probabilities(W, tau):
    """:func:`eq4_probabilities` from Python: Eq. 4's P for the gains ``W`` (1-D)."""
    n = W.shape[0]
    P = np.empty((1, n))
    eq4_probabilities(W.reshape(1, n), 0, n, tau, P)
    return P[0]


@njit
def select_action(q, rule, eps, tau, rng):
    """:func:`_select` from Python: one action of ``rule`` for the Q row ``q`` (1-D)."""
    rng[0], a = _select(q.reshape(1, -1), 0, rule, eps, tau, rng[0])
    return a


@njit
def start_state(starts, goal, rng):
    """:func:`_start` from Python."""
    rng[0], s = _start(starts, goal, rng[0])
    return s


@njit(cache=True)
def start_position(starts, goal, ncols, rng):
    """An episode's start from Python, drawn exactly as :func:`_episode` draws it:
    a uniform cell of ``starts`` other than the goal, a uniform position inside it.
    Returns (x, y)."""
    st, s = _start(starts, goal, rng[0])
    st, u = uniform(st)
    st, v = uniform(st)
    rng[0] = st
    return in_cell(s % ncols, u), in_cell(s // ncols, v)


@njit
def episode(world, learning, act, Q, goal, past, rng):
    """:func:`_episode` from Python: returns (discounted gain, steps)."""
    rng[0], g, n = _episode(world, learning, act, Q, goal, past, rng[0])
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
