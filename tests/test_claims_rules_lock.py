"""Rules before results: docs/rules.lock holds a hash of every claim's rule (its
text, thresholds, margins and the tests' level), and every rule whose hash is not
the initial one has its entry in docs/rule-changes.md, with the rule before and after,
why, and the verdicts before and after."""
import json
import re

import pytest

from prlib.paper.claims import CLAIMS
from prlib.paper.claims.docs import CHANGES, LOCK, rule_hash, rule_hashes
from prlib.paper.claims.rules import RULES

FIELDS = ("rule hash", "old rule", "new rule", "why", "verdicts before", "verdicts after")


def lock():
    return json.loads(LOCK.read_text())


def entries() -> dict:
    """(date, claim) -> {field: text} from docs/rule-changes.md."""
    out, key = {}, None
    for line in CHANGES.read_text().splitlines():
        m = re.match(r"^## (\d{4}-\d{2}-\d{2}) · (\S+)$", line)
        if m:
            key = (m.group(1), m.group(2))
            out[key] = {}
            continue
        f = re.match(r"^- \*\*(.+?):\*\* (.*)$", line)
        if f and key:
            out[key][f.group(1)] = f.group(2)
    return out


def test_every_claim_of_the_paper_has_a_locked_rule():
    assert set(rule_hashes()) == set(CLAIMS)
    assert set(lock()) == set(CLAIMS)


@pytest.mark.parametrize("cid", list(CLAIMS))
def test_a_rule_is_what_the_lock_says(cid):
    """A rule changed without rewriting the lock fails here (python -m prlib.paper.claims.docs --lock DATE)."""
    assert rule_hash(RULES[cid]) == lock()[cid]["hash"], \
        f"{cid}'s rule changed: rewrite docs/rules.lock and add its entry to docs/rule-changes.md"


@pytest.mark.parametrize("cid", list(CLAIMS))
def test_every_changed_rule_has_its_entry(cid):
    v = lock()[cid]
    if v["since"] == "initial":
        return
    e = entries().get((v["since"], cid))
    assert e is not None, f"docs/rule-changes.md: no entry '## {v['since']} · {cid}'"
    assert all(e.get(f) for f in FIELDS), f"{cid}: an entry needs {FIELDS}, has {sorted(e)}"
    assert e["rule hash"].strip("`") == v["hash"], f"{cid}: the entry names another rule's hash"
    for f in ("verdicts before", "verdicts after"):
        assert re.search(r"10 runs: .+; 100 runs: .+", e[f]), f"{cid}: {f} gives both scales"
    assert "pending" not in e["verdicts after"], f"{cid}: the verdicts after the change are not filled in"


def test_the_hash_sees_a_threshold_and_the_text():
    rule_hashes()  # imports the section modules, which register their rules
    fn = RULES["C2"]
    h = rule_hash(fn)
    old = dict(fn.constants)
    try:
        fn.constants = {**old, "C2_BAND": (0.07, 0.13)}
        assert rule_hash(fn) != h
    finally:
        fn.constants = old
    from prlib.paper.claims.table import TABLE

    doc = TABLE["C2"]["rule"]
    try:
        TABLE["C2"]["rule"] = doc + " "  # whitespace at the end is not the rule
        assert rule_hash(fn) == h
        TABLE["C2"]["rule"] = doc.replace("0.12", "0.13")
        assert rule_hash(fn) != h
    finally:
        TABLE["C2"]["rule"] = doc
