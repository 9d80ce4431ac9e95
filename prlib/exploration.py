"""Sec. 6: Q-learning from scratch with the paper's four exploration strategies.

Epsilon follows the **paper's convention**: epsilon is the probability of the
*greedy* action ("1-greedy" is fully greedy); it starts at 0 and grows by
``eps_step`` per episode.  Boltzmann draws P(a) proportional to
exp(tau Q(s, a)), tau from 0, + ``tau_step`` per episode
(:class:`prlib.settings.ExplorationParams`): a larger tau is greedier.  The episode
loop is :func:`prlib.kernels.learn_runs`; :func:`learn` is its one entry, and
:func:`world`, :func:`learning` and :func:`acting` build the kernels' parameters
(:mod:`prlib.kernels`' named tuples) with the types the kernels are compiled for.
"""
from __future__ import annotations

import queue
import threading
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass

import numba
import numpy as np

from . import kernels
from .checks import (PrlibError, check_array, check_choice, check_float, check_int, check_integers,
                     check_memory, check_seeds, show)
from .settings import ExplorationParams, QParams, Readings, checked
from .domain import OFFICE, Domain, Task, as_task, check_policies
from .results import LearningResult, run_seeds

#: The four strategies of Fig. 2, in the paper's order.
STRATEGY_NAMES = ("random", "1-greedy", "egreedy", "boltzmann")


@dataclass(frozen=True)
class Strategy:
    """An action-selection rule with its per-episode schedule (Sec. 6).

    In episode k: epsilon = min(eps0 + k * deps, 1) is the probability of the
    greedy action (``egreedy``), tau = tau0 + k * dtau Boltzmann's P(a) proportional to
    exp(tau Q(s, a)) (``boltzmann``; a larger tau is greedier, the inverse of a
    temperature).  ``random`` and ``greedy`` ignore both.
    """

    name: str
    rule: int
    eps0: float = 0.0
    deps: float = 0.0
    tau0: float = 0.0
    dtau: float = 0.0

    def __post_init__(self):
        if self.rule not in (kernels.RANDOM, kernels.GREEDY, kernels.EGREEDY, kernels.BOLTZMANN):
            raise PrlibError(f"rule: unknown rule {self.rule!r}; allowed are 0..3 {kernels.RULE_NAMES}")
        check_float("eps0", self.eps0, 0.0, 1.0)
        check_float("deps", self.deps, 0.0, 1.0)
        check_float("tau0", self.tau0, 0.0)
        check_float("dtau", self.dtau, 0.0)


@checked
def strategy(name: "Strategy | str", exploration: ExplorationParams = ExplorationParams()) -> Strategy:
    """The strategy of Fig. 2 called ``name``, with the schedules of ``exploration``."""
    if isinstance(name, Strategy):
        return name
    if not isinstance(name, str):
        raise PrlibError(f"strategy: expected a strategy name ({', '.join(STRATEGY_NAMES)}) or a "
                         f"Strategy, got {show(name)}")
    key = check_choice("strategy", name, STRATEGY_NAMES)
    return {"random": Strategy("random", kernels.RANDOM),
            "1-greedy": Strategy("1-greedy", kernels.GREEDY),
            "egreedy": Strategy("egreedy", kernels.EGREEDY, deps=exploration.eps_step),
            "boltzmann": Strategy("boltzmann", kernels.BOLTZMANN, dtau=exploration.tau_step)}[key]


def dynamics(readings) -> tuple[int, int]:
    """The kernels' ints for the readings of the dynamics: (gain_shift, wall_rule), the
    wall rule holding the ``wall`` and ``noise`` readings (``kernels.PATH + kernels.AFTER`` ...)."""
    noise = kernels.NOISE_CODES[kernels.NOISE_MODELS.index(getattr(readings, "noise", "xy"))]
    return (kernels.GAIN_SHIFTS.index(readings.gain), kernels.WALL_RULES.index(readings.wall) + noise)


def start_states(readings, domain: Domain) -> np.ndarray:
    """The cells an episode starts from (the ``starts`` reading; the goal is skipped
    when drawing): every free cell, or the room cells only."""
    if getattr(readings, "starts", "free") == "room":
        return domain.room_states
    return domain.free_states


def world(domain: Domain, readings) -> kernels.World:
    """The kernels' map and dynamics: the walls, the start cells (the ``starts`` reading)
    and the wall rule (the ``wall`` and ``noise`` readings)."""
    starts = np.require(start_states(readings, domain), np.int64, "C")
    return kernels.World(domain.wall, starts, dynamics(readings)[1])


def learning(q: QParams, readings) -> kernels.Learning:
    """The kernels' Q-learning step: H, alpha, gamma, and the ``gain`` reading's shift."""
    return kernels.Learning(int(q.horizon), float(q.alpha), float(q.gamma), dynamics(readings)[0])


def acting(rule: int, eps: float = 0.0, tau: float = 0.0, psi: float = 0.0, nu: float = 1.0,
           eps_from_psi: bool = False) -> kernels.Acting:
    """How an episode acts (:class:`prlib.kernels.Acting`, Table 1): the past policy with
    probability psi nu**(h-1) at step h, else ``rule`` with epsilon ``eps`` (1 - psi_h if
    ``eps_from_psi``) and Boltzmann's ``tau`` (larger is greedier)."""
    return kernels.Acting(int(rule), float(eps), float(tau), float(psi), float(nu), bool(eps_from_psi))


def per_run(array, dtype) -> np.ndarray:
    """``array`` as the kernels take a per-run array: C-contiguous, writable, of ``dtype``
    (a copy only where it is not), so every call has the one type they are compiled for."""
    return np.require(array, dtype, "CW")


_threads = threading.local()  # the count set by ``threads``, per calling thread
_pool: ThreadPoolExecutor | None = None


@contextmanager
def threads(n: int | None):
    """Run the kernels on ``n`` threads inside the block (None: all cores,
    ``numba.config.NUMBA_NUM_THREADS``).  Per calling thread, like numba's own."""
    if n is None:
        yield
        return
    n = check_int("threads", n, 1, numba.config.NUMBA_NUM_THREADS)
    old = getattr(_threads, "n", None)
    _threads.n = n
    try:
        yield
    finally:
        _threads.n = old


def in_parallel(kernel, runs, *args) -> None:
    """``kernel(runs, *args)`` over blocks of the runs (the rows of every array of the
    named tuple ``runs``) on the threads of :func:`threads`; the kernels release the GIL.
    Small blocks taken in turn keep every thread busy when runs differ in length.  A
    run's results do not depend on its block: each run has its own stream."""
    global _pool
    n = len(runs[0])
    t = min(getattr(_threads, "n", None) or numba.config.NUMBA_NUM_THREADS, n)
    if t <= 1:
        kernel(runs, *args)
        return
    size = -(-n // (4 * t))
    blocks = queue.SimpleQueue()
    for a in range(0, n, size):
        blocks.put(a)

    def work():
        while True:
            try:
                a = blocks.get_nowait()
            except queue.Empty:
                return
            kernel(type(runs)(*(x[a:a + size] for x in runs)), *args)

    if _pool is None:
        _pool = ThreadPoolExecutor(max(1, numba.config.NUMBA_NUM_THREADS - 1), "prlib-kernels")
    helpers = [_pool.submit(work) for _ in range(t - 1)]
    work()
    for f in helpers:
        f.result()


def check_goals(goals, domain: Domain, starts: np.ndarray | None = None) -> np.ndarray:
    """Goal states as int64, each a free cell of ``domain`` with at least one
    other cell of ``starts`` (default: the free cells) to start from (episodes
    never start at the goal)."""
    goals = check_integers("goals", goals)
    free = domain.free_states
    bad = ~np.isin(goals, free)
    if bad.any():
        raise PrlibError(f"goals: state {int(goals[bad][0])} is not a free cell of the "
                         f"{domain.width}x{domain.height} domain")
    starts = free if starts is None else np.asarray(starts)
    if len(starts) < 2 and (len(starts) == 0 or np.isin(starts, goals).any()):
        what = "free cell" if np.array_equal(starts, free) else "room cell (starts reading)"
        raise PrlibError(f"goals: the domain has no {what} other than the goal to start from")
    return goals


def check_run_memory(runs: int, episodes: int, domain: Domain, per_episode: int = 12,
                     per_run: int = 0) -> None:
    """Refuse ``runs`` runs of ``episodes`` episodes whose arrays would not fit in memory:
    a Q table (S x A float64) and a seed per run, ``per_episode`` bytes per run and
    episode (a gain and a step count: 12), before any seed is drawn."""
    nbytes = (runs * (domain.n_states * domain.n_actions * 8 + 400 + per_run)
              + runs * episodes * per_episode)
    check_memory(f"runs={runs}, episodes={episodes}", nbytes)


@checked
def learn(goals: np.ndarray, seeds: np.ndarray, strategy: Strategy, q: QParams,
          readings: Readings = Readings(), domain: Domain = OFFICE,
          library: np.ndarray | None = None, past_index: np.ndarray | None = None,
          psi: float = 0.0, nu: float = 1.0, eps_from_psi: bool = False,
          Q0: np.ndarray | None = None, n_threads: int | None = None) -> LearningResult:
    """Run ``len(seeds)`` learning runs; run r learns goal state ``goals[r]``.

    The one entry to :func:`prlib.kernels.learn_runs`: Q-learning with
    ``strategy``, biased with pi-reuse by ``library[past_index[r]]`` where
    ``past_index[r] >= 0`` (Table 1).  ``Q0`` (runs x S x A) warm-starts Q.
    """
    if not isinstance(strategy, Strategy):
        raise PrlibError(f"strategy: expected a prlib.exploration.Strategy, got {show(strategy)}")
    goals = check_goals(goals, domain, start_states(readings, domain))
    seeds = check_seeds("seeds", seeds)
    runs = check_int("runs (len(seeds))", seeds.shape[0], 1)
    if goals.shape != (runs,):
        raise PrlibError(f"goals: expected one goal per run ({runs}), got shape {goals.shape}")
    S, A = domain.n_states, domain.n_actions
    psi = check_float("psi", psi, 0.0, 1.0)
    nu = check_float("nu", nu, 0.0, 1.0)
    check_run_memory(runs, q.episodes, domain)
    library = check_library(library, domain)
    past_index = check_integers("past_index", np.full(runs, -1) if past_index is None else past_index,
                                -1, len(library) - 1)
    if past_index.shape != (runs,):
        raise PrlibError(f"past_index: expected {runs} indices in [-1, {len(library) - 1}]")
    Q = np.zeros((runs, S, A)) if Q0 is None else check_array("Q0", Q0, (runs, S, A)).copy()
    return _learn(goals, seeds, strategy, q, readings, domain, library, past_index, psi, nu,
                  eps_from_psi, Q, n_threads)


def check_library(library, domain: Domain) -> np.ndarray:
    """The policies pi-reuse may reuse, as the kernels take them (int8, n x S); None or
    an empty list: none."""
    if library is None or (hasattr(library, "__len__") and len(library) == 0):
        library = np.zeros((0, domain.n_states), dtype=np.int8)  # nothing reused
    return per_run(check_policies("library", library, domain), np.int8)


def _learn(goals, seeds, strategy, q, readings, domain, library, past_index, psi, nu, eps_from_psi,
           Q, n_threads) -> LearningResult:
    """:func:`learn` on values its checks have given: ``goals`` and ``past_index`` int64
    and ``seeds`` uint64 (one per run), ``library`` from :func:`check_library`, ``Q``
    (runs x S x A, float64) the start, updated in place.  Callers that have checked their
    own arguments (:func:`q_learning`, :func:`prlib.reuse.reuse_runs`) call it directly."""
    runs = seeds.shape[0]
    gains = np.zeros((runs, q.episodes))
    steps = np.zeros((runs, q.episodes), dtype=np.int32)
    runs_ = kernels.LearnRuns(per_run(seeds, np.uint64), per_run(goals, np.int64),
                              per_run(past_index, np.int64), per_run(Q, np.float64), gains, steps)
    act = acting(strategy.rule, strategy.eps0, strategy.tau0, psi, nu, eps_from_psi)
    with threads(n_threads):
        in_parallel(kernels.learn_runs, runs_, world(domain, readings), learning(q, readings), act,
                    kernels.Schedule(float(strategy.deps), float(strategy.dtau)), library)
    return LearningResult(gains, steps, runs_.Q)


@checked
def q_learning(task: Task | str, strategy_name: Strategy | str = "egreedy", runs: int = 10,
               seed: int = 0, q: QParams = QParams(), readings: Readings = Readings(),
               exploration: ExplorationParams = ExplorationParams(),
               domain: Domain | None = None, n_threads: int | None = None) -> LearningResult:
    """Q-learning from scratch on one task (Sec. 6, Fig. 2), ``runs`` times.

    Q starts at 0; each run has its own random stream derived from ``seed``.
    """
    t = as_task(task, domain)
    s = strategy(strategy_name, exploration)
    runs = check_int("runs", runs, 1)
    check_run_memory(runs, q.episodes, t.domain)
    goals = np.full(runs, check_goals([t.state], t.domain, start_states(readings, t.domain))[0])
    S, A = t.domain.n_states, t.domain.n_actions
    res = _learn(goals, run_seeds(seed, runs), s, q, readings, t.domain, check_library(None, t.domain),
                 np.full(runs, -1, np.int64), 0.0, 1.0, False, np.zeros((runs, S, A)), n_threads)
    res.params = {"algorithm": "q_learning", "task": list(t.goal), "strategy": asdict(s),
                  "runs": runs, "seed": seed, **asdict(q), **asdict(readings)}
    return res
