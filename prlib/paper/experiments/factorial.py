"""Every reading together: the full factorial over the paper's open choices.

* :data:`FACTORS`  the readings crossed and their values (the default first): with
  ``noise``, ``curve`` and ``scratch_schedule``, 2**6 x 3 x 2 x 2 = 768 reading sets.
* :func:`reading_sets`  every combination, as ``{reading: value}`` dicts of the
  readings that differ from the default (``{}`` is the default).
* :func:`run_key`  the part of a set that its runs depend on: ``curve`` is measurement
  only and ``scratch_schedule`` reaches only Fig. 9(b)'s from-scratch runs, so the 768
  sets hold the runs of :func:`run_sets`' 192 sets (plus 192 from-scratch runs).  The
  experiments' cache keys hold only the readings each reads (:mod:`.base`), so running
  a set whose runs are cached recomputes nothing.
* :func:`run_factorial`  every set through :func:`prlib.paper.sweep.sweep_unordered` (joblib: local
  cores, or a Dask cluster with ``scheduler="tcp://host:8786"``), a progress bar of
  sets done and time left, one JSON record per set under ``build/readings/factorial/``
  written atomically when the set is done, so an interrupted run resumes from there
  (and from the experiments' cache).  Each set is a pure function of its settings and
  the params file: its streams are named by the experiments, never by the worker.

What a set's record holds is its ``judge``'s business: a ``"module:function"`` taking
the :class:`prlib.paper.config.Config` of the set and returning a JSON-able dict (see
:mod:`prlib.paper.analysis` for the record interface the analyses read).  The default,
:func:`judge_claims` (:func:`judge_group` for sets that share their runs), runs the
experiments of notebooks 01-04 (05's audits on a subset) and judges the paper's claims
under the set's readings alone, with the key numbers of each section's ``numbers``.

Reading sets that are provably the same dynamics (docs/readings.md, tested):

* sets that differ only in ``curve`` run the very same experiments (no experiment
  reads it: its cache keys are equal);
* sets that differ only in ``scratch_schedule`` run the same experiments but
  Fig. 9(b)'s from-scratch runs, whose ``random`` and ``1-greedy`` strategies read
  neither epsilon nor tau and so run the same episodes under both readings;
* an experiment that does not read a reading (``first_task`` and ``nu_sec63`` outside
  Sec. 6.3, say) reuses the cached run.

``wall=path`` and ``wall=endpoint`` are *not* the same dynamics under ``noise=after``:
its unit move never crosses a third cell, but its noise step can cut a corner
(tests/test_readings.py).
"""
from __future__ import annotations

import importlib
import json
import time
from pathlib import Path

import numpy as np

from .. import config
from ..claims.readings import CLAIMS_C1_C13
from ..paths import BUILD
from ...settings import DYNAMICS_READINGS, MEASUREMENT_READINGS
from ...progress import progress
from ...results import save_json
from ..sweep import grid, sweep_unordered

#: Readings that change every run, run alone from the default (and, later, with the
#: best-fit and most-claims sets) rather than crossed.
ALONE = {k: config.ALTERNATIVES[k] for k in ("starts", "policy_ties")}
#: The readings crossed in the factorial and their values, the default first: every other.
FACTORS = {k: v for k, v in config.ALTERNATIVES.items() if k not in ALONE}
#: Readings no run depends on.
MEASUREMENT = MEASUREMENT_READINGS
#: Readings only Fig. 9(b)'s from-scratch runs depend on.
SCRATCH_ONLY = ("scratch_schedule",)
ROOT = BUILD / "readings" / "factorial"


def _check_factors(factors: dict) -> dict:
    for name, values in factors.items():
        if name not in config.ALTERNATIVES:
            raise ValueError(f"factors: {name!r} is not a reading; readings are "
                             f"{', '.join(config.ALTERNATIVES)}")
        default = getattr(config.Readings(), name)
        if not values or values[0] != default:
            raise ValueError(f"factors: {name} must list its default {default!r} first, got {values!r}")
        for v in values:
            config.Readings(**{name: v})  # a value out of the reading's range raises here
    return factors


def reading_sets(factors: dict = FACTORS) -> list[dict]:
    """Every combination of ``factors``' values, as the readings that differ from
    the default (the default set, ``{}``, first; the last factor varies fastest)."""
    factors = _check_factors(factors)
    return [{k: v for k, v in combo.items() if v != factors[k][0]} for combo in grid(**factors)]


def settings(changes: dict, factors: dict = FACTORS) -> dict:
    """A set's value of every factor (defaults filled in)."""
    return {k: changes.get(k, v[0]) for k, v in factors.items()}


def name(changes: dict) -> str:
    """The set's name: ``default`` or ``wall=endpoint+noise=after`` (Readings.name)."""
    return config.Readings(**changes).name


def run_key(changes: dict, scratch: bool = False) -> dict:
    """The readings a set's runs depend on: without the measurement readings, and
    without ``scratch_schedule`` unless ``scratch`` (Fig. 9(b)'s from-scratch runs)."""
    drop = MEASUREMENT + (() if scratch else SCRATCH_ONLY)
    return {k: v for k, v in changes.items() if k not in drop}


def run_sets(sets: list[dict]) -> list[dict]:
    """The distinct :func:`run_key` of ``sets``, in order: the sets whose runs are run."""
    seen, out = set(), []
    for s in sets:
        key = json.dumps(run_key(s), sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(run_key(s))
    return out


def alone_sets(base: dict | None = None) -> list[dict]:
    """``base`` (default: the default set) with each reading of :data:`ALONE` switched alone."""
    base = dict(base or {})
    return [{**base, k: v} for k, values in ALONE.items() for v in values[1:]]


# ------------------------------------------------------------------ one set
def _judge(spec: str):
    module, _, func = spec.partition(":")
    if not func:
        raise ValueError(f"judge: expected 'module:function', got {spec!r}")
    return getattr(importlib.import_module(module), func)


def _config(changes: dict, params: str | None):
    base = config.load(params) if params else config.PAPER
    return base.with_readings(**changes)


def settings_of(changes: dict) -> dict:
    """Every crossed or alone reading's value in the set (defaults filled in)."""
    return settings(changes, {**FACTORS, **ALONE})


def run_set(changes: dict, params: str | None = None, judge: str = f"{__name__}:judge_claims",
            audit: bool = False, n_threads: int = 1) -> dict:
    """One reading set: the configuration of ``params`` (None: the paper's) under
    ``changes``, judged by ``judge`` (with ``audit``: the theory audits too, if the judge
    takes them).  Returns the set's entry ``{name, changes, settings, audited, claims,
    numbers}`` (:mod:`prlib.paper.analysis`'s record interface).  A pure function of its
    arguments: every stream is named by an experiment, never by the worker."""
    import numba

    from ...exploration import threads

    cfg = _config(changes, params)
    fn = _judge(judge)
    with threads(min(n_threads, numba.config.NUMBA_NUM_THREADS) if n_threads else None):
        record = fn(cfg, audit=True) if audit else fn(cfg)
    return {"name": name(changes), "changes": dict(changes), "settings": settings_of(changes),
            "audited": bool(audit), **record}


#: The theory audits (notebook 05's C14, C15: 43 s of a set's 70 s on one core) run on this
#: subset of the sets, fixed before the run: the default and every alternative
#: of every reading alone; :func:`readings` adds the best-fit and the most-claims sets
#: once the factorial has named them.  Every other claim runs under every set.
def audit_subset(factors: dict = FACTORS) -> tuple:
    """The default and every alternative of every reading (crossed or alone) alone."""
    return ({},) + tuple({k: v} for k, values in {**factors, **ALONE}.items() for v in values[1:])


AUDIT_SUBSET = audit_subset()


def _slim(rec: dict) -> dict:
    """A claim record as the factorial keeps it: its verdict under the set's own
    readings, ``holds`` from its parts (all hold: True; any fails: False; else
    "inconclusive"), and each part's outcome, value and interval (the rules' words are
    those of figures/claims.json)."""
    from ..analysis import holds

    parts = [{"part": q["part"], "holds": q["holds"], "value": q["value"], "interval": q["interval"]}
             for q in rec["parts"]]
    out = {"id": rec["id"], "verdict": rec["verdict"],
           "holds": holds({"parts": {q["part"]: q for q in parts}}), "ours": rec.get("ours", ""),
           "parts": parts}
    if rec.get("reading"):
        out["reading"] = rec["reading"]
    return out


def _changes(cfg) -> dict:
    """The readings of ``cfg`` that differ from the default."""
    from dataclasses import fields

    r, d = cfg.readings, config.Readings()
    return {f.name: getattr(r, f.name) for f in fields(r) if getattr(r, f.name) != getattr(d, f.name)}


#: The label of a set's own reading in its claims' records: the same in every set, so
#: that a record does not depend on the set's name (the entry names the set).
OWN = "own"


def judge_group(cfgs: list, audits: list) -> list[dict]:
    """The judge of the full factorial, for sets that share their runs (one
    :func:`run_key`; they differ only in ``curve`` and ``scratch_schedule``): for each,
    the experiments of notebooks 01-04 (through the cache) and the paper's claims C1-C13
    judged under its readings alone, with the notebooks' rules and parts (no side-by-side
    model readings: C8 and C9 see only the set's own W_Omega, C10-C13 only its own PLPR
    run); with its ``audits`` flag also notebook 05's C14, C15.  Curves are read under the
    set's ``curve`` (passed to each rule) and every key number keeps its per-run values.  What reads neither measurement reading is judged once for the group
    (:data:`MEASURED` says which part reads which; a test checks the group's records
    against the sets judged one by one).  Returns one ``{"claims", "numbers"}`` per set,
    the numbers those of each section's ``numbers`` (the readings matrix's)."""
    from ..claims import sec6, sec52, sec61, sec62, sec63
    from ..claims import records as records_of
    from . import sec6_baselines, sec52_theory, sec61_pi_reuse, sec62_prq, sec63_plpr

    if len({json.dumps(run_key(_changes(c)), sort_keys=True) for c in cfgs}) > 1:
        raise ValueError("cfgs: a group's sets must share their runs (one run_key)")
    memo: dict = {}

    def once(part: str, cfg, fn):
        key = (part,) + tuple(getattr(cfg.readings, r) for r in MEASURED[part])
        if key not in memo:
            memo[key] = fn(cfg.readings.curve)
        return memo[key]

    def fig9b(runs, sc, curve):
        return records_of(sec63.fig9b_values(runs, sc, curve)), sec63.numbers(runs, sc, curve, per_run=True)

    out = []
    for cfg, audit in zip(cfgs, audits):
        b, src = sec6_baselines.fig2(cfg), sec61_pi_reuse.sources(cfg)
        p, ck = sec62_prq.prq(cfg), sec62_prq.checkpoints(cfg)
        runs = {OWN: sec63_plpr.plpr(cfg)}
        parts = [
            once("fig2", cfg, lambda c: (sec6.check(b, c), sec6.numbers(b, c, per_run=True))),
            once("fig3", cfg, lambda c: (sec61.check(src), sec61.numbers(src, per_run=True))),
            once("fig4", cfg, lambda c: (records_of(sec62.fig4_values(p, b, OWN, c)), {})),
            once("fig5", cfg, lambda c: (records_of(sec62.fig5_values(p, None, (OWN,), [ck])), {})),
            once("numbers62", cfg, lambda c: ([], sec62.numbers(p, c, per_run=True))),
            once("fig7-8", cfg, lambda c: (records_of(sec63.fig78_values(runs, cfg.plpr.shown_execution)), {})),
            once("fig9a", cfg, lambda c: (records_of(sec63.fig9a_values(runs, c)), {})),
            once("fig9b", cfg, lambda c: fig9b(runs, sec63_plpr.scratch(cfg), c)),
        ]
        if audit:
            th = sec52_theory.theorems(cfg)
            parts.append(once("theory", cfg, lambda c: (sec52.check(th), sec52.numbers(th, per_run=True))))
        records = [r for recs, _ in parts for r in recs]
        numbers = {k: v for _, nums in parts for k, v in nums.items()}
        out.append({"claims": [_slim(r) for r in records], "numbers": numbers})
    return out


#: The measurement readings each part of :func:`judge_group` reads (besides the runs):
#: a rule that reads a learning curve's window reads ``curve``; Fig. 9(b)'s from-scratch
#: runs are those of the set's ``scratch_schedule``.
MEASURED = {"fig2": ("curve",), "fig3": (), "fig4": ("curve",), "fig5": (), "numbers62": ("curve",),
            "fig7-8": (), "fig9a": ("curve",), "fig9b": ("curve", "scratch_schedule"), "theory": ()}


def judge_claims(cfg, audit: bool = False) -> dict:
    """:func:`judge_group` for one set."""
    return judge_group([cfg], [audit])[0]


# ------------------------------------------------------------------ many sets
#: The readings the upstream runs of a set depend on (their experiments' cache keys):
#: Fig. 2's baselines and the past policies; PRQ-Learning's runs add W_Omega and Eq. 4.
#: They are run first, once per distinct value, so that no two workers compute the same
#: run at once; the cache keys, not these tuples, decide what is reused.
DYNAMICS = DYNAMICS_READINGS
PRQ = DYNAMICS + ("w_omega", "eq4")


def record_path(changes: dict, root: Path = ROOT) -> Path:
    return Path(root) / f"{name(changes)}.json"


def _pick(changes: dict, keys) -> dict:
    return {k: v for k, v in changes.items() if k in keys}


def _warm(changes: dict, params: str | None, stage: str) -> list:
    """Run (or find cached) the upstream experiments of ``stage`` under ``changes``."""
    from ...exploration import threads
    from . import sec6_baselines, sec62_prq, sec63_plpr

    cfg = _config(changes, params)
    with threads(1):
        if stage == "past":
            sec6_baselines.fig2(cfg), sec62_prq.past(cfg)
        elif stage == "scratch":
            sec63_plpr.scratch(cfg)
        elif stage == "prq":
            sec62_prq.prq(cfg), sec62_prq.checkpoints(cfg)
        else:
            raise ValueError(f"stage: must be past, scratch or prq, got {stage!r}")
    return []


def _group(variants: list, params: str | None, judge: str, audits: list) -> list:
    """The sets of one :func:`run_key` (they differ only in measurement and in Fig. 9(b)'s
    schedule): PLPR runs once for all of them, each is judged under its own readings."""
    if judge != f"{__name__}:judge_claims":
        return [run_set(v, params, judge, a) for v, a in zip(variants, audits)]
    from ...exploration import threads

    with threads(1):
        records = judge_group([_config(v, params) for v in variants], audits)
    return [{"name": name(v), "changes": dict(v), "settings": settings_of(v), "audited": bool(a), **r}
            for v, a, r in zip(variants, audits, records)]


def _tasks(todo: list, params, judge: str, audit: set) -> list:
    """The upstream runs (stages past, scratch, prq; each distinct once) and one task per
    group of sets sharing a :func:`run_key`, the longest first."""
    def distinct(keys):
        seen, out = set(), []
        for s in todo:
            k = _pick(s, keys)
            j = json.dumps(k, sort_keys=True)
            if j not in seen:
                seen.add(j)
                out.append(k)
        return out

    warm = ([("past", k) for k in distinct(DYNAMICS)]
            + [("scratch", k) for k in distinct(DYNAMICS + SCRATCH_ONLY)]
            + [("prq", k) for k in distinct(PRQ)])
    groups: dict = {}
    for s in todo:
        groups.setdefault(json.dumps(run_key(s), sort_keys=True), []).append(s)
    groups = list(groups.values())

    def group(g):
        return (_group, {"variants": g, "params": params, "judge": judge,
                         "audits": [json.dumps(run_key(v), sort_keys=True) in audit for v in g]})

    # The longest tasks first, so that no worker idles at the end (the order changes no
    # result): groups of a reading run alone (their upstream runs are theirs only), then
    # the shared upstream runs, then the groups with theory audits, then the rest.
    alone = [g for g in groups if any(k in g[0] for k in ALONE)]
    audited = [g for g in groups if g not in alone and json.dumps(run_key(g[0]), sort_keys=True) in audit]
    rest = [g for g in groups if g not in alone and g not in audited]
    tasks = ([group(g) for g in alone] + [(_warm, {"changes": k, "params": params, "stage": st}) for st, k in warm
                                         if not any(a in k for a in ALONE)]
             + [group(g) for g in audited + rest])
    return tasks


def _call(func, kwargs):
    import os

    os.environ["PRLIB_PROGRESS"] = "0"  # a worker's own bars would interleave with the sets' bar
    return func(**kwargs)


def run_factorial(sets: list[dict], params: str | None = None,
                  judge: str = f"{__name__}:judge_claims", root: Path = ROOT,
                  scheduler: str | None = None, n_jobs: int | None = None,
                  audit: list[dict] | None = None, show_progress: bool = True) -> list[dict]:
    """Every set of ``sets`` through joblib (the engine of :mod:`prlib.paper.sweep`), one record
    file each under ``root``; sets whose record exists are read back, not run (resume).

    The upstream runs go first, each distinct one once; then one task per group of sets
    that share their runs (:func:`run_key`), each record written atomically as soon as its
    group returns, in whatever order the groups finish.  ``audit``: the sets (their
    :func:`run_key`) whose theory audits are judged too.  ``scheduler``: a Dask scheduler
    address (``tcp://host:8786``) to run on a cluster through joblib's Dask backend,
    unchanged; None: local cores (loky).  The progress bar counts sets done and shows the
    time left.  Returns the entries in the order of ``sets``."""
    import joblib

    root = Path(root)
    names = [name(s) for s in sets]
    if len(set(names)) != len(names):
        dup = next(n for i, n in enumerate(names) if n in names[:i])
        raise ValueError(f"sets: {dup!r} appears twice")
    done = {n: json.loads(record_path(s, root).read_text()) for s, n in zip(sets, names)
            if record_path(s, root).exists()}
    todo = [s for s, n in zip(sets, names) if n not in done]
    audit_keys = {json.dumps(run_key(a), sort_keys=True) for a in (audit or ())}
    tasks = _tasks(todo, params, judge, audit_keys)
    client = None
    if scheduler:
        from dask.distributed import Client

        client = Client(scheduler)
        ctx = joblib.parallel_config(backend="dask")
    else:
        ctx = joblib.parallel_config(backend="loky", n_jobs=n_jobs or -1)
    bar = progress(total=len(sets), desc="reading sets", disable_below=2) if show_progress else None
    if bar is not None and hasattr(bar, "update"):
        bar.update(len(done))
    t0 = time.perf_counter()
    try:
        with ctx:
            for entries in sweep_unordered(_call, [{"func": f, "kwargs": kw} for f, kw in tasks]):
                for e in entries:
                    save_json(record_path(e["changes"], root), e)
                    done[e["name"]] = json.loads(record_path(e["changes"], root).read_text())
                if entries and bar is not None and hasattr(bar, "update"):
                    bar.update(len(entries))
    finally:
        if bar is not None and hasattr(bar, "close"):
            bar.close()
        if client is not None:
            client.close()
    run_factorial.last_seconds = time.perf_counter() - t0
    return [done[n] for n in names]


# ------------------------------------------------------------------ the answers
#: The version of factorial.json / factorial.npz; a file of another version is refused.
VERSION = 1
#: The paper's claims judged under every set (C14, C15 only on the audit subset).
CLAIMS = CLAIMS_C1_C13
#: Why the audit subset is what it is (written into factorial.json).
AUDIT_RULE = ("the theory audits (C14, C15) run under the default, every alternative of every "
              "reading alone, and the best-fit and most-claims sets (chosen before the run); "
              "every other claim runs under every set")


def _paper_claims(entry: dict) -> dict:
    """The entry with only the claims every set has (C1-C13)."""
    return {**entry, "claims": [c for c in entry["claims"] if c["id"] in CLAIMS]}


def most_claims_set(entries: list) -> dict:
    """The set under which the most of C1-C13 hold; ties go to the set with the fewest
    readings changed from the default, then to the first in the factorial's order (a rule
    fixed before the run).  Returns ``{"name", "count", "tied": [names]}``."""
    from ..analysis import most_claims

    top = most_claims([_paper_claims(e) for e in entries])
    tied = top["sets"]
    order = {e["name"]: (len(e["changes"]), i) for i, e in enumerate(entries)}
    return {"name": min(tied, key=order.__getitem__), "count": top["count"], "tied": tied}


def _per_run_keys(entries: list) -> list:
    """The key numbers with one value per run (or execution) in every set."""
    keys = [k for k, v in entries[0]["numbers"].items() if "runs" in v]
    R = len(entries[0]["numbers"][keys[0]]["runs"]) if keys else 0
    return [k for k in keys if all(k in e["numbers"] and len(e["numbers"][k].get("runs", ())) == R
                                   for e in entries)]


def answers(crossed: list, boot: int = 1000, factors: dict = FACTORS) -> dict:
    """What notebook 06 shows, from the crossed sets: each claim's shortest exact
    condition over the readings, the claims that hold always and never, the set(s) where
    most hold, the main effects and two-way interactions of every reading on every key
    number, and R1 over every reading set (every point value the paper states, and the
    readings matrix's, :data:`prlib.paper.claims.readings.POINTS`)."""
    from .. import analysis
    from ..claims import readings as R1
    from ..claims.rules import BOOT_SEED

    view = [_paper_claims(e) for e in crossed]
    factors = dict(factors)
    keys = _per_run_keys(crossed)
    return {
        "conditions": {c: analysis.condition(view, c, factors) for c in CLAIMS},
        "always_never": analysis.always_never(view),
        "most_claims": most_claims_set(crossed),
        "effects": {k: analysis.effects(crossed, k, factors, boot=boot, seed=BOOT_SEED) for k in keys},
        "r1": R1.closest_sets(crossed, boot=boot),
        "r1_matrix": R1.closest_sets(crossed, {k: (R1.PAPER[k][0], R1.PAPER[k][1]) for k in R1.POINTS},
                                    boot=boot),
    }


def _strip_runs(entry: dict) -> dict:
    """An entry as factorial.json keeps it: each number as [mean, standard error, count]
    (the per-run values go to the .npz), each claim as its verdict, ``holds`` and each
    part's [outcome, value] (the parts' names once, in ``part_names``; the full records,
    intervals and all, stay in build/readings/factorial/).  :func:`load` expands it."""
    from ..claims import _plain

    claims = [{"id": c["id"], "verdict": c["verdict"], "holds": c["holds"],
               "parts": [[q["holds"], q["value"]] for q in c["parts"]],
               **({"reading": {k: c["reading"][k] for k in ("label", "kind")}} if c.get("reading") else {})}
              for c in entry["claims"]]
    numbers = {k: [v["mean"], v["se"], v["n"]] for k, v in entry["numbers"].items()}
    return _plain({**entry, "claims": claims, "numbers": numbers})


def _part_names(entries: list) -> dict:
    """Each claim's part names, the same in every set (checked)."""
    names: dict = {}
    for e in entries:
        for c in e["claims"]:
            got = [q["part"] for q in c["parts"]]
            if names.setdefault(c["id"], got) != got:
                raise ValueError(f"{e['name']}: {c['id']}'s parts {got} are not those of the other sets")
    return names


def _expand(entry: dict, part_names: dict) -> dict:
    claims = [{**c, "parts": [{"part": n, "holds": h, "value": v} for n, (h, v) in zip(part_names[c["id"]], c["parts"])]}
              for c in entry["claims"]]
    numbers = {k: {"mean": m, "se": se, "n": n} for k, (m, se, n) in entry["numbers"].items()}
    return {**entry, "claims": claims, "numbers": numbers}


def _write_doc(path: Path, doc: dict) -> Path:
    """factorial.json: its top-level fields indented, each reading set on one line (a
    768-set file that stays small and diffs set by set), written atomically."""
    from ...results import _atomic_write, _nan_to_none

    doc = _nan_to_none(json.loads(json.dumps(doc)))
    lines = ["{"]
    keys = list(doc)
    for i, k in enumerate(keys):
        v, end = doc[k], "," if i < len(keys) - 1 else ""
        if k in ("sets", "alone_sets"):
            body = ",\n".join("    " + json.dumps(e, ensure_ascii=False, allow_nan=False) for e in v)
            lines.append(f"  {json.dumps(k)}: [\n{body}\n  ]{end}")
        else:
            text = json.dumps(v, ensure_ascii=False, allow_nan=False, indent=1).replace("\n", "\n  ")
            lines.append(f"  {json.dumps(k)}: {text}{end}")
    text = "\n".join(lines + ["}"]) + "\n"
    _atomic_write(Path(path), lambda f: f.write(text.encode()))
    return Path(path)


def save(path: Path, doc: dict, entries: list) -> Path:
    """``doc`` to ``path`` (JSON, without the per-run values) and the per-run values of
    ``entries`` (the numbers with one value per run) to the ``.npz`` beside it: ``sets``
    (names), ``numbers`` (names) and ``runs`` [set, number, run] (NaN where a set lacks a
    number), both written atomically."""
    from ..claims import save_npz

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {**doc, "part_names": _part_names(entries)}
    R = _runs_of(entries)  # one value per run or execution; longer samples (eta, Fig. 3) are not kept
    keys = sorted({k for e in entries for k, v in e["numbers"].items() if len(v.get("runs", ())) == R})
    Y = np.full((len(entries), len(keys), R), np.nan)
    for i, e in enumerate(entries):
        for j, k in enumerate(keys):
            r = e["numbers"].get(k, {}).get("runs")
            if r is not None and len(r) == R:
                Y[i, j] = r
    save_npz(path.with_suffix(".npz"), {"version": np.array(VERSION), "sets": np.array([e["name"] for e in entries]),
                                        "numbers": np.array(keys, dtype=str), "runs": Y})
    return _write_doc(path, doc)


def load(path: Path | None = None) -> dict:
    """factorial.json (default: the paper's, figures/readings/factorial.json) with each
    entry's per-run values put back (from the ``.npz``); a file of another version, or a
    pair that does not match, is refused."""
    from ...results import ResultFileError

    path = Path(path) if path else output(None)
    if not path.exists():
        raise ResultFileError(f"{path}: no such file; make readings writes it")
    doc = json.loads(path.read_text())
    if doc.get("version") != VERSION:
        raise ResultFileError(f"{path}: version {doc.get('version')!r}, this prlib reads version "
                              f"{VERSION}; rerun make readings")
    with np.load(path.with_suffix(".npz"), allow_pickle=False) as z:
        if int(z["version"]) != VERSION:
            raise ResultFileError(f"{path.with_suffix('.npz')}: version {int(z['version'])}, expected {VERSION}")
        names, keys, Y = z["sets"].tolist(), z["numbers"].tolist(), z["runs"]
    row = {n: i for i, n in enumerate(names)}
    for key in ("sets", "alone_sets"):
        doc[key] = [_expand(e, doc["part_names"]) for e in doc.get(key, [])]
    for e in doc["sets"] + doc["alone_sets"]:
        if e["name"] not in row:
            raise ResultFileError(f"{path.with_suffix('.npz')}: no per-run values of {e['name']!r}")
        for j, k in enumerate(keys):
            if k in e["numbers"] and not np.isnan(Y[row[e["name"]], j]).any():
                e["numbers"][k]["runs"] = Y[row[e["name"]], j].tolist()
    return doc


def output(params: str | None) -> Path:
    """Where the factorial's answers go: figures/readings/factorial.json for the paper's
    settings, else build/readings/factorial/<params>/factorial.json."""
    from ..paths import FIGURES

    stem = Path(params).stem if params else "paper"
    return FIGURES / "readings" / "factorial.json" if stem == "paper" else ROOT / stem / "factorial.json"


def readings(params: str | None = None, scheduler: str | None = None, n_jobs: int | None = None,
             boot: int = 1000, show_progress: bool = True, factors: dict = FACTORS,
             out: Path | None = None) -> Path:
    """``make readings``: the full factorial under ``params`` and its answers.

    1. Every crossed set (:func:`reading_sets`) and each :data:`ALONE` reading alone from
       the default; the theory audits on :data:`AUDIT_SUBSET`.
    2. The best-fit set (R1 over every point value) and the most-claims set
       (:func:`most_claims_set`), each with each :data:`ALONE` reading switched alone, and
       their theory audits.
    3. :func:`answers`, written to :func:`output` (JSON + per-run .npz).
    Records go to ``build/readings/factorial/<params>/`` (resumable); nothing is
    overwritten there.  ``factors`` (default: every reading) and ``out`` are for smaller
    factorials (tests); the answers of a smaller one never go to figures/."""
    from ..claims import _plain
    from ..claims import readings as R1

    stem = Path(params).stem if params else "paper"
    root = ROOT / stem
    if factors != FACTORS:
        root = Path(out).parent if out else root / "partial"
    subset = audit_subset(factors)
    crossed = reading_sets(factors)
    first = run_factorial(crossed + alone_sets(), params, root=root, scheduler=scheduler,
                          n_jobs=n_jobs, audit=list(subset), show_progress=show_progress)
    entries = first[:len(crossed)]
    best = R1.closest_sets(entries, boot=boot)["best"]
    most = most_claims_set(entries)["name"]
    by_name = {e["name"]: e for e in entries}
    chosen = {"best-fit": by_name[best]["changes"], "most-claims": by_name[most]["changes"]}
    audit_keys = {json.dumps(run_key(a), sort_keys=True) for a in subset}
    extra = [s for c in chosen.values() for s in alone_sets(c)]
    extra = [s for i, s in enumerate(extra) if name(s) not in {name(t) for t in extra[:i]}
             and name(s) not in {name(t) for t in alone_sets()}]
    to_audit = [c for c in chosen.values() if json.dumps(run_key(c), sort_keys=True) not in audit_keys]
    second = run_factorial(extra, params, root=root, scheduler=scheduler, n_jobs=n_jobs,
                           show_progress=show_progress)
    audited = run_factorial(to_audit, params, root=root / "audited", scheduler=scheduler, n_jobs=n_jobs,
                            audit=to_audit, show_progress=show_progress) if to_audit else []
    for a in audited:  # the chosen sets' theory audits, added to their entries
        e = by_name[a["name"]]
        e["claims"] = e["claims"] + [c for c in a["claims"] if c["id"] not in CLAIMS]
        e["numbers"] = {**a["numbers"], **e["numbers"]}
        e["audited"] = True
    alone = first[len(crossed):] + second
    doc = {"version": VERSION, "params": stem, "runs": _runs_of(entries),
           "factors": {k: list(v) for k, v in factors.items()}, "alone": {k: list(v) for k, v in ALONE.items()},
           "audit_subset": {"rule": AUDIT_RULE, "sets": [e["name"] for e in entries + alone if e["audited"]]},
           "chosen": {k: name(v) for k, v in chosen.items()},
           "same_dynamics": SAME_DYNAMICS,
           "answers": _plain(answers(entries, boot=boot, factors=factors)),
           "sets": [_strip_runs(e) for e in entries], "alone_sets": [_strip_runs(e) for e in alone]}
    target = Path(out) if out else output(params) if factors == FACTORS else root / "factorial.json"
    return save(target, doc, entries + alone)


def _runs_of(entries: list) -> int:
    keys = _per_run_keys(entries)
    return len(entries[0]["numbers"][keys[0]]["runs"]) if keys else 0


#: Reading sets that are the same dynamics, and those that look alike but are not
#: (docs/readings.md; each a test in tests/test_factorial.py or tests/test_readings.py).
SAME_DYNAMICS = [
    "sets that differ only in curve run the same experiments (no experiment reads it: equal cache keys)",
    "sets that differ only in scratch_schedule run the same experiments but Fig. 9(b)'s from-scratch "
    "runs, where random and 1-greedy read neither epsilon nor tau and run the same episodes",
    "wall=path and wall=endpoint are not the same under noise=after: its unit move crosses no third "
    "cell, but its noise step can cut a corner (both are run)",
]


def load_repetitions100(path: Path | None = None) -> dict | None:
    """figures/readings/repetitions100.json (``make readings-100``), or None before it ran."""
    from ..paths import FIGURES

    p = Path(path) if path else FIGURES / "readings" / "repetitions100.json"
    return load(p) if p.exists() else None


def repetitions100(source: Path | None = None) -> Path:
    """``make readings-100``: the best-fit and most-claims sets that factorial.json names
    (``chosen``), run at 100 repetitions (params/repetitions100.yaml) and judged as in the
    factorial (C1-C13; the theory audits are not repeated at 100 runs), into
    ``figures/readings/repetitions100.json`` beside the default's 100-run verdicts."""
    from ..paths import FIGURES

    doc = load(source or output(None))
    chosen = {k: next(e["changes"] for e in doc["sets"] if e["name"] == v) for k, v in doc["chosen"].items()}
    sets = [{}] + [c for i, c in enumerate(chosen.values()) if c and c not in list(chosen.values())[:i]]
    entries = run_factorial(sets, "repetitions100", root=ROOT / "repetitions100")
    by = {e["name"]: e for e in entries}
    out = {"version": VERSION, "params": "repetitions100", "chosen": doc["chosen"],
           "sets": [_strip_runs(by[name(s)]) for s in sets]}
    return save(FIGURES / "readings" / "repetitions100.json", out, entries)
