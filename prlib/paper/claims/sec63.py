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

from . import frame, record, records, scale_note
from .table import constant
from .rules import flatten, mean_se, run_means

#: Tasks that make "the start" and "the end" of a sequence of Fig. 9 (the first / last 10 of 50).
FIG9_WINDOW = constant("C12", "FIG9_WINDOW")
#: The deltas whose curves the paper groups ("delta = 0.25, 0.50, 0.75 and 1").
HIGH = constant("C13", "HIGH")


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


# ------------------------------------------------------------------ the values
def fig78_values(runs: dict, shown_execution: int = 0) -> dict:
    """Figs. 7 and 8's per-execution values, once, under each reading of ``runs`` (claim id ->
    name -> array): the final library size at each delta (C10); at delta = 0.25 the rooms
    holding none, exactly one and several core-policies, and the shown execution's (C11)."""
    own = _own(runs)
    for r in runs.values():
        r.index(0.0), r.index(0.25), r.index(1.0)  # the deltas the rules name (a clear error if absent)
    sizes = {k: {f"size:{float(d):g}": r.final_size(r.index(d)) for d in sorted(r.deltas)} for k, r in runs.items()}
    rooms = {}
    for k, r in runs.items():
        c = r.rooms(r.index(0.25))  # executions x rooms
        rooms[k] = {"one": (c == 1).sum(1), "none": (c == 0).sum(1), "several": (c >= 2).sum(1)}
    c, e = own.rooms(own.index(0.25)), shown_execution
    return {"C10": {**flatten(sizes), "fixed:tasks": np.int64(own.order.shape[1])},
            "C11": {**flatten(rooms), "fixed:rooms": np.int64(c.shape[1]), "fixed:shown_execution": np.int64(e),
                    "fixed:shown_one": np.int64((c[e] == 1).sum()), "fixed:shown_none": np.int64((c[e] == 0).sum()),
                    "fixed:shown_several": np.int64((c[e] >= 2).sum()),
                    "fixed:shown_library_size": np.int64(c[e].sum())}}


def fig9a_values(runs: dict, curve: str = "window") -> dict:
    """Fig. 9(a)'s per-execution values (C12), under each reading: the end mean at every delta
    and the start mean at each delta of :data:`HIGH`."""
    return {"C12": flatten({k: {**{f"end:{d:g}": _end(r.gains(r.index(d)), curve) for d in (0.0, *HIGH)},
                                **{f"start:{d:g}": _start(r.gains(r.index(d)), curve) for d in HIGH}}
                            for k, r in runs.items()})}


def fig9b_values(runs: dict, scratch, curve: str = "window") -> dict:
    """Fig. 9(b)'s values (C13): under each reading PLPR's level and delta = 0's end mean per
    execution, and each strategy's mean gain per task from scratch per run."""
    per = {lab: {"plpr": _plpr_end(r, curve), "end0": _end(r.gains(r.index(0.0)), curve)} for lab, r in runs.items()}
    return {"C13": {**flatten(per), **{f"scratch:{s}": scratch.of(str(s)).mean(axis=1) for s in scratch.strategies}}}


def values(runs: dict, scratch, shown_execution: int = 0, curve: str = "window") -> dict:
    """Figs. 7-9's values, once (:func:`fig78_values`, :func:`fig9a_values`, :func:`fig9b_values`)."""
    return {**fig78_values(runs, shown_execution), **fig9a_values(runs, curve), **fig9b_values(runs, scratch, curve)}


def verdict(cid: str, runs: dict, scratch=None, shown_execution: int = 0, curve: str = "window") -> dict:
    """One claim's record (C10-C13), from its figure's values alone."""
    figure = {"C10": fig78_values, "C11": fig78_values, "C12": fig9a_values, "C13": fig9b_values}[cid]
    args = {fig78_values: (runs, shown_execution), fig9a_values: (runs, curve),
            fig9b_values: (runs, scratch, curve)}[figure]
    return record(cid, figure(*args)[cid])


def check(runs: dict, scratch, shown_execution: int = 0, curve: str = "window") -> list[dict]:
    """C10-C13 from :func:`prlib.paper.experiments.sec63_plpr.plpr_readings`'s runs (the
    run's own readings first) and :func:`prlib.paper.experiments.sec63_plpr.scratch`'s result,
    Fig. 9's curves read under ``curve``."""
    _check_runs(runs)
    ne = _own(runs).gain.shape[1]
    if not isinstance(shown_execution, (int, np.integer)) or not 0 <= shown_execution < ne:
        raise ValueError(f"shown_execution: must be an integer in [0, {ne - 1}], got {shown_execution!r}")
    return records(values(runs, scratch, int(shown_execution), curve))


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
