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

from . import records
from ...results import end_window
from .rules import mean_se, run_means


def _windows(gains: np.ndarray, curve: str = "window"):
    """Each run's end, start and whole-run mean gain (``curve``: how a window is read)."""
    K = gains.shape[1]
    a, b = end_window(K)
    return run_means(gains, a, b, curve), run_means(gains, 0, b - a, curve), gains.mean(axis=1)


def values(res, curve: str = "window") -> dict:
    """Fig. 2's per-run values, once, as each claim's parts read them (claim id -> name ->
    array, one value per run): random's whole-run and end means (C1), 1-greedy's end and
    start (C2), Boltzmann's and 1-greedy's end and whole run (C3), every strategy's end (C4)."""
    win = {s: _windows(res.of(s), curve) for s in res.strategies}
    (r_end, _, r_all), (g_end, g_start, g_all) = win["random"], win["1-greedy"]
    b_end, _, b_all = win["boltzmann"]
    return {"C1": {"whole": r_all, "end": r_end}, "C2": {"end": g_end, "start": g_start},
            "C3": {"b_end": b_end, "g_end": g_end, "b_all": b_all, "g_all": g_all},
            "C4": {f"end:{s}": win[s][0] for s in res.strategies}}


def check(res, curve: str = "window") -> list[dict]:
    """C1-C4 from :func:`prlib.paper.experiments.sec6_baselines.fig2`'s result, its curves
    read under ``curve`` (a reading of :class:`prlib.settings.Readings`)."""
    if res.gains.shape[1] < 2:
        raise ValueError("res: the verdicts need at least 2 runs per strategy")
    return records(values(res, curve))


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
