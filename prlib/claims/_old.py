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


def run_means(rows: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Per-row (run or execution) mean over columns [start, stop), clipped to the rows' length."""
    rows = np.asarray(rows, dtype=float)
    K = rows.shape[1]
    return rows[:, min(start, K - 1):min(stop, K)].mean(axis=1)


def spread(x) -> dict:
    """Mean and (population) std over runs."""
    x = np.asarray(x, dtype=float)
    return {"mean": float(x.mean()), "std": float(x.std())}


def welch_diff(a, b) -> tuple[float, float]:
    """mean(a) - mean(b) and its Welch standard error sqrt(s_a²/n_a + s_b²/n_b), ddof = 1
    (one value per run in each of a, b)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    return float(a.mean() - b.mean()), float(se)


def window_stats(gains: np.ndarray, start: int, stop: int) -> dict:
    """Mean gain over episodes [start, stop) per run: the mean and std over runs."""
    return {"episodes": [int(start), int(stop)], **spread(run_means(gains, start, stop))}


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
    d, se = welch_diff(run_means(gr, gr.shape[1] - n, gr.shape[1]), run_means(gr, 0, n))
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
    d_end, se_end = welch_diff(run_means(gb, gb.shape[1] - n, gb.shape[1]),
                             run_means(gr, gr.shape[1] - n, gr.shape[1]))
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
    ends = {k: run_means(v, v.shape[1] - n, v.shape[1]) for k, v in g.items()}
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
#: Steps that make "the first steps" and "the last ones" of an episode in C5 (of H = 100).
C5_STEPS = 10
#: Binomial z beyond which a measured action frequency disagrees with Eq. 2 / Fig. 3.
C5_Z = 5.0
#: Episode windows of Fig. 4: "within 500 episodes" is the mean over [400, 500);
#: "at the end" the last K / 10 episodes (as Fig. 2, :data:`FIG2_END_FRACTION`).
FIG4_EARLY = (400, 500)
#: Episodes after which the past policies' W "stabilize" (C8: "after a few episodes").
C8_SETTLED = 100


def check_fig3(measured: dict, psi: float = 1.0, nu: float = 0.95) -> list[dict]:
    """Verdict of C5 (Fig. 3) from :func:`prlib.reuse.measure_pi_reuse_sources`.

    Rules, fixed from the paper's words before any result was seen:

    * the implementation is the formula: every measured action frequency
      f_a(h) lies within :data:`C5_Z` binomial sigmas of the probability that
      Eq. 2 with epsilon = 1 - psi_h gives it (psi_h + r/4 for the past
      policy's action, (1 - psi_h)^2 + r/4 for the greedy one, r/4 for the
      other two; r = psi_h (1 - psi_h));
    * "the past policy dominates the first steps": the measured past-policy
      share is above 1/2 (more than new and random together) at each of the
      first :data:`C5_STEPS` steps;
    * "only the new policy is exploited in the last ones": the measured
      new-policy share is at least 0.95 at each of the last :data:`C5_STEPS`
      steps.

    Reproduced if all three hold, otherwise not reproduced.
    """
    f = np.asarray(measured["freq"], dtype=float)
    n = int(measured["runs"])
    H = f.shape[0]
    psi_h = psi * nu ** np.arange(H)
    r = psi_h * (1 - psi_h)
    p = np.stack([psi_h + r / 4, (1 - psi_h) ** 2 + r / 4, r / 4, r / 4], axis=1)
    sd = np.sqrt(p * (1 - p) / n)
    with np.errstate(divide="ignore", invalid="ignore"):  # p = 0 or 1: f must equal p
        z = np.where(sd > 0, np.abs(f - p) / np.where(sd > 0, sd, 1.0),
                     np.where(np.isclose(f, p, rtol=0, atol=1e-12), 0.0, np.inf))
    k = min(C5_STEPS, H)
    first = np.asarray(measured["past"])[:k]
    last = np.asarray(measured["new"])[-k:]
    agree, dominates, only_new = bool(z.max() <= C5_Z), bool(first.min() > 0.5), bool(last.min() >= 0.95)
    verdict = "reproduced" if agree and dominates and only_new else "not reproduced"
    return [claim("C5", {"runs_per_step": n, "max_z": float(z.max()),
                         "past_first_steps_min": float(first.min()),
                         "new_last_steps_min": float(last.min()),
                         "past_h0": float(measured["past"][0]), "new_h_last": float(measured["new"][-1])},
                  verdict,
                  f"{n} measured episodes per step: action frequencies within {z.max():.1f} σ of "
                  f"Eq. 2 (limit {C5_Z:g}); past policy ≥ {first.min():.3f} in steps 1-{k}, "
                  f"new policy ≥ {last.min():.3f} in the last {k}.")]


def check_fig4(gains: dict, alternative: dict | None = None) -> list[dict]:
    """Verdicts of C6 and C7 (Fig. 4) from per-episode gains (runs x K) of
    PRQ-Learning with "L1", "L2", "L3" and of Q-learning with "1-greedy".
    ``alternative`` holds the same for another reading (υ = 0.05 of Sec. 6.3).

    Rules, fixed from the paper's words before any result was seen:

    * C6 "greater than 0.1 in only 500 iterations, and more than 0.25 at the
      end": for both L2 and L3, the mean over runs of the gain over episodes
      [400, 500) is > 0.1 (:data:`FIG4_EARLY`) and over the last K / 10
      episodes is > 0.25.  Both → reproduced; if not, but both hold under
      ``alternative`` → reproduced under another reading; else not reproduced.
    * C7 "similar to ... 1-greedy ... reusing the past policies is not useful,
      so it follows ... 1-greedy": with W the per-run mean gain over the K
      episodes, L1 minus 1-greedy (:func:`welch_diff`) is not below -2 SE
      ("no harm") and within ±2 SE ("like").  Both → reproduced; no harm but
      L1 significantly *above* 1-greedy → reproduced under another reading
      (the colon's reading: "like" as "no worse than"); L1 below → not reproduced.
    """
    K = np.asarray(gains["L3"]).shape[1]
    end = (K - max(1, int(round(K * FIG2_END_FRACTION))), K)
    early = (min(FIG4_EARLY[0], K - 1), min(FIG4_EARLY[1], K))  # clipped as run_means does

    def c6(g):
        m = {}
        for lib in ("L2", "L3"):
            x = np.asarray(g[lib], dtype=float)
            e, f = run_means(x, *FIG4_EARLY), run_means(x, *end)
            m[lib] = {"early": spread(e), "end": spread(f)}
        ok = all(m[lib]["early"]["mean"] > 0.1 and m[lib]["end"]["mean"] > 0.25 for lib in m)
        return m, ok

    m6, ok6 = c6(gains)
    alt_ok = None
    if alternative is not None and all(k in alternative for k in ("L2", "L3")):
        m6_alt, alt_ok = c6(alternative)
        m6["alternative"] = m6_alt
    v6 = ("reproduced" if ok6 else "reproduced under another reading" if alt_ok
          else "not reproduced")
    ev6 = "; ".join(f"{lib}: {m6[lib]['early']['mean']:.3f} in episodes {early[0]}-{early[1]}, "
                    f"{m6[lib]['end']['mean']:.3f} in the last {end[1] - end[0]}" for lib in ("L2", "L3"))
    if alt_ok is not None and not ok6:
        ev6 += f" (other reading: {'holds' if alt_ok else 'fails too'})"
    records = [claim("C6", m6, v6, ev6 + " (needed > 0.1 and > 0.25).")]

    l1 = np.asarray(gains["L1"], dtype=float).mean(axis=1)
    g1 = np.asarray(gains["1-greedy"], dtype=float).mean(axis=1)
    d, se = welch_diff(l1, g1)
    e1, eg = run_means(np.asarray(gains["L1"], float), *end), run_means(np.asarray(gains["1-greedy"], float), *end)
    no_harm, like = d >= -2 * se, abs(d) <= 2 * se
    v7 = ("reproduced" if no_harm and like else "reproduced under another reading" if no_harm
          else "not reproduced")
    records.append(claim(
        "C7", {"W_L1": spread(l1), "W_1greedy": spread(g1), "diff": d, "se": se,
               "end_L1": spread(e1), "end_1greedy": spread(eg)}, v7,
        f"gain over all {K} episodes: L1 {l1.mean():.3f} vs 1-greedy {g1.mean():.3f} "
        f"(difference {d:+.3f}, SE {se:.3f}); last {end[1] - end[0]}: {e1.mean():.3f} vs {eg.mean():.3f}"
        + ("" if like else "; L1 is significantly above 1-greedy: no harm, but not 'like' it"
           if no_harm else "; L1 is significantly below 1-greedy")))
    return records


def check_fig5(W_trace: np.ndarray, P_trace: np.ndarray, greedy_gain: dict | None = None) -> list[dict]:
    """Verdicts of C8 and C9 (Fig. 5) from PRQ-Learning with L3 = {Π₂, Π₃, Π₄, Π₅}:
    ``W_trace``/``P_trace`` (runs x K x 5, index 0 Π_Ω, then Π₂, Π₃, Π₄, Π₅)
    and optionally ``greedy_gain`` {episode: per-run greedy gain of Q}.
    Curves are means over runs.

    Rules, fixed from the paper's words before any result was seen:

    * C8 (a) "W₂, W₃, W₄ stabilize below 0.05": each mean W stays < 0.05 at
      every episode from :data:`C8_SETTLED` on; (b) "W₅ increases up to
      0.15": its final mean W is in [0.10, 0.20]; (c) "W_Ω ... higher than 0.3
      by iteration 500": Table 2's W_0 after episode 500 is > 0.3.  All three
      → reproduced; (a), (b) and, instead of (c), the greedy gain of the Q of
      episode 500 > 0.3 → reproduced under another reading (W_Ω as "the
      average reward received when following Π_Ω greedily", Sec. 4.3); else
      not reproduced.
    * C9 (a) "all the past policies have the same probability (0.2)": P of
      episode 1 is 0.2 for all five; (b) "the probability of Π₅ grows": its
      largest mean P is ≥ 0.3; (c) "for the other past policies ... down to
      0": their final mean P < 0.01; (d) "after 400 iterations, [P(Π_Ω)'s]
      bigger than the rest": the episode after which mean P(Π_Ω) stays the
      largest is within 400 ± 200; (e) "achieves the value of 1": final mean
      P(Π_Ω) > 0.99.  All five → reproduced, else not reproduced.
    """
    W = np.asarray(W_trace, dtype=float).mean(axis=0)
    P = np.asarray(P_trace, dtype=float).mean(axis=0)
    K = W.shape[0]
    k500 = min(500, K) - 1
    settled = W[min(C8_SETTLED, K - 1):, 1:4].max(axis=0)
    a, b, c = bool(settled.max() < 0.05), bool(0.10 <= W[-1, 4] <= 0.20), bool(W[k500, 0] > 0.3)
    m8 = {"W_234_max_after_settled": settled, "W5_final": W[-1, 4], "W5_max": W[:, 4].max(),
          "W_omega_500": W[k500, 0], "W_omega_final": W[-1, 0]}
    g = None
    if greedy_gain and 500 in greedy_gain:
        g = np.asarray(greedy_gain[500], dtype=float)
        m8["greedy_gain_500"] = spread(g)
    v8 = ("reproduced" if a and b and c else
          "reproduced under another reading" if a and b and g is not None and g.mean() > 0.3
          else "not reproduced")
    ev8 = (f"W₂, W₃, W₄ ≤ {settled.max():.3f} after episode {C8_SETTLED}; W₅ ends at {W[-1, 4]:.3f}; "
           f"Table 2's W_Ω at episode 500 = {W[k500, 0]:.3f}")
    if g is not None:
        ev8 += f", greedy gain of Q at episode 500 = {g.mean():.3f} ± {g.std():.3f}"
    records = [claim("C8", m8, v8, ev8 + ".")]

    # The first episode from which P(Π_Ω) is the largest for good.
    not_top = np.nonzero(P[:, 0] < P[:, 1:].max(axis=1))[0]
    cross = int(not_top[-1] + 2) if len(not_top) else 1  # 1-based episode
    reached = int((np.asarray(P_trace)[:, -1, 0] > 0.99).sum())  # evidence only, not a rule
    ok = {"start_0.2": bool(np.allclose(P[0], 0.2, atol=1e-12)),
          "P5_grows": bool(P[:, 4].max() >= 0.3),
          "others_to_0": bool(P[-1, 1:4].max() < 0.01),
          "omega_largest_about_400": bool(200 <= cross <= 600),
          "omega_reaches_1": bool(P[-1, 0] > 0.99)}
    records.append(claim(
        "C9", {"P_first": P[0], "P5_max": P[:, 4].max(), "P5_argmax_episode": int(P[:, 4].argmax() + 1),
               "P_234_final_max": P[-1, 1:4].max(), "omega_largest_from": cross,
               "P_omega_final": P[-1, 0], "runs_P_omega_final_above_0.99": reached, "checks": ok},
        "reproduced" if all(ok.values()) else "not reproduced",
        f"P starts at {P[0].min():.3f}-{P[0].max():.3f}; P(Π₅) peaks at {P[:, 4].max():.3f} "
        f"(episode {P[:, 4].argmax() + 1}); P(Π₂,₃,₄) end ≤ {P[-1, 1:4].max():.4f}; "
        f"P(Π_Ω) the largest from episode {cross} on and ends at {P[-1, 0]:.4f} "
        f"(above 0.99 in {reached} of {len(P_trace)} runs)"
        + ("." if all(ok.values()) else f"; failed: {', '.join(k for k, v in ok.items() if not v)}.")))
    return records


# --- Sec. 6.3, Figs. 7-9 (notebook 04) -----------------------------------------
#: Tasks that make "the start" and "the end" of a sequence of Fig. 9 (the first / last 10 of 50).
FIG9_WINDOW = 10
#: z of "no significant differences" among the four deltas of C12: two-sided 5 % with a
#: Bonferroni correction for their 6 pairs.
C12_Z = 2.64


def _final_sizes(result: dict, delta: float) -> np.ndarray:
    """Final library size of each execution at ``delta`` (a run_plpr result)."""
    d = int(np.nonzero(np.isclose(result["deltas"], delta))[0][0])
    return np.asarray(result["lib_size"])[d, :, -1].astype(float)


def _gain_rows(result: dict, delta: float) -> np.ndarray:
    """Gain of each execution's tasks in performance order (executions x tasks)."""
    d = int(np.nonzero(np.isclose(result["deltas"], delta))[0][0])
    return np.asarray(result["gain"])[d]


def _verdict(passed: dict) -> tuple[str, str | None]:
    """``passed`` maps reading labels to booleans, the default reading first."""
    labels = list(passed)
    if passed[labels[0]]:
        return "reproduced", labels[0]
    alt = [k for k in labels[1:] if passed[k]]
    return ("reproduced under another reading", ", ".join(alt)) if alt else ("not reproduced", None)


def check_plpr(readings: dict, scratch: dict, rooms: dict, shown_execution: int = 0) -> list[dict]:
    """Verdicts of C10-C13 (Sec. 6.3, Figs. 7-9).

    ``readings`` maps a label to a :func:`prlib.library.run_plpr` result; the
    first is the default reading (W_Omega = Table 2's W_0, nu = 0.95), the
    others the alternative readings of NOTES.md (W_Omega greedy, nu = 0.05).
    ``scratch`` is :func:`prlib.library.run_scratch`'s result; ``rooms`` maps
    the same labels to the delta = 0.25 core-policies per room (executions x
    rooms, :func:`prlib.library.library_rooms`).  Every rule is applied to each
    reading: the default passing is "reproduced", only an alternative passing
    is "reproduced under another reading" (named), none "not reproduced".
    "Start"/"end" of a sequence: its first/last :data:`FIG9_WINDOW` tasks; each
    execution contributes one value.  Rules, fixed from the paper's words
    before the alternative readings were run:

    * C10: (a) delta = 0 ends with 1 policy in every execution ("only 1 policy
      is stored"); (b) delta = 0.25's mean final size is in [11, 17] ("around
      14", "very close to" 15 rooms: 14 +- 3); (c) the mean final size rises
      strictly with delta; (d) delta = 1's mean final size is >= 45 of 50
      ("almost all the learned policies").
    * C11: with delta = 0.25 the mean number, over executions, of rooms holding
      exactly one core-policy is > 7.5 ("most of the" 15 rooms: more than
      half); the shown execution's counts are reported.
    * C12: (a) for each delta in {0.25, 0.5, 0.75, 1} the end mean is > 0.2 and
      above the start mean ("increases up to more than 0.2"); (b) no pair of
      them differs by more than :data:`C12_Z` Welch standard errors ("no
      significant differences", Bonferroni over 6 pairs); (c) delta = 0's end
      mean is in [0.13, 0.19] ("stays low, around 0.16").
    * C13: (a) each from-scratch strategy's mean gain per task (all 50
      positions: their order does not matter) is in [0.09, 0.15]
      ("stabilizes around 0.12 for all the strategies"); (b) PLPR's level (the
      mean end mean over delta in {0.25 .. 1}) is >= 1.7 times each
      strategy's ("an increment of almost a 100%"); (c) delta = 0's end mean
      is above each strategy's mean by > 2 Welch standard errors ("also
      obtains improved results").  Strategy sets: all four (default), or
      without random (another reading: the paper's own Fig. 2, claim C1, has
      random at almost 0, so Fig. 9b's "all the strategies" at 0.12 cannot
      include it).
    """
    labels = list(readings)
    n = FIG9_WINDOW
    records = []

    # C10
    meas, passed, ev = {}, {}, {}
    for lab, r in readings.items():
        sizes = {float(d): _final_sizes(r, d) for d in r["deltas"]}
        means = [sizes[d].mean() for d in sorted(sizes)]
        parts = {"delta0_one": bool(np.all(sizes[0.0] == 1)),
                 "delta025_about_14": bool(11 <= sizes[0.25].mean() <= 17),
                 "grows_with_delta": bool(np.all(np.diff(means) > 0)),
                 "delta1_almost_all": bool(sizes[1.0].mean() >= 45)}
        meas[lab] = {"final_size": {str(d): spread(s) for d, s in sizes.items()}, "parts": parts}
        passed[lab] = all(parts.values())
        ev[lab] = ("final sizes " + ", ".join(f"δ={d:g}: {s.mean():.1f}±{s.std():.1f}"
                                              for d, s in sizes.items())
                   + ("" if passed[lab] else
                      " (fails: " + ", ".join(k for k, v in parts.items() if not v) + ")"))
    verdict, which = _verdict(passed)
    records.append(claim("C10", {"rule": "δ=0 all 1; δ=0.25 mean in [11,17]; strictly rising; "
                                         "δ=1 mean ≥ 45", **meas}, verdict,
                         "; ".join(f"[{k}] {v}" for k, v in ev.items())
                         + (f". Passes under: {which}." if which else ".")))

    # C11
    meas, passed, ev = {}, {}, {}
    for lab in labels:
        c = np.asarray(rooms[lab])
        one, none, several = (c == 1).sum(1), (c == 0).sum(1), (c >= 2).sum(1)
        s = shown_execution
        meas[lab] = {"rooms": int(c.shape[1]), "exactly_one": spread(one), "none": spread(none),
                     "several": spread(several),
                     "shown_execution": {"execution": s, "exactly_one": int(one[s]),
                                         "none": int(none[s]), "several": int(several[s]),
                                         "library_size": int(c[s].sum())}}
        passed[lab] = bool(one.mean() > 7.5)
        ev[lab] = (f"rooms with exactly one core-policy {one.mean():.1f}±{one.std():.1f} of "
                   f"{c.shape[1]} (none {none.mean():.1f}, several {several.mean():.1f}); "
                   f"execution {s}: {one[s]} one, {none[s]} none, {several[s]} several")
    verdict, which = _verdict(passed)
    records.append(claim("C11", {"rule": "mean rooms with exactly one core-policy > 7.5", **meas},
                         verdict, "; ".join(f"[{k}] {v}" for k, v in ev.items())
                         + (f". Passes under: {which}." if which else ".")))

    # C12
    high = (0.25, 0.5, 0.75, 1.0)
    meas, passed, ev = {}, {}, {}
    for lab, r in readings.items():
        end = {d: run_means(_gain_rows(r, d), -n + _gain_rows(r, d).shape[1],
                                _gain_rows(r, d).shape[1]) for d in (0.0,) + high}
        start = {d: run_means(_gain_rows(r, d), 0, n) for d in high}
        pairs = {f"{a:g}-{b:g}": welch_diff(end[a], end[b])
                 for i, a in enumerate(high) for b in high[i + 1:]}
        parts = {"above_0.2_and_rising": all(end[d].mean() > 0.2 and end[d].mean() > start[d].mean()
                                             for d in high),
                 "no_significant_difference": all(abs(dd) <= C12_Z * se for dd, se in pairs.values()),
                 "delta0_around_0.16": bool(0.13 <= end[0.0].mean() <= 0.19)}
        meas[lab] = {"end": {str(d): spread(v) for d, v in end.items()},
                     "start": {str(d): spread(v) for d, v in start.items()},
                     "pairs": {k: {"diff": dd, "se": se} for k, (dd, se) in pairs.items()},
                     "parts": parts}
        passed[lab] = all(parts.values())
        worst = max(pairs, key=lambda k: abs(pairs[k][0]) / max(pairs[k][1], 1e-12))
        ev[lab] = ("end gain " + ", ".join(f"δ={d:g}: {v.mean():.3f}±{v.std():.3f}"
                                           for d, v in end.items())
                   + f"; largest pair {worst}: {pairs[worst][0]:+.3f} (SE {pairs[worst][1]:.3f})"
                   + ("" if passed[lab] else
                      " (fails: " + ", ".join(k for k, v in parts.items() if not v) + ")"))
    verdict, which = _verdict(passed)
    records.append(claim("C12", {"rule": "end (last 10 tasks) > 0.2 and > start for δ ≥ 0.25; "
                                         f"no pair differs by > {C12_Z} SE; δ=0 end in [0.13, 0.19]",
                                 **meas}, verdict,
                         "; ".join(f"[{k}] {v}" for k, v in ev.items())
                         + (f". Passes under: {which}." if which else ".")))

    # C13
    names = [str(s) for s in scratch["strategies"]]
    level = {s: np.asarray(scratch["gain"])[i].mean(axis=1) for i, s in enumerate(names)}
    sets = {"all strategies": names, "without random": [s for s in names if s != "random"]}
    meas = {"scratch": {s: spread(v) for s, v in level.items()}}
    passed, ev = {}, {}
    for lab, r in readings.items():
        K = r["gain"].shape[-1]
        plpr_level = float(np.mean([run_means(_gain_rows(r, d), K - n, K).mean() for d in high]))
        end0 = run_means(_gain_rows(r, 0.0), K - n, K)
        for set_name, ss in sets.items():
            key = f"{lab} / {set_name}"
            ratio = {s: plpr_level / level[s].mean() for s in ss}
            beat = {s: welch_diff(end0, level[s]) for s in ss}
            parts = {"scratch_around_0.12": all(0.09 <= level[s].mean() <= 0.15 for s in ss),
                     "plpr_nearly_doubles": all(v >= 1.7 for v in ratio.values()),
                     "delta0_beats_scratch": all(dd > 2 * se for dd, se in beat.values())}
            meas[key] = {"plpr_level": plpr_level, "delta0_end": spread(end0), "ratio": ratio,
                         "delta0_minus_scratch": {s: {"diff": dd, "se": se} for s, (dd, se) in beat.items()},
                         "parts": parts}
            passed[key] = all(parts.values())
            if set_name == "all strategies":
                ev[lab] = (f"PLPR end level {plpr_level:.3f}, δ=0 end {end0.mean():.3f}; ratio to "
                           + ", ".join(f"{s} {v:.2f}" for s, v in ratio.items())
                           + "; δ=0 − " + ", ".join(f"{s} {dd:+.3f} (SE {se:.3f})"
                                                    for s, (dd, se) in beat.items()))
    verdict, which = _verdict(passed)
    fails = {k: [p for p, v in meas[k]["parts"].items() if not v] for k in passed}
    records.append(claim("C13", {"rule": "scratch mean in [0.09, 0.15]; PLPR end level ≥ 1.7× each; "
                                         "δ=0 end > each by 2 SE", **meas}, verdict,
                         "from scratch: " + ", ".join(f"{s} {v.mean():.3f}±{v.std():.3f}"
                                                      for s, v in level.items())
                         + "; " + "; ".join(f"[{k}] {v}" for k, v in ev.items())
                         + (f". Passes under: {which}." if which else
                            ". Fails: " + "; ".join(f"[{k}] {', '.join(v)}" for k, v in fails.items()) + ".")))
    return records


# --- Sec. 5.2, Theorems 1-3 (notebook 05) --------------------------------------

#: Tolerances of the Theorem 1-3 checks, fixed from the paper's words before any result:
#: "confidence of 1" and "symmetric" are read as within 5 %; a bound "holds" on a
#: task distribution when it holds for at least 95 % of the (task, execution) runs.
THEORY_TOL = 0.05


def check_theorems_1_2(per_delta: dict) -> dict:
    """Verdict of C14 (Theorems 1-2) from the measurements of notebook 05.

    ``per_delta`` maps each delta to a dict with ``conditions``
    (:func:`prlib.theory.theorem1_conditions`), ``basis_fraction`` (share of
    the executions whose final library is a delta-Basis-Library, Definition 8,
    violations counted only beyond 2 standard errors) and ``theorem2`` (for
    each reading of eta, "strict" = the minimum over executions and "median":
    a dict with ``eta``, ``level`` = 2 eta delta and ``basis_fraction`` at that
    level, None when 2 eta delta leaves [0, 1]; reported only).
    Rule, fixed before any result was seen:

    * the premises hold at a delta if conditions (i) (every execution
      properly executed: eta >= 0.95 and W_Pi >= 0.95 W*) and (ii) (delta-
      similarity symmetric: at most 5 % of the similar pairs one way only,
      a direction counted as (not) similar only beyond 2 standard errors, as
      Definition 8) hold; (iii) (infinitely many tasks) can never hold and is
      reported only;
    * the result holds at a delta if every execution's final library is a
      delta-Basis-Library;
    * "reproduced" if the premises hold at some delta and the result holds at
      every such delta; "not reproduced" if the premises hold somewhere and the
      result fails there; if the premises hold nowhere the theorem is not
      tested by this domain: "reproduced under another reading" if the result
      holds at every delta anyway, else "not reproduced" (premises and result
      both fail; the evidence says by how much).
    """
    premises = {d: v["conditions"]["i"]["holds"] and v["conditions"]["ii"]["holds"]
                for d, v in per_delta.items()}
    result = {d: v["basis_fraction"] == 1.0 for d, v in per_delta.items()}
    tested = [d for d, ok in premises.items() if ok]
    if tested:
        verdict = "reproduced" if all(result[d] for d in tested) else "not reproduced"
    else:
        verdict = "reproduced under another reading" if all(result.values()) else "not reproduced"

    def t2s(reading, t):
        head = f"{reading} η = {t['eta']:.2f}: 2ηδ = {t['level']:.2f}"
        return (head + " > 1, outside Definition 6" if t["basis_fraction"] is None
                else head + f"-basis in {100 * t['basis_fraction']:.0f} %")

    parts = []
    for d, v in per_delta.items():
        c = v["conditions"]
        i, ii = c["i"], c["ii"]
        exact = (f" (an exact estimator would reach η ≥ 0.95 in {100 * i['exact_pass']:.0f} % "
                 f"from the reference values' noise alone)" if "exact_pass" in i else "")
        raw = (f" (point estimates: {100 * ii['one_way_fraction_raw']:.0f} %)"
               if "one_way_fraction_raw" in ii else "")
        t2 = v["theorem2"]
        t2txt = "; ".join(t2s(r, t2[r]) for r in ("strict", "median") if r in t2)
        parts.append(
            f"δ = {d:g}: (i) η median {i['eta_median']:.2f}, min {i['eta_min']:.2f}, "
            f"W_Π/W* median {i['optimal_median']:.2f}, properly executed "
            f"{100 * i['fraction_proper']:.0f} %{exact}; (ii) one-way similar pairs beyond noise "
            f"{100 * ii['one_way_fraction']:.0f} %{raw}; (iii) {c['iii']['added_last']:.1f} policies "
            f"added over the last {c['iii']['last']} tasks; δ-basis in "
            f"{100 * v['basis_fraction']:.0f} % of executions; Theorem 2: {t2txt}")
    head = ("premises hold at δ = " + ", ".join(f"{d:g}" for d in tested) if tested else
            "the premises hold at no δ (the theorem is not tested by this domain)")
    return claim("C14", {str(d): v for d, v in per_delta.items()}, verdict,
                 head + ". " + "; ".join(parts) + ".")


def check_theorem3(per_delta: dict) -> dict:
    """Verdict of C15 (Theorem 3, Eq. 8) from held-out tasks.

    ``per_delta`` maps each delta to a dict with ``fraction`` (share of the
    held-out PRQ-Learning runs with W_Omega > eta delta W*_Omega, eta that
    run's measured confidence; a run whose eta is not measurable counts as a
    failure), ``fraction_eta1`` (the same with eta = 1),
    ``premise`` (the final libraries are delta-Basis-Libraries in every
    execution and PRQ-Learning is properly executed, as for C14), and
    ``eta_median``; ``eta_below_half`` and ``fraction_eta_at_least_half``
    (reported only: a bound with eta < 0.5 is nearly free to pass).  Rule,
    fixed before any result was seen: the bound holds at a delta if
    ``fraction`` >= 0.95; "reproduced" if it holds at every
    delta and so does the premise; "reproduced under another reading" if it
    holds at every delta although the premise fails somewhere (Eq. 8 is
    observed outside the theorem's conditions); "not reproduced" if the bound
    fails at some delta.
    """
    holds = {d: v["fraction"] >= 1 - THEORY_TOL for d, v in per_delta.items()}
    if not all(holds.values()):
        verdict = "not reproduced"
    elif all(v["premise"] for v in per_delta.values()):
        verdict = "reproduced"
    else:
        verdict = "reproduced under another reading"

    def weak(v):
        if "eta_below_half" not in v:
            return ""
        s = f"; η < 0.5 or not measurable in {100 * v['eta_below_half']:.0f} % of the runs"
        if v.get("fraction_eta_at_least_half") is not None:
            s += f", W_Ω > ηδW* in {100 * v['fraction_eta_at_least_half']:.0f} % of the others"
        return s

    parts = [f"δ = {d:g}: W_Ω > ηδW* in {100 * v['fraction']:.0f} % (η median {v['eta_median']:.2f}"
             f"{weak(v)}), > δW* (η = 1) in {100 * v['fraction_eta1']:.0f} %, premise "
             f"{'holds' if v['premise'] else 'fails'}" for d, v in per_delta.items()]
    return claim("C15", {str(d): v for d, v in per_delta.items()}, verdict, "; ".join(parts) + ".")
