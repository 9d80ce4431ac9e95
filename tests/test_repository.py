"""The repository stands alone: no tracked file names a path outside it, it
carries a licence and a citation, its docs cover every claim and reading, and its
README gives the answer on its first screen."""
import re
import subprocess
from dataclasses import fields
from pathlib import Path

import pytest
import yaml

from prlib.paper.claims import CLAIMS, VERDICTS
from prlib.paper.claims.docs import render
from prlib.paper.config import Readings
from prlib.paper.paths import ROOT

ABSOLUTE = re.compile(r"(?<![\w.:/])/(?:work|home|root|Users|mnt)/[\w./-]+")
RELATIVE = re.compile(r"(?<![\w./])((?:\.\./)+[\w.-][\w./-]*)")


def tracked() -> list[Path]:
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True,
                             check=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.split("\0") if p]


def test_no_tracked_file_names_a_path_outside_the_repository():
    bad = []
    for f in tracked():
        if f.suffix in (".png", ".npz") or not f.is_file():
            continue
        text = f.read_text(errors="ignore")
        for m in ABSOLUTE.finditer(text):
            bad.append(f"{f.relative_to(ROOT)}: {m.group(0)}")
        for m in RELATIVE.finditer(text):
            target = (f.parent / m.group(1)).resolve()
            if not target.is_relative_to(ROOT.resolve()):
                bad.append(f"{f.relative_to(ROOT)}: {m.group(1)}")
    assert not bad, "paths outside the repository:\n  " + "\n  ".join(bad[:20])


#: The tracker's numbers and the sessions belong in git's history, not in a tracked file
#: (the words are split so that this file does not match itself).
HISTORY = re.compile(r"\b" + "iss" + r"ues?\s*#?\d+|\b(?:this|last|next)\s+" + "sess" + "ion", re.I)


def test_no_tracked_file_names_a_tracker_number_or_a_session():
    bad = [f"{f.relative_to(ROOT)}: {m.group(0)!r}" for f in tracked()
           if f.suffix not in (".png", ".npz") and f.is_file()
           for m in HISTORY.finditer(f.read_text(errors="ignore"))]
    assert not bad, "history words in tracked files:\n  " + "\n  ".join(bad[:20])


def test_the_history_checker_sees_them():
    for text in ("as in iss" + "ue 17", "Iss" + "ues 16-22", "iss" + "ue #4", "in this " + "session"):
        assert HISTORY.search(text), text
    for text in ("an issue with 2 walls", "a session of 3 runs"):
        assert not HISTORY.search(text), text


def test_the_checker_sees_outside_paths(tmp_path):
    assert ABSOLUTE.search("see /" + "work/shared/paper/NOTES.md")
    outside = "../" + "shared/paper/CLAIMS.md"
    assert RELATIVE.search(f"in {outside}").group(1) == outside
    assert not ABSOLUTE.search("https://example.org/home/x") and not RELATIVE.search("a/../b")


def test_licence_and_citation():
    assert "Permission is hereby granted" in (ROOT / "LICENSE").read_text()  # MIT, OSI-approved
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] and cff["title"].startswith("prlib") and cff["type"] == "software"
    paper = [r for r in cff["references"] if "probabilistic policy reuse" in r["title"].lower()]
    assert paper and {a["family-names"] for a in paper[0]["authors"]} == {"Fernández", "Veloso"}
    assert paper[0]["doi"] == "10.1007/s13748-012-0026-6"  # the publisher's record of the paper


def test_docs_claims_md_is_current_and_covers_every_claim():
    text = (ROOT / "docs" / "claims.md").read_text()
    assert text == render(), "docs/claims.md is stale: run python -m prlib.paper.claims.docs"
    for cid in CLAIMS:
        assert f"### {cid} ·" in text, cid
    assert "premises not met" in text


def test_docs_readings_md_covers_every_reading():
    text = (ROOT / "docs" / "readings.md").read_text()
    for f in fields(Readings):
        assert f"`{f.name}`" in text, f.name


#: The README's length, and the lines in which it must give every claim's verdict.
README_MAX_LINES, README_FIRST_SCREEN = 300, 60


def test_readme_is_short_and_gives_every_verdict_on_its_first_screen():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines (at most {README_MAX_LINES})"
    first = lines[:README_FIRST_SCREEN]
    missing = [cid for cid in (f"C{i}" for i in range(1, 16))
               if not any(re.search(rf"\b{cid}\b", ln) and any(v in ln for v in VERDICTS) for ln in first)]
    assert not missing, (f"not within the README's first {README_FIRST_SCREEN} lines with a verdict: "
                         + ", ".join(missing))
