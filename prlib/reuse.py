"""Sec. 4: pi-reuse (Table 1), the reuse gain (Definition 4, Eq. 3),
PRQ-Learning (Table 2), and the one way of evaluating a fixed policy.

The episode loops are :func:`prlib.kernels.learn_runs` (through
:func:`prlib.exploration.learn`) and :func:`prlib.kernels.prq_runs`; this
module sets their arguments the way each table says.
"""
from __future__ import annotations

from dataclasses import asdict

import numpy as np

from . import kernels
from .checks import (PrlibError, check_array, check_choice, check_float, check_int, check_integers,
                     check_memory, check_seeds, show)
from .settings import PRQParams, QParams, Readings, ReuseParams, checked
from .domain import OFFICE, Domain, Task, as_task, check_domain, check_policies, same_map
from .exploration import (Strategy, _learn, acting, check_goals, check_library, check_run_memory,
                          in_parallel, learning, per_run, start_states, threads, world)
from .progress import progress
from .results import LearningResult, run_seeds

#: Runs per kernel call when many runs carry their own Q (bounds memory).
CHUNK = 4096


# ---------------------------------------------------------------- validation
def check_policy(name: str, policy, domain: Domain) -> np.ndarray:
    """A policy as an int8 array of one action per state of ``domain``."""
    return check_policies(name, policy, domain, ndim=1)


def library_policies(library, domain: Domain, name: str = "library") -> np.ndarray:
    """The (n x S) int8 policies of a PolicyLibrary or of a sequence of policies,
    each checked against ``domain`` (an empty library gives n = 0)."""
    if isinstance(getattr(library, "domain", None), Domain):  # a PolicyLibrary
        if not same_map(library.domain, domain):
            raise PrlibError(f"{name}: a library of the domain {library.domain.name!r} "
                             f"({library.domain.width}x{library.domain.height}) cannot be reused on "
                             f"the domain {domain.name!r} ({domain.width}x{domain.height})")
        pols = library.policies
    elif isinstance(library, np.ndarray) and library.ndim == 2 or isinstance(library, (list, tuple)):
        pols = library
    else:
        raise PrlibError(f"{name}: expected a PolicyLibrary, a list of policies or an n x S array of "
                         f"actions, got {show(library)}")
    pols = [check_policy(f"{name}[{i}]", p, domain) for i, p in enumerate(pols)]
    return np.stack(pols) if pols else np.zeros((0, domain.n_states), np.int8)


def _chunked(n: int, chunk: int, desc: str):
    return progress(range(0, n, chunk), desc=desc, disable_below=2)


# ---------------------------------------------------------------- evaluation
@checked
def evaluate(policies, goals, seeds, episodes: int, q: QParams = QParams(),
             readings: Readings = Readings(), domain: Domain | None = None,
             n_threads: int | None = None, chunk: int = CHUNK) -> np.ndarray:
    """The gain (Eq. 1) of following fixed policies, without learning: run r
    follows ``policies[r]`` on goal ``goals[r]`` for ``episodes`` episodes from
    random starts, with its own seed ``seeds[r]`` (:func:`policy_gain` does it in
    one call for one policy and a task).

    ``goals`` is one task for every run (a task name such as ``"omega"``, a
    ``Task``, or a goal cell as a tuple ``(x, y)``) or an array of goal states,
    one per run.  ``seeds`` is one seed per run, or an int (``runs`` seeds are
    derived from it, :func:`prlib.results.run_seeds`).  ``policies`` is
    (runs x S) int8 actions, followed exactly, or (runs x S x A) action values,
    followed greedily with ties broken at random; one policy (S,) is followed in
    every run.  (Both are the kernel with alpha = 0: pi-reuse with psi = nu = 1,
    or 1-greedy.)  ``q`` gives gamma and H; ``domain`` defaults to the task's
    (the office for goal states).  Returns the per-episode gains (runs x episodes).
    """
    if isinstance(goals, (str, Task, tuple)):  # one task for every run
        t = as_task(goals, domain)
        domain, goals = t.domain, t.state
    domain = domain or OFFICE
    try:
        p = np.asarray(policies)
    except (TypeError, ValueError):
        raise PrlibError(f"policies: expected an array of policies, got {show(policies)}") from None
    one = p.ndim == 1  # one policy, followed in every run
    if one:
        p = p[None, :]
    if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
        seeds = run_seeds(int(seeds), len(p))
    episodes = check_int("episodes", episodes, 1)
    seeds = check_seeds("seeds", seeds)
    n = check_int("runs (len(seeds))", len(seeds), 1)
    goal_states = check_goals(goals, domain, start_states(readings, domain))
    if goal_states.shape not in ((), (1,), (n,)):
        raise PrlibError(f"goals: expected one goal state or one per seed ({n}), "
                         f"got shape {goal_states.shape}")
    goal_states = np.broadcast_to(goal_states, (n,))
    check_memory(f"runs={n}, episodes={episodes}", n * episodes * 8
                 + min(n, chunk) * (domain.n_states * domain.n_actions * 8 + episodes * 12))
    if one:
        p = np.broadcast_to(p, (n, p.shape[1]))
    S, A = domain.n_states, domain.n_actions
    is_q = p.ndim == 3
    if is_q:
        p = check_array("policies", p, (n, S, A))
    if not is_q:
        p = check_policies("policies", p, domain)
        if len(p) != n:
            raise PrlibError(f"policies: {len(p)} policies for {n} seeds; need one per run")
    return _evaluate(p, goal_states, seeds, episodes, q, readings, domain, n_threads, chunk)


def _evaluate(p, goal_states, seeds, episodes, q, readings, domain, n_threads, chunk=CHUNK) -> np.ndarray:
    """:func:`evaluate` on checked values: ``p`` (n x S) int8 policies or (n x S x A)
    action values, ``goal_states`` int64 and ``seeds`` uint64, one per run."""
    n, S, A = len(seeds), domain.n_states, domain.n_actions
    is_q = p.ndim == 3
    q0 = QParams(alpha=0.0, gamma=q.gamma, episodes=episodes, horizon=q.horizon)
    out = np.zeros((n, episodes))
    for a in _chunked(n, chunk, "evaluation runs"):
        b = min(a + chunk, n)
        if is_q:
            r = _learn(goal_states[a:b], seeds[a:b], Strategy("greedy", kernels.GREEDY), q0, readings,
                       domain, check_library(None, domain), np.full(b - a, -1, np.int64), 0.0, 1.0,
                       False, p[a:b].copy(), n_threads)
        else:
            r = _learn(goal_states[a:b], seeds[a:b], Strategy("follow", kernels.EGREEDY), q0, readings,
                       domain, per_run(p[a:b], np.int8), np.arange(b - a, dtype=np.int64), 1.0, 1.0,
                       True, np.zeros((b - a, S, A)), n_threads)
        out[a:b] = r.gains
    return out


def mean_se(gains: np.ndarray, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error of the mean along ``axis`` (NaN error for one value)."""
    gains = check_array("gains", gains, finite=False)
    if gains.ndim == 0:
        raise PrlibError("gains: expected an array of gains, got a number")
    axis = check_int("axis", axis, -gains.ndim, gains.ndim - 1)
    n = gains.shape[axis]
    se = gains.std(axis=axis, ddof=1) / np.sqrt(n) if n > 1 else np.full(np.delete(gains.shape, axis), np.nan)
    return gains.mean(axis=axis), se


# ---------------------------------------------------------------- pi-reuse, Table 1
@checked
def pi_reuse_probabilities(reuse: ReuseParams = ReuseParams(), horizon: int = QParams().horizon):
    """The three probabilities of a pi-reuse step (Sec. 6.1, Fig. 3) with
    epsilon = 1 - psi_h: past policy psi_h, new policy (1 - psi_h)**2 and
    random psi_h (1 - psi_h), at the h-th step, h = 1 .. H (psi_h = psi nu**(h-1)); row
    h - 1 of each returned array is step h."""
    horizon = check_int("horizon", horizon, 1, 2**31 - 1)
    check_memory(f"horizon={horizon}", 4 * 8 * horizon)
    # psi_h as the kernel's episode loop computes it, one product per step: the same bits on
    # any machine (numpy's ``nu ** h`` depends on the CPU's SIMD loops)
    psi_h = np.cumprod(np.r_[reuse.psi, np.full(horizon - 1, reuse.nu)])
    return {"past": psi_h, "new": (1 - psi_h) ** 2, "random": psi_h * (1 - psi_h)}


@checked
def reuse_runs(policies, past_index, goal_states, seeds, q: QParams = QParams(),
               reuse: ReuseParams = ReuseParams(), readings: Readings = Readings(),
               domain: Domain = OFFICE, Q0=None, eps: float | None = None,
               n_threads: int | None = None, chunk: int = CHUNK) -> LearningResult:
    """Many independent pi-reuse runs (Table 1): run r reuses
    ``policies[past_index[r]]`` on goal state ``goal_states[r]`` for
    ``q.episodes`` episodes from Q = 0 (or ``Q0[r]``).  At the h-th step (h = 1 .. H) the past
    policy acts with probability psi_h = psi nu**(h-1) (reset every episode),
    otherwise epsilon-greedy on the new Q with epsilon (the probability of the
    greedy action) = 1 - psi_h (Sec. 6.1), or the fixed ``eps``.  Runs go to
    the kernel ``chunk`` at a time, so the Q tables they carry stay small."""
    seeds = check_seeds("seeds", seeds)
    n = check_int("runs (len(seeds))", len(seeds), 1)
    goal_states = check_goals(goal_states, domain, start_states(readings, domain))
    past_index = check_integers("past_index", past_index, -1)
    for name, a in (("goal_states", goal_states), ("past_index", past_index)):
        if a.shape != (n,):
            raise PrlibError(f"{name}: expected one per seed ({n}), got shape {a.shape}")
    if eps is not None:
        eps = check_float("eps", eps, 0.0, 1.0)
    S, A = domain.n_states, domain.n_actions
    if Q0 is not None:
        Q0 = check_array("Q0", Q0, (n, S, A))
    check_run_memory(n, q.episodes, domain)
    library = check_library(policies, domain)
    past_index = check_integers("past_index", past_index, -1, len(library) - 1)
    return _reuse_runs(library, past_index, goal_states, seeds, q, reuse, readings, domain, Q0, eps,
                       n_threads, chunk)


def _reuse_runs(library, past_index, goal_states, seeds, q, reuse, readings, domain, Q0, eps,
                n_threads, chunk=CHUNK) -> LearningResult:
    """:func:`reuse_runs` on checked values (``library`` from
    :func:`prlib.exploration.check_library`, ``Q0`` float64 runs x S x A or None)."""
    n = len(seeds)
    S, A = domain.n_states, domain.n_actions
    rule = Strategy("pi-reuse", kernels.EGREEDY, eps0=0.0 if eps is None else eps)
    parts = []
    for a in _chunked(n, chunk, "pi-reuse runs"):
        b = min(a + chunk, n)
        Q = np.zeros((b - a, S, A)) if Q0 is None else np.array(Q0[a:b], dtype=np.float64)
        parts.append(_learn(goal_states[a:b], seeds[a:b], rule, q, readings, domain, library,
                            past_index[a:b], reuse.psi, reuse.nu, eps is None, Q, n_threads))
    if len(parts) == 1:
        return parts[0]
    return LearningResult(*(np.concatenate([getattr(r, k) for r in parts])
                            for k in ("gains", "steps", "Q")))


@checked
def pi_reuse(past_policy, task: Task | str, reuse: ReuseParams = ReuseParams(),
             eps: float | None = None, runs: int = 10, seed: int = 0, q: QParams = QParams(),
             readings: Readings = Readings(), domain: Domain | None = None, Q0=None,
             n_threads: int | None = None) -> LearningResult:
    """pi-reuse (Table 1): learn ``task`` for K episodes biased by ``past_policy``,
    ``runs`` times (see :func:`reuse_runs`).  The result's ``W`` is the gain of
    each run (Table 1's W, Definition 4's reuse gain of the past policy); ``Q``
    and ``policies()`` the new policy.  ``Q0`` (S x A, or runs x S x A)
    replaces Table 1's Q = 0 start."""
    t = as_task(task, domain)
    past = check_policy("past_policy", past_policy, t.domain)
    runs = check_int("runs", runs, 1)
    check_run_memory(runs, q.episodes, t.domain)
    if Q0 is not None:
        S, A = t.domain.n_states, t.domain.n_actions
        Q0 = check_array("Q0", Q0)
        if Q0.shape == (S, A):
            Q0 = np.broadcast_to(Q0, (runs, S, A))
        elif Q0.shape != (runs, S, A):
            raise PrlibError(f"Q0: expected shape ({S}, {A}) or (runs={runs}, {S}, {A}), got {Q0.shape}")
    if eps is not None:
        eps = check_float("eps", eps, 0.0, 1.0)
    goals = np.full(runs, check_goals([t.state], t.domain, start_states(readings, t.domain))[0])
    res = _reuse_runs(past[None, :], np.zeros(runs, np.int64), goals, run_seeds(seed, runs), q, reuse,
                      readings, t.domain, Q0, eps, n_threads)
    res.params = {"algorithm": "pi_reuse", "task": list(t.goal), **asdict(reuse), "eps": eps,
                  "runs": runs, "seed": seed, "Q0": Q0 is not None, **asdict(q), **asdict(readings)}
    return res


# ---------------------------------------------------------------- two gains of a past policy
def policy_gain(policy, task: Task | str, runs: int = 10, seed: int = 0, q: QParams = QParams(),
                readings: Readings = Readings(), domain: Domain | None = None,
                n_threads: int | None = None) -> tuple[float, float]:
    """The **greedy gain** of a policy on a task: the gain (Eq. 1) of *following* it,
    without learning or exploring, for K = ``q.episodes`` episodes from random starts,
    ``runs`` times; as (mean over runs, standard error).  How good the policy is on the
    task by itself.  Not the reuse gain (:func:`reuse_gain`, Definition 4), which is what
    a new policy learned *with its help* by pi-reuse gains.  ``task`` is a task name, a
    ``Task`` or a goal cell (x, y)."""
    t = as_task(task, domain)
    runs = check_int("runs", runs, 1)
    pol = check_policy("policy", policy, t.domain)
    W = evaluate(np.broadcast_to(pol, (runs, len(pol))), t.state, run_seeds(seed, runs), q.episodes,
                 q, readings, t.domain, n_threads).mean(axis=1)
    return float(W.mean()), float(W.std(ddof=1) / np.sqrt(runs)) if runs > 1 else 0.0


# ---------------------------------------------------------------- reuse gain, Def. 4, Eq. 3
@checked
def reuse_gain(past_policy, task: Task | str, **kwargs) -> tuple[float, float]:
    """The **reuse gain** W_i of a policy on a task (Definition 4): the gain (Eq. 1) of
    K episodes of pi-reuse (Table 1) that learn the task from Q = 0 biased by the
    policy, as (mean over runs, standard error); keyword arguments as :func:`pi_reuse`.
    What reusing the policy is worth to learning, not how good it is by itself
    (that is :func:`policy_gain`, the greedy gain).  ``task`` is a task name, a
    ``Task`` or a goal cell (x, y)."""
    W = pi_reuse(past_policy, task, **kwargs).W
    return float(W.mean()), float(W.std(ddof=1) / np.sqrt(len(W))) if len(W) > 1 else 0.0


@checked
def most_useful_policy(library, task: Task | str, **kwargs) -> tuple[int, np.ndarray]:
    """Eq. 3: the index of the library policy of largest reuse gain on
    ``task``, and every policy's reuse gain."""
    domain = check_domain("domain", kwargs.pop("domain", None))
    t = as_task(task, domain or getattr(library, "domain", None))  # a PolicyLibrary's own domain
    policies = library_policies(library, t.domain)
    if len(policies) == 0:
        raise PrlibError("library: empty; Eq. 3 needs at least one policy")
    W = np.array([reuse_gain(p, t, domain=t.domain, **kwargs)[0] for p in policies])
    return int(np.argmax(W)), W


# ---------------------------------------------------------------- PRQ-Learning, Table 2
@checked
def prq(goals: np.ndarray, seeds: np.ndarray, libraries: np.ndarray, lib_sizes: np.ndarray,
        q: QParams = QParams(), reuse: ReuseParams = ReuseParams(),
        prq_params: PRQParams = PRQParams(), readings: Readings = Readings(),
        domain: Domain = OFFICE, trace: bool = False,
        n_threads: int | None = None, rule: str | None = None, rule_c: float = 0.0) -> LearningResult:
    """PRQ-Learning for many runs at once, each with its own goal and library.

    ``libraries[r, :lib_sizes[r]]`` are the policies run r reuses.  The one
    entry to :func:`prlib.kernels.prq_runs`; see :func:`prq_learning`.  The
    readings honoured: ``eq4`` (sample or arg max), ``w_omega`` (with
    ``greedy``, W_0 weighs the last ``w_window`` episodes of Pi_Omega), and
    the dynamics (``wall``, ``gain``).  ``rule`` (one of
    :data:`prlib.kernels.CHOICE_RULES`, with its parameter ``rule_c``) replaces Eq. 4's
    choice of a policy (notebook 08); ``None`` keeps Eq. 4 under the ``eq4`` reading.
    """
    d = domain
    seeds = check_seeds("seeds", seeds)
    runs = check_int("runs (len(seeds))", seeds.shape[0], 1)
    starts = start_states(readings, d)
    goals = check_goals(goals, d, starts)
    if goals.shape != (runs,):
        raise PrlibError(f"goals: expected one goal state per run ({runs}), got shape {goals.shape}")
    lib_sizes = check_integers("lib_sizes", lib_sizes, 0)
    S, A, K = d.n_states, d.n_actions, q.episodes
    libraries = check_policies("libraries", libraries, d, ndim=3)
    n1 = libraries.shape[1] + 1
    check_run_memory(runs, K, d, per_episode=16 + (16 * n1 if trace else 0),
                     per_run=libraries[0].nbytes)
    if libraries.shape[0] != runs:
        raise PrlibError(f"libraries: expected one library per run, shape (runs={runs}, n, {S}), "
                         f"got {libraries.shape}")
    if lib_sizes.shape != (runs,) or lib_sizes.min() < 0 or lib_sizes.max() > libraries.shape[1]:
        raise PrlibError(f"lib_sizes: expected {runs} sizes in [0, {libraries.shape[1]}]")
    choice, rule_c = rule_code(rule, rule_c, readings)
    if rule == "fixed":
        check_fixed(rule_c, lib_sizes)
    return _prq(goals, seeds, libraries, lib_sizes, q, reuse, prq_params, readings, d, trace, n_threads,
                choice, rule_c)


def rule_code(rule: str | None, rule_c: float, readings: Readings) -> tuple[int, float]:
    """The kernels' code of the choice of a policy and its parameter, checked: Eq. 4's
    under the ``eq4`` reading when ``rule`` is None, else one of
    :data:`prlib.kernels.CHOICE_RULES` with ``rule_c`` >= 0."""
    if rule is None:
        return kernels.EQ4_CHOICES.index(readings.eq4), rule_c
    choice = kernels.CHOICE_RULES.index(check_choice("rule", rule, kernels.CHOICE_RULES))
    return choice, check_float("rule_c", rule_c, 0.0)


def check_fixed(rule_c: float, lib_sizes: np.ndarray) -> None:
    """The rule 'fixed' reuses policy ``rule_c``: an index every run's library has."""
    if rule_c != int(rule_c) or rule_c > lib_sizes.min():
        raise PrlibError(f"rule_c: the policy 'fixed' reuses, an integer in [0, {lib_sizes.min()}], "
                         f"got {rule_c}")


def _prq(goals, seeds, libraries, lib_sizes, q, reuse, prq_params, readings, d, trace, n_threads,
         choice, rule_c) -> LearningResult:
    """:func:`prq` on checked values: ``choice`` the kernels' code of the rule (Eq. 4's under
    the ``eq4`` reading, or one of :data:`prlib.kernels.CHOICE_RULES`) with its ``rule_c``."""
    runs = seeds.shape[0]
    S, A, K = d.n_states, d.n_actions, q.episodes
    n1 = libraries.shape[1] + 1
    Q = np.zeros((runs, S, A))
    gains = np.zeros((runs, K))
    steps = np.zeros((runs, K), dtype=np.int32)
    chosen = np.zeros((runs, K), dtype=np.int32)
    W = np.zeros((runs, n1))
    U = np.zeros((runs, n1))
    W_trace = np.zeros((runs, K if trace else 0, n1))
    P_trace = np.zeros((runs, K if trace else 0, n1))
    w_window = readings.w_window if readings.w_omega == "greedy" else 0
    runs_ = kernels.PRQRuns(per_run(seeds, np.uint64), per_run(goals, np.int64),
                            per_run(libraries, np.int8), per_run(lib_sizes, np.int64),
                            Q, gains, steps, chosen, W, U, W_trace, P_trace)
    prq_ = kernels.PRQ(choice, float(rule_c), float(prq_params.tau0), float(prq_params.dtau),
                       int(w_window))
    # Table 2: Pi_Omega's episode is fully greedy Q-learning; a past policy's is one episode
    # of pi-reuse with epsilon = 1 - psi_h.
    omega = acting(kernels.GREEDY, eps=1.0)
    past = acting(kernels.EGREEDY, psi=reuse.psi, nu=reuse.nu, eps_from_psi=True)
    with threads(n_threads):
        in_parallel(kernels.prq_runs, runs_, world(d, readings), learning(q, readings), prq_,
                    omega, past)
    extra = {"chosen": chosen, "W_final": W, "U_final": U, "lib_sizes": lib_sizes}
    if trace:
        extra.update(W_trace=W_trace, P_trace=P_trace)
    return LearningResult(gains, steps, Q, extra=extra)


@checked
def prq_learning(task: Task | str, library, runs: int = 10, seed: int = 0,
                 q: QParams = QParams(), reuse: ReuseParams = ReuseParams(),
                 prq_params: PRQParams = PRQParams(), readings: Readings = Readings(),
                 domain: Domain | None = None, trace: bool = True,
                 n_threads: int | None = None) -> LearningResult:
    """PRQ-Learning (Table 2) on ``task`` reusing ``library``, ``runs`` times.

    Index 0 of W, U and P is Pi_Omega, the policy being learned; index i the
    i-th library policy.  Every episode picks a policy by the softmax of Eq. 4
    (tau from ``tau0``, + ``dtau`` per episode): Pi_Omega gets a fully greedy
    Q-learning episode, a past policy a one-episode pi-reuse (epsilon =
    1 - psi_h); then W_k <- (W_k U_k + R) / (U_k + 1).

    ``extra`` holds ``chosen`` (runs x K), ``W_final``/``U_final``
    (runs x n+1) and, with ``trace``, ``W_trace``/``P_trace`` (runs x K x n+1):
    W after episode k and the P episode k was chosen with.
    An empty library is plain fully greedy Q-learning.  The first k episodes
    of a run do not depend on K, so a run with K = k gives the Q of episode k.
    """
    t = as_task(task, domain or getattr(library, "domain", None))  # a PolicyLibrary's own domain
    pol = library_policies(library, t.domain)
    runs = check_int("runs", runs, 1)
    check_run_memory(runs, q.episodes, t.domain, per_episode=16 + (16 * (len(pol) + 1) if trace else 0),
                     per_run=pol.nbytes)
    goals = np.full(runs, check_goals([t.state], t.domain, start_states(readings, t.domain))[0])
    res = _prq(goals, run_seeds(seed, runs), np.broadcast_to(pol, (runs,) + pol.shape),
               np.full(runs, len(pol), np.int64), q, reuse, prq_params, readings, t.domain, trace,
               n_threads, kernels.EQ4_CHOICES.index(readings.eq4), 0.0)
    res.params = {"algorithm": "prq_learning", "task": list(t.goal), "library_size": len(pol),
                  **asdict(prq_params), **asdict(reuse), "runs": runs, "seed": seed,
                  **asdict(q), **asdict(readings)}
    return res
