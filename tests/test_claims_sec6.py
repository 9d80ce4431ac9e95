"""The rules of C1-C4 (prlib.paper.claims.sec6) on hand-made results: each part of each
rule holding, failing or inconclusive, with values chosen so the outcome follows
from the rule's words alone."""
import numpy as np
import pytest

from prlib.paper.claims import VERDICTS, claim, sec6
from prlib.paper.claims import record
from prlib.paper.experiments.sec6_baselines import Baselines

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


def judged(cid, res):
    """One claim's record from Fig. 2's values."""
    return record(cid, sec6.values(res)[cid])


def test_the_papers_picture_reproduces_every_claim():
    assert verdicts(result()) == {c: "reproduced" for c in ("C1", "C2", "C3", "C4")}


def test_c1_random_not_near_zero():
    assert verdicts(result(random=curve(0.05, 0.05)))["C1"] == "not reproduced"


def holds(rec):
    return {p["part"]: p["holds"] for p in rec["parts"]}


@pytest.mark.parametrize("greedy,why", [(curve(0.03, 0.16, seed=1), "end above 0.12"),
                                        (curve(0.03, 0.05, seed=1), "end below 0.07")])
def test_c2_outside_the_band_is_partial(greedy, why):
    """The band part fails, the rise holds: partially reproduced, the parts named."""
    rec = judged("C2", result(**{"1-greedy": greedy}))
    assert rec["verdict"] == "partially reproduced", why
    assert holds(rec) == {"end almost 0.1": False, "rises": True}
    assert "end almost 0.1: fails (" in rec["evidence"] and "rises: holds (" in rec["evidence"]


def test_c2_a_falling_curve_fails_the_rise():
    rec = judged("C2", result(**{"1-greedy": curve(0.15, 0.10, seed=1)}))
    assert holds(rec)["rises"] is False


def test_c2_an_interval_across_the_band_edge_is_inconclusive():
    """End mean 0.12 exactly, on the band's upper edge: its interval straddles it."""
    g = np.full((RUNS, K), 0.03)
    g[:, -200:] = 0.12 + 0.02 * np.array([-1, 1] * (RUNS // 2))[:, None]
    rec = judged("C2", result(**{"1-greedy": g}))
    assert holds(rec) == {"end almost 0.1": "inconclusive", "rises": True}
    assert rec["verdict"] == "inconclusive"


def test_c3_boltzmann_well_above_fails():
    assert verdicts(result(boltzmann=curve(0.03, 0.20, seed=3)))["C3"] == "not reproduced"


def test_c3_equivalence_is_inconclusive_with_noisy_runs():
    """Same means, a per-run spread of 0.1: the TOST cannot show |difference| < 0.03 with 10 runs,
    and the non-superiority (looser) rule cannot either: inconclusive, not "reproduced"."""
    rec = judged("C3", result(boltzmann=curve(0.03, 0.10, spread=0.1, seed=3),
                         **{"1-greedy": curve(0.03, 0.10, spread=0.1, seed=1)}))
    assert rec["verdict"] == "inconclusive"
    assert set(holds(rec).values()) == {"inconclusive"}


def test_c3_below_one_greedy_holds_only_under_the_looser_words():
    """Boltzmann 0.05 below 1-greedy: not ≈ (outside the margin), but no improvement."""
    rec = judged("C3", result(boltzmann=curve(0.0, 0.05, seed=3), **{"1-greedy": curve(0.03, 0.10, seed=1)}))
    assert rec["verdict"] == "reproduced under another reading"
    assert rec["reading"]["kind"] == "a looser rule for the claim's words"
    assert rec["reading"]["words"]["words"] == "does not offer significant improvements"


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


def test_every_record_has_its_parts_and_values_per_run():
    for rec in sec6.check(result()):
        assert rec["parts"] and all({"part", "rule", "test", "value", "interval", "holds"} <= set(p)
                                    for p in rec["parts"])
        assert rec["runs"] == RUNS and all(len(v) == RUNS for v in rec["_data"].values())
