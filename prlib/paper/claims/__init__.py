"""The paper's claims and their verdicts.

Every claim and finding is defined once, in :mod:`prlib.paper.claims.table` (the paper's
words, what is measured, the parts and their tests, the other readings, the rule and its
constants, and how it is judged).  The section modules compute, once per figure, the values
the parts read:

* :mod:`prlib.paper.claims.sec6`  C1-C4 (Fig. 2)       · :mod:`prlib.paper.claims.sec61` C5 (Fig. 3)
* :mod:`prlib.paper.claims.sec62` C6-C9 (Figs. 4, 5)   · :mod:`prlib.paper.claims.sec63` C10-C13 (Figs. 7-9)
* :mod:`prlib.paper.claims.sec52` C14, C15 (Theorems 1-3) · :mod:`prlib.paper.claims.beyond` B1, B2, ... (ours)

One judge, :func:`prlib.paper.claims.rules.record`, reads each claim's entry of the table
to turn those values into parts and the parts into a verdict under each reading
(:func:`prlib.paper.claims.rules.judge`); :mod:`prlib.paper.claims.evidence` writes the
evidence; docs/claims.md is generated from the table.  A notebook writes its records with :func:`write_section`; ``make reproduce``
merges them into ``figures/claims.json`` (:func:`merge`).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..paths import figures_dir
from ...results import save_json
from ...tables import frame  # noqa: F401  (the claims modules show their tables through it)
from .table import FINDINGS_TABLE, TABLE

#: The verdicts (docs/claims.md defines each).  The first five follow from a claim's parts
#: (:func:`prlib.paper.claims.rules.judge`); "premises not met": a theorem whose premises do not hold
#: in this domain, so the domain does not test it; "finding": a result of ours, beyond the paper.
VERDICTS = ("reproduced", "partially reproduced", "not reproduced", "inconclusive",
            "reproduced under another reading", "premises not met", "finding")

#: id -> (section, figure, the claim in one line, the paper's value), from the claims' table
#: (:mod:`prlib.paper.claims.table`, where each claim is defined once).
CLAIMS = {cid: (e["section"], e["figure"], e["statement"], e["paper"]) for cid, e in TABLE.items()}

#: Findings of ours beyond the paper (id -> (section, figure, statement)), from the table.
FINDINGS = {fid: (e["section"], e["figure"], e["statement"]) for fid, e in FINDINGS_TABLE.items()}

#: The paper's number of repetitions (Sec. 6, 6.3: "executed 10 times").
PAPER_RUNS = 10


def claim(cid: str, measured: dict, verdict: str, evidence: str, ours: str = "",
          readings: dict | None = None, parts: list | None = None, reading: dict | None = None,
          verdicts: dict | None = None, data: dict | None = None, runs: int | None = None) -> dict:
    """One claims.json record.  ``measured`` holds the numbers behind the verdict,
    ``ours`` the short value beside the paper's, ``parts`` the claim's parts under the
    run's own reading (:func:`prlib.paper.claims.rules.part`), ``reading`` the other reading a
    "reproduced under another reading" holds under (its kind named), ``readings`` whether
    the rule holds under each reading it was applied to (the first is the run's own) and
    ``verdicts`` the verdict under each.  ``data`` (the per-run values the rule reads, for
    :mod:`prlib.paper.claims.stability`) is kept out of the JSON: :func:`write_section` stores it
    in ``<section>.runs.npz``; ``runs`` is how many runs (or executions) the rule read."""
    if cid in CLAIMS:
        section, figure, words, paper = CLAIMS[cid]
    elif cid in FINDINGS:
        section, figure, words = FINDINGS[cid]
        paper = "—"
    else:
        raise ValueError(f"claim id: unknown {cid!r}; known are {', '.join([*CLAIMS, *FINDINGS])}")
    if verdict not in VERDICTS:
        raise ValueError(f"verdict: must be one of {VERDICTS}, got {verdict!r}")
    if (verdict == "finding") != (cid in FINDINGS):
        raise ValueError(f"verdict: {cid} is {'ours' if cid in FINDINGS else 'the paper'}'s; "
                         f"'finding' is the verdict of our own results only")
    if cid in CLAIMS and not parts:
        raise ValueError(f"parts: {cid} is the paper's claim; its verdict needs its parts")
    if (verdict == "reproduced under another reading") != (reading is not None):
        raise ValueError("reading: a verdict under another reading names it, and only then")
    rec = {"id": cid, "section": section, "figure": figure, "claim": words, "paper": paper,
           "ours": str(ours), "verdict": verdict, "evidence": ""}
    if runs is not None:
        rec["runs"] = int(runs)
    if parts is not None:
        rec["parts"] = _plain(parts)
    if reading is not None:
        rec["reading"] = _plain(reading)
    fit(rec, str(evidence or ""))
    rec["measured"] = _plain(measured)
    if readings is not None:
        rec["readings"] = {str(k): bool(v) for k, v in readings.items()}
    if verdicts is not None:
        rec["verdicts"] = {str(k): str(v) for k, v in verdicts.items()}
    if data is not None:
        rec["_data"] = {str(k): np.asarray(v) for k, v in data.items()}
    return rec


def judged(cid: str, j: dict, measured: dict, ours: str, data: dict | None = None,
           runs: int | None = None) -> dict:
    """The record of a rule judged by :func:`prlib.paper.claims.rules.judge` (``j``); its
    evidence is written from its parts (:func:`prlib.paper.claims.evidence.summary`)."""
    from .rules import REPRODUCED

    rec = claim(cid, measured, j["verdict"], "", ours=ours,
                 readings={k: v == REPRODUCED for k, v in j["readings"].items()}, parts=j["parts"],
                 reading=j["reading"], verdicts=j["readings"], data=data, runs=runs)
    if len(j["by_reading"]) > 1:
        rec["parts_by_reading"] = j["by_reading"]
    return rec


def record(cid: str, data: dict) -> dict:
    """``cid``'s claims.json record from its per-run values: its parts under every reading,
    the verdict (:func:`prlib.paper.claims.rules.judge`), ``measured`` and ``ours`` as its table entry puts them."""
    from .rules import _scope, judge, readings_of, theorem

    spec = TABLE[cid]["judge"]
    if spec.get("kind") == "theorem":  # its numbers and evidence are the theorem's measurements
        verdict, parts, _ = theorem(cid, data)
        return claim(cid, {}, verdict, "", parts=parts)
    j = judge(readings_of(cid, data))
    s = _scope(cid, data)
    s.parts = j["parts"]
    runs = spec.get("runs")
    return judged(cid, j, s.eval(spec["measured"]), ours=s.eval(spec["ours"]), data=data,
                  runs=None if runs is None else len(s.value(runs)))


def records(values: dict) -> list[dict]:
    """The records of a section's values (claim id -> its per-run values), in their order."""
    return [record(cid, data) for cid, data in values.items()]


def fit(rec: dict, given: str = "") -> dict:
    """A record's ``evidence``: written from its parts, else ``given``; a ``given`` text that
    is longer than :data:`prlib.paper.claims.evidence.LIMIT` characters, or that stands
    beside the parts, is kept whole, clause by clause, in ``details``."""
    from .evidence import LIMIT, clauses, short, summary

    if rec.get("parts"):
        rec["evidence"] = summary(rec["parts"], rec.get("reading"))
        if given:
            rec["details"] = clauses(given)
    else:
        rec["evidence"] = short(given)
        if len(given) > LIMIT:
            rec["details"] = clauses(given)
    return rec


def _plain(x):
    """Numbers rounded to 4 decimals, numpy types to Python ones (stable JSON)."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, np.ndarray):
        return [_plain(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return round(float(x), 4)
    return x


def sections_dir(output=None) -> Path:
    p = figures_dir(output) / "claims"
    p.mkdir(parents=True, exist_ok=True)
    return p


def write_section(section: str, records: list[dict], numbers: dict | None = None, output=None) -> Path:
    """Write one notebook's claims to ``<figures>/claims/<section>.json``, its key numbers
    (name -> {mean, se, n}) to ``<section>.numbers.json`` and the per-run values its rules
    read to ``<section>.runs.npz`` (``<claim id>/<name>`` -> array; no pickle); ``<figures>``
    is :func:`prlib.paper.paths.figures_dir` of ``output``."""
    where = sections_dir(output)
    if numbers is not None:
        save_json(where / f"{section}.numbers.json", _plain(numbers))
    data = {f"{r['id']}/{k}": v for r in records for k, v in r.get("_data", {}).items()}
    if data:
        save_npz(where / f"{section}.runs.npz", data)
    return save_json(where / f"{section}.json",
                     [{k: v for k, v in r.items() if k != "_data"} for r in records])


def save_npz(path: Path, arrays: dict) -> Path:
    """Arrays to a compressed .npz (loadable with allow_pickle=False), atomically (a
    temporary file, then renamed) and byte for byte the same for the same arrays: each
    member has a fixed time stamp, so a rerun that changes no number leaves the file as it was."""
    import io
    import zipfile

    tmp = path.with_name(f".{path.name}.tmp.npz")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for k in sorted(arrays):
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asarray(arrays[k]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{k}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, buf.getvalue())
    os.replace(tmp, path)
    return path


def merge(output=None) -> list[dict]:
    """Merge every section into ``<figures>/claims.json`` (in :func:`order_key`'s order),
    their key numbers into ``<figures>/numbers.json`` and their per-run values into
    ``<figures>/runs.npz`` (``<figures>``: :func:`prlib.paper.paths.figures_dir` of ``output``)."""
    from .evidence import LIMIT

    records, numbers, runs = {}, {}, {}
    figures = figures_dir(output)
    for f in sorted(sections_dir(output).glob("*.json")):
        if f.name.endswith(".numbers.json"):
            numbers.update(json.loads(f.read_text()))
            continue
        for r in json.loads(f.read_text()):
            # a section written before its evidence was fitted (notebook 08's, own target)
            given = r.get("evidence", "")
            records[r["id"]] = fit(r, given) if len(given) > LIMIT else r
    for f in sorted(sections_dir(output).glob("*.runs.npz")):
        with np.load(f, allow_pickle=False) as z:
            runs.update({k: z[k] for k in z.files})
    merged = [records[k] for k in sorted(records, key=order_key)]
    save_json(figures / "claims.json", merged)
    save_json(figures / "numbers.json", numbers)
    if runs:
        save_npz(figures / "runs.npz", runs)
    return merged


def order_key(cid: str) -> tuple:
    """The claims' order: the paper's (C1 .. C15), each followed by its records on other
    settings (``C14@fourrooms-K2000`` ..., in the order written), then ours by id."""
    base, _, setting = cid.partition("@")
    paper = list(CLAIMS)
    return (paper.index(base), bool(setting)) if base in CLAIMS else (len(paper), cid)


def scale_note(records: list[dict]) -> str:
    """"" at the paper's scale (10 runs), else the sentence that says it is not."""
    n = sorted({int(r["runs"]) for r in records if "runs" in r} - {PAPER_RUNS})
    return "" if not n else (f"At {', '.join(map(str, n))} runs, not the paper's scale "
                             f"({PAPER_RUNS} runs): these verdicts are not the paper-scale ones.")


def table(records: list[dict], extra: dict | None = None, columns=("paper", "ours", "verdict")) -> str:
    """A Markdown table of the verdicts: id | figure | ``columns`` of each record, then
    ``extra`` (a column title -> {claim id: text}).  At a scale other than the paper's its
    first line says so (:func:`scale_note`)."""
    extra = extra or {}
    title = {"paper": "the paper", "ours": "ours", "verdict": "verdict"}
    head = "| id | figure |" + "".join(f" {title.get(c, c)} |" for c in columns) + "".join(f" {t} |" for t in extra)
    lines = [head, "|" + " --- |" * (2 + len(columns) + len(extra))]
    for r in records:
        cells = [r["id"], r["figure"], *(r.get(c, "") for c in columns)]
        cells += [col.get(r["id"], "") for col in extra.values()]
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    note = scale_note(records)
    return "\n".join(([f"**{note}**", ""] if note else []) + lines)


def committed(name: str = "repetitions100") -> dict:
    """The committed records of a published run (figures/<name>/claims.json) by id; {} if absent."""
    from ..paths import FIGURES

    f = FIGURES / name / "claims.json"
    return {r["id"]: r for r in json.loads(f.read_text())} if f.exists() else {}


def show(records: list[dict]):
    """A notebook's verdict cell: prints each claim's verdict line (the 100-run verdict, the
    strict rule's result beside a verdict under another reading, this run's own verdict and
    the stability share: :func:`prlib.paper.claims.evidence.verdict_line`) and returns the
    evidence table, one row per part (part, test, value, 95 % interval, holds)."""
    from .evidence import rows, verdict_line

    decided = committed()
    for r in records:
        print(verdict_line(r, decided.get(r["id"])))
    table = [{"id": r["id"], **row} for r in records for row in rows(r)]
    return frame(table, ["id", "part"]) if table else None


def _register() -> None:
    """Every claim of the table gets its rule (:data:`prlib.paper.claims.rules.RULES`)."""
    from .rules import RULES, Rule

    for cid, e in TABLE.items():
        if "judge" in e:
            RULES[cid] = Rule(cid, record)


_register()
