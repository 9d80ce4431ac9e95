"""Where the premises hold (prlib.paper.experiments.sec52_premises): C14 and C15 on other maps
and K, at a tiny scale: the settings change only K and the deltas, a setting runs on its
own map, the shares are the rules' own, the records are the claim functions' own, and
the committed results are read back only when made under the same settings."""
import json
from dataclasses import replace

import numpy as np
import pytest

from prlib import theory
from prlib.paper import config
from prlib.paper.claims import CLAIMS, VERDICTS, merge, order_key, sec52, write_section
from prlib.domain import load_map
from prlib.paper.experiments import sec52_premises as P
from prlib.paper.experiments import sec52_theory as T
from prlib.paper.experiments.sec63_plpr import plpr
from prlib.paper.paths import FIGURES, ROOT

#: A tiny scale (a few seconds a setting): 2 executions of 8 tasks, 3 new tasks; the office at
#: K = 60 and 120, four-rooms at 60.
TINY = dict(runs=2, n_tasks=8, n_held_out=3, optimal_episodes=200, model_samples=10,
            replicate_pairs=6, confirm=20, learn_runs=2, theory_eval_episodes=50,
            premise_episodes=[60, 120], premise_map_episodes=[60], episodes=60)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    import os

    os.environ["PRLIB_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    cfg = config.from_flat(TINY)
    return cfg, P.compute(cfg, progress=lambda *_: None)


def test_a_setting_changes_only_k_and_the_deltas_and_the_office_at_its_own_k_is_the_run():
    cfg = config.PAPER
    assert P.setting_config(cfg, P.Setting("office", cfg.q.episodes)) is cfg
    c = P.setting_config(cfg, P.Setting("fourrooms", 50000))
    assert c.q.episodes == 50000 and c.plpr.deltas == cfg.theory.theory_deltas
    assert replace(c, q=cfg.q, plpr=cfg.plpr, gpi=cfg.gpi) == cfg
    assert [s.name for s in P.settings(cfg)] == ["office-K2000", "office-K10000", "fourrooms-K2000",
                                                 "fourrooms-K10000"]


def test_a_setting_runs_on_its_own_map(tiny):
    cfg, _ = tiny
    s = P.Setting("fourrooms", 60)
    c = P.setting_config(cfg, s)
    fr = load_map("fourrooms")
    opt = T.optimal(c, map=s.map)
    assert all(fr.room_of(tuple(g)) >= 0 for g in opt.goals)  # every goal a four-rooms room cell
    assert opt.policy.shape[1] == fr.n_states == 13 * 13
    assert not np.array_equal(T.optimal(c, map="office").goals, opt.goals)
    with pytest.raises(ValueError, match="map: must be one of 'office', 'fourrooms'.*got 'atlantis'"):
        T.optimal(c, map="atlantis")


def test_restricting_plpr_to_the_theorems_deltas_changes_none_of_their_runs(tiny):
    """Held out: every (delta, execution) sequence has its own streams, so PLPR at the
    theorems' deltas alone gives, bit for bit, the runs of PLPR at every delta."""
    cfg, _ = tiny
    full = replace(cfg, q=replace(cfg.q, episodes=120))
    part = plpr(P.setting_config(cfg, P.Setting("office", 120)))
    whole = plpr(full)
    whole = whole.select(whole.indices(cfg.theory.theory_deltas))
    for k in ("gain", "W_max", "added", "policy", "lib_size"):
        np.testing.assert_array_equal(getattr(part, k), getattr(whole, k))


def test_the_shares_are_fractions_and_each_premise_is_its_rules_test(tiny):
    cfg, res = tiny
    assert [r["setting"] for r in res["settings"]] == [s.name for s in P.settings(cfg)]
    for r, s in zip(res["settings"], P.settings(cfg)):
        th = P.theorems(cfg, s)
        for d, (delta, v) in enumerate(r["deltas"].items()):
            assert 0 <= v["proper"] <= 1 and 0 <= v["one_way"] <= 1 and 0 <= v["basis"] <= 1
            # premise (i) recomputed from the raw arrays: eta >= 0.95 and W_Pi >= 0.95 W*
            eta, opt = np.nan_to_num(th.eta[d], nan=-1), np.nan_to_num(th.optimal[d])
            assert v["proper"] == pytest.approx(np.mean((eta >= 0.95) & (opt >= 0.95)))
            assert v["premise_i"] == (v["proper"] == 1.0)
            assert v["premise_ii"] == (v["one_way"] <= sec52.THEORY_TOL)
            assert v["c14_premises"] == (v["premise_i"] and v["premise_ii"])


def test_records_are_the_claim_functions_own_on_every_other_setting(tiny):
    cfg, res = tiny
    want = []
    for r, s in zip(res["settings"], P.settings(cfg)):
        if s == P.Setting("office", cfg.q.episodes):
            continue  # that is C14 and C15 themselves
        th = P.theorems(cfg, s)
        c14 = any(v["c14_premises"] for v in r["deltas"].values())
        c15 = any(v["c15_premise"] for v in r["deltas"].values())
        for cid, rec, tested in (("C14", sec52.verdict("C14", th), c14), ("C15", sec52.verdict("C15", th), c15)):
            assert (rec["verdict"] != "premises not met") == tested
            want.append((f"{cid}@{s.name}", rec["verdict"], rec["measured"]))
    got = [(rec["id"], rec["verdict"], rec["measured"]) for rec in res["claims"]]
    assert got == want and len(got) == 2 * (len(res["settings"]) - 1)


def test_at_names_the_setting_and_keeps_the_rules_record():
    rec = sec52.verdict("C14", _theorems_all_hold())
    out = P.at(rec, P.Setting("fourrooms", 2000))
    assert out["id"] == "C14@fourrooms-K2000" and out["setting"] == "fourrooms-K2000"
    assert out["verdict"] == rec["verdict"] == "reproduced" and out["measured"] == rec["measured"]
    assert out["ours"].startswith("fourrooms, K = 2000: ")


def test_tightness_levels_bracket_theorem_2s_level_exactly_when_the_library_is_its_basis(tiny):
    cfg, res = tiny
    for r in res["settings"]:
        for v in r["deltas"].values():
            assert v["overlap_median"] >= 0 and 0 <= v["level_in_range"] <= v["basis_at_some_level"] <= 1
            assert v["t2_level"] == pytest.approx(2 * v["t2_eta"] * float(next(
                d for d, w in r["deltas"].items() if w is v)))


def test_the_committed_file_is_read_only_under_the_papers_settings(tiny, tmp_path, monkeypatch):
    cfg, res = tiny
    p = tmp_path / "premises.json"
    assert P.load(cfg, p) is None and P.claims(None) == []  # another configuration: not run
    with pytest.raises(FileNotFoundError, match="run `make premises`"):
        P.load(config.PAPER, p)
    names = [s.name for s in P.settings(config.PAPER)]
    paper = _as_paper({**res, "settings": (res["settings"] * 2)[:len(names)]}, names)
    p.write_text(json.dumps(paper))
    assert P.load(config.PAPER, p, long=None)["claims"] == paper["claims"]
    p.write_text(json.dumps({**res, "key": P.settings_key(config.PAPER)}))  # other settings than the paper's
    with pytest.raises(ValueError, match="made under other settings.*run `make premises`"):
        P.load(config.PAPER, p, long=None)
    p.write_text(json.dumps({**res, "key": P.settings_key(cfg)}))
    with pytest.raises(ValueError, match="made under other settings.*run `make premises`"):
        P.load(config.PAPER, p, long=None)
    paper = config.PAPER
    assert P.settings_key(replace(paper, theory=replace(paper.theory, z=3.0))) != P.settings_key(paper)
    assert P.settings_key(paper.with_readings(eq4="argmax")) != P.settings_key(paper)  # PLPR reads it
    assert P.settings_key(replace(paper, band="ci")) == P.settings_key(paper)  # a plot setting: not read


def _as_paper(res, names):
    """``res`` relabelled as the paper's run of the settings ``names`` (one per row, in turn)."""
    rows = [{**r, "setting": n, "map": n.split("-K")[0], "episodes": int(n.split("-K")[1])}
            for r, n in zip(res["settings"], names)]
    at = [r["setting"] for r in res["settings"]]
    recs = [{**c, "setting": (n := names[at.index(c["setting"])]), "id": f"{c['id'].split('@')[0]}@{n}"}
            for c in res["claims"]]
    return {"key": P.settings_key(config.PAPER), "settings": rows, "claims": recs}


def test_the_long_settings_join_the_others_in_order_and_a_wrong_long_file_is_refused(tiny, tmp_path):
    cfg, res = tiny
    short, long = tmp_path / "premises.json", tmp_path / "premises-long.json"
    names = [s.name for s in P.settings(config.PAPER)]
    base = _as_paper({**res, "settings": res["settings"][:1] * len(names), "claims": []}, names)
    short.write_text(json.dumps(base))
    with pytest.raises(FileNotFoundError, match="run `make premises-long`"):
        P.load(config.PAPER, short, long)
    # a sampled setting of the tiny run, relabelled office-K50000: it lands after office-K10000
    one = {"key": P.settings_key(config.PAPER), "claims": [],
           "settings": [{**P.sampled(cfg, P.Setting("office", 120), 5), "setting": "office-K50000",
                         "episodes": 50000}]}
    long.write_text(json.dumps(one))
    both = P.load(config.PAPER, short, long)
    got = [r["setting"] for r in both["settings"]]
    assert got == ["office-K2000", "office-K10000", "office-K50000", "fourrooms-K2000", "fourrooms-K10000"]
    assert both["settings"][2] == one["settings"][0]  # read back, unchanged
    table = P.table(both)
    assert table.loc[("office-K50000", "0.25"), "δ-Basis-Library"] == "not measured"
    assert "office-K50000" not in P.table_tightness(both).index.get_level_values(0)
    # a long file holding another setting than LONG's, or made under other settings, is refused
    long.write_text(json.dumps({**one, "settings": [{**one["settings"][0], "setting": "office-K40000"}]}))
    with pytest.raises(ValueError, match="made under other settings.*run `make premises-long`"):
        P.load(config.PAPER, short, long)
    long.write_text(json.dumps({**one, "key": P.settings_key(cfg)}))
    with pytest.raises(ValueError, match="run `make premises-long`"):
        P.load(config.PAPER, short, long)


def test_the_draw_is_fixed_by_its_stream_before_any_run_and_checked():
    cfg, s = config.PAPER, P.LONG[0]
    a = P.drawn(cfg, s)
    assert a.shape == (len(cfg.theory.theory_deltas), P.LONG_SAMPLE, 2)
    np.testing.assert_array_equal(a, P.drawn(cfg, s))  # the same on rerun
    assert not np.array_equal(a, P.drawn(cfg, P.Setting("office", 10000)))  # its own stream per setting
    assert not np.array_equal(a, P.drawn(replace(cfg, seed=cfg.seed + 1), s))
    for d in a:  # distinct (execution, position >= 1) pairs inside the run
        assert len({tuple(x) for x in d.tolist()}) == len(d)
        assert (d[:, 0] >= 0).all() and (d[:, 0] < cfg.runs).all()
        assert (d[:, 1] >= 1).all() and (d[:, 1] < cfg.plpr.n_tasks).all()
    for bad in (0, 491, 2.5, True):
        with pytest.raises(ValueError, match=r"n: the executions drawn per delta must be an integer in \[1, 490\]"):
            P.drawn(cfg, s, bad)


def test_a_sampled_setting_is_the_full_runs_own_values_at_the_drawn_executions(tiny):
    """Held out: the full audit of the same setting gives, bit for bit, the eta and W_Pi / W*
    of each drawn execution, premise (i)'s share is C14's own proper() at those executions,
    and premise (ii) is the full run's own (every pair)."""
    cfg, _ = tiny
    s = P.Setting("office", 120)
    got = P.sampled(cfg, s, 9)
    th = P.theorems(cfg, s)
    full = P.summary(cfg, s, th)
    for d, (k, v) in enumerate(got["deltas"].items()):
        e, t = np.array(v["drawn"]).T
        np.testing.assert_array_equal(np.array(v["eta"], dtype=float), th.eta[d][e, t - 1])
        np.testing.assert_array_equal(np.array(v["optimal"]), th.optimal[d][e, t - 1])
        assert v["proper"] == np.mean(sec52.proper(th, d)[e, t - 1])
        assert v["one_way"] == full["deltas"][k]["one_way"] and v["premise_ii"] == full["deltas"][k]["premise_ii"]
        lo, hi = v["proper_ci"]
        assert 0 <= lo <= v["proper"] <= hi <= 1 and hi - lo > 0  # the interval holds its point
        assert v["premise_i"] is (None if v["proper_count"] == v["sample"] else False)
        assert (v["c14_premises"] is False) == (v["premise_i"] is False or not v["premise_ii"])


def test_the_long_setting_is_the_office_at_k_50000_under_the_same_rules():
    assert [s.name for s in P.LONG] == ["office-K50000"]
    assert not set(P.LONG) & set(P.settings(config.PAPER))  # not run twice
    c = P.setting_config(config.PAPER, P.LONG[0])
    assert c.q.episodes == 50000 and c.plpr.deltas == config.PAPER.theory.theory_deltas
    assert c.theory == config.PAPER.theory and c.runs == config.PAPER.runs


def test_the_committed_long_premises_are_the_papers_sample():
    data = json.loads(P.COMMITTED_LONG.read_text())
    assert data["key"] == P.settings_key(config.PAPER), "stale: run `make premises-long`"
    assert [r["setting"] for r in data["settings"]] == [s.name for s in P.LONG] and data["claims"] == []
    r = data["settings"][0]
    want = P.drawn(config.PAPER, P.LONG[0])
    for d, v in enumerate(r["deltas"].values()):
        assert v["drawn"] == want[d].tolist()  # the draw fixed by its stream, not another
        ok = [x is not None and x >= 0.95 and o >= 0.95 for x, o in zip(v["eta"], v["optimal"])]
        assert v["proper_count"] == sum(ok) and v["premise_i"] is (None if all(ok) else False)
        assert v["premise_ii"] == (v["one_way"] <= sec52.THEORY_TOL)


def test_basis_levels_are_exactly_the_levels_of_definition_8():
    rng = np.random.default_rng(5)
    for _ in range(200):
        m = int(rng.integers(3, 9))
        n = int(rng.integers(1, m + 1))
        W, Ws = rng.uniform(0, 1, (n, m)), rng.uniform(0.5, 1.5, m)
        own = rng.choice(m, n, replace=False)
        lo, hi = theory.basis_levels(W, Ws, own)
        for x in np.linspace(0, 1, 21):
            assert theory.is_basis_library(W, Ws, x, own).is_basis == (lo <= x < hi)
    with pytest.raises(ValueError, match="W_star: every W"):
        theory.basis_levels(np.ones((1, 2)), np.array([1.0, 0.0]), [0])


def test_records_on_other_settings_follow_their_claim_in_claims_json(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_OUTPUT", str(tmp_path))  # write_section's and merge's default
    rec = {"id": "x", "figure": "", "verdict": "reproduced"}
    write_section("05", [{**rec, "id": i} for i in ("C14", "C15", "C14@office-K50000",
                                                     "C14@fourrooms-K2000", "C15@fourrooms-K2000")])
    write_section("07", [{**rec, "id": "B1"}])
    write_section("04", [{**rec, "id": "C13"}])
    assert [r["id"] for r in merge()] == ["C13", "C14", "C14@office-K50000", "C14@fourrooms-K2000",
                                          "C15", "C15@fourrooms-K2000", "B1"]
    assert order_key("C9") < order_key("C10") < order_key("C14@x") < order_key("C15") < order_key("B1")


def test_the_committed_premises_are_the_papers_and_in_claims_json():
    data = json.loads((FIGURES / "premises" / "premises.json").read_text())
    assert data["key"] == P.settings_key(config.PAPER), "stale: run `make premises`"
    assert [r["setting"] for r in data["settings"]] == [s.name for s in P.settings(config.PAPER)]
    committed = {r["id"]: r for r in json.loads((FIGURES / "claims.json").read_text())}
    for rec in data["claims"]:
        base = rec["id"].split("@")[0]
        assert base in ("C14", "C15") and rec["verdict"] in VERDICTS and base in CLAIMS
        assert committed[rec["id"]]["verdict"] == rec["verdict"]
    # held out: the office at the paper's K is notebook 05's own run, so its shares are C14's own
    own = next(r for r in data["settings"] if r["setting"] == f"office-K{config.PAPER.q.episodes}")
    for d, v in own["deltas"].items():
        assert v["proper"] == pytest.approx(committed["C14"]["measured"][d]["i"]["fraction_proper"], abs=1e-4)
        assert v["one_way"] == pytest.approx(committed["C14"]["measured"][d]["ii"]["one_way_fraction"], abs=1e-4)
    # the README has one line per claim C1-C15; the verdict list has every record, settings too
    readme = (ROOT / "README.md").read_text()
    rows = readme.split("<!-- claims:start -->")[1].split("<!-- claims:end -->")[0].strip().splitlines()
    ids = [line.split("|")[1].split("(")[0].strip() for line in rows if line.startswith("| ")][2:]
    assert ids == [c for c in CLAIMS if c.startswith("C")]
    listed = (FIGURES / "verdicts.md").read_text()
    for rec in data["claims"]:
        assert f"- {rec['id']}: " in listed, rec["id"]


def _theorems_all_hold():
    from test_claims_sec52 import make

    return make()
