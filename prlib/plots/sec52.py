"""Figs. 10-12 (notebook 05, Sec. 5.2; the paper has no figures there: ours)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns

from . import BAND, PAPER_STYLE, STRATEGY_COLORS, band, draw_map, paper_line, save

def fig10_reuse_distance(D, rooms, stats: dict | None = None, name: str | None = None):
    """Fig. 10 (ours; the paper has no figure for Sec. 5.2): the reuse distance
    d(Pi_i, Pi_j) = W*_j - W_ij (Eq. 5) of the tasks, rows and columns
    ordered by room (thin lines between rooms), and its antisymmetric part
    d_ij - d_ji (Theorem 1's condition ii asks it to be 0).  ``stats`` is
    :func:`prlib.theory.asymmetry`'s output, quoted in the title."""
    D = np.asarray(D, dtype=float)
    rooms = np.asarray(rooms)
    order = np.lexsort((np.arange(len(rooms)), rooms))
    Do = D[np.ix_(order, order)]
    edges = np.nonzero(np.diff(rooms[order]))[0] + 0.5
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 5.6))
    A = Do - Do.T
    lim = float(np.nanmax(np.abs(A))) or 1.0
    panels = ((axes[0], Do, "viridis", None, None, "d(Πᵢ, Πⱼ) = W*ⱼ − Wᵢⱼ"),
              (axes[1], A, "RdBu_r", -lim, lim, "d(Πᵢ, Πⱼ) − d(Πⱼ, Πᵢ)"))
    for ax, M, cmap, lo, hi, label in panels:
        im = ax.imshow(M, cmap=cmap, vmin=lo, vmax=hi, interpolation="nearest")
        for e in edges:
            ax.axhline(e, color="w", lw=0.6)
            ax.axvline(e, color="w", lw=0.6)
        ax.grid(False)
        ticks = [np.mean(np.nonzero(rooms[order] == r)[0]) for r in np.unique(rooms)]
        ax.set_xticks(ticks, [str(r) for r in np.unique(rooms)], fontsize=7)
        ax.set_yticks(ticks, [str(r) for r in np.unique(rooms)], fontsize=7)
        ax.set_xlabel("task Ωⱼ (room id)")
        ax.set_ylabel("reused policy Πᵢ (room id)")
        fig.colorbar(im, ax=ax, shrink=0.85, label=label)
    axes[0].set_title("(a) reuse distance, tasks ordered by room", fontsize=10)
    t = "(b) asymmetry"
    if stats:
        t += (f": ‖D − Dᵀ‖ / ‖D + Dᵀ‖ = {stats['relative']:.3f}"
              + (f" (noise alone ≈ {stats['noise_relative']:.3f})" if "noise_relative" in stats else ""))
    axes[1].set_title(t, fontsize=10)
    fig.tight_layout()
    return save(fig, name)


def fig11_proper_execution(eta_by_reading: dict, deltas, pairs: dict | None = None,
                           name: str | None = None):
    """Fig. 11 (ours): the confidence eta of every PRQ-Learning execution
    (Definition 10, Eq. 7), per delta, one box per reading of the reuse gain
    (``eta_by_reading``: label -> array [delta, ...], NaN ignored).  With
    ``pairs`` (label -> (estimate, actual) arrays), a second panel puts
    PRQ-Learning's own estimates against the independent ones (y = x)."""
    deltas = list(deltas)
    n_r = len(eta_by_reading)
    fig, axes = plt.subplots(1, 2 if pairs else 1, figsize=(12.5 if pairs else 6.5, 4.6),
                             squeeze=False)
    ax = axes[0, 0]
    colors = sns.color_palette("colorblind", n_r)
    width = 0.8 / n_r
    for k, (label, eta) in enumerate(eta_by_reading.items()):
        eta = np.asarray(eta, dtype=float)
        data = [e[np.isfinite(e)] for e in eta.reshape(len(deltas), -1)]
        pos = np.arange(len(deltas)) + (k - (n_r - 1) / 2) * width
        bp = ax.boxplot(data, positions=pos, widths=width * 0.85, patch_artist=True,
                        showfliers=False, medianprops={"color": "k"})
        for b in bp["boxes"]:
            b.set_facecolor(colors[k])
            b.set_alpha(0.6)
        rng = np.random.default_rng(k)
        for p, dd in zip(pos, data):
            ax.scatter(p + rng.uniform(-width / 3, width / 3, len(dd)), dd, s=3, color=colors[k],
                       alpha=0.35, lw=0)
        ax.plot([], [], "s", color=colors[k], label=label)
    ax.set_xticks(np.arange(len(deltas)), [f"δ = {d:g}" for d in deltas])
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("η (largest confidence for which Eq. 7 holds)")
    ax.set_title("(a) η of each PRQ-Learning execution of PLPR", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)
    if pairs:
        ax = axes[0, 1]
        hi = 0.0
        for (label, (est, act)), c in zip(pairs.items(), sns.color_palette("colorblind", len(pairs))):
            est, act = np.asarray(est, float).ravel(), np.asarray(act, float).ravel()
            ok = np.isfinite(est) & np.isfinite(act)
            ax.scatter(act[ok], est[ok], s=5, alpha=0.4, color=c, lw=0, label=label)
            hi = max(hi, act[ok].max(initial=0), est[ok].max(initial=0))
        ax.plot([0, hi], [0, hi], "k--", lw=1, label="y = x (η = 1)")
        ax.set_xlabel("independent estimate (actual value)")
        ax.set_ylabel("PRQ-Learning's own estimate")
        ax.set_title("(b) PRQ-Learning's estimates against independent ones", fontsize=10)
        ax.legend(loc="upper left", fontsize=8, markerscale=3)
    fig.tight_layout()
    return save(fig, name)


def fig12_theorem3_bound(W_omega, bound, deltas, bound_eta1=None, eta=None, name: str | None = None):
    """Fig. 12 (ours): Theorem 3 on held-out tasks.  x = the bound
    eta delta W*_Omega (Eq. 8), y = the measured average gain W_Omega of
    PRQ-Learning reusing the PLPR library; one colour per delta (arrays
    [delta, ...]); Eq. 8 holds above y = x.  ``bound_eta1`` (delta W*)
    draws the same with eta = 1 in a second panel.  With ``eta``, the runs
    with eta < 0.5 (an easy bound) are drawn hollow in panel (a)."""
    deltas = list(deltas)
    panels = [("(a) bound with the measured η", "bound η δ W*_Ω (Eq. 8)", bound)]
    if bound_eta1 is not None:
        panels.append(("(b) the strongest form, η = 1", "bound δ W*_Ω (Eq. 8 with η = 1)", bound_eta1))
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 5.0), squeeze=False)
    Wo = np.asarray(W_omega, dtype=float)
    for ax, (title, xlabel, b) in zip(axes[0], panels):
        b = np.asarray(b, dtype=float)
        hi = max(np.nanmax(b), np.nanmax(Wo)) * 1.05
        for d, c in zip(range(len(deltas)), sns.color_palette("colorblind", len(deltas))):
            x, y = b[d].ravel(), Wo[d].ravel()
            held = np.mean(y > x)  # a NaN bound (no eta) counts as a failure
            weak = np.zeros(x.shape, bool)
            if eta is not None and b is bound:
                e = np.asarray(eta, dtype=float)[d].ravel()
                weak = ~(e >= 0.5)
            ax.scatter(x[~weak], y[~weak], s=8, alpha=0.5, color=c, lw=0,
                       label=f"δ = {deltas[d]:g}: W_Ω > bound in {100 * held:.0f} %")
            if weak.any():
                ax.scatter(x[weak], y[weak], s=10, alpha=0.7, facecolors="none", edgecolors=[c], lw=0.6)
        if eta is not None and b is bound:
            ax.scatter([], [], s=10, facecolors="none", edgecolors="gray", lw=0.6,
                       label="hollow: η < 0.5 (an easy bound)")
        ax.plot([0, hi], [0, hi], "k--", lw=1, label="y = x")
        ax.set_xlim(0, hi)
        ax.set_ylim(0, hi)
        ax.set_aspect("equal")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("measured W_Ω (average gain of PRQ-Learning)")
        ax.set_title(title, fontsize=10)
        ax.legend(loc="upper left", fontsize=8, markerscale=2)
    fig.tight_layout()
    return save(fig, name)
