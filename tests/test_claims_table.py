"""The claims' table (prlib.paper.claims.table) is the one definition of every claim, and
one formatter writes every record's evidence: each committed record has the table's
parts, no evidence string is longer than 300 characters, the README's claims block is
the rendered one, and the paper column says only what the paper says."""
import json
import re

import pytest

from prlib.paper.claims import CLAIMS, FINDINGS, evidence
from prlib.paper.claims.readings import EVERY_POINT, PAPER, POINTS
from prlib.paper.claims.table import FINDINGS_TABLE, OF_THE_MODEL, OF_THE_WORDS, TABLE, TESTS
from prlib.paper.paths import FIGURES, ROOT

COMMITTED = [FIGURES / "claims.json", FIGURES / "repetitions100" / "claims.json"]


def records(path):
    return json.loads(path.read_text())


def test_every_claim_and_finding_is_in_the_table_once():
    assert list(TABLE) == [f"C{i}" for i in range(1, 16)]
    assert list(FINDINGS_TABLE) == [f"B{i}" for i in range(1, 10)] + ["R1"]
    assert set(CLAIMS) == set(TABLE) and set(FINDINGS) == set(FINDINGS_TABLE)
    for cid, e in TABLE.items():
        assert e["words"] and e["quantity"] and e["paper"] and e["rule"].startswith(cid + " "), cid
        assert e["parts"], cid
        assert all(q["test"] in TESTS for q in e["parts"]), cid
        assert all(r["kind"] in (OF_THE_MODEL, OF_THE_WORDS) for r in e["readings"]), cid


def _pattern(name: str) -> str:
    """A table part name with {x} placeholders (one part per value) as a regex."""
    return "^" + re.sub(r"\\\{[^}]*\\\}", ".+", re.escape(name)) + "$"


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: str(p.relative_to(ROOT)))
def test_each_committed_record_has_the_table_s_parts(path):
    for r in records(path):
        cid = r["id"].partition("@")[0]
        if cid not in TABLE:
            continue
        pats = [_pattern(q["part"]) for q in TABLE[cid]["parts"]]
        for p in r["parts"]:
            assert any(re.match(x, p["part"]) for x in pats), f"{r['id']}: part {p['part']!r} is not in the table"


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_evidence_string_is_longer_than_300_characters(path):
    long = {r["id"]: len(r["evidence"]) for r in records(path) if len(r["evidence"]) > 300}
    assert not long, long


def test_the_paper_column_says_what_the_paper_says():
    # Sec. 6.3: "when δ=1, almost all the learned policies are stored": no number
    assert "50" not in TABLE["C10"]["paper"] and "almost all" in TABLE["C10"]["paper"]
    assert PAPER["fig7_size_d1"][0] is None and "fig7_size_d1" not in EVERY_POINT and "fig7_size_d1" not in POINTS
    # Fig. 9(b) gives random no number
    assert PAPER["fig9_scratch_random"][0] is None and "fig9_scratch_random" not in EVERY_POINT
    for path in COMMITTED:
        c10 = next(r for r in records(path) if r["id"] == "C10")
        assert "50" not in c10["paper"]
    # "reuse does no harm" is our gloss; Sec. 7 says "does not perform worse"
    assert "no harm" not in json.dumps(TABLE["C7"]) and "does not perform worse" in TABLE["C7"]["words"]


def test_r1_reads_eleven_point_values():
    # the 13 of the earlier rule without the 50 policies at δ = 1 and random's 0.12 (Fig. 9b)
    assert sorted(EVERY_POINT) == sorted([
        "fig2_end_greedy", "fig5_end_W5", "fig7_size_d025", "fig9_end_d0", "fig9_scratch_greedy",
        "fig9_scratch_egreedy", "fig9_scratch_boltzmann", "fig7_size_d0", "fig5_end_P_omega",
        "fig5_omega_from", "fig9_increment"])


# ------------------------------------------------------------------ the formatter, by hand
def P(part, holds, value=None, interval=None, test="one-sided t-test (mean < 0.03), 5 %"):
    return {"part": part, "rule": "", "test": test, "value": value, "interval": interval, "holds": holds}


def test_the_evidence_lists_each_part_with_its_value_and_interval():
    parts = [P("whole run < 0.03", True, 0.0042, [0.0031, 0.0053]), P("end < 0.03", "inconclusive", 0.028, [0.021, 0.035])]
    assert evidence.summary(parts) == ("whole run < 0.03: holds (0.004 [0.003, 0.005]); "
                                       "end < 0.03: inconclusive (0.028 [0.021, 0.035])")
    rows = evidence.rows({"parts": parts})
    assert rows[1] == {"part": "end < 0.03", "test": "one-sided t-test (mean < 0.03), 5 %", "value": "0.028",
                       "95 % interval": "[0.021, 0.035]", "holds": "inconclusive"}


def test_a_difference_has_its_sign_and_a_long_evidence_keeps_the_parts_that_do_not_hold():
    welch = "one-sided Welch t-test, 5 %"
    parts = [P(f"part number {i} of many", True, 0.5, [0.4, 0.6]) for i in range(9)]
    parts.append(P("the failing one", False, -0.06, [-0.073, -0.047], welch))
    s = evidence.summary(parts)
    assert s == "9 of 10 parts hold; the failing one: fails (-0.060 [-0.073, -0.047])"
    assert len(evidence.summary(parts * 10)) <= evidence.LIMIT


def test_the_strict_rule_stands_beside_a_verdict_under_another_reading():
    rec = {"id": "C7", "verdict": "reproduced under another reading", "runs": 100,
           "parts": [P("not worse than scratch", True, 0.06, [0.047, 0.073], "one-sided Welch t-test (difference > -0.03), 5 %"),
                     P("like 1-greedy", False, 0.06, [0.047, 0.073], "TOST (two one-sided Welch tests), margin ±0.03, 5 %")],
           "reading": {"label": "not worse (non-inferiority)", "kind": "a looser rule for the claim's words"},
           "stability": {"reproduced under another reading": 0.994, "inconclusive": 0.006}}
    ten = {"id": "C7", "verdict": "reproduced under another reading", "runs": 10, "parts": []}
    assert evidence.verdict_line(ten, rec) == (
        "C7: reproduced under another reading at 100 runs (like 1-greedy fails at 100 runs (+0.060 "
        "[+0.047, +0.073]); it holds as 'not worse (non-inferiority)' (a looser rule for the claim's words)); "
        "here at 10 runs: reproduced under another reading; a 10-run draw of the 100 runs gives the "
        "100-run verdict in 99 %")


@pytest.mark.skipif(not COMMITTED[0].exists(), reason="no committed claims")
def test_the_terminal_list_fits_in_100_columns_and_names_each_claim_once():
    paper, decided = records(COMMITTED[0]), records(COMMITTED[1]) if COMMITTED[1].exists() else None
    lines = evidence.terminal(paper, decided).splitlines()
    assert all(len(line) <= 100 for line in lines)
    assert [line.split()[0] for line in lines if not line.startswith(" ")] == [r["id"] for r in paper]


def test_a_measurement_without_runs_says_it_is_the_same_at_100():
    m = {"max_z": 2.85}
    own = {"id": "C5", "verdict": "reproduced", "measured": m, "parts": []}
    same = {"id": "C5", "verdict": "reproduced", "measured": dict(m), "parts": []}
    assert evidence.verdict_line(own, same) == (
        "C5: reproduced at 100 runs, as here: its measurement does not depend on the number of runs")
    other = {**same, "measured": {"max_z": 3.1}}  # another measurement: not the same words
    assert "does not depend" not in evidence.verdict_line(own, other)


def test_the_terminal_list_names_this_runs_number_of_runs():
    decided = [{"id": "C13", "verdict": "partially reproduced", "runs": 100}]
    for runs, words in ((3, "at 3 runs: not reproduced"), (None, "this run: not reproduced")):
        own = {"id": "C13", "verdict": "not reproduced", **({"runs": runs} if runs else {})}
        assert evidence.terminal([own], decided) == f"C13    partially reproduced; {words}"
    assert evidence.terminal([{"id": "C2", "verdict": "inconclusive", "runs": 3}], []) == "C2     inconclusive (3 runs)"


def test_the_readme_block_is_the_rendered_one_if_there_is_one():
    from prlib.paper import reproduce

    text = (ROOT / "README.md").read_text()
    if reproduce.TABLE_START not in text or reproduce.TABLE_END not in text:
        pytest.skip("README.md has no claims block")
    block = text.split(reproduce.TABLE_START, 1)[1].split(reproduce.TABLE_END, 1)[0].strip("\n")
    assert block == reproduce.claims_section(records(COMMITTED[0]), reproduce.decided())


def test_the_readme_table_has_one_line_per_claim():
    if not COMMITTED[0].exists():
        pytest.skip("no committed claims")
    from prlib.paper import reproduce

    lines = reproduce.claims_section(records(COMMITTED[0]), reproduce.decided()).splitlines()
    assert [line.split(" ")[1] for line in lines[2:]] == list(TABLE)
