"""Figs. 6-9 (notebook 04, Sec. 6.3)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import STRATEGY_COLORS, band, band_kind, draw_map, paper_line, save

#: One clearly distinct colour per delta (none of them a colour of STRATEGY_COLORS).
DELTA_COLORS = {0.0: "#D55E00", 0.25: "#332288", 0.5: "#44AA99", 0.75: "#DDAA33", 1.0: "#AA4499"}
#: Display names of the from-scratch strategies of Fig. 9(b).
FIG9_LABELS = {"random": "random", "1-greedy": "1-greedy", "egreedy": "ε-greedy",
               "boltzmann": "Boltzmann"}
#: Softer style of a fact of the domain (not a value of the paper's figures).
_DOMAIN_STYLE = dict(color="0.45", lw=0.9, ls=":", zorder=1)


def _delta_color(delta: float, i: int):
    return DELTA_COLORS.get(round(float(delta), 6), plt.get_cmap("tab10")(i % 10))


def _legend_below(ax, ncol: int, y: float = -0.16):
    """The axes' legend under the plot, off the data."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, y), ncol=ncol, fontsize=8, frameon=False)


def _room_ids(ax, domain, avoid=()):
    """Write each room's id at the room cell nearest its centre that is not in ``avoid``."""
    avoid = {tuple(c) for c in avoid}
    for r in range(domain.n_rooms):
        cells = np.array(domain.room_cells(r))
        free = [c for c in cells if tuple(c) not in avoid] or list(cells)
        c = min(free, key=lambda c: np.sum((c - cells.mean(axis=0)) ** 2))
        ax.text(c[0] + 0.5, c[1] + 0.55, str(r), ha="center", va="center", fontsize=7,
                color="0.35")


def fig6_task_distribution(domain, tasks, name: str | None = None, output=None):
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
    return save(fig, name, output)


def fig7_library_size(runs, n_rooms: int | None = None, name: str | None = None, output=None):
    """Fig. 7: library size against the number of tasks performed, one curve per delta,
    mean ± 1 std over the executions (or the 95 % CI when the output's band is "ci", :func:`~prlib.paper.plots.band_kind`).

    ``runs`` is one :class:`~prlib.paper.experiments.sec63_plpr.PLPRRun` or a dict readings
    label -> PLPRRun (one panel each, the run's own readings first).  Dashed: the
    paper's values the claim turns on (about 14 at delta = 0.25, almost all at
    delta = 1); dotted: the domain's ``n_rooms`` and "every policy stored".
    """
    runs = runs if isinstance(runs, dict) else {"": runs}
    fig, axes = plt.subplots(1, len(runs), figsize=(4.6 * len(runs) + 0.6, 4.4), sharey=True,
                             squeeze=False)
    for ax, (label, r) in zip(axes[0], runs.items()):
        nd, ne, nt = r.lib_size.shape
        x = np.arange(1, nt + 1)
        for d, delta in enumerate(r.deltas):
            band(ax, x, r.lib_size[d], label=f"δ = {delta:g}", color=_delta_color(delta, d),
                 kind=band_kind(output))
        ax.plot(x, x, **_DOMAIN_STYLE, label="every policy stored")
        # the two labels share one line above both, where no curve runs
        paper_line(ax, 14, "")
        text = "paper: δ = 0.25 ≈ 14 (dashed)"
        if n_rooms:
            ax.axhline(n_rooms, **_DOMAIN_STYLE)
            text = f"{n_rooms} rooms (dotted); {text}"
        ax.text(0.99, max(14, n_rooms or 0) + 0.4, text, transform=ax.get_yaxis_transform(),
                ha="right", va="bottom", fontsize=8)
        # labelled at the left end, far from the diagonal, which meets this line at the right
        paper_line(ax, nt, f"paper: δ = 1 almost all {nt}", x=0.02, va="bottom")
        ax.set_xlim(1, nt)
        ax.set_ylim(0, nt * 1.08)
        ax.set_xlabel("tasks performed")
        spread = "± 1 std" if band_kind(output) == "std" else "with 95 % CI"
        ax.set_title(f"{label + ': ' if label else ''}mean {spread}, {ne} executions", fontsize=10)
    axes[0, 0].set_ylabel("policies in the library")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, -0.02))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return save(fig, name, output)


def fig8_core_policies(run, delta: float = 0.25, execution: int = 0, name: str | None = None,
                       output=None):
    """Fig. 8: the final library of one execution at ``delta``
    (:class:`~prlib.paper.experiments.sec63_plpr.PLPRRun`).

    Top: every task's goal (outlined) and the core-policies' goals (filled) on the map
    with its numbered rooms.  Bottom: how many rooms hold no, exactly one, or several
    core-policies, in that execution and as the mean ± std over all executions.
    """
    from matplotlib.patches import Rectangle

    d = run.index(delta)
    lib = run.library(d, execution)
    domain = lib.domain
    counts = run.rooms(d)  # executions x rooms
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.6, 8.6), layout="constrained",
                                 gridspec_kw={"height_ratios": [3.0, 1]})
    draw_map(ax, domain)
    goals = np.asarray(run.goals).reshape(-1, 2)
    for x, y in goals:
        ax.add_patch(Rectangle((x + 0.12, y + 0.12), 0.76, 0.76, fill=False, ec="crimson",
                               lw=1.4, zorder=3))
    for x, y in lib.goals:
        ax.add_patch(Rectangle((x + 0.12, y + 0.12), 0.76, 0.76, color="crimson", zorder=4))
    _room_ids(ax, domain, avoid=goals)
    ax.plot([], [], "s", mfc="none", mec="crimson", label="goal of a task")
    ax.plot([], [], "s", color="crimson", label="goal of a core-policy")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    ax.set_title(f"δ = {float(delta):g}, execution {execution}: {len(lib)} core-policies "
                 f"after {len(goals)} tasks (paper's example: 14)", fontsize=10)
    cats = {"none": counts == 0, "exactly one": counts == 1, "several": counts >= 2}
    k = np.arange(len(cats))
    shown = [int(v[execution].sum()) for v in cats.values()]
    per_exec = np.array([v.sum(axis=1) for v in cats.values()])  # categories x executions
    bx.bar(k - 0.2, shown, 0.4, label=f"execution {execution}", color="crimson")
    bx.bar(k + 0.2, per_exec.mean(axis=1), 0.4, yerr=per_exec.std(axis=1), capsize=3,
           label=f"mean ± std, {counts.shape[0]} executions", color="0.55")
    for i, v in enumerate(shown):
        bx.text(i - 0.2, v + 0.2, str(v), ha="center", va="bottom", fontsize=8)
    bx.axhline(domain.n_rooms / 2, **_DOMAIN_STYLE)
    bx.text(0.99, domain.n_rooms / 2, "half the rooms", transform=bx.get_yaxis_transform(),
            ha="right", va="bottom", fontsize=8, color="0.35")
    bx.set_xticks(k, list(cats))
    bx.set_xlabel("core-policies in the room")
    bx.set_ylabel(f"rooms (of {domain.n_rooms})")
    bx.set_ylim(0, domain.n_rooms)
    bx.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    return save(fig, name, output)


def by_task(scratch, name: str) -> np.ndarray:
    """A strategy's from-scratch gains (executions x tasks) with the tasks in task order,
    not in each execution's performance order (learning from scratch does not depend on it)."""
    g = scratch.of(name)
    order = np.asarray(scratch.order)
    return np.stack([g[e, np.argsort(order[e])] for e in range(g.shape[0])])


def fig9_plpr_gain(run, scratch, name: str | None = None, output=None):
    """Fig. 9: (a) the average gain of each task in performance order with PLPR, one
    curve per delta; (b) the 50 tasks learned from scratch, one curve per strategy
    (:class:`~prlib.paper.experiments.sec63_plpr.Scratch`), the tasks sorted by ε-greedy's mean
    gain on them (from scratch the performance order means nothing: each task is learned
    alone; sorted, the curves show how the tasks' difficulty spreads).  Mean over the
    executions with the 95 % confidence band of the mean whatever the output's band says,
    and the figure says why (+-1 std bands would hide five overlapping curves).  Dashed:
    the paper's values (0.2 and 0.16 in (a), 0.12 in (b))."""
    nd, ne, nt = run.gain.shape
    x = np.arange(1, nt + 1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(12.5, 4.8), sharey=True)
    for d, delta in enumerate(run.deltas):
        band(a, x, run.gain[d], f"δ = {delta:g}", color=_delta_color(delta, d), kind="ci")
    names = [str(s) for s in scratch.strategies]
    key = "egreedy" if "egreedy" in names else names[0]
    sort = np.argsort(-by_task(scratch, key).mean(axis=0))
    for s in names:
        band(b, x, by_task(scratch, s)[:, sort], FIG9_LABELS.get(s, s), color=STRATEGY_COLORS.get(s), kind="ci")
    # labelled in the empty band under the curves, not on them
    paper_line(a, 0.2, "")
    paper_line(a, 0.16, "")
    a.text(0.99, 0.15, "dashed, the paper's values:\nδ ≥ 0.25 \"more than 0.2\" (upper),\n"
           "δ = 0 \"around 0.16\" (lower)", transform=a.get_yaxis_transform(), ha="right",
           va="top", fontsize=8)
    paper_line(b, 0.12, "")
    b.text(0.99, 0.075, "dashed, the paper's value: every strategy \"around 0.12\"",
           transform=b.get_yaxis_transform(), ha="right", va="top", fontsize=8)
    for ax, t, n in ((a, "(a) PLPR", nd), (b, "(b) from scratch", len(names))):
        ax.set_xlim(1, nt)
        ax.set_title(f"{t}: mean over {ne} executions, 95 % CI band", fontsize=10)
        _legend_below(ax, ncol=n)
    if band_kind(output) != "ci":  # the other figures show ± 1 std: say why this one does not
        fig.suptitle("Bands: the 95 % CI of the mean, not ± 1 std as in the other figures "
                     "(five ± 1 std bands would hide each other)", fontsize=9, y=0.995)
    a.set_xlabel("task (in performance order)")
    b.set_xlabel(f"task, sorted by {FIG9_LABELS.get(key, key)}'s mean gain from scratch")
    a.set_ylim(0, max(0.35, float(np.nanmax(run.gain.mean(axis=1))) * 1.1))
    a.set_ylabel("average gain of the task (K episodes)")
    fig.tight_layout()
    return save(fig, name, output)
