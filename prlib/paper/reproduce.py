"""``python -m prlib.paper.reproduce``: execute every notebook with papermill under one
configuration, then merge the claims into ``claims.json`` (and, for the paper's
configuration, the README's claims table).

The paper's configuration (``params/paper.yaml``) writes the committed
``figures/`` and ``notebooks/``; any other writes ``build/<name>/`` (see
:func:`prlib.paper.paths.output_for`).  Finished experiments are cached (``cache/``),
so an interrupted run resumes where it stopped.  A bad params file is refused
in one line before anything is touched.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import sys
import time
from pathlib import Path

from . import config, parameters
from ..checks import PrlibError
from .claims import merge, sections_dir, stability
from .claims.evidence import markdown, readme_table, terminal, verdict_line
from .parameters import NOTEBOOKS, notebooks
from .paths import BUILD, FIGURES, ROOT, output_for, run_name
from ..results import save_json

README = ROOT / "README.md"
TABLE_START, TABLE_END = "<!-- claims:start -->", "<!-- claims:end -->"
#: Runs whose claims (and these figures) are also committed, under figures/<name>/.
PUBLISH = {"repetitions100": ("fig02_exploration_baselines.png", "fig05_reuse_gain_and_probabilities.png",
                              "fig07_library_size.png", "fig09_plpr_gain.png")}
#: The published run whose verdicts decide (its per-run values give the stability at 10 runs).
DECIDES = "repetitions100"
PUBLISH_TITLES = {"repetitions100": "100 repetitions"}


def overrides(cfg) -> dict:
    """The flat keys where ``cfg`` differs from the paper's (what papermill injects)."""
    paper = config.PAPER.flat()
    return {k: v for k, v in cfg.flat().items() if v != paper[k]}


def claims_section(paper: list[dict], decided: list[dict] | None) -> str:
    """The README's claims block between the markers: one line per claim C1-C15, what is
    measured, the paper's value, ours at 100 runs and the verdict there
    (:func:`prlib.paper.claims.evidence.readme_table`)."""
    return readme_table(paper, decided)


def verdicts_file(paper: list[dict], decided: list[dict] | None) -> str:
    """The full list for a file: every record's verdict line (the 100-run verdict, the
    strict rule's result, the 10-run verdict and its stability), then each claim's
    evidence table."""
    by100 = {r["id"]: r for r in decided or []}
    out = ["# Verdicts", "", *[f"- {verdict_line(r, by100.get(r['id']))}" for r in paper], ""]
    for r in paper:
        if r.get("parts"):
            out += [f"## {r['id']} · {r['figure']}", "", markdown(by100.get(r["id"], r)), ""]
    return "\n".join(out)


def update_readme(records: list[dict], decided: list[dict] | None = None) -> None:
    text = README.read_text()
    if TABLE_START not in text or TABLE_END not in text:
        return
    new = re.sub(re.escape(TABLE_START) + ".*?" + re.escape(TABLE_END),
                 lambda _: TABLE_START + "\n" + claims_section(records, decided) + "\n" + TABLE_END, text, flags=re.S)
    if new != text:
        tmp = README.with_suffix(".md.tmp")
        tmp.write_text(new)
        os.replace(tmp, README)


def decided() -> list[dict] | None:
    """The deciding run's records (figures/<DECIDES>/claims.json), if published."""
    import json

    f = FIGURES / DECIDES / "claims.json"
    return json.loads(f.read_text()) if f.exists() else None


#: What papermill and nbclient record of one execution (clock times, durations): dropped, so
#: that a rerun that changes no number leaves the executed notebook as it was.
_TIMING = ("start_time", "end_time", "duration")


def _machine_free(path: Path, source: Path, target: Path) -> None:
    """Keep only what the notebook computes: papermill's absolute paths made relative, its
    and nbclient's clock times and durations removed (``make reproduce && git diff
    --exit-code`` is the reproducibility check; the times go to ``timings.json``)."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    meta = nb.metadata.get("papermill", {})
    for key, p in (("input_path", source), ("output_path", target)):
        if key in meta:
            meta[key] = os.path.relpath(p, ROOT) if p.is_relative_to(ROOT) else p.name
    nb.metadata.get("language_info", {}).pop("version", None)  # the Python build's, not the run's
    for cell in [nb, *nb.cells]:
        cell.metadata.pop("execution", None)
        for key in _TIMING:
            cell.metadata.get("papermill", {}).pop(key, None)
    nbformat.write(nb, path)


#: Notebooks run two at once, each lane in order: a lane's notebooks read only
#: experiments of their own lane (notebook 03 reads 01's, 05 and 07 read 04's), so no
#: experiment is computed twice, and one lane's start-up and plotting overlap the other's
#: kernels.  Results do not depend on it: every run has its own stream.
LANES = (("01", "02", "03", "06"), ("04", "05", "07", "08"))
#: A notebook that needs only these of its lane before it (the rest of the lane runs in
#: order): 07 reads 04's experiments, not 05's, so once 04 is done it runs beside 05 on
#: the lane that has finished its own notebooks, instead of after 05.
NEEDS = {"07": ("04",)}
#: Notebooks beyond ``make reproduce``'s budget: run only when named (``--only 08``, ``make
#: beyond-structure``); their executed copies, figures and claims are committed and merged.
OWN_TARGET = ("08",)


def _execute(nb: Path, target: Path, params: dict, label: str, figs) -> float:
    """Execute one notebook into ``target`` (a temporary file, then renamed), its figures and
    claims going to ``figs``; its seconds."""
    import papermill as pm

    # A section (and its numbers) left by an earlier run must not outlive a failure of this one.
    for f in (f"{nb.name[:2]}.json", f"{nb.name[:2]}.numbers.json"):
        (sections_dir(figs) / f).unlink(missing_ok=True)
    print(f"[reproduce{label}] {nb.name} ...", flush=True)
    params = {k: v for k, v in params.items() if k in parameters.declared(nb)}  # what it reads
    t0 = time.perf_counter()
    tmp = target.with_name(f".{target.stem}.running.ipynb")
    try:
        pm.execute_notebook(str(nb), str(tmp), parameters=params, kernel_name="python3",
                            cwd=str(ROOT), progress_bar=False, log_output=False)
        _machine_free(tmp, nb, target)
        os.replace(tmp, target)  # atomic: the target is never a half-written notebook
    finally:
        tmp.unlink(missing_ok=True)
    dt = time.perf_counter() - t0
    print(f"[reproduce{label}] {nb.name}: {dt:.1f} s", flush=True)
    return dt


def _lanes(chosen: list) -> list:
    """The chosen notebooks by lane (:data:`LANES`), a notebook of no lane at the end of the first."""
    lanes = [[nb for nb in chosen if nb.name[:2] in lane] for lane in LANES]
    lanes[0] += [nb for nb in chosen if not any(nb.name[:2] in lane for lane in LANES)]
    return [lane for lane in lanes if lane]


def _schedule(chosen: list, run_one) -> dict:
    """``run_one(nb)`` for every chosen notebook, on one thread per lane: a notebook starts
    once the one before it in its lane is done (or those :data:`NEEDS` names), the first
    ready one taken in the lanes' interleaved order; their seconds by notebook stem."""
    import threading

    lanes = _lanes(chosen)
    needs = {}
    for lane in lanes:
        for before, nb in zip([None] + lane, lane):
            keys = NEEDS.get(nb.name[:2], (before.name[:2],) if before else ())
            needs[nb] = [k for k in keys if any(c.name[:2] == k for c in chosen)]
    order = [lane[i] for i in range(max(map(len, lanes))) for lane in lanes if i < len(lane)]
    done, started, seconds, failed = set(), set(), {}, []
    cond = threading.Condition()

    def worker():
        while True:
            with cond:
                while True:
                    left = [nb for nb in order if nb not in started]
                    if failed or not left:
                        return
                    ready = [nb for nb in left if all(k in done for k in needs[nb])]
                    if ready:
                        nb = ready[0]
                        started.add(nb)
                        break
                    cond.wait()
            try:
                dt = run_one(nb)
            except BaseException as exc:  # stop the others at their next notebook, re-raised below
                with cond:
                    failed.append(exc)
                    cond.notify_all()
                return
            with cond:
                done.add(nb.name[:2])
                seconds[nb.stem] = round(dt, 2)
                cond.notify_all()

    workers = [threading.Thread(target=worker, name=f"reproduce-{i}") for i in range(len(lanes))]
    for t in workers:
        t.start()
    for t in workers:
        t.join()
    if failed:
        raise failed[0]
    return seconds


def run(cfg, out: Path | None = None, only=None, label: str = "") -> list[dict]:
    """Execute the notebooks under ``cfg`` (in :data:`LANES`); returns the merged claims."""
    paper = cfg == config.PAPER
    base = out if out is not None else (None if paper else BUILD / run_name(cfg))
    figs = output_for(cfg, FIGURES if base is None else base / "figures")  # the checkout's, from any folder
    nb_out = NOTEBOOKS if base is None else base / "notebooks"
    nb_out.mkdir(parents=True, exist_ok=True)
    os.environ["PAPERMILL_EXECUTION"] = "1"  # no tqdm bars inside the notebooks
    # The paper's run injects nothing: its notebooks choose figures/ themselves, and the
    # committed notebooks keep no injected cell that would point nbval's reruns there.
    params = {} if base is None else {
        **overrides(cfg), "output": os.path.relpath(figs.folder, ROOT) if figs.folder.is_relative_to(ROOT) else str(figs.folder)}
    chosen = [nb for nb in notebooks() if any(nb.name.startswith(o) for o in only)] if only else \
        [nb for nb in notebooks() if nb.name[:2] not in OWN_TARGET]
    if not chosen:
        raise config.ConfigError(f"--only: no notebook starts with {' or '.join(only)}; the notebooks are "
                                 + ", ".join(nb.name[:2] for nb in notebooks()))
    t_all = time.perf_counter()  # each notebook is its own kernel process
    timings = _schedule(chosen, lambda nb: _execute(nb, nb_out / nb.name, params, label, figs))
    timings = {nb.stem: timings[nb.stem] for nb in chosen}
    timings["total"] = round(time.perf_counter() - t_all, 2)
    records = merge(figs)
    if not only:  # the machine's, not the reproduction's: never in the committed figures/
        save_json((base or BUILD) / "timings.json", {"run": "paper" if paper else run_name(cfg),
                                                     "seconds": timings})
    return records


def readings_factorial(params: str = "paper", scheduler: str | None = None) -> int:
    """``make readings``: every reading set of the full factorial
    (:func:`prlib.paper.experiments.factorial.readings`), its answers in
    ``figures/readings/factorial.json`` (the paper's settings; others under build/), then
    notebook 06 on them.  The machine's time goes to build/timings-readings.json."""
    from .experiments import factorial as F

    config.load(params)  # a bad params file is refused before anything runs
    t0 = time.perf_counter()
    path = F.readings(params, scheduler)
    t1 = time.perf_counter()
    print(f"[readings] wrote {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path} "
          f"({t1 - t0:.1f} s)")
    if F.output(params) == FIGURES / "readings" / "factorial.json":
        run(config.PAPER, None, ["06"])
    seconds = {"factorial": round(t1 - t0, 1), "total": round(time.perf_counter() - t0, 1)}
    save_json(BUILD / "timings-readings.json", {"params": params, "scheduler": scheduler or "local",
                                                "seconds": seconds})
    print(f"[readings] total {seconds['total']:.1f} s")
    return 0


def readings_100() -> int:
    """``make readings-100``: the factorial's best-fit and most-claims sets at 100
    repetitions (:func:`prlib.paper.experiments.factorial.repetitions100`), their claims to
    ``figures/readings/repetitions100.json``."""
    from .experiments import factorial as F

    t0 = time.perf_counter()
    path = F.repetitions100()
    print(f"[readings-100] wrote {path.relative_to(ROOT)} ({time.perf_counter() - t0:.1f} s)")
    return 0


def premises(long: bool = False) -> int:
    """``make premises``: C14 and C15 on every premise setting (the office at ``premise_episodes``, ``premise_maps`` at ``premise_map_episodes``)
    (:mod:`prlib.paper.experiments.sec52_premises`) into ``figures/premises/premises.json``, then
    notebook 05 again (it reads that file) and the claims table.  ``long`` (``make
    premises-long``): the premises of ``LONG`` (the office at K = 50 000), on the executions
    drawn before the run (``compute_long``), into ``figures/premises/premises-long.json`` instead."""
    from .experiments import sec52_premises as P

    t0 = time.perf_counter()
    path = P.write(config.PAPER, long=long)
    print(f"[premises] wrote {path.relative_to(ROOT)} ({time.perf_counter() - t0:.1f} s)")
    records = run(config.PAPER, None, ["05"])
    update_readme(records, decided())
    print(f"[premises] total {time.perf_counter() - t0:.1f} s")
    return 0


class _Parser(argparse.ArgumentParser):
    """Command-line errors in one line, as every other refusal."""

    def error(self, message):
        print(f"error: {message} (see --help)", file=sys.stderr)
        sys.exit(2)


def main(argv=None) -> int:
    """The command line; a bad input is one line on stderr and a non-zero exit, never a traceback."""
    try:
        return _main(argv)
    except PrlibError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # a notebook that failed (papermill), a file that could not be written ...
        what = f"{getattr(exc, 'ename', type(exc).__name__)}: {getattr(exc, 'evalue', exc)}"
        print(f"error: {' '.join(what.split())}", file=sys.stderr)
        return 1


def _main(argv=None) -> int:
    ap = _Parser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--params", default="paper",
                    help="a params file, or a packaged one by name: " + ", ".join(config.PARAMS))
    ap.add_argument("--output", default=None,
                    help="write figures, claims and executed notebooks here (never the committed "
                         "figures/ unless the params are the paper's)")
    ap.add_argument("--only", nargs="*", default=None, help="notebook name prefixes, e.g. 01 03")
    ap.add_argument("--readings", action="store_true",
                    help="run every reading set of the full factorial under --params (records in "
                         "build/readings/factorial/), write its answers (figures/readings/factorial.json "
                         "for the paper's settings) and execute notebook 06")
    ap.add_argument("--readings-100", action="store_true",
                    help="run the factorial's best-fit and most-claims sets at 100 repetitions "
                         "(figures/readings/repetitions100.json)")
    ap.add_argument("--scheduler", default=None,
                    help="with --readings: a Dask scheduler address (tcp://host:8786); "
                         "default: the local cores")
    ap.add_argument("--premises", action="store_true",
                    help="run C14 and C15 on every premise setting (map x K) into "
                         "figures/premises/premises.json and execute notebook 05")
    ap.add_argument("--premises-long", action="store_true",
                    help="the same for the office at K = 50 000 into figures/premises/premises-long.json")
    args = ap.parse_args(argv)
    if args.readings:
        return readings_factorial(args.params, args.scheduler)
    if args.readings_100:
        return readings_100()
    if args.premises or args.premises_long:
        return premises(long=args.premises_long)
    try:
        cfg = config.load(args.params)
        out = Path(args.output).resolve() if args.output else None
        if out is not None and out == FIGURES.resolve().parent and cfg != config.PAPER:
            raise config.ConfigError(f"--output: {out} would overwrite the committed notebooks")
    except config.ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

    name = "paper" if cfg == config.PAPER else run_name(cfg)
    if name != "paper" and out is None:
        print(f"[reproduce] {Path(args.params).name} is not the paper's configuration: writing to "
              f"build/{name}/")
    try:
        records = run(cfg, out, args.only)
    except config.ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if name in PUBLISH and out is None and not args.only:
        dest = FIGURES / name
        dest.mkdir(parents=True, exist_ok=True)
        src = BUILD / name / "figures"
        for f in ("claims.json", "runs.npz", *PUBLISH[name]):
            tmp = dest / f".{f}.tmp"
            shutil.copyfile(src / f, tmp)
            os.replace(tmp, dest / f)
        stability.add_stability(dest)  # the share of 10-run subsets giving each verdict
        print(f"[reproduce] published claims.json, runs.npz and {len(PUBLISH[name])} figures to figures/{name}/")
        paper_claims = FIGURES / "claims.json"
        if paper_claims.exists():
            update_readme(json.loads(paper_claims.read_text()), decided())
    if name == "paper" and out is None and (not args.only or set(args.only) <= set(OWN_TARGET)):
        update_readme(records, decided())
    base = out if out is not None else (None if name == "paper" else BUILD / name)
    full = output_for(cfg, FIGURES if base is None else base / "figures")  # where run() wrote the claims
    (full / "verdicts.md").write_text(verdicts_file(records, decided()))
    print(terminal(records, decided()))
    print(f"[reproduce] every verdict line and evidence table: {os.path.relpath(full / 'verdicts.md', ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
