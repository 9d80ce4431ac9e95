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

#: Fraction of the K episodes that makes "the start" and "the end of the learning"
#: of Fig. 2: the first and last 200 of K = 2000.
FIG2_END_FRACTION = 0.1


def _as_gains(r) -> np.ndarray:
    """A LearningResult or a runs x episodes array, as an array."""
    return np.asarray(getattr(r, "gains", r), dtype=float)


def _run_means(gains: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Per-run mean gain over episodes [start, stop)."""
    return gains[:, start:stop].mean(axis=1)


def welch_diff(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """mean(a) - mean(b) and its Welch standard error sqrt(s_a²/n_a + s_b²/n_b), ddof = 1
    (one value per run in each of a, b)."""
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    return float(a.mean() - b.mean()), float(se)


def check_fig2(results_by_strategy: dict) -> list[dict]:
    """Verdicts of C1-C4 (Fig. 2, Sec. 6) from the four strategies' gains.

    ``results_by_strategy`` maps "random", "1-greedy", "egreedy", "boltzmann"
    to a LearningResult or a runs x K array of gains.  "Start" and "end" are
    the first and last K / 10 episodes (:data:`FIG2_END_FRACTION`; 200 of
    K = 2000); each run contributes its window mean; "significantly above"
    means a difference of means larger than 2 Welch standard errors over the
    runs (:func:`welch_diff`; 2 lies between the one-sided, 1.7-1.8, and the
    two-sided, 2.1-2.3, 5 % Welch t critical values for 10 runs each).  Rules, fixed from the
    paper's words before any result was seen:

    * C1 "almost 0": random's mean gain over the whole run and over the end
      are both < 0.03.
    * C2 "slow increment, achieving values of almost 0.1": 1-greedy's end
      mean is in [0.07, 0.12] and significantly above its start mean.
    * C3 "does not offer significant improvements": Boltzmann is not
      significantly above 1-greedy, neither at the end nor over the whole run.
    * C4 "the highest average gain at the end of the learning": ε-greedy has
      the highest end mean and is significantly above each other strategy;
      highest but within 2 standard errors of the runner-up is "reproduced
      under another reading" (the point estimate only); otherwise not reproduced.
    """
    g = {k: _as_gains(v) for k, v in results_by_strategy.items()}
    missing = {"random", "1-greedy", "egreedy", "boltzmann"} - set(g)
    if missing:
        raise ValueError(f"results_by_strategy: missing {', '.join(sorted(missing))}")
    K = {v.shape[1] for v in g.values()}
    if len(K) != 1 or min(v.shape[0] for v in g.values()) < 2:
        raise ValueError("results_by_strategy: every strategy needs the same episodes and >= 2 runs")
    n = max(1, int(round(FIG2_END_FRACTION * K.pop())))
    end = {k: window_stats(v, v.shape[1] - n, v.shape[1]) for k, v in g.items()}
    whole = {k: window_stats(v, 0, v.shape[1]) for k, v in g.items()}
    records = []

    # C1
    ok = whole["random"]["mean"] < 0.03 and end["random"]["mean"] < 0.03
    records.append(claim(
        "C1", {"whole_run": whole["random"], "end": end["random"], "threshold": 0.03},
        "reproduced" if ok else "not reproduced",
        f"random: mean gain {whole['random']['mean']:.3f} over all episodes, "
        f"{end['random']['mean']:.3f} at the end ({'<' if ok else 'not <'} 0.03)."))

    # C2
    gr = g["1-greedy"]
    start_g = window_stats(gr, 0, n)
    d, se = welch_diff(_run_means(gr, gr.shape[1] - n, gr.shape[1]), _run_means(gr, 0, n))
    in_band = 0.07 <= end["1-greedy"]["mean"] <= 0.12
    rising = d > 2 * se
    records.append(claim(
        "C2", {"start": start_g, "end": end["1-greedy"], "band": [0.07, 0.12],
               "rise": d, "rise_se": se},
        "reproduced" if in_band and rising else "not reproduced",
        f"1-greedy rises from {start_g['mean']:.3f} to {end['1-greedy']['mean']:.3f} "
        f"± {end['1-greedy']['std']:.3f} (rise {d:.3f}, SE {se:.3f}); "
        f"{'inside' if in_band else 'outside'} [0.07, 0.12]."))

    # C3
    gb = g["boltzmann"]
    d_end, se_end = welch_diff(_run_means(gb, gb.shape[1] - n, gb.shape[1]),
                             _run_means(gr, gr.shape[1] - n, gr.shape[1]))
    d_all, se_all = welch_diff(gb.mean(axis=1), gr.mean(axis=1))
    better = d_end > 2 * se_end or d_all > 2 * se_all
    records.append(claim(
        "C3", {"end": {"boltzmann": end["boltzmann"], "1-greedy": end["1-greedy"],
                       "diff": d_end, "diff_se": se_end},
               "whole_run": {"boltzmann": whole["boltzmann"], "1-greedy": whole["1-greedy"],
                             "diff": d_all, "diff_se": se_all}},
        "not reproduced" if better else "reproduced",
        f"Boltzmann − 1-greedy: {d_end:+.3f} (SE {se_end:.3f}) at the end, "
        f"{d_all:+.3f} (SE {se_all:.3f}) over the whole run; "
        f"{'a significant improvement' if better else 'no significant improvement'}."))

    # C4
    ends = {k: _run_means(v, v.shape[1] - n, v.shape[1]) for k, v in g.items()}
    others = [k for k in ends if k != "egreedy"]
    margins = {k: welch_diff(ends["egreedy"], ends[k]) for k in others}
    highest = all(d > 0 for d, _ in margins.values())
    significant = all(d > 2 * se for d, se in margins.values())
    verdict = ("reproduced" if highest and significant else
               "reproduced under another reading" if highest else "not reproduced")
    runner = max(others, key=lambda k: ends[k].mean())
    records.append(claim(
        "C4", {"end": end, "margin_over": {k: {"diff": d, "se": se} for k, (d, se) in margins.items()}},
        verdict,
        f"end means: ε-greedy {end['egreedy']['mean']:.3f}, best other {runner} "
        f"{end[runner]['mean']:.3f} (difference {margins[runner][0]:+.3f}, SE {margins[runner][1]:.3f})"
        + ("." if significant or not highest else "; highest, but not by 2 SE.")))
    return records


# --- Sec. 6.1-6.2, Figs. 3-5 (notebooks 02, 03) --------------------------------

# --- Sec. 6.3, Figs. 7-9 (notebook 04) -----------------------------------------

# --- Sec. 5.2, Theorems 1-3 (notebook 05) --------------------------------------
