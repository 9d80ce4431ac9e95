"""prlib against the held-out implementation, by the rule of docs/heldout.md.

``python -m heldout.compare`` (``make heldout``) runs both sides at the paper's scale for
the four reading sets of :data:`SETS` and writes ``figures/readings/heldout.json``.
This module imports no prlib; the prlib side is ``heldout.prlib_side``.
"""
from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import stats

from . import office

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "figures" / "readings" / "heldout.json"

#: The reading sets compared (name, changes from the default readings).
SETS = (("default", {}), ("wall=endpoint", {"wall": "endpoint"}),
        ("noise=along", {"noise": "along"}), ("noise=after", {"noise": "after"}))
#: The key numbers each section reports (its `numbers`).
KEYS = ("fig2_end_random", "fig2_end_greedy", "fig2_end_egreedy", "fig2_end_boltzmann",
        "fig4_500_L1", "fig4_500_L2", "fig4_500_L3", "fig4_end_L1", "fig4_end_L2", "fig4_end_L3",
        "fig5_end_W5", "fig7_size_d0", "fig7_size_d025", "fig7_size_d05", "fig7_size_d075",
        "fig7_size_d1", "fig8_rooms_one_core_d025", "fig9_end_d0", "fig9_end_plpr",
        "fig9_scratch_random", "fig9_scratch_greedy", "fig9_scratch_egreedy", "fig9_scratch_boltzmann")
#: The rule of docs/heldout.md: family-wise level, and the practical tolerance per kind.
FAMILY_ALPHA = 0.05
TOLERANCE = {"gain": 0.02, "library size": 2.0, "room count": 1.0}


def kind(key: str) -> str:
    if key.startswith("fig7_size"):
        return "library size"
    if key.startswith("fig8_rooms"):
        return "room count"
    return "gain"


def welch_p(a, b) -> float:
    """Two-sided Welch p-value; with zero variance on both sides, 0 if the means differ, else 1."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.var() == 0 and b.var() == 0:
        return 0.0 if a.mean() != b.mean() else 1.0
    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


def verdict(key: str, prlib_runs, heldout_runs, m: int) -> dict:
    """One comparison by the rule: disagree iff Welch rejects at FAMILY_ALPHA / m AND the
    difference of the means exceeds the tolerance of the key's kind."""
    a, b = np.asarray(prlib_runs, float), np.asarray(heldout_runs, float)
    p = welch_p(a, b)
    diff = float(a.mean() - b.mean())
    tol = TOLERANCE[kind(key)]
    rejects = p < FAMILY_ALPHA / m
    return {"kind": kind(key), "prlib_mean": float(a.mean()), "heldout_mean": float(b.mean()),
            "diff": diff, "p": p, "alpha": FAMILY_ALPHA / m, "tolerance": tol,
            "rejects": bool(rejects), "beyond_tolerance": bool(abs(diff) > tol),
            "agrees": not (rejects and abs(diff) > tol)}


def judge(sets: list[dict]) -> list[dict]:
    """Every set's verdicts from its stored per-run values (``prlib``, ``heldout``)."""
    m = sum(len(s["runs"]) for s in sets)
    return [{**s, "verdicts": {k: verdict(k, r["prlib"], r["heldout"], m) for k, r in s["runs"].items()}}
            for s in sets]


def save_json(path: Path, obj) -> Path:
    """Atomic write: a temp file in the same folder, then rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)
    return path


def _heldout(changes: dict, goals, runs):
    t = time.time()
    nums = office.key_numbers(changes.get("wall", "path"), changes.get("noise", "xy"), goals, runs)
    return nums, time.time() - t


def run(out: Path = OUT, runs: int = office.RUNS) -> dict:
    from .prlib_side import prlib_goals, prlib_numbers   # the prlib side, apart

    goals = prlib_goals()
    # The held-out side, one reading set per process (2 cores).
    from joblib import Parallel, delayed

    mine = Parallel(n_jobs=min(2, len(SETS)))(delayed(_heldout)(changes, goals, runs) for _, changes in SETS)
    sets, seconds = [], {}
    for (name, changes), (numbers, t_heldout) in zip(SETS, mine):
        t = time.time()
        theirs = prlib_numbers(changes)
        t_prlib = time.time() - t
        print(f"{name}: held-out {t_heldout:.0f} s, prlib {t_prlib:.0f} s (from its cache)", flush=True)
        seconds[name] = {"heldout": round(t_heldout, 1), "prlib": round(t_prlib, 1)}
        sets.append({"name": name, "changes": changes,
                     "runs": {k: {"prlib": theirs[k], "heldout": numbers[k]} for k in KEYS}})
    judged = judge(sets)
    result = {"rule": {"doc": "docs/heldout.md", "family_alpha": FAMILY_ALPHA,
                       "comparisons": sum(len(s["runs"]) for s in sets), "tolerance": TOLERANCE,
                       "test": "Welch two-sided (scipy.stats.ttest_ind, equal_var=False)"},
              "scale": {"runs": runs, "K": office.K, "H": office.H},
              "goals": goals, "sets": judged,
              "disagreements": [f"{s['name']}: {k}" for s in judged
                                for k, v in s["verdicts"].items() if not v["agrees"]]}
    save_json(out, result)
    # the machine's times, never in the committed file
    save_json(Path(__file__).resolve().parent.parent / "build" / "timings-heldout.json", seconds)
    return result


def load(path: Path = OUT) -> dict:
    return json.loads(Path(path).read_text())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=office.RUNS,
                    help="runs per side (the paper's 10 write figures/; others write build/)")
    a = ap.parse_args(argv)
    out = OUT if a.runs == office.RUNS else ROOT / "build" / "heldout" / "heldout.json"
    t = time.time()
    r = run(out, a.runs)
    print(f"{len(r['disagreements'])} disagreement(s) of {r['rule']['comparisons']}: "
          f"{r['disagreements']}; {time.time() - t:.0f} s; wrote {out}")


if __name__ == "__main__":
    main()
