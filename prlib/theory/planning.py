"""W*_Omega, the gain of an optimal policy (Definition 6), and bounds on it.

* :func:`transition_model`, :func:`value_iteration`  a cell-level planning model and
  its optimal policies.
* :func:`optimal_gain` (:class:`OptimalGain`)  W* estimated as the gain of the planned
  policy followed in the engine, bracketed by :func:`gain_upper_bound`, a valid upper
  bound built on :func:`min_moves`, and :func:`bfs_bound`, the naive shortest-path value.

Every function follows the readings it depends on: the ``wall`` rule of the
moves (:func:`prlib.kernels.move`) and the ``gain`` of a goal reached on the
h-th action (gamma**(h-1) or gamma**h).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from .. import kernels
from ..checks import PrlibError, check_array, check_float, check_int, check_integers, check_memory
from ..settings import QParams, Readings, checked
from ..domain import MOVES, OFFICE, Domain
from ..exploration import check_goals, dynamics, start_states
from .definitions import goal_states
from .estimators import policy_gain


# ----------------------------------------------------------------- a planning model
@checked
def transition_model(samples: int, seed: int, domain: Domain = OFFICE,
                     readings: Readings = Readings()) -> np.ndarray:
    """P[s, a, s'] of the cell-level process, estimated by Monte Carlo with the
    engine's own move (:func:`prlib.kernels.move`, under the ``wall`` reading)
    from ``samples`` uniform positions inside each free cell.  The true process
    also depends on the position inside the cell (the noise accumulates), so
    this is the model of a robot whose position is uniform in its cell: a
    planning model, not the truth.  Wall cells are absorbing (never visited).
    ``seed`` seeds one numpy generator for the positions and the moves' noise."""
    samples = check_int("samples", samples, 1)
    seed = check_int("seed", seed, 0)
    _, wall_rule = dynamics(readings)
    S, A, w = domain.n_states, domain.n_actions, domain.width
    check_memory(f"samples={samples}", domain.free_states.size * samples * 16 + S * A * S * 8)
    gen = np.random.default_rng(seed)
    pos = gen.random((domain.free_states.size, samples, 2))
    rng = np.array([gen.integers(np.iinfo(np.uint64).max, dtype=np.uint64, endpoint=True)])
    P = np.zeros((S, A, S))
    for i, s in enumerate(domain.free_states):
        cx, cy = s % w, s // w
        for a in range(A):
            for x, y in pos[i]:
                nx, ny = kernels.move(domain.wall, cx + x, cy + y, a, wall_rule, rng)
                P[s, a, int(ny) * w + int(nx)] += 1.0
    P /= samples
    for s in np.nonzero(P.sum(axis=2)[:, 0] == 0)[0]:
        P[s, :, s] = 1.0
    return P


@checked
def value_iteration(P: np.ndarray, goal_states, gamma: float = QParams().gamma,
                    readings: Readings = Readings(), tol: float = 1e-8,
                    max_iter: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """Optimal values and greedy policies of the model ``P`` for each goal state:
    reward on entering the goal, which is terminal, worth gamma**(h-1) on the
    h-th action (gamma**h under the ``gain`` reading ``h``; the policies are the
    same).  Returns (V goals x S, policies goals x S int8; ties: first action)."""
    gamma = check_float("gamma", gamma, 0.0, 1.0)
    tol = check_float("tol", tol, 0.0, low_open=True)
    gain_shift, _ = dynamics(readings)
    P = check_array("P", P)
    if P.ndim != 3 or P.shape[0] != P.shape[2]:
        raise PrlibError(f"P: expected states x actions x states, got shape {P.shape}")
    goals = check_integers("goal_states", goal_states).reshape(-1)
    if goals.size == 0:
        raise PrlibError("goal_states: need at least one goal state")
    S, A = P.shape[0], P.shape[1]
    if goals.size and (goals.min() < 0 or goals.max() >= S):
        raise PrlibError(f"goal_states: must be states in [0, {S - 1}]")
    P2 = np.ascontiguousarray(P.reshape(S * A, S))
    G = len(goals)
    target = np.zeros((S, G))  # reward + gamma V(s') per next state s'
    V = np.zeros((G, S))
    Qv = np.zeros((S, A, G))
    for _ in range(check_int("max_iter", max_iter, 1)):
        target[:] = gamma * V.T
        target[goals, np.arange(G)] = 1.0
        Qv = kernels.matmul(P2, target).reshape(S, A, G)  # not BLAS: its bits decide the arg max
        V_new = Qv.max(axis=1).T
        V_new[np.arange(G), goals] = 0.0
        done = np.abs(V_new - V).max() < tol
        V = V_new
        if done:
            break
    # rounded so that float noise in the last digits never decides a tie (first action wins)
    return V * gamma ** gain_shift, np.round(Qv, 10).argmax(axis=1).T.astype(np.int8)


# ----------------------------------------------------------------- bounds
def _gains(q: QParams, gain_shift: int) -> np.ndarray:
    """gain[h] = gamma**(h - 1 + gain_shift) of a goal reached on the h-th action (h = 1 .. H;
    gain[0] unused), as the engine computes it (:func:`prlib.kernels.powers`)."""
    return np.r_[0.0, kernels.powers(q.gamma, q.horizon + gain_shift)[gain_shift:]]


@checked
def bfs_distances(goal_state: int, domain: Domain = OFFICE) -> np.ndarray:
    """4-connected shortest-path moves from every cell to the goal (-1: unreachable)."""
    goal_state = int(check_goals([goal_state], domain)[0])
    h, w = domain.shape
    d = np.full(domain.n_states, -1, dtype=np.int64)
    d[goal_state] = 0
    queue = deque([goal_state])
    while queue:
        s = queue.popleft()
        x, y = s % w, s // w
        for dx, dy in MOVES:
            xx, yy = x + dx, y + dy
            if 0 <= xx < w and 0 <= yy < h and not domain.wall[yy, xx] and d[yy * w + xx] < 0:
                d[yy * w + xx] = d[s] + 1
                queue.append(yy * w + xx)
    return d


@checked
def bfs_bound(goals, q: QParams = QParams(), readings: Readings = Readings(),
              domain: Domain = OFFICE) -> np.ndarray:
    """The naive shortest-path value E[gamma**(d-1)] over uniform start cells
    (d = 4-connected BFS moves; gamma**d under the ``gain`` reading ``h``).
    NOT a valid bound in this domain: a move advances up to 1.2 cells, so a
    straight run can take fewer than d moves, and it drifts up to 0.2 across
    its direction, so one move can change both row and column (a diagonal
    step, two BFS moves).  Kept to show by how much the naive value is off;
    :func:`gain_upper_bound` is a valid bound."""
    gain_shift, _ = dynamics(readings)
    states = goal_states(goals, domain)
    out = np.zeros(len(states))
    gain = _gains(q, gain_shift)
    starts = start_states(readings, domain)
    for i, g in enumerate(states):
        d = bfs_distances(int(g), domain)[starts]
        d = d[d > 0]
        out[i] = (np.where(d <= q.horizon, gain[np.minimum(d, q.horizon)], 0.0).sum()
                  / (starts.size - int(np.isin(g, starts))))
    return out


def _shift_or(src: np.ndarray, dy: int, dx: int, out: np.ndarray, mask: np.ndarray) -> None:
    """out[..., y, x] |= src[..., y + dy, x + dx] & mask[y, x] (outside the array: False)."""
    H, W = src.shape[-2:]
    if abs(dy) >= H or abs(dx) >= W:
        return  # the shift leaves the array
    ys, yd = (slice(dy, H), slice(0, H - dy)) if dy >= 0 else (slice(0, H + dy), slice(-dy, H))
    xs, xd = (slice(dx, W), slice(0, W - dx)) if dx >= 0 else (slice(0, W + dx), slice(-dx, W))
    out[..., yd, xd] |= src[..., ys, xs] & mask[yd, xd]


def _path_open(free: np.ndarray, cy, cx, ky, kx) -> np.ndarray:
    """A necessary condition for a straight move from cell (cy, cx) to cell
    (cy + ky, cx + kx) not to pass through a wall (touching a corner aside):
    the cells it must cross, or one of each pair it must cross one of, are free."""
    h, w = free.shape

    def f(y, x):
        ok = (y >= 0) & (y < h) & (x >= 0) & (x < w)
        return ok & free[np.clip(y, 0, h - 1), np.clip(x, 0, w - 1)]

    sy, sx = np.sign(ky), np.sign(kx)
    ay, ax = np.abs(ky), np.abs(kx)
    out = np.ones(np.broadcast(cy, cx, ky, kx).shape, bool)
    diag = (ay == 1) & (ax == 1)
    out &= ~diag | f(cy, cx + kx) | f(cy + ky, cx)
    out &= ~((ax == 2) & (ay == 0)) | f(cy, cx + sx)
    out &= ~((ay == 2) & (ax == 0)) | f(cy + sy, cx)
    out &= ~((ax == 2) & (ay == 1)) | f(cy, cx + sx) | f(cy + ky, cx + sx)
    out &= ~((ay == 2) & (ax == 1)) | f(cy + sy, cx) | f(cy + sy, cx + kx)
    return out


@checked
def min_moves(goals, bins: int = 5, max_moves: int = QParams().horizon, domain: Domain = OFFICE,
              readings: Readings = Readings()) -> np.ndarray:
    """A lower bound on the moves any policy needs from each position to the goal.

    The cell is split into ``bins`` x ``bins`` sub-cells (side 1/bins).  A move
    in direction a from a sub-cell may land in every sub-cell its unit step
    plus noise in [-0.2, 0.2) per coordinate can reach from some point of the
    sub-cell (a superset of the true landing set), provided the landing cell is
    free and, under the ``wall`` reading ``path``, the straight path can avoid
    the walls (:func:`_path_open`, a necessary condition of the engine's rule);
    a blocked move leaves the robot in place, which never shortens a path.  Under
    the ``noise`` reading ``after`` the two stages are not one straight path, and
    a blocked unit move still drifts by its noise: every free landing cell is
    allowed, and so is the noise alone (a superset again).
    Backward breadth-first search over sub-cells then gives n(b) <= the fewest
    moves from any point of b.  Returns (goals x H*bins x W*bins),
    ``max_moves + 1`` where the goal cannot be reached within ``max_moves``.
    """
    bins = check_int("bins", bins, 1)
    max_moves = check_int("max_moves", max_moves, 1)
    states = goal_states(goals, domain)
    after = getattr(readings, "noise", "xy") == "after"
    path_rule = readings.wall == "path" and not after
    h, w = domain.shape
    free = domain.wall == 0
    # per sub-cell: a mask per move (4 (0.4 bins + 3)**2 of them), the search's arrays per goal
    check_memory(f"bins={bins}", (4 * (0.4 * bins + 3) ** 2 + 11 * len(states) + 48) * h * w * bins**2)
    fine_free = np.kron(free, np.ones((bins, bins), bool))
    noise = kernels.NOISE
    # Sub-cell offsets a move can reach: along the move floor(B(1-n)) .. ceil(B(1+n)),
    # across it floor(-Bn) .. ceil(Bn) (B = bins, n = noise).
    along = range(int(np.floor(bins * (1 - noise))), int(np.ceil(bins * (1 + noise))) + 1)
    if after:  # the noise alone, after a blocked unit move
        along = range(int(np.floor(-bins * noise)), along.stop)
    side = range(int(np.floor(-bins * noise)), int(np.ceil(bins * noise)) + 1)
    fy, fx = np.mgrid[0:h * bins, 0:w * bins]
    cy, cx = fy // bins, fx // bins
    steps = []  # (dy, dx, source mask) for every action and offset
    for (mx, my) in MOVES:
        for a in along:
            for s_ in side:
                dy, dx = my * a + (s_ if mx else 0), mx * a + (s_ if my else 0)
                ky, kx = (fy + dy) // bins - cy, (fx + dx) // bins - cx
                mask = fine_free & _path_open(free, cy, cx, ky, kx) if path_rule else fine_free
                steps.append((dy, dx, mask))
    G = len(states)
    n = np.full((G, h * bins, w * bins), max_moves + 1, dtype=np.int64)
    goal_mask = np.zeros((G, h * bins, w * bins), bool)
    for i, g in enumerate(states):
        gy, gx = divmod(int(g), w)
        goal_mask[i, gy * bins:(gy + 1) * bins, gx * bins:(gx + 1) * bins] = True
    target = goal_mask.copy()  # sub-cells from which k moves can suffice (and the goal)
    reach = np.zeros_like(target)
    for k in range(1, max_moves + 1):
        reach[:] = False
        land = target & fine_free
        for dy, dx, mask in steps:
            _shift_or(land, dy, dx, reach, mask)
        new = reach & ~goal_mask & (n > max_moves)
        if not new.any():
            break
        n[new] = k
        target |= new
    return n


@checked
def gain_upper_bound(goals, q: QParams = QParams(), readings: Readings = Readings(),
                     bins: int = 5, domain: Domain = OFFICE) -> np.ndarray:
    """A valid upper bound on W*_Omega: E[gamma**(n - 1)] (gamma**n under the ``gain``
    reading ``h``) over the start distribution (a uniform start cell other than the
    goal, by the ``starts`` reading; uniform position in it), n the lower bound on
    moves of :func:`min_moves`; 0 beyond the horizon."""
    gain_shift, _ = dynamics(readings)
    states = goal_states(goals, domain)
    n = min_moves(states, bins=bins, max_moves=q.horizon, domain=domain, readings=readings)
    gain = _gains(q, gain_shift)
    w = domain.width
    out = np.zeros(len(states))
    for i, g in enumerate(states):
        vals = []
        for s in start_states(readings, domain):
            if s == g:
                continue
            y, x = divmod(int(s), w)
            m = n[i, y * bins:(y + 1) * bins, x * bins:(x + 1) * bins]
            vals.append(np.where(m <= q.horizon, gain[np.minimum(m, q.horizon)], 0.0).mean())
        out[i] = np.mean(vals)
    return out


# ----------------------------------------------------------------- W*
@dataclass
class OptimalGain:
    """W*_Omega estimates per goal: ``W`` (gain of the planned policy), ``se``, ``upper``
    (valid bound), ``bfs`` (naive value), ``policy`` (goals x S, the planned policies)."""

    W: np.ndarray
    se: np.ndarray
    upper: np.ndarray
    bfs: np.ndarray
    policy: np.ndarray


@checked
def optimal_gain(goals, episodes: int, model_samples: int, model_seed: int, eval_seeds,
                 q: QParams = QParams(), readings: Readings = Readings(), domain: Domain = OFFICE,
                 n_threads: int | None = None) -> OptimalGain:
    """W*_Omega of each goal (Definition 6: the gain of an optimal policy).

    Value iteration on the Monte Carlo cell model of :func:`transition_model`
    (``model_samples`` per cell and action, ``model_seed``); its greedy policy is
    then followed in the engine for ``episodes`` episodes from random starts
    (:func:`prlib.theory.policy_gain`, one seed of ``eval_seeds`` per goal).  That
    is the gain of one policy, so it estimates W* from below; the valid upper
    bound :func:`gain_upper_bound` brackets it from above.
    """
    states = goal_states(goals, domain)
    P = transition_model(model_samples, model_seed, domain, readings)
    _, pol = value_iteration(P, states, q.gamma, readings)
    W, se = policy_gain(pol, states, eval_seeds, episodes, q, readings, domain, n_threads)
    return OptimalGain(W, se, gain_upper_bound(states, q, readings, domain=domain),
                       bfs_bound(states, q, readings, domain), pol)
