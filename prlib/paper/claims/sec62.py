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

from . import frame, records
from ...results import end_window
from .table import constant
from .rules import flatten, mean_se, run_means

#: "Greater than 0.1 in only 500 iterations": the mean gain of episodes 401-500.
FIG4_EARLY = constant("C6", "FIG4_EARLY")
#: C8: the episodes after which the past policies' W have "stabilized" ("after a few episodes").
C8_SETTLED = constant("C8", "C8_SETTLED")


def labels(cfg) -> tuple[str, str]:
    """The two readings C8 and C9 are judged under: the run's own, then the other W_Omega."""
    return cfg.readings.name, cfg.flip("w_omega").readings.name


def _early_end(g, curve: str = "window"):
    K = g.shape[1]
    return run_means(g, *FIG4_EARLY, curve), run_means(g, *end_window(K), curve)


# ------------------------------------------------------------------ the values
def fig4_values(res, scratch=None, label: str = "default", curve: str = "window") -> dict:
    """Fig. 4's per-run values, once (claim id -> name -> array): L2's and L3's mean gain over
    episodes 401-500 and over the end, under the reading ``label`` (C6); with ``scratch``
    (Fig. 2's runs), L1's and 1-greedy's over the whole run and the end (C7)."""
    early_end = {}
    for lib in ("L2", "L3"):
        early_end[f"{lib}:early"], early_end[f"{lib}:end"] = _early_end(res.of(lib), curve)
    out = {"C6": flatten({label: early_end})}
    if scratch is not None:
        K = res.of("L1").shape[1]
        g = scratch.of("1-greedy")
        out["C7"] = {"l1": res.of("L1").mean(axis=1), "g1": g.mean(axis=1),
                     "end_l1": run_means(res.of("L1"), *end_window(K), curve),
                     "end_g1": run_means(g, *end_window(g.shape[1]), curve)}
    return out


def omega_largest_from(P: np.ndarray) -> int:
    """The (1-based) episode from which P(Pi_Omega) stays the largest: one after the
    last episode in which some past policy's P is above it (1 if none ever is; K + 1 if
    it is not the largest at the end)."""
    not_top = np.nonzero(P[:, 0] < P[:, 1:].max(axis=1))[0]
    return int(not_top[-1] + 2) if len(not_top) else 1


def _w_values(res) -> dict:
    """Each run's W of Fig. 5 (L3): the settled W₂, W₃, W₄ (their means over the episodes
    after :data:`C8_SETTLED`), the final W₅ and W_Ω after episode 500."""
    W, _ = res.traces("L3")  # runs x K x 5: Π_Ω, Π₂, Π₃, Π₄, Π₅
    K = W.shape[1]
    k500 = min(500, K) - 1
    return {"W234_settled": W[:, min(C8_SETTLED, K - 1):, 1:4].mean(axis=1), "W5_final": W[:, -1, 4],
            "W_omega_500": W[:, k500, 0]}


def _p_values(res) -> dict:
    """Each run's P of Fig. 5 (L3): P in episode 1, the peak of P(Π₅), the largest final P of
    Π₂, Π₃, Π₄, the episode from which P(Π_Ω) stays the largest, and the final P(Π_Ω)."""
    _, Pr = res.traces("L3")
    return {"P_first": Pr[:, 0, :], "P5_peak": Pr[:, :, 4].max(axis=1), "P234_final": Pr[:, -1, 1:4].max(axis=1),
            "omega_from": np.array([omega_largest_from(p) for p in Pr], dtype=float), "P_omega_final": Pr[:, -1, 0]}


def fig5_values(own, flipped, labels=("default", "w_omega=greedy"), checkpoints=None) -> dict:
    """Fig. 5's per-run values, once, under each reading of ``labels`` (the run ``own``, then
    ``flipped``): W (C8; with ``checkpoints``, the greedy gain of Q at episode 500 too) and P (C9)."""
    w, p = {}, {}
    for lab, res in zip(labels, (own, flipped)):
        w[lab], p[lab] = _w_values(res), _p_values(res)
    if checkpoints is not None:
        hit = np.nonzero(np.asarray(checkpoints[0].episodes) == 500)[0]
        if len(hit):
            w[labels[0]]["greedy_500"] = np.asarray(checkpoints[0].gain[hit[0]], dtype=float)
    return {"C8": flatten(w), "C9": flatten(p)}


def check_fig4(res, scratch, cfg) -> list[dict]:
    """C6, C7 from :func:`prlib.paper.experiments.sec62_prq.prq` and notebook 01's baselines."""
    if res.gains.shape[1] < 2:
        raise ValueError("res: the verdicts need at least 2 runs per library")
    return records(fig4_values(res, scratch, cfg.readings.name, cfg.readings.curve))


def check_fig5(own, flipped, cfg, checkpoints=None) -> list[dict]:
    """C8, C9 from :func:`prlib.paper.experiments.sec62_prq.prq` under ``cfg`` and under
    ``cfg.flip("w_omega")``; ``checkpoints`` (the same two) add the greedy gains as evidence."""
    return records(fig5_values(own, flipped, labels(cfg), checkpoints))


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
