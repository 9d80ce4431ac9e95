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


def band(ax, x, runs_by_x, label=None, color=None, std=True, kind: str | None = None):
    """Mean over runs (axis 0) with a band of +-1 std or a 95% CI: ``kind``
    "std" or "ci", by default the one chosen with :func:`set_band`."""
    runs_by_x = np.asarray(runs_by_x, dtype=float)
    if (kind or BAND["kind"]) == "ci" and runs_by_x.shape[0] > 1:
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

#: The three sources of a pi-reuse action (Fig. 3), in the paper's words.
FIG3_LABELS = {"past": "past policy, ψ_h", "new": "new policy (greedy), (1 − ψ_h)²",
               "random": "random, ψ_h (1 − ψ_h)"}


def fig3_pi_reuse_probabilities(formula: dict, measured: dict | None = None,
                                name: str | None = None):
    """Fig. 3: the probabilities of the three sources of a pi-reuse action
    over the steps of an episode, from Eq. 2 with epsilon = 1 - psi_h (lines)
    and, if given, as measured in the kernel (markers, ±2 binomial std bars;
    :func:`prlib.reuse.measure_pi_reuse_sources`)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    H = len(formula["past"])
    h = np.arange(1, H + 1)  # Table 1 counts steps from h = 1
    for key, label in FIG3_LABELS.items():
        line, = ax.plot(h, formula[key], lw=1.8, label=label)
        if measured is not None:
            m = np.asarray(measured[key])
            n = measured["runs"]
            sd = np.sqrt(np.clip(m * (1 - m), 0, None) / n)
            ax.errorbar(h[::2], m[::2], yerr=2 * sd[::2], fmt="o", ms=3, lw=0.8,
                        color=line.get_color(), alpha=0.8,
                        label=f"{key}, measured" if key == "past" else None)
    if measured is not None:
        ax.plot([], [], "o", color="0.4", ms=3, label=f"measured in the kernel ({measured['runs']} "
                                                       "episodes per step, every 2nd step)")
        handles, labels = ax.get_legend_handles_labels()
        keep = [i for i, lab in enumerate(labels) if not lab.endswith(", measured")]
        ax.legend([handles[i] for i in keep], [labels[i] for i in keep], fontsize=8, loc="center right")
    else:
        ax.legend(fontsize=8, loc="center right")
    ax.set_xlabel("step h of the episode")
    ax.set_ylabel("probability")
    ax.set_xlim(0, H + 1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("π-reuse (ψ = 1, υ = 0.95, ε = 1 − ψ_h): who chooses the action", fontsize=10)
    fig.tight_layout()
    return save(fig, name)


def fig4_prq_libraries(gains_by_label: dict, window: int = 50, title: str | None = None,
                       name: str | None = None):
    """Fig. 4: gain per episode of PRQ-Learning on Ω with each library (and of
    1-greedy from scratch, drawn grey): each run's gains smoothed by a
    trailing mean of ``window`` episodes, the mean over runs and a band of
    ±1 std (or CI, :func:`set_band`)."""
    from .results import smooth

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


# --- Sec. 6.3: Figs. 6-9 (notebook 04) -----------------------------------------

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

    from .library import library_of, library_rooms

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

# --- Sec. 5.2: Figs. 10-12 (notebook 05) ---------------------------------------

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
