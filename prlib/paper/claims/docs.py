"""``python -m prlib.paper.claims.docs``: write docs/claims.md from the claims' table
(:mod:`prlib.paper.claims.table`), so the document and the code cannot disagree.
``--check`` exits 1 if docs/claims.md is not current.

docs/rules.lock holds a hash of every rule (:func:`rule_hash`: its text, thresholds,
margins and the tests' level); ``--lock DATE`` rewrites it, marking the rules whose hash
changed as changed on DATE, and each such change needs its entry in
docs/rule-changes.md (tests/test_claims_rules_lock.py)."""
from __future__ import annotations

import hashlib
import importlib
import inspect
import json
import sys

from ..paths import ROOT
from . import CLAIMS, VERDICTS

#: Section module -> the notebook that checks it.
SECTIONS = {"sec6": "01_domain_and_baselines", "sec61": "02_pi_reuse", "sec62": "03_reuse_gain_prq",
            "sec63": "04_plpr_structure", "sec52": "05_theory_bounds", "readings": "06_readings",
            "beyond": "07_beyond_gpi", "beyond_structure": "08_beyond_structure"}
TARGET = ROOT / "docs" / "claims.md"
LOCK = ROOT / "docs" / "rules.lock"
CHANGES = ROOT / "docs" / "rule-changes.md"

INTRO = """\
# The claims and how their verdicts are decided

Every claim below is one the paper (Fernández & Veloso 2013) states in words about
its figures or theorems. prlib checks each one at the paper's own scale (10
repetitions, K = 2000 episodes, H = 100 steps) with a rule written from the
paper's words before the result was seen; a rule is never tuned until it passes.
Results of our own, beyond the paper, are listed last as findings B1, B2, ….

This file is generated from the claims' table, `prlib/paper/claims/table.py` (`python -m prlib.paper.claims.docs`);
`figures/claims.json` holds each verdict with the numbers behind it.

## Verdicts

A claim is a list of parts; each part is decided by a test that fits its words, at 5 %,
with one value per run (or execution), and *holds*, *fails* or is *inconclusive* (its
interval straddles the threshold, band or margin at this number of runs). The verdict
follows from the parts by one rule:

| verdict | when |
| --- | --- |
| **reproduced** | every part holds under the run's own readings and the rule's own words. |
| **partially reproduced** | some parts hold and some fail (the others may be inconclusive); the record names each. |
| **not reproduced** | some part fails and none holds. |
| **inconclusive** | no part fails, and some part is inconclusive at this number of runs. |
| **reproduced under another reading** | not reproduced as above, but every part holds under another reading, whose kind the record names (`reading.kind`): *a reading of the model* (a `prlib.settings.Readings` field and its value, `reading.model`), or *a looser rule for the claim's words* (which words, which rule, `reading.words`). |
| **premises not met** | a theorem whose premises do not hold in this domain, so the domain does not test it; the parts say which premise fails, by how much, and what happened to the conclusion anyway. |
| **finding** | a result of ours beyond the paper (B…, R…): no verdict on the paper. |

The tests (`prlib.paper.claims.rules`, all from `scipy.stats`):

| the words | the test |
| --- | --- |
| "above", "below", "higher", "greater than", "beats", "increases" | one-sided t-test at 5 % (Welch's for two samples, `ttest_ind(equal_var=False, alternative=…)`): holds if significant, fails if the opposite order is, else inconclusive. |
| "≈", "similar", "like", "no significant differences" | two one-sided Welch tests (TOST) at 5 % with the margin ±0.03 of gain (the tolerance of the "around" bands below): holds if the difference is shown inside the margin, fails if shown outside, else inconclusive. |
| "around x", "almost x" | the mean's 95 % t-interval against the band: inside holds, outside fails, across an edge inconclusive. |
| "almost a 100 %" (a ratio) | the 95 % percentile bootstrap interval (`bootstrap`, 999 resamples) of the ratio of means against the threshold. |
| "every execution", a measurement | exact: holds or fails. |

A verdict is decided by the committed 100-repetition run (`figures/repetitions100/`); at the
paper's 10 runs each record of that run shows its *stability*: the share of 1000 random
10-run subsets of the 100 runs (the named stream `claims/stability/subsets`) giving each
verdict (`prlib.paper.claims.stability`).

Rules are fixed before they are run: `docs/rules.lock` holds a hash of every rule (its text,
thresholds and margins), and `docs/rule-changes.md` records every change with its reason and
the verdicts before and after; a test fails if a rule changes without its entry.
"""


def _rule(fn) -> str:
    from .table import TABLE

    doc = TABLE[fn.cid]["rule"].strip()
    consts = getattr(fn, "constants", None)
    if consts:
        doc += "\n\n*Thresholds and margins:* " + ", ".join(f"`{k} = {_plain(v)}`" for k, v in consts.items())
        doc += f"  \n*Rule hash* (docs/rules.lock): `{rule_hash(fn)[:16]}…`"
    return doc


def _plain(v):
    return list(v) if isinstance(v, tuple) else v


def rule_spec(fn) -> dict:
    """What a rule is, as data: its text, its thresholds and margins, the tests' level."""
    from .rules import ALPHA

    from .table import TABLE

    return {"claim": fn.cid, "rule": TABLE[fn.cid]["rule"].strip(),
            "constants": {k: _plain(v) for k, v in sorted(fn.constants.items())}, "alpha": ALPHA}


def rule_hash(fn) -> str:
    """SHA-256 of the canonical JSON of :func:`rule_spec`."""
    return hashlib.sha256(json.dumps(rule_spec(fn), sort_keys=True, ensure_ascii=False,
                                     separators=(",", ":")).encode()).hexdigest()


def rule_hashes() -> dict:
    """claim id -> the hash of its registered rule, for every claim of the paper."""
    for mod in SECTIONS:
        importlib.import_module(f"prlib.paper.claims.{mod}")
    from .rules import RULES

    return {cid: rule_hash(RULES[cid]) for cid in CLAIMS if cid in RULES}


def write_lock(date: str) -> dict:
    """Rewrite docs/rules.lock: every rule's hash; a rule whose hash differs from the old
    lock's is marked as changed on ``date`` (its entry belongs in docs/rule-changes.md)."""
    old = json.loads(LOCK.read_text()) if LOCK.exists() else {}
    new = {}
    for cid, h in rule_hashes().items():
        prev = old.get(cid)
        new[cid] = prev if prev and prev["hash"] == h else {"hash": h, "since": date}
    tmp = LOCK.with_name(f".{LOCK.name}.tmp")
    tmp.write_text(json.dumps(new, indent=1, sort_keys=False) + "\n")
    tmp.replace(LOCK)
    return new


def _cell(x) -> str:
    return str(x).replace("|", "\\|")


def _claim_doc(cid: str, e: dict) -> list[str]:
    """A claim's section of docs/claims.md, from its entry of the table."""
    from .rules import RULES

    out = [f'<a id="{cid.lower()}"></a>\n\n### {cid} · {e["figure"]} ({e["section"]})\n',
           f"**The paper's words.** \u201c{e['words']}\u201d  \n**The claim.** {e['statement']}  \n"
           f"**What is measured.** {e['quantity']}  \n**The paper's value.** {e['paper']}  \n"
           f"**Checked in** `notebooks/{e['notebook']}.ipynb` (`prlib.paper.claims.{e['module']}`).\n",
           "**Its parts.**\n", "| part | the words it tests | test | what it reads | bound |",
           "| --- | --- | --- | --- | --- |"]
    out += [f"| {_cell(q['part'])} | {_cell(q['words'])} | {q['test']} | {_cell(q['reads'])} | {_cell(q['bound'])} |"
            for q in e["parts"]]
    out.append("")
    if e["readings"]:
        out.append("**Other readings it may be judged under.**\n")
        out += [f"- *{r['label']}* ({r['kind']}): {r['rule']}" for r in e["readings"]]
        out.append("")
    out.append("**The rule.** " + _rule(RULES[cid]) + "\n")
    return out


def render() -> str:
    """docs/claims.md: the introduction, then each section's claims from the table
    (:mod:`prlib.paper.claims.table`) and its findings, in the table's order."""
    from .table import FINDINGS_TABLE, TABLE

    rule_hashes()  # every claim of the table has its rule
    parts = [INTRO]
    for mod_name, nb in SECTIONS.items():
        mod = importlib.import_module(f"prlib.paper.claims.{mod_name}")
        claims = [c for c, e in TABLE.items() if e["module"] == mod_name]
        found = [c for c, e in FINDINGS_TABLE.items() if e["module"] == mod_name]
        if not claims and not found:
            continue
        head = (inspect.getdoc(mod) or "").strip()
        parts.append(f"## {head.splitlines()[0] if head else mod_name}\n")
        rest = "\n".join(head.splitlines()[1:]).strip()
        if rest:
            parts.append(rest + "\n")
        for cid in claims:
            parts += _claim_doc(cid, TABLE[cid])
        for fid in found:
            e = FINDINGS_TABLE[fid]
            fn = getattr(mod, e["measure"])
            parts.append(f'<a id="{fid.lower()}"></a>\n\n### {fid} · {e["figure"]} ({e["section"]})\n')
            parts.append(f"**The finding.** {e['statement']}  \n"
                         f"**Checked in** `notebooks/{e['notebook']}.ipynb`, by "
                         f"`prlib.paper.claims.{mod_name}.{fn.__name__}`.\n")
            parts.append("**How it is measured.** " + (inspect.getdoc(fn) or "").strip() + "\n")
    assert set(VERDICTS) >= {"reproduced", "premises not met"}
    return "\n".join(parts).rstrip() + "\n"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if "--lock" in argv:
        date = argv[argv.index("--lock") + 1]
        for cid, v in write_lock(date).items():
            print(f"{cid}: {v['hash'][:16]}… since {v['since']}")
        return 0
    text = render()
    if "--check" in argv:
        current = TARGET.read_text() if TARGET.exists() else ""
        if current != text:
            print(f"{TARGET.relative_to(ROOT)} is not current: run python -m prlib.paper.claims.docs", file=sys.stderr)
            return 1
        return 0
    TARGET.parent.mkdir(exist_ok=True)
    tmp = TARGET.with_name(f".{TARGET.name}.tmp")
    tmp.write_text(text)
    tmp.replace(TARGET)  # atomic: a half-written file never replaces the current one
    print(f"wrote {TARGET.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
