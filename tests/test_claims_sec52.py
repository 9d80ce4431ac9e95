"""The C14/C15 rules (prlib.paper.claims.sec52) on hand-made Theorems results: each branch
(reproduced, not reproduced, premises not met) and each premise's threshold, passed
and failed by a hand-picked margin."""
import re

import numpy as np
import pytest

from prlib.paper.claims import VERDICTS, sec52
from prlib.paper.experiments.sec52_theory import Theorems

NE, NP, NH = 4, 5, 20  # executions, PRQ-Learning positions per execution, held-out runs per execution


def text(rec: dict) -> str:
    """A record's whole evidence: its one-line summary and the details kept clause by clause."""
    return rec["evidence"] + " | " + "; ".join(rec.get("details", []))


def make(deltas=(0.25, 0.5), **over) -> Theorems:
    """A Theorems result whose premises and conclusions all hold at every delta:
    eta = 0.99, W_Pi / W* = 0.98, no one-way pairs, every library a delta-basis,
    Eq. 8 in every held-out run.  ``over`` replaces fields (arrays [delta, ...])."""
    nd = len(deltas)
    f = lambda v, *shape: np.full((nd, *shape), v, dtype=float)  # noqa: E731
    kw = dict(deltas=np.array(deltas, float), z=2.0, eta=f(0.99, NE, NP), eta_one=f(0.3, NE, NP),
              eta_exact=np.full((3, nd, NE, NP), 0.99), optimal=f(0.98, NE, NP),
              W_max_hat=f(0.2, NE, NP), W_max_ref=f(0.2, NE, NP), W_pi_hat=f(0.3, NE, NP),
              W_pi_ref=f(0.3, NE, NP), lib_size=np.tile(np.arange(1, NP + 2), (nd, NE, 1)),
              sim_pairs=f(100), sim_one_way=f(0), sim_pairs_raw=f(120), sim_one_way_raw=f(10),
              D=np.zeros((3, 3)), rooms=np.arange(3), asym=np.array([0.05, 0.02, 0.4, 0.9]), sd=0.01,
              basis_i=np.ones((nd, NE), bool), basis_ii=np.ones((nd, NE), bool),
              similar_pairs=f(0, NE), pairs_tested=f(0, NE), pairs_untested=f(0, NE),
              uncovered=f(0, NE), outside=f(10, NE), t2_eta_strict=f(0.99), t2_eta_median=f(0.99),
              t2_level_strict=2 * 0.99 * np.array(deltas), t2_level_median=2 * 0.99 * np.array(deltas),
              t2_basis_strict=f(1.0, NE), t2_basis_median=f(1.0, NE), W_omega=f(0.3, NE, NH),
              eta3=f(0.9, NE, NH), optimal3=f(1.0, NE, NH), bound=f(0.1, NE, NH),
              holds=np.ones((nd, NE, NH), bool),
              bound_eta1=f(0.12, NE, NH), holds_eta1=np.ones((nd, NE, NH), bool))
    kw.update(over)
    return Theorems(**kw)


def with_(th, field, d, index, value):
    """``th`` with ``getattr(th, field)[d][index] = value``."""
    a = np.array(getattr(th, field), copy=True)
    a[d][index] = value
    setattr(th, field, a)
    return th


def v14(th):
    return sec52.verdict("C14", th)["verdict"]


def v15(th):
    return sec52.verdict("C15", th)["verdict"]


# ------------------------------------------------------------------ C14
def test_c14_reproduced_when_the_premises_and_the_result_hold():
    r = sec52.verdict("C14", make())
    assert r["verdict"] == "reproduced" and "premises hold at δ = 0.25, 0.5" in text(r)


def test_c14_not_reproduced_when_the_premises_hold_and_one_library_is_no_basis():
    th = with_(make(), "basis_i", 1, (2,), False)  # one library at delta 0.5 fails Definition 8 (i)
    r = sec52.verdict("C14", th)
    assert r["verdict"] == "not reproduced" and "fails at δ = 0.5" in text(r)
    assert {p["part"]: p["holds"] for p in r["parts"]}["δ = 0.5: δ-Basis-Library"] is False
    assert "δ-Basis-Library in 75 %" in text(r)


@pytest.mark.parametrize("field, index, value, why", [
    ("eta", (0, 0), 0.949, "eta just below 0.95"),
    ("eta", (3, 4), np.nan, "eta not measurable"),
    ("optimal", (1, 2), 0.949, "W_Pi just below 0.95 W*"),
])
def test_c14_premise_i_fails_with_a_single_execution_not_properly_executed(field, index, value, why):
    th = make()
    for d in range(2):
        with_(th, field, d, index, value)
    r = sec52.verdict("C14", th)
    assert r["verdict"] == "premises not met", why
    # the evidence: which premise fails, by how much, and the conclusion anyway
    assert "failing: δ = 0.25 (i), δ = 0.5 (i)" in text(r)
    assert "properly executed in 95 % of executions (needs 100 %" in text(r)  # 19 of 20
    assert "the conclusion held anyway at δ = 0.25, 0.5" in text(r)
    assert r["measured"]["0.25"]["i"]["fraction_proper"] == pytest.approx(0.95)


def test_c14_premise_i_passes_at_exactly_the_threshold():
    th = make(eta=np.full((2, NE, NP), 0.95), optimal=np.full((2, NE, NP), 0.95))
    assert v14(th) == "reproduced"


def test_c14_premise_ii_symmetry_threshold_is_five_percent_of_the_similar_pairs():
    assert v14(make(sim_one_way=np.full(2, 5.0))) == "reproduced"  # 5 of 100: <= 5 %
    r = sec52.verdict("C14", make(sim_one_way=np.full(2, 6.0)))  # 6 of 100
    assert r["verdict"] == "premises not met"
    assert "failing: δ = 0.25 (ii), δ = 0.5 (ii)" in text(r)
    assert "one-way 6 % of 100 similar pairs (needs ≤ 5 %" in text(r)
    # no similar pair at all: nothing is one-way, the premise holds
    assert v14(make(sim_pairs=np.zeros(2), sim_one_way=np.zeros(2))) == "reproduced"


def test_c14_premises_not_met_says_the_conclusion_failed_too():
    th = make(sim_one_way=np.full(2, 40.0), basis_ii=np.zeros((2, NE), bool))
    r = sec52.verdict("C14", th)
    assert r["verdict"] == "premises not met"
    assert "the conclusion did not hold either, at any δ" in text(r)
    assert "δ-Basis-Library in 0 % of executions" in text(r)
    assert "readings" not in r  # no reading was judged: the theorem is not tested


def test_c14_only_the_deltas_where_the_premises_hold_decide():
    # premises fail at 0.25 (one-way pairs) and hold at 0.5; the result fails only at 0.25
    th = make(sim_one_way=np.array([30.0, 0.0]))
    th = with_(th, "basis_i", 0, (0,), False)
    r = sec52.verdict("C14", th)
    assert r["verdict"] == "reproduced" and "premises hold at δ = 0.5" in text(r)
    th = with_(th, "basis_ii", 1, (0,), False)  # then it fails where the premises hold
    assert v14(th) == "not reproduced"


def test_c14_reports_theorem_2s_level_and_iii():
    th = make(t2_level_median=np.array([0.5, 1.2]), t2_basis_median=np.array([[1, 0, 1, 0], [np.nan] * 4]))
    r = sec52.verdict("C14", th)
    assert "2ηδ = 0.50, basis in 50 %" in text(r) and "2ηδ = 1.20 > 1" in text(r)
    assert r["measured"]["0.5"]["theorem2"]["median"]["basis_fraction"] is None
    # lib_size grows by one per position: 5 policies over the last 5 of 6 positions
    assert r["measured"]["0.25"]["iii"] == {"holds": False, "tasks": NP + 1, "last": NP, "added_last": 5.0}


# ------------------------------------------------------------------ C15
def test_c15_reproduced_when_the_premise_holds_and_eq8_holds_in_95_percent():
    th = make()
    for d in range(2):
        with_(th, "holds", d, (0,), np.r_[np.zeros(4, bool), np.ones(NH - 4, bool)])  # 76 of 80
    r = sec52.verdict("C15", th)
    assert r["verdict"] == "reproduced" and "W_Ω > ηδW* in 95 % of 80 runs" in text(r)


def test_c15_not_reproduced_when_eq8_fails_where_the_premise_holds():
    th = make()
    with_(th, "holds", 1, (0,), np.zeros(NH, bool))  # 60 of 80 at delta 0.5
    r = sec52.verdict("C15", th)
    assert r["verdict"] == "not reproduced" and "fails at δ = 0.5" in text(r)
    assert {p["part"]: p["holds"] for p in r["parts"]}["δ = 0.5: Eq. 8"] is False


def test_c15_premises_not_met_says_where_eq8_held_anyway_and_where_it_failed():
    th = make(basis_i=np.zeros((2, NE), bool))  # no delta-Basis-Library: the premise fails everywhere
    with_(th, "holds", 1, (0,), np.zeros(NH, bool))
    r = sec52.verdict("C15", th)
    assert r["verdict"] == "premises not met"
    assert "Eq. 8 held anyway (≥ 95 % of the held-out runs) at δ = 0.25 and failed at δ = 0.5" in text(r)
    # Theorem 3 holds for any eta of the held-out runs: PLPR's own executions with a low
    # eta do not break its premise; a held-out run whose policy is not optimal does
    th = make()
    for d in range(2):
        with_(th, "eta", d, (0, 0), 0.5)
    assert v15(th) == "reproduced"
    for d in range(2):
        with_(th, "optimal3", d, (0, 0), 0.8)
    assert v15(th) == "premises not met"
    assert re.search(r"of optimal in 9\d % of the held-out runs at best", text(sec52.verdict("C15", th)))
    assert "δ-Basis-Libraries in 0 % of the executions at best" in text(sec52.verdict("C15", 
        make(basis_i=np.zeros((2, NE), bool))))


def test_c15_reports_the_weak_bounds_and_the_eta_1_form():
    th = make()
    for d in range(2):
        with_(th, "eta3", d, (0,), np.r_[np.full(10, 0.4), np.full(NH - 10, 0.9)])
        with_(th, "eta3", d, (1, 0), np.nan)
        with_(th, "holds_eta1", d, (0,), np.zeros(NH, bool))
    m = sec52.verdict("C15", th)["measured"]["0.25"]
    assert m["eta_below_half"] == pytest.approx(11 / 80)  # ten below 0.5, one not measurable
    assert m["eta_nan"] == 1 and m["fraction_eta1"] == pytest.approx(0.75)


# ------------------------------------------------------------------ check, numbers, tables
def test_check_numbers_and_tables():
    th = make()
    recs = sec52.check(th)
    assert [r["id"] for r in recs] == ["C14", "C15"] and all(r["verdict"] in VERDICTS for r in recs)
    n = sec52.numbers(th)
    assert set(n) == {f"{k}_{d}" for k in ("thm1_eta", "thm1_proper", "thm3_eq8") for d in ("0.25", "0.5")}
    assert n["thm1_eta_0.25"]["mean"] == pytest.approx(0.99) and n["thm1_eta_0.25"]["n"] == NE * NP
    assert n["thm3_eq8_0.5"]["mean"] == 1.0
    assert list(sec52.table_theorem1(th).index) == ["0.25", "0.5", "paper"]
    assert list(sec52.table_theorem3(th).index) == ["0.25", "0.5", "paper"]
    assert len(sec52.table_proper(th)) == 2 and len(sec52.table_symmetry(th)) == 3
    with pytest.raises(ValueError, match="th"):
        sec52.check(make(eta=np.zeros((NE, NP))))
