"""Claims C1-C4 (Sec. 6, Fig. 2): learning from scratch with four strategies.

"Start" and "end" are the first and last K / 10 episodes (200 of K = 2000);
each run contributes its window mean; "significantly above" is a difference
of means beyond 2 Welch standard errors (`prlib.claims.rules.Z`).  The rules
were fixed from the paper's words (Sec. 6) before any result was seen.
"""
from __future__ import annotations

import numpy as np

from . import claim
from ..results import end_window
from .rules import Z, judge, mean_se, run_means, welch_diff

#: C1: random's gain "almost 0".
C1_MAX = 0.03
#: C2: "achieving values of almost 0.1".
C2_BAND = (0.07, 0.12)


def _windows(gains: np.ndarray):
    K = gains.shape[1]
    a, b = end_window(K)
    return run_means(gains, a, b), run_means(gains, 0, b - a), gains.mean(axis=1)


def c1(res) -> dict:
    """C1 "almost 0": random's mean gain over the whole run and over the end are both < 0.03."""
    end, _, whole = _windows(res.of("random"))
    parts = {"whole run < 0.03": whole.mean() < C1_MAX, "end < 0.03": end.mean() < C1_MAX}
    verdict, passed, note = judge({"rule": parts})
    return claim("C1", {"whole_run": whole.mean(), "end": end.mean(), "threshold": C1_MAX}, verdict,
                 f"random: mean gain {whole.mean():.3f} over all episodes, {end.mean():.3f} at the end"
                 + (f"; {note}." if note else "."), ours=f"{end.mean():.3f}", readings=passed)


def c2(res) -> dict:
    """C2 "slow increment, achieving values of almost 0.1": 1-greedy's end mean is in
    [0.07, 0.12] and significantly above its start mean."""
    end, start, _ = _windows(res.of("1-greedy"))
    d, se = welch_diff(end, start)
    parts = {"end in [0.07, 0.12]": C2_BAND[0] <= end.mean() <= C2_BAND[1], "rises": d > Z * se}
    verdict, passed, note = judge({"rule": parts})
    return claim("C2", {"start": start.mean(), "end": end.mean(), "end_std": end.std(), "band": C2_BAND,
                        "rise": d, "rise_se": se}, verdict,
                 f"1-greedy rises from {start.mean():.3f} to {end.mean():.3f} ± {end.std():.3f} "
                 f"(rise {d:.3f}, SE {se:.3f})" + (f"; {note}." if note else "."),
                 ours=f"{end.mean():.3f}", readings=passed)


def c3(res) -> dict:
    """C3 "does not offer significant improvements": Boltzmann is not significantly above
    1-greedy, neither at the end nor over the whole run."""
    b_end, _, b_all = _windows(res.of("boltzmann"))
    g_end, _, g_all = _windows(res.of("1-greedy"))
    d_end, se_end = welch_diff(b_end, g_end)
    d_all, se_all = welch_diff(b_all, g_all)
    parts = {"not above at the end": d_end <= Z * se_end, "not above over the run": d_all <= Z * se_all}
    verdict, passed, note = judge({"rule": parts})
    return claim("C3", {"end_diff": d_end, "end_se": se_end, "whole_diff": d_all, "whole_se": se_all},
                 verdict, f"Boltzmann − 1-greedy: {d_end:+.3f} (SE {se_end:.3f}) at the end, "
                 f"{d_all:+.3f} (SE {se_all:.3f}) over the whole run" + (f"; {note}." if note else "."),
                 ours=f"{d_end:+.3f} (SE {se_end:.3f})", readings=passed)


def c4(res) -> dict:
    """C4 "the highest average gain at the end of the learning": epsilon-greedy has the
    highest end mean and is significantly above each other strategy.  Another reading of
    the words, "highest" as the point estimate only, drops the significance."""
    ends = {s: _windows(res.of(s))[0] for s in res.strategies}
    margins = {s: welch_diff(ends["egreedy"], ends[s]) for s in ends if s != "egreedy"}
    highest = all(d > 0 for d, _ in margins.values())
    verdict, passed, note = judge({
        "highest, by 2 SE": {"highest": highest, "by 2 SE": all(d > Z * se for d, se in margins.values())},
        "highest (point estimate)": {"highest": highest}})
    runner = max(margins, key=lambda s: ends[s].mean())
    return claim("C4", {"end": {s: e.mean() for s, e in ends.items()},
                        "margin_over": {s: {"diff": d, "se": se} for s, (d, se) in margins.items()}},
                 verdict, f"end means: ε-greedy {ends['egreedy'].mean():.3f}, best other {runner} "
                 f"{ends[runner].mean():.3f} (difference {margins[runner][0]:+.3f}, SE "
                 f"{margins[runner][1]:.3f})" + (f"; {note}." if note else "."),
                 ours=f"ε-greedy {ends['egreedy'].mean():.3f} vs {runner} {ends[runner].mean():.3f}",
                 readings=passed)


def check(res) -> list[dict]:
    """C1-C4 from :func:`prlib.experiments.sec6_baselines.fig2`'s result."""
    if res.gains.shape[1] < 2:
        raise ValueError("res: the verdicts need at least 2 runs per strategy")
    return [c1(res), c2(res), c3(res), c4(res)]


def numbers(res) -> dict:
    """The key numbers of the readings matrix: ``fig2_end_<strategy>`` (last K / 10 episodes)."""
    name = {"random": "random", "1-greedy": "greedy", "egreedy": "egreedy", "boltzmann": "boltzmann"}
    return {f"fig2_end_{name[s]}": mean_se(_windows(res.of(s))[0]) for s in res.strategies}


def table(res):
    """Fig. 2's numbers beside the paper's: mean ± std over runs of each run's window mean."""
    import pandas as pd

    paper = {"random": "≈ 0", "1-greedy": "≈ 0.1", "egreedy": "highest", "boltzmann": "≈ 1-greedy"}
    rows = []
    for s in res.strategies:
        end, start, whole = _windows(res.of(s))
        rows.append({"strategy": s, "paper (end)": paper[s], "start": f"{start.mean():.3f} ± {start.std():.3f}",
                     "end": f"{end.mean():.3f} ± {end.std():.3f}", "whole run": f"{whole.mean():.3f}"})
    return pd.DataFrame(rows).set_index("strategy")
