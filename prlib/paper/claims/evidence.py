"""The evidence of a verdict, written by one formatter for every claim.

A claim's evidence is a table with one row per part (:func:`rows`): the part, its
test, the value, the 95 % interval and whether it holds.  A record's ``evidence``
string is the same in one line of at most :data:`LIMIT` characters (:func:`summary`);
a longer text of a record (a theorem's premises, a finding's numbers) is kept whole,
clause by clause, in its ``details`` (:func:`clauses`).  :func:`verdict_line` says one
claim's verdict at 100 runs beside its 10-run verdict and their stability, and the
strict rule's result beside a verdict under another reading; :func:`readme_table` and
:func:`terminal` are what the README and ``make reproduce`` show.
"""
from __future__ import annotations

#: The longest ``evidence`` string of a record (a test holds figures/claims.json to it).
LIMIT = 300


def _word(h) -> str:
    return "holds" if h is True else ("fails" if h is False else "inconclusive")


def _difference(test: str) -> bool:
    """A two-sample test's value is a difference (mean(a) - mean(b)), shown with its sign."""
    return "Welch" in test or "TOST" in test


def _num(v, signed: bool = False) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return str(v)
    v = float(v)
    s = f"{v:+.3f}" if signed else (f"{v:.1f}" if abs(v) >= 10 else f"{v:.3f}")
    return s


def value(p: dict) -> str:
    """A part's value, "—" if it has none."""
    return _num(p.get("value"), _difference(p.get("test", "")))


def interval(p: dict) -> str:
    """A part's 95 % interval, "" if it has none (an exact part)."""
    iv = p.get("interval")
    if not iv:
        return ""
    signed = _difference(p.get("test", ""))
    return f"[{_num(iv[0], signed)}, {_num(iv[1], signed)}]"


def rows(rec: dict) -> list[dict]:
    """The evidence table: one row per part of ``rec`` (part, test, value, 95 % interval, holds)."""
    return [{"part": p["part"], "test": p["test"], "value": value(p), "95 % interval": interval(p),
             "holds": _word(p["holds"])} for p in rec.get("parts", [])]


def markdown(rec: dict) -> str:
    """:func:`rows` as a Markdown table."""
    head = ("part", "test", "value", "95 % interval", "holds")
    out = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    out += ["| " + " | ".join(str(r[h]).replace("|", "\\|") for h in head) + " |" for r in rows(rec)]
    return "\n".join(out)


def _part_text(p: dict) -> str:
    iv = interval(p)
    return f"{p['part']}: {_word(p['holds'])} ({value(p)}{' ' + iv if iv else ''})"


def _reading_text(reading: dict | None) -> str:
    if not reading:
        return ""
    return f"holds under {reading['label']} ({reading['kind']})"


def short(text: str, limit: int = LIMIT) -> str:
    """``text`` cut at a clause (``; ``) so that it fits in ``limit`` characters, " …" marking the cut."""
    if len(text) <= limit:
        return text
    out = ""
    for c in clauses(text):
        nxt = f"{out}; {c}" if out else c
        if len(nxt) + 2 > limit:
            break
        out = nxt
    return (out or text[:limit - 2]) + " …"


def summary(parts: list[dict], reading: dict | None = None, limit: int = LIMIT) -> str:
    """The evidence in one line: every part with its value, interval and outcome, then the
    other reading the verdict holds under; if that is longer than ``limit``, how many parts
    hold and the others with their values (cut at a clause where it is still too long)."""
    tail = _reading_text(reading)
    full = "; ".join([_part_text(p) for p in parts] + ([tail] if tail else []))
    if len(full) <= limit:
        return full
    held = sum(p["holds"] is True for p in parts)
    rest = [_part_text(p) for p in parts if p["holds"] is not True]
    return short("; ".join([f"{held} of {len(parts)} parts hold"] + rest + ([tail] if tail else [])), limit)


def clauses(text: str) -> list[str]:
    """``text`` split at its top-level "; " (not inside brackets), each clause stripped."""
    out, depth, cur = [], 0, ""
    i = 0
    while i < len(text):
        ch = text[i]
        depth += ch in "([{"
        depth -= ch in ")]}"
        if depth == 0 and text.startswith("; ", i):
            out.append(cur.strip())
            cur, i = "", i + 2
            continue
        cur += ch
        i += 1
    if cur.strip():
        out.append(cur.strip().rstrip("."))
    return out


# ------------------------------------------------------------------ verdicts at both scales
def strict(rec: dict) -> str:
    """For a verdict under another reading: what the claim's own rule gives (the parts that
    do not hold there, with their values), then the reading it holds under; else ""."""
    r = rec.get("reading")
    if not r:
        return ""
    runs = rec.get("runs")
    at = f" at {runs} runs" if runs else ""
    bad = [p for p in rec.get("parts", []) if p["holds"] is not True]
    said = "; ".join(f"{p['part']} {_word(p['holds'])}{at} ({value(p)}"
                     + (f" {interval(p)}" if interval(p) else "") + ")" for p in bad)
    return f"{said or 'the rule holds'}; it holds as '{r['label']}' ({r['kind']})"


def _share(rec: dict) -> str:
    st = rec.get("stability") or {}
    v = rec["verdict"]
    return f"{100 * st.get(v, 0.0):.0f} %" if st else ""


def verdict_line(own: dict, decided: dict | None = None) -> str:
    """One claim's verdict: the 100-run verdict (``decided``, the one that stands) with, where
    it is under another reading, the strict rule's result; beside it this run's own verdict
    (``own``) and the share of 10-run draws of the 100 runs that give the 100-run verdict.
    Without a 100-run record (or when ``own`` is it), ``own`` alone."""
    n = own.get("runs")
    at = f" at {n} runs" if n else ""
    if (decided is not None and decided is not own and n is None and own["verdict"] != "finding"
            and own.get("measured") == decided.get("measured")):  # C5: no per-run values
        return (f"{own['id']}: {decided['verdict']} at 100 runs, as here: its measurement does not "
                f"depend on the number of runs")
    if decided is None or decided is own or own.get("runs") == decided.get("runs"):
        s = strict(own)
        return f"{own['id']}: {own['verdict']}{at}" + (f" ({s})" if s else "") + \
            ("" if decided is not None or n == 100 or own["verdict"] == "finding" else "; not run at 100 runs")
    s = strict(decided)
    line = f"{own['id']}: {decided['verdict']} at 100 runs" + (f" ({s})" if s else "")
    line += f"; here{at or ''}: {own['verdict']}"
    share = _share(decided)
    if share and decided["verdict"] != "finding":
        line += f"; a 10-run draw of the 100 runs gives the 100-run verdict in {share}"
    return line


def readme_table(paper: list[dict], decided: list[dict] | None) -> str:
    """The README's claims table: one line per claim C1-C15: what is measured, the paper's
    value, ours at 100 runs (at 10 where the 100-run run has not the claim) and the verdict."""
    from .table import TABLE

    by10 = {r["id"]: r for r in paper}
    by100 = {r["id"]: r for r in decided or []}
    lines = ["| claim | what is measured | the paper | ours at 100 runs | verdict at 100 runs |",
             "| --- | --- | --- | --- | --- |"]
    for cid, e in TABLE.items():
        rec = by100.get(cid) or by10.get(cid)
        if rec is None:
            continue
        scale = "" if cid in by100 else " (10 runs)"
        verdict = rec["verdict"] + scale + (f": {strict(rec)}" if rec.get("reading") else "")
        cells = [f"{cid} ({e['figure']})", e["quantity"], e["paper"], rec.get("ours", "") + scale, verdict]
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


def terminal(paper: list[dict], decided: list[dict] | None, width: int = 100) -> str:
    """The verdicts as a short list for a terminal, each line at most ``width`` columns:
    the id, the 100-run verdict (and the reading it holds under), then this run's verdict
    where it differs, with its number of runs (on the next line, indented, where the line
    would be too long).  A record the 100-run run has not is marked with this run's runs."""
    by100 = {r["id"]: r for r in decided or []}
    out = []
    for r10 in paper:
        r = by100.get(r10["id"], r10)
        line = f"{r10['id']:<6} {r['verdict']}" + (f" ({r['reading']['label']})" if r.get("reading") else "")
        more, n = "", r10.get("runs")
        if r is r10:
            more = "" if r10["verdict"] == "finding" else f" ({n} runs)" if n else ""
        elif r10["verdict"] != r["verdict"]:
            more = f"; at {n} runs: {r10['verdict']}" if n else f"; this run: {r10['verdict']}"
        if len(line + more) <= width:
            out.append(line + more)
        else:  # the 10-run verdict on a line of its own, under the verdict
            out += [line[:width], " " * 7 + more.lstrip("; ")]
    return "\n".join(out)
