"""Figs. 4, 5 (notebook 03, Sec. 6.2)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns

from . import BAND, PAPER_STYLE, STRATEGY_COLORS, band, draw_map, paper_line, save

def fig4_prq_libraries(gains_by_label: dict, window: int = 50, title: str | None = None,
                       name: str | None = None):
    """Fig. 4: gain per episode of PRQ-Learning on Ω with each library (and of
    1-greedy from scratch, drawn grey): each run's gains smoothed by a
    trailing mean of ``window`` episodes, the mean over runs and a band of
    ±1 std (or CI, :func:`set_band`)."""
    from ..results import smooth

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    colors = iter(sns.color_palette("colorblind"))
    for label, r in gains_by_label.items():
        g = np.asarray(getattr(r, "gains", r), dtype=float)
        x = np.arange(1, g.shape[1] + 1)
        band(ax, x, smooth(g, window), label=label,
             color="0.35" if label.startswith("1-greedy") else next(colors))
        runs = g.shape[0]
    ax.axhline(0.1, color="0.5", lw=0.6, ls=":")
    ax.axhline(0.25, color="0.5", lw=0.6, ls=":")
    ax.set_xlabel("episode")
    ax.set_ylabel("gain per episode")
    ax.set_xlim(0, x[-1])
    ax.set_ylim(bottom=0)
    ax.set_title(title or f"PRQ-Learning on Ω: mean ± 1 std over {runs} runs "
                          f"(moving average of {window} episodes)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return save(fig, name)


def fig5_reuse_gain_and_probabilities(W_trace, P_trace, labels, greedy_gain: dict | None = None,
                                      name: str | None = None):
    """Fig. 5: (a) W_j after each episode (Table 2's running means; index 0
    is W_Ω) and, if given, the greedy gain of the new policy's Q at a few
    episodes ({episode: per-run gains}); (b) P(Π_j) of Eq. 4 each episode.
    Means over runs with ±1 std bands; ``labels`` names index 0, 1, ..."""
    W = np.asarray(W_trace, dtype=float)
    P = np.asarray(P_trace, dtype=float)
    x = np.arange(1, W.shape[1] + 1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.3))
    colors = sns.color_palette("colorblind", len(labels))
    for j, lab in enumerate(labels):
        band(a, x, W[:, :, j], label=f"W({lab})" if j else "W_Ω (Table 2: running mean)",
             color=colors[j])
        band(b, x, P[:, :, j], label=f"P({lab})", color=colors[j])
    if greedy_gain:
        eps = sorted(greedy_gain)
        g = np.array([np.asarray(greedy_gain[e], dtype=float) for e in eps])
        a.errorbar(eps, g.mean(axis=1), yerr=g.std(axis=1), fmt="s--", ms=4, lw=1,
                   color=colors[0], mfc="white", label="greedy gain of Π_Ω's current Q")
    a.axhline(0.05, color="0.5", lw=0.6, ls=":")
    a.axhline(0.3, color="0.5", lw=0.6, ls=":")
    for ax, t, y in ((a, "(a) reuse gains W", "gain"), (b, "(b) probability of each policy (Eq. 4)",
                                                          "probability")):
        ax.set_xlabel("episode")
        ax.set_ylabel(y)
        ax.set_xlim(0, x[-1])
        ax.set_title(f"{t}, mean ± 1 std over {W.shape[0]} runs", fontsize=10)
        ax.legend(fontsize=8, loc="center right")
    a.set_ylim(bottom=0)
    b.set_ylim(-0.02, 1.02)
    fig.tight_layout()
    return save(fig, name)
