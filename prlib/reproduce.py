"""``python -m prlib.reproduce``: execute every notebook with papermill at the
given parameters, then merge the claims into ``figures/claims.json`` and the
README's claims table.  Finished experiments are cached (``cache/``), so an
interrupted run resumes where it stopped.
"""
from __future__ import annotations

import argparse
import os
import re
import sys
import time
from pathlib import Path

from .paths import ROOT

NOTEBOOKS = ROOT / "notebooks"
README = ROOT / "README.md"
TABLE_START, TABLE_END = "<!-- claims:start -->", "<!-- claims:end -->"


def notebooks() -> list[Path]:
    return sorted(p for p in NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))


def load_params(path: str | Path) -> dict:
    import yaml

    p = Path(path)
    if not p.exists():
        raise SystemExit(f"--params: no such file {p}")
    params = yaml.safe_load(p.read_text()) or {}
    if not isinstance(params, dict):
        raise SystemExit(f"--params: {p} must hold a mapping of parameter: value")
    return params


def update_readme(records: list[dict]) -> None:
    from .claims import table

    if not README.exists():
        return
    text = README.read_text()
    if TABLE_START not in text or TABLE_END not in text:
        return
    new = re.sub(re.escape(TABLE_START) + ".*?" + re.escape(TABLE_END),
                 TABLE_START + "\n" + table(records) + "\n" + TABLE_END, text, flags=re.S)
    if new != text:
        tmp = README.with_suffix(".md.tmp")
        tmp.write_text(new)
        os.replace(tmp, README)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--params", default=str(ROOT / "params" / "paper.yaml"))
    ap.add_argument("--output", default=None,
                    help="write figures, claims and executed notebooks here instead of "
                         "figures/ and notebooks/ (the committed ones)")
    ap.add_argument("--only", nargs="*", default=None, help="notebook name prefixes, e.g. 01 03")
    args = ap.parse_args(argv)

    import papermill as pm

    params = load_params(args.params)
    paper = Path(args.params).resolve() == (ROOT / "params" / "paper.yaml").resolve()
    if args.output is None and not paper:
        # Only the paper's settings may rewrite the committed figures and notebooks.
        args.output = str(ROOT / "build" / Path(args.params).stem)
        print(f"[reproduce] {Path(args.params).name} is not params/paper.yaml: writing to {args.output}")
    out_nb = None
    if args.output:
        out = Path(args.output).resolve()
        os.environ["PRLIB_OUTPUT"] = str(out / "figures")
        out_nb = out / "notebooks"
        out_nb.mkdir(parents=True, exist_ok=True)
    os.environ["PAPERMILL_EXECUTION"] = "1"  # no tqdm bars inside the notebooks
    show_progress = os.environ.get("CI", "").lower() not in ("1", "true") and sys.stderr.isatty()

    from .claims import merge, sections_dir, show
    from .paths import figures_dir
    from .results import save_json

    timings = {}
    t_all = time.perf_counter()
    for nb in notebooks():
        if args.only and not any(nb.name.startswith(o) for o in args.only):
            continue
        target = (out_nb / nb.name) if out_nb else nb
        # A section left by an earlier run must not outlive a failure of this one.
        (sections_dir() / f"{nb.name[:2]}.json").unlink(missing_ok=True)
        print(f"[reproduce] {nb.name} ...", flush=True)
        t0 = time.perf_counter()
        tmp = target.with_name(f".{target.stem}.running.ipynb")
        try:
            pm.execute_notebook(str(nb), str(tmp), parameters=params, kernel_name="python3",
                                cwd=str(ROOT), progress_bar=show_progress, log_output=False)
            os.replace(tmp, target)  # the executed notebook replaces the old one whole
        finally:
            tmp.unlink(missing_ok=True)
        timings[nb.stem] = round(time.perf_counter() - t0, 2)
        print(f"[reproduce] {nb.name}: {timings[nb.stem]:.1f} s", flush=True)
    timings["total"] = round(time.perf_counter() - t_all, 2)
    records = merge()
    if not args.only:
        save_json(figures_dir() / "timings.json", {"params": Path(args.params).name, "seconds": timings})
    if not args.output and paper:
        update_readme(records)
    show(records)
    print(f"[reproduce] total {timings['total']:.1f} s; claims: {figures_dir() / 'claims.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
