"""Figs. 1, 2 (notebook 01, Sec. 3 and 6)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ...results import smooth
from .style import PAPER_STYLE, STRATEGY_COLORS, band, band_kind, draw_map, save

#: Display names of the strategies of Fig. 2, in the paper's words.
FIG2_LABELS = {"random": "random", "1-greedy": "1-greedy (fully greedy)",
               "egreedy": "ε-greedy (ε: 0 → +0.0005 / episode)",
               "boltzmann": "Boltzmann (τ: 0 → +5 / episode)"}


def task_label(name: str) -> str:
    """'omega' -> 'Ω', 'omega3' -> 'Ω₃' (other names unchanged)."""
    if name.startswith("omega"):
        return "Ω" + name[5:].translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))
    return name


def fig1_office_domain(domain, tasks, name: str | None = None, output=None):
    """Fig. 1: the office map, each room its own colour, the goal cells of the tasks.

    ``tasks`` is a list of :class:`prlib.domain.Task` (or a name -> Task dict);
    each goal cell is filled and labelled with its task name (Ω, Ω₁ ...).
    Door cells are marked with a small tick so the room boundaries read.
    """
    from matplotlib.patches import Rectangle

    tasks = list(tasks.values()) if isinstance(tasks, dict) else list(tasks)
    fig, ax = plt.subplots(figsize=(7.2, 6.6))
    draw_map(ax, domain)
    ys, xs = np.nonzero(domain.grid == "d")
    ax.scatter(xs + 0.5, ys + 0.5, marker="s", s=18, color="0.55", lw=0, label="door")
    goals = np.array([t.goal for t in tasks]).reshape(-1, 2)
    for r in range(domain.n_rooms):
        # Room id at the cell nearest the room's centre that is not next to a goal.
        cells = np.array(domain.room_cells(r))
        far = np.abs(cells[:, None, :] - goals[None, :, :]).max(axis=2).min(axis=1, initial=9) > 1
        pool = cells[far] if far.any() else cells
        cx, cy = pool[np.argmin(((pool - cells.mean(axis=0)) ** 2).sum(axis=1))] + 0.5
        ax.text(cx, cy, f"R{r}", ha="center", va="center", fontsize=7, color="0.3")
    for t in tasks:
        x, y = t.goal
        ax.add_patch(Rectangle((x, y), 1, 1, color="crimson", zorder=3))
        ax.text(x + 0.5, y + 0.52, task_label(t.name), ha="center", va="center",
                fontsize=8.5, color="white", fontweight="bold", zorder=4)
    ax.set_title(f"Office domain ({domain.width} × {domain.height}, {domain.n_rooms} rooms); "
                 "goal cells of Ω, Ω₁…Ω₅", fontsize=10)
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    return save(fig, name, output)


def fig2_exploration_baselines(res, window: int = 20, name: str | None = None, output=None):
    """Fig. 2: gain per episode of Q-learning from scratch with the four strategies
    (:class:`prlib.paper.experiments.sec6_baselines.Baselines`).

    Each run's per-episode gain is smoothed by a trailing mean of ``window``
    episodes; the line is the mean over runs and the band ±1 std over runs (or
    the 95 % CI when the output's band is "ci", :func:`~prlib.paper.plots.band_kind`).  The dashed line is the paper's "almost 0.1"
    of 1-greedy (claim C2).
    """
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for key in res.strategies:
        gains = res.of(key)
        x = np.arange(1, gains.shape[1] + 1)
        band(ax, x, smooth(gains, window), label=FIG2_LABELS.get(key, key), kind=band_kind(output),
             color=STRATEGY_COLORS.get(key))
    ax.axhline(0.1, **PAPER_STYLE)  # labelled outside the axes, off the curves
    ax.text(1.01, 0.1, "paper:\n1-greedy\n≈ 0.1", transform=ax.get_yaxis_transform(), ha="left",
            va="center", fontsize=8)
    ax.set_xlabel("episode")
    ax.set_ylabel("gain per episode")
    ax.set_xlim(0, x[-1])
    ax.set_ylim(bottom=0)
    spread = "± 1 std" if band_kind(output) == "std" else "with 95% CI"
    ax.set_title(f"Learning from scratch on Ω: mean {spread} over {gains.shape[0]} runs "
                 f"(moving average of {window} episodes)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    return save(fig, name, output)
