"""The gains Sec. 5.2 compares, estimated by running the engine.

* :func:`policy_gain`         the gain of following fixed policies (:func:`prlib.reuse.evaluate`).
* :func:`reuse_gains`         W_ij, the reuse gain of Pi_i on Omega_j (Definition 4), for pairs;
  :func:`reuse_gain_matrix` for every pair, :func:`replicated_estimate` a second,
  independent estimate of some pairs (its noise) and :func:`distance_asymmetry`.
* :func:`eta_exact_estimator` the eta (Eq. 7) the noise of the reference values alone costs.

The reuse gain is Definition 4 with a fixed parameter vector theta = (K, H,
psi, nu): ``q.episodes`` = K, ``q.horizon`` = H and ``reuse`` = (psi, nu),
from a new Q of zeros (Table 1's initialisation).  Every gain follows the
``gain`` reading and every move the ``wall`` reading (``readings``).  Every
random draw comes from the seeds the caller passes (named streams).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..checks import PrlibError, check_array, check_int, check_memory, check_seeds
from ..settings import QParams, Readings, ReuseParams, TheoryParams, checked
from ..domain import OFFICE, Domain, check_policies
from ..reuse import evaluate, mean_se, reuse_runs
from .definitions import asymmetry, goal_states, proper_execution, reuse_distance


def _seeds(seeds, n: int, what: str) -> np.ndarray:
    seeds = check_seeds("seeds", seeds)
    if len(seeds) != n:
        raise PrlibError(f"seeds: expected {n} seeds ({what}), got {len(seeds)}")
    return seeds


# ----------------------------------------------------------------- a fixed policy's gain
@checked
def policy_gain(policies, goals, seeds, episodes: int, q: QParams = QParams(),
                readings: Readings = Readings(), domain: Domain = OFFICE,
                n_threads: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The gain of following policy i on goal i without learning or exploring, over
    ``episodes`` episodes from random starts with seed ``seeds[i]``
    (:func:`prlib.reuse.evaluate`).  Returns (mean, standard error) per policy."""
    policies = check_policies("policies", policies, domain)
    states = goal_states(goals, domain)
    if len(states) != len(policies):
        raise PrlibError(f"goals: {len(states)} goals for {len(policies)} policies; need one each")
    episodes = check_int("episodes", episodes, 2)
    g = evaluate(policies, states, _seeds(seeds, len(states), "one per policy"), episodes, q,
                 readings, domain, n_threads)
    return mean_se(g)


# ----------------------------------------------------------------- Definition 4
def runs_per_pair(q: QParams, samples: int) -> int:
    """Kernel runs per (policy, task) pair of :func:`reuse_gains`: 1 for K = 1, else ``samples``."""
    return 1 if q.episodes == 1 else samples


@checked
def reuse_gains(policies, rows, goals, seeds, samples: int, q: QParams = QParams(),
                reuse: ReuseParams = ReuseParams(), readings: Readings = Readings(),
                domain: Domain = OFFICE, n_threads: int | None = None):
    """Reuse gain (Definition 4) of ``policies[rows[p]]`` on ``goals[p]`` for each pair p,
    with theta = (K = ``q.episodes``, H, psi, nu) and a new Q of zeros (Table 1).

    K = 1: ``samples`` independent one-episode pi-reuse runs per pair, run as one
    kernel run of ``samples`` episodes with alpha = 0 (one seed per pair).  That
    is exact, not an approximation: from Q = 0 every Q-target inside the first
    episode is 0 until the goal ends it, so one episode never changes the Q it
    acts on.  K > 1: ``samples`` pi-reuse runs of K episodes each (alpha =
    ``q.alpha``; ``samples`` seeds per pair, pair-major); W is the mean gain of
    a run.  Returns (mean, standard error) per pair (the error is NaN for a
    single run).
    """
    policies = check_policies("policies", policies, domain)
    rows = np.asarray(rows, dtype=np.int64).reshape(-1)
    states = goal_states(goals, domain)
    if rows.shape != states.shape:
        raise PrlibError(f"rows: {rows.shape[0]} rows for {states.shape[0]} goals; need one per pair")
    if rows.size and (rows.min() < 0 or rows.max() >= len(policies)):
        raise PrlibError(f"rows: indices must be in [0, {len(policies) - 1}]")
    samples = check_int("samples", samples, 2 if q.episodes == 1 else 1)
    n = len(rows)
    if q.episodes == 1:
        seeds = _seeds(seeds, n, "one per pair for K = 1")
        q1 = replace(q, alpha=0.0, episodes=samples)
        return mean_se(reuse_runs(policies, rows, states, seeds, q1, reuse, readings, domain,
                                  n_threads=n_threads).gains)
    seeds = _seeds(seeds, n * samples, f"{samples} per pair")
    idx = np.repeat(np.arange(n), samples)
    g = reuse_runs(policies, rows[idx], states[idx], seeds, q, reuse, readings, domain,
                   n_threads=n_threads).gains
    return mean_se(g.mean(axis=1).reshape(n, samples))


@checked
def reuse_gain_matrix(policies, goals, seeds, samples: int = 1, q: QParams = QParams(),
                      reuse: ReuseParams = ReuseParams(), readings: Readings = Readings(),
                      domain: Domain = OFFICE, n_threads: int | None = None):
    """W[i, j] = reuse gain of ``policies[i]`` on ``goals[j]`` (Definition 4), and its
    standard error; ``seeds`` row-major over the pairs (see :func:`reuse_gains`)."""
    policies = check_policies("policies", policies, domain)
    states = goal_states(goals, domain)
    n, m = len(policies), len(states)
    rows, cols = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    states = goal_states(goals, domain)
    W, se = reuse_gains(policies, rows.ravel(), states[cols.ravel()], seeds, samples, q, reuse,
                        readings, domain, n_threads)
    return W.reshape(n, m), se.reshape(n, m)


def replicate_pairs(n_square: int, pairs: int, seed: int) -> np.ndarray:
    """``pairs`` distinct pairs (i, j), i < j < ``n_square``, drawn uniformly (sorted)."""
    n_square = check_int("n_square", n_square, 2)
    seed = check_int("seed", seed, 0)
    check_memory(f"n_square={n_square}", 16 * n_square * (n_square - 1))
    iu = np.array(np.triu_indices(n_square, 1)).T
    pairs = check_int("pairs", pairs, 2, len(iu))
    return iu[np.sort(np.random.default_rng(seed).choice(len(iu), size=pairs, replace=False))]


@dataclass
class Replicate:
    """Two independent estimates of W_ij and W_ji for the pairs (``i[p]``, ``j[p]``):
    ``first`` and ``second`` (pairs x 2: W_ij, W_ji), and ``sd``, the standard
    deviation of one estimate pooled over them (var(W' - W'') = 2 sd**2)."""

    i: np.ndarray
    j: np.ndarray
    first: np.ndarray
    second: np.ndarray
    sd: float


@checked
def replicated_estimate(policies, goals, W, pick, seeds, samples: int = 1,
                        q: QParams = QParams(), reuse: ReuseParams = ReuseParams(),
                        readings: Readings = Readings(), domain: Domain = OFFICE,
                        n_threads: int | None = None) -> Replicate:
    """A second estimate of the pairs ``pick`` (p x 2, both directions) of the reuse-gain
    matrix ``W`` of ``policies`` on ``goals``, with fresh ``seeds`` (2 p pairs: the
    (i, j) directions first, then (j, i))."""
    pick = np.asarray(pick, dtype=np.int64)
    if pick.ndim != 2 or pick.shape[1] != 2 or len(pick) < 2:
        raise PrlibError(f"pick: expected (pairs >= 2) x 2 indices, got shape {pick.shape}")
    W = np.asarray(W, dtype=float)
    states = goal_states(goals, domain)
    rows = np.concatenate([pick[:, 0], pick[:, 1]])
    cols = np.concatenate([pick[:, 1], pick[:, 0]])
    Wr, _ = reuse_gains(policies, rows, states[cols], seeds, samples, q, reuse, readings, domain,
                        n_threads)
    p = len(pick)
    first = np.stack([W[pick[:, 0], pick[:, 1]], W[pick[:, 1], pick[:, 0]]], axis=1)
    second = np.stack([Wr[:p], Wr[p:]], axis=1)
    return Replicate(pick[:, 0], pick[:, 1], first, second,
                     float(np.sqrt(np.mean((first - second) ** 2) / 2)))


def distance_asymmetry(W, W_star, rep: Replicate, z: float = TheoryParams().z) -> dict:
    """:func:`prlib.theory.asymmetry` of the reuse distance of the square matrix ``W``
    (tasks x tasks) with the noise ``rep.sd`` and the split-half check of ``rep``."""
    W_star = np.asarray(W_star, dtype=float)
    D = reuse_distance(W, W_star)
    i, j = rep.i, rep.j
    # d_ij - d_ji = (W*_j - W_ij) - (W*_i - W_ji), from each of the two estimates
    A1 = (W_star[j] - rep.first[:, 0]) - (W_star[i] - rep.first[:, 1])
    A2 = (W_star[j] - rep.second[:, 0]) - (W_star[i] - rep.second[:, 1])
    return asymmetry(D, sd=rep.sd, replicate=(A1, A2), z=z)


# ----------------------------------------------------------------- Eq. 7's references
def eta_exact_estimator(W_max, se_max, W_pi, se_pi, draws: int, seed: int) -> np.ndarray:
    """The eta (Eq. 7) an exact estimator would get from the noise of the reference
    values alone: PRQ-Learning's estimates equal to the true W_max and W_Pi
    (taken as the measured values), the references W + e, e ~ N(0, se), cut at 0.
    Arrays (draws, *shape); NaN where an input is NaN."""
    draws = check_int("draws", draws, 1)
    seed = check_int("seed", seed, 0)
    try:
        arrs = np.broadcast_arrays(*(check_array(k, x, finite=False) for k, x in (
            ("W_max", W_max), ("se_max", se_max), ("W_pi", W_pi), ("se_pi", se_pi))))
    except ValueError as exc:
        if isinstance(exc, PrlibError):
            raise
        raise PrlibError(f"W_max, se_max, W_pi, se_pi: shapes do not broadcast ({exc})") from None
    W_max, se_max, W_pi, se_pi = arrs
    check_memory(f"draws={draws}", 3 * 8 * draws * W_max.size)
    if np.any(se_max < 0) or np.any(se_pi < 0):
        raise PrlibError("se_max, se_pi: standard errors must be >= 0")
    rng = np.random.default_rng(seed)
    e1 = rng.standard_normal((draws,) + W_max.shape) * se_max
    e2 = rng.standard_normal((draws,) + W_max.shape) * se_pi
    return proper_execution(W_max, np.maximum(W_max + e1, 0), W_pi, np.maximum(W_pi + e2, 0))
