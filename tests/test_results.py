"""Result files, seeds, smoothing and typed results' lookups (prlib.results), and the claim
records and claims.json written from them."""
import io
import json
import os

import numpy as np
import pytest

from prlib import results
from prlib.paper import claims
from prlib.paper.claims import rules  # noqa: F401  (a submodule: claims.rules below)
from prlib.results import ResultFileError


def test_run_seeds_reproducible_and_distinct():
    a = results.run_seeds(7, 5)
    assert a.dtype == np.uint64 and a.shape == (5,)
    assert np.array_equal(a, results.run_seeds(7, 5))
    assert len(set(a.tolist())) == 5
    assert not np.array_equal(a, results.run_seeds(8, 5))
    # a run's seed does not depend on how many runs are asked for
    assert np.array_equal(results.run_seeds(7, 3), a[:3])
    assert not np.array_equal(results.run_seeds(7, 3, 1), a[:3])


def test_npz_round_trip_bit_identical(tmp_path):
    arrays = {"a": np.random.default_rng(0).random((3, 4)), "b": np.arange(5, dtype=np.int8)}
    p = results.save_npz(tmp_path / "r.npz", arrays, {"K": 10})
    got, params = results.load_npz(p, {"K": 10})
    assert params == {"K": 10}
    for k in arrays:
        assert got[k].dtype == arrays[k].dtype and np.array_equal(got[k], arrays[k])
    assert not list(tmp_path.glob("*.tmp"))


def test_npz_refuses_other_params_and_version(tmp_path):
    p = results.save_npz(tmp_path / "r.npz", {"a": np.zeros(2)}, {"K": 10})
    with pytest.raises(ResultFileError, match="other parameters.*K"):
        results.load_npz(p, {"K": 11})
    # rewrite the metadata as if another version had written it
    with np.load(p, allow_pickle=False) as z:
        meta = json.loads(str(z["__meta__"]))
    meta["version"] = "0.0.0-other"
    np.savez(p, a=np.zeros(2), __meta__=np.array(json.dumps(meta)))
    with pytest.raises(ResultFileError, match="0.0.0-other"):
        results.load_npz(p)


def test_npz_refuses_corrupt_file(tmp_path):
    p = tmp_path / "r.npz"
    p.write_bytes(b"not a zip file")
    with pytest.raises(ResultFileError, match="not a readable"):
        results.load_npz(p)


def test_failed_write_keeps_old_file(tmp_path, monkeypatch):
    p = results.save_npz(tmp_path / "r.npz", {"a": np.ones(3)}, {})
    old_bytes = p.read_bytes()
    real_savez = np.savez
    calls = []

    def savez_dies_half_way(f, **arrays):
        # write the first half of a real archive into the temporary file, then fail
        buf = io.BytesIO()
        real_savez(buf, **arrays)
        data = buf.getvalue()
        f.write(data[: len(data) // 2])
        f.flush()
        calls.append(len(data))
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(np, "savez", savez_dies_half_way)
    with pytest.raises(OSError, match="simulated"):
        results.save_npz(p, {"a": np.zeros(1000)}, {"K": 1})
    monkeypatch.undo()
    assert calls, "save_npz did not write through np.savez"
    assert p.read_bytes() == old_bytes
    assert np.array_equal(results.load_npz(p)[0]["a"], np.ones(3))
    assert sorted(os.listdir(tmp_path)) == ["r.npz"]  # no temporary file left behind


def test_smooth_and_mean_ci():
    x = np.array([[0.0, 2.0, 4.0, 6.0]])
    assert np.allclose(results.smooth(x, 2), [[0.0, 1.0, 3.0, 5.0]])
    m, h = results.mean_ci(np.array([[0.0], [2.0]]))
    assert m[0] == 1.0 and h[0] > 0


def test_claim_record_validation():
    P = [claims.rules.exact("p", "r", True)]
    r = claims.claim("C1", {"mean": np.float64(0.0123456)}, "reproduced", "fine", parts=P)
    assert r["measured"]["mean"] == 0.0123 and r["figure"] == "Fig. 2"
    with pytest.raises(ValueError, match="verdict"):
        claims.claim("C1", {}, "passed", "", parts=P)
    with pytest.raises(ValueError, match="claim id"):
        claims.claim("C99", {}, "reproduced", "", parts=P)


def test_merge_orders_by_id(tmp_path, monkeypatch):
    P = [claims.rules.exact("p", "r", True)]
    claims.write_section("b", [claims.claim("C10", {}, "reproduced", "x", parts=P)], output=tmp_path)
    claims.write_section("a", [claims.claim("C2", {}, "not reproduced", "y", parts=P)], output=tmp_path)
    merged = claims.merge(tmp_path)
    assert [r["id"] for r in merged] == ["C2", "C10"]
    assert json.loads((tmp_path / "claims.json").read_text()) == merged


def test_a_result_looked_up_by_an_unknown_name_says_which_names_it_has():
    """Every typed result's name lookup (strategies, libraries, rules, methods) shares one error."""
    from prlib.checks import PrlibError
    from prlib.paper.experiments.sec6_baselines import Baselines

    import numpy as np
    res = Baselines(strategies=np.array(["random", "egreedy"]), gains=np.zeros((2, 1, 3)))
    assert res.of("egreedy").shape == (1, 3)
    with pytest.raises(PrlibError, match="strategy: must be one of random, egreedy, got 'greedy'"):
        res.of("greedy")
