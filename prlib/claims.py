"""The paper's claims (``../shared/paper/CLAIMS.md``) and their measured verdicts.

Each notebook checks its own claims with a function of this module and writes
them with :func:`write_section`; ``make reproduce`` merges every section into
``figures/claims.json`` with :func:`merge`.  A verdict is one of
:data:`VERDICTS`; it is computed from the measured numbers by a rule written
down here before looking at the result, never tuned until it passes.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .paths import figures_dir
from .results import save_json

VERDICTS = ("reproduced", "not reproduced", "reproduced under another reading")

#: id -> (figure, the paper's words), as in CLAIMS.md.
CLAIMS = {
    "C1": ("Fig. 2", "Acting randomly, the average gain stays almost 0."),
    "C2": ("Fig. 2", "Fully greedy (1-greedy) rises slowly, to almost 0.1."),
    "C3": ("Fig. 2", "Boltzmann offers no significant improvement (over 1-greedy)."),
    "C4": ("Fig. 2", "ε-greedy gives the highest average gain at the end of learning."),
    "C5": ("Fig. 3", "With H = 100, ψ = 1, υ = 0.95 the past policy dominates the first steps "
                     "of an episode, and only the new policy is exploited in the last ones."),
    "C6": ("Fig. 4", "With a very similar policy in the library (L2 with Π₁, L3 with Π₅), the "
                     "average gain exceeds 0.1 within 500 episodes and 0.25 at the end."),
    "C7": ("Fig. 4", "With no similar policy (L1 = {Π₂, Π₃, Π₄}) the curve is like learning "
                     "from scratch with 1-greedy: reuse does no harm."),
    "C8": ("Fig. 5", "Reusing L3: W₂, W₃, W₄ settle below 0.05 while W₅ rises to about 0.15; "
                     "W_Ω passes 0.3 by episode 500."),
    "C9": ("Fig. 5", "P(Πᵢ) all start at 0.2; P(Π₅) grows, the other past policies go to 0; "
                     "P(Π_Ω) is the largest after about 400 episodes and then reaches 1."),
    "C10": ("Fig. 7", "δ = 0 keeps one policy; δ = 0.25 keeps about 14 core-policies (the domain "
                      "has 15 rooms); the library grows with δ; δ = 1 keeps almost all 50."),
    "C11": ("Fig. 8", "With δ = 0.25, most rooms hold one and only one core-policy."),
    "C12": ("Fig. 9a", "For δ ∈ {0.25, 0.5, 0.75, 1} the average gain rises above 0.2, with no "
                       "significant differences among them; δ = 0 stays around 0.16."),
    "C13": ("Fig. 9b", "Learning the 50 tasks from scratch, every strategy stabilises around "
                       "0.12: PLPR nearly doubles it, and even δ = 0 beats it."),
    "C14": ("Thm. 1–2", "PLPR builds a δ-Basis-Library when PRQ-Learning is properly executed "
                        "and the reuse distance is symmetric (check each condition, and the "
                        "result, empirically)."),
    "C15": ("Thm. 3", "Reusing a δ-Basis-Library, the gain on a new task is above η δ W*_Ω."),
}


def claim(cid: str, measured: dict, verdict: str, evidence: str) -> dict:
    """One claims.json record; ``measured`` holds the numbers behind the verdict."""
    if cid not in CLAIMS:
        raise ValueError(f"claim id: unknown {cid!r}; known are {', '.join(CLAIMS)}")
    if verdict not in VERDICTS:
        raise ValueError(f"verdict: must be one of {VERDICTS}, got {verdict!r}")
    figure, words = CLAIMS[cid]
    return {"id": cid, "figure": figure, "claim": words, "measured": _plain(measured),
            "verdict": verdict, "evidence": str(evidence)}


def _plain(x):
    """Numbers rounded to 4 decimals, numpy types to Python ones (stable JSON)."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_plain(v) for v in np.asarray(x, dtype=object).tolist()] if isinstance(x, np.ndarray) else [_plain(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return round(float(x), 4)
    return x


def window_stats(gains: np.ndarray, start: int, stop: int) -> dict:
    """Mean gain over episodes [start, stop) per run: the mean and std over runs."""
    per_run = np.asarray(gains)[:, start:stop].mean(axis=1)
    return {"episodes": [int(start), int(stop)], "mean": float(per_run.mean()),
            "std": float(per_run.std())}


def sections_dir() -> Path:
    p = figures_dir() / "claims"
    p.mkdir(parents=True, exist_ok=True)
    return p


def write_section(section: str, records: list[dict]) -> Path:
    """Write one notebook's claims to ``figures/claims/<section>.json``."""
    return save_json(sections_dir() / f"{section}.json", records)


def merge() -> list[dict]:
    """Merge every section into ``figures/claims.json``, ordered by claim id."""
    records = {}
    for f in sorted(sections_dir().glob("*.json")):
        for r in json.loads(f.read_text()):
            records[r["id"]] = r
    merged = [records[c] for c in CLAIMS if c in records]
    save_json(figures_dir() / "claims.json", merged)
    return merged


def table(records: list[dict]) -> str:
    """A Markdown table of the verdicts."""
    lines = ["| id | figure | verdict | evidence |", "| --- | --- | --- | --- |"]
    for r in records:
        lines.append(f"| {r['id']} | {r['figure']} | {r['verdict']} | {r['evidence']} |")
    return "\n".join(lines)


def show(records: list[dict]) -> None:
    """Print the verdicts as a plain-text table (for notebooks)."""
    for r in records:
        print(f"{r['id']:>4}  {r['figure']:<9} {r['verdict']:<33} {r['evidence']}")


# --- Sec. 6, Fig. 2 (notebook 01) ---------------------------------------------

# --- Sec. 6.1-6.2, Figs. 3-5 (notebooks 02, 03) --------------------------------

# --- Sec. 6.3, Figs. 7-9 (notebook 04) -----------------------------------------

# --- Sec. 5.2, Theorems 1-3 (notebook 05) --------------------------------------
