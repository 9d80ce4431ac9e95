"""Sec. 5.2: the theory of Policy Reuse as measurable quantities.

One function per definition, in the paper's terms:

* :func:`optimal_gain`        W*_Omega of a task (Definition 6), estimated, with a valid
  upper bound (:func:`gain_upper_bound`) and the naive shortest-path one (:func:`bfs_bound`).
* :func:`reuse_gains`, :func:`reuse_gain_matrix`
                              W_ij, the reuse gain of Pi_i on Omega_j (Definition 4).
* :func:`reuse_distance`      d(Pi_i, Pi_j) = W_j - W_ij (Eq. 5), :func:`asymmetry` of it
  and :func:`similarity_asymmetry` (the symmetry Theorem 1's condition ii needs).
* :func:`delta_similar`, :func:`delta_similar_to_library`   Definitions 6, 7.
* :func:`is_basis_library`    Definition 8, both conditions, with the violators.
* :func:`proper_execution`    the largest eta of Eq. 7 (Definition 10), and
  :func:`eta_exact_estimator`, the eta the noise of its reference values alone costs.
* :func:`theorem3_bound`      Eq. 8, W_Omega > eta delta W*_Omega.
* :func:`audit_plpr`, :func:`prq_held_out`  the measurements the checks of Theorems 1-3
  need for the libraries built by :func:`prlib.library.run_plpr`.

Gains follow the engine's convention: reaching the goal on the h-th action
gains gamma**(h-1).  The reuse gain is Definition 4 with a fixed parameter
vector theta = (K, H, psi, nu), from a new Q of zeros (Table 1's
initialisation).  Notebook 05 uses the paper's K = 2000 (the number
PRQ-Learning's W_i estimates); K = 1, the theta of every reuse call inside
Table 2 ("call pi-reuse(Pi_k, 1, H, psi, v)"), is the cheap default of
:func:`reuse_gains` and the notebook's sensitivity reading.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from . import kernels
from .domain import MOVES, OFFICE, Domain, as_task, check_policies
from .exploration import QParams, check_goals
from .results import check_float, check_int, run_seeds
from .reuse import follow_policies, reuse_runs

#: Runs per kernel call when many (policy, task) pairs are estimated (bounds memory: Q per run).
CHUNK = 4096


# ----------------------------------------------------------------- helpers
def _goal_states(goals, domain: Domain) -> np.ndarray:
    """Goal states of tasks, goal cells (x, y) or states, as an int64 array."""
    goals = list(goals) if not isinstance(goals, np.ndarray) else goals
    if isinstance(goals, np.ndarray) and goals.ndim == 1 and np.issubdtype(goals.dtype, np.integer):
        states = goals.astype(np.int64)
    else:
        states = np.array([as_task(g, domain).state if not isinstance(g, (int, np.integer)) else int(g)
                           for g in goals], dtype=np.int64)
    return check_goals(states, domain)


def _check_delta(delta, name: str = "delta") -> float:
    return check_float(name, delta, 0.0, 1.0)


def _nonneg(name: str, x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if np.any(~np.isfinite(a) & ~np.isnan(a)) or np.any(a < 0):
        raise ValueError(f"{name}: gains must be finite and >= 0")
    return a


def _mean_se(gains: np.ndarray, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    n = gains.shape[axis]
    se = gains.std(axis=axis, ddof=1) / np.sqrt(n) if n > 1 else np.zeros(gains.shape[:-1])
    return gains.mean(axis=axis), se


# ----------------------------------------------------------------- W* (Definition 6)
def policy_gain(policies, goals, episodes: int = 10000, runs: int = 10, seed: int = 0,
                horizon: int = 100, gamma: float = 0.95, domain: Domain = OFFICE,
                n_threads=None) -> tuple[np.ndarray, np.ndarray]:
    """Gain of following policy i greedily on goal i (no learning, no exploration):
    pi-reuse with psi = 1, nu = 1, alpha = 0, ``episodes`` episodes from random
    starts split over ``runs`` streams.  Returns (mean, standard error) per policy."""
    policies = check_policies("policies", policies, domain)
    states = _goal_states(goals, domain)
    if len(states) != len(policies):
        raise ValueError(f"goals: {len(states)} goals for {len(policies)} policies")
    episodes = check_int("episodes", episodes, 2)
    runs = check_int("runs", runs, 1, episodes)
    n = len(policies)
    idx = np.repeat(np.arange(n), runs)
    g = follow_policies(policies, idx, states[idx], run_seeds(seed, n * runs), -(-episodes // runs),
                        horizon, gamma, domain, n_threads, chunk=CHUNK)
    return _mean_se(g.reshape(n, -1))


def transition_model(samples: int = 400, seed: int = 0, domain: Domain = OFFICE) -> np.ndarray:
    """P[s, a, s'] of the cell-level process, estimated by Monte Carlo with the
    engine's own move (:func:`prlib.kernels.move`) from ``samples`` uniform
    positions inside each free cell.  The true process also depends on the
    position inside the cell (the noise accumulates), so this is the model of a
    robot whose position is uniform in its cell: a planning model, not the truth."""
    samples = check_int("samples", samples, 1)
    S, A, w = domain.n_states, domain.n_actions, domain.width
    P = np.zeros((S, A, S))
    rng = np.empty(1, np.uint64)
    rng[0] = np.uint64(run_seeds(seed, 1)[0])
    pos = np.random.default_rng(seed).random((domain.free_states.size, samples, 2))
    for i, s in enumerate(domain.free_states):
        cx, cy = s % w, s // w
        for a in range(A):
            for x, y in pos[i]:
                nx, ny = kernels.move(domain.wall, cx + x, cy + y, a, rng)
                P[s, a, int(ny) * w + int(nx)] += 1.0
    P /= samples
    for s in np.nonzero(P.sum(axis=2)[:, 0] == 0)[0]:  # walls: absorbing, never visited
        P[s, :, s] = 1.0
    return P


def value_iteration(P: np.ndarray, goal_states, gamma: float = 0.95, tol: float = 1e-8,
                    max_iter: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """Optimal values and greedy policies of the model ``P`` for each goal
    (reward 1 on entering the goal, which is terminal; the engine's gain
    convention).  Returns (V goals x S, policies goals x S int8)."""
    gamma = check_float("gamma", gamma, 0.0, 1.0)
    goals = np.asarray(goal_states, dtype=np.int64)
    S, A = P.shape[0], P.shape[1]
    P2 = P.reshape(S * A, S)
    G = len(goals)
    target = np.zeros((S, G))  # reward + gamma V(s') per next state s'
    V = np.zeros((G, S))
    for _ in range(max_iter):
        target[:] = gamma * V.T
        target[goals, np.arange(G)] = 1.0
        Qv = (P2 @ target).reshape(S, A, G)
        V_new = Qv.max(axis=1).T
        V_new[np.arange(G), goals] = 0.0
        done = np.abs(V_new - V).max() < tol
        V = V_new
        if done:
            break
    # rounded so that float noise in the last digits never decides a tie (first action wins)
    return V, np.round(Qv, 10).argmax(axis=1).T.astype(np.int8)


def bfs_distances(goal_state: int, domain: Domain = OFFICE) -> np.ndarray:
    """4-connected shortest-path moves from every cell to the goal (-1: unreachable)."""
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


def bfs_bound(goals, gamma: float = 0.95, horizon: int = 100, domain: Domain = OFFICE) -> np.ndarray:
    """The naive shortest-path bound E[gamma**(d-1)] over uniform start cells
    (d = 4-connected BFS moves).  NOT a valid bound in this domain: a move
    advances up to 1.2 cells, so a straight run can take fewer than d moves,
    and it drifts up to 0.2 across its direction, so one move can change both
    row and column (a diagonal step, two BFS moves).  Walls are no shortcut:
    the engine (:func:`prlib.kernels.move`) blocks a move whose straight path
    ends in or passes through a wall cell.  Kept to show by how much the naive
    value is off; see :func:`gain_upper_bound` for a valid bound."""
    gamma = check_float("gamma", gamma, 0.0, 1.0)
    horizon = check_int("horizon", horizon, 1)
    states = _goal_states(goals, domain)
    out = np.zeros(len(states))
    for i, g in enumerate(states):
        d = bfs_distances(int(g), domain)[domain.free_states]
        d = d[(d > 0)]
        out[i] = np.where(d <= horizon, gamma ** (d - 1.0), 0.0).sum() / (domain.free_states.size - 1)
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


def min_moves(goals, bins: int = 5, max_moves: int = 100, domain: Domain = OFFICE) -> np.ndarray:
    """A lower bound on the moves any policy needs from each position to the goal.

    The cell is split into ``bins`` x ``bins`` sub-cells (side 1/bins).  A move
    in direction a from a sub-cell may land in every sub-cell its unit step
    plus noise in [-0.2, 0.2) per coordinate can reach from some point of the
    sub-cell (a superset of the true landing set), provided the landing cell is
    free and the straight path can avoid the walls (:func:`_path_open`, a
    necessary condition of :func:`prlib.kernels.move`'s rule); a blocked move
    leaves the robot in place, which never shortens a path.  Backward
    breadth-first search over sub-cells then gives n(b) <= the fewest moves
    from any point of b.  Returns (goals x H*bins x W*bins), ``max_moves + 1``
    where the goal cannot be reached within ``max_moves``.
    """
    bins = check_int("bins", bins, 1)
    max_moves = check_int("max_moves", max_moves, 1)
    states = _goal_states(goals, domain)
    h, w = domain.shape
    free = domain.wall == 0
    fine_free = np.kron(free, np.ones((bins, bins), bool))
    noise = kernels.NOISE
    # Sub-cell offsets a move can reach: along the move floor(B(1-n)) .. ceil(B(1+n)),
    # across it floor(-Bn) .. ceil(Bn) (B = bins, n = noise).
    along = range(int(np.floor(bins * (1 - noise))), int(np.ceil(bins * (1 + noise))) + 1)
    side = range(int(np.floor(-bins * noise)), int(np.ceil(bins * noise)) + 1)
    fy, fx = np.mgrid[0:h * bins, 0:w * bins]
    cy, cx = fy // bins, fx // bins
    steps = []  # (dy, dx, source mask) for every action and offset
    for (mx, my) in MOVES:
        for a in along:
            for s_ in side:
                dy, dx = my * a + (s_ if mx else 0), mx * a + (s_ if my else 0)
                ky, kx = (fy + dy) // bins - cy, (fx + dx) // bins - cx
                steps.append((dy, dx, fine_free & _path_open(free, cy, cx, ky, kx)))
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


def gain_upper_bound(goals, gamma: float = 0.95, horizon: int = 100, bins: int = 5,
                     domain: Domain = OFFICE) -> np.ndarray:
    """A valid upper bound on W*_Omega: E[gamma**(n - 1)] over the start
    distribution (uniform free cell other than the goal, uniform position in
    it), n the lower bound on moves of :func:`min_moves`; 0 beyond the horizon."""
    gamma = check_float("gamma", gamma, 0.0, 1.0)
    horizon = check_int("horizon", horizon, 1)
    states = _goal_states(goals, domain)
    n = min_moves(states, bins=bins, max_moves=horizon, domain=domain)
    w = domain.width
    out = np.zeros(len(states))
    for i, g in enumerate(states):
        vals = []
        for s in domain.free_states:
            if s == g:
                continue
            y, x = divmod(int(s), w)
            m = n[i, y * bins:(y + 1) * bins, x * bins:(x + 1) * bins]
            vals.append(np.where(m <= horizon, gamma ** (m - 1.0), 0.0).mean())
        out[i] = np.mean(vals)
    return out


@dataclass
class OptimalGain:
    """W*_Omega estimates: ``W`` (gain of the planned policy), ``se``, ``upper``
    (valid bound), ``bfs`` (naive bound), ``policy`` (goals x S), ``method``."""

    W: np.ndarray
    se: np.ndarray
    upper: np.ndarray
    bfs: np.ndarray
    policy: np.ndarray
    method: str = ""

    def arrays(self) -> dict:
        return {"W": self.W, "se": self.se, "upper": self.upper, "bfs": self.bfs,
                "policy": self.policy, "method": np.array(self.method)}

    @classmethod
    def from_arrays(cls, a: dict) -> "OptimalGain":
        return cls(a["W"], a["se"], a["upper"], a["bfs"], a["policy"], str(a["method"]))


def optimal_gain(goals, episodes: int = 10000, model_samples: int = 400, seed: int = 0,
                 horizon: int = 100, gamma: float = 0.95, domain: Domain = OFFICE,
                 n_threads=None) -> OptimalGain:
    """W*_Omega of each goal (Definition 6: the gain of an optimal policy).

    Method: value iteration on the Monte Carlo cell model of
    :func:`transition_model`, whose greedy policy is then followed in the
    engine for ``episodes`` episodes from random starts (:func:`policy_gain`).
    That is the gain of one policy, so it estimates W* from below; the valid
    upper bound :func:`gain_upper_bound` brackets it from above.
    """
    states = _goal_states(goals, domain)
    P = transition_model(model_samples, seed, domain)
    _, pol = value_iteration(P, states, gamma)
    W, se = policy_gain(pol, states, episodes=episodes, seed=seed + 1, horizon=horizon,
                        gamma=gamma, domain=domain, n_threads=n_threads)
    method = (f"value iteration on a Monte Carlo cell model ({model_samples} samples per "
              f"cell and action), greedy policy followed for {episodes} episodes from random starts")
    return OptimalGain(W, se, gain_upper_bound(states, gamma, horizon, domain=domain),
                       bfs_bound(states, gamma, horizon, domain), pol, method)


# ----------------------------------------------------------------- reuse gain (Def. 4)
def reuse_gains(policies, rows, goals, samples: int = 100, K: int = 1, psi: float = 1.0,
                nu: float = 0.95, alpha: float = 0.05, gamma: float = 0.95, horizon: int = 100,
                seed: int = 0, domain: Domain = OFFICE, n_threads=None):
    """Reuse gain (Definition 4) of ``policies[rows[p]]`` on ``goals[p]`` for each pair p,
    with theta = (K, H, psi, nu) and a new Q of zeros (Table 1).

    K = 1: ``samples`` independent one-episode pi-reuse runs per pair, run as one
    kernel run of ``samples`` episodes with alpha = 0; that is exact, not an
    approximation: from Q = 0 every Q-target inside the first episode is 0
    until the goal ends it, so one episode never changes the Q it acts on.
    K > 1: ``samples`` pi-reuse runs of K episodes each (alpha as given); W is
    the mean gain of a run.  Returns (mean, standard error) per pair (the
    error is NaN for a single run).
    """
    policies = check_policies("policies", policies, domain)
    rows = np.asarray(rows, dtype=np.int64)
    states = _goal_states(goals, domain)
    if rows.shape != states.shape:
        raise ValueError(f"rows: {rows.shape} rows for {states.shape} goals; need one per pair")
    if rows.size and (rows.min() < 0 or rows.max() >= len(policies)):
        raise ValueError(f"rows: indices must be in [0, {len(policies) - 1}]")
    K = check_int("K", K, 1)
    samples = check_int("samples", samples, 2 if K == 1 else 1)
    psi, nu = check_float("psi", psi, 0.0, 1.0), check_float("nu", nu, 0.0, 1.0)
    n = len(rows)
    if K == 1:
        q = QParams(alpha=0.0, gamma=gamma, episodes=samples, horizon=horizon)
        g = reuse_runs(policies, rows, states, run_seeds(seed, max(n, 1))[:n], q, psi, nu, domain,
                       n_threads, chunk=CHUNK)
        return _mean_se(g)
    q = QParams(alpha=alpha, gamma=gamma, episodes=K, horizon=horizon)
    idx = np.repeat(np.arange(n), samples)
    g = reuse_runs(policies, rows[idx], states[idx],
                   run_seeds(seed, max(n * samples, 1))[:n * samples], q, psi, nu, domain,
                   n_threads, chunk=CHUNK)
    W = g.mean(axis=1).reshape(n, samples)
    if samples == 1:
        return W[:, 0], np.full(n, np.nan)
    return _mean_se(W)


def reuse_gain_matrix(policies, goals, **kwargs) -> tuple[np.ndarray, np.ndarray]:
    """W[i, j] = reuse gain of ``policies[i]`` on ``goals[j]`` (Definition 4), and its
    standard error; keyword arguments as :func:`reuse_gains`."""
    policies = np.asarray(policies)
    n, m = len(policies), len(goals)
    rows, cols = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    states = _goal_states(goals, kwargs.get("domain", OFFICE))
    W, se = reuse_gains(policies, rows.ravel(), states[cols.ravel()], **kwargs)
    return W.reshape(n, m), se.reshape(n, m)


def reuse_gain_replicated(policies, goals, n_square: int | None = None, pairs: int = 150,
                          **kwargs) -> dict:
    """The reuse gain matrix of ``policies`` on ``goals`` (one estimate per pair),
    plus a second, independent estimate of ``pairs`` random pairs i < j of the
    square part (the first ``n_square`` columns), both directions, for the
    noise: ``W``, ``sd`` (the standard deviation of one estimate, pooled over
    the replicated pairs: var(W' - W'') = 2 sd**2), and ``rep_i``, ``rep_j``,
    ``rep_1`` (n x 2: W_ij, W_ji from ``W``), ``rep_2`` (from the replicate).
    Keyword arguments as :func:`reuse_gains` (``seed`` seeds both)."""
    goals = list(goals)
    n = len(policies)
    n_square = min(n, len(goals)) if n_square is None else check_int("n_square", n_square, 2, min(n, len(goals)))
    seed = kwargs.pop("seed", 0)
    domain = kwargs.get("domain", OFFICE)
    W, _ = reuse_gain_matrix(policies, goals, seed=seed, **kwargs)
    iu = np.array(np.triu_indices(n_square, 1)).T
    pairs = check_int("pairs", pairs, 2, len(iu))
    pick = iu[np.sort(np.random.default_rng(seed).choice(len(iu), size=pairs, replace=False))]
    states = _goal_states(goals[:n_square], domain)
    rows = np.concatenate([pick[:, 0], pick[:, 1]])
    cols = np.concatenate([pick[:, 1], pick[:, 0]])
    Wr, _ = reuse_gains(policies, rows, states[cols], seed=seed + 1, **kwargs)
    rep_1 = np.stack([W[pick[:, 0], pick[:, 1]], W[pick[:, 1], pick[:, 0]]], axis=1)
    rep_2 = np.stack([Wr[:pairs], Wr[pairs:]], axis=1)
    sd = float(np.sqrt(np.mean((rep_1 - rep_2) ** 2) / 2))
    return {"W": W, "sd": np.array(sd), "rep_i": pick[:, 0], "rep_j": pick[:, 1],
            "rep_1": rep_1, "rep_2": rep_2}


def reuse_distance(W, W_own) -> np.ndarray:
    """Eq. 5: d(Pi_i, Pi_j) = W_j - W_ij, with W_j = ``W_own[j]`` (the gain of
    task j's own, optimal policy: W*_j) and W_ij the reuse gain of Pi_i on Omega_j."""
    W = np.asarray(W, dtype=float)
    W_own = np.asarray(W_own, dtype=float)
    if W.ndim != 2 or W_own.shape != (W.shape[1],):
        raise ValueError(f"W_own: expected one gain per task ({W.shape[1] if W.ndim == 2 else '?'}), "
                         f"got shape {W_own.shape}")
    return W_own[None, :] - W


def asymmetry(D, sd: float | None = None, replicate=None) -> dict:
    """How far the reuse distance is from symmetric (Theorem 1, condition ii).

    Over the pairs i < j (the diagonal is not a pair): ``relative`` =
    ||D - D^T|| / ||D + D^T|| (Frobenius; 0 when symmetric), the mean and
    largest |d_ij - d_ji|.  With ``sd``, the standard deviation of one
    estimate d_ij: ``noise_relative``, the value ``relative`` would take from
    estimation noise alone, and ``significant_fraction``, the pairs with
    |d_ij - d_ji| > 2 sqrt(2) sd.  With ``replicate`` = (A1, A2), d_ij - d_ji
    of the same pairs from two independent estimates: ``split_half_r``, their
    correlation (about 0 if the asymmetry were noise, 1 if all structure).
    """
    D = np.asarray(D, dtype=float)
    if D.ndim != 2 or D.shape[0] != D.shape[1]:
        raise ValueError(f"D: expected a square matrix, got shape {D.shape}")
    iu = np.triu_indices(D.shape[0], 1)
    diff = (D - D.T)[iu]
    norm = max(float(np.linalg.norm((D + D.T)[iu])), 1e-300)
    out = {"relative": float(np.linalg.norm(diff) / norm),
           "mean_abs_diff": float(np.abs(diff).mean()), "max_abs_diff": float(np.abs(diff).max()),
           "pairs": int(diff.size)}
    if sd is not None:
        sd = check_float("sd", sd, 0.0)
        out["noise_relative"] = float(np.sqrt(2.0 * diff.size) * sd / norm)
        out["significant_fraction"] = float((np.abs(diff) > 2 * np.sqrt(2) * sd).mean())
    if replicate is not None:
        A1, A2 = (np.asarray(x, dtype=float).ravel() for x in replicate)
        if A1.shape != A2.shape or A1.size < 3:
            raise ValueError(f"replicate: expected two equal-length arrays (>= 3), got {A1.shape}, {A2.shape}")
        out["split_half_r"] = float(np.corrcoef(A1, A2)[0, 1])
    return out


def similarity_asymmetry(W, W_star, delta, se=None, z: float = 0.0) -> dict:
    """The symmetry Theorem 1's proof uses: Pi_i delta-similar to Pi_j iff Pi_j to Pi_i.

    ``W[i, j]`` reuse gain of task i's policy on task j (square), ``W_star[j]``.
    Over the pairs i < j similar in at least one direction (Definition 6), the
    share similar in one direction only.  With standard errors ``se`` (of each
    W_ij; a number or a matrix) and ``z`` > 0, as in :func:`is_basis_library`:
    a direction counts as similar only if W_ij - z se > delta W*_j, as not
    similar only if W_ij + z se <= delta W*_j; a pair is one-way when one
    direction is similar and the other not similar by that margin, out of the
    pairs similar by the margin in at least one direction.  ``*_raw``: the
    same from the point estimates (z = 0).
    """
    W = _nonneg("W", W)
    W_star = _nonneg("W_star", W_star)
    if W.ndim != 2 or W.shape[0] != W.shape[1] or W_star.shape != (W.shape[0],):
        raise ValueError(f"W, W_star: expected a square matrix and one W* per task, got {W.shape}, {W_star.shape}")
    delta = _check_delta(delta)
    z = check_float("z", z, 0.0)
    se = np.zeros_like(W) if se is None else np.asarray(se, dtype=float)
    if se.ndim == 0:
        se = np.full_like(W, float(se))
    if se.shape != W.shape or np.any(~np.isfinite(se)) or np.any(se < 0):
        raise ValueError(f"se: expected finite standard errors >= 0 of shape {W.shape} (or one number), "
                         f"got shape {se.shape}")
    iu = np.triu_indices(W.shape[0], 1)
    thr = delta * W_star[None, :]

    def count(m):
        sim, not_sim = W - m > thr, W + m <= thr
        either = sim[iu] | sim.T[iu]
        one_way = (sim[iu] & not_sim.T[iu]) | (sim.T[iu] & not_sim[iu])
        n = int(either.sum())
        return n, int(one_way.sum()), float(one_way.sum() / n) if n else 0.0

    n, k, f = count(z * se)
    n0, k0, f0 = count(0.0 * se)
    return {"delta": delta, "z": z, "similar_pairs": n, "one_way": k, "one_way_fraction": f,
            "similar_pairs_raw": n0, "one_way_raw": k0, "one_way_fraction_raw": f0}


# ----------------------------------------------------------------- Definitions 6-8
def delta_similar(W_i, W_star, delta):
    """Definition 6: Pi (optimal on Omega) is delta-similar to Pi_i iff W_i > delta W*_Omega,
    W_i the reuse gain of Pi_i on Omega.  Broadcasts."""
    delta = _check_delta(delta)
    W_i, W_star = np.broadcast_arrays(_nonneg("W_i", W_i), _nonneg("W_star", W_star))
    return W_i > delta * W_star


def delta_similar_to_library(W_lib, W_star, delta):
    """Definition 7: delta-similar with respect to L iff delta-similar to some Pi_i in L.
    ``W_lib[..., i]`` = reuse gain of library policy i on the task (last axis = library)."""
    W_lib = np.asarray(W_lib, dtype=float)
    return delta_similar(W_lib, np.asarray(W_star, dtype=float)[..., None], delta).any(axis=-1)


@dataclass
class BasisCheck:
    """Result of :func:`is_basis_library`: both conditions of Definition 8 and who violates them.

    ``similar_pairs``: (i, k) with library policy i delta-similar to library
    policy k (condition i); ``uncovered``: columns of tasks outside L that no
    library policy covers (condition ii); ``coverage[j]`` = max_i W_ij / W*_j.
    """

    delta: float
    condition_i: bool
    condition_ii: bool
    similar_pairs: list = field(default_factory=list)
    uncovered: list = field(default_factory=list)
    coverage: np.ndarray = field(default_factory=lambda: np.zeros(0))
    n_tasks_outside: int = 0

    @property
    def is_basis(self) -> bool:
        return self.condition_i and self.condition_ii

    def summary(self) -> dict:
        return {"delta": self.delta, "condition_i": self.condition_i,
                "condition_ii": self.condition_ii, "is_basis": self.is_basis,
                "similar_pairs": len(self.similar_pairs), "uncovered": len(self.uncovered),
                "tasks_outside": self.n_tasks_outside}


def is_basis_library(W, W_star, delta, own, se=None, z: float = 0.0) -> BasisCheck:
    """Definition 8 on a task distribution given by the columns of ``W``.

    ``W[i, j]``: reuse gain of library policy i on task j (n x m); ``W_star[j]``:
    W* of task j; ``own[i]``: the column of the task library policy i solves.
    (i) no Pi_i in L is delta-similar w.r.t. L - Pi_i: W[k, own[i]] <= delta W*[own[i]]
    for every k != i; (ii) every task outside L is delta-similar w.r.t. L:
    max_i W[i, j] > delta W*_j.  With standard errors ``se`` and ``z`` > 0 a
    violation must exceed the threshold by ``z`` standard errors to count.
    """
    delta = _check_delta(delta)
    W = _nonneg("W", W)
    W_star = _nonneg("W_star", W_star)
    if W.ndim != 2 or W_star.shape != (W.shape[1],):
        raise ValueError(f"W_star: expected one W* per column of W ({W.shape}), got shape {W_star.shape}")
    own = np.asarray(own, dtype=np.int64)
    if own.shape != (W.shape[0],) or (own.size and (own.min() < 0 or own.max() >= W.shape[1])):
        raise ValueError(f"own: expected {W.shape[0]} column indices in [0, {W.shape[1] - 1}]")
    se = np.zeros_like(W) if se is None else np.asarray(se, dtype=float)
    if se.shape != W.shape:
        raise ValueError(f"se: expected shape {W.shape}, got {se.shape}")
    z = check_float("z", z, 0.0)
    pairs = []
    for i, j in enumerate(own):
        for k in range(W.shape[0]):
            if k != i and W[k, j] - z * se[k, j] > delta * W_star[j]:
                pairs.append((i, k))
    outside = np.setdiff1d(np.arange(W.shape[1]), own)
    best = W[:, outside].argmax(axis=0) if W.shape[0] else np.zeros(len(outside), int)
    top = W[best, outside] if W.shape[0] else np.zeros(len(outside))
    top_se = se[best, outside] if W.shape[0] else np.zeros(len(outside))
    uncovered = [int(j) for j, t, s in zip(outside, top, top_se) if t + z * s <= delta * W_star[j]]
    coverage = np.where(W_star > 0, (W.max(axis=0) if W.shape[0] else 0.0) / np.where(W_star > 0, W_star, 1), np.nan)
    return BasisCheck(delta, not pairs, not uncovered, pairs, uncovered, coverage, int(len(outside)))


# ----------------------------------------------------------------- Definition 10, Eq. 7
def proper_execution(W_max_hat, W_max, W_pi_hat, W_pi) -> np.ndarray:
    """The largest eta in [0, 1] for which Eq. 7 holds:
    W^_max >= eta W_max, eta W^_max <= W_max, W^_Pi >= eta W_Pi, eta W^_Pi <= W_Pi.
    With non-negative gains that is min(1, W^/W, W/W^) over both pairs (a
    ratio with a zero denominator sets no limit; 0 vs a positive value gives 0).
    NaN where an input is NaN.  Definition 10 also asks Pi_Omega to be optimal;
    :func:`optimality` measures that separately."""
    named = [(n, _nonneg(n, x)) for n, x in (
        ("W_max_hat", W_max_hat), ("W_max", W_max), ("W_pi_hat", W_pi_hat), ("W_pi", W_pi))]
    try:
        arrs = np.broadcast_arrays(*(x for _, x in named))
    except ValueError:
        raise ValueError("W_max_hat, W_max, W_pi_hat, W_pi: shapes "
                         f"{[x.shape for _, x in named]} do not broadcast") from None
    eta = np.ones(arrs[0].shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        for est, act in ((arrs[0], arrs[1]), (arrs[2], arrs[3])):
            eta = np.minimum(eta, np.where(act > 0, est / np.where(act > 0, act, 1), 1.0))
            eta = np.minimum(eta, np.where(est > 0, act / np.where(est > 0, est, 1), 1.0))
    nan = np.isnan(arrs[0]) | np.isnan(arrs[1]) | np.isnan(arrs[2]) | np.isnan(arrs[3])
    return np.where(nan, np.nan, eta)


def optimality(W_pi, W_star) -> np.ndarray:
    """W_Pi / W*: how close the learned policy is to optimal (Definition 10's first requirement)."""
    W_pi, W_star = np.broadcast_arrays(_nonneg("W_pi", W_pi), _nonneg("W_star", W_star))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(W_star > 0, W_pi / np.where(W_star > 0, W_star, 1), np.nan)


def check_eta(eta, name: str = "eta") -> np.ndarray:
    e = np.asarray(eta, dtype=float)
    if np.any(np.isnan(e)) or np.any((e < 0) | (e > 1)):
        raise ValueError(f"{name}: must be in [0, 1]")
    return e


def theorem3_bound(W_omega, eta, delta, W_star) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 8: the bound eta delta W*_Omega, and whether W_Omega > it."""
    delta = _check_delta(delta)
    eta = check_eta(eta)
    W_omega, W_star = _nonneg("W_omega", W_omega), _nonneg("W_star", W_star)
    try:
        bound = eta * delta * W_star
        return bound, W_omega > bound
    except ValueError:
        raise ValueError(f"W_omega, eta, W_star: shapes {np.shape(W_omega)}, {np.shape(eta)}, "
                         f"{np.shape(W_star)} do not broadcast") from None


def basis_delta_theorem2(eta, delta) -> float:
    """Theorem 2's similarity level 2 eta delta of the library PLPR builds."""
    return 2.0 * float(check_eta(eta)) * _check_delta(delta)


# ----------------------------------------------------------------- PLPR audits
def held_out_tasks(tasks, n: int = 20, seed: int = 0, domain: Domain = OFFICE) -> list:
    """``n`` new tasks for Theorem 3: room cells that are no goal of ``tasks``,
    drawn uniformly without replacement (fixed ``seed``), named ``new00`` ..."""
    from .domain import Task

    taken = {as_task(t, domain).goal for t in tasks}
    cells = [c for r in range(domain.n_rooms) for c in domain.room_cells(r) if c not in taken]
    n = check_int("n", n, 1, len(cells))
    pick = np.random.default_rng(seed).choice(len(cells), size=n, replace=False)
    return [Task(cells[i], name=f"new{k:02d}", domain=domain) for k, i in enumerate(sorted(pick))]


def library_members(result: dict, d: int, e: int) -> tuple[np.ndarray, np.ndarray]:
    """Positions (in execution e's order) whose policy joined the library, and
    their task indices, for delta index d of :func:`prlib.library.run_plpr`."""
    pos = np.nonzero(result["added"][d, e])[0]
    return pos, result["order"][e, pos]


def _confirm(policies, goal_states, confirm: int, K_learn: int, learn_runs: int, seed: int,
             **kw) -> dict:
    """Fresh reuse gains of ``policies[p]`` on ``goal_states[p]``: theta with K = 1
    (``confirm`` episodes) and, if ``K_learn`` > 1, theta with K = ``K_learn``."""
    n = np.arange(len(policies))
    out = dict(zip(("W_max", "W_max_se"), reuse_gains(policies, n, goal_states, samples=confirm,
                                                      seed=seed, **kw)))
    if K_learn > 1:
        out.update(zip(("W_max_learn", "W_max_learn_se"), reuse_gains(
            policies, n, goal_states, samples=learn_runs, K=K_learn, seed=seed + 1, **kw)))
    return out


def audit_plpr(result: dict, tasks, screen, confirm: int = 500, K_learn: int = 2000,
               learn_runs: int = 1, eval_episodes: int = 200, seed: int = 0, psi: float = 1.0,
               nu: float = 0.95, alpha: float = 0.05, gamma: float = 0.95, horizon: int = 100,
               domain: Domain = OFFICE, n_threads=None) -> dict:
    """Independent re-estimates for every PRQ-Learning execution of a PLPR result
    (:func:`prlib.library.run_plpr`), arrays [delta index, execution, position].

    ``W_max``: the reuse gain of the most similar policy of the library that
    PRQ-Learning reused there.  Which library member is the most similar is
    read from ``screen[i, j]`` (reuse gain of task i's optimal policy on task
    j, e.g. :func:`reuse_gain_matrix`); that member's *learned* policy is then
    re-estimated afresh (so the maximum of noisy numbers is not biased up):
    ``W_max`` with theta K = 1 (``confirm`` episodes), ``W_max_learn`` with
    theta K = ``K_learn`` (``learn_runs`` pi-reuse runs that learn, alpha).
    ``W_pi``: the gain of the learned policy followed greedily
    (``eval_episodes`` episodes).  Position 0 (empty library) is NaN.
    """
    tasks = [as_task(t, domain) for t in tasks]
    cols = _goal_states(tasks, domain)
    screen = np.asarray(screen, dtype=float)
    nd, ne, nt = result["added"].shape
    if screen.ndim != 2 or screen.shape[0] < nt or screen.shape[1] < nt:
        raise ValueError(f"screen: expected at least {nt} x {nt} reuse gains, got shape {screen.shape}")
    kw = dict(psi=psi, nu=nu, alpha=alpha, gamma=gamma, horizon=horizon, domain=domain,
              n_threads=n_threads)
    best_pol, best_goal, at = [], [], []
    for d in range(nd):
        for e in range(ne):
            pos, tid = library_members(result, d, e)
            for t in range(1, nt):
                n_lib = int(np.searchsorted(pos, t))  # library members added before t
                j = int(result["order"][e, t])
                i = int(np.argmax(screen[tid[:n_lib], j]))
                best_pol.append(result["policy"][d, e, pos[i]])
                best_goal.append(cols[j])
                at.append((d, e, t))
    conf = _confirm(np.array(best_pol), np.array(best_goal), confirm, K_learn, learn_runs,
                    seed, **kw)
    out = {}
    d_, e_, t_ = np.array(at).T
    for k, v in conf.items():
        out[k] = np.full((nd, ne, nt), np.nan)
        out[k][d_, e_, t_] = v
    goal_of = cols[result["order"]]  # (ne, nt)
    pol = result["policy"].reshape(nd * ne * nt, -1)
    Wp, sep = policy_gain(pol, np.broadcast_to(goal_of, (nd, ne, nt)).ravel(),
                          episodes=eval_episodes, runs=1, seed=seed + 3, horizon=horizon,
                          gamma=gamma, domain=domain, n_threads=n_threads)
    out["W_pi"], out["W_pi_se"] = Wp.reshape(nd, ne, nt), sep.reshape(nd, ne, nt)
    return out


def final_libraries(result: dict) -> tuple[np.ndarray, np.ndarray]:
    """The final library of every (delta, execution) of a PLPR result, zero-padded:
    (nd x ne x L x S policies, nd x ne sizes)."""
    nd, ne = result["added"].shape[:2]
    sizes = result["added"].sum(axis=2)
    libs = np.zeros((nd, ne, max(int(sizes.max()), 1), result["policy"].shape[-1]), np.int8)
    for d in range(nd):
        for e in range(ne):
            pos, _ = library_members(result, d, e)
            libs[d, e, :len(pos)] = result["policy"][d, e, pos]
    return libs, sizes


def prq_held_out(result: dict, held_out, screen, runs: int = 1, episodes: int = 2000,
                 tau0: float = 0.0, dtau: float = 0.05, psi: float = 1.0, nu: float = 0.95,
                 alpha: float = 0.05, gamma: float = 0.95, horizon: int = 100,
                 confirm: int = 500, learn_runs: int = 1, eval_episodes: int = 200,
                 seed: int = 0, domain: Domain = OFFICE, n_threads=None) -> dict:
    """Theorem 3's experiment: PRQ-Learning on each held-out task reusing each final
    library of ``result`` (``runs`` runs per pair), with what Eq. 7 and Eq. 8 need.

    ``screen[i, h]``: reuse gain of task i's optimal policy on held-out task h
    (picks the most similar library member, as in :func:`audit_plpr`).
    Returns arrays [d, e, held-out task, run]: ``W_omega`` (the average gain of
    the learning, Eq. 1), ``W_max_hat``/``W_pi_hat`` (PRQ-Learning's own
    max_i W_i and W_0), ``W_max``/``W_max_learn`` (the most similar member's
    reuse gain, re-estimated with theta K = 1 and K = ``episodes``), ``W_pi``
    (the learned policy followed greedily).
    """
    from .reuse import prq

    states = _goal_states(held_out, domain)
    nd, ne, nt = result["added"].shape
    nh = len(states)
    screen = np.asarray(screen, dtype=float)
    if screen.ndim != 2 or screen.shape[0] < nt or screen.shape[1] != nh:
        raise ValueError(f"screen: expected shape ({nt}, {nh}), got {screen.shape}")
    libs, sizes = final_libraries(result)
    L = libs.shape[2]
    shape = (nd, ne, nh, runs)
    dd, ee, hh, _ = (a.ravel() for a in np.meshgrid(*(np.arange(s) for s in shape), indexing="ij"))
    q = QParams(alpha=alpha, gamma=gamma, episodes=episodes, horizon=horizon)
    r = prq(states[hh], run_seeds(seed, dd.size), libs[dd, ee], sizes[dd, ee], q, tau0=tau0,
            dtau=dtau, psi=psi, nu=nu, domain=domain, n_threads=n_threads)
    Wf = r.extra["W_final"]
    lib_mask = np.arange(L)[None, :] < sizes[dd, ee][:, None]
    W_max_hat = np.where(lib_mask, Wf[:, 1:1 + L], -np.inf).max(axis=1)
    lib_tasks = np.zeros((nd, ne, L), np.int64)
    for d in range(nd):
        for e in range(ne):
            _, tid = library_members(result, d, e)
            lib_tasks[d, e, :len(tid)] = tid
    scr = np.where(lib_mask, screen[lib_tasks[dd, ee], hh[:, None]], -np.inf)
    best = np.argmax(scr, axis=1)
    kw = dict(psi=psi, nu=nu, alpha=alpha, gamma=gamma, horizon=horizon, domain=domain,
              n_threads=n_threads)
    out = _confirm(libs[dd, ee, best], states[hh], confirm, episodes, learn_runs, seed + 1, **kw)
    Wp, _ = policy_gain(r.policies(), states[hh], episodes=eval_episodes, runs=1, seed=seed + 3,
                        horizon=horizon, gamma=gamma, domain=domain, n_threads=n_threads)
    out.update(W_omega=r.W, W_max_hat=W_max_hat, W_pi_hat=Wf[:, 0], W_pi=Wp)
    return {k: np.asarray(v).reshape(shape) for k, v in out.items()}


# ----------------------------------------------------------------- Theorems 1-3
def library_basis(result: dict, W, W_star, delta, d: int, se=None, z: float = 0.0) -> list:
    """Definition 8 for the final library of every execution at delta index ``d``.

    ``W[i, j]`` is the reuse gain of task i's (optimal) policy on column j
    (the tasks of ``result``, then any held-out tasks), ``W_star[j]`` its W*.
    The library of an execution is the set of tasks whose policy PLPR kept;
    Theorem 1 premises that PRQ-Learning returns the optimal policy, so the
    library is checked with those tasks' optimal policies.  One
    :class:`BasisCheck` per execution.
    """
    W = np.asarray(W, dtype=float)
    out = []
    for e in range(result["added"].shape[1]):
        _, tid = library_members(result, d, e)
        out.append(is_basis_library(W[tid], W_star, delta, tid,
                                    None if se is None else np.asarray(se)[tid], z))
    return out


def theorem1_conditions(eta, optimal, one_way_fraction, lib_size, tol: float = 0.05,
                        last: int = 10, one_way_fraction_raw=None, eta_exact=None) -> dict:
    """Theorem 1's three conditions, measured for one delta.

    (i) every PRQ-Learning execution properly executed with confidence 1:
    the fraction of executions with eta >= 1 - ``tol`` and with the learned
    policy within ``tol`` of optimal (``optimal`` = W_Pi / W*); a NaN eta (not
    measurable) counts as not proper.  ``eta_exact`` (draws x executions, from
    :func:`eta_exact_estimator`): the eta an exact estimator would get from the
    noise of the reference values alone; reported as ``exact_pass`` (the share
    of (draw, execution) with eta >= 1 - ``tol``) and ``exact_median``;
    (ii) the reuse distance symmetric: ``one_way_fraction`` of
    :func:`similarity_asymmetry` <= ``tol`` (``one_way_fraction_raw``, the
    point-estimate reading, is reported only);
    (iii) infinitely many tasks: never true of a finite run; what can be seen
    is whether the library stopped growing: policies added over the ``last``
    tasks (``lib_size`` executions x tasks).
    """
    tol = check_float("tol", tol, 0.0, 1.0, high_open=True)
    eta = np.asarray(eta, dtype=float)
    optimal = np.asarray(optimal, dtype=float)
    if eta.shape != optimal.shape or eta.size == 0:
        raise ValueError(f"eta, optimal: expected two equal, non-empty shapes, got {eta.shape}, {optimal.shape}")
    lib_size = np.asarray(lib_size)
    if lib_size.ndim != 2 or lib_size.shape[1] < 2:
        raise ValueError(f"lib_size: expected executions x tasks (>= 2 tasks), got shape {lib_size.shape}")
    last = check_int("last", last, 1, lib_size.shape[1] - 1)
    ok = np.isfinite(eta)
    proper = ok & (np.where(ok, eta, 0) >= 1 - tol) & (np.nan_to_num(optimal) >= 1 - tol)
    growth = lib_size[:, -1] - lib_size[:, -1 - last]
    fin = eta[ok]
    i = {"holds": bool(proper.all()), "fraction_proper": float(proper.mean()),
         "eta_median": float(np.median(fin)) if fin.size else float("nan"),
         # the strict reading: eta is a confidence for every execution (NaN: none)
         "eta_min": float(fin.min()) if ok.all() else 0.0, "eta_nan": int((~ok).sum()),
         "optimal_median": float(np.nanmedian(optimal))}
    ex = None if eta_exact is None else np.asarray(eta_exact, dtype=float)
    if ex is not None and ex.shape[1:] != eta.shape:
        raise ValueError(f"eta_exact: expected draws x {eta.shape}, got {ex.shape}")
    if ex is not None and not np.isnan(ex).all():  # all NaN: references of unknown noise
        i["exact_pass"] = float(np.mean(np.nan_to_num(ex) >= 1 - tol))
        i["exact_median"] = float(np.nanmedian(ex))
    ii = {"holds": bool(one_way_fraction <= tol), "one_way_fraction": float(one_way_fraction)}
    if one_way_fraction_raw is not None:
        ii["one_way_fraction_raw"] = float(one_way_fraction_raw)
    return {"i": i, "ii": ii,
            "iii": {"holds": False, "tasks": int(lib_size.shape[1]),
                    "added_last": float(growth.mean()), "last": int(last)}}


def select_deltas(result: dict, deltas) -> dict:
    """The part of a :func:`prlib.library.run_plpr` result at the given deltas."""
    have = [float(d) for d in result["deltas"]]
    idx = []
    for d in deltas:
        d = _check_delta(d)
        if d not in have:
            raise ValueError(f"deltas: {d} not in the result's deltas {have}")
        idx.append(have.index(d))
    out = {k: (np.asarray(v)[idx] if k not in ("order", "deltas") else np.asarray(v))
           for k, v in result.items()}
    out["deltas"] = np.asarray(result["deltas"])[idx]
    return out


def distance_asymmetry(matrix: dict, W_star, n: int) -> dict:
    """:func:`asymmetry` of the reuse distance of the first ``n`` tasks of a
    :func:`reuse_gain_replicated` result, with its noise and split-half check."""
    W_star = np.asarray(W_star, dtype=float)[:n]
    D = reuse_distance(matrix["W"][:n, :n], W_star)
    i, j = matrix["rep_i"], matrix["rep_j"]
    # d_ij - d_ji = (W*_j - W_ij) - (W*_i - W_ji), from each of the two estimates
    A1 = (W_star[j] - matrix["rep_1"][:, 0]) - (W_star[i] - matrix["rep_1"][:, 1])
    A2 = (W_star[j] - matrix["rep_2"][:, 0]) - (W_star[i] - matrix["rep_2"][:, 1])
    return asymmetry(D, sd=float(matrix["sd"]), replicate=(A1, A2))


def eta_exact_estimator(W_max, se_max, W_pi, se_pi, draws: int = 200, seed: int = 0) -> np.ndarray:
    """The eta (Eq. 7) an exact estimator would get from the noise of the reference
    values alone: PRQ-Learning's estimates equal to the true W_max and W_Pi
    (taken as the measured values), the references W + e, e ~ N(0, se), cut at 0.
    Arrays (draws, *shape); NaN where an input is NaN."""
    draws = check_int("draws", draws, 1)
    arrs = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (W_max, se_max, W_pi, se_pi)))
    W_max, se_max, W_pi, se_pi = arrs
    if np.any(se_max < 0) or np.any(se_pi < 0):
        raise ValueError("se_max, se_pi: standard errors must be >= 0")
    rng = np.random.default_rng(seed)
    e1 = rng.standard_normal((draws,) + W_max.shape) * se_max
    e2 = rng.standard_normal((draws,) + W_max.shape) * se_pi
    return proper_execution(W_max, np.maximum(W_max + e1, 0), W_pi, np.maximum(W_pi + e2, 0))


def eta_of_plpr(result: dict, audit: dict, W_star_tasks, draws: int = 200, seed: int = 0) -> dict:
    """eta (Eq. 7) of every PRQ-Learning execution of a PLPR result, for both
    readings of the reuse gain (theta K = ``K_learn`` and K = 1), W_Pi / W*,
    and ``exact`` (draws x ...): the eta an exact estimator would get from the
    noise of the K_learn references (:func:`eta_exact_estimator`, each with its
    own standard error; NaN if W_max comes from a single run, whose standard
    error is unknown)."""
    W_star = np.asarray(W_star_tasks, dtype=float)[result["order"]][None]
    out = {"learn": proper_execution(result["W_max"], audit["W_max_learn"], result["W_omega"], audit["W_pi"]),
           "one": proper_execution(result["W_max"], audit["W_max"], result["W_omega"], audit["W_pi"]),
           "optimal": optimality(audit["W_pi"], np.broadcast_to(W_star, audit["W_pi"].shape)),
           "exact": eta_exact_estimator(audit["W_max_learn"], audit["W_max_learn_se"],
                                        audit["W_pi"], audit["W_pi_se"], draws, seed)}
    out["optimal"][:, :, 0] = np.nan  # position 0 is not a PRQ-Learning execution
    return out


def theorem3_arrays(held: dict, W_star_held, deltas) -> dict:
    """Eq. 8 on every held-out run of :func:`prq_held_out`, arrays [delta, ...]:
    ``eta`` (each run's own Eq. 7 confidence, theta K = ``episodes``; NaN where
    not measurable), ``bound`` = eta delta W* (NaN there), ``bound_eta1`` =
    delta W*, ``holds`` (False where eta is NaN: no confidence, no bound),
    ``holds_eta1``."""
    eta = proper_execution(held["W_max_hat"], held["W_max_learn"], held["W_pi_hat"], held["W_pi"])
    nan = np.isnan(eta)
    Ws = np.broadcast_to(np.asarray(W_star_held, dtype=float)[None, None, :, None], eta.shape)
    out = {k: np.zeros(eta.shape, dtype=bool if k.startswith("holds") else float)
           for k in ("bound", "bound_eta1", "holds", "holds_eta1")}
    out["eta"] = eta
    for d, delta in enumerate(deltas):
        out["bound"][d], out["holds"][d] = theorem3_bound(held["W_omega"][d], np.where(nan[d], 1.0, eta[d]),
                                                          delta, Ws[d])
        out["bound_eta1"][d], out["holds_eta1"][d] = theorem3_bound(
            held["W_omega"][d], np.ones_like(eta[d]), delta, Ws[d])
    out["bound"][nan] = np.nan
    out["holds"][nan] = False
    return out


def theorem_checks(result: dict, audit: dict, held: dict, W, W_star, n_tasks: int,
                   z: float = 2.0, se=None, tol: float = 0.05) -> tuple[dict, dict]:
    """Everything C14 and C15 need, per delta of ``result`` (see
    :func:`prlib.claims.check_theorems_1_2` and :func:`prlib.claims.check_theorem3`).

    ``W`` is the reuse gain matrix of the tasks' optimal policies on the tasks
    then the held-out tasks, ``W_star`` their W*, ``se`` the standard errors
    of ``W``; ``held`` is :func:`prq_held_out`'s result.  eta uses the reading
    of the reuse gain with theta K = ``K_learn`` (the paper's K).  Definition 8
    and the symmetry of delta-similarity count a violation only beyond ``z``
    standard errors.  Theorem 2's level 2 eta delta (:func:`basis_delta_theorem2`)
    is given for the strict reading (eta a confidence of every execution: the
    minimum) and the median one.
    """
    W = np.asarray(W, dtype=float)
    W_star = np.asarray(W_star, dtype=float)
    se_sq = None if se is None else np.asarray(se, dtype=float)[:n_tasks, :n_tasks]
    eta = eta_of_plpr(result, audit, W_star[:n_tasks])
    t3 = theorem3_arrays(held, W_star[n_tasks:], result["deltas"])
    c14, c15 = {}, {}
    for d, delta in enumerate(result["deltas"]):
        delta = float(delta)
        sim = similarity_asymmetry(W[:n_tasks, :n_tasks], W_star[:n_tasks], delta, se=se_sq,
                                   z=z if se is not None else 0.0)
        cond = theorem1_conditions(eta["learn"][d][:, 1:], eta["optimal"][d][:, 1:],
                                   sim["one_way_fraction"], result["lib_size"][d], tol=tol,
                                   one_way_fraction_raw=sim["one_way_fraction_raw"],
                                   eta_exact=eta["exact"][:, d, :, 1:])
        checks = library_basis(result, W, W_star, delta, d, se=se, z=z)
        frac = float(np.mean([c.is_basis for c in checks]))
        t2 = {}
        for reading, e in (("strict", cond["i"]["eta_min"]), ("median", cond["i"]["eta_median"])):
            level = basis_delta_theorem2(e, delta)
            t2[reading] = {"eta": e, "level": level, "basis_fraction": None if level > 1 else float(
                np.mean([c.is_basis for c in library_basis(result, W, W_star, level, d, se=se, z=z)]))}
        c14[delta] = {"conditions": cond, "similarity": sim, "basis_fraction": frac,
                      "condition_i_fraction": float(np.mean([c.condition_i for c in checks])),
                      "condition_ii_fraction": float(np.mean([c.condition_ii for c in checks])),
                      "similar_pairs_mean": float(np.mean([len(c.similar_pairs) for c in checks])),
                      # library order is insertion order: for a pair (i, k) with k < i, PLPR's
                      # Eq. 6 test at i's insertion saw k (an estimation error); with k > i it
                      # never tested that direction (the symmetry the proof assumes)
                      "pairs_tested_mean": float(np.mean([sum(k < i for i, k in c.similar_pairs)
                                                          for c in checks])),
                      "pairs_untested_mean": float(np.mean([sum(k > i for i, k in c.similar_pairs)
                                                            for c in checks])),
                      "uncovered_mean": float(np.mean([len(c.uncovered) for c in checks])),
                      "tasks_outside_mean": float(np.mean([c.n_tasks_outside for c in checks])),
                      "theorem2": t2}
        premise = bool(frac == 1.0 and cond["i"]["holds"])
        e3 = t3["eta"][d]
        weak = np.isnan(e3) | (e3 < 0.5)  # NaN: no confidence at all
        c15[delta] = {"fraction": float(t3["holds"][d].mean()),
                      "fraction_eta1": float(t3["holds_eta1"][d].mean()),
                      "eta_median": float(np.nanmedian(e3)), "eta_nan": int(np.isnan(e3).sum()),
                      # a bound with eta < 0.5 is below half of delta W*: nearly free to pass
                      "eta_below_half": float(weak.mean()),
                      "fraction_eta_at_least_half": float(t3["holds"][d][~weak].mean()) if (~weak).any() else None,
                      "premise": premise,
                      "W_omega_mean": float(held["W_omega"][d].mean()),
                      "bound_mean": float(np.nanmean(t3["bound"][d])),
                      "bound_eta1_mean": float(t3["bound_eta1"][d].mean())}
    return c14, c15
