"""The factorial over the readings (prlib.paper.experiments.factorial): its enumeration,
its equivalences, and that it gives the same records locally and on a Dask cluster, and
resumes."""
import json

import pytest

from prlib.paper import config
from prlib.paper.experiments import factorial as F

TINY = """runs: 2
episodes: 60
past_episodes: 600
past_runs: 2
past_eval_episodes: 50
n_tasks: 6
deltas: [0.0, 0.25, 0.5, 0.75, 1.0]
theory_deltas: [0.25]
gpi_deltas: [1.0]
greedy_eval_episodes: 50
checkpoints: [50, 60]
lockin_runs: 2
measure_runs: 200
replicate_pairs: 10
optimal_episodes: 200
model_samples: 10
confirm: 30
learn_runs: 2
theory_eval_episodes: 50
n_held_out: 2
"""
#: A smoke-scale factorial: 2 x 2 sets, each a different dynamics.
SMOKE = {"wall": ("path", "endpoint"), "noise": ("xy", "after")}


def test_the_full_factorial_has_768_sets_holding_the_runs_of_192():
    sets = F.reading_sets()
    assert len(sets) == 2 ** 6 * 3 * 2 * 2 == 768 and sets[0] == {}
    assert len({F.name(s) for s in sets}) == 768
    assert len(F.run_sets(sets)) == 192
    # every set names only non-default values, each a valid reading
    for s in sets[:50]:
        assert all(v != getattr(config.Readings(), k) for k, v in s.items())
        config.PAPER.with_readings(**s)


def test_factors_are_checked():
    with pytest.raises(ValueError, match="factors: 'alpha' is not a reading"):
        F.reading_sets({"alpha": (0.05, 0.1)})
    with pytest.raises(ValueError, match="factors: wall must list its default 'path' first"):
        F.reading_sets({"wall": ("endpoint", "path")})


def test_sets_differing_in_curve_share_every_run():
    """``curve`` is read by no experiment, so two sets that differ only in it have the
    same cache key in every experiment: the same runs (the argument is the key)."""
    from test_experiments import all_experiments

    a = config.PAPER.with_readings(noise="after", wall="endpoint")
    b = a.with_readings(curve="running")
    assert all(e.digest(a) == e.digest(b) for e in all_experiments())
    assert F.run_key({"noise": "after", "curve": "running"}) == {"noise": "after"}


def test_alone_sets():
    assert F.alone_sets() == [{"starts": "room"}, {"policy_ties": "random"}]
    assert F.alone_sets({"wall": "endpoint"})[0] == {"wall": "endpoint", "starts": "room"}


@pytest.fixture
def tiny(tmp_path):
    p = tmp_path / "tiny.yaml"
    p.write_text(TINY)
    return str(p)


def test_a_smoke_factorial_on_a_dask_cluster_gives_the_local_results(tiny, tmp_path, monkeypatch):
    """The same 4 sets run in this process (one job) and on a LocalCluster of 2 worker
    processes, each with its own empty cache: the records are equal to the last bit."""
    distributed = pytest.importorskip("distributed")
    sets = F.reading_sets(SMOKE)
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path / "cache-local"))
    monkeypatch.setenv("PRLIB_PROGRESS", "0")
    local = F.run_factorial(sets, tiny, root=tmp_path / "local", n_jobs=1)
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path / "cache-cluster"))  # the workers inherit it
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote = F.run_factorial(sets, tiny, root=tmp_path / "cluster", scheduler=cluster.scheduler_address)
    assert any((tmp_path / "cache-cluster").iterdir())  # the cluster computed, it did not read ours
    assert [e["name"] for e in local] == [F.name(s) for s in sets]
    assert json.dumps(local, sort_keys=True) == json.dumps(remote, sort_keys=True)
    # and the four sets are four different dynamics
    assert len({json.dumps(e["numbers"], sort_keys=True) for e in local}) == 4


def test_an_interrupted_factorial_resumes_from_its_records(tiny, tmp_path, monkeypatch):
    """Records already written are read back, not recomputed; a missing one is run again
    and comes back identical."""
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("PRLIB_PROGRESS", "0")
    sets = F.reading_sets({"noise": ("xy", "along")})
    first = F.run_factorial(sets, tiny, root=tmp_path / "rec", n_jobs=1)
    kept, lost = (F.record_path(s, tmp_path / "rec") for s in sets)
    before = kept.stat().st_mtime_ns
    text = lost.read_text()
    lost.unlink()
    again = F.run_factorial(sets, tiny, root=tmp_path / "rec", n_jobs=1)
    assert kept.stat().st_mtime_ns == before and lost.read_text() == text
    assert again == first


# ------------------------------------------------------------------ the judge and the answers
def test_the_curve_reading_changes_only_how_a_window_is_read():
    import numpy as np

    from prlib.paper.claims import rules

    rows = np.arange(20.0).reshape(2, 10)
    # window: columns 6, 7 -> row 0: (6 + 7) / 2 = 6.5; running: columns 0..7 -> 3.5
    assert rules.run_means(rows, 6, 8).tolist() == [6.5, 16.5]
    assert rules.run_means(rows, 6, 8, "running").tolist() == [3.5, 13.5]
    assert rules.mean_se([1.0, 3.0], runs=True)["runs"] == [1.0, 3.0]
    assert "runs" not in rules.mean_se([1.0, 3.0])  # as the notebooks measure
    assert not hasattr(rules, "_MEASURE") and not hasattr(rules, "measuring")  # no module state
    with pytest.raises(ValueError, match="curve: must be one of window, running"):
        rules.run_means(rows, 6, 8, "cumulative")


def _entry(name, changes, holds, numbers):
    return {"name": name, "changes": changes, "settings": changes, "audited": False,
            "claims": [{"id": c, "verdict": "", "holds": h, "parts": []} for c, h in holds.items()],
            "numbers": {k: {"mean": sum(v) / len(v), "se": 0.0, "n": len(v), "runs": list(v)}
                        for k, v in numbers.items()}}


def test_r1_ranks_the_set_at_the_paper_s_values_first_with_certainty():
    from prlib.paper.claims import readings as R1

    points = {"a": (0.1, "almost 0.1"), "b": (14.0, "around 14")}
    exact = _entry("exact", {}, {"C1": True}, {"a": [0.1, 0.1, 0.1], "b": [14.0, 14.0, 14.0]})
    off = _entry("off", {"wall": "endpoint"}, {"C1": False}, {"a": [0.2, 0.19, 0.21], "b": [7.0, 7.5, 6.5]})
    r = R1.closest_sets([off, exact], points, boot=200, seed=1)
    assert r["best"] == "exact" and r["ranking"] == ["exact", "off"]
    assert r["sets"]["exact"]["distance"] < 1e-12 and r["sets"]["exact"]["first"] == 1.0
    assert r["sets"]["exact"]["claims"] == 1 and r["sets"]["off"]["claims"] == 0
    # |log 2| on both numbers, about
    assert abs(r["sets"]["off"]["distance"] - 0.693) < 0.02
    lo, hi = r["sets"]["off"]["low"], r["sets"]["off"]["high"]
    assert lo <= r["sets"]["off"]["distance"] <= hi and hi > lo


def test_r1_derives_the_increment_and_refuses_missing_runs():
    from prlib.paper.claims import readings as R1

    m = {"fig9_end_plpr": 0.24, **{k: 0.12 for k in R1.SCRATCH}}
    assert abs(R1.derived(m)["fig9_increment"] - 2.0) < 1e-12
    e = _entry("x", {}, {}, {"a": [1.0, 1.0]})
    with pytest.raises(ValueError, match="has no per-run values of b"):
        R1.closest_sets([e], {"a": (1.0, ""), "b": (1.0, "")})


def test_the_most_claims_set_breaks_ties_by_the_fewest_changes():
    a = _entry("wall=endpoint+gain=h", {"wall": "endpoint", "gain": "h"}, {"C1": True, "C2": True}, {})
    b = _entry("gain=h", {"gain": "h"}, {"C1": True, "C2": True}, {})
    c = _entry("default", {}, {"C1": True, "C2": False}, {})
    top = F.most_claims_set([a, b, c])
    assert top == {"name": "gain=h", "count": 2, "tied": ["wall=endpoint+gain=h", "gain=h"]}


def test_a_small_factorial_s_answers_agree_with_its_sets(tiny, tmp_path, monkeypatch):
    """Every claim's condition is true exactly on the sets where it holds (inconclusive ones
    free), the file round-trips with its per-run values, and a file of another version is
    refused."""
    from prlib.paper import analysis
    from prlib.results import ResultFileError

    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("PRLIB_PROGRESS", "0")
    factors = {"wall": ("path", "endpoint"), "curve": ("window", "running")}
    path = F.readings(tiny, n_jobs=1, boot=100, factors=factors, out=tmp_path / "out" / "factorial.json")
    doc = F.load(path)
    assert [e["name"] for e in doc["sets"]] == [F.name(s) for s in F.reading_sets(factors)]
    assert {e["name"] for e in doc["alone_sets"]} >= {"starts=room", "policy_ties=random"}
    assert doc["audit_subset"]["sets"][0] == "default"
    for cid, cond in doc["answers"]["conditions"].items():
        for e in doc["sets"]:
            h = analysis.holds(next(c for c in e["claims"] if c["id"] == cid))
            if h != "inconclusive":
                assert analysis.satisfies(e["settings"], cond["terms"]) == h, (cid, e["name"])
    runs = [len(v["runs"]) for v in doc["sets"][0]["numbers"].values() if "runs" in v]
    assert len(runs) >= 25 and set(runs) == {2}
    # sets judged alone: no side-by-side reading of the model in any verdict
    for e in doc["sets"]:
        for c in e["claims"]:
            assert "model" not in c.get("reading", {}).get("kind", ""), (e["name"], c["id"])
    bad = json.loads(path.read_text())
    bad["version"] = 0
    path.write_text(json.dumps(bad))
    with pytest.raises(ResultFileError, match="version 0, this prlib reads version 1"):
        F.load(path)


def test_a_group_judged_together_equals_its_sets_judged_one_by_one(tiny, tmp_path, monkeypatch):
    """judge_group judges once what reads neither measurement reading (MEASURED): the
    records must be those of each set judged alone, to the last bit."""
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("PRLIB_PROGRESS", "0")
    base = config.load(tiny).with_readings(noise="after")
    cfgs = [base.with_readings(curve=c, scratch_schedule=s)
            for c in ("window", "running") for s in ("per-task", "continued")]
    together = F.judge_group(cfgs, [True, False, False, True])
    alone = [F.judge_group([c], [a])[0] for c, a in zip(cfgs, [True, False, False, True])]
    assert json.dumps(together, sort_keys=True) == json.dumps(alone, sort_keys=True)
    # and the measurement readings do reach the records: the curve changes C1-C4's windows
    assert together[0]["numbers"]["fig2_end_greedy"] != together[2]["numbers"]["fig2_end_greedy"]
    assert together[0]["numbers"]["fig9_scratch_egreedy"] != together[1]["numbers"]["fig9_scratch_egreedy"]
    with pytest.raises(ValueError, match="share their runs"):
        F.judge_group([base, base.with_readings(wall="endpoint")], [False, False])


def test_the_committed_factorial_answers_under_which_readings_each_claim_holds():
    """figures/readings/factorial.json (make readings): 768 crossed sets, each with C1-C13
    and their parts and the key numbers, every reading in its settings, the audits where
    the subset says, and conditions that are true exactly where each claim holds."""
    from prlib.paper import analysis

    path = F.output(None)
    if not path.exists():
        pytest.skip("no figures/readings/factorial.json: run make readings")
    doc = F.load(path)
    assert doc["runs"] == 10 and len(doc["sets"]) == 768
    assert [e["name"] for e in doc["sets"]] == [F.name(s) for s in F.reading_sets()]
    for e in doc["sets"] + doc["alone_sets"]:
        assert set(e["settings"]) == set(F.FACTORS) | set(F.ALONE)
        ids = [c["id"] for c in e["claims"]]
        assert ids[:13] == list(F.CLAIMS) and all(c["parts"] for c in e["claims"])
        assert (ids[13:] == ["C14", "C15"]) == e["audited"], e["name"]
        assert len(e["numbers"]) >= 25 and all(len(v["runs"]) == 10 for k, v in e["numbers"].items()
                                                if k.startswith(("fig2", "fig4", "fig7", "fig9")))
    assert {"default", "wall=endpoint", "noise=after", "starts=room", "policy_ties=random"} <= set(
        doc["audit_subset"]["sets"])
    for cid, cond in doc["answers"]["conditions"].items():
        for e in doc["sets"]:
            h = analysis.holds(next(c for c in e["claims"] if c["id"] == cid))
            if h != "inconclusive":
                assert analysis.satisfies(e["settings"], cond["terms"]) == h, (cid, e["name"])
