"""Notebook 06 (``make readings``): the full factorial over the readings, and finding R1.

Which readings do the paper's own numbers point to?
The paper states a few of its results as point values ("almost 0.1", "about 14",
"around 0.16", "around 0.12", …).  Under every reading set of the full factorial
(:mod:`prlib.paper.experiments.factorial`) the same quantities are measured; the reading set
whose numbers lie closest to the paper's is the one the original implementation most
likely used, as far as these numbers can tell.  The tables here read
``figures/readings/factorial.json`` (:func:`prlib.paper.experiments.factorial.load`).
"""
from __future__ import annotations

import numpy as np

from . import claim, frame

#: The key numbers of the factorial with the paper's value: (value or None, the paper's words).
#: A value is given only where the paper states a point value ("almost", "about",
#: "around"); bounds ("more than 0.25") and orderings ("the highest") are words only.
PAPER = {
    "fig2_end_random": (None, "almost 0"),
    "fig2_end_greedy": (0.1, "almost 0.1"),
    "fig2_end_egreedy": (None, "the highest"),
    "fig2_end_boltzmann": (None, "no better than 1-greedy"),
    "fig4_500_L1": (None, "like 1-greedy"),
    "fig4_500_L2": (None, "> 0.1"),
    "fig4_500_L3": (None, "> 0.1"),
    "fig4_end_L1": (None, "like 1-greedy"),
    "fig4_end_L2": (None, "> 0.25"),
    "fig4_end_L3": (None, "> 0.25"),
    "fig5_end_W5": (0.15, "up to 0.15"),
    "fig7_size_d0": (1.0, "1"),
    "fig7_size_d025": (14.0, "around 14"),
    "fig7_size_d05": (None, "grows with δ"),
    "fig7_size_d075": (None, "grows with δ"),
    "fig7_size_d1": (None, "almost all the learned policies"),
    "fig8_rooms_one_core_d025": (None, "most of the 15 rooms"),
    "fig9_end_d0": (0.16, "around 0.16"),
    "fig9_end_plpr": (None, "> 0.2"),
    "fig9_scratch_random": (None, "no number for random (Fig. 2: almost 0)"),
    "fig9_scratch_greedy": (0.12, "around 0.12, all strategies"),
    "fig9_scratch_egreedy": (0.12, "around 0.12, all strategies"),
    "fig9_scratch_boltzmann": (0.12, "around 0.12, all strategies"),
}
#: The point values of the readings matrix (R1's second ranking, beside :data:`EVERY_POINT`'s): the paper's
#: "about" values, without the size at delta = 0 (1 by construction of Eq. 6).  Neither
#: δ = 1's library size ("almost all the learned policies are stored": no number) nor a
#: value for random in Fig. 9(b) (Fig. 2's random stays "almost 0") is the paper's.
POINTS = ("fig2_end_greedy", "fig5_end_W5", "fig7_size_d025", "fig9_end_d0",
          "fig9_scratch_greedy", "fig9_scratch_egreedy", "fig9_scratch_boltzmann")


# ------------------------------------------------------------------ R1 over the full factorial
#: Every point value the paper states that a number of ours measures: those of
#: :data:`POINTS`, δ = 0's "only 1 policy", P(Π_Ω)'s "achieves the value of 1" and "after
#: 400 iterations" (Fig. 5b), and "an increment of almost a 100 %" (PLPR's level over
#: learning from scratch, :func:`derived`).
EVERY_POINT = {**{k: (PAPER[k][0], PAPER[k][1]) for k in POINTS},
               "fig7_size_d0": (1.0, "only 1 policy"),
               "fig5_end_P_omega": (1.0, "achieves the value of 1"),
               "fig5_omega_from": (400.0, "after 400 iterations, bigger than the rest"),
               "fig9_increment": (2.0, "an increment of almost a 100 %")}
#: Point values the paper states that R1 cannot use, and why.
NOT_POINTS = {
    "fig2_end_random": "“almost 0”: |log(ours / 0)| is infinite for every positive gain",
    "fig7_size_d1": "“almost all the learned policies are stored”: no number",
    "fig9_scratch_random": "Fig. 9(b)'s “around 0.12 for all the strategies” names no strategy; "
                           "Fig. 2's random stays “almost 0”",
    "W_Ω starts to increase around iteration 100": "the paper gives no rule for the onset of a "
                                                  "curve, and no number of ours measures one"}
#: A mean at or below 0 enters |log(ours / paper)| as this (a set that far is far).
FLOOR = 1e-6
#: The closest sets whose distance is kept number by number (with the default's).
SHOWN = 20
#: The from-scratch strategies whose mean level PLPR's increment is measured against.
SCRATCH = ("fig9_scratch_random", "fig9_scratch_greedy", "fig9_scratch_egreedy", "fig9_scratch_boltzmann")


def derived(means: dict) -> dict:
    """Point values computed from others: ``fig9_increment``, PLPR's end level over the
    mean of the from-scratch strategies' levels (C13's "increment of almost a 100 %" is
    2.0).  ``means`` maps a key number to its mean (or an array of bootstrap means)."""
    if "fig9_end_plpr" not in means or not all(k in means for k in SCRATCH):
        return {}
    scratch = sum(np.asarray(means[k], dtype=float) for k in SCRATCH) / len(SCRATCH)
    return {"fig9_increment": np.asarray(means["fig9_end_plpr"], dtype=float) / scratch}


def _log_distance(m, paper):
    return np.abs(np.log(np.maximum(np.asarray(m, dtype=float), FLOOR) / paper))


def closest_sets(entries: list, points: dict = EVERY_POINT, boot: int = 1000, seed: int | None = None,
                 level: float = 0.95) -> dict:
    """R1 over every reading set of ``entries`` (:mod:`prlib.paper.analysis`'s entries, their
    numbers with per-run ``runs``): each set's mean |log(ours / paper)| over ``points``,
    with a bootstrap interval over runs (the runs drawn jointly for every set and number:
    run r of every set comes from the same streams), how often each set ranks first among
    the bootstrap draws (the ranking's own uncertainty), and beside it the number of the
    paper's claims C1-C13 that hold there.  Returns ``{"points", "sets": {name: {...}},
    "best", "ranking", "boot"}``; ``best`` is the set closest at the point estimates."""
    from ..analysis import claim_records, holds
    from .rules import BOOT_SEED

    if not entries:
        raise ValueError("entries: R1 needs at least one reading set")
    base = [k for k in points if k != "fig9_increment"]
    need = base + (list(SCRATCH) + ["fig9_end_plpr"] if "fig9_increment" in points else [])
    need = list(dict.fromkeys(need))
    for e in entries:
        miss = [k for k in need if k not in e["numbers"] or "runs" not in e["numbers"][k]]
        if miss:
            raise ValueError(f"entries: {e['name']} has no per-run values of {', '.join(miss)}")
    R = {len(e["numbers"][k]["runs"]) for e in entries for k in need}
    if len(R) != 1:
        raise ValueError(f"entries: the point values need the same number of runs everywhere, got {sorted(R)}")
    R = R.pop()
    Y = np.array([[e["numbers"][k]["runs"] for k in need] for e in entries], dtype=float)  # set x number x run
    paper = {k: float(v[0]) for k, v in points.items()}

    def distances(means):  # means: {number: array (..., sets)} -> per-point distances
        m = {**means, **derived(means)}
        return {k: _log_distance(m[k], paper[k]) for k in points}

    point = distances({k: Y[:, j].mean(axis=-1) for j, k in enumerate(need)})
    D = np.mean([point[k] for k in points], axis=0)
    rng = np.random.default_rng(BOOT_SEED if seed is None else seed)
    idx = rng.integers(0, R, size=(boot, R))
    bm = {k: Y[:, j][:, idx].mean(axis=-1).T for j, k in enumerate(need)}  # boot x sets
    bd = np.mean([v for v in distances(bm).values()], axis=0)  # boot x sets
    first = np.bincount(np.argmin(bd, axis=1), minlength=len(entries)) / boot
    lo_q, hi_q = (1 - level) / 2, (1 + level) / 2
    lo, hi = np.quantile(bd, lo_q, axis=0), np.quantile(bd, hi_q, axis=0)
    count = [sum(holds(r) is True for c, r in claim_records(e).items() if c in CLAIMS_C1_C13) for e in entries]
    sets = {e["name"]: {"distance": float(D[i]), "low": float(lo[i]), "high": float(hi[i]),
                        "first": float(first[i]), "claims": int(count[i])}
            for i, e in enumerate(entries)}
    ranking = sorted(sets, key=lambda n: (sets[n]["distance"], n))
    row = {e["name"]: i for i, e in enumerate(entries)}
    for n in ranking[:SHOWN] + ["default"] * ("default" in sets):  # each number's share, where shown
        sets[n]["per_number"] = {k: float(point[k][row[n]]) for k in points}
    return {"points": {k: {"paper": v[0], "words": v[1]} for k, v in points.items()},
            "not_points": NOT_POINTS, "floor": FLOOR, "boot": int(boot), "level": level,
            "sets": sets, "best": ranking[0], "ranking": ranking}


#: The paper's claims the factorial judges under every set (C14, C15: on the audit subset).
CLAIMS_C1_C13 = tuple(f"C{i}" for i in range(1, 14))


# ------------------------------------------------------------------ notebook 06's views
def _claims(entry: dict) -> dict:
    return {c["id"]: c for c in entry["claims"]}


def _entry(doc: dict, name: str) -> dict:
    for e in doc["sets"] + doc["alone_sets"]:
        if e["name"] == name:
            return e
    raise ValueError(f"name: no reading set {name!r} in the factorial")


def factors_table(doc: dict):
    """The readings crossed (and those run alone), their values, the default first."""
    from ..config import Readings

    rows = [{"reading": k, "default": v[0], "alternatives": ", ".join(map(str, v[1:])), "run": "crossed"}
            for k, v in doc["factors"].items()]
    rows += [{"reading": k, "default": v[0], "alternatives": ", ".join(map(str, v[1:])), "run": "alone"}
             for k, v in doc["alone"].items()]
    assert all(r["default"] == getattr(Readings(), r["reading"]) for r in rows)
    return frame(rows, "reading")


def conditions_table(doc: dict):
    """Per claim: under how many of the crossed sets it holds, fails or cannot be decided,
    and the shortest exact condition over the readings under which it holds."""
    from . import CLAIMS

    rows = []
    for cid, c in doc["answers"]["conditions"].items():
        rows.append({"claim": cid, "the paper": CLAIMS[cid][3], "holds": c["holds"],
                     "inconclusive": c["inconclusive"], "fails": c["fails"], "holds iff": c["condition"]})
    return frame(rows, "claim")


def chosen_table(doc: dict, names=None):
    """The verdict of every claim under the default and the chosen sets (best fit, most claims)."""
    names = names or {"default": "default", **doc["chosen"]}
    sets = {f"{label}: {n}": _claims(_entry(doc, n)) for label, n in names.items()}
    ids = list(next(iter(sets.values())))
    return frame([{"claim": c, **{k: (e[c]["verdict"] if c in e else "") for k, e in sets.items()}} for c in ids],
                 "claim")


def effects_table(doc: dict, kind: str = "main", keys=None, digits: int = 3):
    """Main effects (``kind="main"``) of every reading on every key number: the change
    in the mean from the default value, averaged over every other reading, with its 95 %
    paired-bootstrap interval over runs; ``*`` where the interval excludes 0."""
    eff = doc["answers"]["effects"]
    keys = keys or list(eff)
    rows = [{"key number": k, **{f: f"{v['effect']:+.{digits}f} [{v['low']:+.{digits}f}, {v['high']:+.{digits}f}]"
                                 + ("*" if v["low"] > 0 or v["high"] < 0 else "") for f, v in eff[k][kind].items()}}
            for k in keys]
    return frame(rows, "key number")


def interactions_table(doc: dict, top: int = 15):
    """The ``top`` two-way interactions of largest size whose interval excludes 0, over
    every key number: (y[v, w] − y[v, 0]) − (y[0, w] − y[0, 0]), averaged over the rest."""
    rows = []
    for k, e in doc["answers"]["effects"].items():
        for f, v in e["interaction"].items():
            if v["low"] > 0 or v["high"] < 0:
                rows.append({"key number": k, "interaction": f, "effect": v["effect"],
                             "95 % interval": f"[{v['low']:+.3f}, {v['high']:+.3f}]"})
    rows.sort(key=lambda r: (-abs(r["effect"]), r["key number"], r["interaction"]))
    for r in rows:
        r["effect"] = f"{r['effect']:+.3f}"
    return frame(rows[:top], "key number") if rows else frame([{"key number": "none", "interaction": "",
                                                               "effect": "", "95 % interval": ""}], "key number")


def points_table(doc: dict, names=None):
    """Every point value R1 measures: the paper's, and ours under the default and the
    chosen sets (means over runs; ``fig9_increment`` derived)."""
    r = doc["answers"]["r1"]
    names = names or {"default": "default", **doc["chosen"]}
    rows = []
    for k, p in r["points"].items():
        row = {"number": k, "the paper's words": p["words"], "paper": p["paper"]}
        for label, n in names.items():
            e = _entry(doc, n)["numbers"]
            m = {kk: v["mean"] for kk, v in e.items()}
            m.update({kk: float(v) for kk, v in derived(m).items()})
            row[label] = round(m[k], 3) if k in m else None
        rows.append(row)
    return frame(rows, "number")


def closest_table(doc: dict, top: int = 10, which: str = "r1"):
    """The ``top`` reading sets closest to the paper's point values, and the default:
    mean |log(ours / paper)| with its 95 % bootstrap interval over runs, how often the set
    ranks first among the bootstrap draws, and how many of C1-C13 hold there."""
    r = doc["answers"][which]
    names = r["ranking"][:top] + ([] if "default" in r["ranking"][:top] else ["default"])
    rows = [{"rank": r["ranking"].index(n) + 1, "reading set": n,
             "distance": f"{r['sets'][n]['distance']:.3f} [{r['sets'][n]['low']:.3f}, {r['sets'][n]['high']:.3f}]",
             "ranks first": f"{100 * r['sets'][n]['first']:.1f} %", "claims held (of 13)": r["sets"][n]["claims"]}
            for n in names]
    return frame(rows, "rank")


def alone_table(doc: dict):
    """``starts`` and ``policy_ties`` switched alone from a base set: the claims that hold
    there, against the base set's."""
    rows = []
    for e in doc["alone_sets"]:
        base_changes = {k: v for k, v in e["changes"].items() if k not in doc["alone"]}
        base = next(b for b in doc["sets"] if b["changes"] == base_changes)
        hb, he = _claims(base), _claims(e)
        held = lambda c: c["holds"] is True  # noqa: E731
        gained = [c for c in hb if c in he and held(he[c]) and not held(hb[c])]
        lost = [c for c in hb if c in he and held(hb[c]) and not held(he[c])]
        rows.append({"set": e["name"], "base": base["name"],
                     "claims held": f"{sum(held(c) for k, c in he.items() if k in CLAIMS_C1_C13)} "
                                    f"(base {sum(held(c) for k, c in hb.items() if k in CLAIMS_C1_C13)})",
                     "now hold": ", ".join(gained) or "—", "no longer hold": ", ".join(lost) or "—"})
    return frame(rows, "set")


def audit_table(doc: dict):
    """C14 and C15 (the theory audits) on the audit subset: their verdicts (a set's
    ``curve`` and ``scratch_schedule`` variants, which the audits do not read, once)."""
    rows = []
    chosen = set(doc["chosen"].values())
    for e in doc["sets"] + doc["alone_sets"]:
        # the audits read neither curve nor scratch_schedule: their variants repeat the set's
        if not e["audited"] or (e["name"] not in chosen and set(e["changes"]) & {"curve", "scratch_schedule"}):
            continue
        c = _claims(e)
        rows.append({"set": e["name"], "C14": c["C14"]["verdict"], "C15": c["C15"]["verdict"]})
    return frame(rows, "set")


def repetitions100_table(doc100: dict):
    """The chosen sets at 100 repetitions beside the default's: every claim's verdict."""
    names = {e["name"]: e for e in doc100["sets"]}
    labels = {"default": "default", **doc100["chosen"]}
    sets = {f"{label}: {n}": {c["id"]: c["verdict"] for c in names[n]["claims"]} for label, n in labels.items()
            if n in names}
    ids = list(next(iter(sets.values())))
    return frame([{"claim": c, **{k: e.get(c, "") for k, e in sets.items()}} for c in ids], "claim")


def closest_set(doc: dict) -> dict:
    """R1 (a finding), over every reading set of the full factorial (figures/readings/
    factorial.json): for each set, the mean of |log(ours / paper)| over every point value
    the paper states that a number of ours measures (:data:`EVERY_POINT`, fixed before the
    factorial ran: 1-greedy's "almost 0.1", W₅'s "up to 0.15", "around 14" policies,
    δ = 0's "only 1" policy and "around 0.16", "around 0.12" for 1-greedy, ε-greedy and
    Boltzmann from scratch, P(Π_Ω)'s "value of 1" and "after 400 iterations", and
    "an increment of almost a 100 %"; a mean at or below 0 enters as :data:`FLOOR`), each
    number the mean over runs; its 95 % interval is a bootstrap over runs (1000 draws of
    the runs, the same draws for every set and number), and the share of draws in which
    each set is the closest is the ranking's own uncertainty.  The set closest at the point
    estimates is named, beside the default's distance and rank and the number of C1-C13
    that hold under each; the readings matrix's numbers (:data:`POINTS`) give a second
    ranking, for comparison.  Its limits: the paper's values are words ("about") read off
    figures whose spread is not given; eleven numbers of one domain; and a closer match
    is evidence about the original implementation, not about which reading is right."""
    r, r8 = doc["answers"]["r1"], doc["answers"]["r1_matrix"]
    best, d = r["best"], r["sets"]
    return claim("R1", {"closest": best, "distance": d[best], "default": d["default"],
                        "default_rank": r["ranking"].index("default") + 1, "sets": len(d),
                        "closest_matrix": r8["best"], "points": list(r["points"]),
                        "second_stage": doc["chosen"]["best-fit"]}, "finding",
                 f"mean |log(ours / paper)| over {len(r['points'])} point values, over {len(d)} reading sets: "
                 f"closest {best} {d[best]['distance']:.3f} [{d[best]['low']:.3f}, {d[best]['high']:.3f}], "
                 f"first in {100 * d[best]['first']:.0f} % of bootstrap draws, {d[best]['claims']} of C1-C13 hold; "
                 f"the default {d['default']['distance']:.3f} (rank {r['ranking'].index('default') + 1}, "
                 f"{d['default']['claims']} hold); over the matrix's {len(r8['points'])} numbers the closest is "
                 f"{r8['best']}"
                 # the factorial's second stage (each reading alone, the audits, 100 repetitions)
                 # runs around the set named in ``chosen``; say so where R1 names another
                 + ("." if doc["chosen"]["best-fit"] == best else
                    f"; the second stage ran around {doc['chosen']['best-fit']}."), ours=best)


def summary_table(doc: dict):
    """The claims that hold under every crossed set and under none, and the sets under
    which the most hold (how many, how many sets tie, and the one the tie-break names)."""
    an, mc = doc["answers"]["always_never"], doc["answers"]["most_claims"]
    rows = [{"question": "holds under every reading set", "answer": ", ".join(an["all"]) or "none"},
            {"question": "holds under no reading set", "answer": ", ".join(an["none"]) or "none"},
            {"question": "the most of C1-C13 holding under one set", "answer": str(mc["count"])},
            {"question": "sets with that many", "answer": str(len(mc["tied"]))},
            {"question": "the most-claims set (fewest readings changed, then the factorial's order)",
             "answer": mc["name"]},
            {"question": "the best-fit set (R1)", "answer": doc["chosen"]["best-fit"]}]
    return frame(rows, "question")


def heldout_table(path=None):
    """The held-out check (``make heldout``, docs/heldout.md): per reading set, how many
    key numbers agree with the independent implementation by its rule, and the largest
    difference of the means, against its tolerance."""
    import json

    from ..paths import FIGURES

    doc = json.loads((path or FIGURES / "readings" / "heldout.json").read_text())
    rows = []
    for s in doc["sets"]:
        v = s["verdicts"]
        worst = max(v, key=lambda k: abs(v[k]["diff"]) / v[k]["tolerance"])
        rows.append({"reading set": s["name"], "key numbers": len(v), "agree": sum(x["agrees"] for x in v.values()),
                     "smallest p": f"{min(x['p'] for x in v.values()):.3f}",
                     "largest difference / tolerance": f"{worst}: {v[worst]['diff']:+.3f} / {v[worst]['tolerance']:g}"})
    return frame(rows, "reading set")
