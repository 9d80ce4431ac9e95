"""Notebook 04 (Sec. 6.3, Figs. 6-9): PLPR over the task distribution of Fig. 6.

Each of ``runs`` executions performs the ``n_tasks`` tasks in its own random
order with PLPR, once per delta, from an empty library (:func:`plpr`); the same
orders are learned from scratch by each strategy of Fig. 9(b)
(:func:`scratch`).  pi-reuse inside PRQ-Learning uses psi and the ``nu_sec63``
reading of upsilon.  :func:`plpr_readings` runs PLPR under the configuration's
readings and under the alternatives the claims are judged beside.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..config import Readings, ReuseParams
from ...domain import OFFICE, task_distribution
from ...exploration import Strategy, learn, strategy
from ...results import name_index
from ...library import PLPRRun, plpr_sequence
from ...progress import progress
from .base import EPISODE, Result, experiment


def tasks(c) -> list:
    """The task distribution of Fig. 6: ``n_tasks`` goal cells in the rooms (``task_seed``)
    of the experiment's map (the office for a configuration, ``tasks(cfg)``)."""
    return task_distribution(c.plpr.n_tasks, c.plpr.task_seed, domain=getattr(c, "domain", OFFICE))


@dataclass
class Orders(Result):
    """``order[e]``: the task indices in the order execution e performs them (shared by
    every delta and by the from-scratch strategies); ``goals`` the tasks' goal cells."""

    order: np.ndarray
    goals: np.ndarray


@experiment("sec63/orders", result=Orders, reads=("runs", "plpr.n_tasks", "plpr.task_seed"))
def orders(c) -> Orders:
    rng = np.random.default_rng(c.seed("permutations"))
    ts = tasks(c)
    return Orders(np.stack([rng.permutation(len(ts)) for _ in range(c.runs)]),
                  np.array([t.goal for t in ts]))


#: What PLPR reads of the readings: all but the measurement (``curve``) and the
#: from-scratch schedule of Fig. 9(b) (``scratch_schedule``), so neither repeats its runs.
PLPR_READINGS = tuple(f"readings.{f.name}" for f in fields(Readings)
                      if f.name not in ("curve", "scratch_schedule"))


def _reuse(c) -> ReuseParams:
    """pi-reuse inside Sec. 6.3's PRQ-Learning: psi of Sec. 6.1, upsilon by the ``nu_sec63`` reading."""
    return ReuseParams(psi=c.reuse.psi, nu=c.readings.nu_sec63)


@experiment("sec63/plpr", result=PLPRRun, needs=(orders,),
            reads=("q", "exploration", "reuse.psi", "prq", "plpr.deltas") + PLPR_READINGS)
def plpr(c, o: Orders) -> PLPRRun:
    """The experiment of Sec. 6.3: PLPR on every execution's order, once per delta.

    The loop is :func:`prlib.library.plpr_sequence`, with this experiment's streams.
    """
    return plpr_sequence(o.goals, c.plpr.deltas, o.order, seeds=c.seeds, domain=c.domain, q=c.q,
                         reuse=_reuse(c), prq_params=c.prq, readings=c.readings, exploration=c.exploration)


#: The readings the claims of Sec. 6.3 are also judged under, each flipped alone
#: (:meth:`prlib.paper.config.Config.flip`): the W_Omega of Eq. 4 and 6, and upsilon.
ALTERNATIVE_READINGS = ("w_omega", "nu_sec63")


def plpr_readings(cfg) -> dict:
    """:func:`plpr` under ``cfg``'s own readings (first) and with each of
    :data:`ALTERNATIVE_READINGS` flipped, keyed by ``readings.name``."""
    return {c.readings.name: plpr(c) for c in (cfg, *(cfg.flip(k) for k in ALTERNATIVE_READINGS))}


@dataclass
class Scratch(Result):
    """Fig. 9(b): ``gain[s, e, t]``, the average gain of the t-th task of execution e's
    order learned from scratch with ``strategies[s]``."""

    strategies: np.ndarray
    order: np.ndarray
    gain: np.ndarray

    def of(self, name: str) -> np.ndarray:
        """The gains (executions x tasks) of one strategy."""
        return self.gain[name_index("strategy", self.strategies, name)]


@experiment("sec63/scratch", result=Scratch, needs=(orders,),
            reads=("q", "exploration", "plpr.strategies", *EPISODE,
                   "readings.scratch_schedule"))
def scratch(c, o: Orders) -> Scratch:
    """Fig. 9(b): the task sequences of :func:`plpr`, each task learned from Q = 0.

    ``scratch_schedule``: ``per-task`` restarts epsilon and tau at 0 with every task;
    ``continued`` runs them on over the sequence, the t-th task (t = 0 ..) starting at
    episode t K of the schedule.  The run of (execution e, task t) has the same seed
    under both, so ``random`` and ``1-greedy``, which read neither epsilon nor tau, run
    the very same episodes under both readings."""
    ne, nt = o.order.shape
    dom = c.domain
    states = np.array([g[1] * dom.width + g[0] for g in o.goals[o.order.ravel()]])
    gain = np.zeros((len(c.plpr.strategies), ne, nt))
    K = c.q.episodes
    for si, s in enumerate(progress(c.plpr.strategies, desc="from scratch")):
        rule, seeds = strategy(s, c.exploration), c.seeds(s, ne * nt)
        if c.readings.scratch_schedule == "per-task":
            gain[si] = learn(states, seeds, rule, c.q, c.readings, dom).W.reshape(ne, nt)
            continue
        for t in range(nt):
            cont = Strategy(rule.name, rule.rule, eps0=min(rule.eps0 + t * K * rule.deps, 1.0),
                            deps=rule.deps, tau0=rule.tau0 + t * K * rule.dtau, dtau=rule.dtau)
            idx = np.arange(ne) * nt + t
            gain[si, :, t] = learn(states[idx], seeds[idx], cont, c.q, c.readings, dom).W
    return Scratch(np.array(c.plpr.strategies), o.order, gain)
