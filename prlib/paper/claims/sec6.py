"""Claims C1-C4 (Sec. 6, Fig. 2): learning from scratch with four strategies.

"Start" and "end" are the first and last K / 10 episodes (200 of K = 2000);
each run contributes its window mean.  Each part is decided by the test that
fits its words (:mod:`prlib.paper.claims.rules`): one-sided t-tests for "below" and
"above", the mean's 95 % interval for "almost 0.1", two one-sided Welch tests
(TOST, margin ±0.03) for "≈".  The rules were fixed from the paper's words
(Sec. 6) before they were run (docs/rules.lock, docs/rule-changes.md).
"""
from __future__ import annotations

import numpy as np

from . import judged
from ...results import end_window
from .table import constant
from .rules import (EQ_MARGIN, above, all_of, band, equivalent, exact, greater, judge, mean_ci, mean_se,
                    not_above, rule, run_means)

#: C1: random's gain "almost 0".
C1_MAX = constant("C1", "C1_MAX")
#: C2: "achieving values of almost 0.1".
C2_BAND = constant("C2", "C2_BAND")


def _windows(gains: np.ndarray, curve: str = "window"):
    """Each run's end, start and whole-run mean gain (``curve``: how a window is read)."""
    K = gains.shape[1]
    a, b = end_window(K)
    return run_means(gains, a, b, curve), run_means(gains, 0, b - a, curve), gains.mean(axis=1)


def _iv(x) -> str:
    m, (lo, hi) = mean_ci(x)
    return f"{m:.3f} [{lo:.3f}, {hi:.3f}]"


# ------------------------------------------------------------------ C1
def _c1_readings(data) -> dict:
    whole, end = data["whole"], data["end"]
    return {"rule": {"parts": [
        above("whole run < 0.03", "random's mean gain over the whole run is below 0.03", whole, C1_MAX, below=True),
        above("end < 0.03", "random's mean gain over the end is below 0.03", end, C1_MAX, below=True)]}}


def _c1(data) -> dict:
    whole, end = data["whole"], data["end"]
    j = judge(_c1_readings(data))
    return judged("C1", j, {"whole_run": whole.mean(), "end": end.mean(), "threshold": C1_MAX},
                  ours=_iv(end), data=data, runs=len(end))


@rule("C1", _c1, _c1_readings)
def c1(res, curve: str = "window") -> dict:
    """C1: its rule is ``TABLE["C1"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    end, _, whole = _windows(res.of("random"), curve)
    return _c1({"whole": whole, "end": end})


# ------------------------------------------------------------------ C2
def _c2_readings(data) -> dict:
    end, start = data["end"], data["start"]
    return {"rule": {"parts": [
        band("end almost 0.1", f"1-greedy's end mean in [{C2_BAND[0]:g}, {C2_BAND[1]:g}]", end, *C2_BAND),
        greater("rises", "1-greedy's end mean above its start mean", end, start)]}}


def _c2(data) -> dict:
    end, start = data["end"], data["start"]
    j = judge(_c2_readings(data))
    parts = j["parts"]
    return judged("C2", j, {"start": start.mean(), "end": end.mean(), "end_std": end.std(), "band": C2_BAND,
                            "rise": parts[1]["value"], "rise_interval": parts[1]["interval"]},
                  ours=_iv(end), data=data, runs=len(end))


@rule("C2", _c2, _c2_readings)
def c2(res, curve: str = "window") -> dict:
    """C2: its rule is ``TABLE["C2"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    end, start, _ = _windows(res.of("1-greedy"), curve)
    return _c2({"end": end, "start": start})


# ------------------------------------------------------------------ C3
def _c3_readings(data) -> dict:
    b_end, g_end, b_all, g_all = data["b_end"], data["g_end"], data["b_all"], data["g_all"]
    m = EQ_MARGIN
    eq = [equivalent("≈ at the end", f"Boltzmann − 1-greedy within ±{m:g} at the end", b_end, g_end, m),
          equivalent("≈ over the run", f"Boltzmann − 1-greedy within ±{m:g} over the whole run", b_all, g_all, m)]
    loose = [not_above("no improvement at the end", f"Boltzmann − 1-greedy below +{m:g} at the end", b_end, g_end, m),
             not_above("no improvement over the run", f"Boltzmann − 1-greedy below +{m:g} over the whole run",
                       b_all, g_all, m)]
    return {"≈ (TOST)": {"parts": eq},
            "no improvement (non-superiority)": {"parts": loose, "words": {
                "words": "does not offer significant improvements",
                "rule": f"Boltzmann not above 1-greedy by {m:g} or more (one-sided), not ≈"}}}


def _c3(data) -> dict:
    b_end, m = data["b_end"], EQ_MARGIN
    j = judge(_c3_readings(data))
    d_end, d_all = j["parts"][0], j["parts"][1]
    return judged("C3", j, {"end_diff": d_end["value"], "end_interval": d_end["interval"],
                            "whole_diff": d_all["value"], "whole_interval": d_all["interval"], "margin": m},
                  ours=f"{d_end['value']:+.3f} [{d_end['interval'][0]:+.3f}, {d_end['interval'][1]:+.3f}]",
                  data=data, runs=len(b_end))


@rule("C3", _c3, _c3_readings)
def c3(res, curve: str = "window") -> dict:
    """C3: its rule is ``TABLE["C3"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    b_end, _, b_all = _windows(res.of("boltzmann"), curve)
    g_end, _, g_all = _windows(res.of("1-greedy"), curve)
    return _c3({"b_end": b_end, "g_end": g_end, "b_all": b_all, "g_all": g_all})


# ------------------------------------------------------------------ C4
def _c4_readings(data) -> dict:
    ends = {k.split(":", 1)[1]: v for k, v in data.items() if k.startswith("end:")}
    others = [s for s in ends if s != "egreedy"]
    sig = all_of("above each other", "ε-greedy's end mean above each other strategy's",
                 [greater(f"> {s}", f"ε-greedy above {s}", ends["egreedy"], ends[s]) for s in others])
    point = exact("highest (point estimate)", "ε-greedy has the highest end mean",
                  np.all([ends["egreedy"].mean(axis=0) > ends[s].mean(axis=0) for s in others], axis=0))
    return {"highest, significantly": {"parts": [sig]},
            "highest (point estimate)": {"parts": [point], "words": {
                "words": "the highest average gain", "rule": "the highest end mean, with no test"}}}


def _c4(data) -> dict:
    ends = {k.split(":", 1)[1]: v for k, v in data.items() if k.startswith("end:")}
    others = [s for s in ends if s != "egreedy"]
    j = judge(_c4_readings(data))
    runner = max(others, key=lambda s: ends[s].mean())
    return judged("C4", j, {"end": {s: e.mean() for s, e in ends.items()}},
                  ours=f"ε-greedy {ends['egreedy'].mean():.3f} vs {runner} {ends[runner].mean():.3f}",
                  data=data, runs=len(ends["egreedy"]))


@rule("C4", _c4, _c4_readings)
def c4(res, curve: str = "window") -> dict:
    """C4: its rule is ``TABLE["C4"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    return _c4({f"end:{s}": _windows(res.of(s), curve)[0] for s in res.strategies})


def check(res, curve: str = "window") -> list[dict]:
    """C1-C4 from :func:`prlib.paper.experiments.sec6_baselines.fig2`'s result, its curves
    read under ``curve`` (a reading of :class:`prlib.paper.config.Readings`)."""
    if res.gains.shape[1] < 2:
        raise ValueError("res: the verdicts need at least 2 runs per strategy")
    return [c1(res, curve), c2(res, curve), c3(res, curve), c4(res, curve)]


def numbers(res, curve: str = "window", per_run: bool = False) -> dict:
    """The key numbers of the readings matrix: ``fig2_end_<strategy>`` (last K / 10 episodes;
    ``per_run``: with the per-run values)."""
    name = {"random": "random", "1-greedy": "greedy", "egreedy": "egreedy", "boltzmann": "boltzmann"}
    return {f"fig2_end_{name[s]}": mean_se(_windows(res.of(s), curve)[0], per_run) for s in res.strategies}


def table(res, curve: str = "window"):
    """Fig. 2's numbers beside the paper's: mean ± std over runs of each run's window mean."""
    from . import frame

    paper = {"random": "≈ 0", "1-greedy": "≈ 0.1", "egreedy": "highest", "boltzmann": "≈ 1-greedy"}
    rows = []
    for s in res.strategies:
        end, start, whole = _windows(res.of(s), curve)
        rows.append({"strategy": s, "paper (end)": paper[s], "start": f"{start.mean():.3f} ± {start.std():.3f}",
                     "end": f"{end.mean():.3f} ± {end.std():.3f}", "whole run": f"{whole.mean():.3f}"})
    return frame(rows, "strategy")
