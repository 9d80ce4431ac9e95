"""Sec. 5.1: the Policy Library (Definition 3) and PLPR (Table 3).

W_max is the largest W_i of the *library* policies in PRQ-Learning's table,
never the new policy's own W_0 (else nothing is ever added for delta <= 1);
W_Omega follows the ``w_omega`` reading (:class:`prlib.settings.Readings`):
Table 2's running mean W_0, or the gain of the learned policy followed
greedily for ``w_eval_episodes`` more episodes without learning.  Eq. 6 is
strict.  A task met with an empty library is learned with the ``first_task``
strategy and always stored.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from . import streams
from .checks import PrlibError, check_array, check_delta, check_int, check_seeds, show
from .settings import ExplorationParams, PRQParams, QParams, Readings, ReuseParams, checked
from .domain import MAPS, OFFICE, Domain, Task, as_task, check_domain, check_policies, load_map, same_map
from .exploration import _learn, check_library, check_run_memory, strategy
from .kernels import CHOICE_RULES
from .progress import progress
from .results import Result, ResultFileError, delta_index, end_window, load_npz, run_seeds, save_npz
from .reuse import _evaluate, _prq, check_fixed, check_policy, rule_code

FIXED = CHOICE_RULES.index("fixed")  # the kernels' code of the rule that reuses one set policy


def _goal_cell(goal, domain: Domain) -> tuple[int, int]:
    """A goal (a task name, a Task or a cell) as a validated free cell of ``domain``."""
    return as_task(goal if isinstance(goal, (str, Task)) else _cell(goal), domain).goal


def _cell(goal):
    if isinstance(goal, (str, bytes)) or not hasattr(goal, "__iter__"):
        raise PrlibError(f"goal: expected a cell (x, y) of two integers, got {show(goal)}")
    return tuple(goal)


def _goal_list(goals, n: int | None = None) -> list:
    """Goal cells given as a list of (x, y) cells or Tasks (``n`` of them if given)."""
    if isinstance(goals, (str, bytes)) or not hasattr(goals, "__len__"):
        raise PrlibError(f"goals: expected a list of goal cells (x, y), got {show(goals)}")
    goals = list(goals)
    if n is not None and len(goals) != n:
        raise PrlibError(f"goals: expected one goal cell per library ({n}), got {len(goals)}")
    return goals


def _check_library(name: str, library) -> "PolicyLibrary":
    if not isinstance(library, PolicyLibrary):
        raise PrlibError(f"{name}: expected a prlib.library.PolicyLibrary (PLPR adds to it in place), "
                         f"got {show(library)}")
    return library


class PolicyLibrary:
    """A set of policies Pi_1 .. Pi_n, each with the goal cell of the task it solves.

    ``policies`` is an (n x S) int8 array, one action per state; ``goals``
    an (n x 2) array of (x, y) goal cells.
    """

    def __init__(self, domain: Domain = OFFICE, policies=None, goals=None):
        self.domain = check_domain("domain", domain, optional=False)
        S = domain.n_states
        if policies is None:
            policies = np.zeros((0, S), np.int8)
        self.policies = check_policies("policies", policies, domain)
        goals = [] if goals is None else _goal_list(goals)
        self.goals = np.array([_goal_cell(g, domain) for g in goals], np.int64).reshape(-1, 2)
        if len(self.policies) != len(self.goals):
            raise PrlibError(f"goals: {len(self.goals)} goals for {len(self.policies)} policies")

    def add(self, policy, goal) -> "PolicyLibrary":
        p = check_policy("policy", policy, self.domain)
        g = _goal_cell(goal, self.domain)
        self.policies = np.vstack([self.policies, p[None, :]])
        self.goals = np.vstack([self.goals, np.array(g, np.int64).reshape(1, 2)])
        return self

    def __repr__(self) -> str:
        return f"PolicyLibrary({self.domain!r}, {len(self)} policies)"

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
    d = _check_library("library", library).domain
    rooms = np.array([d.room_of(tuple(g)) for g in library.goals], dtype=np.int64)
    return np.bincount(rooms[rooms >= 0], minlength=d.n_rooms)


# ----------------------------------------------------------------- PLPR
def plpr_update(W_max, W_omega, delta):
    """Eq. 6: add Pi_Omega to the library iff W_max < delta * W_Omega.

    ``W_max`` is the largest reuse gain among the *library* policies (never
    the new policy's own W); arrays broadcast.
    """
    delta = check_array("delta", delta)
    for d in delta.ravel():
        check_delta(d)
    return np.asarray(W_max) < delta * np.asarray(W_omega)


@checked
def plpr_step(libraries: list[PolicyLibrary], goals, deltas, seeds, q: QParams = QParams(),
              reuse: ReuseParams = ReuseParams(), prq_params: PRQParams = PRQParams(),
              readings: Readings = Readings(), exploration: ExplorationParams = ExplorationParams(),
              eval_seeds=None, domain: Domain = OFFICE, n_threads: int | None = None,
              rule: str | None = None, rule_c: float = 0.0) -> dict:
    """One PLPR step (Table 3) for several independent sequences at once.

    Sequence i learns goal cell ``goals[i]`` reusing ``libraries[i]`` with
    PRQ-Learning (or, with an empty library, from scratch with the
    ``first_task`` strategy), and adds the learned policy to ``libraries[i]``
    (in place) by Eq. 6 with ``deltas[i]``.  With ``w_omega = "greedy"`` the
    learned policy is evaluated for ``w_eval_episodes`` episodes with
    ``eval_seeds[i]``.  Returns per-sequence arrays: ``gain`` (the task's
    average gain, Eq. 1), ``W_max`` (max of the library policies' W_i; NaN for
    an empty library), ``W_omega`` (the one Eq. 6 used), ``W_running``
    (Table 2's W_0), ``W_greedy`` (NaN unless ``w_omega == "greedy"``),
    ``added``, ``policy``, ``omega_end`` (the share of the last K / 10 episodes that chose
    Pi_Omega; 1 for a task learned from scratch).  ``rule``/``rule_c`` replace Eq. 4's choice of a policy
    inside PRQ-Learning (:func:`prlib.reuse.prq`; ``None``: Eq. 4).
    """
    if isinstance(libraries, PolicyLibrary) or not isinstance(libraries, (list, tuple)):
        raise PrlibError(f"libraries: expected a list of PolicyLibrary, one per sequence, "
                         f"got {show(libraries)}")
    n = len(libraries)
    if n == 0:
        raise PrlibError("libraries: need at least one sequence")
    for i, lib in enumerate(libraries):
        _check_library(f"libraries[{i}]", lib)
        if not same_map(lib.domain, domain):
            raise PrlibError(f"libraries[{i}]: a library of the domain {lib.domain.name!r} "
                             f"({lib.domain.width}x{lib.domain.height}); the tasks' domain is "
                             f"{domain.name!r} ({domain.width}x{domain.height})")
    goals = np.array([_goal_cell(g, domain) for g in _goal_list(goals, n)], np.int64).reshape(n, 2)
    if isinstance(deltas, (str, bytes)) or not hasattr(deltas, "__len__") or len(deltas) != n:
        raise PrlibError(f"deltas: expected one delta per library ({n}), got {show(deltas)}")
    deltas = np.array([check_delta(d, f"deltas[{i}]") for i, d in enumerate(deltas)])
    seeds = check_seeds("seeds", seeds, n)
    if readings.w_omega == "greedy":
        if eval_seeds is None:
            raise PrlibError("eval_seeds: the greedy reading of W_Omega needs one evaluation seed per sequence")
        eval_seeds = check_seeds("eval_seeds", eval_seeds, n)
    choice, rule_c = rule_code(rule, rule_c, readings)
    check_step_memory(n, q, readings, domain, max(len(lib) for lib in libraries))
    return _step(libraries, goals, deltas, seeds, q, reuse, prq_params, readings, exploration, eval_seeds,
                 domain, n_threads, choice, rule_c)


def check_step_memory(n: int, q: QParams, readings: Readings, domain: Domain, max_library: int) -> None:
    """Refuse PLPR steps of ``n`` sequences whose arrays would not fit in memory: PRQ-Learning's
    (a gain, a step count and a chosen policy per run and episode) with libraries of up to
    ``max_library`` policies, and the greedy evaluation's of W_Omega."""
    check_run_memory(n, q.episodes, domain, per_episode=16, per_run=max_library * domain.n_states)
    if readings.w_omega == "greedy":
        check_run_memory(n, readings.w_eval_episodes, domain)


def _step(libraries, goals, deltas, seeds, q, reuse, prq_params, readings, exploration, eval_seeds,
          domain, n_threads, choice, rule_c) -> dict:
    """:func:`plpr_step` on arguments already checked (goals n x 2, deltas and seeds arrays,
    ``choice`` and ``rule_c`` from :func:`prlib.reuse.rule_code`)."""
    n = len(libraries)
    greedy = readings.w_omega == "greedy"
    states = goals[:, 1] * domain.width + goals[:, 0]
    sizes = np.array([len(lib) for lib in libraries])
    S = domain.n_states
    out = {"gain": np.zeros(n), "W_max": np.full(n, np.nan), "W_omega": np.zeros(n),
           "W_running": np.zeros(n), "W_greedy": np.full(n, np.nan),
           "added": np.zeros(n, bool), "policy": np.zeros((n, S), np.int8), "omega_end": np.ones(n)}
    empty, reused = np.nonzero(sizes == 0)[0], np.nonzero(sizes > 0)[0]
    A = domain.n_actions
    # The values were checked by plpr_step or plpr_sequence: the inner entries run on them.
    if len(empty):
        r = _learn(states[empty], seeds[empty], strategy(readings.first_task, exploration), q, readings,
                   domain, check_library(None, domain), np.full(len(empty), -1, np.int64), 0.0, 1.0,
                   False, np.zeros((len(empty), S, A)), n_threads)
        out["gain"][empty] = r.W
        out["W_running"][empty] = r.W  # every episode followed the policy being learned
        out["policy"][empty] = r.policies(readings.policy_ties, seeds[empty])
    if len(reused):
        m = sizes[reused].max()
        libs = np.zeros((len(reused), m, S), np.int8)
        for j, i in enumerate(reused):
            libs[j, :sizes[i]] = libraries[i].policies
        if choice == FIXED:
            check_fixed(rule_c, sizes[reused])
        r = _prq(states[reused], seeds[reused], libs, sizes[reused], q, reuse, prq_params, readings,
                 domain, False, n_threads, choice, rule_c)
        W = r.extra["W_final"]  # index 0: Pi_Omega, 1..n: the library policies
        out["W_max"][reused] = [W[j, 1:1 + sizes[i]].max() for j, i in enumerate(reused)]
        out["gain"][reused] = r.W
        out["W_running"][reused] = W[:, 0]
        out["policy"][reused] = r.policies(readings.policy_ties, seeds[reused])
        out["omega_end"][reused] = (r.extra["chosen"][:, slice(*end_window(q.episodes))] == 0).mean(axis=1)
    if greedy:
        # exactly the int8 policy Eq. 6 would store (arg max of Q, ties by ``policy_ties``)
        out["W_greedy"] = _evaluate(out["policy"], states, eval_seeds, readings.w_eval_episodes,
                                    q, readings, domain, n_threads).mean(axis=1)
    out["W_omega"] = (out["W_greedy"] if greedy else out["W_running"]).copy()
    out["added"][empty] = True  # no policy to compare with: always stored (Sec. 5.1)
    out["added"][reused] = plpr_update(out["W_max"][reused], out["W_omega"][reused], deltas[reused])
    for i in np.nonzero(out["added"])[0]:
        libraries[i].add(out["policy"][i], goals[i])
    return out


@dataclass
class PLPRRun(Result):
    """One PLPR experiment (Sec. 6.3), arrays indexed [delta, execution, position in
    the execution's order] unless said otherwise.

    ``gain`` the task's average gain (Eq. 1); ``W_max`` the largest W_i of the
    library policies (NaN at position 0, empty library); ``W_omega`` the W_Omega
    Eq. 6 used, ``W_running`` Table 2's W_0, ``W_greedy`` the greedy evaluation
    (NaN unless ``w_omega = "greedy"``); ``added`` whether Eq. 6 stored the
    policy; ``lib_size`` the library size after the task; ``policy`` the learned
    policy (... x S).  ``deltas`` (nd,), ``order`` (executions x tasks) and
    ``goals`` (tasks x 2) as in :class:`prlib.paper.experiments.sec63_plpr.Orders`; ``grid`` the
    map's symbols (:attr:`prlib.domain.Domain.grid`), so a run knows its domain;
    ``omega_end`` the share of the task's last K / 10 episodes that chose Pi_Omega (1 for a
    task learned from scratch; PRQ-Learning's lock-out when below 1/2).
    """

    deltas: np.ndarray
    order: np.ndarray
    goals: np.ndarray
    gain: np.ndarray
    W_max: np.ndarray
    W_omega: np.ndarray
    W_running: np.ndarray
    W_greedy: np.ndarray
    added: np.ndarray
    lib_size: np.ndarray
    policy: np.ndarray
    grid: np.ndarray = field(default_factory=lambda: OFFICE.grid)
    omega_end: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))

    @property
    def domain(self) -> Domain:
        """The run's domain: a shipped map (:data:`prlib.domain.MAPS`) of the same grid, else a
        ``custom`` one."""
        d = self.__dict__.get("_domain")
        if d is None:
            grid = np.asarray(self.grid).astype("<U1")
            d = next((m for m in map(load_map, MAPS) if np.array_equal(m.grid, grid)), None)
            d = d or Domain(grid, name="custom")
            self.__dict__["_domain"] = d
        return d

    # Every accessor takes a delta *index* ``d`` (a position in :attr:`deltas`) and refuses a
    # delta value (1 vs 1.0); :meth:`index` and :meth:`indices` turn values into indices.
    def index(self, delta: float) -> int:
        """The index of the delta value ``delta`` in :attr:`deltas`."""
        return delta_index(self.deltas, delta)

    def indices(self, deltas) -> list[int]:
        """The indices of the delta values ``deltas``."""
        return [self.index(x) for x in deltas]

    def _d(self, d) -> int:
        """A delta index, checked (a delta value is refused: 1 vs 1.0)."""
        if isinstance(d, (float, np.floating)):
            raise ValueError(f"d: a delta index in [0, {len(self.deltas) - 1}], got the value {d}; "
                             f"use run.index({d}) for the index of a delta")
        return check_int("d (delta index)", d, 0, len(self.deltas) - 1)

    def final_size(self, d: int) -> np.ndarray:
        """The final library size of every execution at delta index ``d`` (executions,)."""
        return self.lib_size[self._d(d), :, -1]

    def gains(self, d: int) -> np.ndarray:
        """The gain of every task at delta index ``d`` in performance order (executions x tasks)."""
        return self.gain[self._d(d)]

    def _at(self, d, e) -> tuple[int, int]:
        """A delta index and an execution, checked."""
        ne = self.added.shape[1]
        return self._d(d), check_int("e (execution)", e, 0, ne - 1)

    def members(self, d: int, e: int) -> tuple[np.ndarray, np.ndarray]:
        """Positions (in execution e's order) whose policy joined the final library at
        delta index d, and their task indices."""
        d, e = self._at(d, e)
        pos = np.nonzero(self.added[d, e])[0]
        return pos, self.order[e, pos]

    def library(self, d: int, e: int) -> PolicyLibrary:
        """The final library of execution ``e`` at delta index ``d``."""
        pos, tid = self.members(d, e)
        return PolicyLibrary(self.domain, self.policy[d, e, pos], self.goals[tid])

    def final_libraries(self) -> tuple[np.ndarray, np.ndarray]:
        """Every final library, zero-padded: (nd x ne x L x S policies, nd x ne sizes)."""
        nd, ne = self.added.shape[:2]
        sizes = self.added.sum(axis=2)
        libs = np.zeros((nd, ne, max(int(sizes.max()), 1), self.policy.shape[-1]), np.int8)
        for d in range(nd):
            for e in range(ne):
                pos, _ = self.members(d, e)
                libs[d, e, :len(pos)] = self.policy[d, e, pos]
        return libs, sizes

    def rooms(self, d: int) -> np.ndarray:
        """Core-policies per room of every execution's final library (executions x rooms, Fig. 8)."""
        return np.stack([room_counts(self.library(d, e)) for e in range(self.order.shape[0])])

    def select(self, ds) -> "PLPRRun":
        """The same run restricted to the delta indices ``ds`` (``run.indices(values)``)."""
        idx = [self._d(d) for d in ds]
        per_delta = {k: getattr(self, k)[idx] for k in
                     ("gain", "W_max", "W_omega", "W_running", "W_greedy", "added", "lib_size", "policy")
                     + (("omega_end",) if len(self.omega_end) else ())}
        return replace(self, deltas=self.deltas[idx], **per_delta)



@checked
def plpr_sequence(goals, deltas, runs, seed: int = 0, domain: Domain = OFFICE, q: QParams = QParams(),
                  reuse: ReuseParams = ReuseParams(), prq_params: PRQParams = PRQParams(),
                  readings: Readings = Readings(), exploration: ExplorationParams = ExplorationParams(),
                  seeds: Callable | None = None, rule: str | None = None, rule_c: float = 0.0,
                  n_threads: int | None = None) -> PLPRRun:
    """PLPR (Table 3) over a task sequence, from an empty library, once per delta and
    execution: the loop of Sec. 6.3's experiment (:func:`prlib.paper.experiments.sec63_plpr.plpr`).

    ``goals`` (tasks x 2) are the tasks' goal cells on ``domain``; ``runs`` is the number
    of executions (each performs the tasks in its own random order, stream
    ``permutations``) or their orders (executions x tasks, task indices).  Stream
    ``name`` gives ``seeds(name, n)``: by default :func:`prlib.streams.seeds` under
    ``seed`` with names ``plpr/...``; Sec. 6.3's experiment passes its own.  Execution e
    at delta d learns its t-th task with the t-th seed of ``delta-<d>/execution-<e>``
    (and evaluates it, greedy W_Omega, with ``.../evaluation``).  All (delta, execution)
    sequences advance together, one kernel call per task position.  ``rule``/``rule_c``:
    another choice of a policy than Eq. 4 (:func:`plpr_step`).
    """
    if seeds is None:
        root = check_int("seed", seed, 0)
        seeds = lambda name, n: streams.seeds(root, f"plpr/{name}", n)  # noqa: E731
    goals = np.array([_goal_cell(g, domain) for g in np.asarray(goals).reshape(-1, 2)], np.int64)
    nt = len(goals)
    if nt == 0:
        raise ValueError("goals: need at least one task")
    deltas = [check_delta(d, f"deltas[{i}]") for i, d in enumerate(np.atleast_1d(deltas))]
    if np.ndim(runs) == 0:
        rng = np.random.default_rng(int(seeds("permutations", 1)[0] >> np.uint64(1)))
        order = np.stack([rng.permutation(nt) for _ in range(check_int("runs", runs, 1))])
    else:
        order = np.asarray(runs)
        if (order.ndim != 2 or order.shape[1] != nt or not np.issubdtype(order.dtype, np.integer)
                or any(sorted(o) != list(range(nt)) for o in order.tolist())):
            raise ValueError(f"runs: the number of executions, or their orders (executions x {nt}), "
                             f"each a permutation of the {nt} task indices; got shape {order.shape}")
    ne, nd = order.shape[0], len(deltas)
    # Executions outer, deltas inner: the threads take the runs of a kernel call in
    # contiguous blocks (prlib.exploration.in_parallel), and the slow runs (the large
    # libraries of delta = 1) spread over the blocks keep the threads evenly busy.  (A run's
    # order in a call changes nothing.)
    seq = [(d, e) for e in range(ne) for d in range(nd)]
    def stream(name: str) -> np.ndarray:
        return check_seeds(f"seeds({name!r})", seeds(name, nt), nt)

    learn_seeds = {(d, e): stream(f"delta-{deltas[d]:g}/execution-{e}") for d, e in seq}
    eval_seeds = {(d, e): stream(f"delta-{deltas[d]:g}/execution-{e}/evaluation") for d, e in seq}
    choice, rule_c = rule_code(rule, rule_c, readings)
    check_step_memory(len(seq), q, readings, domain, nt - 1)  # the last task reuses at most nt - 1
    libraries = [PolicyLibrary(domain) for _ in seq]
    out = {k: np.zeros((nd, ne, nt), dt) for k, dt in
           (("gain", float), ("W_max", float), ("W_omega", float), ("W_running", float),
            ("W_greedy", float), ("added", bool), ("lib_size", np.int64), ("omega_end", float))}
    out["policy"] = np.zeros((nd, ne, nt, domain.n_states), np.int8)
    delta_of = np.array([deltas[d] for d, _ in seq])
    for t in progress(range(nt), desc="PLPR tasks"):
        # checked once above: the goals, deltas and seeds of every step are the sequence's own
        res = _step(libraries, goals[[order[e, t] for _, e in seq]], delta_of,
                    np.array([learn_seeds[s][t] for s in seq]), q, reuse, prq_params, readings,
                    exploration, np.array([eval_seeds[s][t] for s in seq]), domain, n_threads, choice, rule_c)
        for i, (d, e) in enumerate(seq):
            for k in ("gain", "W_max", "W_omega", "W_running", "W_greedy", "added", "policy", "omega_end"):
                out[k][d, e, t] = res[k][i]
            out["lib_size"][d, e, t] = len(libraries[i])
    return PLPRRun(np.array(deltas), order, goals, **out, grid=domain.grid)


@checked
def plpr(library: PolicyLibrary, task, delta: float, seed: int = 0, q: QParams = QParams(),
         reuse: ReuseParams = ReuseParams(), prq_params: PRQParams = PRQParams(),
         readings: Readings = Readings(), n_threads: int | None = None) -> dict:
    """PLPR (Table 3) on one task: PRQ-Learning reusing ``library``, then Eq. 6.

    ``task`` is a task name, a ``Task`` or a goal cell of the library's domain.
    ``library`` is updated in place and returned under ``"library"``, with plain
    Python values: ``gain`` (the task's average gain, Eq. 1), ``W_max`` (the largest
    W_i of the library's policies; None when the library was empty: the first task
    is learned with the ``first_task`` strategy and always stored), ``W_omega`` (the
    one Eq. 6 used), ``W_running``, ``W_greedy`` (None unless ``w_omega = "greedy"``),
    ``added`` (bool) and ``policy`` (the learned policy, int8 array).
    """
    _check_library("library", library)
    t = as_task(task, library.domain)
    seeds = run_seeds(seed, 2)
    out = plpr_step([library], [t.goal], [check_delta(delta)], seeds[:1], q, reuse, prq_params,
                    readings, eval_seeds=seeds[1:], domain=library.domain, n_threads=n_threads)
    res = {k: (v[0] if k == "policy" else None if np.isnan(v[0]) else v[0].item())
           for k, v in out.items() if k != "added"}
    res["added"] = bool(out["added"][0])
    res["library"] = library
    return res
