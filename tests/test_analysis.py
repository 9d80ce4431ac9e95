"""prlib.paper.analysis on synthetic records whose answers are known by construction."""
import itertools
import random

import numpy as np
import pytest

from prlib.paper import analysis as A

FACTORS = {"wall": ("path", "endpoint"), "noise": ("xy", "along", "after"), "gain": ("h-1", "h")}


def entries(rule, factors=FACTORS, numbers=None):
    """One entry per combination; claim "C" holds by ``rule(settings)``."""
    out = []
    for combo in itertools.product(*factors.values()):
        s = dict(zip(factors, combo))
        h = rule(s)
        out.append({"name": "+".join(f"{k}={v}" for k, v in s.items()), "settings": s,
                    "claims": [{"id": "C", "verdict": "x", "holds": h}],
                    "numbers": numbers(s) if numbers else {}})
    return out


def test_one_term_of_two_literals_whatever_the_other_reading():
    """C holds iff wall=endpoint and noise≠after: one term of two literals, whatever gain."""
    es = entries(lambda s: s["wall"] == "endpoint" and s["noise"] != "after")
    c = A.condition(es, "C")
    assert c["condition"] == "wall=endpoint and noise≠after"
    assert (c["holds"], c["fails"], c["inconclusive"], c["missing"]) == (4, 8, 0, 0)


def test_xor_needs_two_terms():
    es = entries(lambda s: (s["wall"] == "endpoint") != (s["gain"] == "h"))
    c = A.condition(es, "C")
    assert sorted(c["terms"]) == ["wall=endpoint and gain=h-1", "wall=path and gain=h"]


def test_always_never_and_set_membership():
    assert A.condition(entries(lambda s: True), "C")["condition"] == "always"
    assert A.condition(entries(lambda s: False), "C")["condition"] == "never"
    c = A.condition(entries(lambda s: s["noise"] in ("xy", "after")), "C")
    assert c["condition"] == "noise≠along"
    big = {"noise": ("a", "b", "c", "d")}
    c = A.condition(entries(lambda s: s["noise"] in ("a", "b"), big), "C")
    assert c["condition"] == "noise∈{a, b}"


def test_inconclusive_sets_are_dont_cares_unless_asked():
    """Holds where wall=endpoint and noise=xy, inconclusive where wall=endpoint and
    noise=along: as don't-cares the condition can be noise≠after; counted as failures
    it must be noise=xy."""
    def rule(s):
        if s["wall"] == "endpoint" and s["noise"] == "along":
            return "inconclusive"
        return s["wall"] == "endpoint" and s["noise"] == "xy"
    es = entries(rule)
    assert A.condition(es, "C")["condition"] == "wall=endpoint and noise≠after"
    assert A.condition(es, "C", inconclusive="false")["condition"] == "wall=endpoint and noise=xy"


def _brute_force(on, off, sizes):
    """The fewest terms, then literals, of any set of cubes covering ``on`` and no ``off``."""
    cubes = [c for c in itertools.product(*[range(1, 1 << n) for n in sizes])
             if not any(all(m >> p[j] & 1 for j, m in enumerate(c)) for p in off)]
    inside = {c: {p for p in on if all(m >> p[j] & 1 for j, m in enumerate(c))} for c in cubes}
    for k in range(1, len(on) + 1):
        best = None
        for combo in itertools.combinations(cubes, k):
            if set().union(*(inside[c] for c in combo)) == on:
                lits = sum(A._literals(c, sizes) for c in combo)
                best = lits if best is None else min(best, lits)
        if best is not None:
            return k, best


@pytest.mark.parametrize("seed", range(12))
def test_the_condition_is_exact_and_as_short_as_brute_force(seed):
    """On random truth tables over 2 x 3 x 2 sets: the printed condition is true exactly
    where the claim holds (checked by an evaluator of the words), and no set of cubes
    is shorter (exhaustive search)."""
    rng = random.Random(seed)
    table = {combo: rng.random() < 0.4 for combo in itertools.product(*FACTORS.values())}
    es = entries(lambda s: table[tuple(s.values())])
    c = A.condition(es, "C")
    for e in es:
        assert A.satisfies(e["settings"], c["terms"]) == e["claims"][0]["holds"], (c, e["name"])
    sizes = (2, 3, 2)
    on = {tuple(FACTORS[f].index(e["settings"][f]) for f in FACTORS) for e in es if e["claims"][0]["holds"]}
    off = {tuple(FACTORS[f].index(e["settings"][f]) for f in FACTORS) for e in es if not e["claims"][0]["holds"]}
    if on and off:
        terms = c["terms"]
        lits = sum(t.count(" and ") + 1 for t in terms)
        assert (len(terms), lits) == _brute_force(on, off, sizes)


def test_holds_from_parts_and_verdicts():
    assert A.holds({"parts": {"a": {"holds": True}, "b": {"holds": True}}}) is True
    assert A.holds({"parts": {"a": {"holds": True}, "b": {"holds": False}}}) is False
    assert A.holds({"parts": {"a": {"holds": True}, "b": {"holds": "inconclusive"}}}) == "inconclusive"
    assert A.holds({"verdict": "reproduced"}) is True and A.holds({"verdict": "not reproduced"}) is False
    with pytest.raises(ValueError, match="holds: must be true, false or 'inconclusive'"):
        A.holds({"holds": "maybe"})


def test_always_never_and_most_claims():
    es = entries(lambda s: s["wall"] == "endpoint")
    for e in es:
        e["claims"] += [{"id": "D", "holds": True}, {"id": "E", "holds": False},
                        {"id": "F", "holds": e["settings"]["noise"] == "xy"}]
    assert A.always_never(es) == {"all": ["D"], "none": ["E"]}
    top = A.most_claims(es)
    assert top["count"] == 3 and sorted(top["sets"]) == ["wall=endpoint+noise=xy+gain=h",
                                                         "wall=endpoint+noise=xy+gain=h-1"]


def _y(s):
    return (1.0 + 0.5 * (s["wall"] == "endpoint") + 0.2 * (s["noise"] == "after")
            + 0.3 * (s["wall"] == "endpoint" and s["gain"] == "h"))


def test_effects_recover_a_known_model_paired_over_runs():
    """y = 1 + 0.5 [endpoint] + 0.2 [after] + 0.3 [endpoint and h], plus a run effect shared
    by every set (common random numbers): the wall's main effect is 0.5 + 0.3 / 2, the
    wall x gain interaction 0.3, noise=after 0.2, every other effect 0; the paired
    intervals have no width, since the run effect cancels in every contrast."""
    run_effect = np.array([0.1, -0.2, 0.05, 0.3, -0.25])
    es = entries(lambda s: True, numbers=lambda s: {"y": {"mean": _y(s), "se": 0.1, "n": 5,
                                                          "runs": (_y(s) + run_effect).tolist()}})
    fx = A.effects(es, "y")
    assert fx["main"]["wall=endpoint"]["effect"] == pytest.approx(0.65)
    assert fx["main"]["noise=after"]["effect"] == pytest.approx(0.2)
    assert fx["main"]["noise=along"]["effect"] == pytest.approx(0.0, abs=1e-12)
    assert fx["interaction"]["wall=endpoint × gain=h"]["effect"] == pytest.approx(0.3)
    assert fx["interaction"]["wall=endpoint × noise=after"]["effect"] == pytest.approx(0.0, abs=1e-12)
    w = fx["main"]["wall=endpoint"]
    assert w["high"] - w["low"] == pytest.approx(0.0, abs=1e-12)
    assert w["interval"] == "paired bootstrap over runs"


def test_effects_without_runs_use_independent_normal_intervals():
    """With only means and se = 0.1 in all 12 sets, the main effect of wall is a
    difference of two means of 6 sets: se = 0.1 sqrt(2/6), half-width 1.96 se."""
    es = entries(lambda s: True, numbers=lambda s: {"y": {"mean": _y(s), "se": 0.1, "n": 10}})
    w = A.effects(es, "y")["main"]["wall=endpoint"]
    assert w["effect"] == pytest.approx(0.65)
    assert (w["high"] - w["low"]) / 2 == pytest.approx(1.959964 * 0.1 * (2 / 6) ** 0.5, rel=1e-5)


def test_effects_need_a_full_factorial():
    es = entries(lambda s: True, numbers=lambda s: {"y": {"mean": 1.0, "se": 0.1, "n": 2}})
    with pytest.raises(ValueError, match="not a full factorial"):
        A.effects(es[:-1], "y", factors=FACTORS)
