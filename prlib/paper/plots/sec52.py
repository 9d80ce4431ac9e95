"""Figs. 10-12 (notebook 05, Sec. 5.2; the paper has no figures there: ours).

Each takes :class:`prlib.paper.experiments.sec52_theory.Theorems`.  Legends sit
outside the axes (below them), so no data is hidden; the deltas and the two
readings of the reuse gain each have their own, clearly distinct colour.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..claims.sec52 import THEORY_TOL
from .style import save

#: One colour per delta of Figs. 11 and 12 (Okabe-Ito blue, vermilion, bluish green).
DELTA_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00")
#: The two readings of the reuse gain's theta in Fig. 11(a), and its two estimate pairs in (b).
READING_COLORS = ("#0072B2", "#E69F00")
PAIR_COLORS = ("#CC79A7", "#009E73")


def _legend_below(ax, ncol: int = 2, **kw):
    """A legend under the axes (outside the data)."""
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=ncol, fontsize=8,
                     frameon=False, **kw)


def fig10_reuse_distance(th, name: str | None = None, output=None):
    """Fig. 10 (ours): the reuse distance d(Pi_i, Pi_j) = W*_j - W_ij (Eq. 5) of the
    tasks, rows and columns ordered by room (thin lines between rooms), and its
    antisymmetric part d_ij - d_ji (Theorem 1's condition ii asks it to be 0)."""
    D = np.asarray(th.D, dtype=float)
    rooms = np.asarray(th.rooms)
    stats = th.asymmetry()
    order = np.lexsort((np.arange(len(rooms)), rooms))
    Do = D[np.ix_(order, order)]
    edges = np.nonzero(np.diff(rooms[order]))[0] + 0.5
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 5.6))
    A = Do - Do.T
    lim = float(np.nanmax(np.abs(A))) or 1.0
    panels = ((axes[0], Do, "viridis", None, None, "d(Πᵢ, Πⱼ) = W*ⱼ − Wᵢⱼ"),
              (axes[1], A, "RdBu_r", -lim, lim, "d(Πᵢ, Πⱼ) − d(Πⱼ, Πᵢ)"))
    labels = [str(r) for r in np.unique(rooms)]
    ticks = [np.mean(np.nonzero(rooms[order] == r)[0]) for r in np.unique(rooms)]
    for ax, M, cmap, lo, hi, label in panels:
        im = ax.imshow(M, cmap=cmap, vmin=lo, vmax=hi, interpolation="nearest")
        for e in edges:
            ax.axhline(e, color="w", lw=0.6)
            ax.axvline(e, color="w", lw=0.6)
        ax.grid(False)
        ax.set_xticks(ticks, labels, fontsize=7)
        ax.set_yticks(ticks, labels, fontsize=7)
        ax.set_xlabel("task Ωⱼ (room id)")
        ax.set_ylabel("reused policy Πᵢ (room id)")
        fig.colorbar(im, ax=ax, shrink=0.85, label=label)
    axes[0].set_title("(a) reuse distance, tasks ordered by room", fontsize=10)
    axes[1].set_title(f"(b) asymmetry: ‖D − Dᵀ‖ / ‖D + Dᵀ‖ = {stats['relative']:.3f}\n"
                      f"(estimation noise alone ≈ {stats['noise_relative']:.3f})", fontsize=10)
    fig.tight_layout()
    return save(fig, name, output)


def fig11_proper_execution(th, name: str | None = None, output=None):
    """Fig. 11 (ours): (a) the confidence eta (Eq. 7) of every PRQ-Learning execution of
    PLPR, per delta, one box per reading of the reuse gain's theta (K = ``episodes``, the
    paper's, and K = 1), with the 0.95 that "confidence 1" is read as; (b) PRQ-Learning's
    own estimates against the independent ones (eta = 1 on y = x)."""
    deltas = [float(d) for d in th.deltas]
    readings = {"θ with the paper's K (Eq. 7's η)": th.eta, "θ with K = 1 (sensitivity)": th.eta_one}
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 5.2))
    ax = axes[0]
    width = 0.8 / len(readings)
    for k, ((label, eta), c) in enumerate(zip(readings.items(), READING_COLORS)):
        eta = np.asarray(eta, dtype=float)
        data = [e[np.isfinite(e)] for e in eta.reshape(len(deltas), -1)]
        pos = np.arange(len(deltas)) + (k - (len(readings) - 1) / 2) * width
        bp = ax.boxplot(data, positions=pos, widths=width * 0.85, patch_artist=True,
                        showfliers=False, medianprops={"color": "k"})
        for b in bp["boxes"]:
            b.set_facecolor(c)
            b.set_alpha(0.45)
        rng = np.random.default_rng(k)
        for p, dd in zip(pos, data):
            ax.scatter(p + rng.uniform(-width / 3, width / 3, len(dd)), dd, s=3, color=c, alpha=0.4, lw=0)
        ax.plot([], [], "s", color=c, alpha=0.7, label=label)
    ax.axhline(1 - THEORY_TOL, color="k", lw=0.9, ls="--",
               label=f"η = {1 - THEORY_TOL:g} (\"confidence 1\", {100 * THEORY_TOL:g} % tolerance)")
    ax.set_xticks(np.arange(len(deltas)), [f"δ = {d:g}" for d in deltas])
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("η (largest confidence for which Eq. 7 holds)")
    ax.set_title("(a) η of each PRQ-Learning execution of PLPR", fontsize=10)
    _legend_below(ax, ncol=1)
    ax = axes[1]
    pairs = {"W_max: PRQ's max Ŵᵢ vs. a fresh estimate": (th.W_max_hat, th.W_max_ref),
             "W_Π_Ω: PRQ's Ŵ₀ vs. its greedy gain": (th.W_pi_hat, th.W_pi_ref)}
    hi = 0.0
    for (label, (est, act)), c in zip(pairs.items(), PAIR_COLORS):
        est, act = np.asarray(est, float).ravel(), np.asarray(act, float).ravel()
        ok = np.isfinite(est) & np.isfinite(act)
        ax.scatter(act[ok], est[ok], s=5, alpha=0.4, color=c, lw=0, label=label)
        hi = max(hi, act[ok].max(initial=0), est[ok].max(initial=0))
    ax.plot([0, hi], [0, hi], "k--", lw=1, label="y = x (η = 1)")
    ax.set_xlim(0, hi * 1.02)
    ax.set_ylim(0, hi * 1.02)
    ax.set_xlabel("independent estimate (the actual value of Eq. 7)")
    ax.set_ylabel("PRQ-Learning's own estimate")
    ax.set_title("(b) PRQ-Learning's estimates against independent ones", fontsize=10)
    _legend_below(ax, ncol=1, markerscale=3)
    fig.tight_layout()
    return save(fig, name, output)


def fig12_theorem3_bound(th, name: str | None = None, output=None):
    """Fig. 12 (ours): Theorem 3 on held-out tasks.  x = the bound eta delta W*_Omega
    (Eq. 8), y = the measured average gain W_Omega of PRQ-Learning reusing the PLPR
    library; one colour per delta; Eq. 8 holds above y = x.  Runs with eta < 0.5 (an
    easy bound) are hollow.  (b): the same with eta = 1 (delta W*)."""
    deltas = [float(d) for d in th.deltas]
    Wo = np.asarray(th.W_omega, dtype=float)
    eta = np.asarray(th.eta3, dtype=float)
    panels = [("(a) bound with each run's measured η", "bound η δ W*_Ω (Eq. 8)", th.bound, th.holds, True),
              ("(b) the strongest form, η = 1", "bound δ W*_Ω (Eq. 8 with η = 1)", th.bound_eta1,
               th.holds_eta1, False)]
    fig, axes = plt.subplots(1, 2, figsize=(12.4, 6.2))
    hi = max(np.nanmax(th.bound), np.nanmax(th.bound_eta1), np.nanmax(Wo)) * 1.05
    for ax, (title, xlabel, b, holds, hollow) in zip(axes, panels):
        b = np.asarray(b, dtype=float)
        for d, c in zip(range(len(deltas)), DELTA_COLORS):
            x, y = b[d].ravel(), Wo[d].ravel()
            weak = ~(np.nan_to_num(eta[d].ravel(), nan=-1.0) >= 0.5) if hollow else np.zeros(x.shape, bool)
            ax.scatter(x[~weak], y[~weak], s=10, alpha=0.6, color=c, lw=0,
                       label=f"δ = {deltas[d]:g}: W_Ω > bound in {100 * np.mean(holds[d]):.0f} %")
            if weak.any():
                ax.scatter(x[weak], y[weak], s=12, alpha=0.8, facecolors="none", edgecolors=[c], lw=0.7)
        if hollow:
            ax.scatter([], [], s=12, facecolors="none", edgecolors="0.3", lw=0.7,
                       label="hollow: η < 0.5 (an easy bound)")
        ax.plot([0, hi], [0, hi], "k--", lw=1, label="y = x (Eq. 8 holds above)")
        ax.set_xlim(0, hi)
        ax.set_ylim(0, hi)
        ax.set_aspect("equal")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("measured W_Ω (average gain of PRQ-Learning)")
        ax.set_title(title, fontsize=10)
        _legend_below(ax, ncol=1, markerscale=1.5)
    fig.tight_layout()
    return save(fig, name, output)


#: One line style and marker per map of Fig. 13.
MAP_STYLES = ("-", "--", ":", "-.")
MAP_MARKERS = ("o", "s", "^", "D")


def fig13_premise_shares(premises: dict, name: str | None = None, output=None):
    """Fig. 13 (ours): Theorem 1's premises against K, per map (line style) and delta
    (colour), from :func:`prlib.paper.experiments.sec52_premises.load`: (a) the share of
    PRQ-Learning executions properly executed (premise i needs all of them), (b) the share
    of similar pairs similar one way only (premise ii needs at most 5 %).  A setting whose
    premise (i) was measured on drawn executions (``make premises-long``) is an open marker
    with its 95 % interval."""
    if premises is None:  # another configuration than the paper's: not run
        fig, ax = plt.subplots(figsize=(6, 1.2))
        ax.axis("off")
        ax.text(0.5, 0.5, "not run: `make premises` runs these settings under params/paper.yaml",
                ha="center", va="center")
        return save(fig, name, output)
    rows = premises["settings"]
    maps = list(dict.fromkeys(r["map"] for r in rows))
    deltas = list(dict.fromkeys(d for r in rows for d in r["deltas"]))
    fig, axes = plt.subplots(1, 2, figsize=(12.4, 5.0))
    panels = ((axes[0], "proper", "share of executions properly executed", 1.0,
               "premise (i): every execution"),
              (axes[1], "one_way", "share of similar pairs similar one way only", THEORY_TOL,
               f"premise (ii): ≤ {100 * THEORY_TOL:g} %"))
    for ax, key, ylabel, need, need_label in panels:
        for m, ls, mk in zip(maps, MAP_STYLES, MAP_MARKERS):
            for d, c in zip(deltas, DELTA_COLORS):
                pts = sorted((r["episodes"], r["deltas"][d][key]) for r in rows
                             if r["map"] == m and d in r["deltas"])
                ax.plot(*zip(*pts), ls, marker=mk, ms=5, color=c, label=f"{m}, δ = {d}")
                for r in rows:  # a sample estimate: open marker, its interval
                    if r["map"] == m and r.get("measured") == "premises" and key == "proper":
                        v = r["deltas"][d]
                        ax.errorbar([r["episodes"]], [v[key]], yerr=[[v[key] - v["proper_ci"][0]],
                                                                     [v["proper_ci"][1] - v[key]]],
                                    fmt=mk, ms=7, mfc="white", color=c, capsize=3, zorder=3)
        ax.axhline(need, color="k", lw=0.9, ls=(0, (4, 3)), label=need_label)
        if key == "proper" and any(r.get("measured") == "premises" for r in rows):
            ax.errorbar([], [], yerr=[], fmt="o", mfc="white", color="0.3", capsize=3,
                        label="drawn executions, 95 % interval")
        ax.set_xscale("log")
        ks = sorted({r["episodes"] for r in rows})
        ax.set_xticks(ks, [f"{k:,}".replace(",", " ") for k in ks])
        ax.minorticks_off()
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("K, episodes per task")
        ax.set_ylabel(ylabel)
        _legend_below(ax, ncol=len(maps) + 1 if len(maps) > 1 else 2)
    axes[0].set_title("(a) premise (i): PRQ-Learning properly executed (η ≥ 0.95, W_Π ≥ 0.95 W*)",
                      fontsize=10)
    axes[1].set_title("(b) premise (ii): δ-similarity symmetric", fontsize=10)
    fig.tight_layout()
    return save(fig, name, output)
