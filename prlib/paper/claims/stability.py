"""A verdict's stability at the paper's scale: how often a draw of the paper's 10
runs from a longer run gives each verdict.

The longer run (100 repetitions, ``figures/repetitions100/``) decides a verdict;
its per-run values (``runs.npz``, written by the notebooks through
:func:`prlib.paper.claims.write_section`) let every rule be applied again to random
subsets of 10 of its runs: :data:`SUBSETS` subsets, drawn without replacement
from the named stream :data:`STREAM`.  The share of subsets giving each verdict
is the verdict's stability.  Each claim's rule is the table's judge on its values
(:data:`prlib.paper.claims.rules.RULES`); values named ``fixed:…`` are not per-run and
are kept whole.  ``python -m prlib.paper.claims.stability [folder]`` recomputes it.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ... import streams
from ..paths import FIGURES
from ...results import save_json
from . import PAPER_RUNS
from .rules import RULES, judge

#: Random subsets of the runs per claim (at least 1000).
SUBSETS = 1000
#: The named stream the subsets are drawn from (under the paper's root seed).
STREAM = "claims/stability/subsets"
ROOT_SEED = 2013


def load(path: Path) -> dict:
    """``runs.npz`` -> {claim id: {name: array}} (no pickle)."""
    out: dict = {}
    with np.load(path, allow_pickle=False) as z:
        for k in z.files:
            cid, name = k.split("/", 1)
            out.setdefault(cid, {})[name] = z[k]
    return out


def subset(data: dict, idx_of) -> dict:
    """The values of the runs ``idx_of(n)`` picks, for every per-run array of length n."""
    return {k: (v if k.startswith("fixed:") or np.ndim(v) == 0 else v[idx_of(len(v))]) for k, v in data.items()}


def batch(data: dict, picks: dict) -> dict:
    """The values of every subset at once: a per-run array of n runs becomes (size, subsets,
    ...) with the runs ``picks[n]`` (subsets x size) picks; ``fixed:`` values stay whole."""
    return {k: (v if k.startswith("fixed:") or np.ndim(v) == 0 else np.moveaxis(v[picks[len(v)]], 0, 1))
            for k, v in data.items()}


def shares(cid: str, data: dict, size: int = PAPER_RUNS, subsets: int = SUBSETS,
           seed: int = ROOT_SEED) -> dict:
    """{verdict: share} over ``subsets`` random ``size``-run subsets of ``data`` (each
    distinct number of runs gets its own draw of indices; shares sum to 1).  The rule's
    tests run on every subset at once where it has ``readings_of``, else one by one."""
    fn = RULES[cid.partition("@")[0]]  # a record on another setting (C14@...) has its claim's rule
    lengths = sorted({len(v) for k, v in data.items() if not k.startswith("fixed:") and np.ndim(v) > 0})
    if not lengths:  # nothing per run (a measurement): every subset gives the same verdict
        return {fn.from_data(data)["verdict"]: 1.0}
    if min(lengths) < size:
        raise ValueError(f"size: {cid} has {min(lengths)} runs, fewer than the subsets' {size}")
    rng = np.random.default_rng(streams.seed(seed, f"{STREAM}/{cid}"))
    picks = {n: np.sort(np.argsort(rng.random((subsets, n)), axis=1)[:, :size], axis=1) for n in lengths}
    if fn.readings_of is not None:
        verdicts = list(judge(fn.readings_of(batch(data, picks)))["verdict"])
    else:
        verdicts = [fn.from_data(subset(data, lambda n, i=i: picks[n][i]))["verdict"] for i in range(subsets)]
    counts: dict = {}
    for v in verdicts:
        counts[str(v)] = counts.get(str(v), 0) + 1
    return {v: c / subsets for v, c in sorted(counts.items(), key=lambda kv: -kv[1])}


def add_stability(folder: Path) -> list[dict]:
    """Add to every record of ``folder/claims.json`` its ``stability`` (verdict -> share
    of 10-run subsets of ``folder/runs.npz``; a finding is a finding in every subset)."""
    records = json.loads((folder / "claims.json").read_text())
    data = load(folder / "runs.npz")
    for r in records:
        if r["verdict"] == "finding":
            r["stability"] = {"finding": 1.0}
        elif r["id"] in data:
            r["stability"] = shares(r["id"], data[r["id"]])
        r["stability_subsets"] = {"subsets": SUBSETS, "runs": PAPER_RUNS, "stream": STREAM}
    save_json(folder / "claims.json", records)
    return records


def text(st: dict) -> str:
    """{verdict: share} -> "reproduced 62 %, inconclusive 38 %"."""
    return ", ".join(f"{v} {100 * s:.0f} %" if s >= 0.01 or s == 0 else f"{v} < 1 %" for v, s in st.items())


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    folder = Path(argv[0]) if argv else FIGURES / "repetitions100"
    for r in add_stability(folder):
        print(f"{r['id']}: {r['verdict']}; at {PAPER_RUNS} runs: {text(r.get('stability', {}))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
