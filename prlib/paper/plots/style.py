"""The style every figure shares: colours, the band around a mean, the paper's values
as dashed lines, the office map, and saving a figure to the output folder."""
from __future__ import annotations

import os
import sys

import matplotlib

if "ipykernel" not in sys.modules and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")  # headless outside notebooks
import numpy as np
import seaborn as sns

from ..paths import figure_path
from ...results import mean_ci, mean_std

sns.set_theme(context="notebook", style="whitegrid", palette="colorblind")


def save(fig, name: str | None, output=None):
    """Save ``fig`` as ``<output>/<name>`` (PNG, fixed dpi, no timestamp metadata),
    atomically: a killed run leaves the previous file or the new one, never half of one.
    ``output``: a folder, relative to the working directory; by default the run's
    output folder (:func:`prlib.paper.paths.figures_dir`)."""
    if name:
        path = figure_path(name, output)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        try:
            fig.savefig(tmp, format="png", dpi=120, bbox_inches="tight", metadata={"Software": None})
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    return fig


def band_kind(output) -> str:
    """What the shaded band around a mean shows in a run's figures: the ``band`` of its
    output (:class:`prlib.paper.paths.Output`), "std" (+-1 std over runs, as the paper) or "ci"
    (95% confidence interval of the mean, for many repetitions); "std" for a plain folder."""
    return getattr(output, "band", "std")


def band(ax, x, runs_by_x, label=None, color=None, std=True, kind: str = "std"):
    """Mean over runs (axis 0) with a band of +-1 std or a 95% CI: ``kind``
    "std" or "ci" (:func:`band_kind`)."""
    runs_by_x = np.asarray(runs_by_x, dtype=float)
    if kind == "ci" and runs_by_x.shape[0] > 1:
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
    pale = sns.husl_palette(n, h=0.02, s=0.65, l=0.82)  # n distinct pale hues (pastel has 10)
    cmap = ListedColormap([(0.2, 0.2, 0.25), (0.96, 0.96, 0.96)] + list(pale))
    ax.imshow(img + 2, cmap=cmap, vmin=0, vmax=n + 1, interpolation="nearest",
              extent=(0, w, h, 0))
    ax.set_xticks(range(0, w + 1, 4))
    ax.set_yticks(range(0, h + 1, 4))
    ax.grid(False)
    ax.set_aspect("equal")
    return ax


# --- Sec. 3, 6: Figs. 1, 2 (notebook 01) ---------------------------------------

#: One clearly distinct colour per strategy, the same in Figs. 2 and 9(b).
STRATEGY_COLORS = {"random": "0.55", "1-greedy": "#0072B2", "egreedy": "#009E73",
                   "boltzmann": "#CC79A7"}
#: The paper's values, drawn where a claim turns on them.
PAPER_STYLE = dict(color="black", lw=0.9, ls="--", zorder=1)


def paper_line(ax, y, text, x=0.99, va="bottom"):
    """A dashed line at the paper's value ``y``, labelled at the right end (at the left end
    when ``x`` < 0.5)."""
    ax.axhline(y, **PAPER_STYLE)
    ax.text(x, y, text, transform=ax.get_yaxis_transform(), ha="right" if x >= 0.5 else "left", va=va,
            fontsize=8)
