"""The tests every part of a rule is decided by (prlib.paper.claims.rules) and the one rule
that turns parts into a verdict: each of the three outcomes of each test, on samples
whose outcome follows from the test's definition (means and spreads set by hand),
and each verdict from its parts."""
import numpy as np
import pytest
from scipy import stats

from prlib.paper.claims import claim
from prlib.paper.claims import rules as R


def sample(mean, sd=0.01, n=10, seed=0):
    """n values with exactly this mean and (ddof=1) standard deviation."""
    z = np.random.default_rng(seed).normal(size=n)
    z = (z - z.mean()) / z.std(ddof=1)
    return mean + sd * z


def test_mean_ci_is_the_t_interval():
    x = sample(0.2, 0.05)
    m, (lo, hi) = R.mean_ci(x)
    half = stats.t.ppf(0.975, 9) * 0.05 / np.sqrt(10)
    assert m == pytest.approx(0.2) and lo == pytest.approx(0.2 - half) and hi == pytest.approx(0.2 + half)


@pytest.mark.parametrize("mean,holds", [(0.10, True), (0.0, False), (0.05, R.INCONCLUSIVE)])
def test_above_has_three_outcomes(mean, holds):
    # SE = 0.03 / sqrt(10) ~ 0.0095: 0.10 is 5 SE above 0.05, 0.0 is 5 SE below, 0.05 is on it
    assert R.above("p", "r", sample(mean, 0.03), 0.05)["holds"] == holds


def test_below_is_the_mirror():
    assert R.above("p", "r", sample(0.0, 0.01), 0.03, below=True)["holds"] is True
    assert R.above("p", "r", sample(0.06, 0.01), 0.03, below=True)["holds"] is False


def test_greater_is_the_one_sided_welch_test():
    a, b = sample(0.3, 0.05), sample(0.25, 0.05, seed=1)
    p = stats.ttest_ind(a, b, equal_var=False, alternative="greater").pvalue
    assert (R.greater("p", "r", a, b)["holds"] is True) == (p < 0.05)
    assert R.greater("p", "r", b, sample(0.5, 0.01))["holds"] is False
    assert R.greater("p", "r", sample(0.3, 0.1), sample(0.3, 0.1, seed=2))["holds"] == R.INCONCLUSIVE


def test_equivalence_needs_the_interval_inside_the_margin():
    """TOST with margin 0.03: a difference of 0 with a tiny spread is shown equivalent; the same
    with a wide spread is inconclusive (more runs could not make it fail: that is the point);
    a difference of 0.1 with a tiny spread is shown outside the margin."""
    assert R.equivalent("p", "r", sample(0.2, 0.01), sample(0.2, 0.01, seed=1), 0.03)["holds"] is True
    assert R.equivalent("p", "r", sample(0.2, 0.1), sample(0.2, 0.1, seed=1), 0.03)["holds"] == R.INCONCLUSIVE
    assert R.equivalent("p", "r", sample(0.3, 0.01), sample(0.2, 0.01, seed=1), 0.03)["holds"] is False


def test_equivalence_holds_with_more_runs_where_the_old_rule_failed():
    """A true difference of 0.01 inside the margin: with many runs "not significantly different"
    fails (it is significant), while the equivalence test holds."""
    a, b = sample(0.21, 0.02, n=400), sample(0.20, 0.02, n=400, seed=1)
    assert stats.ttest_ind(a, b, equal_var=False).pvalue < 0.05
    assert R.equivalent("p", "r", a, b, 0.03)["holds"] is True


@pytest.mark.parametrize("mean,holds", [(0.16, True), (0.25, False), (0.19, R.INCONCLUSIVE)])
def test_band_is_the_interval_against_the_band(mean, holds):
    assert R.band("p", "r", sample(mean, 0.02), 0.13, 0.19)["holds"] == holds


def test_ratio_and_median_bootstrap():
    assert R.ratio_above("p", "r", sample(0.3, 0.01), sample(0.1, 0.005), 1.7)["holds"] is True
    assert R.ratio_above("p", "r", sample(0.15, 0.01), sample(0.1, 0.005), 1.7)["holds"] is False
    assert R.median_band("p", "r", sample(400, 20), 200, 600)["holds"] is True
    assert R.median_band("p", "r", sample(900, 20), 200, 600)["holds"] is False
    a = R.ratio_above("p", "r", sample(0.3, 0.05), sample(0.1, 0.02), 2.5)
    assert a == R.ratio_above("p", "r", sample(0.3, 0.05), sample(0.1, 0.02), 2.5)  # seeded


def test_identical_runs_give_a_point_interval():
    x = np.full(10, 0.5)
    assert R.above("p", "r", x, 0.4)["holds"] is True and R.above("p", "r", x, 0.4)["interval"] == [0.5, 0.5]
    assert R.band("p", "r", x, 0.6, 0.7)["holds"] is False


def test_a_part_has_every_field():
    p = R.above("end > 0.1", "the end mean above 0.1", sample(0.2), 0.1)
    assert set(p) == {"part", "rule", "test", "value", "interval", "holds"}
    with pytest.raises(ValueError, match="^holds:"):
        R.part("p", "r", "t", 0, None, "maybe")


def P(h):
    return R.part("x", "r", "t", 0.0, None, h)


@pytest.mark.parametrize("holds,verdict", [
    ((True, True), "reproduced"), ((True, False), "partially reproduced"),
    ((True, False, R.INCONCLUSIVE), "partially reproduced"), ((False, R.INCONCLUSIVE), "not reproduced"),
    ((False, False), "not reproduced"), ((True, R.INCONCLUSIVE), "inconclusive"),
    ((R.INCONCLUSIVE,), "inconclusive")])
def test_the_verdict_rule(holds, verdict):
    assert R.verdict_of([P(h) for h in holds]) == verdict


def test_judge_names_the_kind_of_the_other_reading():
    j = R.judge({"own": {"parts": [P(False)]}, "looser": {"parts": [P(True)], "words": {"words": "like", "rule": "no harm"}}})
    assert j["verdict"] == "reproduced under another reading"
    assert j["reading"]["kind"] == "a looser rule for the claim's words" and j["reading"]["words"]["rule"] == "no harm"
    j = R.judge({"own": {"parts": [P(R.INCONCLUSIVE)]},
                 "w_omega=greedy": {"parts": [P(True)], "model": R.model_reading("w_omega=greedy")}})
    assert j["reading"]["kind"] == "a reading of the model" and j["reading"]["model"] == {"w_omega": "greedy"}
    j = R.judge({"own": {"parts": [P(True), P(False)]}, "other": {"parts": [P(False)], "model": {"a": "b"}}})
    assert j["verdict"] == "partially reproduced" and j["reading"] is None
    assert j["readings"] == {"own": "partially reproduced", "other": "not reproduced"}
    with pytest.raises(ValueError, match="^readings:"):
        R.judge({})


def test_a_claim_of_the_paper_needs_its_parts():
    with pytest.raises(ValueError, match="^parts:"):
        claim("C1", {}, "reproduced", "e")
    with pytest.raises(ValueError, match="^reading:"):
        claim("C1", {}, "reproduced under another reading", "e", parts=[P(True)])
    assert claim("B1", {}, "finding", "e") if "B1" in __import__("prlib.paper.claims", fromlist=["FINDINGS"]).FINDINGS else True


def test_a_claims_table_at_another_scale_says_so_first():
    from prlib.paper.claims import show, table
    rec = claim("C1", {}, "reproduced", "e", parts=[P(True)], runs=100)
    assert table([rec]).splitlines()[0].startswith("**At 100 runs, not the paper's scale")
    from prlib.paper.claims.evidence import verdict_line
    assert verdict_line(rec) == "C1: reproduced at 100 runs"
    assert verdict_line({**rec, "runs": 10}) == "C1: reproduced at 10 runs; not run at 100 runs"
    assert show([rec]).index.names == ["id", "part"]  # the evidence table: one row per part
    paper = claim("C1", {}, "reproduced", "e", parts=[P(True)], runs=10)
    assert table([paper]).splitlines()[0].startswith("| id |")
