"""Figs. 6-9 (notebook 04, Sec. 6.3)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns

from . import BAND, PAPER_STYLE, STRATEGY_COLORS, band, draw_map, paper_line, save

def _room_ids(ax, domain, avoid=()):
    """Write each room's id at the room cell nearest its centre that is not in ``avoid``."""
    avoid = {tuple(c) for c in avoid}
    for r in range(domain.n_rooms):
        cells = np.array(domain.room_cells(r))
        free = [c for c in cells if tuple(c) not in avoid] or list(cells)
        c = min(free, key=lambda c: np.sum((c - cells.mean(axis=0)) ** 2))
        ax.text(c[0] + 0.5, c[1] + 0.55, str(r), ha="center", va="center", fontsize=7,
                color="0.35")


def fig6_task_distribution(domain, tasks, name: str | None = None):
    """Fig. 6: the goal areas of the task distribution (one task per goal cell).

    Rooms are coloured and numbered; each goal cell is filled.
    """
    from matplotlib.patches import Rectangle

    goals = np.array([t.goal for t in tasks]).reshape(-1, 2)
    fig, ax = plt.subplots(figsize=(7.2, 6.6))
    draw_map(ax, domain)
    for x, y in goals:
        ax.add_patch(Rectangle((x + 0.1, y + 0.1), 0.8, 0.8, color="crimson", zorder=3))
    _room_ids(ax, domain, avoid=goals)
    per_room = np.bincount([domain.room_of(tuple(g)) for g in goals], minlength=domain.n_rooms)
    ax.set_title(f"{len(goals)} goal areas, one task each, in {domain.n_rooms} rooms "
                 f"({per_room.min()}–{per_room.max()} per room; room ids in grey)", fontsize=10)
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    fig.tight_layout()
    return save(fig, name)


def fig7_library_size(results, name: str | None = None, n_rooms: int | None = None):
    """Fig. 7: library size against the number of tasks performed, one curve
    per delta, mean ± 1 std over the executions.

    ``results`` is one :func:`prlib.library.run_plpr` result or a dict
    label -> result (one panel each, e.g. the readings of W_Omega and nu).
    """
    if isinstance(results, dict) and "lib_size" in results:
        results = {"": results}
    fig, axes = plt.subplots(1, len(results), figsize=(6.4 * len(results), 4.6),
                             sharey=True, squeeze=False)
    for ax, (label, r) in zip(axes[0], results.items()):
        size = np.asarray(r["lib_size"])
        nd, ne, nt = size.shape
        x = np.arange(1, nt + 1)
        for d, delta in enumerate(r["deltas"]):
            band(ax, x, size[d], label=f"δ = {delta:g}")
        ax.plot(x, x, ls=":", color="0.6", lw=1, label="every policy stored")
        if n_rooms:
            ax.axhline(n_rooms, ls="--", color="0.4", lw=1, label=f"{n_rooms} rooms")
        ax.set_xlim(1, nt)
        ax.set_ylim(0, nt + 1)
        ax.set_xlabel("tasks performed")
        ax.set_title(f"{label + ': ' if label else ''}mean ± 1 std over {ne} executions",
                     fontsize=10)
    axes[0, 0].set_ylabel("policies in the library")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return save(fig, name)


def fig8_core_policies(result, tasks, d: int, execution: int = 0, name: str | None = None):
    """Fig. 8: the final library of one execution at delta index ``d``.

    Top: every task's goal (outlined) and the core-policies' goals (shaded)
    on the map with its numbered rooms.  Bottom: how many rooms hold no,
    exactly one, or several core-policies, in that execution and as the mean
    ± std over all executions.
    """
    from matplotlib.patches import Rectangle

    from ..library import library_of, library_rooms

    domain = tasks[0].domain
    lib = library_of(result, d, execution, tasks)
    counts = library_rooms(result, d, tasks)  # executions x rooms
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.6, 8.6), layout="constrained",
                                 gridspec_kw={"height_ratios": [3.0, 1]})
    draw_map(ax, domain)
    goals = np.array([t.goal for t in tasks]).reshape(-1, 2)
    for x, y in goals:
        ax.add_patch(Rectangle((x + 0.12, y + 0.12), 0.76, 0.76, fill=False, ec="crimson",
                               lw=1.4, zorder=3))
    for x, y in lib.goals:
        ax.add_patch(Rectangle((x + 0.12, y + 0.12), 0.76, 0.76, color="crimson", zorder=4))
    _room_ids(ax, domain, avoid=goals)
    ax.plot([], [], "s", mfc="none", mec="crimson", label="goal of a task")
    ax.plot([], [], "s", color="crimson", label="goal of a core-policy")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    delta = float(result["deltas"][d])
    ax.set_title(f"δ = {delta:g}, execution {execution}: {len(lib)} core-policies "
                 f"after {len(goals)} tasks", fontsize=10)
    cats = {"none": counts == 0, "exactly one": counts == 1, "several": counts >= 2}
    k = np.arange(len(cats))
    shown = [v[execution].sum() for v in cats.values()]
    per_exec = np.array([v.sum(axis=1) for v in cats.values()])  # categories x executions
    bx.bar(k - 0.2, shown, 0.4, label=f"execution {execution}", color="crimson")
    bx.bar(k + 0.2, per_exec.mean(axis=1), 0.4, yerr=per_exec.std(axis=1), capsize=3,
           label=f"mean ± std, {counts.shape[0]} executions", color="0.55")
    for i, v in enumerate(shown):
        bx.text(i - 0.2, v + 0.2, str(v), ha="center", va="bottom", fontsize=8)
    bx.set_xticks(k, list(cats))
    bx.set_xlabel("core-policies in the room")
    bx.set_ylabel(f"rooms (of {domain.n_rooms})")
    bx.set_ylim(0, domain.n_rooms)
    bx.legend(fontsize=8)
    return save(fig, name)


#: Display names of the from-scratch strategies of Fig. 9(b).
FIG9_LABELS = {"random": "random", "1-greedy": "1-greedy", "egreedy": "ε-greedy",
               "boltzmann": "Boltzmann"}


def fig9_plpr_gain(result, scratch, name: str | None = None):
    """Fig. 9: (a) the average gain of each task in performance order with
    PLPR, one curve per delta; (b) the same task sequences learned from
    scratch, one curve per strategy.  Mean over the executions, with the 95 %
    confidence band of the mean whatever :func:`set_band` says: with five
    overlapping curves, +-1 std bands would hide them."""
    gain = np.asarray(result["gain"])
    nd, ne, nt = gain.shape
    x = np.arange(1, nt + 1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(12.5, 4.6), sharey=True)
    for d, delta in enumerate(result["deltas"]):
        band(a, x, gain[d], f"δ = {delta:g}", kind="ci")
    sg = np.asarray(scratch["gain"])
    for i, s in enumerate(scratch["strategies"]):
        band(b, x, sg[i], FIG9_LABELS.get(str(s), str(s)), kind="ci")
    for ax, t in ((a, "(a) PLPR"), (b, "(b) from scratch")):
        ax.set_xlim(1, nt)
        ax.set_xlabel("task (in performance order)")
        ax.set_title(f"{t}: mean over {ne} executions, 95 % CI band", fontsize=10)
        ax.legend(loc="lower right", fontsize=8, ncol=2)
    a.set_ylim(bottom=0)
    a.set_ylabel("average gain of the task (K episodes)")
    fig.tight_layout()
    return save(fig, name)
