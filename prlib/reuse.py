"""Sec. 4: pi-reuse (Table 1), the reuse gain (Definition 4, Eq. 3) and
PRQ-Learning (Table 2).

The episode loop is :func:`prlib.kernels.episode`; this module sets its
arguments the way each table says.
"""
from __future__ import annotations

from dataclasses import asdict

import numpy as np

from . import kernels
from .domain import Domain, Task, as_task
from .exploration import QParams, Strategy, learn, threads
from .results import LearningResult, check_float, check_int, run_seeds


def check_policy(name: str, policy, domain: Domain) -> np.ndarray:
    """A policy as an int8 array of one action per state of ``domain``."""
    p = np.asarray(policy)
    S, A = domain.n_states, domain.n_actions
    if p.shape != (S,):
        raise ValueError(f"{name}: expected one action per state, shape ({S},) for a "
                         f"{domain.width}x{domain.height} domain, got shape {p.shape}")
    if not np.issubdtype(p.dtype, np.integer) or p.min() < 0 or p.max() >= A:
        raise ValueError(f"{name}: actions must be integers in [0, {A - 1}]")
    return p.astype(np.int8)


def check_reuse_params(psi, nu, eps=None) -> tuple[float, float, float | None]:
    psi = check_float("psi", psi, 0.0, 1.0)
    nu = check_float("nu", nu, 0.0, 1.0)
    if eps is not None:
        eps = check_float("eps", eps, 0.0, 1.0)
    return psi, nu, eps


def pi_reuse_probabilities(psi: float = 1.0, nu: float = 0.95, horizon: int = 100):
    """The three probabilities of a pi-reuse step (Sec. 6.1, Fig. 3) with
    epsilon = 1 - psi_h: past policy psi_h, new policy (1 - psi_h)**2 and
    random psi_h (1 - psi_h), for h = 0 .. H-1 (psi_h = psi nu**h)."""
    psi, nu, _ = check_reuse_params(psi, nu)
    h = np.arange(check_int("horizon", horizon, 1))
    psi_h = psi * nu ** h
    return {"past": psi_h, "new": (1 - psi_h) ** 2, "random": psi_h * (1 - psi_h)}


def pi_reuse(past_policy, task: Task | str, psi: float = 1.0, nu: float = 0.95,
             eps: float | None = None, runs: int = 10, seed: int = 0,
             episodes: int = 2000, horizon: int = 100, alpha: float = 0.05,
             gamma: float = 0.95, domain: Domain | None = None,
             n_threads: int | None = None) -> LearningResult:
    """pi-reuse (Table 1): learn ``task`` for K episodes biased by ``past_policy``.

    At step h the past policy acts with probability psi_h = psi nu**h (reset
    every episode), otherwise epsilon-greedy on the new Q with epsilon (the
    probability of the greedy action) = 1 - psi_h, or the fixed ``eps``.
    The result's ``W`` is the gain of each run (Table 1's W, Definition 4's
    reuse gain of the past policy); ``Q`` and ``policies()`` the new policy.
    """
    t = as_task(task, domain)
    psi, nu, eps = check_reuse_params(psi, nu, eps)
    past = check_policy("past_policy", past_policy, t.domain)
    q = QParams(alpha=alpha, gamma=gamma, episodes=episodes, horizon=horizon)
    runs = check_int("runs", runs, 1)
    rule = Strategy("pi-reuse", kernels.EGREEDY, eps0=0.0 if eps is None else eps)
    res = learn(np.full(runs, t.state), run_seeds(seed, runs), rule, q, domain=t.domain,
                library=past[None, :], past_index=np.zeros(runs, dtype=np.int64),
                psi=psi, nu=nu, eps_from_psi=eps is None, n_threads=n_threads)
    res.params = {"algorithm": "pi_reuse", "task": list(t.goal), "psi": psi, "nu": nu,
                  "eps": eps, "runs": runs, "seed": seed, **asdict(q)}
    return res


def reuse_gain(past_policy, task: Task | str, **kwargs) -> tuple[float, float]:
    """The reuse gain W_i of a policy on a task (Definition 4): the gain of a
    pi-reuse run with it, as (mean over runs, standard error)."""
    W = pi_reuse(past_policy, task, **kwargs).W
    return float(W.mean()), float(W.std(ddof=1) / np.sqrt(len(W))) if len(W) > 1 else 0.0


def most_useful_policy(library, task: Task | str, **kwargs) -> tuple[int, np.ndarray]:
    """Eq. 3: the index of the library policy of largest reuse gain on
    ``task``, and every policy's reuse gain."""
    policies = _policies(library)
    if len(policies) == 0:
        raise ValueError("library: empty; Eq. 3 needs at least one policy")
    W = np.array([reuse_gain(p, task, **kwargs)[0] for p in policies])
    return int(np.argmax(W)), W


def _policies(library) -> np.ndarray:
    """The (n x S) policy array of a PolicyLibrary or of a sequence of policies."""
    if hasattr(library, "policies"):
        return np.asarray(library.policies)
    return np.asarray(list(library)).reshape(len(library), -1) if len(library) else np.zeros((0, 0), np.int8)


def prq(goals: np.ndarray, seeds: np.ndarray, libraries: np.ndarray, lib_sizes: np.ndarray,
        q: QParams, tau0: float = 0.0, dtau: float = 0.05, psi: float = 1.0,
        nu: float = 0.95, domain: Domain | None = None, trace: bool = False,
        n_threads: int | None = None) -> LearningResult:
    """PRQ-Learning for many runs at once, each with its own goal and library.

    ``libraries[r, :lib_sizes[r]]`` are the policies run r reuses.  The one
    entry to :func:`prlib.kernels.prq_runs`; see :func:`prq_learning`.
    """
    from .domain import OFFICE

    d = domain or OFFICE
    psi, nu, _ = check_reuse_params(psi, nu)
    tau0 = check_float("tau0", tau0, 0.0)
    dtau = check_float("dtau", dtau, 0.0)
    goals = np.ascontiguousarray(goals, dtype=np.int64)
    seeds = np.ascontiguousarray(seeds, dtype=np.uint64)
    runs = seeds.shape[0]
    lib_sizes = np.ascontiguousarray(lib_sizes, dtype=np.int64)
    S, A, K = d.n_states, d.n_actions, q.episodes
    libraries = np.ascontiguousarray(libraries, dtype=np.int8)
    if libraries.ndim != 3 or libraries.shape[0] != runs or libraries.shape[2] != S:
        raise ValueError(f"libraries: expected shape (runs={runs}, n, {S}), got {libraries.shape}")
    if lib_sizes.shape != (runs,) or lib_sizes.min() < 0 or lib_sizes.max() > libraries.shape[1]:
        raise ValueError(f"lib_sizes: expected {runs} sizes in [0, {libraries.shape[1]}]")
    if libraries.shape[1] == 0:
        libraries = np.zeros((runs, 1, S), dtype=np.int8)
    n1 = libraries.shape[1] + 1
    Q = np.zeros((runs, S, A))
    gains = np.zeros((runs, K))
    steps = np.zeros((runs, K), dtype=np.int32)
    chosen = np.zeros((runs, K), dtype=np.int32)
    W = np.zeros((runs, n1))
    U = np.zeros((runs, n1))
    W_trace = np.zeros((runs, K if trace else 0, n1))
    P_trace = np.zeros((runs, K if trace else 0, n1))
    with threads(n_threads):
        kernels.prq_runs(seeds, goals, d.wall, d.free_states, libraries, lib_sizes,
                         tau0, dtau, K, q.horizon, psi, nu, q.alpha, q.gamma,
                         Q, gains, steps, chosen, W, U, W_trace, P_trace)
    extra = {"chosen": chosen, "W_final": W, "U_final": U, "lib_sizes": lib_sizes}
    if trace:
        extra.update(W_trace=W_trace, P_trace=P_trace)
    return LearningResult(gains, steps, Q, extra=extra)


def prq_learning(task: Task | str, library, tau0: float = 0.0, dtau: float = 0.05,
                 psi: float = 1.0, nu: float = 0.95, runs: int = 10, seed: int = 0,
                 episodes: int = 2000, horizon: int = 100, alpha: float = 0.05,
                 gamma: float = 0.95, domain: Domain | None = None, trace: bool = True,
                 n_threads: int | None = None) -> LearningResult:
    """PRQ-Learning (Table 2) on ``task`` reusing ``library``, ``runs`` times.

    Index 0 of W, U and P is Pi_Omega, the policy being learned; index i the
    i-th library policy.  Every episode samples a policy from the softmax of
    Eq. 4 (tau from ``tau0``, + ``dtau`` per episode): Pi_Omega gets a fully
    greedy Q-learning episode, a past policy a one-episode pi-reuse
    (epsilon = 1 - psi_h); then W_k <- (W_k U_k + R) / (U_k + 1).

    ``extra`` holds ``chosen`` (runs x K), ``W_final``/``U_final``
    (runs x n+1) and, with ``trace``, ``W_trace``/``P_trace`` (runs x K x n+1).
    An empty library is plain fully greedy Q-learning.
    """
    t = as_task(task, domain)
    pol = _policies(library)
    pol = (np.stack([check_policy(f"library[{i}]", p, t.domain) for i, p in enumerate(pol)])
           if len(pol) else np.zeros((0, t.domain.n_states), np.int8))
    q = QParams(alpha=alpha, gamma=gamma, episodes=episodes, horizon=horizon)
    runs = check_int("runs", runs, 1)
    res = prq(np.full(runs, t.state), run_seeds(seed, runs),
              np.broadcast_to(pol, (runs,) + pol.shape), np.full(runs, len(pol)), q,
              tau0=tau0, dtau=dtau, psi=psi, nu=nu, domain=t.domain, trace=trace,
              n_threads=n_threads)
    res.params = {"algorithm": "prq_learning", "task": list(t.goal), "library_size": len(pol),
                  "tau0": tau0, "dtau": dtau, "psi": psi, "nu": nu, "runs": runs,
                  "seed": seed, **asdict(q)}
    return res
