"""One function per paper figure (``fig2_exploration_baselines`` draws Fig. 2),
plus the shared style.  Each returns the matplotlib Figure and saves it to
``figures/`` when given a file name."""
from __future__ import annotations

import os
import sys

import matplotlib

if "ipykernel" not in sys.modules and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")  # headless outside notebooks
import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns

from .paths import figure_path
from .results import mean_ci, mean_std

sns.set_theme(context="notebook", style="whitegrid", palette="colorblind")


def save(fig, name: str | None):
    """Save ``fig`` as ``figures/<name>`` (PNG, fixed dpi, no timestamp metadata)."""
    if name:
        fig.savefig(figure_path(name), dpi=120, bbox_inches="tight",
                    metadata={"Software": None})
    return fig


#: What the shaded band around a mean shows: "std" (+-1 std over runs, as the
#: paper) or "ci" (95% confidence interval of the mean, for many repetitions).
BAND = {"kind": "std"}


def set_band(kind: str) -> None:
    """Choose what every figure's band shows: ``"std"`` or ``"ci"``."""
    if kind not in ("std", "ci"):
        raise ValueError(f"band: must be 'std' or 'ci', got {kind!r}")
    BAND["kind"] = kind


def band(ax, x, runs_by_x, label=None, color=None, std=True):
    """Mean over runs (axis 0) with a band of +-1 std or a 95% CI (:func:`set_band`)."""
    runs_by_x = np.asarray(runs_by_x)
    if BAND["kind"] == "ci" and runs_by_x.shape[0] > 1:
        m, s = mean_ci(runs_by_x)
    else:
        m, s = mean_std(runs_by_x)
    line, = ax.plot(x, m, label=label, color=color, lw=1.5)
    if std:
        ax.fill_between(x, m - s, m + s, color=line.get_color(), alpha=0.2, lw=0)
    return line


def draw_map(ax, domain, room_colors: bool = True):
    """The office map: walls dark, each room its own pale colour, corridor and doors light."""
    from matplotlib.colors import ListedColormap

    h, w = domain.shape
    img = np.full((h, w), -2.0)
    img[domain.wall == 0] = -1.0
    if room_colors:
        img[domain.rooms >= 0] = domain.rooms[domain.rooms >= 0]
    n = max(domain.n_rooms, 1)
    pale = sns.color_palette("pastel", n)
    cmap = ListedColormap([(0.2, 0.2, 0.25), (0.96, 0.96, 0.96)] + list(pale))
    ax.imshow(img + 2, cmap=cmap, vmin=0, vmax=n + 1, interpolation="nearest",
              extent=(0, w, h, 0))
    ax.set_xticks(range(0, w + 1, 4))
    ax.set_yticks(range(0, h + 1, 4))
    ax.grid(False)
    ax.set_aspect("equal")
    return ax


# --- Sec. 3, 6: Figs. 1, 2 (notebook 01) ---------------------------------------

#: Display names of the strategies of Fig. 2, in the paper's words.
FIG2_LABELS = {"random": "random", "1-greedy": "1-greedy (fully greedy)",
               "egreedy": "ε-greedy (ε: 0 → +0.0005 / episode)",
               "boltzmann": "Boltzmann (τ: 0 → +5 / episode)"}


def task_label(name: str) -> str:
    """'omega' -> 'Ω', 'omega3' -> 'Ω₃' (other names unchanged)."""
    if name.startswith("omega"):
        return "Ω" + name[5:].translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))
    return name


def fig1_office_domain(domain, tasks, name: str | None = None):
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
    return save(fig, name)


def fig2_exploration_baselines(results_by_strategy: dict, window: int = 20,
                               name: str | None = None):
    """Fig. 2: gain per episode of Q-learning from scratch with the four strategies.

    Each run's per-episode gain is smoothed by a trailing mean of ``window``
    episodes; the line is the mean over runs and the band ±1 std over runs.
    """
    from .results import smooth

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    runs = None
    for key, r in results_by_strategy.items():
        gains = np.asarray(getattr(r, "gains", r), dtype=float)
        runs = gains.shape[0]
        x = np.arange(1, gains.shape[1] + 1)
        band(ax, x, smooth(gains, window), label=FIG2_LABELS.get(key, key))
    ax.set_xlabel("episode")
    ax.set_ylabel("gain per episode")
    ax.set_xlim(0, x[-1])
    ax.set_ylim(bottom=0)
    spread = "± 1 std" if BAND["kind"] == "std" else "with 95% CI"
    ax.set_title(f"Learning from scratch on Ω: mean {spread} over {runs} runs "
                 f"(moving average of {window} episodes)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return save(fig, name)

# --- Sec. 6.1, 6.2: Figs. 3, 4, 5 (notebooks 02, 03) ---------------------------

# --- Sec. 6.3: Figs. 6-9 (notebook 04) -----------------------------------------

# --- Sec. 5.2: Figs. 10-12 (notebook 05) ---------------------------------------
