"""Notebook 05, "Where the premises hold": the measurements of Theorems 1-3
(:func:`prlib.paper.experiments.sec52_theory.theorems`) again on other settings, the office at
each K of ``premise_episodes`` and each map of ``premise_maps`` at each K of
``premise_map_episodes``, judged by C14 and C15's own rules (:mod:`prlib.paper.claims.sec52`,
unchanged).

* :func:`settings`       every (map, K) setting; :func:`setting_config` its configuration:
  the paper's with K episodes per task and PLPR at ``theory_deltas`` only (the office at
  the configuration's own K is notebook 05's own run).  Each experiment of
  :mod:`~prlib.paper.experiments.sec52_theory` runs on the setting's map, cached as any other.
* :func:`summary`        per setting and delta: the premises' shares (C14's premise (i),
  properly executed; (ii), one-way pairs), whether they hold, the results, and how tight
  Theorem 2's level and Theorem 3's bound are there.
* :func:`records`        C14@<setting> and C15@<setting>, the claims records of each setting,
  built by :func:`prlib.paper.claims.sec52.verdict` itself.
* :func:`compute` / :func:`load` ``make premises`` writes both to
  ``figures/premises/premises.json`` (committed, as the 100-repetition claims are), and
  ``make premises-long`` the settings of :data:`LONG` (the office at K = 50 000) to
  ``figures/premises/premises-long.json``; notebook 05 reads both files under the paper's
  configuration, as one, and refuses a stale one.  Under any other configuration the
  premise settings are not run (``None``).
"""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ... import streams, theory
from ..claims import sec52 as rules
from ..config import PAPER
from ..paths import FIGURES
from ...results import save_json
from . import sec52_theory as T
from .sec63_plpr import orders, plpr

#: The committed results of ``make premises`` (the paper's configuration).
COMMITTED = FIGURES / "premises" / "premises.json"
#: The committed results of ``make premises-long``: the settings of :data:`LONG`.
COMMITTED_LONG = FIGURES / "premises" / "premises-long.json"
#: The experiments a setting runs (their ``reads`` make the key of :func:`settings_key`).
PIPELINE = (orders, plpr, T.optimal, T.reuse_matrix, T.audit, T.held_out, T.theorems)


@dataclass(frozen=True)
class Setting:
    """A map and a K (episodes per task); ``name`` e.g. ``fourrooms-K2000``."""

    map: str
    episodes: int

    @property
    def name(self) -> str:
        return f"{self.map}-K{self.episodes}"


#: The settings of ``make premises-long`` (ours, fixed before they ran): the office at K = 50 000.
#: In full it is 6.6e8 episodes (measured: 65 ms of CPU per 50 000-episode pi-reuse run, so about
#: 14 CPU-minutes, 7 minutes on 2 idle cores and far more on shared ones), past the 5 minutes of
#: ``make premises``: its own target measures the premises only (:func:`sampled`).
LONG = (Setting("office", 50000),)
#: PRQ-Learning executions per delta whose premise (i) ``make premises-long`` measures, drawn
#: uniformly without replacement from the 10 x 49 of the run (ours, fixed before the run).
LONG_SAMPLE = 40
#: The level of the share's interval (Clopper-Pearson, exact binomial).
LONG_LEVEL = 0.95


def drawn(cfg, s: Setting, n: int = LONG_SAMPLE) -> np.ndarray:
    """The PRQ-Learning executions of setting ``s`` whose premise (i) :func:`sampled` measures:
    per delta of ``theory_deltas``, ``n`` (execution, position >= 1) pairs drawn uniformly
    without replacement (stream ``premises/sample/<setting>``), sorted; [delta, n, 2].  They
    depend on the seed and the sizes only, never on a result."""
    ne, nt, nd = int(cfg.runs), int(cfg.plpr.n_tasks), len(cfg.theory.theory_deltas)
    total = ne * (nt - 1)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= total:
        raise ValueError(f"n: the executions drawn per delta must be an integer in [1, {total}] "
                         f"({ne} executions x {nt - 1} positions), got {n!r}")
    rng = np.random.default_rng(streams.seed(cfg.seed, f"premises/sample/{s.name}"))
    idx = np.sort(np.stack([rng.choice(total, size=int(n), replace=False) for _ in range(nd)]), axis=1)
    return np.stack([idx // (nt - 1), 1 + idx % (nt - 1)], axis=-1)


class _At:
    """The audit's context (:func:`prlib.paper.experiments.sec52_theory.audit`), its streams cut to
    the drawn executions: stream ``<group>/<kind>`` gives the seeds the full audit gives the
    positions ``at[group]`` of its ``total`` (so each drawn execution gets, bit for bit, the
    references the full audit gives it)."""

    def __init__(self, c, at: dict, total: int):
        self._c, self._at, self._total = c, at, total

    def seeds(self, name: str, n: int) -> np.ndarray:
        at = self._at[name.rsplit("/", 1)[0]]
        per = n // len(at)
        return self._c.seeds(name, self._total * per).reshape(self._total, per)[at].ravel()

    def __getattr__(self, name):
        return getattr(self._c, name)


def sampled(cfg, s: Setting, n: int = LONG_SAMPLE) -> dict:
    """The premises of setting ``s`` without the full audit: premise (i) on the executions of
    :func:`drawn`, each with the references, eta and W_Pi / W* the full run gives it (the same
    streams; the library member the reuse-gain matrix picks, as :func:`~prlib.paper.experiments.
    sec52_theory.audit` does), judged by C14's own :func:`prlib.paper.claims.sec52.proper`; premise
    (ii) on every pair, as :func:`~prlib.paper.experiments.sec52_theory.theorems` measures it.

    Per delta: the share properly executed in the sample, its exact binomial interval (of the
    share among the run's 490, which the draw estimates without bias), and premise (i):
    False when a drawn execution is not properly executed (the run has one, so premise (i),
    "every execution", fails), None (undecided) when all are.  The theorems' conclusions
    (Definition 8, Eq. 8) are not measured, so no claim record is made."""
    from scipy.stats import binomtest

    from .base import Context

    c = setting_config(cfg, s)
    run = plpr(c, map=s.map)
    run = run.select(run.indices(c.theory.theory_deltas))
    opt, M = T.optimal(c, map=s.map), T.reuse_matrix(c, map=s.map)
    ctx = Context(c, T.audit.reads, T.audit.name, s.map)
    ne, nt = run.order.shape
    pick = drawn(c, s, n)
    pol, best_pol, cells, W_hat, W_pi_hat, W_star, prefix = [], [], [], [], [], [], []
    for d, delta in enumerate(run.deltas):
        for e, t in pick[d]:
            pos, tid = run.members(d, e)
            j = int(run.order[e, t])
            i = int(np.argmax(M.W[tid[:int(np.searchsorted(pos, t))], j]))  # audit's member
            best_pol.append(run.policy[d, e, pos[i]])
            pol.append(run.policy[d, e, t])
            cells.append(opt.goals[j])
            W_hat.append(run.W_max[d, e, t])
            W_pi_hat.append(run.W_omega[d, e, t])
            W_star.append(opt.W[j])
            prefix.append(f"delta-{delta:g}")
    at = {f"delta-{delta:g}": pick[d][:, 0] * (nt - 1) + pick[d][:, 1] - 1 for d, delta in enumerate(run.deltas)}
    refs = T._references(_At(ctx, at, ne * (nt - 1)), np.array(pol), np.array(cells), np.array(best_pol), prefix)
    shape = (len(run.deltas), len(pick[0]))
    eta = theory.proper_execution(np.array(W_hat), refs["W_max_learn"], np.array(W_pi_hat),
                                  refs["W_pi"]).reshape(shape)
    optimal_ = theory.optimality(refs["W_pi"], np.array(W_star)).reshape(shape)
    n_ = opt.n_tasks
    per = {}
    for d, delta in enumerate(run.deltas):
        ok = rules.proper(_Premise(eta, optimal_), d)
        k = int(ok.sum())
        ci = binomtest(k, ok.size).proportion_ci(LONG_LEVEL, method="exact")
        sim = theory.similarity_asymmetry(M.W[:, :n_], opt.W[:n_], delta, se=float(M.sd), z=float(c.theory.z))
        f = rules.one_way_fraction(sim["similar_pairs"], sim["one_way"])
        p_i = False if k < ok.size else None
        p_ii = bool(f <= rules.THEORY_TOL)
        per[f"{float(delta):g}"] = {
            "proper": k / ok.size, "proper_ci": [float(ci.low), float(ci.high)], "proper_count": k,
            "sample": int(ok.size), "population": int(ne * (nt - 1)), "premise_i": p_i,
            "eta_median": _median(eta[d]), "optimal_median": _median(optimal_[d]),
            "one_way": f, "similar_pairs": int(sim["similar_pairs"]), "premise_ii": p_ii,
            "c14_premises": False if (p_i is False or not p_ii) else None,
            "drawn": pick[d].tolist(), "eta": [None if not np.isfinite(x) else float(x) for x in eta[d]],
            "optimal": [float(x) for x in optimal_[d]]}
    return {"setting": s.name, "map": s.map, "episodes": s.episodes, "runs": int(ne),
            "measured": "premises", "stream": f"premises/sample/{s.name}", "deltas": per}


@dataclass
class _Premise:
    """What :func:`prlib.paper.claims.sec52.proper` reads of a Theorems result: eta, W_Pi / W*."""

    eta: np.ndarray
    optimal: np.ndarray


def settings(cfg) -> list[Setting]:
    """The office at every K of ``premise_episodes``, then each map of ``premise_maps`` at
    every K of ``premise_map_episodes``."""
    p = cfg.premises
    return ([Setting("office", int(k)) for k in p.premise_episodes]
            + [Setting(m, int(k)) for m in p.premise_maps for k in p.premise_map_episodes])


def setting_config(cfg, s: Setting):
    """The configuration of setting ``s``: ``cfg`` with K = ``s.episodes`` and PLPR run at
    ``theory_deltas`` only (the libraries the theorems read); ``cfg`` itself for the office
    at its own K.  Nothing else changes: the same tasks, seeds, runs and measurements."""
    if s.map == "office" and s.episodes == cfg.q.episodes:
        return cfg
    deltas = tuple(cfg.theory.theory_deltas)
    gpi = tuple(d for d in cfg.gpi.gpi_deltas if d in deltas) or deltas[:1]  # not run; kept valid
    return replace(cfg, q=replace(cfg.q, episodes=s.episodes), plpr=replace(cfg.plpr, deltas=deltas),
                   gpi=replace(cfg.gpi, gpi_deltas=gpi))


def theorems(cfg, s: Setting) -> T.Theorems:
    """:func:`prlib.paper.experiments.sec52_theory.theorems` of setting ``s`` (cached)."""
    return T.theorems(setting_config(cfg, s), map=s.map)


def settings_key(cfg) -> str:
    """A hash of what the settings' results depend on: the root seed, the fields every
    experiment of :data:`PIPELINE` reads, and ``premise_*`` (not the code: ``make premises``
    recomputes after a change of it)."""
    reads = sorted({r for e in PIPELINE for r in e.reads} | {"premises", "theory"})
    blob = json.dumps({"seed": cfg.seed, **cfg.pick(*reads)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


# ----------------------------------------------------------------- what is reported
def _median(x) -> float | None:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else None


def tightness(cfg, s: Setting, th: T.Theorems) -> dict:
    """Theorems 2 and 3 against what was measured, per delta.

    Theorem 2: each final library is an x-Basis-Library exactly for ``overlap <= x <
    cover`` (:func:`prlib.theory.basis_levels`, point estimates); ``cover`` is the
    smallest reuse gain, as a share of W*, the library guarantees on a task outside it,
    beside the level 2 eta delta the theorem gives (eta the median over executions);
    ``basis_at_some_level`` the share of libraries that are an x-Basis-Library for some x.
    Theorem 3: W_Omega / (eta delta W*) over the held-out runs whose eta is measurable
    (> 1 where Eq. 8 holds), W_Omega / (delta W*) (eta = 1), and the share of runs with
    eta < 0.5, whose bound is under half of delta W* and nearly free."""
    c = setting_config(cfg, s)
    run = plpr(c, map=s.map)
    run = run.select(run.indices(th.deltas))
    opt, M = T.optimal(c, map=s.map), T.reuse_matrix(c, map=s.map)
    t3 = rules.theorem3(th)
    out = {}
    for d, delta in enumerate(th.deltas):
        levels = np.array([theory.basis_levels(M.W[tid], opt.W, tid)
                           for tid in (run.members(d, e)[1] for e in range(run.order.shape[0]))])
        level = float(th.t2_level_median[d])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = th.W_omega[d] / th.bound[d]
            ratio1 = th.W_omega[d] / th.bound_eta1[d]
        fin = ratio[np.isfinite(ratio)]
        out[f"{float(delta):g}"] = {
            "t2_level": level, "t2_eta": float(th.t2_eta_median[d]),
            "overlap_median": _median(levels[:, 0]), "cover_median": _median(levels[:, 1]),
            "cover_min": float(np.min(levels[:, 1])),
            "cover_over_level": _median(levels[:, 1] / level) if level > 0 else None,
            "basis_at_some_level": float(np.mean(levels[:, 0] < levels[:, 1])),
            "level_in_range": float(np.mean((levels[:, 0] <= level) & (level < levels[:, 1]))),
            "t3_ratio_median": _median(fin), "t3_ratio_min": float(fin.min()) if fin.size else None,
            "t3_ratio_eta1_median": _median(ratio1),
            "eta_below_half": t3[float(delta)]["eta_below_half"]}
    return out


def summary(cfg, s: Setting, th: T.Theorems) -> dict:
    """One setting: per delta, the premises' shares beside their thresholds, whether each
    holds (C14's and C15's own tests), the results, and :func:`tightness`."""
    t1, t3, tight = rules.theorem1(th), rules.theorem3(th), tightness(cfg, s, th)
    per = {}
    for d, v in t1.items():
        per[f"{d:g}"] = {
            "proper": v["i"]["fraction_proper"], "premise_i": v["i"]["holds"],
            "one_way": v["ii"]["one_way_fraction"], "similar_pairs": v["ii"]["similar_pairs"],
            "premise_ii": v["ii"]["holds"], "c14_premises": bool(v["i"]["holds"] and v["ii"]["holds"]),
            "basis": v["result"]["basis_fraction"], "eta_median": v["i"]["eta_median"],
            "optimal_median": v["i"]["optimal_median"],
            "c15_premise": t3[d]["premise"], "optimal_share_held_out": t3[d]["optimal_share"],
            "eq8": t3[d]["fraction"], **tight[f"{d:g}"]}
    return {"setting": s.name, "map": s.map, "episodes": s.episodes, "runs": int(th.eta.shape[1]),
            "deltas": per}


def at(record: dict, s: Setting) -> dict:
    """A claims record of :mod:`prlib.paper.claims.sec52` as the record of setting ``s``: id
    ``<id>@<setting>``, the setting named in ``ours`` and the evidence."""
    where = f"{s.map}, K = {s.episodes}"
    record = {k: v for k, v in record.items() if k != "_data"}  # the per-run values stay out of JSON
    return {**record, "id": f"{record['id']}@{s.name}", "setting": s.name,
            "ours": f"{where}: {record['ours']}", "evidence": f"{where}: {record['evidence']}"}


def records(cfg, s: Setting, th: T.Theorems) -> list[dict]:
    """C14@<setting> and C15@<setting>: the office's claim functions applied, unchanged, to the
    setting's measurements.  Where a premise holds at some delta the rule decides; where it
    holds at none the verdict is "premises not met" with the shares that say so.  None for the
    office at the configuration's own K: that is C14 and C15 themselves."""
    if setting_config(cfg, s) is cfg:
        return []
    return [at(rules.verdict(cid, th), s) for cid in ("C14", "C15")]


def compute_long(cfg, progress=print, n: int = LONG_SAMPLE) -> dict:
    """``make premises-long``: :func:`sampled` of every setting of :data:`LONG`, as
    ``{"key", "settings", "claims": []}``."""
    out = {"key": settings_key(cfg), "settings": [], "claims": []}
    for s in LONG:
        t0 = time.perf_counter()
        out["settings"].append(sampled(cfg, s, n))
        progress(f"[premises] {s.name} (premises, sampled): {time.perf_counter() - t0:.1f} s")
    return out


def compute(cfg, progress=print, which=None) -> dict:
    """Every setting of ``cfg`` (or the settings ``which``):
    ``{"key", "settings": [summary ...], "claims": [...]}`` (deterministic: the same seeds
    give the same file; the seconds go to ``progress``)."""
    out = {"key": settings_key(cfg), "settings": [], "claims": []}
    for s in settings(cfg) if which is None else which:
        t0 = time.perf_counter()
        th = theorems(cfg, s)
        out["settings"].append(summary(cfg, s, th))
        out["claims"] += records(cfg, s, th)
        progress(f"[premises] {s.name}: {time.perf_counter() - t0:.1f} s")
    return out


def _read(cfg, path: Path, target: str, names: list[str]) -> dict:
    """One committed file of :func:`compute`, refused (naming ``target``) when missing, made
    under other settings (:func:`settings_key`) or holding other settings than ``names``."""
    if not path.exists():
        raise FileNotFoundError(f"{path}: no results of the premise settings; run `{target}`")
    data = json.loads(path.read_text())
    if data.get("key") != settings_key(cfg) or [r["setting"] for r in data["settings"]] != names:
        raise ValueError(f"{path}: made under other settings than params/paper.yaml's (a setting a "
                         f"premise run reads has changed); run `{target}` to remake it")
    return data


def load(cfg, path: Path = COMMITTED, long: Path | None = COMMITTED_LONG) -> dict | None:
    """The committed results of ``make premises`` and, unless ``long`` is None, of ``make
    premises-long`` (:func:`compute` under the paper's configuration), as one, for notebook
    05: the settings map by map, by K (the office at K = 50 000 after K = 10 000), the
    records in that order.  ``None`` under another configuration (a smoke run, a reading
    set): only these targets run the settings, at the paper's scale.  A file made under
    other settings is refused, naming the command that remakes it, rather than shown as
    this configuration's."""
    if cfg != PAPER:
        return None
    data = _read(cfg, path, "make premises", [s.name for s in settings(cfg)])
    if long is None:
        return data
    more = _read(cfg, long, "make premises-long", [s.name for s in LONG])
    maps = list(dict.fromkeys(r["map"] for r in data["settings"] + more["settings"]))
    rows = sorted(data["settings"] + more["settings"], key=lambda r: (maps.index(r["map"]), r["episodes"]))
    names = [r["setting"] for r in rows]
    recs = sorted(data["claims"] + more["claims"], key=lambda r: (names.index(r["setting"]), r["id"]))
    return {"key": data["key"], "settings": rows, "claims": recs}


def claims(premises: dict | None) -> list[dict]:
    """The records of :func:`load`'s results (none when not run)."""
    return [] if premises is None else list(premises["claims"])


def show(premises: dict | None):
    """The verdicts of the other settings as a small table (:func:`prlib.paper.claims.show`)."""
    from ..claims import show as show_records

    return show_records(claims(premises)) if claims(premises) else NOT_RUN()


def write(cfg, path: Path = COMMITTED, long: bool = False) -> Path:
    """``make premises``: compute every setting and write them to ``path`` (atomically);
    ``long`` (``make premises-long``): :func:`compute_long`, by default to :data:`COMMITTED_LONG`."""
    path = COMMITTED_LONG if long and path == COMMITTED else path
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_json(path, compute_long(cfg) if long else compute(cfg))


# ----------------------------------------------------------------- tables (notebook 05)
def NOT_RUN():
    """The table shown when the premise settings were not run (another configuration)."""
    import pandas as pd

    return pd.DataFrame({"": ["not run: `make premises` runs these settings under params/paper.yaml"]})


def _pc(x) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{100 * x:.0f} %"


def _x(x, fmt="{:.2f}") -> str:
    return "—" if x is None or not np.isfinite(x) else fmt.format(x)


def table(premises: dict):
    """The premises per setting and delta beside their thresholds, and whether C14's and
    C15's premises hold there (their own tests)."""
    import pandas as pd

    if premises is None:
        return NOT_RUN()
    def row(r, d, v):
        if r.get("measured") == "premises":  # sampled: premise (i) on drawn executions only
            lo, hi = v["proper_ci"]
            return {"setting": r["setting"], "δ": d,
                    "(i) properly executed": f"{_pc(v['proper'])} of {v['sample']} drawn ({_pc(lo)}–{_pc(hi)})",
                    "(ii) one-way pairs": f"{_pc(v['one_way'])} of {v['similar_pairs']}",
                    "C14 premises": "fail" if v["c14_premises"] is False else "undecided",
                    "δ-Basis-Library": "not measured", "C15 premise": "not measured", "W_Ω > ηδW*": "not measured"}
        return {"setting": r["setting"], "δ": d, "(i) properly executed": _pc(v["proper"]),
                "(ii) one-way pairs": f"{_pc(v['one_way'])} of {v['similar_pairs']}",
                "C14 premises": "hold" if v["c14_premises"] else "fail",
                "δ-Basis-Library": _pc(v["basis"]),
                "C15 premise": "holds" if v["c15_premise"] else "fails", "W_Ω > ηδW*": _pc(v["eq8"])}

    rows = [row(r, d, v) for r in premises["settings"] for d, v in r["deltas"].items()]
    df = pd.DataFrame(rows).set_index(["setting", "δ"])
    df.loc[("theorem", "—"), :] = ["100 %", "≤ 5 %", "—", "100 %", "—", "≥ 95 %"]
    return df


def table_tightness(premises: dict, where: str = "all"):
    """How tight Theorem 2's level and Theorem 3's bound are (:func:`tightness`), per
    setting and delta (``where="premises"``: only where C14's premises hold)."""
    import pandas as pd

    if premises is None:
        return NOT_RUN()
    rows = [{"setting": r["setting"], "δ": d, "2ηδ (median η)": _x(v["t2_level"]),
             "basis for x in (median)": f"[{_x(v['overlap_median'])}, {_x(v['cover_median'])})",
             "cover / 2ηδ": _x(v["cover_over_level"]), "a basis at some x": _pc(v["basis_at_some_level"]),
             "2ηδ in range": _pc(v["level_in_range"]),
             "W_Ω / ηδW* (median, min)": f"{_x(v['t3_ratio_median'])}, {_x(v['t3_ratio_min'])}",
             "W_Ω / δW*": _x(v["t3_ratio_eta1_median"]), "η < 0.5": _pc(v["eta_below_half"])}
            for r in premises["settings"] for d, v in r["deltas"].items()
            if r.get("measured") != "premises" and (where == "all" or v["c14_premises"])]
    return pd.DataFrame(rows).set_index(["setting", "δ"]) if rows else pd.DataFrame()
