"""Sec. 5.2's definitions as functions of measured gains.

* :func:`reuse_distance` (Eq. 5) and :func:`asymmetry`: how far it is from symmetric.
* :func:`delta_similar` (Definition 6), :func:`delta_similar_to_library` (Definition 7)
  and :func:`similarity_asymmetry`: whether delta-similarity is a symmetric relation,
  the form in which Theorem 1's proof uses condition (ii).
* :func:`is_basis_library` (Definition 8) with its :class:`BasisCheck`.
* :func:`proper_execution` (Eq. 7, Definition 10) and :func:`optimality`.
* :func:`theorem3_bound` (Eq. 8) and :func:`theorem2_level` (Theorem 2's 2 eta delta).

Nothing here runs an episode: every function takes the gains it compares.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..checks import PrlibError, check_array, check_delta, check_float, check_integers
from ..settings import TheoryParams
from ..domain import Domain, as_task
from ..exploration import check_goals


def goal_states(goals, domain: Domain) -> np.ndarray:
    """The goal states of tasks given as Tasks, goal cells (x, y) or states (int64)."""
    if isinstance(goals, np.ndarray) and goals.ndim == 1 and np.issubdtype(goals.dtype, np.integer):
        states = goals.astype(np.int64)
    elif isinstance(goals, (str, bytes)) or not hasattr(goals, "__iter__"):
        raise PrlibError(f"goals: expected a list of Tasks, goal cells (x, y) or states, got {goals!r}"[:200])
    else:
        states = np.array([int(g) if isinstance(g, (int, np.integer)) else as_task(g, domain).state
                           for g in goals], dtype=np.int64)
    return check_goals(states, domain)


def nonneg(name: str, x) -> np.ndarray:
    """Gains as a float array: finite and >= 0 (NaN allowed: not measured)."""
    a = check_array(name, x, finite=False)
    if np.any(np.isinf(a)) or np.any(a < 0):
        raise PrlibError(f"{name}: gains must be finite and >= 0")
    return a


def check_eta(eta, name: str = "eta") -> np.ndarray:
    """A confidence eta of Eq. 7: in [0, 1]."""
    e = check_array(name, eta, finite=False)
    if np.any(np.isnan(e)) or np.any((e < 0) | (e > 1)):
        raise PrlibError(f"{name}: must be in [0, 1]")
    return e


# ----------------------------------------------------------------- Eq. 5
def reuse_distance(W, W_own) -> np.ndarray:
    """Eq. 5: d(Pi_i, Pi_j) = W_j - W_ij, with W_j = ``W_own[j]`` (the gain of
    task j's own, optimal policy: W*_j) and W_ij the reuse gain of Pi_i on Omega_j."""
    W = check_array("W", W, finite=False)
    W_own = check_array("W_own", W_own, finite=False)
    if W.ndim != 2 or W_own.shape != (W.shape[1],):
        raise PrlibError(f"W_own: expected one gain per task ({W.shape[1] if W.ndim == 2 else '?'}), "
                         f"got shape {W_own.shape}")
    return W_own[None, :] - W


def asymmetry(D, sd: float | None = None, replicate=None, z: float = TheoryParams().z) -> dict:
    """How far the reuse distance is from symmetric (Theorem 1, condition ii).

    Over the pairs i < j (the diagonal is not a pair): ``relative`` =
    ||D - D^T|| / ||D + D^T|| (Frobenius; 0 when symmetric), the mean and
    largest |d_ij - d_ji|.  With ``sd``, the standard deviation of one
    estimate d_ij: ``noise_relative``, the value ``relative`` would take from
    estimation noise alone, and ``significant_fraction``, the pairs with
    |d_ij - d_ji| > z sqrt(2) sd.  With ``replicate`` = (A1, A2), d_ij - d_ji
    of the same pairs from two independent estimates: ``split_half_r``, their
    correlation (about 0 if the asymmetry were noise, 1 if all structure).
    """
    D = check_array("D", D, finite=False)
    if D.ndim != 2 or D.shape[0] != D.shape[1] or D.shape[0] < 2:
        raise PrlibError(f"D: expected a square matrix of at least 2 tasks, got shape {D.shape}")
    z = check_float("z", z, 0.0)
    iu = np.triu_indices(D.shape[0], 1)
    diff = (D - D.T)[iu]
    # sums, not np.linalg.norm or np.corrcoef, which call BLAS: the same bits on any machine
    norm = max(float(np.sqrt(np.sum((D + D.T)[iu] ** 2))), 1e-300)
    out = {"relative": float(np.sqrt(np.sum(diff ** 2)) / norm),
           "mean_abs_diff": float(np.abs(diff).mean()), "max_abs_diff": float(np.abs(diff).max()),
           "pairs": int(diff.size)}
    if sd is not None:
        sd = check_float("sd", sd, 0.0)
        out["noise_relative"] = float(np.sqrt(2.0 * diff.size) * sd / norm)
        out["significant_fraction"] = float((np.abs(diff) > z * np.sqrt(2) * sd).mean())
    if replicate is not None:
        A1, A2 = (np.asarray(x, dtype=float).ravel() for x in replicate)
        if A1.shape != A2.shape or A1.size < 3:
            raise PrlibError(f"replicate: expected two equal-length arrays (>= 3), got {A1.shape}, {A2.shape}")
        a, b = A1 - A1.mean(), A2 - A2.mean()
        out["split_half_r"] = float(np.sum(a * b) / np.sqrt(np.sum(a * a) * np.sum(b * b)))
    return out


# ----------------------------------------------------------------- Definitions 6, 7
def delta_similar(W_i, W_star, delta):
    """Definition 6: Pi (optimal on Omega) is delta-similar to Pi_i iff W_i > delta W*_Omega,
    W_i the reuse gain of Pi_i on Omega.  Broadcasts."""
    delta = check_delta(delta)
    W_i, W_star = np.broadcast_arrays(nonneg("W_i", W_i), nonneg("W_star", W_star))
    return W_i > delta * W_star


def delta_similar_to_library(W_lib, W_star, delta):
    """Definition 7: delta-similar with respect to L iff delta-similar to some Pi_i in L.
    ``W_lib[..., i]`` = reuse gain of library policy i on the task (last axis = library)."""
    W_lib = np.asarray(W_lib, dtype=float)
    return delta_similar(W_lib, np.asarray(W_star, dtype=float)[..., None], delta).any(axis=-1)


def _se_like(se, W: np.ndarray) -> np.ndarray:
    se = np.zeros_like(W) if se is None else np.asarray(se, dtype=float)
    if se.ndim == 0:
        se = np.full_like(W, float(se))
    if se.shape != W.shape or np.any(~np.isfinite(se)) or np.any(se < 0):
        raise PrlibError(f"se: expected finite standard errors >= 0 of shape {W.shape} (or one number), "
                         f"got shape {se.shape}")
    return se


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
    W = nonneg("W", W)
    W_star = nonneg("W_star", W_star)
    if W.ndim != 2 or W.shape[0] != W.shape[1] or W_star.shape != (W.shape[0],):
        raise PrlibError(f"W, W_star: expected a square matrix and one W* per task, got {W.shape}, {W_star.shape}")
    delta = check_delta(delta)
    z = check_float("z", z, 0.0)
    se = _se_like(se, W)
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


# ----------------------------------------------------------------- Definition 8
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
    delta = check_delta(delta)
    W = nonneg("W", W)
    W_star = nonneg("W_star", W_star)
    if W.ndim != 2 or W_star.shape != (W.shape[1],):
        raise PrlibError(f"W_star: expected one W* per column of W ({W.shape}), got shape {W_star.shape}")
    own = check_integers("own", own)
    if own.shape != (W.shape[0],) or (own.size and (own.min() < 0 or own.max() >= W.shape[1])):
        raise PrlibError(f"own: expected {W.shape[0]} column indices in [0, {W.shape[1] - 1}]")
    se = np.zeros_like(W) if se is None else np.asarray(se, dtype=float)
    if se.shape != W.shape:
        raise PrlibError(f"se: expected shape {W.shape}, got {se.shape}")
    z = check_float("z", z, 0.0)
    pairs = [(i, k) for i, j in enumerate(own) for k in range(W.shape[0])
             if k != i and W[k, j] - z * se[k, j] > delta * W_star[j]]
    outside = np.setdiff1d(np.arange(W.shape[1]), own)
    if W.shape[0]:
        best = W[:, outside].argmax(axis=0)
        top, top_se = W[best, outside], se[best, outside]
    else:
        top = top_se = np.zeros(len(outside))
    uncovered = [int(j) for j, t, s in zip(outside, top, top_se) if t + z * s <= delta * W_star[j]]
    best_all = W.max(axis=0) if W.shape[0] else np.zeros(W.shape[1])
    coverage = np.where(W_star > 0, best_all / np.where(W_star > 0, W_star, 1), np.nan)
    return BasisCheck(delta, not pairs, not uncovered, pairs, uncovered, coverage, int(len(outside)))


def basis_levels(W, W_star, own) -> tuple[float, float]:
    """The levels x at which a library is an x-Basis-Library (Definition 8, point estimates):
    exactly ``overlap <= x < cover``.  ``overlap`` = max over library policies i and k != i of
    W[k, own[i]] / W*[own[i]] (condition i needs no member x-similar to another: 0 for one
    member); ``cover`` = min over the tasks j outside L of max_i W[i, j] / W*_j (condition ii:
    every other task x-similar to L; inf when no task is outside).  Arguments as in
    :func:`is_basis_library`; W* > 0."""
    W = nonneg("W", W)
    W_star = nonneg("W_star", W_star)
    own = np.asarray(own, dtype=np.int64)
    if W.ndim != 2 or W_star.shape != (W.shape[1],) or own.shape != (W.shape[0],) or not own.size:
        raise ValueError(f"W, W_star, own: expected n >= 1 policies x m tasks, m W*, n columns; got "
                         f"{W.shape}, {W_star.shape}, {own.shape}")
    if np.any(W_star <= 0):
        raise ValueError("W_star: every W* must be > 0")
    R = W / W_star[None, :]
    n = len(own)
    others = R[:, own][~np.eye(n, dtype=bool)]  # R[k, own[i]], k != i
    overlap = float(others.max()) if others.size else 0.0
    outside = np.setdiff1d(np.arange(W.shape[1]), own)
    cover = float(R[:, outside].max(axis=0).min()) if outside.size else float("inf")
    return overlap, cover


# ----------------------------------------------------------------- Definition 10, Eq. 7
def proper_execution(W_max_hat, W_max, W_pi_hat, W_pi) -> np.ndarray:
    """The largest eta in [0, 1] for which Eq. 7 holds:
    W^_max >= eta W_max, eta W^_max <= W_max, W^_Pi >= eta W_Pi, eta W^_Pi <= W_Pi.
    With non-negative gains that is min(1, W^/W, W/W^) over both pairs (a
    ratio with a zero denominator sets no limit; 0 vs a positive value gives 0).
    NaN where an input is NaN.  Definition 10 also asks Pi_Omega to be optimal;
    :func:`optimality` measures that separately."""
    named = [(n, nonneg(n, x)) for n, x in (
        ("W_max_hat", W_max_hat), ("W_max", W_max), ("W_pi_hat", W_pi_hat), ("W_pi", W_pi))]
    try:
        arrs = np.broadcast_arrays(*(x for _, x in named))
    except ValueError:
        raise PrlibError("W_max_hat, W_max, W_pi_hat, W_pi: shapes "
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
    W_pi, W_star = np.broadcast_arrays(nonneg("W_pi", W_pi), nonneg("W_star", W_star))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(W_star > 0, W_pi / np.where(W_star > 0, W_star, 1), np.nan)


# ----------------------------------------------------------------- Theorems 2, 3
def theorem3_bound(W_omega, eta, delta, W_star) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 8: the bound eta delta W*_Omega, and whether W_Omega > it."""
    delta = check_delta(delta)
    eta = check_eta(eta)
    W_omega, W_star = nonneg("W_omega", W_omega), nonneg("W_star", W_star)
    try:
        bound = eta * delta * W_star
        return bound, W_omega > bound
    except ValueError:
        raise PrlibError(f"W_omega, eta, W_star: shapes {np.shape(W_omega)}, {np.shape(eta)}, "
                         f"{np.shape(W_star)} do not broadcast") from None


def theorem3_runs(W_omega, eta, delta, W_star) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 8 on runs whose eta may be unmeasurable (NaN): the bound eta delta W*
    (NaN there) and whether W_Omega > it (False there: no confidence, no bound;
    taking eta = 0 instead would make the bound 0, which every run passes)."""
    eta = np.asarray(eta, dtype=float)
    nan = np.isnan(eta)
    bound, holds = theorem3_bound(W_omega, np.where(nan, 1.0, eta), delta, W_star)
    bound, holds = np.array(bound, dtype=float), np.array(holds, dtype=bool)
    nan = np.broadcast_to(nan, bound.shape)
    bound[nan] = np.nan
    holds[nan] = False
    return bound, holds


def theorem2_level(eta, delta) -> float:
    """Theorem 2's similarity level 2 eta delta of the library PLPR builds (may exceed 1,
    which lies outside Definition 6's range)."""
    eta = check_eta(eta)
    if eta.size != 1:
        raise PrlibError(f"eta: expected one number, got shape {eta.shape}")
    return 2.0 * float(eta.reshape(-1)[0]) * check_delta(delta)
