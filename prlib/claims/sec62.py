"""Claims C6-C9 (Sec. 6.2, Figs. 4, 5): PRQ-Learning on Omega with the libraries
L1 = {Π₂, Π₃, Π₄}, L2 = {Π₁, .., Π₄} and L3 = {Π₂, .., Π₅}.

The evidence is :mod:`prlib.experiments.sec62_prq`.  Curves are means over the
runs; each run contributes its window mean; "significantly" is a difference of
means beyond :data:`prlib.claims.rules.Z` Welch standard errors.  C8 and C9
turn on W_Omega, which Table 2 defines as the running mean of every episode
that chose Pi_Omega and Sec. 4.3 as the gain of following Pi_Omega greedily:
their rules are applied to the run under its own reading and to a real
PRQ-Learning run under the other (``cfg.flip("w_omega")``), side by side.
The rules and their thresholds were fixed from the paper's words (Sec. 6.2)
before any PRQ result was seen; the second PRQ run (the other W_Omega inside
Eq. 4) was added later, when every reading was applied to every claim it can
affect, and it can only add a way for C8 and C9 to pass, not remove one.
"""
from __future__ import annotations

import numpy as np

from . import claim
from ..results import end_window
from .rules import Z, judge, mean_se, run_means, spread, welch_diff

#: "Greater than 0.1 in only 500 iterations": the mean gain of episodes 401-500.
FIG4_EARLY = (400, 500)
#: C6's thresholds: > 0.1 by episode 500, > 0.25 at the end.
C6_EARLY, C6_END = 0.1, 0.25
#: C8: the episodes after which the past policies' W have "stabilized" ("after a few episodes").
C8_SETTLED = 100
#: C8: W₂, W₃, W₄ "below 0.05"; W₅ "up to 0.15" read as [0.10, 0.20]; W_Omega "higher than 0.3
#: by iteration 500".
C8_LOW, C8_W5, C8_OMEGA = 0.05, (0.10, 0.20), 0.3
#: C9: P(Π₅) "grows" to a peak of at least this; the others go "down to 0" (below this);
#: P(Pi_Omega) "after 400 iterations, its bigger than the rest" (from an episode in this range)
#: and "achieves the value of 1" (above this).
C9_P5, C9_ZERO, C9_CROSS, C9_ONE = 0.3, 0.01, (200, 600), 0.99


def labels(cfg) -> tuple[str, str]:
    """The two readings C8 and C9 are judged under: the run's own, then the other W_Omega."""
    return cfg.readings.name, cfg.flip("w_omega").readings.name


def _early_end(g):
    K = g.shape[1]
    return run_means(g, *FIG4_EARLY), run_means(g, *end_window(K))


# ------------------------------------------------------------------ Fig. 4
def c6(res, label: str = "default") -> dict:
    """C6 "when reusing Π₁ and Π₅, the average gain is greater than 0.1 in only 500
    iterations, and more than 0.25 at the end": for L2 (which holds Π₁) and L3 (which holds
    Π₅), the mean gain over episodes 401-500 is above 0.1 and over the last K/10 episodes
    above 0.25 (means over runs of each run's window mean).  Judged under the run's own
    reading only (upsilon = 0.95 of Sec. 6.1): Fig. 4's sensitivity panel with upsilon =
    ``nu_alt`` is shown beside it, and is not a reading of this claim."""
    parts, meas = {}, {}
    for lib in ("L2", "L3"):
        e, f = _early_end(res.of(lib))
        parts[f"{lib} > {C6_EARLY:g} by episode 500"] = bool(e.mean() > C6_EARLY)
        parts[f"{lib} > {C6_END:g} at the end"] = bool(f.mean() > C6_END)
        meas[lib] = {"early": spread(e), "end": spread(f)}
    verdict, passed, note = judge({label: parts})
    ev = "; ".join(f"{lib}: {meas[lib]['early']['mean']:.3f} in episodes {FIG4_EARLY[0] + 1}-"
                   f"{FIG4_EARLY[1]}, {meas[lib]['end']['mean']:.3f} at the end" for lib in meas)
    return claim("C6", meas, verdict, ev + (f"; {note}." if note else "."),
                 ours=", ".join(f"{lib} {meas[lib]['early']['mean']:.2f} / {meas[lib]['end']['mean']:.2f}"
                                for lib in meas), readings=passed)


def c7(res, scratch) -> dict:
    """C7 "when no similar policy is available, the learning curve is similar to the
    results obtained when learning from scratch with the 1-greedy strategy … reusing the
    past policies is not useful, so it follows the best strategy available": with each
    run's mean gain over all K episodes, L1 minus 1-greedy from scratch (Fig. 2's runs) is
    not below -2 Welch SE ("no harm") and within ±2 SE ("like").  Two readings of the
    words: "like" as within 2 SE (both parts), or as "no harm" alone (the colon's reading:
    reuse is no worse than 1-greedy)."""
    l1, g1 = res.of("L1").mean(axis=1), scratch.of("1-greedy").mean(axis=1)
    d, se = welch_diff(l1, g1)
    K = res.of("L1").shape[1]
    e1 = run_means(res.of("L1"), *end_window(K))
    eg = run_means(scratch.of("1-greedy"), *end_window(scratch.of("1-greedy").shape[1]))
    no_harm, like = bool(d >= -Z * se), bool(abs(d) <= Z * se)
    verdict, passed, note = judge({"like (within 2 SE)": {"no harm": no_harm, "like": like},
                                   "no harm (not below by 2 SE)": {"no harm": no_harm}})
    return claim("C7", {"W_L1": spread(l1), "W_1greedy": spread(g1), "diff": d, "se": se,
                        "end_L1": spread(e1), "end_1greedy": spread(eg)}, verdict,
                 f"gain over all {K} episodes: L1 {l1.mean():.3f} vs 1-greedy {g1.mean():.3f} "
                 f"(difference {d:+.3f}, SE {se:.3f}); at the end {e1.mean():.3f} vs {eg.mean():.3f}"
                 + (f"; {note}." if note else "."),
                 ours=f"L1 − 1-greedy {d:+.3f} (SE {se:.3f})", readings=passed)


# ------------------------------------------------------------------ Fig. 5
def _c8_parts(res) -> tuple[dict, dict]:
    W, _ = res.traces("L3")
    W = W.mean(axis=0)  # K x 5: Π_Ω, Π₂, Π₃, Π₄, Π₅
    K = W.shape[0]
    k500 = min(500, K) - 1
    settled = W[min(C8_SETTLED, K - 1):, 1:4].max(axis=0)
    parts = {f"W₂, W₃, W₄ < {C8_LOW:g} after episode {C8_SETTLED}": bool(settled.max() < C8_LOW),
             f"final W₅ in [{C8_W5[0]:g}, {C8_W5[1]:g}]": bool(C8_W5[0] <= W[-1, 4] <= C8_W5[1]),
             f"W_Ω > {C8_OMEGA:g} after episode 500": bool(W[k500, 0] > C8_OMEGA)}
    return parts, {"W_234_max_after_settled": settled, "W5_final": W[-1, 4], "W5_max": W[:, 4].max(),
                   "W_omega_500": W[k500, 0], "W_omega_final": W[-1, 0], "parts": parts}


def c8(own, flipped, labels=("default", "w_omega=greedy"), checkpoints=None) -> dict:
    """C8 "after a few episodes, W₂, W₃ and W₄ stabilize below 0.05. However, W₅ increases up
    to 0.15 … W_Ω … achieving a value higher than 0.3 by iteration 500" (L3; mean W over
    runs): (a) W₂, W₃, W₄ stay below 0.05 at every episode after the first 100; (b) the
    final W₅ is in [0.10, 0.20]; (c) W_Ω after episode 500 is above 0.3.  Three readings
    of W_Ω: the run's own W_0 trace (Table 2's running mean by default); W_Ω as Sec. 4.3
    defines it, the gain of following Π_Ω greedily, measured on the same run by the greedy
    evaluation of its Q at episode 500 (``checkpoints[0]``; part (c) then reads that
    gain); and the PRQ run under the other reading (``flipped``), with its own W_0 in
    Eq. 4 and in (c)."""
    meas, parts = {}, {}
    for lab, res in zip(labels, (own, flipped)):
        parts[lab], meas[lab] = _c8_parts(res)
    if checkpoints is not None:
        for lab, ck in zip(labels, checkpoints):
            hit = np.nonzero(np.asarray(ck.episodes) == 500)[0]
            if len(hit):
                meas[lab]["greedy_gain_500"] = spread(ck.gain[hit[0]])
    g = meas[labels[0]].get("greedy_gain_500")
    if g is not None:
        own_parts = dict(parts[labels[0]])
        own_parts.pop(f"W_Ω > {C8_OMEGA:g} after episode 500")
        own_parts[f"greedy gain of Π_Ω > {C8_OMEGA:g} at episode 500"] = g["mean"] > C8_OMEGA
        parts = {labels[0]: parts[labels[0]], f"{labels[0]}, W_Ω as the greedy gain": own_parts,
                 labels[1]: parts[labels[1]]}
    verdict, passed, note = judge(parts)
    ev = "; ".join(f"[{lab}] W₂, W₃, W₄ ≤ {m['W_234_max_after_settled'].max():.3f} after episode "
                   f"{C8_SETTLED}, W₅ ends at {m['W5_final']:.3f}, W_Ω at episode 500 = "
                   f"{m['W_omega_500']:.3f}" + (f" (greedy gain of Π_Ω: {m['greedy_gain_500']['mean']:.3f})"
                                                if "greedy_gain_500" in m else "")
                   for lab, m in meas.items())
    o = meas[labels[0]]
    return claim("C8", meas, verdict, ev + (f"; {note}." if note else "."),
                 ours=f"W₂₋₄ ≤ {o['W_234_max_after_settled'].max():.3f}, W₅ {o['W5_final']:.3f}, "
                      f"W_Ω(500) " + " / ".join(f"{meas[lab]['W_omega_500']:.3f}" for lab in labels)
                      + (f", greedy gain {g['mean']:.3f}" if g is not None else ""),
                 readings=passed)


def omega_largest_from(P: np.ndarray) -> int:
    """The (1-based) episode from which mean P(Pi_Omega) stays the largest: one after the
    last episode in which some past policy's P is above it (1 if none ever is)."""
    not_top = np.nonzero(P[:, 0] < P[:, 1:].max(axis=1))[0]
    return int(not_top[-1] + 2) if len(not_top) else 1


def _c9_parts(res) -> tuple[dict, dict]:
    _, Pr = res.traces("L3")
    P = Pr.mean(axis=0)
    cross = omega_largest_from(P)
    parts = {"all 0.2 in episode 1": bool(np.allclose(P[0], 0.2, rtol=0, atol=1e-12)),
             f"P(Π₅) peaks ≥ {C9_P5:g}": bool(P[:, 4].max() >= C9_P5),
             f"final P(Π₂,₃,₄) < {C9_ZERO:g}": bool(P[-1, 1:4].max() < C9_ZERO),
             f"P(Π_Ω) largest from an episode in [{C9_CROSS[0]}, {C9_CROSS[1]}]":
                 bool(C9_CROSS[0] <= cross <= C9_CROSS[1]),
             f"final P(Π_Ω) > {C9_ONE:g}": bool(P[-1, 0] > C9_ONE)}
    return parts, {"P_first": P[0], "P5_max": P[:, 4].max(), "P5_argmax_episode": int(P[:, 4].argmax() + 1),
                   "P_234_final_max": P[-1, 1:4].max(), "omega_largest_from": cross,
                   "P_omega_final": P[-1, 0], "runs_P_omega_final_above_0.99": int((Pr[:, -1, 0] > C9_ONE).sum()),
                   "runs": int(Pr.shape[0]), "parts": parts}


def c9(own, flipped, labels=("default", "w_omega=greedy")) -> dict:
    """C9 "all the past policies have the same probability of being chosen (0.2) … the
    probability of Π₅ grows. For the other past policies, the probability decreases down to
    0 … after 400 iterations, [Pi_Omega's is] bigger than the rest … it achieves the value of
    1" (L3; mean P over runs): (a) every P is 0.2 in episode 1; (b) P(Π₅) peaks at 0.3 or
    more; (c) the final P of Π₂, Π₃, Π₄ are below 0.01; (d) P(Π_Ω) is the largest from an
    episode in [200, 600] on; (e) the final P(Π_Ω) is above 0.99.  Judged under both
    readings of W_Omega, as C8."""
    meas, parts = {}, {}
    for lab, res in zip(labels, (own, flipped)):
        parts[lab], meas[lab] = _c9_parts(res)
    verdict, passed, note = judge(parts)
    ev = "; ".join(f"[{lab}] P(Π₅) peaks at {m['P5_max']:.3f} (episode {m['P5_argmax_episode']}), "
                   f"P(Π₂,₃,₄) end ≤ {m['P_234_final_max']:.4f}, P(Π_Ω) the largest from episode "
                   f"{m['omega_largest_from']} and ends at {m['P_omega_final']:.4f} (above 0.99 in "
                   f"{m['runs_P_omega_final_above_0.99']} of {m['runs']} runs)" for lab, m in meas.items())
    o = meas[labels[0]]
    return claim("C9", meas, verdict, ev + (f"; {note}." if note else "."),
                 ours=f"P(Π_Ω) largest from {o['omega_largest_from']}, ends {o['P_omega_final']:.3f}",
                 readings=passed)


def check_fig4(res, scratch, cfg) -> list[dict]:
    """C6, C7 from :func:`prlib.experiments.sec62_prq.prq` and notebook 01's baselines."""
    if res.gains.shape[1] < 2:
        raise ValueError("res: the verdicts need at least 2 runs per library")
    return [c6(res, cfg.readings.name), c7(res, scratch)]


def check_fig5(own, flipped, cfg, checkpoints=None) -> list[dict]:
    """C8, C9 from :func:`prlib.experiments.sec62_prq.prq` under ``cfg`` and under
    ``cfg.flip("w_omega")``; ``checkpoints`` (the same two) add the greedy gains as evidence."""
    lab = labels(cfg)
    return [c8(own, flipped, lab, checkpoints), c9(own, flipped, lab)]


def check(own, flipped, scratch, cfg, checkpoints=None) -> list[dict]:
    """C6-C9 (see :func:`check_fig4`, :func:`check_fig5`)."""
    return check_fig4(own, scratch, cfg) + check_fig5(own, flipped, cfg, checkpoints)


def numbers(res) -> dict:
    """The key numbers of the readings matrix, over runs: ``fig4_500_<L>`` (mean gain of
    episodes 401-500), ``fig4_end_<L>`` (last K/10 episodes) and ``fig5_end_W5`` (W of Π₅
    after the last episode reusing L3), under the run's own reading."""
    out = {}
    for lib in ("L1", "L2", "L3"):
        e, f = _early_end(res.of(lib))
        out[f"fig4_500_{lib}"], out[f"fig4_end_{lib}"] = mean_se(e), mean_se(f)
    W, _ = res.traces("L3")
    out["fig5_end_W5"] = mean_se(W[:, -1, 4])
    return out


# ------------------------------------------------------------------ tables
def _ms(x) -> str:
    x = np.asarray(x, dtype=float)
    return f"{x.mean():.3f} ± {x.std():.3f}"


def past_table(past, longer=None):
    """Π₁ … Π₅: goal, the kept policy's greedy gain on its own task (± SE, fresh episodes),
    the range over the runs' policies, and the same from the longer learning."""
    import pandas as pd

    rows = []
    for i, name in enumerate(past.tasks):
        row = {"policy": f"Π{i + 1}", "goal": str(tuple(int(v) for v in past.goals[i])),
               "gain (kept)": f"{past.gain[i]:.3f} ± {past.gain_se[i]:.3f}",
               "runs' policies": f"{past.run_gains[i].min():.3f} … {past.run_gains[i].max():.3f}",
               "end of learning": f"{past.learning_gain[i].mean():.3f}"}
        if longer is not None:
            row["longer learning"] = f"{longer.gain[i]:.3f} ± {longer.gain_se[i]:.3f}"
        rows.append(row)
    return pd.DataFrame(rows).set_index("policy")


def reuse_gain_table(rg):
    """Definition 4: each Π_i's reuse gain on Ω, mean ± std over runs."""
    import pandas as pd

    return pd.DataFrame([{"policy": f"Π{i + 1}", "reuse gain W_i": _ms(w)} for i, w in enumerate(rg.W)]
                        ).set_index("policy")


def fig4_table(res, scratch, alt=None, nu=None, nu_alt=None):
    """Fig. 4's numbers beside the paper's: each run's mean gain over episodes 401-500, over
    the last K/10 and over all K, mean ± std over runs; ``alt`` the upsilon = ``nu_alt`` runs."""
    import pandas as pd

    paper = {"L1": "≈ 1-greedy", "L2": "> 0.1 / > 0.25", "L3": "> 0.1 / > 0.25", "1-greedy": "—"}
    sets = [(lib, res.of(lib), nu) for lib in ("L1", "L2", "L3")] + [("1-greedy", scratch.of("1-greedy"), None)]
    if alt is not None:
        sets += [(lib, alt.of(lib), nu_alt) for lib in ("L1", "L2", "L3")]
    rows = []
    for lib, g, v in sets:
        e, f = _early_end(g)
        rows.append({"library": lib, "υ": "—" if v is None else f"{v:g}", "paper": paper[lib] if v in (None, nu) else "",
                     "episodes 401-500": _ms(e), "end": _ms(f), "all": _ms(g.mean(axis=1))})
    return pd.DataFrame(rows).set_index(["library", "υ"])


def fig5_table(runs: dict, checkpoints: dict | None = None, episodes=(1, 100, 200, 400, 500, 1000, 2000)):
    """Fig. 5 at a few episodes, per reading (``runs``: label -> PRQRuns): mean W and P of
    Π_Ω and Π₅, the largest of Π₂, Π₃, Π₄, and the greedy gain of Q where measured."""
    import pandas as pd

    rows = []
    for lab, res in runs.items():
        W, P = (x.mean(axis=0) for x in res.traces("L3"))
        ck = None if checkpoints is None else checkpoints.get(lab)
        for k in episodes:
            if k > W.shape[0]:
                continue
            row = {"reading": lab, "episode": k, "W_Ω": f"{W[k - 1, 0]:.3f}", "W₅": f"{W[k - 1, 4]:.3f}",
                   "max W₂₋₄": f"{W[k - 1, 1:4].max():.3f}", "P(Π_Ω)": f"{P[k - 1, 0]:.3f}",
                   "P(Π₅)": f"{P[k - 1, 4]:.3f}", "max P(Π₂₋₄)": f"{P[k - 1, 1:4].max():.3f}"}
            hit = [] if ck is None else np.nonzero(np.asarray(ck.episodes) == k)[0]
            row["greedy gain of Q"] = _ms(ck.gain[hit[0]]) if len(hit) else ""
            rows.append(row)
    return pd.DataFrame(rows).set_index(["reading", "episode"])


def lockin_table(lockins: dict):
    """How often Π_Ω is locked out, per reading (``lockins``: label -> Lockin): runs whose final
    P(Π_Ω) is above 0.99 or below 1/2, and W_Ω, W₅ and the greedy gain of the final Q of each group."""
    import pandas as pd

    rows = []
    for lab, lk in lockins.items():
        for group, sel in (("locked out", lk.locked_out), ("the others", ~lk.locked_out)):
            rows.append({"reading": lab, "runs": group, "count": int(sel.sum()),
                         "W_Ω": f"{lk.W_final[sel, 0].mean():.3f}" if sel.any() else "",
                         "W₅": f"{lk.W_final[sel, 4].mean():.3f}" if sel.any() else "",
                         "greedy gain of final Q": f"{lk.greedy_gain[sel].mean():.3f}" if sel.any() else ""})
    return pd.DataFrame(rows).set_index(["reading", "runs"])


def table(records: list[dict]):
    """C6-C9: the paper's value beside ours and the verdict (from :func:`check`'s records),
    with whether the rule passed under each reading."""
    import pandas as pd

    return pd.DataFrame([{"id": r["id"], "paper": r["paper"], "ours": r["ours"], "verdict": r["verdict"],
                          "readings": ", ".join(f"{k}: {'pass' if v else 'fail'}" for k, v in r.get("readings", {}).items())}
                         for r in records]).set_index("id")
