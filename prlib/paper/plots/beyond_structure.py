"""Figs. B3-B5 (notebook 08, beyond the paper): PLPR's structure on four maps, Eq. 4
against bandit rules, PLPR's cost.  They take the results of
:mod:`prlib.paper.experiments.beyond_structure`."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..claims.beyond_structure import MAP_LABELS, RULE_LABELS, line_fit, power_fit
from ...results import smooth
from .style import band, draw_map, save

MAP_COLORS = {"office": "#0072B2", "fourrooms": "#009E73", "office2x2": "#D55E00", "open": "#999999"}
RULE_COLORS = {"eq4-sample": "#0072B2", "eq4-argmax": "#56B4E9", "ucb1": "#D55E00",
               "thompson": "#009E73", "eps-decay": "#CC79A7"}


def figB3_structure(structures: dict, name: str | None = None, output=None):
    """Fig. B3: (a) library size per room against delta; (b) the adjusted Rand index of the
    best-serving assignment against the rooms (mean ± 1 SE over executions) and the chance
    baseline (dotted, its 97.5 % quantile shaded); one colour per map."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.6))
    for m, s in structures.items():
        col, lab = MAP_COLORS.get(m), MAP_LABELS.get(m, m)
        n_rooms = s.room_counts.shape[-1]
        size = s.size / n_rooms
        a.errorbar(s.deltas, size.mean(axis=1), size.std(axis=1, ddof=1) / np.sqrt(size.shape[1]),
                   color=col, marker="o", capsize=3, label=f"{lab} ({n_rooms} rooms)")
        se = s.ari.std(axis=1, ddof=1) / np.sqrt(s.ari.shape[1])
        b.errorbar(s.deltas, s.ari.mean(axis=1), se, color=col, marker="o", capsize=3, label=lab)
        b.plot(s.deltas, s.chance_mean.mean(axis=1), color=col, ls=":", lw=1)
        b.fill_between(s.deltas, s.chance_mean.mean(axis=1), s.chance_hi.mean(axis=1), color=col,
                       alpha=0.12, lw=0)
    a.axhline(1.0, color="0.3", lw=0.8, ls="--")
    a.text(0.0, 1.03, "one core-policy per room", fontsize=8, color="0.3")
    a.set_xlabel("δ")
    a.set_ylabel("final library size / rooms")
    a.set_title("(a) library size per room", fontsize=10)
    a.legend(fontsize=8, frameon=False)
    b.axhline(0.0, color="0.3", lw=0.8)
    b.set_xlabel("δ")
    b.set_ylabel("adjusted Rand index (tasks by best core-policy vs rooms)")
    b.set_title("(b) structure score; dotted: chance, shaded to its 97.5 %", fontsize=10)
    b.legend(fontsize=8, frameon=False)
    fig.tight_layout()
    save(fig, name, output)
    return fig


def figB3b_core_policies(runs: dict, delta: float, execution: int = 0, name: str | None = None, output=None):
    """Fig. B3b: Fig. 8 on every map (``runs``: map -> PLPRRun): the tasks' goals (outlined)
    and the goals of one execution's core-policies at ``delta`` (filled), rooms coloured."""
    from matplotlib.patches import Rectangle

    fig, axes = plt.subplots(1, len(runs), figsize=(4.4 * len(runs), 4.4),
                             gridspec_kw={"width_ratios": [r.domain.width for r in runs.values()]})
    for ax, (m, run) in zip(np.atleast_1d(axes), runs.items()):
        d = run.index(delta)
        lib = run.library(d, execution)
        draw_map(ax, run.domain)
        for x, y in np.asarray(run.goals).reshape(-1, 2):
            ax.add_patch(Rectangle((x + 0.12, y + 0.12), 0.76, 0.76, fill=False, ec="crimson", lw=1.0, zorder=3))
        for x, y in lib.goals:
            ax.add_patch(Rectangle((x + 0.12, y + 0.12), 0.76, 0.76, color="crimson", zorder=4))
        counts = run.rooms(d)[execution]
        ax.set_title(f"{MAP_LABELS.get(m, m)}: {len(lib)} core-policies,\n"
                     f"{int((counts == 1).sum())} of {len(counts)} rooms with exactly one", fontsize=9)
    fig.tight_layout()
    save(fig, name, output)
    return fig


def figB4_bandits(fig4, seq, window: int, name: str | None = None, output=None):
    """Fig. B4: (a-c) the gain per episode on Fig. 4's libraries (mean over 100 runs,
    trailing mean of ``window`` episodes) per rule, the best fixed library policy dashed;
    (d) lock-outs of the new policy (out of the runs) per rule and library."""
    nl = len(fig4.libraries)
    fig, axes = plt.subplots(1, nl + 1, figsize=(4.3 * (nl + 1), 4.2))
    K = fig4.curve.shape[-1]
    x = np.arange(1, K + 1)
    for li, (ax, L) in enumerate(zip(axes, fig4.libraries)):
        for i, rule in enumerate(fig4.rules):
            ax.plot(x, smooth(fig4.curve[i, li], window), color=RULE_COLORS.get(str(rule)), lw=1.3,
                    label=RULE_LABELS.get(str(rule), str(rule)))
        ax.plot(x, smooth(fig4.fixed_curve[li, fig4.best_fixed[li] - 1], window), color="0.3", ls="--", lw=1,
                label="always the best library policy")
        ax.set_title(f"{L} on Ω", fontsize=10)
        ax.set_xlabel("episode")
        ax.set_ylim(bottom=0)
    axes[0].set_ylabel("gain per episode")
    axes[0].legend(fontsize=7, frameon=False)
    ax = axes[-1]
    n_rules = len(fig4.rules)
    w = 0.8 / n_rules
    for i, rule in enumerate(fig4.rules):
        ax.bar(np.arange(nl) + (i - (n_rules - 1) / 2) * w, (fig4.omega_end[i] < 0.5).sum(axis=1), w,
               color=RULE_COLORS.get(str(rule)), label=RULE_LABELS.get(str(rule), str(rule)))
    ax.set_xticks(np.arange(nl), [str(L) for L in fig4.libraries])
    ax.set_ylabel(f"runs locked out (of {fig4.omega_end.shape[-1]})")
    ax.set_title("(d) Π_Ω chosen in < 1/2 of the last K/10", fontsize=10)
    fig.tight_layout()
    save(fig, name, output)
    return fig


def figB5_cost(co, name: str | None = None, output=None):
    """Fig. B5: wall and CPU time against map cells (log-log, power-law fits), against tasks
    (line fits), and peak memory against cells."""
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(13, 4))
    xs = np.geomspace(co.cells.min(), co.cells.max() * 10, 50)
    for what, col in (("wall", "#0072B2"), ("cpu", "#D55E00")):
        y = getattr(co, f"cells_{what}")
        k, p = power_fit(co.cells, y)
        a.loglog(co.cells, y, "o", color=col, label=f"{what}: {k:.3g} · cells^{p:.2f}")
        a.loglog(xs, k * xs ** p, color=col, lw=0.8, ls="--")
        y = getattr(co, f"tasks_{what}")
        i, s = line_fit(co.tasks, y)
        b.plot(co.tasks, y, "o", color=col, label=f"{what}: {i:.2f} + {s:.3f} · tasks")
        b.plot(co.tasks, i + s * co.tasks, color=col, lw=0.8, ls="--")
    k, p = power_fit(co.cells, co.cells_mem)
    c.loglog(co.cells, co.cells_mem, "o", color="#009E73", label=f"{k:.3g} · cells^{p:.2f}")
    c.loglog(xs, k * xs ** p, color="#009E73", lw=0.8, ls="--")
    a.set(xlabel="map cells (states)", ylabel="seconds", title="(a) time against cells")
    b.set(xlabel="tasks (office)", ylabel="seconds", title="(b) time against tasks")
    c.set(xlabel="map cells (states)", ylabel="peak MB (tracemalloc)", title="(c) memory against cells")
    for ax in (a, b, c):
        ax.legend(fontsize=8, frameon=False)
        ax.title.set_fontsize(10)
    fig.tight_layout()
    save(fig, name, output)
    return fig
