"""The rules of C1-C4 (prlib.claims.sec6) and of judge() on hand-made results:
each part of each rule passing and failing, with values chosen so the outcome
follows from the rule's words alone."""
import numpy as np
import pytest

from prlib.claims import VERDICTS, claim, sec6
from prlib.claims.rules import judge, mean_se, welch_diff
from prlib.experiments.sec6_baselines import Baselines

K, RUNS = 2000, 10
NAMES = ("random", "1-greedy", "egreedy", "boltzmann")


def curve(start, end, spread=0.01, seed=0):
    """runs x K gains rising linearly from ``start`` to ``end`` with a little per-run noise."""
    rng = np.random.default_rng(seed)
    base = np.linspace(start, end, K)
    return base[None, :] + rng.normal(0, spread, (RUNS, 1))


def result(**curves):
    default = {"random": curve(0.01, 0.01), "1-greedy": curve(0.03, 0.10, seed=1),
               "egreedy": curve(0.02, 0.35, seed=2), "boltzmann": curve(0.03, 0.10, seed=3)}
    default.update(curves)
    return Baselines(np.array(NAMES), np.stack([default[n] for n in NAMES]))


def verdicts(res):
    return {r["id"]: r["verdict"] for r in sec6.check(res)}


def test_the_papers_picture_reproduces_every_claim():
    assert verdicts(result()) == {c: "reproduced" for c in ("C1", "C2", "C3", "C4")}


def test_c1_random_not_near_zero():
    assert verdicts(result(random=curve(0.05, 0.05)))["C1"] == "not reproduced"


@pytest.mark.parametrize("greedy,why", [(curve(0.03, 0.16, seed=1), "end above 0.12"),
                                        (curve(0.03, 0.05, seed=1), "end below 0.07"),
                                        (curve(0.10, 0.10, seed=1), "no rise")])
def test_c2_fails_outside_the_band_or_without_a_rise(greedy, why):
    rec = sec6.c2(result(**{"1-greedy": greedy}))
    assert rec["verdict"] == "not reproduced", why


def test_c3_boltzmann_significantly_above_fails():
    assert verdicts(result(boltzmann=curve(0.03, 0.20, seed=3)))["C3"] == "not reproduced"


def test_c4_three_outcomes():
    assert verdicts(result())["C4"] == "reproduced"
    # highest by a margin far inside the noise: the point-estimate reading only
    flat = np.full((RUNS, K), 0.10)
    noisy = np.full((RUNS, K), 0.105) + np.array([-0.05, 0.05] * (RUNS // 2))[:, None]
    res = result(egreedy=noisy, **{"1-greedy": curve(0.03, 0.10, spread=0.0)}, boltzmann=flat)
    assert verdicts(res)["C4"] == "reproduced under another reading"
    assert verdicts(result(egreedy=curve(0.02, 0.05, seed=2)))["C4"] == "not reproduced"


def test_numbers_are_the_last_200_episodes():
    res = result()
    nums = sec6.numbers(res)
    assert set(nums) == {"fig2_end_random", "fig2_end_greedy", "fig2_end_egreedy", "fig2_end_boltzmann"}
    g = res.of("egreedy")[:, -200:].mean(axis=1)
    assert nums["fig2_end_egreedy"]["mean"] == pytest.approx(g.mean())
    assert nums["fig2_end_egreedy"]["se"] == pytest.approx(g.std(ddof=1) / np.sqrt(RUNS))
    assert nums["fig2_end_egreedy"]["n"] == RUNS


def test_judge():
    assert judge({"a": {"x": True, "y": True}})[0] == "reproduced"
    v, passed, note = judge({"a": {"x": True, "y": False}, "b": {"x": True}})
    assert v == "reproduced under another reading" and passed == {"a": False, "b": True} and "b" in note
    v, _, note = judge({"a": {"x": False}, "b": {"z": False}})
    assert v == "not reproduced" and "[a] x" in note and "[b] z" in note
    with pytest.raises(ValueError, match="^parts:"):
        judge({})


def test_statistics_helpers_by_hand():
    d, se = welch_diff([1.0, 3.0], [0.0, 0.0, 0.0])
    assert d == 2.0 and se == pytest.approx(np.sqrt(2.0 / 2))
    m = mean_se([1.0, 2.0, 3.0])
    assert (m["mean"], m["n"]) == (2.0, 3) and m["se"] == pytest.approx(1 / np.sqrt(3))


def test_claim_records_refuse_unknown_ids_and_verdicts():
    assert "premises not met" in VERDICTS and "finding" in VERDICTS
    with pytest.raises(ValueError, match="^claim id:"):
        claim("C99", {}, "reproduced", "")
    with pytest.raises(ValueError, match="^verdict:"):
        claim("C1", {}, "sort of", "")
    with pytest.raises(ValueError, match="^verdict: C1 is the paper's"):
        claim("C1", {}, "finding", "")
