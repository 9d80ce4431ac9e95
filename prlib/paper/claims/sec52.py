"""Claims C14-C15 (Sec. 5.2, Theorems 1-3): the theorems' premises and conclusions, measured.

The paper proves its theorems but never measures whether their premises hold in
its own domain; these rules measure both, on the PLPR libraries of Sec. 6.3, at
each delta of `theory_deltas` (0.25, 0.5, 0.75).  "Confidence 1" and "symmetric"
are read as within 5 %, and a bound holds on a task distribution when it holds
for at least 95 % of the runs; a violation of Definition 8, or of the symmetry,
counts only beyond `z` standard errors of the reuse gains (z = 2).  A theorem
whose premises hold at no delta is not tested by this domain: its verdict is
"premises not met", with what its conclusion did anyway.  The thresholds were
fixed from the paper's words before any result was seen.

The same two rules, unchanged, judge C14 and C15 on other settings (notebook 05,
"Where the premises hold"): the office at K = 10 000 episodes per task and the
four-rooms map at K = 2000 and 10 000, each measured in full and given its own records,
``C14@<map>-K<K>`` and ``C15@<map>-K<K>`` (``make premises``); C14 and C15 keep the
office's verdict at the paper's K = 2000.  The office at K = 50 000 (``make
premises-long``) has its premises measured only, with the same tests and thresholds:
premise (ii) on every pair, premise (i) on 40 PRQ-Learning executions per delta drawn
before the run (a share with its exact binomial interval; one drawn execution not
properly executed makes the premise fail).  It gets no record: the rules need the
conclusions too.  Both targets write to ``figures/premises/``.
"""
from __future__ import annotations

import numpy as np

from . import claim, frame
from .table import TABLE, constant
from .rules import mean_se, theorem

#: Tolerance of the theorem checks: eta >= 0.95 and W_Pi >= 0.95 W* for "properly executed
#: with confidence 1", at most 5 % one-way pairs for "symmetric", at least 95 % of the
#: held-out runs for "the bound holds".
THEORY_TOL = constant("C14", "THEORY_TOL")
#: Theorem 1 (iii), infinitely many tasks, is reported as the policies the library still
#: gained over its last this many tasks.
LAST = constant("C14", "LAST")
#: A bound with eta below this is under half of delta W*: nearly free to pass (reported).
WEAK_ETA = constant("C15", "WEAK_ETA")


def _d(delta) -> str:
    return f"{float(delta):g}"


def _pc(x) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{100 * x:.0f} %"


# ------------------------------------------------------------------ the measurements
def proper(th, d: int) -> np.ndarray:
    """Which PRQ-Learning executions at delta index d are properly executed with
    confidence 1 (eta >= 0.95 and W_Pi >= 0.95 W*; an eta not measurable is not)."""
    eta = np.asarray(th.eta[d], dtype=float)
    ok = np.isfinite(eta)
    return ok & (np.where(ok, eta, 0) >= 1 - THEORY_TOL) & (np.nan_to_num(th.optimal[d]) >= 1 - THEORY_TOL)


def one_way_fraction(pairs, one_way) -> float:
    """The share of the pairs similar in at least one direction that are similar in one only."""
    return float(one_way / pairs) if pairs else 0.0


def theorem1(th) -> dict:
    """Theorem 1's premises and result per delta, and Theorem 2's level: delta -> {"i", "ii",
    "iii", "result", "theorem2"}."""
    out = {}
    for d, delta in enumerate(th.deltas):
        eta = np.asarray(th.eta[d], dtype=float)
        fin = eta[np.isfinite(eta)]
        ex = np.asarray(th.eta_exact[:, d], dtype=float)
        p = proper(th, d)
        size = np.asarray(th.lib_size[d])
        last = min(LAST, size.shape[1] - 1)
        basis = np.asarray(th.basis_i[d]) & np.asarray(th.basis_ii[d])
        i = {"holds": bool(p.all()), "fraction_proper": float(p.mean()),
             "eta_median": float(np.median(fin)) if fin.size else float("nan"),
             "eta_q10": float(np.percentile(fin, 10)) if fin.size else float("nan"),
             "eta_min": float(fin.min()) if fin.size == eta.size else 0.0,
             "eta_nan": int(eta.size - fin.size),
             "eta_at_least": float(np.mean(np.nan_to_num(eta) >= 1 - THEORY_TOL)),
             "eta_one_median": float(np.nanmedian(th.eta_one[d])),
             "optimal_median": float(np.nanmedian(th.optimal[d])),
             "exact_pass": float(np.mean(np.nan_to_num(ex) >= 1 - THEORY_TOL)),
             "exact_median": float(np.nanmedian(ex)) if np.isfinite(ex).any() else float("nan")}
        f = one_way_fraction(th.sim_pairs[d], th.sim_one_way[d])
        ii = {"holds": f <= THEORY_TOL, "one_way_fraction": f, "similar_pairs": int(th.sim_pairs[d]),
              "one_way": int(th.sim_one_way[d]),
              "one_way_fraction_raw": one_way_fraction(th.sim_pairs_raw[d], th.sim_one_way_raw[d])}
        iii = {"holds": False, "tasks": int(size.shape[1]), "last": int(last),
               "added_last": float((size[:, -1] - size[:, -1 - last]).mean())}
        result = {"holds": bool(basis.all()), "basis_fraction": float(basis.mean()),
                  "condition_i_fraction": float(np.mean(th.basis_i[d])),
                  "condition_ii_fraction": float(np.mean(th.basis_ii[d])),
                  "similar_pairs_mean": float(np.mean(th.similar_pairs[d])),
                  "pairs_tested_mean": float(np.mean(th.pairs_tested[d])),
                  "pairs_untested_mean": float(np.mean(th.pairs_untested[d])),
                  "uncovered_mean": float(np.mean(th.uncovered[d])),
                  "outside_mean": float(np.mean(th.outside[d]))}
        t2 = {}
        for r in ("strict", "median"):
            b = np.asarray(getattr(th, f"t2_basis_{r}")[d], dtype=float)
            t2[r] = {"eta": float(getattr(th, f"t2_eta_{r}")[d]),
                     "level": float(getattr(th, f"t2_level_{r}")[d]),
                     "basis_fraction": None if np.isnan(b).any() else float(b.mean())}
        out[float(delta)] = {"i": i, "ii": ii, "iii": iii, "result": result, "theorem2": t2}
    return out


def theorem3(th) -> dict:
    """Eq. 8 on the held-out runs per delta: delta -> numbers."""
    t1 = theorem1(th)
    out = {}
    for d, delta in enumerate(th.deltas):
        e3 = np.asarray(th.eta3[d], dtype=float)
        holds = np.asarray(th.holds[d], dtype=bool)
        weak = ~(np.nan_to_num(e3, nan=-1.0) >= WEAK_ETA)  # NaN: no confidence at all
        c = t1[float(delta)]
        opt3 = np.asarray(th.optimal3[d], dtype=float)
        optimal_share = float(np.mean(np.nan_to_num(opt3) >= 1 - THEORY_TOL))
        out[float(delta)] = {
            "fraction": float(holds.mean()), "fraction_eta1": float(np.mean(th.holds_eta1[d])),
            "holds": bool(holds.mean() >= 1 - THEORY_TOL),
            "premise": bool(c["result"]["holds"] and optimal_share == 1.0),
            "optimal_share": optimal_share,
            "basis_fraction": c["result"]["basis_fraction"], "fraction_proper": c["i"]["fraction_proper"],
            "eta_median": float(np.nanmedian(e3)) if np.isfinite(e3).any() else float("nan"),
            "eta_nan": int(np.isnan(e3).sum()), "eta_below_half": float(weak.mean()),
            "fraction_eta_at_least_half": float(holds[~weak].mean()) if (~weak).any() else None,
            "W_omega_mean": float(np.mean(th.W_omega[d])), "bound_mean": float(np.nanmean(th.bound[d])),
            "bound_eta1_mean": float(np.mean(th.bound_eta1[d])), "runs": int(holds.size)}
    return out


# ------------------------------------------------------------------ the values
def values(th) -> dict:
    """The per-execution values C14 and C15 read, per delta, once (claim id -> name -> array):
    ``proper:<d>`` (every PRQ-Learning run of the execution properly executed), ``basis:<d>``
    (its final library a delta-Basis-Library), ``optimal3:<d>`` (every held-out run of its
    library within 5 % of optimal), ``holds3:<d>`` (Eq. 8 on each of its held-out runs);
    ``fixed:ii:<d>``, premise (ii), is measured over the pairs of tasks, not per execution."""
    out = {"fixed:deltas": np.asarray(th.deltas, dtype=float)}
    for d, delta in enumerate(th.deltas):
        k = _d(delta)
        out[f"proper:{k}"] = proper(th, d).reshape(len(th.basis_i[d]), -1).all(axis=1)
        out[f"basis:{k}"] = np.asarray(th.basis_i[d], dtype=bool) & np.asarray(th.basis_ii[d], dtype=bool)
        out[f"optimal3:{k}"] = (np.nan_to_num(np.asarray(th.optimal3[d], dtype=float)) >= 1 - THEORY_TOL).reshape(
            len(th.basis_i[d]), -1).all(axis=1)
        out[f"holds3:{k}"] = np.asarray(th.holds[d], dtype=bool).reshape(len(th.basis_i[d]), -1)
        out[f"fixed:ii:{k}"] = np.bool_(one_way_fraction(th.sim_pairs[d], th.sim_one_way[d]) <= THEORY_TOL)
    return {"C14": out, "C15": dict(out)}


# ------------------------------------------------------------------ what a record reports
def _premises_text(t1: dict, tested: list) -> str:
    """Theorems 1-2 at each delta: each premise's measured value beside its threshold, the
    result's, and Theorem 2's level; first where the premises hold (or that they hold nowhere)."""
    def t2(v):
        return "; ".join(f"{r} η {t['eta']:.2f}: 2ηδ = {t['level']:.2f}"
                         + (" > 1" if t["basis_fraction"] is None else f", basis in {_pc(t['basis_fraction'])}")
                         for r, t in v["theorem2"].items())

    parts = [f"δ = {_d(d)}: (i) properly executed in {_pc(v['i']['fraction_proper'])} of "
             f"executions (needs 100 %; η median {v['i']['eta_median']:.2f}, W_Π/W* median "
             f"{v['i']['optimal_median']:.2f}; an exact estimator would pass "
             f"{_pc(v['i']['exact_pass'])} from the references' noise alone); (ii) one-way "
             f"{_pc(v['ii']['one_way_fraction'])} of {v['ii']['similar_pairs']} similar pairs "
             f"(needs ≤ 5 %; point estimates {_pc(v['ii']['one_way_fraction_raw'])}); (iii) "
             f"{v['iii']['added_last']:.1f} policies added over the last {v['iii']['last']} tasks; "
             f"result: δ-Basis-Library in {_pc(v['result']['basis_fraction'])} of executions "
             f"(Definition 8 (i) in {_pc(v['result']['condition_i_fraction'])}, (ii) in "
             f"{_pc(v['result']['condition_ii_fraction'])}); Theorem 2: {t2(v)}"
             for d, v in t1.items()]
    if tested:
        failing = [_d(d) for d in tested if not t1[d]["result"]["holds"]]
        head = "premises hold at δ = " + ", ".join(_d(d) for d in tested)
        return head + ". " + "; ".join(parts) + (f"; fails at δ = {', '.join(failing)}." if failing else ".")
    fails = [("(i)" if not v["i"]["holds"] else "") + (" (ii)" if not v["ii"]["holds"] else "")
             for v in t1.values()]
    concl = [d for d, v in t1.items() if v["result"]["holds"]]
    return ("the premises hold at no δ (failing: "
            + ", ".join(f"δ = {_d(d)} {f.strip()}" for d, f in zip(t1, fails))
            + "); the conclusion "
            + (f"held anyway at δ = {', '.join(_d(d) for d in concl)}" if concl else
               "did not hold either, at any δ")
            + ". " + "; ".join(parts) + ".")


def _premises_ours(t1: dict) -> str:
    return (f"proper {', '.join(_pc(v['i']['fraction_proper']) for v in t1.values())}; one-way "
            f"{', '.join(_pc(v['ii']['one_way_fraction']) for v in t1.values())}; δ-basis "
            f"{', '.join(_pc(v['result']['basis_fraction']) for v in t1.values())} "
            f"(δ = {', '.join(_d(d) for d in t1)})")


def _bound_text(t3: dict, tested: list) -> str:
    """Theorem 3 (Eq. 8) at each delta: the share of held-out runs above the bound, and the
    premise's measured shares; first where the premise holds (or at which deltas Eq. 8 held anyway)."""
    parts = [f"δ = {_d(d)}: W_Ω > ηδW* in {_pc(v['fraction'])} of {v['runs']} runs (η median "
             f"{v['eta_median']:.2f}; η < 0.5 or not measurable in {_pc(v['eta_below_half'])}, the "
             f"others pass in {_pc(v['fraction_eta_at_least_half'])}), > δW* (η = 1) in "
             f"{_pc(v['fraction_eta1'])}; premise: δ-basis in {_pc(v['basis_fraction'])} of the "
             f"executions, optimal in {_pc(v['optimal_share'])} of the runs" for d, v in t3.items()]
    if tested:
        failing = [_d(d) for d in tested if not t3[d]["holds"]]
        return ("premise holds at δ = " + ", ".join(_d(d) for d in tested) + ". "
                + "; ".join(parts) + (f"; fails at δ = {', '.join(failing)}." if failing else "."))
    held = [_d(d) for d, v in t3.items() if v["holds"]]
    failed = [_d(d) for d, v in t3.items() if not v["holds"]]
    best = max(t3.values(), key=lambda v: v["basis_fraction"])
    opt = max(t3.values(), key=lambda v: v["optimal_share"])
    return ("the premise holds at no δ (δ-Basis-Libraries in "
            f"{_pc(best['basis_fraction'])} of the executions at best, learned policies within 5 % "
            f"of optimal in {_pc(opt['optimal_share'])} of the held-out runs at best); Eq. 8 held "
            "anyway (≥ 95 % of the held-out runs) at "
            + (f"δ = {', '.join(held)}" if held else "no δ")
            + (f" and failed at δ = {', '.join(failed)}" if failed else "")
            + ". " + "; ".join(parts) + ".")


def _bound_ours(t3: dict) -> str:
    return (f"W_Ω > ηδW* in {', '.join(_pc(v['fraction']) for v in t3.values())} "
            f"(δ = {', '.join(_d(d) for d in t3)})")


#: A theorem's report (its table entry's ``report``): its measurement (per delta), how its
#: evidence is written from it and the deltas tested, and its short value.
REPORTS = {"theorem1": (theorem1, _premises_text, _premises_ours),
           "theorem3": (theorem3, _bound_text, _bound_ours)}


def verdict(cid: str, th) -> dict:
    """One theorem's record (C14 or C15): the verdict and parts of the table's judge
    (:func:`prlib.paper.claims.rules.theorem`) on :func:`values`, with its report's
    measurement as ``measured`` and evidence."""
    measure, text, ours = REPORTS[TABLE[cid]["judge"]["report"]]
    m, data = measure(th), values(th)[cid]
    v, parts, tested_k = theorem(cid, data)
    tested = [d for d in m if _d(d) in tested_k]
    return claim(cid, {_d(d): x for d, x in m.items()}, v, text(m, tested), ours=ours(m), parts=parts,
                 data=data, runs=len(data[f"basis:{_d(th.deltas[0])}"]))


def check(th) -> list[dict]:
    """C14 and C15 from :func:`prlib.paper.experiments.sec52_theory.theorems`' result."""
    if np.asarray(th.eta).ndim != 3 or np.asarray(th.eta).shape[0] != len(th.deltas):
        raise ValueError("th: expected a Theorems result with eta [delta, execution, position]")
    return [verdict(cid, th) for cid in ("C14", "C15")]


def numbers(th, per_run: bool = False) -> dict:
    """The key numbers of the readings matrix, per delta: ``thm1_eta_<d>`` (eta of the
    PRQ-Learning executions, those measurable), ``thm1_proper_<d>`` (share properly
    executed), ``thm3_eq8_<d>`` (share of held-out runs with W_Omega > eta delta W*)."""
    out = {}
    for d, delta in enumerate(th.deltas):
        eta = np.asarray(th.eta[d], dtype=float)
        out[f"thm1_eta_{_d(delta)}"] = mean_se(eta[np.isfinite(eta)], per_run)
        out[f"thm1_proper_{_d(delta)}"] = mean_se(proper(th, d).astype(float), per_run)
        out[f"thm3_eq8_{_d(delta)}"] = mean_se(np.asarray(th.holds[d], dtype=float), per_run)
    return out


# ------------------------------------------------------------------ tables
def table_optimal(opt):
    """W* of the tasks and of the held-out tasks (Definition 6), beside its bounds."""
    import pandas as pd

    rows = []
    for label, sl in (("tasks", slice(0, opt.n_tasks)), ("held-out tasks", opt.held_out)):
        W, up, bfs = opt.W[sl], opt.upper[sl], opt.bfs[sl]
        rows.append({"goals": label, "n": len(W), "W* mean": f"{W.mean():.3f}",
                     "W* range": f"{W.min():.3f}–{W.max():.3f}", "largest SE": f"{opt.se[sl].max():.4f}",
                     "W* / valid bound": f"{np.mean(W / up):.3f} (max {np.max(W / up):.3f})",
                     "W* / naive BFS": f"{np.mean(W / bfs):.3f} (max {np.max(W / bfs):.3f})"})
    return frame(rows, "goals")


def table_symmetry(th):
    """Premise (ii): how far the reuse distance and delta-similarity are from symmetric."""
    import pandas as pd

    a = th.asymmetry()
    t1 = theorem1(th)
    rows = [{"": "‖D − Dᵀ‖ / ‖D + Dᵀ‖", "paper": "0 (symmetric)",
             "ours": f"{a['relative']:.3f} (noise alone {a['noise_relative']:.3f}; split-half r "
                     f"{a['split_half_r']:.2f}; pairs beyond {th.z:g} SE {_pc(a['significant_fraction'])})"}]
    rows += [{"": f"one-way similar pairs, δ = {_d(d)}", "paper": "0 (symmetric)",
              "ours": f"{_pc(v['ii']['one_way_fraction'])} of {v['ii']['similar_pairs']} "
                      f"(point estimates {_pc(v['ii']['one_way_fraction_raw'])})"} for d, v in t1.items()]
    return frame(rows, "")


def table_proper(th):
    """Premise (i): eta of PRQ-Learning inside PLPR (Eq. 7) and W_Pi / W*, per delta."""
    import pandas as pd

    rows = [{"δ": _d(d), "η median (10 % q.)": f"{v['i']['eta_median']:.2f} ({v['i']['eta_q10']:.2f})",
             "η, θ with K = 1": f"{v['i']['eta_one_median']:.2f}",
             "W_Π / W* median": f"{v['i']['optimal_median']:.2f}",
             "η ≥ 0.95": _pc(v["i"]["eta_at_least"]), "properly executed": _pc(v["i"]["fraction_proper"]),
             "exact estimator: η ≥ 0.95": _pc(v["i"]["exact_pass"]), "paper": "every execution"}
            for d, v in theorem1(th).items()]
    return frame(rows, "δ")


def table_theorem1(th):
    """Theorems 1-2 (C14): each premise and the result beside what the theorem assumes or states."""
    import pandas as pd

    rows = []
    for d, v in theorem1(th).items():
        t2 = v["theorem2"]["median"]
        rows.append({"δ": _d(d), "(i) properly executed": _pc(v["i"]["fraction_proper"]),
                     "(ii) one-way pairs": _pc(v["ii"]["one_way_fraction"]),
                     f"(iii) added, last {LAST}": f"{v['iii']['added_last']:.1f}",
                     "δ-Basis-Library": _pc(v["result"]["basis_fraction"]),
                     "Def. 8 (i) / (ii)": f"{_pc(v['result']['condition_i_fraction'])} / "
                                          f"{_pc(v['result']['condition_ii_fraction'])}",
                     "2ηδ-basis (median η)": ("> 1" if t2["basis_fraction"] is None else
                                              f"{_pc(t2['basis_fraction'])} at {t2['level']:.2f}")})
    df = frame(rows, "δ")
    df.loc["paper"] = ["100 % (assumed)", "0 (assumed)", "∞ tasks (assumed)", "100 %", "100 %", "100 %"]
    return df


def table_theorem3(th):
    """Theorem 3 (C15): Eq. 8 on the held-out tasks beside the theorem's premise."""
    import pandas as pd

    rows = [{"δ": _d(d), "premise": "holds" if v["premise"] else "fails",
             "W_Ω mean": f"{v['W_omega_mean']:.3f}", "ηδW* mean": f"{v['bound_mean']:.3f}",
             "W_Ω > ηδW*": _pc(v["fraction"]), "η < 0.5": _pc(v["eta_below_half"]),
             "W_Ω > δW* (η = 1)": _pc(v["fraction_eta1"])} for d, v in theorem3(th).items()]
    df = frame(rows, "δ")
    df.loc["paper"] = ["assumed", "—", "—", "every new task", "—", "—"]
    return df


def table(th):
    """C14 and C15 in one small table: the premises and the conclusions per delta."""
    import pandas as pd

    t1, t3 = theorem1(th), theorem3(th)
    return frame([{"δ": _d(d), "C14 premises (i), (ii)": f"{_pc(v['i']['fraction_proper'])}, "
                          f"{_pc(v['ii']['one_way_fraction'])} one-way",
                          "C14 δ-basis": _pc(v["result"]["basis_fraction"]),
                          "C15 W_Ω > ηδW*": _pc(t3[d]["fraction"])} for d, v in t1.items()], "δ")
