"""Sec. 5.1: the Policy Library (Definition 3) and PLPR (Table 3); Sec. 6.3's runner.

Readings fixed here (NOTES.md): W_max is the largest W_i of the *library*
policies in PRQ-Learning's table, never the new policy's own W_0; W_Omega is
Table 2's running mean W_0 by default, or (``PLPRParams(w_omega="greedy")``)
the gain of the stored policy followed for ``eval_episodes`` more episodes
without learning; Eq. 6 is strict; a task met with an empty library is
learned with ``PLPRParams.first`` (epsilon-greedy) and always stored.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .domain import OFFICE, Domain, check_policies
from .exploration import QParams
from .results import ResultFileError, check_float, check_int, load_npz, save_npz, seed_for

#: Readings of W_Omega in Eq. 6 (NOTES.md): Table 2's running mean W_0, or the
#: gain of the learned policy followed greedily after learning.
W_OMEGA_READINGS = ("running", "greedy")


def _goal_cell(goal, domain: Domain) -> tuple[int, int]:
    """A goal as a validated free cell of ``domain`` (a Task's rules)."""
    from .domain import Task

    return Task(tuple(goal), domain=domain).goal


class PolicyLibrary:
    """A set of policies Pi_1 .. Pi_n, each with the goal cell of the task it solves.

    ``policies`` is an (n x S) int8 array, one action per state; ``goals``
    an (n x 2) array of (x, y) goal cells.
    """

    def __init__(self, domain: Domain = OFFICE, policies=None, goals=None):
        self.domain = domain
        S = domain.n_states
        if policies is None:
            policies = np.zeros((0, S), np.int8)
        self.policies = check_policies("policies", policies, domain)
        goals = [] if goals is None else list(np.asarray(goals).reshape(-1, 2))
        self.goals = np.array([_goal_cell(g, domain) for g in goals], np.int64).reshape(-1, 2)
        if len(self.policies) != len(self.goals):
            raise ValueError(f"goals: {len(self.goals)} goals for {len(self.policies)} policies")

    def add(self, policy, goal) -> "PolicyLibrary":
        from .reuse import check_policy

        p = check_policy("policy", policy, self.domain)
        g = _goal_cell(goal, self.domain)
        self.policies = np.vstack([self.policies, p[None, :]])
        self.goals = np.vstack([self.goals, np.array(g, np.int64).reshape(1, 2)])
        return self

    def __len__(self) -> int:
        return len(self.policies)

    @property
    def size(self) -> int:
        return len(self)

    def __iter__(self):
        return iter(self.policies)

    def __getitem__(self, i):
        return self.policies[i]

    def save(self, path: str | Path, params: dict | None = None) -> Path:
        """Write the library as ``.npz``, with its domain's shape and walls."""
        return save_npz(path, {"policies": self.policies, "goals": self.goals,
                               "shape": np.array(self.domain.shape),
                               "wall": self.domain.wall}, params or {})

    @classmethod
    def load(cls, path: str | Path, domain: Domain = OFFICE) -> "PolicyLibrary":
        """Read a library written by :meth:`save`; refuse one of another domain."""
        arrays, _ = load_npz(path)
        missing = {"policies", "goals", "shape"} - set(arrays)
        if missing:
            raise ResultFileError(f"{path}: not a policy library (no {', '.join(sorted(missing))})")
        shape = tuple(int(v) for v in arrays["shape"])
        if shape != tuple(domain.shape):
            raise ResultFileError(
                f"{path}: a library of a {shape[1]}x{shape[0]} domain (shape {shape}); "
                f"this domain is {domain.width}x{domain.height} (shape {tuple(domain.shape)})")
        if "wall" in arrays and not np.array_equal(arrays["wall"], domain.wall):
            raise ResultFileError(f"{path}: a library of another map of the same shape "
                                  f"{shape}; its walls differ from this domain's")
        return cls(domain, arrays["policies"], arrays["goals"])


def room_counts(library: PolicyLibrary) -> np.ndarray:
    """How many of the library's policies have their goal in each room (Fig. 8).

    One count per room of the library's domain; goals outside every room
    (corridor, door) are not counted.
    """
    d = library.domain
    rooms = np.array([d.room_of(tuple(g)) for g in library.goals], dtype=np.int64)
    return np.bincount(rooms[rooms >= 0], minlength=d.n_rooms)


# ----------------------------------------------------------------- PLPR
def plpr_update(W_max, W_omega, delta):
    """Eq. 6: add Pi_Omega to the library iff W_max < delta * W_Omega.

    ``W_max`` is the largest reuse gain among the *library* policies (never
    the new policy's own W); arrays broadcast.
    """
    delta = np.asarray(delta, dtype=float)
    if np.any((delta < 0) | (delta > 1)) or not np.all(np.isfinite(delta)):
        raise ValueError(f"delta: must be in [0, 1], got {delta.tolist()}")
    return np.asarray(W_max) < delta * np.asarray(W_omega)


@dataclass(frozen=True)
class PLPRParams(QParams):
    """Settings of PLPR (Table 3) and of the PRQ-Learning it runs (Sec. 6.3):
    the Q-learning settings of :class:`QParams` (alpha, gamma, K, H) and these."""

    psi: float = 1.0
    """pi-reuse psi (Sec. 6.1)."""
    nu: float = 0.95
    """pi-reuse decay; Sec. 6.3 prints 0.05, Sec. 6.1 0.95 (NOTES.md): 0.95 by default."""
    tau0: float = 0.0
    """Initial PRQ softmax temperature (Eq. 4)."""
    dtau: float = 0.05
    """PRQ temperature increment per episode."""
    first: str = "egreedy"
    """Strategy for a task met with an empty library (Sec. 5.1: anything but pi-reuse)."""
    w_omega: str = "running"
    """W_Omega of Eq. 6: "running" = Table 2's W_0, the mean gain of the episodes
    in which Pi_Omega was chosen; "greedy" = the gain of the learned policy
    followed greedily for ``eval_episodes`` more episodes, without learning."""
    eval_episodes: int = 500
    """Episodes of the greedy evaluation (``w_omega="greedy"`` only)."""

    def __post_init__(self):
        from .exploration import as_strategy
        from .reuse import check_reuse_params

        super().__post_init__()
        check_reuse_params(self.psi, self.nu)
        check_float("tau0", self.tau0, 0.0)
        check_float("dtau", self.dtau, 0.0)
        as_strategy(self.first)
        if self.w_omega not in W_OMEGA_READINGS:
            raise ValueError(f"w_omega: must be one of {W_OMEGA_READINGS}, got {self.w_omega!r}")
        check_int("eval_episodes", self.eval_episodes, 1)

    @property
    def q(self) -> QParams:
        """The Q-learning part alone."""
        return QParams(self.alpha, self.gamma, self.episodes, self.horizon)


def _eval_seed(seed) -> np.uint64:
    """The seed of a task's greedy evaluation, derived from the task's own seed."""
    return seed_for(seed, 1)


def policy_gains(policies, states, seeds, p: PLPRParams, domain: Domain = OFFICE,
                n_threads: int | None = None) -> np.ndarray:
    """The gain (Eq. 1) of following each stored policy on its own goal state
    for ``p.eval_episodes`` episodes without learning: ``pi_reuse(policy,
    task, psi=1, nu=1, alpha=0)``, one run per policy, each its own goal and
    seed (one kernel call).  It evaluates exactly the int8 policy that Eq. 6
    would store (arg max of Q, first action on ties), not Q with random
    tie-breaking as :func:`prlib.reuse.greedy_gain` does."""
    from .reuse import follow_policies

    policies = np.asarray(policies, np.int8)
    return follow_policies(policies, np.arange(len(policies)), states, seeds, p.eval_episodes,
                           p.horizon, p.gamma, domain, n_threads).mean(axis=1)


def plpr_step(libraries: list[PolicyLibrary], goals, deltas, seeds, p: PLPRParams,
              domain: Domain = OFFICE, n_threads: int | None = None) -> dict:
    """One PLPR step (Table 3) for several independent sequences at once.

    Sequence i learns goal cell ``goals[i]`` reusing ``libraries[i]`` with
    PRQ-Learning (or, with an empty library, from scratch with ``p.first``),
    and adds the learned policy to ``libraries[i]`` (in place) by Eq. 6 with
    ``deltas[i]``.  Returns per-sequence arrays: ``gain`` (the task's average
    gain, Eq. 1), ``W_max`` (max of the library policies' W_i; NaN for an
    empty library), ``W_omega`` (the one Eq. 6 used, by ``p.w_omega``),
    ``W_running`` (Table 2's W_0), ``W_greedy`` (NaN unless ``p.w_omega ==
    "greedy"``), ``added``, ``policy``.
    """
    from .exploration import as_strategy, learn
    from .reuse import prq

    n = len(libraries)
    for i, lib in enumerate(libraries):
        if tuple(lib.domain.shape) != tuple(domain.shape):
            raise ValueError(f"libraries[{i}]: a library of a {lib.domain.width}x"
                             f"{lib.domain.height} domain; the tasks' domain is "
                             f"{domain.width}x{domain.height}")
    if n == 0:
        raise ValueError("libraries: need at least one sequence")
    goals = np.array([_goal_cell(g, domain) for g in np.asarray(goals).reshape(n, 2)], np.int64)
    deltas = np.asarray(deltas, dtype=float).reshape(n)
    plpr_update(0.0, 0.0, deltas)  # validates delta
    seeds = np.asarray(seeds, dtype=np.uint64).reshape(n)
    states = goals[:, 1] * domain.width + goals[:, 0]
    sizes = np.array([len(lib) for lib in libraries])
    S = domain.n_states
    out = {"gain": np.zeros(n), "W_max": np.full(n, np.nan), "W_omega": np.zeros(n),
           "W_running": np.zeros(n), "W_greedy": np.full(n, np.nan),
           "added": np.zeros(n, bool), "policy": np.zeros((n, S), np.int8)}
    empty, reuse = np.nonzero(sizes == 0)[0], np.nonzero(sizes > 0)[0]
    if len(empty):
        r = learn(states[empty], seeds[empty], as_strategy(p.first), p.q, domain=domain,
                  n_threads=n_threads)
        out["gain"][empty] = r.W
        out["W_running"][empty] = r.W  # every episode followed the policy being learned
        out["policy"][empty] = r.policies()
    if len(reuse):
        m = sizes[reuse].max()
        libs = np.zeros((len(reuse), m, S), np.int8)
        for j, i in enumerate(reuse):
            libs[j, :sizes[i]] = libraries[i].policies
        r = prq(states[reuse], seeds[reuse], libs, sizes[reuse], p.q, tau0=p.tau0,
                dtau=p.dtau, psi=p.psi, nu=p.nu, domain=domain, n_threads=n_threads)
        W = r.extra["W_final"]  # index 0: Pi_Omega, 1..n: the library policies
        out["W_max"][reuse] = [W[j, 1:1 + sizes[i]].max() for j, i in enumerate(reuse)]
        out["gain"][reuse] = r.W
        out["W_running"][reuse] = W[:, 0]
        out["policy"][reuse] = r.policies()
    if p.w_omega == "greedy":
        out["W_greedy"] = policy_gains(out["policy"], states, [_eval_seed(s) for s in seeds],
                                      p, domain=domain, n_threads=n_threads)
    out["W_omega"] = out["W_greedy"].copy() if p.w_omega == "greedy" else out["W_running"].copy()
    out["added"][empty] = True  # no policy to compare with: always stored (Sec. 5.1)
    out["added"][reuse] = plpr_update(out["W_max"][reuse], out["W_omega"][reuse], deltas[reuse])
    for i in np.nonzero(out["added"])[0]:
        libraries[i].add(out["policy"][i], goals[i])
    return out


def plpr(library: PolicyLibrary, task, delta: float, seed: int = 0,
         params: PLPRParams | None = None, n_threads: int | None = None) -> dict:
    """PLPR (Table 3) on one task: PRQ-Learning reusing ``library``, then Eq. 6.

    ``library`` is updated in place and returned under ``"library"``, with
    the task's average gain, W_max, W_Omega and whether Pi_Omega was added.
    """
    from .domain import as_task
    from .results import run_seeds

    t = as_task(task, library.domain)
    out = plpr_step([library], [t.goal], [check_float("delta", delta, 0.0, 1.0)],
                    run_seeds(seed, 1), params or PLPRParams(), domain=library.domain,
                    n_threads=n_threads)
    res = {k: v[0] for k, v in out.items()}
    res["library"] = library
    return res


def task_orders(n_tasks: int, executions: int, seed: int) -> np.ndarray:
    """The random task order of each execution (executions x n_tasks), shared by every delta."""
    return np.stack([np.random.default_rng([seed, 7, e]).permutation(n_tasks)
                     for e in range(executions)])


def _sequence_seed(seed: int, execution: int, delta: float, position: int) -> np.uint64:
    """The seed of one task of one sequence: the same whichever other deltas run."""
    return seed_for(seed, 1, execution, int(round(delta * 10000)), position)


def run_plpr(tasks, deltas=(0.0, 0.25, 0.5, 0.75, 1.0), executions: int = 10,
             seed: int = 2013, params: PLPRParams | None = None,
             n_threads: int | None = None, progress: bool = True) -> dict:
    """The experiment of Sec. 6.3: each execution performs ``tasks`` in its own
    random order with PLPR, once per delta, starting from an empty library.

    Returns arrays indexed [delta, execution, position in the order]:
    ``order`` (task index, executions x n_tasks), ``gain``, ``W_max``,
    ``W_omega`` (the W_Omega Eq. 6 used), ``W_running``, ``W_greedy`` (see
    :func:`plpr_step`), ``added``, ``lib_size`` (after the task) and
    ``policy`` (the learned policy of every task, ... x S); and ``deltas``.
    """
    from .domain import as_task
    from .progress import progress as bar

    p = params or PLPRParams()
    tasks = [as_task(t) for t in tasks]
    deltas = [check_float("delta", d, 0.0, 1.0) for d in deltas]
    executions = check_int("executions", executions, 1)
    nd, ne, nt = len(deltas), executions, len(tasks)
    if nt == 0 or nd == 0:
        raise ValueError("tasks, deltas: need at least one task and one delta")
    domain = tasks[0].domain
    order = task_orders(nt, ne, seed)
    # Executions outer, deltas inner: numba splits the runs of a kernel call into
    # one contiguous block per thread, and a block holding all the large
    # (delta = 1) libraries would leave the other core idle.  The order of the
    # runs in a call does not change any result (one seed per run).
    seq = [(d, e) for e in range(ne) for d in range(nd)]
    libraries = [PolicyLibrary(domain) for _ in seq]
    out = {k: np.zeros((nd, ne, nt), dt) for k, dt in
           (("gain", float), ("W_max", float), ("W_omega", float), ("W_running", float),
            ("W_greedy", float), ("added", bool), ("lib_size", np.int64))}
    out["policy"] = np.zeros((nd, ne, nt, domain.n_states), np.int8)
    steps = range(nt)
    for t in (bar(steps, desc="PLPR tasks", total=nt) if progress else steps):
        goals = [tasks[order[e, t]].goal for d, e in seq]
        seeds = [_sequence_seed(seed, e, deltas[d], t) for d, e in seq]
        res = plpr_step(libraries, goals, [deltas[d] for d, _ in seq], seeds, p,
                        domain=domain, n_threads=n_threads)
        for i, (d, e) in enumerate(seq):
            for k in ("gain", "W_max", "W_omega", "W_running", "W_greedy", "added", "policy"):
                out[k][d, e, t] = res[k][i]
            out["lib_size"][d, e, t] = len(libraries[i])
    out["order"] = order
    out["deltas"] = np.array(deltas)
    return out


def library_of(result: dict, d: int, e: int, tasks) -> PolicyLibrary:
    """The final library of execution ``e`` at delta index ``d`` of :func:`run_plpr`."""
    from .domain import as_task

    tasks = [as_task(t) for t in tasks]
    keep = np.nonzero(result["added"][d, e])[0]
    goals = [tasks[result["order"][e, t]].goal for t in keep]
    return PolicyLibrary(tasks[0].domain, result["policy"][d, e, keep], goals)


def library_rooms(result: dict, d: int, tasks) -> np.ndarray:
    """Core-policies per room of every execution's final library at delta index
    ``d`` (executions x rooms), from :func:`room_counts`."""
    return np.stack([room_counts(library_of(result, d, e, tasks))
                     for e in range(result["order"].shape[0])])


def run_scratch(tasks, strategies=("random", "1-greedy", "egreedy", "boltzmann"),
                executions: int = 10, seed: int = 2013, params: PLPRParams | None = None,
                n_threads: int | None = None) -> dict:
    """Fig. 9(b): the same task sequences learned from scratch by each strategy.

    Returns ``gain`` [strategy, execution, position] in the orders of
    :func:`run_plpr` with the same seed.
    """
    from .domain import as_task
    from .exploration import as_strategy, learn
    from .progress import progress

    p = params or PLPRParams()
    tasks = [as_task(t) for t in tasks]
    executions = check_int("executions", executions, 1)
    nt = len(tasks)
    if nt == 0 or len(strategies) == 0:
        raise ValueError("tasks, strategies: need at least one task and one strategy")
    order = task_orders(nt, executions, seed)
    states = np.array([tasks[i].state for i in order.ravel()])
    gain = np.zeros((len(strategies), executions, nt))
    for si, s in progress(list(enumerate(strategies)), desc="from scratch"):
        # key 2 + si: streams apart from every delta's (delta keys are in [0, 1]).
        seeds = np.array([_sequence_seed(seed, e, 2.0 + si, t)
                          for e in range(executions) for t in range(nt)], dtype=np.uint64)
        r = learn(states, seeds, as_strategy(s), p.q, domain=tasks[0].domain,
                  n_threads=n_threads)
        gain[si] = r.W.reshape(executions, nt)
    return {"gain": gain, "order": order, "strategies": np.array(list(strategies))}
