"""Findings B1-B6 (ours, notebook 07): GPI against PRQ-Learning on new tasks.

Generalized Policy Improvement (GPI, :mod:`prlib.transfer`) and PRQ-Learning
reuse PLPR's libraries (delta = 0.25 and 1) on new tasks, against
epsilon-greedy from scratch.

These are ours, not the paper's: their verdict is "finding", whichever method
wins.  Every comparison reads :class:`prlib.paper.experiments.beyond_gpi.GPIRun`.
Each execution of notebook 04 contributes one library per delta, hence one
value per method: its runs' mean over the new tasks (epsilon-greedy, which
uses no library, one value per run index).  A difference between two methods
on the same libraries is paired by execution (the SE of the per-execution
differences); against epsilon-greedy it is Welch's.  A difference is called
"above" or "below" beyond :data:`prlib.paper.claims.rules.Z` standard errors, else
"indistinguishable".  The windows were fixed before any result was seen: the
first ``gpi_early`` episodes (100), the last K / 10 (every claim's "end"), and all K.
"""
from __future__ import annotations

import numpy as np

from . import claim
from .rules import Z, mean_se, welch_diff

#: MC gain bins of the model-error table (B1).
ERROR_BINS = (0.0, 0.02, 0.1, 0.2, 1.0)


# ------------------------------------------------------------------ shared
def direction(d: float, se: float) -> str:
    """"above" / "below" beyond Z standard errors, else "indistinguishable from"."""
    if d > Z * se:
        return "above"
    if d < -Z * se:
        return "below"
    return "indistinguishable from"


def _execs(x) -> np.ndarray:
    """One value per execution (or run index): the mean over the new tasks (last axis)."""
    return np.asarray(x, dtype=float).mean(axis=-1)


def paired(a, b) -> tuple[float, float]:
    """mean(a - b) and its SE over the executions (a, b: one value per execution)."""
    m = mean_se(np.asarray(a) - np.asarray(b))
    return m["mean"], m["se"]


def _cmp(a, b, pair: bool) -> dict:
    d, se = paired(a, b) if pair else welch_diff(a, b)
    return {"diff": d, "se": se, "direction": direction(d, se)}


def _label(delta) -> str:
    return f"δ = {float(delta):g}"


def _ms(x) -> str:
    m = mean_se(x)
    return f"{m['mean']:.3f} ± {m['se']:.3f}"


def model_error(res) -> dict:
    """The numbers of B1 over every (library policy, new task) pair: the predicted gain
    (successor representation) minus the Monte Carlo gain; its mean (bias), RMS, the RMS
    left after the Monte Carlo noise (sqrt(RMS^2 - mean SE^2)), the largest |error| and
    where; the horizon's part (SR minus the H-move evaluation on the model)."""
    err = np.asarray(res.pair_pred) - np.asarray(res.pair_mc)
    se = np.asarray(res.pair_se)
    rms = float(np.sqrt(np.mean(err ** 2)))
    noise = float(np.sqrt(np.mean(se ** 2)))
    worst = int(np.argmax(np.abs(err)))
    hz = ~np.isnan(res.pair_pred_h)
    gpi_err = np.asarray(res.gpi_pred) - np.asarray(res.gpi_gain)
    return {"pairs": int(err.size), "bias": float(err.mean()), "rms": rms, "mc_noise_rms": noise,
            "model_rms": float(np.sqrt(max(rms ** 2 - noise ** 2, 0.0))),
            "max_abs": float(abs(err[worst])), "max_at_goal": [int(v) for v in res.held[res.pair_h[worst]]],
            "max_pred": float(res.pair_pred[worst]), "max_mc": float(res.pair_mc[worst]),
            "horizon_max": float(np.max(np.abs(res.pair_pred[hz] - res.pair_pred_h[hz]))) if hz.any()
            else float("nan"),
            "gpi_bias": float(gpi_err.mean()), "gpi_rms": float(np.sqrt(np.mean(gpi_err ** 2))),
            "gpi_max_abs": float(np.max(np.abs(gpi_err)))}


# ------------------------------------------------------------------ the findings
def gpi_evaluation(res) -> dict:
    """B1: for every (library policy, new task) pair, the gain the successor
    representation predicts from the engine's random starts minus the policy's Monte
    Carlo gain in the engine: the mean (bias), the RMS, the RMS left after the Monte
    Carlo noise (sqrt(RMS^2 - mean SE^2)), the largest |error| and its goal, and the
    horizon's part (SR minus the H-move evaluation on the model); the same error for GPI's
    own policies."""
    m = model_error(res)
    return claim("B1", m, "finding",
                 f"over {m['pairs']} (library policy, new task) pairs: bias {m['bias']:+.4f}, RMS error "
                 f"{m['rms']:.4f}, the Monte Carlo noise {m['mc_noise_rms']:.4f} of it in quadrature (the "
                 f"model's own: {m['model_rms']:.4f}); largest {m['max_abs']:.3f} (predicted {m['max_pred']:.3f}, "
                 f"measured {m['max_mc']:.3f}) on the goal {tuple(m['max_at_goal'])}; "
                 f"the infinite horizon's part at most {m['horizon_max']:.4f}. GPI's own policies: bias "
                 f"{m['gpi_bias']:+.4f}, RMS {m['gpi_rms']:.4f}, largest {m['gpi_max_abs']:.3f} (the max over "
                 f"policies and actions favours the model's optimistic errors). The error comes from the "
                 f"model's uniform position inside a cell (and its sampling noise).",
                 ours=f"RMS {m['rms']:.4f}, max {m['max_abs']:.3f}")


def zero_shot(res) -> dict:
    """Per delta: GPI's zero-shot gain, the best single library policy's (a fresh
    evaluation of the one of largest Monte Carlo gain), their paired difference, the
    count of (execution, task) pairs where GPI is below the best by more than 2 SE of
    the pair, and GPI's share of the optimal policy's gain."""
    out = {}
    opt = float(np.mean(res.opt_gain))
    for i, delta in enumerate(res.deltas):
        g, b = _execs(res.gpi_gain[i]), _execs(res.best_gain[i])
        pair_se = np.sqrt(res.gpi_se[i] ** 2 + res.best_se[i] ** 2)
        out[_label(delta)] = {"gpi": mean_se(g), "best_single": mean_se(b), "gpi_minus_best": _cmp(g, b, True),
                              "below_best_2se": int(np.sum(res.gpi_gain[i] - res.best_gain[i] < -2 * pair_se)),
                              "pairs": int(res.gpi_gain[i].size), "share_of_optimal": float(g.mean() / opt),
                              "same_action_as_best": float(np.mean(res.gpi_same[i]))}
    out["optimal"] = mean_se(res.opt_gain)
    return out


def gpi_zero_shot(res) -> dict:
    """B2: per library, GPI's policy followed with no learning against the best single
    library policy (the member of largest Monte Carlo gain, evaluated again on fresh
    episodes), paired by execution; the (execution, task) pairs where GPI is below it by
    more than 2 SE of the pair; GPI's share of the model's optimal policy's gain."""
    z = zero_shot(res)
    parts = [f"{k}: GPI {v['gpi']['mean']:.3f}, {v['gpi_minus_best']['direction']} the best single policy "
             f"{v['best_single']['mean']:.3f} (difference {v['gpi_minus_best']['diff']:+.3f}, SE "
             f"{v['gpi_minus_best']['se']:.3f}); below it beyond 2 SE in {v['below_best_2se']} of "
             f"{v['pairs']} (library, task) pairs; {v['share_of_optimal']:.0%} of the optimal policy's gain"
             for k, v in z.items() if k != "optimal"]
    return claim("B2", z, "finding", "; ".join(parts) + f" (optimal {z['optimal']['mean']:.3f}).",
                 ours="; ".join(f"{k}: {v['gpi']['mean']:.3f} vs best {v['best_single']['mean']:.3f}"
                                for k, v in z.items() if k != "optimal"))


def compare(res, which: str) -> dict:
    """Per delta, the ``which`` window (early, end, whole) of each method (mean, SE over
    executions) and the differences GPI-guided minus PRQ-Learning (paired), GPI-guided
    minus epsilon-greedy and PRQ-Learning minus epsilon-greedy (Welch)."""
    eg = _execs(res.window(which, "egreedy"))
    out = {"egreedy": mean_se(eg)}
    for i, delta in enumerate(res.deltas):
        g = _execs(res.window(which, "gpi-q0", i))
        p = _execs(res.window(which, "prq", i))
        r = _execs(res.window(which, "gpi-reuse", i))
        out[_label(delta)] = {"gpi-q0": mean_se(g), "prq": mean_se(p), "gpi-reuse": mean_se(r),
                              "gpi_minus_prq": _cmp(g, p, True), "gpi_minus_egreedy": _cmp(g, eg, False),
                              "prq_minus_egreedy": _cmp(p, eg, False)}
    return out


def _compare_text(c: dict) -> str:
    parts = []
    for k, v in c.items():
        if k == "egreedy":
            continue
        gp, ge, pe = v["gpi_minus_prq"], v["gpi_minus_egreedy"], v["prq_minus_egreedy"]
        parts.append(f"{k}: GPI-guided {v['gpi-q0']['mean']:.3f}, PRQ-Learning {v['prq']['mean']:.3f}; "
                     f"GPI-guided {gp['direction']} PRQ-Learning ({gp['diff']:+.3f}, SE {gp['se']:.3f}) and "
                     f"{ge['direction']} ε-greedy ({ge['diff']:+.3f}, SE {ge['se']:.3f}); PRQ-Learning "
                     f"{pe['direction']} ε-greedy ({pe['diff']:+.3f}, SE {pe['se']:.3f})")
    return f"ε-greedy from scratch {c['egreedy']['mean']:.3f}. " + "; ".join(parts) + "."


def _window_finding(cid: str, res, window: str) -> dict:
    c = compare(res, window)
    return claim(cid, c, "finding", _compare_text(c),
                 ours="; ".join(f"{k}: GPI {v['gpi-q0']['mean']:.3f} vs PRQ {v['prq']['mean']:.3f}"
                                for k, v in c.items() if k != "egreedy")
                 + f"; ε-greedy {c['egreedy']['mean']:.3f}")


def first_episodes(res) -> dict:
    """B3: per library, each run's mean gain over the first 100 episodes: GPI-guided
    learning minus PRQ-Learning (paired by execution), GPI-guided learning minus
    epsilon-greedy and PRQ-Learning minus epsilon-greedy (Welch)."""
    return _window_finding("B3", res, "early")


def end_of_learning(res) -> dict:
    """B4: as B3, over the last K / 10 episodes."""
    return _window_finding("B4", res, "end")


def larger_library(res) -> dict:
    """B5: the largest delta's library against the smallest's (Welch over executions; the
    libraries differ): GPI zero-shot, and the whole-run gain (all K episodes) of
    GPI-guided learning and of PRQ-Learning."""
    lo, hi = int(np.argmin(res.deltas)), int(np.argmax(res.deltas))
    rows = {"gpi zero-shot": (_execs(res.gpi_gain[hi]), _execs(res.gpi_gain[lo])),
            "gpi-q0 whole run": (_execs(res.window("whole", "gpi-q0", hi)),
                                 _execs(res.window("whole", "gpi-q0", lo))),
            "prq whole run": (_execs(res.window("whole", "prq", hi)), _execs(res.window("whole", "prq", lo)))}
    m = {k: {"large": mean_se(a), "small": mean_se(b), **_cmp(a, b, False)} for k, (a, b) in rows.items()}
    m["sizes"] = {_label(res.deltas[lo]): float(np.mean(res.sizes[lo])),
                  _label(res.deltas[hi]): float(np.mean(res.sizes[hi]))}
    text = "; ".join(f"{k}: {v['large']['mean']:.3f} with {_label(res.deltas[hi])} against "
                     f"{v['small']['mean']:.3f} with {_label(res.deltas[lo])}, {v['direction']} "
                     f"({v['diff']:+.3f}, SE {v['se']:.3f})" for k, v in m.items() if k != "sizes")
    return claim("B5", m, "finding",
                 text + f" (libraries of {m['sizes'][_label(res.deltas[hi])]:.1f} against "
                 f"{m['sizes'][_label(res.deltas[lo])]:.1f} policies).",
                 ours="; ".join(f"{k} {v['diff']:+.3f}" for k, v in m.items() if k != "sizes"))


def gpi_as_past_policy(res) -> dict:
    """B6: GPI's policy reused by pi-reuse (``gpi-reuse``) against GPI's Q as the initial
    Q (``gpi-q0``), paired, over the first episodes and at the end; and against GPI's
    zero-shot gain."""
    m = {}
    for i, delta in enumerate(res.deltas):
        r = {w: _execs(res.window(w, "gpi-reuse", i)) for w in ("early", "end")}
        g = {w: _execs(res.window(w, "gpi-q0", i)) for w in ("early", "end")}
        z = _execs(res.gpi_gain[i])
        m[_label(delta)] = {"early": {"gpi-reuse": mean_se(r["early"]), **_cmp(r["early"], g["early"], True)},
                            "end": {"gpi-reuse": mean_se(r["end"]), **_cmp(r["end"], g["end"], True)},
                            "end_vs_zero_shot": _cmp(r["end"], z, True)}
    text = "; ".join(f"{k}: π-reuse of GPI's policy {v['early']['gpi-reuse']['mean']:.3f} over the first episodes, "
                     f"{v['early']['direction']} the initial-Q choice ({v['early']['diff']:+.3f}, SE "
                     f"{v['early']['se']:.3f}); {v['end']['gpi-reuse']['mean']:.3f} at the end, "
                     f"{v['end']['direction']} it ({v['end']['diff']:+.3f}, SE {v['end']['se']:.3f}) and "
                     f"{v['end_vs_zero_shot']['direction']} GPI's zero-shot gain "
                     f"({v['end_vs_zero_shot']['diff']:+.3f})" for k, v in m.items())
    return claim("B6", m, "finding", text + ".",
                 ours="; ".join(f"{k}: end {v['end']['gpi-reuse']['mean']:.3f} ({v['end']['diff']:+.3f})"
                                for k, v in m.items()))


def check(res) -> list[dict]:
    """B1-B6 from :func:`prlib.paper.experiments.beyond_gpi.gpi_run`'s result."""
    if res.gpi_gain.shape[1] < 2:
        raise ValueError("res: the findings need at least 2 executions (libraries) per delta")
    return [gpi_evaluation(res), gpi_zero_shot(res), first_episodes(res), end_of_learning(res),
            larger_library(res), gpi_as_past_policy(res)]


def numbers(res) -> dict:
    """The key numbers (mean, SE, n over executions): ``gpi_zero_shot_d<delta>``,
    ``best_single_d<delta>``, ``<method>_<early|end>_d<delta>``, ``egreedy_<early|end>``
    (the new tasks of notebook 07)."""
    out = {}
    for i, delta in enumerate(res.deltas):
        tag = f"d{float(delta):g}"
        out[f"gpi_zero_shot_{tag}"] = mean_se(_execs(res.gpi_gain[i]))
        out[f"best_single_{tag}"] = mean_se(_execs(res.best_gain[i]))
        for m in ("gpi-q0", "gpi-reuse", "prq"):
            for w in ("early", "end"):
                out[f"{m.replace('-', '_')}_{w}_{tag}"] = mean_se(_execs(res.window(w, m, i)))
    for w in ("early", "end"):
        out[f"egreedy_{w}"] = mean_se(_execs(res.window(w, "egreedy")))
    return out


LABELS = {"gpi-q0": "GPI-guided (GPI's Q as Q₀)", "gpi-reuse": "π-reuse of GPI's policy",
          "prq": "PRQ-Learning", "egreedy": "ε-greedy from scratch"}


def table(res):
    """Per library and method: zero-shot gain (no learning), the first episodes, the end
    and the whole run, mean ± SE over executions."""
    import pandas as pd

    rows = []
    for i, delta in enumerate(res.deltas):
        lib = f"{_label(delta)} ({np.mean(res.sizes[i]):.1f} policies)"
        rows.append({"library": lib, "method": "best single library policy", "zero-shot": _ms(_execs(res.best_gain[i])),
                     "first 100": "", "end": "", "whole run": ""})
        rows.append({"library": lib, "method": "GPI's policy", "zero-shot": _ms(_execs(res.gpi_gain[i])),
                     "first 100": "", "end": "", "whole run": ""})
        for m in ("gpi-q0", "gpi-reuse", "prq"):
            rows.append({"library": lib, "method": LABELS[m], "zero-shot": "",
                         **{c: _ms(_execs(res.window(w, m, i)))
                            for c, w in (("first 100", "early"), ("end", "end"), ("whole run", "whole"))}})
    rows.append({"library": "none", "method": LABELS["egreedy"], "zero-shot": "",
                 **{c: _ms(_execs(res.window(w, "egreedy")))
                    for c, w in (("first 100", "early"), ("end", "end"), ("whole run", "whole"))}})
    rows.append({"library": "none", "method": "the model's optimal policy", "zero-shot": f"{np.mean(res.opt_gain):.3f}",
                 "first 100": "", "end": "", "whole run": ""})
    return pd.DataFrame(rows).set_index(["library", "method"])


def error_table(res):
    """B1 by the Monte Carlo gain of the pair: pairs, bias, RMS and largest |error| of
    the prediction, and the Monte Carlo noise (RMS of the SE)."""
    import pandas as pd

    err = np.asarray(res.pair_pred) - np.asarray(res.pair_mc)
    rows = []
    for lo, hi in zip(ERROR_BINS[:-1], ERROR_BINS[1:]):
        k = (res.pair_mc >= lo) & (res.pair_mc < hi)
        if not k.any():
            continue
        rows.append({"MC gain": f"[{lo:g}, {hi:g})", "pairs": int(k.sum()), "bias": f"{err[k].mean():+.4f}",
                     "RMS error": f"{np.sqrt(np.mean(err[k] ** 2)):.4f}",
                     "largest |error|": f"{np.abs(err[k]).max():.4f}",
                     "MC noise (RMS SE)": f"{np.sqrt(np.mean(res.pair_se[k] ** 2)):.4f}"})
    return pd.DataFrame(rows).set_index("MC gain")
