"""The verdicts a reader relies on: every committed record of the paper's claims has
its parts (each with its test and outcome); the deciding 100-repetition run has, per
record, the share of 10-run subsets giving each verdict (summing to 1), computed from
its committed per-run values; a rule applied to its stored values gives the verdict
it gave on the run; no executed notebook cuts a cell of its tables."""
import json

import nbformat
import numpy as np
import pytest

from prlib.paper.claims import CLAIMS, stability
from prlib.paper.claims.rules import INCONCLUSIVE, RULES
from prlib.paper.paths import FIGURES, ROOT

R100 = FIGURES / "repetitions100"


def records(path):
    return json.loads(path.read_text())


@pytest.mark.parametrize("path", [FIGURES / "claims.json", R100 / "claims.json"])
def test_every_claim_record_has_its_parts(path):
    recs = [r for r in records(path) if r["id"] in CLAIMS]
    assert {r["id"] for r in recs} == set(CLAIMS)
    for r in recs:
        assert r["parts"], r["id"]
        for p in r["parts"]:
            assert p["test"] and p["holds"] in (True, False, INCONCLUSIVE), (r["id"], p)
        if r["verdict"] == "reproduced under another reading":
            assert r["reading"]["kind"] in ("a reading of the model", "a looser rule for the claim's words",
                                            "a reading of the model and a looser rule for the claim's words")


def test_every_record_of_the_deciding_run_has_its_stability():
    for r in records(R100 / "claims.json"):
        assert sum(r["stability"].values()) == pytest.approx(1.0), r["id"]
        assert r["stability_subsets"]["subsets"] >= 1000 and r["stability_subsets"]["runs"] == 10


@pytest.mark.parametrize("path", [FIGURES, R100])
def test_a_rule_on_its_stored_values_gives_the_committed_verdict(path):
    """The per-run values in runs.npz are all a rule reads: applied to them whole, each rule
    gives the verdict the notebook gave."""
    data = stability.load(path / "runs.npz")
    for r in records(path / "claims.json"):
        if r["id"] in CLAIMS:
            assert RULES[r["id"]].from_data(data[r["id"]])["verdict"] == r["verdict"], r["id"]


def test_stability_is_seeded_and_sums_to_one():
    data = stability.load(R100 / "runs.npz")["C1"]
    a = stability.shares("C1", data, subsets=50)
    assert a == stability.shares("C1", data, subsets=50) and sum(a.values()) == pytest.approx(1.0)


def test_subsets_draw_runs_not_values():
    d = {"x": np.arange(100.0), "fixed:y": np.arange(3)}
    s = stability.subset(d, lambda n: np.arange(10))
    assert list(s["x"]) == list(range(10)) and list(s["fixed:y"]) == [0, 1, 2]


def test_no_executed_notebook_cuts_a_verdict_or_evidence_cell():
    """pandas cuts a long cell with "..." at its default column width; prlib's tables of the
    claims (every cell that calls the claims' modules) lift it."""
    shown = 0
    for nb in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        for i, cell in enumerate(nbformat.read(nb, as_version=4).cells):
            if cell.cell_type != "code" or not any(m in cell.source for m in ("claims.", "verdicts.", "findings.")):
                continue
            shown += len(cell.get("outputs", []))
            for out in cell.get("outputs", []):
                text = "".join(out.get("data", {}).get("text/plain", ""))
                assert "..." not in text, f"{nb.name} cell {i}: a cut cell"
    assert shown > 20  # the verdict and evidence tables were found


@pytest.mark.parametrize("cid", [c for c in CLAIMS if RULES[c].readings_of is not None])
def test_the_batch_of_subsets_gives_each_subsets_own_verdict(cid):
    """Stability runs every test on all subsets at once; each subset's verdict must be the one
    the rule gives on that subset alone."""
    data = stability.load(R100 / "runs.npz")[cid]
    lengths = sorted({len(v) for k, v in data.items() if not k.startswith("fixed:") and np.ndim(v) > 0})
    if not lengths:
        pytest.skip(f"{cid} reads no per-run value: every subset is the whole measurement")
    rng = np.random.default_rng(7)
    picks = {n: np.sort(rng.permuted(np.tile(np.arange(n), (12, 1)), axis=1)[:, :10], axis=1) for n in lengths}
    batch = stability.judge(RULES[cid].readings_of(stability.batch(data, picks)))["verdict"]
    one = [RULES[cid].from_data(stability.subset(data, lambda n, i=i: picks[n][i]))["verdict"] for i in range(12)]
    assert list(batch) == one


def test_runs_npz_is_the_same_bytes_for_the_same_values(tmp_path):
    """A rerun that changes no number leaves runs.npz as it was (no time stamp inside)."""
    from prlib.paper.claims import save_npz
    d = {"C1/end": np.arange(10.0), "C10/fixed:labels": np.array(["default", "w_omega=greedy"])}
    a, b = save_npz(tmp_path / "a.npz", d).read_bytes(), save_npz(tmp_path / "b.npz", d).read_bytes()
    assert a == b
    with np.load(tmp_path / "a.npz", allow_pickle=False) as z:
        assert list(z["C10/fixed:labels"]) == ["default", "w_omega=greedy"]
