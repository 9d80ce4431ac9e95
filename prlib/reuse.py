"""Sec. 4: pi-reuse (Table 1), the reuse gain (Definition 4, Eq. 3) and
PRQ-Learning (Table 2), plus the past policies Pi_1 .. Pi_5 of Fig. 4.

The episode loop is :func:`prlib.kernels.episode`; this module sets its
arguments the way each table says.
"""
from __future__ import annotations

from dataclasses import asdict

import numpy as np

from . import kernels
from .domain import OFFICE, Domain, Task, as_task, check_policies
from .exploration import (QParams, Strategy, check_goals, egreedy_strategy, greedy_strategy,
                          learn, threads)
from .results import LearningResult, check_float, check_int, run_seeds, seed_for


# ---------------------------------------------------------------- validation
def check_policy(name: str, policy, domain: Domain) -> np.ndarray:
    """A policy as an int8 array of one action per state of ``domain``."""
    return check_policies(name, policy, domain, ndim=1)


def check_reuse_params(psi, nu, eps=None) -> tuple[float, float, float | None]:
    """psi, nu (and eps, the probability of the greedy action) in [0, 1]."""
    psi = check_float("psi", psi, 0.0, 1.0)
    nu = check_float("nu", nu, 0.0, 1.0)
    if eps is not None:
        eps = check_float("eps", eps, 0.0, 1.0)
    return psi, nu, eps


def library_policies(library, domain: Domain, name: str = "library") -> np.ndarray:
    """The (n x S) int8 policies of a PolicyLibrary or of a sequence of policies,
    each checked against ``domain`` (an empty library gives n = 0)."""
    lib_domain = getattr(library, "domain", None)
    if lib_domain is not None and lib_domain.shape != domain.shape:
        raise ValueError(f"{name}: a library of a {lib_domain.shape} domain cannot be "
                         f"reused on a {domain.shape} domain")
    pols = getattr(library, "policies", library)
    pols = [check_policy(f"{name}[{i}]", p, domain) for i, p in enumerate(pols)]
    return np.stack(pols) if pols else np.zeros((0, domain.n_states), np.int8)


# ---------------------------------------------------------------- pi-reuse, Table 1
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
             gamma: float = 0.95, domain: Domain | None = None, Q0=None,
             n_threads: int | None = None) -> LearningResult:
    """pi-reuse (Table 1): learn ``task`` for K episodes biased by ``past_policy``.

    At step h the past policy acts with probability psi_h = psi nu**h (reset
    every episode), otherwise epsilon-greedy on the new Q with epsilon (the
    probability of the greedy action) = 1 - psi_h, or the fixed ``eps``.
    The result's ``W`` is the gain of each run (Table 1's W, Definition 4's
    reuse gain of the past policy); ``Q`` and ``policies()`` the new policy.
    ``Q0`` (S x A, or runs x S x A) replaces Table 1's Q = 0 start.
    """
    t = as_task(task, domain)
    psi, nu, eps = check_reuse_params(psi, nu, eps)
    past = check_policy("past_policy", past_policy, t.domain)
    q = QParams(alpha=alpha, gamma=gamma, episodes=episodes, horizon=horizon)
    runs = check_int("runs", runs, 1)
    if Q0 is not None:
        Q0 = np.asarray(Q0, dtype=np.float64)
        if Q0.ndim == 2:
            Q0 = np.broadcast_to(Q0, (runs,) + Q0.shape)
    rule = Strategy("pi-reuse", kernels.EGREEDY, eps0=0.0 if eps is None else eps)
    res = learn(np.full(runs, t.state), run_seeds(seed, runs), rule, q, domain=t.domain,
                library=past[None, :], past_index=np.zeros(runs, dtype=np.int64),
                psi=psi, nu=nu, eps_from_psi=eps is None, Q0=Q0, n_threads=n_threads)
    res.params = {"algorithm": "pi_reuse", "task": list(t.goal), "psi": psi, "nu": nu,
                  "eps": eps, "runs": runs, "seed": seed, "Q0": Q0 is not None, **asdict(q)}
    return res


#: The map of the Fig. 3 measurement: one free cell c = (1, 1) boxed in by
#: walls, and the goal (4, 1) out of reach behind two wall cells, so every
#: step starts in c.
SOURCE_MAP = "------\n-r--r-\n------\n"


def measure_pi_reuse_sources(psi: float = 1.0, nu: float = 0.95, horizon: int = 100,
                             runs: int = 20000, seed: int = 0, alpha: float = 1e-3,
                             n_threads: int | None = None) -> dict:
    """Measure, in the kernel, which source chose each action of a pi-reuse
    episode (the check of Fig. 3 that the implementation is the formula).

    The robot sits in the one free cell c of :data:`SOURCE_MAP` (every move
    bounces off a wall, the goal is unreachable).  The past policy always says
    N, the new Q is 1 for E and 0 elsewhere (E greedy), so at step h
    P(N) = psi_h + r/4, P(E) = (1 - psi_h)^2 + r/4, P(S) = P(W) = r/4 with
    r = psi_h (1 - psi_h) the random source.  The kernel does not report its
    actions, so they are read back from Q: with a small ``alpha`` each step
    changes Q(c, a) of its action a only (never enough to change the greedy
    action), and runs with the same seeds and horizons h and h + 1 agree on
    their first h steps, so the one entry in which they differ is the action
    of step h.  Returns per-step action frequencies ``freq`` (H x 4), their
    count ``runs``, and the estimated sources ``past`` = f_N - r/4,
    ``new`` = f_E - r/4, ``random`` = 2 (f_S + f_W).
    """
    from .domain import Domain

    psi, nu, _ = check_reuse_params(psi, nu)
    horizon = check_int("horizon", horizon, 1)
    runs = check_int("runs", runs, 1)
    alpha = check_float("alpha", alpha, 0.0, 1.0, low_open=True)
    d = Domain.from_text(SOURCE_MAP, name="pi-reuse sources")
    t = Task((4, 1), domain=d)
    c = d.state((1, 1))
    past = np.zeros(d.n_states, np.int8)  # N everywhere
    Q0 = np.zeros((runs, d.n_states, d.n_actions))
    Q0[:, :, 1] = 1.0  # E greedy, with a margin alpha never closes in H steps
    counts = np.zeros((horizon, d.n_actions), np.int64)
    seeds = run_seeds(seed, runs)  # the same seeds for every horizon
    rule = Strategy("pi-reuse", kernels.EGREEDY)
    before = Q0[:, c, :]
    for h in range(horizon):
        # pi_reuse(past, t, psi, nu, episodes=1, horizon=h + 1, Q0=Q0), seeds computed once
        res = learn(np.full(runs, t.state), seeds, rule,
                    QParams(alpha=alpha, episodes=1, horizon=h + 1), domain=d,
                    library=past[None, :], past_index=np.zeros(runs, np.int64),
                    psi=psi, nu=nu, eps_from_psi=True, Q0=Q0, n_threads=n_threads)
        after = res.Q[:, c, :]
        changed = after != before
        if not np.all(changed.sum(axis=1) == 1):
            raise RuntimeError("measure_pi_reuse_sources: a step did not change exactly "
                               "one Q entry; the measurement's assumptions do not hold")
        counts[h] = changed.sum(axis=0)
        before = after
    f = counts / runs
    r = 2.0 * (f[:, 2] + f[:, 3])
    return {"freq": f, "counts": counts, "runs": runs, "past": f[:, 0] - r / 4,
            "new": f[:, 1] - r / 4, "random": r}


# ---------------------------------------------------------------- reuse gain, Def. 4, Eq. 3
def reuse_gain(past_policy, task: Task | str, **kwargs) -> tuple[float, float]:
    """The reuse gain W_i of a policy on a task (Definition 4): the gain of a
    pi-reuse run with it, as (mean over runs, standard error)."""
    W = pi_reuse(past_policy, task, **kwargs).W
    return float(W.mean()), float(W.std(ddof=1) / np.sqrt(len(W))) if len(W) > 1 else 0.0


def most_useful_policy(library, task: Task | str, **kwargs) -> tuple[int, np.ndarray]:
    """Eq. 3: the index of the library policy of largest reuse gain on
    ``task``, and every policy's reuse gain."""
    t = as_task(task, kwargs.pop("domain", None))
    policies = library_policies(library, t.domain)
    if len(policies) == 0:
        raise ValueError("library: empty; Eq. 3 needs at least one policy")
    W = np.array([reuse_gain(p, t, **kwargs)[0] for p in policies])
    return int(np.argmax(W)), W


def reuse_runs(policies, past_index, goal_states, seeds, q: QParams, psi: float = 1.0,
               nu: float = 0.95, domain: Domain | None = None, n_threads: int | None = None,
               chunk: int = 4096) -> np.ndarray:
    """Many independent pi-reuse runs (Table 1, epsilon = 1 - psi_h): run r
    reuses ``policies[past_index[r]]`` on goal state ``goal_states[r]`` for
    ``q.episodes`` episodes from Q = 0.  Returns the per-episode gains
    (runs x episodes).  Runs go to the kernel ``chunk`` at a time, so the Q
    tables they carry stay small; a progress bar counts the chunks."""
    from .progress import progress

    d = domain or OFFICE
    psi, nu, _ = check_reuse_params(psi, nu)
    past_index = np.asarray(past_index, dtype=np.int64)
    goal_states = np.asarray(goal_states, dtype=np.int64)
    seeds = np.asarray(seeds, dtype=np.uint64)
    rule = Strategy("pi-reuse", kernels.EGREEDY)
    out = np.zeros((len(seeds), q.episodes))
    starts = range(0, len(seeds), chunk)
    for a in progress(starts, desc="pi-reuse runs", disable_below=2):
        b = a + chunk
        out[a:b] = learn(goal_states[a:b], seeds[a:b], rule, q, domain=d, library=policies,
                         past_index=past_index[a:b], psi=psi, nu=nu, eps_from_psi=True,
                         n_threads=n_threads).gains
    return out


def follow_policies(policies, past_index, goal_states, seeds, episodes: int, horizon: int = 100,
                    gamma: float = 0.95, domain: Domain | None = None,
                    n_threads: int | None = None, chunk: int = 4096) -> np.ndarray:
    """Run r follows the fixed policy ``policies[past_index[r]]`` on goal state
    ``goal_states[r]`` for ``episodes`` episodes, without learning: pi-reuse
    with psi = nu = 1 (the past policy acts at every step) and alpha = 0.
    Returns the per-episode gains (runs x episodes)."""
    q = QParams(alpha=0.0, gamma=gamma, episodes=episodes, horizon=horizon)
    return reuse_runs(policies, past_index, goal_states, seeds, q, psi=1.0, nu=1.0,
                      domain=domain, n_threads=n_threads, chunk=chunk)


def evaluate_policies(policies, task: Task | str, runs: int = 10, episodes: int = 1000,
                      seed: int = 0, horizon: int = 100, gamma: float = 0.95,
                      domain: Domain | None = None, n_threads: int | None = None) -> dict:
    """The gain of following each fixed policy on ``task`` (no learning):
    pi-reuse with psi = 1, nu = 1, alpha = 0, ``runs`` x ``episodes`` episodes
    per policy, all policies in one kernel call.  Returns ``gains``
    (n x runs*episodes), ``mean`` and ``se`` (standard error) per policy."""
    t = as_task(task, domain)
    pols = library_policies(policies, t.domain, name="policies")
    if len(pols) == 0:
        raise ValueError("policies: empty; nothing to evaluate")
    runs = check_int("runs", runs, 1)
    n = len(pols)
    g = follow_policies(pols, np.repeat(np.arange(n), runs), np.full(n * runs, t.state),
                        run_seeds(seed, n * runs), episodes, horizon, gamma, t.domain,
                        n_threads).reshape(n, -1)
    return {"gains": g, "mean": g.mean(axis=1), "se": g.std(axis=1, ddof=1) / np.sqrt(g.shape[1])}


def greedy_gain(Q, task: Task | str, episodes: int = 1000, seed: int = 0,
                horizon: int = 100, gamma: float = 0.95, domain: Domain | None = None,
                n_threads: int | None = None) -> np.ndarray:
    """The gain of following each Q (runs x S x A) fully greedily, ties broken
    at random, without learning (alpha = 0): the "W_Omega = average reward
    received when following Pi_Omega greedily" reading of Sec. 4.3.  One
    value per Q, each over ``episodes`` episodes."""
    t = as_task(task, domain)
    Q = np.asarray(Q, dtype=np.float64)
    if Q.ndim != 3 or Q.shape[1:] != (t.domain.n_states, t.domain.n_actions):
        raise ValueError(f"Q: expected shape (runs, {t.domain.n_states}, {t.domain.n_actions}), "
                         f"got {Q.shape}")
    q = QParams(alpha=0.0, gamma=gamma, episodes=episodes, horizon=horizon)
    res = learn(np.full(len(Q), t.state), run_seeds(seed, len(Q)), greedy_strategy(), q,
                domain=t.domain, Q0=Q, n_threads=n_threads)
    return res.W


# ---------------------------------------------------------------- PRQ-Learning, Table 2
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
    seeds = np.ascontiguousarray(seeds, dtype=np.uint64).reshape(-1)
    runs = check_int("runs (len(seeds))", seeds.shape[0], 1)
    goals = check_goals(goals, d)
    if goals.shape != (runs,):
        raise ValueError(f"goals: expected one goal state per run ({runs}), got shape {goals.shape}")
    lib_sizes = np.ascontiguousarray(lib_sizes, dtype=np.int64)
    S, A, K = d.n_states, d.n_actions, q.episodes
    libraries = check_policies("libraries", libraries, d, ndim=3)
    if libraries.shape[0] != runs:
        raise ValueError(f"libraries: expected one library per run, shape (runs={runs}, n, {S}), "
                         f"got {libraries.shape}")
    if lib_sizes.shape != (runs,) or lib_sizes.min() < 0 or lib_sizes.max() > libraries.shape[1]:
        raise ValueError(f"lib_sizes: expected {runs} sizes in [0, {libraries.shape[1]}]")
    n1 = libraries.shape[1] + 1
    if libraries.shape[1] == 0:  # the kernel wants one (never used) policy slot
        libraries = np.zeros((runs, 1, S), dtype=np.int8)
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
    (runs x n+1) and, with ``trace``, ``W_trace``/``P_trace`` (runs x K x n+1):
    W after episode k and the P episode k was chosen with.
    An empty library is plain fully greedy Q-learning.  The first k episodes
    of a run do not depend on K, so a run with K = k gives the Q of episode k.
    """
    t = as_task(task, domain)
    pol = library_policies(library, t.domain)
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


def prq_greedy_gains(task: Task | str, library, checkpoints, eval_episodes: int = 1000,
                     eval_seed: int = 1, **kwargs) -> np.ndarray:
    """The greedy gain (:func:`greedy_gain`) of the Q that PRQ-Learning has
    after each of ``checkpoints`` episodes, per run: (len(checkpoints) x runs).
    The other reading of Fig. 5's W_Omega (NOTES.md): the current policy's
    gain, which forgets the poor early episodes Table 2's running mean keeps.
    ``kwargs`` go to :func:`prq_learning` (same seed: the same runs)."""
    t = as_task(task, kwargs.pop("domain", None))
    kwargs.pop("episodes", None)
    out = []
    for c in checkpoints:
        c = check_int("checkpoints", c, 0)
        if c == 0:
            runs = check_int("runs", kwargs.get("runs", 10), 1)
            Q = np.zeros((runs, t.domain.n_states, t.domain.n_actions))
        else:
            Q = prq_learning(t, library, episodes=c, trace=False, **kwargs).Q
        out.append(greedy_gain(Q, t, episodes=eval_episodes, seed=eval_seed,
                               horizon=kwargs.get("horizon", 100), gamma=kwargs.get("gamma", 0.95),
                               n_threads=kwargs.get("n_threads")))
    return np.array(out)


# ---------------------------------------------------------------- past policies of Fig. 4
#: The tasks whose policies make the libraries of Fig. 4 (Pi_1 .. Pi_5).
PAST_TASKS = ("omega1", "omega2", "omega3", "omega4", "omega5")


def past_policy_stats(seed: int = 2013, episodes: int = 50000, runs: int = 10,
                      eval_runs: int = 10, eval_episodes: int = 2000, horizon: int = 100,
                      alpha: float = 0.05, gamma: float = 0.95, tasks=PAST_TASKS,
                      n_threads: int | None = None) -> dict:
    """Learn the "past optimal policies" Pi_1 .. Pi_5 of Fig. 4 (Sec. 4.3) and
    measure them; cached as ``.npz`` keyed by every argument (but threads).

    For each task, ``runs`` epsilon-greedy Q-learning runs of ``episodes``
    episodes (the paper's schedule stretched: epsilon, the probability of the
    greedy action, from 0 to 1 over the runs' episodes).  The greedy policy of
    each run is evaluated on its own task over ``eval_runs`` x
    ``eval_episodes`` episodes (:func:`evaluate_policies`); the best is kept
    and evaluated again on fresh seeds, so its reported gain is not biased by
    the choice.  Returns ``policies`` (n x S), ``goals`` (n x 2), ``gain`` and
    ``gain_se`` (the kept policies, fresh seeds), ``run_gains`` (n x runs,
    every run's policy, the choice seeds) and ``learning_gain`` (n x runs,
    the mean gain of the last 10% of learning episodes).
    """
    from .domain import task as named_task
    from .results import cached

    episodes = check_int("episodes", episodes, 1)
    runs = check_int("runs", runs, 1)
    names = [str(n) for n in tasks]
    if not names:
        raise ValueError("tasks: empty; give at least one task name")
    ts = [named_task(n) for n in names]
    q = QParams(alpha=alpha, gamma=gamma, episodes=episodes, horizon=horizon)
    params = {"seed": seed, "runs": runs, "eval_runs": eval_runs, "eval_episodes": eval_episodes,
              "tasks": names, "goals": [list(t.goal) for t in ts],
              "strategy": "egreedy eps 0 -> 1 over the episodes", **asdict(q)}

    def compute():
        out = {k: [] for k in ("policies", "goals", "gain", "gain_se", "run_gains", "learning_gain")}
        for i, t in enumerate(ts):
            res = learn(np.full(runs, t.state), run_seeds(seed, runs, 1, i),
                        egreedy_strategy(0.0, 1.0 / episodes), q, n_threads=n_threads)
            pols = res.policies()
            choice = evaluate_policies(pols, t, eval_runs, eval_episodes, seed=_key(seed, 2, i),
                                       horizon=horizon, gamma=gamma, n_threads=n_threads)
            best = int(np.argmax(choice["mean"]))
            fresh = evaluate_policies(pols[best:best + 1], t, eval_runs, eval_episodes,
                                      seed=_key(seed, 3, i), horizon=horizon, gamma=gamma,
                                      n_threads=n_threads)
            tail = max(1, episodes // 10)
            out["policies"].append(pols[best])
            out["goals"].append(t.goal)
            out["gain"].append(fresh["mean"][0])
            out["gain_se"].append(fresh["se"][0])
            out["run_gains"].append(choice["mean"])
            out["learning_gain"].append(res.gains[:, -tail:].mean(axis=1))
        return {k: np.array(v) for k, v in out.items()}

    return cached("past_policies", params, compute)


def past_policies(seed: int = 2013, episodes: int = 50000, runs: int = 10, **kwargs):
    """Pi_1 .. Pi_5 of Fig. 4 as a :class:`prlib.library.PolicyLibrary`
    (index i - 1 holds Pi_i); see :func:`past_policy_stats`."""
    from .library import PolicyLibrary

    a = past_policy_stats(seed=seed, episodes=episodes, runs=runs, **kwargs)
    return PolicyLibrary(policies=a["policies"], goals=a["goals"])


def _key(seed: int, *key: int) -> int:
    """A seed derived from ``seed`` and a key, for an independent stream."""
    return int(seed_for(check_int("seed", seed, 0), *key, dtype=np.uint32))
