"""Figs. B1, B2 (notebook 07, beyond the paper): GPI against PRQ-Learning on new tasks.

Each takes :class:`prlib.paper.experiments.beyond_gpi.GPIRun`.  Legends sit below
the axes, outside the data.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ...results import smooth
from .style import STRATEGY_COLORS, band, band_kind, save

#: One colour per method (Okabe-Ito), the same in both figures.
METHOD_COLORS = {"gpi-q0": "#D55E00", "gpi-reuse": "#E69F00", "prq": "#0072B2",
                 "egreedy": STRATEGY_COLORS["egreedy"], "best": "#CC79A7", "optimal": "black"}
METHOD_LABELS = {"gpi-q0": "GPI-guided learning (GPI's Q as Q₀)", "gpi-reuse": "π-reuse of GPI's policy",
                 "prq": "PRQ-Learning", "egreedy": "ε-greedy from scratch"}
#: Marker per library (delta index).
DELTA_MARKERS = ("o", "s", "^", "D")


def _legend_below(ax, ncol: int, y: float = -0.16):
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, y), ncol=ncol, fontsize=8, frameon=False)


def figB1_gpi_evaluation(res, model_error: float, name: str | None = None, output=None):
    """Fig. B1: (a) the gain the successor representation predicts for every library
    policy on every new task against its Monte Carlo gain in the engine (y = x solid,
    +- ``model_error`` dashed), and GPI's own policies; (b) zero-shot gains per new task:
    the best single library policy and GPI's policy (mean over the executions' libraries,
    one marker per delta) and the model's optimal policy."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(13.5, 5.4), gridspec_kw={"width_ratios": [1, 1.6]})
    hi = float(max(np.max(res.pair_mc), np.max(res.pair_pred), np.max(res.gpi_gain))) * 1.05
    for i, delta in enumerate(res.deltas):
        k = res.pair_d == i
        a.scatter(res.pair_pred[k], res.pair_mc[k], s=5, alpha=0.35, marker=DELTA_MARKERS[i], lw=0,
                  color=("#0072B2", "#009E73")[i % 2], label=f"library policies, δ = {delta:g}")
    a.scatter(res.gpi_pred.ravel(), res.gpi_gain.ravel(), s=9, marker="x", lw=0.7,
              color=METHOD_COLORS["gpi-q0"], label="GPI's policies")
    x = np.array([0.0, hi])
    a.plot(x, x, color="0.2", lw=0.9)
    for s in (-1, 1):
        a.plot(x, x + s * model_error, color="0.4", lw=0.8, ls="--")
    a.set_xlim(0, hi)
    a.set_ylim(0, hi)
    a.set_aspect("equal")
    a.set_xlabel("predicted gain (successor representation on the cell model)")
    a.set_ylabel("gain in the engine (Monte Carlo)")
    a.set_title(f"(a) evaluation of a policy on a new task; dashed: ± {model_error:g}", fontsize=10)
    _legend_below(a, ncol=2, y=-0.13)

    order = np.argsort(res.opt_gain)
    xs = np.arange(len(order))
    b.plot(xs, res.opt_gain[order], color=METHOD_COLORS["optimal"], lw=1.0, ls="--", marker="_",
           label="the model's optimal policy")
    off = np.linspace(-0.15, 0.15, len(res.deltas)) if len(res.deltas) > 1 else [0.0]
    for i, delta in enumerate(res.deltas):
        for key, vals, color in (("best single library policy", res.best_gain[i], METHOD_COLORS["best"]),
                                 ("GPI's policy", res.gpi_gain[i], METHOD_COLORS["gpi-q0"])):
            m, s = vals.mean(axis=0)[order], vals.std(axis=0)[order]
            b.errorbar(xs + off[i], m, yerr=s, fmt=DELTA_MARKERS[i], ms=4, lw=0.8, capsize=2, color=color,
                       mfc=color if i == 0 else "white", label=f"{key}, δ = {delta:g}")
    b.set_xticks(xs, [f"({x},{y})" for x, y in res.held[order]], rotation=60, fontsize=7)
    b.set_xlabel("new task (goal cell), ordered by the optimal gain")
    b.set_ylabel("gain with no learning")
    # the error bars whole: the axis reaches the top of the highest bar
    top = max(float(np.max(vals.mean(axis=0) + vals.std(axis=0)))
              for i in range(len(res.deltas)) for vals in (res.best_gain[i], res.gpi_gain[i]))
    b.set_ylim(min(0.0, min(float(np.min(vals.mean(axis=0) - vals.std(axis=0)))
                            for i in range(len(res.deltas)) for vals in (res.best_gain[i], res.gpi_gain[i]))),
               max(hi, float(np.max(res.opt_gain)) * 1.05, top * 1.05))
    b.set_title(f"(b) zero-shot: mean ± 1 std over the {res.gpi_gain.shape[1]} executions' libraries",
                fontsize=10)
    _legend_below(b, ncol=3, y=-0.24)
    fig.tight_layout()
    return save(fig, name, output)


def figB2_gpi_learning(res, window: int, early: int, name: str | None = None, output=None):
    """Fig. B2: learning curves on the new tasks, one column per library: GPI-guided
    learning, pi-reuse of GPI's policy, PRQ-Learning and epsilon-greedy from scratch
    (each execution's mean over the new tasks; band over executions).  Top: all K
    episodes, a trailing ``window``-episode mean; bottom: the first 2 x ``early``
    episodes, unsmoothed.  Dotted: GPI's zero-shot gain; dashed: the model's optimal
    policy."""
    nd = len(res.deltas)
    K = res.curve.shape[-1]
    fig, axes = plt.subplots(2, nd, figsize=(6.6 * nd, 8.6), sharey=True, squeeze=False)
    opt = float(np.mean(res.opt_gain))
    for i, delta in enumerate(res.deltas):
        curves = {str(m): res.curve[j, i] for j, m in enumerate(res.methods)}
        curves["egreedy"] = res.scratch_curve
        for row, (n, w) in enumerate(((K, window), (min(K, 2 * early), 1))):
            ax = axes[row, i]
            x = np.arange(1, n + 1)
            for m in ("gpi-q0", "gpi-reuse", "prq", "egreedy"):
                band(ax, x, smooth(curves[m], w)[:, :n], METHOD_LABELS[m], METHOD_COLORS[m], kind=band_kind(output))
            ax.axhline(float(np.mean(res.gpi_gain[i])), color=METHOD_COLORS["gpi-q0"], ls=":", lw=1.2,
                       label="GPI's policy, no learning")
            ax.axhline(opt, color=METHOD_COLORS["optimal"], ls="--", lw=0.9, label="the model's optimal policy")
            if row == 1:
                ax.axvline(early, color="0.5", lw=0.7)
                # labelled in the gap between the reuse curves above and the learners from scratch
                # below, on a white ground so that no curve runs through the words
                ax.text(early, 0.42, f" first {early}", transform=ax.get_xaxis_transform(), fontsize=8,
                        color="0.35", ha="left", va="center",
                        bbox=dict(facecolor="white", edgecolor="none", alpha=0.85, pad=1.0))
            ax.set_xlim(1, n)
            ax.set_xlabel("episode")
            spread = "± 1 std" if band_kind(output) == "std" else "with 95 % CI"
            what = f"{w}-episode mean" if w > 1 else "per episode"
            ax.set_title(f"δ = {delta:g} ({np.mean(res.sizes[i]):.1f} policies): {what}, mean {spread} "
                         f"over {res.curve.shape[2]} libraries", fontsize=10)
        axes[0, i].set_ylim(0, max(opt * 1.1, 0.1))
    for row in range(2):
        axes[row, 0].set_ylabel(f"gain, mean over {len(res.held)} new tasks")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, -0.01))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return save(fig, name, output)
