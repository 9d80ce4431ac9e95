"""Claims C6-C9 (Sec. 6.2, Figs. 4, 5): PRQ-Learning on Omega with the libraries
L1 = {Π₂, Π₃, Π₄}, L2 = {Π₁, .., Π₄} and L3 = {Π₂, .., Π₅}.

The evidence is :mod:`prlib.paper.experiments.sec62_prq`.  Each run contributes one
value per part (its window mean, its W or P at an episode, its episode of a
crossing); each part is decided by the test that fits its words
(:mod:`prlib.paper.claims.rules`: one-sided t-tests for "greater than" and "below",
the mean's 95 % interval for "up to 0.15", TOST with margin ±0.03 for "similar").
C8 and C9 turn on W_Omega, which Table 2 defines as the running mean of every
episode that chose Pi_Omega and Sec. 4.3 as the gain of following Pi_Omega
greedily: their rules are applied to the run under its own reading and to a
real PRQ-Learning run under the other (``cfg.flip("w_omega")``), side by side.
The rules were fixed from the paper's words before they were run
(docs/rules.lock, docs/rule-changes.md).
"""
from __future__ import annotations

import numpy as np

from . import frame, judged
from ...results import end_window
from .table import constant
from .rules import (EQ_MARGIN, above, band, equivalent, exact, flatten, judge, labelled, mean_ci, mean_se,
                    median_band, model_reading, not_below, rule, run_means, spread)

#: "Greater than 0.1 in only 500 iterations": the mean gain of episodes 401-500.
FIG4_EARLY = constant("C6", "FIG4_EARLY")
#: C6's thresholds: > 0.1 by episode 500, > 0.25 at the end.
C6_EARLY, C6_END = constant("C6", "C6_EARLY"), constant("C6", "C6_END")
#: C8: the episodes after which the past policies' W have "stabilized" ("after a few episodes").
C8_SETTLED = constant("C8", "C8_SETTLED")
#: C8: W₂, W₃, W₄ "below 0.05"; W₅ "up to 0.15" read as [0.10, 0.20]; W_Omega "higher than 0.3
#: by iteration 500".
C8_LOW, C8_W5, C8_OMEGA = (constant("C8", k) for k in ("C8_LOW", "C8_W5", "C8_OMEGA"))
#: C9: P(Π₅) "grows" to a peak of at least this; the others go "down to 0" (below this);
#: P(Pi_Omega) "after 400 iterations, its bigger than the rest" (from an episode in this range)
#: and "achieves the value of 1" (above this).
C9_P5, C9_ZERO, C9_CROSS, C9_ONE = (constant("C9", k) for k in ("C9_P5", "C9_ZERO", "C9_CROSS", "C9_ONE"))


def labels(cfg) -> tuple[str, str]:
    """The two readings C8 and C9 are judged under: the run's own, then the other W_Omega."""
    return cfg.readings.name, cfg.flip("w_omega").readings.name


def _early_end(g, curve: str = "window"):
    K = g.shape[1]
    return run_means(g, *FIG4_EARLY, curve), run_means(g, *end_window(K), curve)


# ------------------------------------------------------------------ Fig. 4
def _iv(x) -> str:
    m, (lo, hi) = mean_ci(x)
    return f"{m:.3f} [{lo:.3f}, {hi:.3f}]"


def _c6_readings(data) -> dict:
    labels, per = labelled(data)
    v = per[labels[0]]
    parts = []
    for lib in ("L2", "L3"):
        parts.append(above(f"{lib} > {C6_EARLY:g} by episode 500", f"{lib}'s mean gain over episodes "
                           f"{FIG4_EARLY[0] + 1}-{FIG4_EARLY[1]} above {C6_EARLY:g}", v[f"{lib}:early"], C6_EARLY))
        parts.append(above(f"{lib} > {C6_END:g} at the end", f"{lib}'s mean gain over the last K/10 "
                           f"episodes above {C6_END:g}", v[f"{lib}:end"], C6_END))
    return {labels[0]: {"parts": parts}}


def _c6(data) -> dict:
    labels, per = labelled(data)
    v = per[labels[0]]
    j = judge(_c6_readings(data))
    meas = {lib: {"early": spread(v[f"{lib}:early"]), "end": spread(v[f"{lib}:end"])} for lib in ("L2", "L3")}
    return judged("C6", j, meas,
                  ours=", ".join(f"{lib} {meas[lib]['early']['mean']:.2f} / {meas[lib]['end']['mean']:.2f}"
                                 for lib in meas), data=data, runs=len(v["L2:end"]))


@rule("C6", _c6, _c6_readings)
def c6(res, label: str = "default", curve: str = "window") -> dict:
    """C6: its rule is ``TABLE["C6"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    vals = {}
    for lib in ("L2", "L3"):
        vals[f"{lib}:early"], vals[f"{lib}:end"] = _early_end(res.of(lib), curve)
    return _c6(flatten({label: vals}))


def _c7_readings(data) -> dict:
    l1, g1, m = data["l1"], data["g1"], EQ_MARGIN
    worse = not_below("not worse than scratch", f"L1 − 1-greedy above −{m:g} (whole run)", l1, g1, m)
    like = equivalent("like 1-greedy", f"L1 − 1-greedy within ±{m:g} (whole run)", l1, g1, m)
    return {"like (TOST)": {"parts": [worse, like]},
            "not worse (non-inferiority)": {"parts": [worse], "words": {
                "words": "the algorithm does not perform worse than when learning from scratch (Sec. 7)",
                "rule": f"not worse alone: L1 not below 1-greedy by {m:g} or more (one-sided)"}}}


def _c7(data) -> dict:
    l1, g1, e1, eg = data["l1"], data["g1"], data["end_l1"], data["end_g1"]
    m = EQ_MARGIN
    j = judge(_c7_readings(data))
    like = j["parts"][1]
    d, (lo, hi) = like["value"], like["interval"]
    return judged("C7", j, {"W_L1": spread(l1), "W_1greedy": spread(g1), "diff": d, "interval": [lo, hi],
                            "margin": m, "end_L1": spread(e1), "end_1greedy": spread(eg)},
                  ours=f"L1 − 1-greedy {d:+.3f} [{lo:+.3f}, {hi:+.3f}]", data=data, runs=len(l1))


@rule("C7", _c7, _c7_readings)
def c7(res, scratch, curve: str = "window") -> dict:
    """C7: its rule is ``TABLE["C7"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    K = res.of("L1").shape[1]
    g = scratch.of("1-greedy")
    return _c7({"l1": res.of("L1").mean(axis=1), "g1": g.mean(axis=1),
                "end_l1": run_means(res.of("L1"), *end_window(K), curve),
                "end_g1": run_means(g, *end_window(g.shape[1]), curve)})


# ------------------------------------------------------------------ Fig. 5
def _c8_values(res) -> dict:
    """Each run's values C8 reads (L3): the settled W₂, W₃, W₄ (their means over the
    episodes after :data:`C8_SETTLED`), the final W₅ and W_Ω after episode 500."""
    W, _ = res.traces("L3")  # runs x K x 5: Π_Ω, Π₂, Π₃, Π₄, Π₅
    K = W.shape[1]
    k500 = min(500, K) - 1
    return {"W234_settled": W[:, min(C8_SETTLED, K - 1):, 1:4].mean(axis=1), "W5_final": W[:, -1, 4],
            "W_omega_500": W[:, k500, 0]}


def _c8_parts(v, omega_key="W_omega_500", omega_name=None) -> list[dict]:
    s = np.asarray(v["W234_settled"], dtype=float)
    parts = [above(f"W{i + 2} < {C8_LOW:g} after episode {C8_SETTLED}", f"each run's mean W{i + 2} over the "
                   f"episodes after {C8_SETTLED} below {C8_LOW:g}", s[..., i], C8_LOW, below=True) for i in range(3)]
    parts.append(band(f"final W₅ about 0.15", f"final W₅ in [{C8_W5[0]:g}, {C8_W5[1]:g}]", v["W5_final"], *C8_W5))
    parts.append(above(omega_name or f"W_Ω > {C8_OMEGA:g} at episode 500", f"W_Ω at episode 500 above {C8_OMEGA:g}",
                       v[omega_key], C8_OMEGA))
    return parts


def _c8_readings(data) -> dict:
    labels, per = labelled(data)
    own = labels[0]
    readings = {own: {"parts": _c8_parts(per[own])}}
    greedy = "greedy_500" in per[own]
    if greedy:
        readings[f"{own}, W_Ω as the greedy gain"] = {
            "parts": _c8_parts(per[own], "greedy_500", f"greedy gain of Π_Ω > {C8_OMEGA:g} at episode 500"),
            "words": {"words": "W_Ω … achieving a value higher than 0.3 by iteration 500",
                      "rule": "W_Ω read as Sec. 4.3's gain of following Π_Ω greedily, measured by a "
                              "separate greedy evaluation of the run's Q at episode 500"}}
    for lab in labels[1:]:
        readings[lab] = {"parts": _c8_parts(per[lab]), "model": model_reading(lab)}
    return readings


def _c8(data) -> dict:
    labels, per = labelled(data)
    own = labels[0]
    greedy = "greedy_500" in per[own]
    j = judge(_c8_readings(data))
    meas = {}
    for lab in labels:
        v = per[lab]
        meas[lab] = {"W_234_settled": np.asarray(v["W234_settled"]).mean(axis=0), "W5_final": spread(v["W5_final"]),
                     "W_omega_500": spread(v["W_omega_500"])}
        if "greedy_500" in v:
            meas[lab]["greedy_gain_500"] = spread(v["greedy_500"])

    o = per[own]
    return judged("C8", j, meas,
                  ours=f"W₂₋₄ ≤ {np.asarray(o['W234_settled']).mean(axis=0).max():.3f}, W₅ {_iv(o['W5_final'])}, "
                       f"W_Ω(500) " + " / ".join(f"{np.mean(per[lab]['W_omega_500']):.3f}" for lab in labels)
                       + (f", greedy gain {_iv(o['greedy_500'])}" if greedy else ""),
                  data=data, runs=len(o["W5_final"]))


@rule("C8", _c8, _c8_readings)
def c8(own, flipped, labels=("default", "w_omega=greedy"), checkpoints=None) -> dict:
    """C8: its rule is ``TABLE["C8"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    per = {}
    for lab, res in zip(labels, (own, flipped)):
        per[lab] = _c8_values(res)
    if checkpoints is not None:
        hit = np.nonzero(np.asarray(checkpoints[0].episodes) == 500)[0]
        if len(hit):
            per[labels[0]]["greedy_500"] = np.asarray(checkpoints[0].gain[hit[0]], dtype=float)
    return _c8(flatten(per))


def omega_largest_from(P: np.ndarray) -> int:
    """The (1-based) episode from which P(Pi_Omega) stays the largest: one after the
    last episode in which some past policy's P is above it (1 if none ever is; K + 1 if
    it is not the largest at the end)."""
    not_top = np.nonzero(P[:, 0] < P[:, 1:].max(axis=1))[0]
    return int(not_top[-1] + 2) if len(not_top) else 1


def _c9_values(res) -> dict:
    """Each run's values C9 reads (L3): P in episode 1, the peak of P(Π₅), the largest final
    P of Π₂, Π₃, Π₄, the episode from which P(Π_Ω) stays the largest, and the final P(Π_Ω)."""
    _, Pr = res.traces("L3")
    return {"P_first": Pr[:, 0, :], "P5_peak": Pr[:, :, 4].max(axis=1), "P234_final": Pr[:, -1, 1:4].max(axis=1),
            "omega_from": np.array([omega_largest_from(p) for p in Pr], dtype=float), "P_omega_final": Pr[:, -1, 0]}


def _c9_parts(v) -> list[dict]:
    return [exact("all 0.2 in episode 1", "every P is 0.2 in episode 1, in every run",
                  np.all(np.abs(np.asarray(v["P_first"]) - 0.2) <= 1e-12, axis=(0, -1))),
            above(f"P(Π₅) peaks ≥ {C9_P5:g}", f"each run's peak P(Π₅) above {C9_P5:g}", v["P5_peak"], C9_P5),
            above(f"final P(Π₂,₃,₄) < {C9_ZERO:g}", f"each run's largest final P of Π₂, Π₃, Π₄ below {C9_ZERO:g}",
                  v["P234_final"], C9_ZERO, below=True),
            median_band(f"P(Π_Ω) largest from an episode in [{C9_CROSS[0]}, {C9_CROSS[1]}]",
                        "the median over runs of the episode from which P(Π_Ω) stays the largest in "
                        f"[{C9_CROSS[0]}, {C9_CROSS[1]}]", v["omega_from"], *C9_CROSS),
            above(f"final P(Π_Ω) > {C9_ONE:g}", f"the final P(Π_Ω) above {C9_ONE:g}", v["P_omega_final"], C9_ONE)]


def _c9_readings(data) -> dict:
    labels, per = labelled(data)
    return {lab: {"parts": _c9_parts(per[lab]), "model": model_reading(lab) if i else None}
            for i, lab in enumerate(labels)}


def _c9(data) -> dict:
    labels, per = labelled(data)
    j = judge(_c9_readings(data))
    meas = {lab: {"P5_peak": spread(v["P5_peak"]), "P234_final": spread(v["P234_final"]),
                  "omega_from_median": float(np.median(v["omega_from"])), "P_omega_final": spread(v["P_omega_final"]),
                  "runs_P_omega_final_above_0.99": int((np.asarray(v["P_omega_final"]) > C9_ONE).sum()),
                  "runs": int(len(v["P_omega_final"]))} for lab, v in per.items()}

    o = per[labels[0]]
    return judged("C9", j, meas, ours=f"P(Π_Ω) largest from {np.median(o['omega_from']):.0f} (median), "
                  f"ends {np.mean(o['P_omega_final']):.3f}", data=data, runs=len(o["P_omega_final"]))


@rule("C9", _c9, _c9_readings)
def c9(own, flipped, labels=("default", "w_omega=greedy")) -> dict:
    """C9: its rule is ``TABLE["C9"]`` (:mod:`prlib.paper.claims.table`, docs/claims.md)."""
    return _c9(flatten({lab: _c9_values(res) for lab, res in zip(labels, (own, flipped))}))


def check_fig4(res, scratch, cfg) -> list[dict]:
    """C6, C7 from :func:`prlib.paper.experiments.sec62_prq.prq` and notebook 01's baselines."""
    if res.gains.shape[1] < 2:
        raise ValueError("res: the verdicts need at least 2 runs per library")
    curve = cfg.readings.curve
    return [c6(res, cfg.readings.name, curve), c7(res, scratch, curve)]


def check_fig5(own, flipped, cfg, checkpoints=None) -> list[dict]:
    """C8, C9 from :func:`prlib.paper.experiments.sec62_prq.prq` under ``cfg`` and under
    ``cfg.flip("w_omega")``; ``checkpoints`` (the same two) add the greedy gains as evidence."""
    lab = labels(cfg)
    return [c8(own, flipped, lab, checkpoints), c9(own, flipped, lab)]


def check(own, flipped, scratch, cfg, checkpoints=None) -> list[dict]:
    """C6-C9 (see :func:`check_fig4`, :func:`check_fig5`)."""
    return check_fig4(own, scratch, cfg) + check_fig5(own, flipped, cfg, checkpoints)


def numbers(res, curve: str = "window", per_run: bool = False) -> dict:
    """The key numbers of the readings matrix, over runs: ``fig4_500_<L>`` (mean gain of
    episodes 401-500), ``fig4_end_<L>`` (last K/10 episodes) and ``fig5_end_W5`` (W of Π₅
    after the last episode reusing L3), ``fig5_end_P_omega`` (the final P(Π_Ω)) and
    ``fig5_omega_from`` (the episode from which P(Π_Ω) stays the largest), under the run's
    own reading; ``per_run``: with the per-run values."""
    out = {}
    for lib in ("L1", "L2", "L3"):
        e, f = _early_end(res.of(lib), curve)
        out[f"fig4_500_{lib}"], out[f"fig4_end_{lib}"] = mean_se(e, per_run), mean_se(f, per_run)
    W, Pr = res.traces("L3")
    out["fig5_end_W5"] = mean_se(W[:, -1, 4], per_run)
    out["fig5_end_P_omega"] = mean_se(Pr[:, -1, 0], per_run)
    out["fig5_omega_from"] = mean_se([omega_largest_from(p) for p in Pr], per_run)
    return out


# ------------------------------------------------------------------ tables
def _ms(x) -> str:
    x = np.asarray(x, dtype=float)
    return f"{x.mean():.3f} ± {x.std():.3f}"


def past_table(past, longer=None):
    """Π₁ … Π₅: goal, the kept policy's greedy gain on its own task (± SE, fresh episodes),
    the range over the runs' policies, and the same from the longer learning."""
    rows = []
    for i, name in enumerate(past.tasks):
        row = {"policy": f"Π{i + 1}", "goal": str(tuple(int(v) for v in past.goals[i])),
               "gain (kept)": f"{past.gain[i]:.3f} ± {past.gain_se[i]:.3f}",
               "runs' policies": f"{past.run_gains[i].min():.3f} … {past.run_gains[i].max():.3f}",
               "end of learning": f"{past.learning_gain[i].mean():.3f}"}
        if longer is not None:
            row["longer learning"] = f"{longer.gain[i]:.3f} ± {longer.gain_se[i]:.3f}"
        rows.append(row)
    return frame(rows, "policy")


def reuse_gain_table(rg):
    """Definition 4: each Π_i's reuse gain on Ω, mean ± std over runs."""
    return frame([{"policy": f"Π{i + 1}", "reuse gain W_i": _ms(w)} for i, w in enumerate(rg.W)], "policy")


def fig4_table(res, scratch, alt=None, nu=None, nu_alt=None, curve: str = "window"):
    """Fig. 4's numbers beside the paper's: each run's mean gain over episodes 401-500, over
    the last K/10 and over all K, mean ± std over runs; ``alt`` the upsilon = ``nu_alt`` runs."""
    paper = {"L1": "≈ 1-greedy", "L2": "> 0.1 / > 0.25", "L3": "> 0.1 / > 0.25", "1-greedy": "—"}
    sets = [(lib, res.of(lib), nu) for lib in ("L1", "L2", "L3")] + [("1-greedy", scratch.of("1-greedy"), None)]
    if alt is not None:
        sets += [(lib, alt.of(lib), nu_alt) for lib in ("L1", "L2", "L3")]
    rows = []
    for lib, g, v in sets:
        e, f = _early_end(g, curve)
        rows.append({"library": lib, "υ": "—" if v is None else f"{v:g}", "paper": paper[lib] if v in (None, nu) else "",
                     "episodes 401-500": _ms(e), "end": _ms(f), "all": _ms(g.mean(axis=1))})
    return frame(rows, ["library", "υ"])


def fig5_table(runs: dict, checkpoints: dict | None = None, episodes=(1, 100, 200, 400, 500, 1000, 2000)):
    """Fig. 5 at a few episodes, per reading (``runs``: label -> PRQRuns): mean W and P of
    Π_Ω and Π₅, the largest of Π₂, Π₃, Π₄, and the greedy gain of Q where measured."""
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
    return frame(rows, ["reading", "episode"])


def lockin_table(lockins: dict):
    """How often Π_Ω is locked out, per reading (``lockins``: label -> Lockin): runs whose final
    P(Π_Ω) is above 0.99 or below 1/2, and W_Ω, W₅ and the greedy gain of the final Q of each group."""
    rows = []
    for lab, lk in lockins.items():
        for group, sel in (("locked out", lk.locked_out), ("the others", ~lk.locked_out)):
            rows.append({"reading": lab, "runs": group, "count": int(sel.sum()),
                         "W_Ω": f"{lk.W_final[sel, 0].mean():.3f}" if sel.any() else "",
                         "W₅": f"{lk.W_final[sel, 4].mean():.3f}" if sel.any() else "",
                         "greedy gain of final Q": f"{lk.greedy_gain[sel].mean():.3f}" if sel.any() else ""})
    return frame(rows, ["reading", "runs"])
