"""What every verdict rule shares: the statistics it reads off the runs, and
:func:`judge`, which applies a rule under each reading.

A *reading* is either a choice the paper leaves open (:class:`prlib.config.Readings`,
e.g. W_Omega as Table 2's running mean or as the greedy gain) or a reading of
the claim's own words (e.g. "like 1-greedy" as "within 2 SE" or as "no
worse").  Each claim function computes, per reading, which parts of its rule
pass; :func:`judge` turns that into the verdict.
"""
from __future__ import annotations

import numpy as np

#: "Significantly different": a difference of means beyond this many Welch standard errors.
#: (2 lies between the one-sided, 1.7-1.8, and the two-sided, 2.1-2.3, 5 % Welch t critical
#: values for 10 runs each.)
Z = 2.0


def judge(parts: dict) -> tuple[str, dict, str]:
    """The verdict of a rule applied under several readings.

    ``parts`` maps each reading's label to ``{part of the rule: passed}``; the
    first label is the run's own reading.  Returns (verdict, {label: passed},
    a short note): "reproduced" if every part passes under the first reading,
    "reproduced under another reading" if they all pass under another one
    (named in the note), else "not reproduced" (the failing parts named).
    """
    if not parts:
        raise ValueError("parts: a rule needs at least one reading")
    passed = {label: all(p.values()) for label, p in parts.items()}
    labels = list(parts)
    if passed[labels[0]]:
        return "reproduced", passed, ""
    alt = [k for k in labels[1:] if passed[k]]
    if alt:
        return "reproduced under another reading", passed, f"passes under: {', '.join(alt)}"
    fails = "; ".join(f"[{k}] " + ", ".join(n for n, ok in p.items() if not ok)
                      for k, p in parts.items()) if len(parts) > 1 else \
        ", ".join(n for n, ok in parts[labels[0]].items() if not ok)
    return "not reproduced", passed, f"fails: {fails}"


def run_means(rows, start: int, stop: int) -> np.ndarray:
    """Per-row (run or execution) mean over columns [start, stop), clipped to the rows' length."""
    rows = np.asarray(rows, dtype=float)
    K = rows.shape[1]
    return rows[:, min(start, K - 1):min(stop, K)].mean(axis=1)


def spread(x) -> dict:
    """Mean and (population) std over runs."""
    x = np.asarray(x, dtype=float)
    return {"mean": float(x.mean()), "std": float(x.std())}


def mean_se(x) -> dict:
    """Mean, standard error and count over runs (the readings matrix's numbers)."""
    x = np.asarray(x, dtype=float).ravel()
    return {"mean": float(x.mean()), "se": float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1
            else float("nan"), "n": int(x.size)}


def welch_diff(a, b) -> tuple[float, float]:
    """mean(a) - mean(b) and its Welch standard error sqrt(s_a²/n_a + s_b²/n_b), ddof = 1
    (one value per run in each of a, b)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    return float(a.mean() - b.mean()), float(se)


def window_stats(gains, start: int, stop: int) -> dict:
    """Mean gain over episodes [start, stop) per run: the mean and std over runs."""
    return {"episodes": [int(start), int(stop)], **spread(run_means(gains, start, stop))}


