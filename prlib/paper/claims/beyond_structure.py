"""Findings B7-B9 (ours, notebook 08): PLPR's structure on four maps, Eq. 4 against bandit rules, PLPR's cost.

These are ours, not the paper's: their verdict is "finding".  They read
:mod:`prlib.paper.experiments.beyond_structure`'s results; every setting there (the maps, the
tasks per map, the screen episodes, the rules' parameters) was committed before the
paper-scale run.  An interval is mean ± Z SE over the 10 executions
(:data:`prlib.paper.claims.rules.Z`); a difference is "above" or "below" beyond Z standard
errors, else "indistinguishable".

*The maps.* The office (notebook 04's run itself), the four rooms of Sutton, Precup &
Singh (1999), the office tiled 2 × 2 (4 × the cells, 60 rooms; ``prlib/maps/make_maps.py``)
and the open map, the office with every inner wall made corridor.  Each has its own
tasks by Fig. 6's rule at the office's density (50 per 15 rooms: 50, 13, 200, 50).

*Rooms on the open map.* Its rooms are the office's room cells kept as labels once the
walls are gone (its ``r`` cells are the office's; its tasks the office's 50).  The same
partition to recover, only the walls removed: a score as high there as on the office
would say the partition follows where the goals lie, not what the walls do.

*The score.* A task goes to the final library's member of largest reuse gain, estimated
with another θ than the paper's runs: Definition 4's reuse gain W_i^θ depends on θ = (K, H,
ψ, υ), and here θ is 20 one-episode π-reuse episodes from Q = 0 per pair, not PRQ-Learning's
K = 2000 (ties go to the first member); the adjusted Rand index (scikit-learn's ``adjusted_rand_score``) compares that
partition with the tasks' rooms.  Chance: the same library size, tasks assigned uniformly
at random, 200 draws per library (mean and 97.5 % quantile).

*The rules of choice.* Eq. 4 drawn and arg max (the ``eq4`` readings), UCB1 (c = 1),
Gaussian Thompson sampling on the episode gains (c = 0.5), decaying ε-greedy
(ε_k = min(1, 5 n / (k + 1)) over n policies at episode k = 0, 1, ...: the ε_n-greedy of
Auer, Cesa-Bianchi & Fischer 2002, ε = min(1, c K / (d² t)), with our c = 5 standing for
their c / d²).  Li & Zhang (AAAI 2018, "An Optimal Online Method of Selecting Source
Policies for Reinforcement Learning", OPS-TL) formulate the choice of a source policy as a
multi-armed bandit problem inside Q-learning with policy reuse, with guarantees of optimal
selection and of convergence, and say PRQ-Learning may converge to a suboptimal policy;
which bandit rule they use and its schedule we could not verify (the text we could read
is their abstract and introduction), so this rule is Auer et al.'s, not theirs.  Locked
out: Π_Ω chosen in fewer than half of the last K/10 episodes.

*Regret on Fig. 4's libraries.* The mean over the K episodes of always reusing the best
library policy's curve (the fixed policy of largest mean over the 100 runs) minus the
run's gains (negative when learning Π_Ω beats every library policy).

*Regret on PLPR's sequence.* Each rule's run makes its own library, so the comparator at
task t is the library that rule's run held when task t arrived: the arms the rule could
choose from there.  Every one of its policies is run on task t with the choice fixed to it
(rule ``fixed``, π-reuse in every episode), from the seed the rule's run learned task t
with; the best of them on that run (in hindsight) minus the rule's gain, per episode, is
the task's regret.  (A final library, Eq. 4's say, would hold policies learned after task
t, task t's own among them: a comparator no rule could have had.)  The best on that one
run is the largest of noisy gains, which favours the comparator: if anything the regret
is overstated.  Per execution, the mean
over the tasks met with a library (all but the first); the interval is mean ± Z SE over
the 10 executions; negative when learning Π_Ω beats every library policy.  Regrets of
two rules are against different libraries: rules are compared by their gains.
"""
from __future__ import annotations

import numpy as np

from . import claim
from .beyond import direction, paired
from ..experiments.sec62_prq import LIBRARIES
from .rules import Z, mean_se

#: The delta of "about one core-policy per room" (Fig. 8's).
ROOM_DELTA = 0.25
#: Map labels in the tables and figures.
MAP_LABELS = {"office": "office", "fourrooms": "four rooms", "office2x2": "office 2 × 2",
              "open": "open (no inner wall)"}
RULE_LABELS = {"eq4-sample": "Eq. 4, sample", "eq4-argmax": "Eq. 4, arg max", "ucb1": "UCB1",
               "thompson": "Thompson (Gaussian)", "eps-decay": "decaying ε-greedy"}


def _ms(x) -> str:
    m = mean_se(x)
    return f"{m['mean']:.3f} ± {m['se']:.3f}"


# ------------------------------------------------------------------ B7
def structure_numbers(s) -> dict:
    """Per delta of one map's :class:`Structure`: library size, ARI and chance (mean, SE,
    interval mean ± Z SE over executions), the paired difference ARI - chance mean and its
    direction, the share of tasks served from their own room, and (over executions) the
    share of rooms with exactly one and with no core-policy."""
    out = {}
    n_rooms = s.room_counts.shape[-1]
    for d, delta in enumerate(s.deltas):
        a = mean_se(s.ari[d])
        diff, se = paired(s.ari[d], s.chance_mean[d])
        rc = s.room_counts[d]
        out[f"δ = {float(delta):g}"] = {
            "size": mean_se(s.size[d]), "size_per_room": float(np.mean(s.size[d]) / n_rooms),
            "ari": a, "ari_interval": [a["mean"] - Z * a["se"], a["mean"] + Z * a["se"]],
            "chance": mean_se(s.chance_mean[d]), "chance_hi": float(np.mean(s.chance_hi[d])),
            "vs_chance": {"diff": diff, "se": se, "direction": direction(diff, se)},
            "served_in_room": mean_se(s.in_room[d].mean(axis=1)),
            "rooms_one": mean_se((rc == 1).mean(axis=1)), "rooms_none": mean_se((rc == 0).mean(axis=1))}
    return out


def structure_against_rooms(structures: dict) -> dict:
    """B7: ``structures`` map name -> :class:`Structure`.  At each delta, the ARI's interval
    and its paired difference from chance; at delta = 0.25, the library size per room and
    the share of rooms with exactly one core-policy."""
    m = {name: structure_numbers(s) for name, s in structures.items()}
    key = f"δ = {ROOM_DELTA:g}"
    parts = []
    for name, v in m.items():
        r = v[key]
        parts.append(f"{MAP_LABELS.get(name, name)}: ARI {r['ari']['mean']:.2f} "
                     f"[{r['ari_interval'][0]:.2f}, {r['ari_interval'][1]:.2f}] at δ = {ROOM_DELTA:g}, "
                     f"{r['vs_chance']['direction']} chance ({r['chance']['mean']:.2f}, 97.5 % "
                     f"{r['chance_hi']:.2f}); {r['size']['mean']:.1f} core-policies for "
                     f"{structures[name].room_counts.shape[-1]} rooms ({r['size_per_room']:.2f} per room), "
                     f"{100 * r['rooms_one']['mean']:.0f} % of rooms with exactly one; best ARI over δ "
                     f"{max(x['ari']['mean'] for x in v.values()):.2f}")
    return claim("B7", m, "finding", "; ".join(parts) + ".",
                 ours="; ".join(f"{MAP_LABELS.get(k, k)} ARI {v[key]['ari']['mean']:.2f}" for k, v in m.items()))


def structure_table(structures: dict):
    """Per map and delta: library size, ARI ± SE, chance (mean, 97.5 %), tasks served from
    their own room, rooms with exactly one core-policy."""
    import pandas as pd

    rows = []
    for name, s in structures.items():
        for k, r in structure_numbers(s).items():
            rows.append({"map": MAP_LABELS.get(name, name), "δ": k.split("= ")[1],
                         "library size": f"{r['size']['mean']:.1f}",
                         "per room": f"{r['size_per_room']:.2f}",
                         "ARI": f"{r['ari']['mean']:.3f} ± {r['ari']['se']:.3f}",
                         "chance (97.5 %)": f"{r['chance']['mean']:.3f} ({r['chance_hi']:.3f})",
                         "vs chance": r["vs_chance"]["direction"],
                         "served from own room": f"{100 * r['served_in_room']['mean']:.0f} %",
                         "rooms with one": f"{100 * r['rooms_one']['mean']:.0f} %"})
    return pd.DataFrame(rows).set_index(["map", "δ"])


# ------------------------------------------------------------------ B8
def bandit_numbers(fig4, seq) -> dict:
    """Fig. 4's libraries (per library and rule: whole-run gain, regret, lock-outs of 100
    runs, and the paired difference of the whole-run gain from Eq. 4's sampling reading),
    and PLPR's sequence (per rule: the mean task gain, final library size, lock-outs among
    the tasks met with a library; over those tasks, the rule's gain, the best held library
    policy's in hindsight, the regret with its interval and its direction from 0, and the
    share of tasks where the rule beat every library policy)."""
    out = {"fig4": {}, "plpr": {}}
    ref = fig4.rule("eq4-sample")
    for li, L in enumerate(fig4.libraries):
        lib = {"best_fixed": int(LIBRARIES[str(L)][int(fig4.best_fixed[li]) - 1])}
        for i, rule in enumerate(fig4.rules):
            diff, se = paired(fig4.whole[i, li], fig4.whole[ref, li])
            lib[str(rule)] = {"gain": mean_se(fig4.whole[i, li]), "end": mean_se(fig4.end[i, li]),
                              "regret": mean_se(fig4.regret[i, li]),
                              "lockouts": int((fig4.omega_end[i, li] < 0.5).sum()),
                              "runs": int(fig4.omega_end.shape[-1]),
                              "vs_eq4_sample": {"diff": diff, "se": se, "direction": direction(diff, se)}}
        out["fig4"][str(L)] = lib
    out["plpr"] = bandit_numbers_plpr(seq)
    return out


def bandit_numbers_plpr(seq) -> dict:
    """PLPR's sequence's part of :func:`bandit_numbers` (per rule)."""
    out = {}
    r0 = seq.rule("eq4-sample")
    met = np.ones(seq.omega_end.shape[1:], bool)
    met[:, 0] = False  # the first task of an execution meets an empty library
    for i, rule in enumerate(seq.rules):
        per_exec = seq.gain[i].mean(axis=1)
        diff, se = paired(per_exec, seq.gain[r0].mean(axis=1))
        reg = mean_se(seq.regret[i][:, 1:].mean(axis=1))
        out[str(rule)] = {"gain": mean_se(per_exec), "size": mean_se(seq.size[i]),
                          "lockouts": int((seq.omega_end[i][met] < 0.5).sum()),
                          "prq_runs": int(met.sum()),
                          "vs_eq4_sample": {"diff": diff, "se": se, "direction": direction(diff, se)},
                          "gain_met": mean_se(seq.gain[i][:, 1:].mean(axis=1)),
                          "best_fixed": mean_se(seq.best_fixed[i][:, 1:].mean(axis=1)),
                          "regret": reg,
                          "regret_interval": [reg["mean"] - Z * reg["se"], reg["mean"] + Z * reg["se"]],
                          "regret_vs_0": direction(reg["mean"], reg["se"]),
                          "beats_library": float((seq.regret[i][met] < 0).mean())}
    return out


def bandit_rules(fig4, seq) -> dict:
    """B8: on each of Fig. 4's libraries, each rule's whole-run gain and regret (paired
    against Eq. 4 sampling over the same 100 seeds) and lock-out count; on PLPR's sequence,
    each rule's mean task gain (paired over executions) and its regret against the best
    policy of the library its run held at each task (mean ± Z SE over executions, above,
    below or indistinguishable from 0)."""
    m = bandit_numbers(fig4, seq)
    parts = []
    for L, lib in m["fig4"].items():
        parts.append(f"{L}: " + ", ".join(
            f"{RULE_LABELS.get(k, k)} {v['gain']['mean']:.3f} (regret {v['regret']['mean']:+.3f}, "
            f"{v['lockouts']}/{v['runs']} locked out)" for k, v in lib.items() if k != "best_fixed"))
    parts.append("PLPR's sequence at δ = 0.25: " + ", ".join(
        f"{RULE_LABELS.get(k, k)} {v['gain']['mean']:.3f} ("
        + ("" if k == "eq4-sample" else f"{v['vs_eq4_sample']['direction']} Eq. 4 sampling "
                                  f"({v['vs_eq4_sample']['diff']:+.3f}), ")
        + f"{v['lockouts']}/{v['prq_runs']} locked out, {v['size']['mean']:.1f} policies)"
        for k, v in m["plpr"].items()))
    parts.append("its regret per episode against the best held library policy in hindsight: " + ", ".join(
        f"{RULE_LABELS.get(k, k)} {v['regret']['mean']:+.3f} [{v['regret_interval'][0]:+.3f}, "
        f"{v['regret_interval'][1]:+.3f}] ({v['regret_vs_0']} 0; gain {v['gain_met']['mean']:.3f} against "
        f"{v['best_fixed']['mean']:.3f}, every library policy beaten on {100 * v['beats_library']:.0f} % of tasks)"
        for k, v in m["plpr"].items()))
    return claim("B8", m, "finding", "; ".join(parts) + ".",
                 ours="L3 lock-outs of 100: " + ", ".join(f"{RULE_LABELS.get(k, k)} {v['lockouts']}"
                                                  for k, v in m["fig4"]["L3"].items() if k != "best_fixed")
                 + "; PLPR's sequence against Eq. 4 sampling: "
                 + ", ".join(f"{RULE_LABELS.get(k, k)} {v['vs_eq4_sample']['diff']:+.3f}"
                             for k, v in m["plpr"].items() if k != "eq4-sample")
                 + "; PLPR's sequence, regret: "
                 + ", ".join(f"{RULE_LABELS.get(k, k)} {v['regret']['mean']:+.3f}" for k, v in m["plpr"].items()))


def bandit_table(fig4, seq):
    """Per setting and rule: gain over all K episodes, over the last K / 10, regret per episode
    against the best fixed library policy, and lock-outs."""
    import pandas as pd

    m = bandit_numbers(fig4, seq)
    rows = []
    for L, lib in m["fig4"].items():
        for k, v in lib.items():
            if k == "best_fixed":
                continue
            rows.append({"setting": f"{L} (best library policy: Π{lib['best_fixed']})",
                         "rule": RULE_LABELS.get(k, k),
                         "gain, all K": f"{v['gain']['mean']:.3f} ± {v['gain']['se']:.3f}",
                         "gain, last K/10": f"{v['end']['mean']:.3f} ± {v['end']['se']:.3f}",
                         "regret per episode": f"{v['regret']['mean']:+.3f} ± {v['regret']['se']:.3f}",
                         "locked out": f"{v['lockouts']}/{v['runs']}"})
    for k, v in m["plpr"].items():
        rows.append({"setting": "PLPR's sequence, δ = 0.25", "rule": RULE_LABELS.get(k, k),
                     "gain, all K": f"{v['gain']['mean']:.3f} ± {v['gain']['se']:.3f}",
                     "gain, last K/10": "",
                     "regret per episode": f"{v['regret']['mean']:+.3f} ± {v['regret']['se']:.3f}",
                     "locked out": f"{v['lockouts']}/{v['prq_runs']}"})
    return pd.DataFrame(rows).set_index(["setting", "rule"])


def regret_table(seq):
    """PLPR's sequence, per rule, over the tasks met with a library (mean ± SE over the
    executions): the rule's gain per episode, the best held library policy's in hindsight,
    the regret and its interval (mean ± Z SE), and the share of tasks where the rule beat
    every library policy."""
    import pandas as pd

    rows = []
    for k, v in bandit_numbers_plpr(seq).items():
        lo, hi = v["regret_interval"]
        rows.append({"rule": RULE_LABELS.get(k, k),
                     "gain per episode": f"{v['gain_met']['mean']:.3f} ± {v['gain_met']['se']:.3f}",
                     "best held library policy": f"{v['best_fixed']['mean']:.3f} ± {v['best_fixed']['se']:.3f}",
                     "regret per episode": f"{v['regret']['mean']:+.3f}",
                     f"interval (± {Z:g} SE)": f"[{lo:+.3f}, {hi:+.3f}]",
                     "vs 0": v["regret_vs_0"],
                     "beats every library policy": f"{100 * v['beats_library']:.0f} % of tasks"})
    return pd.DataFrame(rows).set_index("rule")


# ------------------------------------------------------------------ B9
def power_fit(x, y) -> tuple[float, float]:
    """y = a x^b by least squares on the logs: (a, b)."""
    b, loga = np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)
    return float(np.exp(loga)), float(b)


def line_fit(x, y) -> tuple[float, float]:
    """y = a + b x by least squares: (a, b)."""
    b, a = np.polyfit(np.asarray(x, float), np.asarray(y, float), 1)
    return float(a), float(b)


def cost_numbers(co) -> dict:
    """The fits: time (wall, CPU) and memory against cells as a power law, against tasks as a
    line; and the extrapolation to 10 x the office's and 10 x the 2 x 2 office's cells."""
    out = {"cells": co.cells.tolist(), "tasks": co.tasks.tolist(), "load": co.load.tolist()}
    for what in ("wall", "cpu", "mem"):
        a, b = power_fit(co.cells, getattr(co, f"cells_{what}"))
        out[f"cells_{what}"] = {"a": a, "b": b, "values": getattr(co, f"cells_{what}").tolist(),
                                "x10": {str(int(n) * 10): a * (10 * n) ** b for n in co.cells[-2:]}}
        a0, b1 = line_fit(co.tasks, getattr(co, f"tasks_{what}"))
        out[f"tasks_{what}"] = {"a": a0, "b": b1, "values": getattr(co, f"tasks_{what}").tolist()}
    return out


def cost(co) -> dict:
    """B9: the power-law exponent of time and memory in the cells, the per-task slope, and
    the extrapolated cost of a map of 10 x the cells."""
    m = cost_numbers(co)
    w, mem, t = m["cells_wall"], m["cells_mem"], m["tasks_wall"]
    big = str(int(co.cells[-1]) * 10)
    text = (f"Time grows as cells^{w['b']:.2f} (CPU cells^{m['cells_cpu']['b']:.2f}), memory as "
            f"cells^{mem['b']:.2f}; in the tasks the time is linear, {t['b']:.3f} s per task "
            f"(intercept {t['a']:.2f} s) for {co.cells.size} maps of {', '.join(map(str, co.cells))} cells; "
            f"a map of {big} cells (10 × the 2 × 2 office) would take about {w['x10'][big]:.1f} s and "
            f"{mem['x10'][big]:.1f} MB for the same run (load average {co.load[0]:.1f} → {co.load[1]:.1f} "
            f"on the shared machine).")
    return claim("B9", m, "finding", text, ours=f"time ∝ cells^{w['b']:.2f}, memory ∝ cells^{mem['b']:.2f}")


def cost_table(co):
    import pandas as pd

    rows = [{"run": f"{m} ({n} cells)", "wall s": f"{w:.2f}", "CPU s": f"{c:.2f}", "peak MB": f"{p:.1f}"}
            for m, n, w, c, p in zip(co.maps, co.cells, co.cells_wall, co.cells_cpu, co.cells_mem)]
    rows += [{"run": f"office, {n} tasks", "wall s": f"{w:.2f}", "CPU s": f"{c:.2f}", "peak MB": f"{p:.1f}"}
             for n, w, c, p in zip(co.tasks, co.tasks_wall, co.tasks_cpu, co.tasks_mem)]
    return pd.DataFrame(rows).set_index("run")


# ------------------------------------------------------------------
def check(structures: dict, fig4, seq, co) -> list[dict]:
    """B7-B9."""
    if any(s.ari.shape[1] < 2 for s in structures.values()):
        raise ValueError("structures: the findings need at least 2 executions per map")
    return [structure_against_rooms(structures), bandit_rules(fig4, seq), cost(co)]


def numbers(structures: dict, fig4, seq) -> dict:
    """Key numbers (mean, SE, n): ``ari_<map>_d<delta>``, ``size_<map>_d<delta>``,
    ``<rule>_gain_<library>``, ``<rule>_gain_plpr`` and ``<rule>_regret_plpr``."""
    out = {}
    for name, s in structures.items():
        for d, delta in enumerate(s.deltas):
            out[f"ari_{name}_d{float(delta):g}"] = mean_se(s.ari[d])
            out[f"size_{name}_d{float(delta):g}"] = mean_se(s.size[d])
    for i, rule in enumerate(fig4.rules):
        for li, L in enumerate(fig4.libraries):
            out[f"{str(rule).replace('-', '_')}_gain_{L}"] = mean_se(fig4.whole[i, li])
    for i, rule in enumerate(seq.rules):
        out[f"{str(rule).replace('-', '_')}_gain_plpr"] = mean_se(seq.gain[i].mean(axis=1))
        out[f"{str(rule).replace('-', '_')}_regret_plpr"] = mean_se(seq.regret[i][:, 1:].mean(axis=1))
    return out
