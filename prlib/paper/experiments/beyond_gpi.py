"""Notebook 07 (beyond the paper): PRQ-Learning against Generalized Policy
Improvement (GPI, :mod:`prlib.transfer`) on PLPR's own libraries.

The libraries are the final ones of notebook 04's PLPR runs
(:func:`prlib.paper.experiments.sec63_plpr.plpr`) at each delta of ``gpi_deltas``,
one per execution.  The new tasks are ``gpi_held_out`` room cells that are
no goal of the 50 tasks (:func:`held_out`, stream ``held-out``).  Each
(library, new task) pair is one run of every method, ``K`` episodes of at most
``H`` actions:

* ``gpi-q0``     GPI-guided learning: Q-learning from GPI's action values, fully
  greedy (:func:`prlib.transfer.gpi_learning`; the choice is argued there);
* ``gpi-reuse``  the other choice, for comparison: pi-reuse (Table 1) with GPI's
  policy as the past policy, from Q = 0 (psi of Sec. 6.1, upsilon by ``nu_sec63``);
* ``prq``        PRQ-Learning over the library (Table 2), as inside PLPR;
* ``egreedy``    epsilon-greedy from scratch (Fig. 2's schedule), the same number of
  runs per task (it uses no library).

Besides the learning, GPI's policy is followed with no learning (zero-shot),
every library policy is evaluated on every new task by Monte Carlo in the
engine (the reference of the model's predictions, and the best single policy
of the GPI theorem), and the model's optimal policy (value iteration) gives a
reference for the best gain reachable.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import ReuseParams
from ...domain import OFFICE, held_out_tasks
from ...exploration import learn, strategy
from ...results import delta_index, end_window, name_index
from ...reuse import evaluate, mean_se, prq, reuse_runs
from ...theory import transition_model, value_iteration
from ...transfer import gpi_learning, library_values, predicted_gain
from .base import Result, experiment
from .sec63_plpr import PLPR_READINGS, plpr

#: The learning methods that reuse a library, in the order of :attr:`GPIRun.methods`.
METHODS = ("gpi-q0", "gpi-reuse", "prq")


@dataclass
class GPIRun(Result):
    """Notebook 07's measurements; [d, e, h] = (delta of :attr:`deltas`, execution,
    new task of :attr:`held`).

    Evaluation of every library policy on every new task, one entry per pair p:
    ``pair_d``, ``pair_e``, ``pair_h``, ``pair_member`` (index in the library),
    ``pair_pred`` (the successor representation's predicted gain), ``pair_pred_h``
    (the model's, with the horizon H; the first execution's libraries only, NaN elsewhere), ``pair_mc``, ``pair_se`` (Monte Carlo in the
    engine, ``gpi_screen_episodes`` episodes).

    Zero-shot, [d, e, h]: ``best_member`` (the library policy of largest Monte Carlo
    gain) and ``best_gain``/``best_se`` (its fresh evaluation), ``gpi_gain``/
    ``gpi_se`` (GPI's policy followed), ``gpi_pred`` (its predicted gain),
    ``gpi_same`` (share of free cells where GPI acts as the best policy);
    ``opt_gain``/``opt_se`` [h] (the model's optimal policy followed).

    Learning: ``methods`` (:data:`METHODS`), ``curve[m, d, e, k]`` the gain of
    episode k averaged over the new tasks, ``early``/``end``/``whole[m, d, e, h]``
    each run's mean gain over the first ``gpi_early`` episodes, the last K / 10
    and all K; ``scratch_curve[r, k]``, ``scratch_early``/``end``/``whole[r, h]``
    the same for epsilon-greedy (run r of each task).  ``sizes[d, e]``: library sizes.
    """

    deltas: np.ndarray
    held: np.ndarray
    sizes: np.ndarray
    pair_d: np.ndarray
    pair_e: np.ndarray
    pair_h: np.ndarray
    pair_member: np.ndarray
    pair_pred: np.ndarray
    pair_pred_h: np.ndarray
    pair_mc: np.ndarray
    pair_se: np.ndarray
    best_member: np.ndarray
    best_gain: np.ndarray
    best_se: np.ndarray
    gpi_gain: np.ndarray
    gpi_se: np.ndarray
    gpi_pred: np.ndarray
    gpi_same: np.ndarray
    opt_gain: np.ndarray
    opt_se: np.ndarray
    methods: np.ndarray
    curve: np.ndarray
    early: np.ndarray
    end: np.ndarray
    whole: np.ndarray
    scratch_curve: np.ndarray
    scratch_early: np.ndarray
    scratch_end: np.ndarray
    scratch_whole: np.ndarray

    def index(self, delta: float) -> int:
        """The position of ``delta`` in :attr:`deltas`."""
        return delta_index(self.deltas, delta)

    def method(self, name: str) -> int:
        """The position of a learning method in :attr:`methods`."""
        return name_index("method", self.methods, name)

    def window(self, which: str, name: str, d: int | None = None) -> np.ndarray:
        """Run means [e, h] over the ``which`` window (``early``, ``end``, ``whole``) of
        method ``name`` at delta index ``d`` (``egreedy``: no delta)."""
        if which not in ("early", "end", "whole"):
            raise ValueError(f"which: must be 'early', 'end' or 'whole', got {which!r}")
        if name == "egreedy":
            return getattr(self, f"scratch_{which}")
        return getattr(self, which)[self.method(name), d]


@experiment("beyond/gpi", result=GPIRun, needs=(plpr,), modules=("transfer", "theory"),
            reads=("q", "exploration", "reuse.psi", "prq") + PLPR_READINGS + ("theory.model_samples",
                   "gpi.gpi_deltas", "gpi.gpi_held_out", "gpi.gpi_screen_episodes",
                   "gpi.gpi_eval_episodes", "gpi.gpi_early"))
def gpi_run(c, run) -> GPIRun:
    """Notebook 07: GPI and PRQ-Learning on new tasks with PLPR's final libraries."""

    dom = OFFICE
    S, A = dom.n_states, dom.n_actions
    q, rd = c.q, c.readings
    K = q.episodes
    deltas = np.array(c.gpi.gpi_deltas, float)
    dix = [run.index(d) for d in deltas]
    nd, ne = len(deltas), run.order.shape[0]
    held = np.array([t.goal for t in held_out_tasks(run.goals, c.gpi.gpi_held_out, c.seed("held-out"), dom)],
                    np.int64)
    hs = held[:, 1] * dom.width + held[:, 0]
    nh = len(hs)
    P = transition_model(c.theory.model_samples, c.seed("model"), dom, rd)

    _, opt = value_iteration(P, hs, q.gamma, rd)
    opt_gain, opt_se = mean_se(evaluate(opt, hs, c.seeds("optimal", nh), c.gpi.gpi_eval_episodes,
                                         q, rd, dom))

    sizes = np.zeros((nd, ne), np.int64)
    pol_gpi = np.zeros((nd, ne, nh, S), np.int8)
    Q0 = np.zeros((nd, ne, nh, S, A))
    gpi_pred = np.zeros((nd, ne, nh))
    pairs = {k: [] for k in ("d", "e", "h", "member", "pred", "pred_h", "policy")}
    for i, d in enumerate(dix):
        for e in range(ne):
            pols = run.library(d, e).policies
            n = sizes[i, e] = len(pols)
            pol_gpi[i, e], Q0[i, e], pred = library_values(P, pols, hs, q, rd, dom)
            for h in range(nh):  # GPI's own policy, one per new task
                gpi_pred[i, e, h] = predicted_gain(P, pol_gpi[i, e, h][None], hs[h:h + 1], q, rd, dom)[0, 0]
            pairs["pred"].append(pred.ravel())
            # the horizon's share of the error, on the first execution's library (H iterations
            # per policy and task: too slow for all of them, and it is ~1e-4)
            pairs["pred_h"].append(predicted_gain(P, pols, hs, q, rd, dom, horizon=q.horizon).ravel()
                                   if e == 0 else np.full(n * nh, np.nan))
            pairs["member"].append(np.repeat(np.arange(n), nh))
            pairs["h"].append(np.tile(np.arange(nh), n))
            pairs["d"].append(np.full(n * nh, i))
            pairs["e"].append(np.full(n * nh, e))
            pairs["policy"].append(np.repeat(pols, nh, axis=0))
    pairs = {k: np.concatenate(v) for k, v in pairs.items()}

    # every library policy on every new task, by Monte Carlo in the engine
    mc = np.zeros(len(pairs["d"]))
    mc_se = np.zeros_like(mc)
    for i, delta in enumerate(deltas):
        k = pairs["d"] == i
        mc[k], mc_se[k] = mean_se(evaluate(pairs["policy"][k], hs[pairs["h"][k]],
                                            c.seeds(f"delta-{delta:g}/screen", int(k.sum())),
                                            c.gpi.gpi_screen_episodes, q, rd, dom))
    best = np.zeros((nd, ne, nh), np.int64)
    for i in range(nd):
        for e in range(ne):
            k = np.nonzero((pairs["d"] == i) & (pairs["e"] == e))[0]
            for h in range(nh):
                kh = k[pairs["h"][k] == h]
                best[i, e, h] = pairs["member"][kh[np.argmax(mc[kh])]]

    # zero-shot: GPI's policy and the best library policy, fresh evaluations
    goal_runs = np.tile(hs, ne)  # [e, h] flattened
    gpi_gain, gpi_se, best_gain, best_se, same = (np.zeros((nd, ne, nh)) for _ in range(5))
    free = dom.free_states
    for i, (d, delta) in enumerate(zip(dix, deltas)):
        g, s = mean_se(evaluate(pol_gpi[i].reshape(-1, S), goal_runs,
                                 c.seeds(f"delta-{delta:g}/gpi", ne * nh), c.gpi.gpi_eval_episodes, q, rd, dom))
        gpi_gain[i], gpi_se[i] = g.reshape(ne, nh), s.reshape(ne, nh)
        bp = np.stack([run.library(d, e).policies[best[i, e]] for e in range(ne)])  # e x h x S
        g, s = mean_se(evaluate(bp.reshape(-1, S), goal_runs,
                                 c.seeds(f"delta-{delta:g}/best", ne * nh), c.gpi.gpi_eval_episodes, q, rd, dom))
        best_gain[i], best_se[i] = g.reshape(ne, nh), s.reshape(ne, nh)
        same[i] = (bp[..., free] == pol_gpi[i][..., free]).mean(axis=-1)

    # learning: K episodes per (library, new task)
    reuse = ReuseParams(psi=c.reuse.psi, nu=rd.nu_sec63)
    libs, lib_sizes = run.final_libraries()
    ee, hh = np.repeat(np.arange(ne), nh), np.tile(np.arange(nh), ne)
    curve = np.zeros((len(METHODS), nd, ne, K))
    early, end, whole = (np.zeros((len(METHODS), nd, ne, nh)) for _ in range(3))
    tail = slice(*end_window(K))

    def keep(m, i, gains):
        g = gains.reshape(ne, nh, K)
        curve[m, i] = g.mean(axis=1)
        early[m, i], end[m, i], whole[m, i] = (g[..., :c.gpi.gpi_early].mean(-1), g[..., tail].mean(-1),
                                               g.mean(-1))

    for i, (d, delta) in enumerate(zip(dix, deltas)):
        name = f"delta-{delta:g}"
        keep(0, i, gpi_learning(hs[hh], c.seeds(f"{name}/gpi-q0", ne * nh),
                                Q0[i].reshape(-1, S, A), q, rd, dom).gains)
        keep(1, i, reuse_runs(pol_gpi[i].reshape(-1, S), np.arange(ne * nh), hs[hh],
                              c.seeds(f"{name}/gpi-reuse", ne * nh), q, reuse, rd, dom).gains)
        keep(2, i, prq(hs[hh], c.seeds(f"{name}/prq", ne * nh), libs[d][ee], lib_sizes[d][ee],
                       q, reuse, c.prq, rd, dom).gains)
    g = learn(hs[hh], c.seeds("egreedy", ne * nh), strategy("egreedy", c.exploration), q, rd,
              dom).gains.reshape(ne, nh, K)

    return GPIRun(deltas, held, sizes, pairs["d"], pairs["e"], pairs["h"], pairs["member"],
                  pairs["pred"], pairs["pred_h"], mc, mc_se, best, best_gain, best_se,
                  gpi_gain, gpi_se, gpi_pred, same, opt_gain, opt_se, np.array(METHODS),
                  curve, early, end, whole, g.mean(axis=1), g[..., :c.gpi.gpi_early].mean(-1),
                  g[..., tail].mean(-1), g.mean(-1))
