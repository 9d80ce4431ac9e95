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
from .results import mean_std

sns.set_theme(context="notebook", style="whitegrid", palette="colorblind")


def save(fig, name: str | None):
    """Save ``fig`` as ``figures/<name>`` (PNG, fixed dpi, no timestamp metadata)."""
    if name:
        fig.savefig(figure_path(name), dpi=120, bbox_inches="tight",
                    metadata={"Software": None})
    return fig


def band(ax, x, runs_by_x, label=None, color=None, std=True):
    """Mean over runs (axis 0) with a +-1 std band."""
    m, s = mean_std(np.asarray(runs_by_x))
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

# --- Sec. 6.1, 6.2: Figs. 3, 4, 5 (notebooks 02, 03) ---------------------------

# --- Sec. 6.3: Figs. 6-9 (notebook 04) -----------------------------------------

# --- Sec. 5.2: Figs. 10-12 (notebook 05) ---------------------------------------
