"""Figs. 4, 5 (notebook 03, Sec. 6.2)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ...results import smooth
from .style import PAPER_STYLE, STRATEGY_COLORS, band, band_kind, save

#: One clearly distinct colour per library (1-greedy keeps Fig. 2's).
LIBRARY_COLORS = {"L1": "#E69F00", "L2": "#009E73", "L3": "#D55E00",
                  "1-greedy": STRATEGY_COLORS["1-greedy"]}
LIBRARY_LABELS = {"L1": "L1 = {Π₂, Π₃, Π₄}", "L2": "L2 = {Π₁, Π₂, Π₃, Π₄}", "L3": "L3 = {Π₂, Π₃, Π₄, Π₅}",
                  "1-greedy": "1-greedy from scratch (Fig. 2)"}
#: Fig. 5's policies: Π_Ω, then Π₂ … Π₅ of L3.
POLICY_COLORS = ("#222222", "#0072B2", "#009E73", "#CC79A7", "#E69F00")


def _spread(output) -> str:
    return "± 1 std" if band_kind(output) == "std" else "with 95% CI"


def _paper_mark(ax, y, text):
    """The paper's value ``y`` as a dashed line, labelled just outside the right edge (off the data)."""
    ax.axhline(y, **PAPER_STYLE)
    ax.text(1.01, y, text, transform=ax.get_yaxis_transform(), ha="left", va="center", fontsize=8)


def _legend_below(fig, ax, ncol=2):
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=ncol, frameon=False)


def fig4_prq_libraries(curves: dict, window: int = 50, title: str | None = None, windows: bool = True,
                       name: str | None = None, output=None):
    """Fig. 4: gain per episode of PRQ-Learning on Ω.  ``curves`` maps a key to
    (gains runs x K, label, colour, line style) (:func:`library_curves`); ``title`` heads the
    title's statistics.  Each run's gains are smoothed by a trailing
    mean of ``window`` episodes, the line is the mean over runs, the band ±1 std (or the
    95 % CI when the output's band is "ci", :func:`prlib.paper.plots.band_kind`).  Dashed: the paper's 0.1 and 0.25 (claim C6);
    with ``windows``, the episodes C6 reads are shaded."""
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for g, label, color, ls in curves.values():
        g = np.asarray(g, dtype=float)
        x = np.arange(1, g.shape[1] + 1)
        line = band(ax, x, smooth(g, window), label=label, color=color, kind=band_kind(output))
        line.set_linestyle(ls)
    K = x[-1]
    if windows:
        ax.axvspan(400, min(500, K), color="0.85", lw=0, zorder=0, label="episodes C6 reads")
        ax.axvspan(K - max(1, round(K / 10)), K, color="0.85", lw=0, zorder=0)
    _paper_mark(ax, 0.1, "paper: > 0.1\nby episode 500")
    _paper_mark(ax, 0.25, "paper: > 0.25\nat the end")
    ax.set_xlabel("episode")
    ax.set_ylabel("gain per episode")
    ax.set_xlim(0, K)
    ax.set_ylim(bottom=0)
    runs = g.shape[0]
    ax.set_title(f"{title or 'PRQ-Learning on Ω'}: mean {_spread(output)} over {runs} runs "
                 f"(moving average of {window} episodes)", fontsize=10)
    _legend_below(fig, ax)
    fig.tight_layout()
    return save(fig, name, output)


def library_curves(res, scratch=None, libs=("L1", "L2", "L3"), suffix: str = "", ls: str = "-") -> dict:
    """The ``curves`` of :func:`fig4_prq_libraries` for a :class:`PRQRuns` (and the 1-greedy
    runs of notebook 01's :class:`Baselines`)."""
    out = {f"{lib}{suffix}": (res.of(lib), LIBRARY_LABELS[lib] + suffix, LIBRARY_COLORS[lib], ls)
           for lib in libs}
    if scratch is not None:
        out["1-greedy"] = (scratch.of("1-greedy"), LIBRARY_LABELS["1-greedy"], LIBRARY_COLORS["1-greedy"], "-")
    return out


def _runs_and_mean(ax, x, runs, color, label, thin_alpha=0.35):
    """Every run's trace, thin, and the mean over runs, thick (no band: the runs may split)."""
    for r in runs:
        ax.plot(x, r, color=color, lw=0.5, alpha=thin_alpha)
    ax.plot(x, runs.mean(axis=0), color=color, lw=2.0, label=label)


def fig5_reuse_gain_and_probabilities(res, checkpoints=None, reading: str = "", name: str | None = None,
                                      output=None):
    """Fig. 5 for L3 (a :class:`PRQRuns`): (a) W of each policy after every episode (index 0 is
    W_Ω, under the run's reading) and, if given, the greedy gain of the Q at a few episodes
    (:class:`Checkpoints`, mean ± std over runs); (b) P(Π_j) of Eq. 4 each episode.  Every
    run's trace is drawn thin and the mean thick: P(Π_Ω) can split into runs that go to 1 and
    runs locked out near 0, where a mean ± std band would describe no run.  Dashed: the
    paper's values (0.05, 0.15, 0.3 in (a); P = 1 and episode 400 in (b))."""
    W, P = res.traces("L3")
    labels = res.labels("L3")
    x = np.arange(1, W.shape[1] + 1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.9))
    for j, lab in enumerate(labels):
        note = ", the policy being learned" if j == 0 else ""
        _runs_and_mean(a, x, W[:, :, j], POLICY_COLORS[j], f"W({lab}){note}")
        _runs_and_mean(b, x, P[:, :, j], POLICY_COLORS[j], f"P({lab}){note}")
    if checkpoints is not None:
        g = np.asarray(checkpoints.gain, dtype=float)
        a.errorbar(checkpoints.episodes, g.mean(axis=1), yerr=g.std(axis=1), fmt="s", ms=5, lw=1,
                   color="#56B4E9", mec="black", mew=0.6, zorder=5, label="greedy gain of Π_Ω's current Q")
    _paper_mark(a, 0.05, "paper: W₂₋₄\n< 0.05")
    _paper_mark(a, 0.15, "paper: W₅\n≈ 0.15")
    _paper_mark(a, 0.3, "paper: W_Ω\n> 0.3 by 500")
    a.axvline(500, color="black", lw=0.8, ls=":", zorder=1)
    _paper_mark(b, 1.0, "paper:\nP(Π_Ω) → 1")
    b.axvline(400, **PAPER_STYLE)
    b.text(0.97, 0.5, "dashed: the paper's values\n(P(Π_Ω) the largest after\nepisode 400, then 1)",
           transform=b.transAxes, ha="right", va="center", fontsize=8)
    where = f" ({reading})" if reading else ""
    for ax, t, y in ((a, "(a) reuse gains W", "gain"), (b, "(b) probability of each policy (Eq. 4)",
                                                        "probability")):
        ax.set_xlabel("episode")
        ax.set_ylabel(y)
        ax.set_xlim(0, x[-1])
        ax.set_title(f"{t}{where}: {W.shape[0]} runs (thin) and their mean", fontsize=10)
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    a.set_ylim(0, max(0.45, 1.2 * float(np.nanmax(W.mean(axis=0)))))  # early one-episode W of a run can reach 1
    b.set_ylim(-0.02, 1.04)
    fig.tight_layout()
    return save(fig, name, output)
