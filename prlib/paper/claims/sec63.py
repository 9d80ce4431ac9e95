"""Claims C10-C13 (Sec. 6.3, Figs. 7-9): PLPR over the task distribution of Fig. 6.

Each rule is applied to the PLPR run under its own readings and, side by side,
under W_Omega greedy and under upsilon = 0.05 (``runs``: readings label -> PLPRRun,
the run's own first; :func:`prlib.paper.experiments.sec63_plpr.plpr_readings`): readings
of the model.  "Start" and "end" of a sequence are its first and last 10 tasks (of
50); each execution contributes one value, its window mean.  Each part is decided
by the test that fits its words (:mod:`prlib.paper.claims.rules`): the mean's 95 %
interval for "around", one-sided t-tests for "more than", "increases" and "beats",
TOST with margin ±0.03 for "no significant differences", a bootstrap interval for
"an increment of almost a 100 %".  The rules were fixed from the paper's words
before they were run (docs/rules.lock, docs/rule-changes.md).
"""
from __future__ import annotations

import numpy as np

from . import frame, judged, scale_note
from .table import constant
from .rules import (ALPHA, EQ_MARGIN, above, all_of, band, equivalent, exact, flatten, greater, judge,
                    labelled, mean_ci, mean_se, model_reading, ratio_above, rule, run_means, spread)

#: Tasks that make "the start" and "the end" of a sequence of Fig. 9 (the first / last 10 of 50).
FIG9_WINDOW = constant("C12", "FIG9_WINDOW")
#: C10: "around 14" core-policies at delta = 0.25, "very close to" the 15 rooms: 14 +- 3.
C10_ABOUT_14 = constant("C10", "C10_ABOUT_14")
#: C10: "almost all the learned policies" at delta = 1: at least this share of the tasks (45 of 50).
C10_ALMOST_ALL = constant("C10", "C10_ALMOST_ALL")
#: C11: "most of the rooms": more than this share of them (7.5 of 15).
C11_MOST = constant("C11", "C11_MOST")
#: C12: "increases up to more than 0.2".
C12_ABOVE = constant("C12", "C12_ABOVE")
#: C12: "no significant differences" among the four deltas: each of their 6 pairs within
#: ±EQ_MARGIN (TOST at 5 %, all must hold: an intersection-union test needs no correction);
#: the claim fails only where a pair is shown beyond the margin at 5 % / 6 (Bonferroni).
C12_PAIRS = constant("C12", "C12_PAIRS")
#: C12: delta = 0 "stays low, around 0.16".
C12_AROUND_016 = constant("C12", "C12_AROUND_016")
#: C13: "stabilizes around 0.12 for all the strategies".
C13_AROUND_012 = constant("C13", "C13_AROUND_012")
#: C13: "an increment of almost a 100 %".
C13_NEARLY_DOUBLE = constant("C13", "C13_NEARLY_DOUBLE")
#: The deltas whose curves the paper groups ("delta = 0.25, 0.50, 0.75 and 1").
HIGH = constant("C13", "HIGH")
#: The two readings of C13's "all the strategies": the four of Fig. 9(b), or all but random
#: (Fig. 2, claim C1, has random at almost 0, so "all at 0.12" cannot include it).
C13_SETS = constant("C13", "C13_SETS")


# ------------------------------------------------------------------ shared
def _start(rows, curve: str = "window") -> np.ndarray:
    """Each execution's mean gain over the first :data:`FIG9_WINDOW` tasks."""
    return run_means(rows, 0, FIG9_WINDOW, curve)


def _end(rows, curve: str = "window") -> np.ndarray:
    """Each execution's mean gain over the last :data:`FIG9_WINDOW` tasks."""
    nt = np.asarray(rows).shape[1]
    return run_means(rows, max(0, nt - FIG9_WINDOW), nt, curve)


def _plpr_end(r, curve: str = "window") -> np.ndarray:
    """Each execution's end gain averaged over the deltas of :data:`HIGH` (PLPR's level)."""
    return np.mean([_end(r.gains(r.index(d)), curve) for d in HIGH], axis=0)


def _own(runs: dict):
    return next(iter(runs.values()))


def _check_runs(runs: dict) -> dict:
    if not isinstance(runs, dict) or not runs:
        raise ValueError("runs: expected a dict readings label -> PLPRRun, the run's own readings first")
    for label, r in runs.items():
        if r.gain.shape[1] < 2:
            raise ValueError(f"runs[{label!r}]: the verdicts need at least 2 executions, "
                             f"got {r.gain.shape[1]}")
    return runs


# ------------------------------------------------------------------ the claims
def _iv(x, digits: int = 3) -> str:
    m, (lo, hi) = mean_ci(x)
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _readings(labels, parts_of) -> dict:
    """judge()'s readings: the run's own first, each other a reading of the model."""
    return {lab: {"parts": parts_of(lab), "model": model_reading(lab) if i else None}
            for i, lab in enumerate(labels)}


def _c10_readings(data) -> dict:
    labels, per = labelled(data)
    lo, hi = C10_ABOUT_14
    most = C10_ALMOST_ALL * int(data["fixed:tasks"])

    def parts(lab):
        v = per[lab]
        ds = sorted(float(k.split(":")[1]) for k in v if k.startswith("size:"))
        s = {d: np.asarray(v[f"size:{d:g}"], dtype=float) for d in ds}
        return [exact("δ = 0: one policy in every execution", "δ = 0 ends with exactly one policy in every "
                      "execution", np.all(s[0.0] == 1, axis=0), s[0.0].mean() if s[0.0].ndim == 1 else None),
                band(f"δ = 0.25: about 14", f"δ = 0.25's mean final size in [{lo}, {hi}]", s[0.25], lo, hi),
                all_of("grows with δ", "the mean final size rises with each step of δ",
                       [greater(f"{b:g} > {a:g}", f"size at δ = {b:g} above δ = {a:g}", s[b], s[a])
                        for a, b in zip(ds, ds[1:])]),
                above(f"δ = 1: almost all", f"δ = 1's mean final size at least {most:g}", s[1.0], most,
                      or_equal=True)]
    return _readings(labels, parts)


def _c10(data) -> dict:
    labels, per = labelled(data)
    j = judge(_c10_readings(data))
    own = per[labels[0]]
    ds = sorted(float(k.split(":")[1]) for k in own if k.startswith("size:"))
    meas = {lab: {"final_size": {f"{d:g}": spread(per[lab][f"size:{d:g}"]) for d in ds}} for lab in labels}
    return judged("C10", j, meas, ours=" / ".join(f"{np.mean(own[f'size:{d:g}']):.1f}" for d in ds)
                  + f" (δ = 0.25: {_iv(own['size:0.25'], 1)})", data=data, runs=len(own["size:0.25"]))


@rule("C10", _c10, _c10_readings)
def c10(runs: dict) -> dict:
    """C10: its rule is ``TABLE["C10"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    own = _own(runs)
    for r in runs.values():
        r.index(0.0), r.index(0.25), r.index(1.0)  # the deltas the rule names (a clear error if absent)
    return _c10({**flatten({k: {f"size:{float(d):g}": r.final_size(r.index(d)) for d in sorted(r.deltas)}
                            for k, r in runs.items()}), "fixed:tasks": np.int64(own.order.shape[1])})


def _c11_readings(data) -> dict:
    labels, per = labelled(data)
    most = C11_MOST * int(data["fixed:rooms"])
    return _readings(labels, lambda lab: [above("most rooms: exactly one", "the mean number of rooms holding "
                                                f"exactly one core-policy above {most:g}", per[lab]["one"], most)])


def _c11(data) -> dict:
    labels, per = labelled(data)
    rooms = int(data["fixed:rooms"])
    j = judge(_c11_readings(data))
    meas = {lab: {"rooms": rooms, **{k: spread(v) for k, v in per[lab].items()}} for lab in labels}
    shown = {k[len("fixed:shown_"):]: int(v) for k, v in data.items() if k.startswith("fixed:shown_")}
    meas["shown_execution"] = shown
    return judged("C11", j, meas, ours=f"{np.mean(per[labels[0]]['one']):.1f} of {rooms} rooms: one "
                  f"({_iv(per[labels[0]]['one'], 1)})", data=data, runs=len(per[labels[0]]["one"]))


@rule("C11", _c11, _c11_readings)
def c11(runs: dict, shown_execution: int = 0) -> dict:
    """C11: its rule is ``TABLE["C11"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    per = {}
    for k, r in runs.items():
        c = r.rooms(r.index(0.25))  # executions x rooms
        per[k] = {"one": (c == 1).sum(1), "none": (c == 0).sum(1), "several": (c >= 2).sum(1)}
    c = _own(runs).rooms(_own(runs).index(0.25))
    s = shown_execution
    return _c11({**flatten(per), "fixed:rooms": np.int64(c.shape[1]), "fixed:shown_execution": np.int64(s),
                 "fixed:shown_one": np.int64((c[s] == 1).sum()), "fixed:shown_none": np.int64((c[s] == 0).sum()),
                 "fixed:shown_several": np.int64((c[s] >= 2).sum()),
                 "fixed:shown_library_size": np.int64(c[s].sum())})


def _c12_readings(data) -> dict:
    labels, per = labelled(data)
    lo, hi = C12_AROUND_016
    m = EQ_MARGIN

    def parts(lab):
        v = per[lab]
        end = {d: v[f"end:{d:g}"] for d in (0.0, *HIGH)}
        start = {d: v[f"start:{d:g}"] for d in HIGH}
        return [all_of(f"δ ≥ 0.25: end > {C12_ABOVE:g}", f"each δ ≥ 0.25's end mean above {C12_ABOVE:g}",
                       [above(f"δ={d:g}", f"δ = {d:g}'s end above {C12_ABOVE:g}", end[d], C12_ABOVE) for d in HIGH]),
                all_of("δ ≥ 0.25: increases", "each δ ≥ 0.25's end mean above its start mean",
                       [greater(f"δ={d:g}", f"δ = {d:g}'s end above its start", end[d], start[d]) for d in HIGH]),
                all_of("no significant differences", f"each pair of the four end means within ±{m:g}",
                       [equivalent(f"{a:g}-{b:g}", f"δ = {a:g} − δ = {b:g} within ±{m:g}", end[a], end[b], m,
                                   alpha_out=ALPHA / C12_PAIRS)
                        for i, a in enumerate(HIGH) for b in HIGH[i + 1:]]),
                band("δ = 0: around 0.16", f"δ = 0's end mean in [{lo}, {hi}]", end[0.0], lo, hi)]

    return _readings(labels, parts)


def _c12(data) -> dict:
    labels, per = labelled(data)
    j = judge(_c12_readings(data))
    meas = {lab: {"end": {f"{d:g}": spread(per[lab][f"end:{d:g}"]) for d in (0.0, *HIGH)},
                  "start": {f"{d:g}": spread(per[lab][f"start:{d:g}"]) for d in HIGH}} for lab in labels}

    own = per[labels[0]]
    high = [np.mean(own[f"end:{d:g}"]) for d in HIGH]
    return judged("C12", j, meas,
                  ours=f"δ ≥ 0.25: {min(high):.3f}–{max(high):.3f}; δ = 0: {_iv(own['end:0'])}",
                  data=data, runs=len(own["end:0"]))


@rule("C12", _c12, _c12_readings)
def c12(runs: dict, curve: str = "window") -> dict:
    """C12: its rule is ``TABLE["C12"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    return _c12(flatten({k: {**{f"end:{d:g}": _end(r.gains(r.index(d)), curve) for d in (0.0, *HIGH)},
                             **{f"start:{d:g}": _start(r.gains(r.index(d)), curve) for d in HIGH}}
                         for k, r in runs.items()}))


def _c13_readings(data) -> dict:
    labels, per = labelled(data)
    level = {k.split(":", 1)[1]: np.asarray(v, dtype=float) for k, v in data.items() if k.startswith("scratch:")}
    names = list(level)
    sets = {"all strategies": names, "without random": [s for s in names if s != "random"]}
    lo, hi = C13_AROUND_012
    readings = {}
    for i, lab in enumerate(labels):
        plpr, end0 = per[lab]["plpr"], per[lab]["end0"]
        for set_name, ss in sets.items():
            parts = [all_of(f"scratch in [{lo}, {hi}]", f"each from-scratch strategy's mean gain per task in "
                            f"[{lo}, {hi}]", [band(s, f"{s} in [{lo}, {hi}]", level[s], lo, hi) for s in ss]),
                     all_of(f"PLPR ≥ {C13_NEARLY_DOUBLE:g} × each", f"PLPR's level at least "
                            f"{C13_NEARLY_DOUBLE:g} times each strategy's",
                            [ratio_above(s, f"PLPR / {s} ≥ {C13_NEARLY_DOUBLE:g}", plpr, level[s], C13_NEARLY_DOUBLE)
                             for s in ss]),
                     all_of("δ = 0 beats each", "δ = 0's end mean above each strategy's",
                            [greater(s, f"δ = 0 above {s}", end0, level[s]) for s in ss])]
            r = {"parts": parts, "model": model_reading(lab) if i else None}
            if set_name != C13_SETS[0]:
                r["words"] = {"words": "around 0.12 for all the strategies",
                              "rule": "all the strategies but random (Fig. 2's random stays at almost 0, C1)"}
            readings[f"{lab} / {set_name}"] = r
    return readings


def _c13(data) -> dict:
    labels, per = labelled(data)
    level = {k.split(":", 1)[1]: np.asarray(v, dtype=float) for k, v in data.items() if k.startswith("scratch:")}
    names = list(level)
    j = judge(_c13_readings(data))
    own = per[labels[0]]
    meas = {"scratch": {s: spread(v) for s, v in level.items()},
            **{lab: {"plpr_level": float(np.mean(per[lab]["plpr"])), "delta0_end": spread(per[lab]["end0"]),
                     "ratio": {s: float(np.mean(per[lab]["plpr"]) / v.mean()) for s, v in level.items()}}
               for lab in labels}}
    ratios = [np.mean(own["plpr"]) / v.mean() for v in level.values()]
    return judged("C13", j, meas, ours=f"scratch {min(v.mean() for v in level.values()):.3f}–"
                  f"{max(v.mean() for v in level.values()):.3f}; PLPR ≥ {min(ratios):.2f}×", data=data,
                  runs=len(own["plpr"]))


@rule("C13", _c13, _c13_readings)
def c13(runs: dict, scratch, curve: str = "window") -> dict:
    """C13: its rule is ``TABLE["C13"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    per = {lab: {"plpr": _plpr_end(r, curve), "end0": _end(r.gains(r.index(0.0)), curve)} for lab, r in runs.items()}
    return _c13({**flatten(per), **{f"scratch:{s}": scratch.of(str(s)).mean(axis=1) for s in scratch.strategies}})


def check(runs: dict, scratch, shown_execution: int = 0, curve: str = "window") -> list[dict]:
    """C10-C13 from :func:`prlib.paper.experiments.sec63_plpr.plpr_readings`'s runs (the
    run's own readings first) and :func:`prlib.paper.experiments.sec63_plpr.scratch`'s result,
    Fig. 9's curves read under ``curve``."""
    _check_runs(runs)
    ne = _own(runs).gain.shape[1]
    if not isinstance(shown_execution, (int, np.integer)) or not 0 <= shown_execution < ne:
        raise ValueError(f"shown_execution: must be an integer in [0, {ne - 1}], got {shown_execution!r}")
    return [c10(runs), c11(runs, int(shown_execution)), c12(runs, curve), c13(runs, scratch, curve)]


def _dkey(d: float) -> str:
    """0.25 -> "d025", 1 -> "d1"."""
    return "d" + f"{float(d):g}".replace(".", "")


#: Short names of the from-scratch strategies in the key numbers.
SHORT = {"random": "random", "1-greedy": "greedy", "egreedy": "egreedy", "boltzmann": "boltzmann"}


def numbers(runs: dict, scratch, curve: str = "window", per_run: bool = False) -> dict:
    """The key numbers of the readings matrix, under the run's own readings (the first of
    ``runs``), each over executions: ``fig7_size_<delta>`` (final library size),
    ``fig8_rooms_one_core_d025`` (rooms holding exactly one core-policy, delta = 0.25),
    ``fig9_end_d0`` (delta = 0's mean gain over the last 10 tasks), ``fig9_end_plpr`` (the
    same averaged over delta in {0.25, 0.5, 0.75, 1}), ``fig9_scratch_<strategy>`` (the
    mean gain per task over all tasks, learned from scratch); ``per_run``: with the
    per-execution values."""
    r, k = _own(_check_runs(runs)), per_run
    out = {f"fig7_size_{_dkey(d)}": mean_se(r.final_size(r.index(d)), k) for d in r.deltas}
    out["fig8_rooms_one_core_d025"] = mean_se((r.rooms(r.index(0.25)) == 1).sum(axis=1), k)
    out["fig9_end_d0"] = mean_se(_end(r.gains(r.index(0.0)), curve), k)
    out["fig9_end_plpr"] = mean_se(_plpr_end(r, curve), k)
    for s in scratch.strategies:
        out[f"fig9_scratch_{SHORT.get(str(s), str(s))}"] = mean_se(scratch.of(str(s)).mean(axis=1), k)
    return out


def by_reading(rec: dict):
    """A record's verdict per reading (a small DataFrame): the verdict under each reading
    label, the run's own first, and each part's outcome there."""
    import pandas as pd

    from .rules import _word

    by = rec.get("parts_by_reading") or {next(iter(rec["verdicts"])): {p["part"]: p["holds"] for p in rec["parts"]}}
    rows = [{"reading": label, "verdict": rec["verdicts"][label],
             "parts": "; ".join(f"{k}: {_word(v)}" for k, v in by[label].items())} for label in by]
    df = frame(rows, "reading")
    note = scale_note([rec])
    df.columns = pd.MultiIndex.from_product([[f"{rec['id']}: {rec['verdict']}" + (f" ({note})" if note else "")],
                                             df.columns])
    return df


def _ms(x, digits: int = 3) -> str:
    x = np.asarray(x, dtype=float)
    return f"{x.mean():.{digits}f} ± {x.std():.{digits}f}"


def table(runs: dict, scratch=None, figure: str = "7", shown_execution: int = 0, curve: str = "window"):
    """Ours beside the paper's value, for one ``figure`` ("7", "8", "9a", "9b"): mean ± std
    over executions, one column per reading of ``runs`` where the readings matter."""
    import pandas as pd

    _check_runs(runs)
    own_label, own = next(iter(runs.items()))
    if figure == "7":
        paper = {0.0: "only 1", 0.25: "around 14 (15 rooms)", 0.5: "increases", 0.75: "increases",
                 1.0: "almost all the learned policies"}
        rows = [{"δ": f"{d:g}", "paper": paper.get(float(d), ""),
                 **{k: _ms(r.final_size(r.index(d)), 1) for k, r in runs.items()}} for d in sorted(own.deltas)]
        return frame(rows, "δ")
    if figure == "8":
        rows = []
        for what, test, paper in (("none", lambda c: c == 0, ""), ("exactly one", lambda c: c == 1, "most (> 7.5)"),
                                  ("several", lambda c: c >= 2, "")):
            row = {"rooms holding": what, "paper": paper,
                   f"execution {shown_execution} ({own_label})": int(test(own.rooms(own.index(0.25)))[shown_execution].sum())}
            row.update({k: _ms(test(r.rooms(r.index(0.25))).sum(axis=1), 1) for k, r in runs.items()})
            rows.append(row)
        return frame(rows, "rooms holding")
    if figure == "9a":
        paper = {0.0: "≈ 0.16", **{d: "> 0.2, alike" for d in HIGH}}
        rows = [{"δ": f"{d:g}", "paper": paper.get(float(d), ""), f"start ({own_label})": _ms(_start(own.gains(own.index(d)), curve)),
                 **{f"end ({k})": _ms(_end(r.gains(r.index(d)), curve)) for k, r in runs.items()}} for d in sorted(own.deltas)]
        return frame(rows, "δ")
    if figure == "9b":
        if scratch is None:
            raise ValueError("scratch: Fig. 9(b)'s table needs the from-scratch result")
        plpr_level = _plpr_end(own, curve).mean()
        rows = [{"": f"from scratch: {s}", "paper": "≈ 0.12", f"ours ({own_label})": _ms(scratch.of(str(s)).mean(axis=1)),
                 "PLPR level / this": f"{plpr_level / scratch.of(str(s)).mean():.2f}"} for s in scratch.strategies]
        rows.append({"": "PLPR, δ ≥ 0.25 (end)", "paper": "> 0.2 (≈ 2 × scratch)",
                     f"ours ({own_label})": _ms(_plpr_end(own, curve)), "PLPR level / this": ""})
        rows.append({"": "PLPR, δ = 0 (end)", "paper": "≈ 0.16 (> scratch)",
                     f"ours ({own_label})": _ms(_end(own.gains(own.index(0.0)), curve)), "PLPR level / this": ""})
        return frame(rows, "")
    raise ValueError(f"figure: must be one of '7', '8', '9a', '9b', got {figure!r}")
