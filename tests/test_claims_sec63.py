"""The rules of C10-C13 (prlib.paper.claims.sec63) on hand-made PLPRRun / Scratch results:
each part passing and failing, the readings logic, the key numbers.

Every execution e gets the offset OFFS[e] added to its gains, the same for every
delta and strategy, so a difference of means between two of them is exact and its
Welch SE is known by hand: var(OFFS, ddof=1) = 0.0005 / 3, so the SE of a
difference of two means over 4 executions is sqrt(2 * 0.0005 / 3 / 4) = 0.009129
and the 95 % t-interval of one mean is ± t(0.975, 3) * 0.0129 / 2 = ± 0.0205.
Library sizes are the same in every execution unless an array is given: they are
compared exactly.
"""
import numpy as np
import pytest

from prlib.paper.claims import sec63 as v
from prlib.domain import OFFICE
from prlib.paper.experiments.sec63_plpr import PLPRRun, Scratch

DELTAS = (0.0, 0.25, 0.5, 0.75, 1.0)
NE, NT = 4, 50
OFFS = np.array([-0.015, -0.005, 0.005, 0.015])
SE_DIFF = np.sqrt(2 * OFFS.var(ddof=1) / NE)
PAPER_SIZES = (1, 14, 25, 40, 48)
PAPER_END = (0.16, 0.25, 0.25, 0.25, 0.25)


def goals(core_rooms):
    """NT goal cells: task i < len(core_rooms) in room core_rooms[i], the others spread over
    the rooms (each a distinct cell of its room)."""
    rooms = list(core_rooms) + [i % OFFICE.n_rooms for i in range(NT - len(core_rooms))]
    used: dict = {}
    out = []
    for r in rooms:
        k = used.get(r, 0)
        used[r] = k + 1
        out.append(OFFICE.room_cells(r)[k])
    return np.array(out)


def run(sizes=PAPER_SIZES, end=PAPER_END, start=0.15, core_rooms=range(14)) -> PLPRRun:
    """A PLPRRun whose execution e stores the first sizes[d] (or sizes[d][e]) tasks of its
    order at delta d and gains start[d] + OFFS[e] on the first 10 tasks, end[d] + OFFS[e]
    on the last 10 (0.2 in between).  Every order is 0 .. NT-1."""
    nd = len(DELTAS)
    start = np.broadcast_to(start, (nd,))
    added = np.zeros((nd, NE, NT), bool)
    gain = np.full((nd, NE, NT), 0.2)
    for d in range(nd):
        size = np.broadcast_to(sizes[d], (NE,))
        for e in range(NE):
            added[d, e, :size[e]] = True
        gain[d, :, :10] = start[d] + OFFS[:, None]
        gain[d, :, -10:] = end[d] + OFFS[:, None]
    zeros = np.zeros((nd, NE, NT))
    return PLPRRun(np.array(DELTAS), np.tile(np.arange(NT), (NE, 1)), goals(core_rooms), gain,
                   zeros, zeros, zeros, zeros, added, np.cumsum(added, axis=-1),
                   np.zeros((nd, NE, NT, OFFICE.n_states), np.int8))


def scratch(random=0.12, greedy=0.12, egreedy=0.12, boltzmann=0.12) -> Scratch:
    levels = [random, greedy, egreedy, boltzmann]
    gain = np.array([np.full((NE, NT), lv) + OFFS[:, None] for lv in levels])
    return Scratch(np.array(["random", "1-greedy", "egreedy", "boltzmann"]),
                   np.tile(np.arange(NT), (NE, 1)), gain)


def failing(rec, label=None) -> list:
    """The parts of the rule that fail under ``label`` (the run's own reading by default)."""
    by = rec.get("parts_by_reading") or {None: {p["part"]: p["holds"] for p in rec["parts"]}}
    return [k for k, h in by[label if label in by else next(iter(by))].items() if h is False]


def outcome(rec, part):
    return {p["part"]: p["holds"] for p in rec["parts"]}[part]


def test_hand_made_numbers_are_what_the_docstring_says():
    assert SE_DIFF == pytest.approx(0.009129, abs=1e-6)
    from scipy import stats
    assert stats.t.ppf(0.975, 3) * OFFS.std(ddof=1) / 2 == pytest.approx(0.0205, abs=1e-4)


def test_a_paper_like_run_reproduces_every_claim():
    recs = v.check({"default": run()}, scratch())
    assert [r["id"] for r in recs] == ["C10", "C11", "C12", "C13"]
    assert all(r["verdict"] == "reproduced" for r in recs), [r["evidence"] for r in recs]


# ------------------------------------------------------------ C10
@pytest.mark.parametrize("sizes, part", [
    ((np.array([1, 1, 1, 2]), 14, 25, 40, 48), "δ = 0: one policy in every execution"),
    ((1, 10, 25, 40, 48), "δ = 0.25: about 14"),
    ((1, 18, 25, 40, 48), "δ = 0.25: about 14"),
    ((1, 14, 14, 40, 48), "grows with δ"),
    ((1, 14, 25, 40, 44), "δ = 1: almost all"),
])
def test_c10_each_part_fails(sizes, part):
    rec = v.verdict("C10", {"default": run(sizes=sizes)})
    assert rec["verdict"] == "partially reproduced" and failing(rec) == [part]
    assert f"{part}: fails" in rec["evidence"]


@pytest.mark.parametrize("sizes", [(1, 11, 25, 40, 45), (1, 17, 25, 40, 50)])
def test_c10_boundaries_hold(sizes):
    """[11, 17] and "at least 45" are closed: the same size in every execution is exact."""
    assert v.verdict("C10", {"default": run(sizes=sizes)})["verdict"] == "reproduced"


def test_c10_a_mean_on_the_band_edge_with_spread_is_inconclusive():
    rec = v.verdict("C10", {"default": run(sizes=(1, np.array([10, 11, 12, 11]), 25, 40, 45))})
    assert outcome(rec, "δ = 0.25: about 14") == "inconclusive" and rec["verdict"] == "inconclusive"


# ------------------------------------------------------------ C11
def test_c11_more_than_half_the_rooms_with_exactly_one():
    eight = [*range(8)] + [8] * 6  # 8 rooms with one policy, one room with six
    seven = [*range(7)] + [7] * 7
    assert v.verdict("C11", {"default": run(core_rooms=eight)})["verdict"] == "reproduced"
    rec = v.verdict("C11", {"default": run(core_rooms=seven)})
    assert rec["verdict"] == "not reproduced" and failing(rec) == ["most rooms: exactly one"]
    m = rec["measured"]["default"]
    assert m["one"]["mean"] == 7 and m["several"]["mean"] == 1 and m["none"]["mean"] == 7
    assert rec["measured"]["shown_execution"] == {"execution": 0, "one": 7, "none": 7, "several": 1,
                                                  "library_size": 14}


# ------------------------------------------------------------ C12
@pytest.mark.parametrize("end, start, part", [
    ((0.16, 0.17, 0.17, 0.17, 0.17), 0.15, "δ ≥ 0.25: end > 0.2"),  # 4.6 SE below
    ((0.16, 0.25, 0.25, 0.25, 0.25), 0.30, "δ ≥ 0.25: increases"),
    ((0.16, 0.25, 0.25, 0.25, 0.32), 0.15, "no significant differences"),  # 0.07: 4.4 SE beyond 0.03
    ((0.10, 0.25, 0.25, 0.25, 0.25), 0.15, "δ = 0: around 0.16"),
    ((0.23, 0.25, 0.25, 0.25, 0.25), 0.15, "δ = 0: around 0.16"),
])
def test_c12_each_part_fails(end, start, part):
    rec = v.verdict("C12", {"default": run(end=end, start=start)})
    assert rec["verdict"] == "partially reproduced" and failing(rec) == [part]


def test_c12_no_significant_differences_is_equivalence_within_the_margin():
    """Equal ends: shown within ±0.03 (TOST, 3.3 SE from each edge).  A gap of 0.02 with these
    4 executions: 1.1 SE from the margin, neither inside nor outside: inconclusive (the
    old rule, "no pair beyond 2.64 SE", called it reproduced; a gap of 0.05 is 2.2 SE
    beyond the margin, short of the 5 % / 6 needed to fail: inconclusive too)."""
    assert outcome(v.verdict("C12", {"default": run()}), "no significant differences") is True
    assert outcome(v.verdict("C12", {"default": run(end=(0.16, 0.25, 0.25, 0.25, 0.27))}),
                   "no significant differences") == "inconclusive"
    assert outcome(v.verdict("C12", {"default": run(end=(0.16, 0.25, 0.25, 0.25, 0.30))}),
                   "no significant differences") == "inconclusive"


# ------------------------------------------------------------ C13
def test_c13_each_part_fails_and_the_reading_without_random():
    paper = {"default": run()}
    # (a) random at almost 0 (Fig. 2): fails "all strategies" only, holds "without random"
    rec = v.verdict("C13", paper, scratch(random=0.02))
    assert rec["verdict"] == "reproduced under another reading"
    assert rec["readings"] == {"default / all strategies": False, "default / without random": True}
    assert rec["reading"]["kind"] == "a looser rule for the claim's words"
    assert "holds under default / without random" in rec["evidence"]
    # (b) PLPR at 0.15 over scratch at 0.12: 1.25 ×, and no bootstrap draw of 4 executions can
    # reach 1.7 (0.165 / 0.105 = 1.57); delta = 0 at 0.16 still beats it
    rec = v.verdict("C13", {"default": run(end=(0.16, 0.15, 0.15, 0.15, 0.15))}, scratch())
    assert rec["verdict"] == "partially reproduced"
    assert rec["parts_by_reading"]["default / all strategies"] == {
        "scratch in [0.09, 0.15]": True, "PLPR ≥ 1.7 × each": False, "δ = 0 beats each": True}
    # (c) delta = 0 at 0.10, 0.02 below scratch (2.2 SE: one-sided p < 0.05)
    rec = v.verdict("C13", {"default": run(end=(0.10, 0.25, 0.25, 0.25, 0.25))}, scratch())
    assert rec["parts_by_reading"]["default / without random"]["δ = 0 beats each"] is False
    # ... and 0.02 above is enough
    assert v.verdict("C13", {"default": run(end=(0.14, 0.25, 0.25, 0.25, 0.25))}, scratch())["verdict"] == "reproduced"


# ------------------------------------------------------------ the readings
def test_readings_first_is_the_runs_own():
    good, bad = run(), run(sizes=(1, 14, 25, 40, 44))
    rec = v.verdict("C10", {"default": good, "w_omega=greedy": bad})
    assert rec["verdict"] == "reproduced"
    assert rec["readings"] == {"default": True, "w_omega=greedy": False}
    rec = v.verdict("C10", {"default": bad, "w_omega=greedy": good, "nu_sec63=0.05": bad})
    assert rec["verdict"] == "reproduced under another reading"
    assert rec["reading"] == {"label": "w_omega=greedy", "kind": "a reading of the model",
                              "model": {"w_omega": "greedy"}, "words": None}
    assert "holds under w_omega=greedy (a reading of the model)" in rec["evidence"]
    rec = v.verdict("C10", {"default": bad, "w_omega=greedy": bad})
    assert rec["verdict"] == "partially reproduced"
    assert failing(rec, "default") == failing(rec, "w_omega=greedy") == ["δ = 1: almost all"]
    assert set(rec["measured"]) == {"default", "w_omega=greedy"}


def test_by_reading_lists_each_reading_and_its_parts():
    good, bad = run(), run(sizes=(1, 10, 25, 40, 44))
    t = v.by_reading(v.verdict("C10", {"default": bad, "w_omega=greedy": good}))
    top = t.columns.levels[0][0]
    assert top.startswith("C10: reproduced under another reading (At 4 runs, not the paper's scale")
    assert list(t.index) == ["default", "w_omega=greedy"]
    assert t.loc["default", (top, "verdict")] == "partially reproduced"
    assert t.loc["w_omega=greedy", (top, "verdict")] == "reproduced"
    assert t.loc["default", (top, "parts")] == ("δ = 0: one policy in every execution: holds; δ = 0.25: about 14: "
                                                "fails; grows with δ: holds; δ = 1: almost all: fails")


def test_c13_labels_cross_the_runs_readings_with_the_words_readings():
    rec = v.verdict("C13", {"default": run(sizes=PAPER_SIZES, end=(0.13, 0.25, 0.25, 0.25, 0.25)),
                 "nu_sec63=0.05": run()}, scratch(random=0.02))
    assert list(rec["readings"]) == ["default / all strategies", "default / without random",
                                     "nu_sec63=0.05 / all strategies", "nu_sec63=0.05 / without random"]
    assert rec["readings"] == {"default / all strategies": False, "default / without random": False,
                               "nu_sec63=0.05 / all strategies": False, "nu_sec63=0.05 / without random": True}
    assert rec["verdict"] == "reproduced under another reading"
    assert rec["reading"]["kind"] == "a reading of the model and a looser rule for the claim's words"


# ------------------------------------------------------------ numbers, tables, bad input
def test_numbers_by_hand():
    r = run(sizes=(1, np.array([13, 14, 15, 14]), 25, 40, 48), end=(0.16, 0.24, 0.25, 0.26, 0.25))
    n = v.numbers({"default": r, "other": run(sizes=(1, 1, 1, 1, 1))}, scratch(greedy=0.1))
    assert set(n) == {"fig7_size_d0", "fig7_size_d025", "fig7_size_d05", "fig7_size_d075", "fig7_size_d1",
                      "fig8_rooms_one_core_d025", "fig9_end_d0", "fig9_end_plpr", "fig9_scratch_random",
                      "fig9_scratch_greedy", "fig9_scratch_egreedy", "fig9_scratch_boltzmann"}
    assert n["fig7_size_d025"] == pytest.approx({"mean": 14.0, "se": np.sqrt(2 / 3) / 2, "n": 4})
    assert n["fig7_size_d0"] == {"mean": 1.0, "se": 0.0, "n": 4}
    se1 = OFFS.std(ddof=1) / 2  # one mean over 4 executions
    assert n["fig9_end_d0"] == pytest.approx({"mean": 0.16, "se": se1, "n": 4})
    assert n["fig9_end_plpr"] == pytest.approx({"mean": 0.25, "se": se1, "n": 4})
    assert n["fig9_scratch_greedy"] == pytest.approx({"mean": 0.1, "se": se1, "n": 4})
    # the first 13 tasks in rooms 0..12 are in every execution's library; the 14th and 15th
    # tasks (rooms 13, 0) only in some: execution sizes 13, 14, 15, 14 give 13, 14, 13, 14 rooms
    assert n["fig8_rooms_one_core_d025"] == pytest.approx({"mean": 13.5, "se": np.sqrt(1 / 3) / 2, "n": 4})


def test_tables_have_the_papers_values_beside_ours():
    runs = {"default": run(), "w_omega=greedy": run()}
    t7 = v.table(runs, figure="7")
    assert list(t7.columns) == ["paper", "default", "w_omega=greedy"] and t7.loc["0.25", "paper"].startswith("around 14")
    assert t7.loc["1", "paper"] == "almost all the learned policies"  # Sec. 6.3: no number
    assert t7.loc["1", "default"] == "48.0 ± 0.0"
    assert v.table(runs, figure="8").loc["exactly one", "default"] == "14.0 ± 0.0"
    assert v.table(runs, figure="9a").loc["0", "end (default)"] == "0.160 ± 0.011"
    t9 = v.table(runs, scratch(), figure="9b")
    assert t9.iloc[0]["paper"] == "≈ 0.12" and t9.iloc[0]["PLPR level / this"] == "2.08"
    with pytest.raises(ValueError, match="^figure: must be one of"):
        v.table(runs, figure="10")
    with pytest.raises(ValueError, match="^scratch"):
        v.table(runs, figure="9b")


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="^runs: expected a dict"):
        v.check({}, scratch())
    with pytest.raises(ValueError, match="^runs: expected a dict"):
        v.check(run(), scratch())
    one = run()
    one = PLPRRun(*(getattr(one, k)[:, :1] if k in ("gain", "W_max", "W_omega", "W_running", "W_greedy",
                                                    "added", "lib_size", "policy")
                    else (one.order[:1] if k == "order" else getattr(one, k)) for k in one.arrays()))
    with pytest.raises(ValueError, match=r"^runs\['default'\]: the verdicts need at least 2 executions"):
        v.check({"default": one}, scratch())
    with pytest.raises(ValueError, match=r"^shown_execution: must be an integer in \[0, 3\]"):
        v.check({"default": run()}, scratch(), shown_execution=4)
    missing = PLPRRun(*(getattr(run(), k)[1:] if k != "order" and k != "goals" else getattr(run(), k)
                        for k in run().arrays()))  # no delta = 0
    with pytest.raises(ValueError, match="^delta: 0"):
        v.check({"default": missing}, scratch())
