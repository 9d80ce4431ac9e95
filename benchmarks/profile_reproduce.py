"""Where the wall time and the CPU of ``make reproduce`` go (``make profile``).

    python benchmarks/profile_reproduce.py [--commit REV] [--keep DIR] [--json out.json] [--doc PATH]

Clones the checkout's last commit (or ``--commit``) into a temporary folder (a fresh clone: no numba cache,
no result cache; ``.venv`` linked to the checkout's), runs ``make bench`` there for the
engine rate, then ``make reproduce`` twice: **fresh**, then **warm** (after ``make
clean-cache``: the numba cache kept, the results recomputed).  Every process of a run
(``prlib.reproduce`` and each notebook's kernel) loads the timers of
``benchmarks/profile_hooks/sitecustomize.py``; this script adds them up and prints, per
run: the wall time and the CPU time of the whole; per notebook its wall time split into
numba compilation, numba cache loading, the engine (kernels running), judging (claims),
plotting, the experiments' own Python, the rest inside the kernel (imports, notebook
code) and the time outside the kernel (kernel start, papermill and nbconvert); the
compilation and cache-loading time per kernel function; the engine time per experiment.
Last, whether the fresh run left the clone's ``figures`` and ``notebooks`` as committed.

Budgets scale with the machine: the bars are 90 s (fresh) and 60 s (warm) times
38.7 / (the engine's 1-thread M steps/s of the same run's ``make bench``).

The report is also written to ``docs/performance.md`` (``--doc``), dated and naming the
machine; when the load average before the first run exceeds half the CPU count (other
jobs share the cores; the runs themselves keep both busy) the page says its numbers are
provisional.  ``make profile`` on an idle machine replaces it whole.
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
HOOKS = HERE / "profile_hooks"
REFERENCE_RATE = 38.7  # M steps/s of the engine where the budgets were set
BUDGET = {"fresh": 90.0, "warm": 60.0}
CATEGORIES = ("compile", "cache load", "engine", "judging", "plotting", "experiment")
DOC = ROOT / "docs" / "performance.md"


def _env(clone: Path, out: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CACHE")}
    env.update(PYTHONPATH=f"{HOOKS}{os.pathsep}{clone}", PYTHONHASHSEED="0", PRLIB_PROFILE=str(out))
    return env


def _make(clone: Path, target: str, env: dict, log: Path) -> tuple[float, float]:
    """``make <target>`` in the clone (``.venv`` taken as made); its wall and CPU seconds."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(log, "w") as f:
        subprocess.run(["make", "-o", ".venv/bin/.installed", target], cwd=clone, env=env,
                       stdout=f, stderr=subprocess.STDOUT, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def bench_lines(log: Path) -> list[str]:
    """``make bench``'s table and ratios, as printed (from its "Workload" line to its
    same-workload check)."""
    text = log.read_text().splitlines()
    start = next((i for i, ln in enumerate(text) if ln.startswith("Workload:")), 0)
    end = next((i for i, ln in enumerate(text) if ln.startswith("make reproduce (build")), len(text))
    return [ln for ln in text[start:end]]


def engine_rate(log: Path) -> float:
    """The engine's epsilon-greedy 1-thread M steps/s and the C ratio from ``make bench``'s output."""
    text = log.read_text()
    rate = float(re.search(r"engine egreedy, 1 thread\s+([\d.]+)", text).group(1))
    c = re.search(r"C loop gcc -O2 \(egreedy\), 1 core\s+([\d.]+)", text)
    return rate, (rate / float(c.group(1)) if c else float("nan"))


def collect(out: Path) -> dict:
    """The timers of every process of one run, added up (see the module docstring)."""
    procs = [json.loads(p.read_text()) for p in sorted(out.glob("*.json"))]
    main = next(p for p in procs if p["notebooks"])
    windows = sorted(main["notebooks"], key=lambda w: w[1])
    kernels = [p for p in procs if p is not main and "ipykernel" in " ".join(p["argv"])]
    per_nb = {w[0]: {"wall": w[2] - w[1], "kernel": 0.0, "cpu": 0.0, **dict.fromkeys(CATEGORIES, 0.0)}
              for w in windows}
    for k in kernels:  # a kernel belongs to the notebook whose execution holds it and ends first after it
        holding = [w for w in windows if w[1] <= k["start"] <= w[2]]
        nb = min(holding, key=lambda w: abs(w[2] - k["end"]))[0]
        row = per_nb[nb]
        row["kernel"] += k["end"] - k["start"]
        row["cpu"] += k["cpu"]
        for cat, _, s in k["totals"]:
            if cat in row:
                row[cat] += s
    functions = collections.defaultdict(lambda: [0.0, 0])
    experiments = collections.defaultdict(float)
    for p in procs:
        for cat, f, s, n in p["functions"]:
            functions[(cat, f)][0] += s
            functions[(cat, f)][1] += n
        for cat, label, s in p["totals"]:
            if cat == "engine":
                experiments[label or "(outside an experiment)"] += s
    return {"notebooks": per_nb, "functions": {f"{c}: {f}": v for (c, f), v in functions.items()},
            "engine_per_experiment": dict(experiments), "main_cpu": main["cpu"]}


def report(name: str, wall: float, cpu: float, data: dict, rate: float) -> list[str]:
    budget = BUDGET[name] * REFERENCE_RATE / rate
    lines = [f"## {name}: make reproduce {wall:.1f} s wall, {cpu:.1f} s CPU "
             f"(bar {BUDGET[name]:.0f} s x {REFERENCE_RATE} / {rate:.2f} = {budget:.1f} s: "
             f"{'met' if wall <= budget else 'NOT met'})", ""]
    cols = ("wall", "outside kernel", *CATEGORIES, "rest in kernel", "kernel CPU")
    lines.append("| notebook | " + " | ".join(cols) + " |")
    lines.append("|---" * (len(cols) + 1) + "|")
    tot = collections.Counter()
    for nb, r in data["notebooks"].items():
        vals = {"wall": r["wall"], "outside kernel": r["wall"] - r["kernel"],
                **{c: r[c] for c in CATEGORIES},
                "rest in kernel": r["kernel"] - sum(r[c] for c in CATEGORIES), "kernel CPU": r["cpu"]}
        tot.update(vals)
        lines.append(f"| {nb} | " + " | ".join(f"{vals[c]:.1f}" for c in cols) + " |")
    lines.append("| sum | " + " | ".join(f"{tot[c]:.1f}" for c in cols) + " |")
    lines += ["", f"`prlib.reproduce`'s own process: {data['main_cpu']:.1f} s CPU.", "",
              "| function | seconds | calls |", "|---|---|---|"]
    for f, (s, n) in sorted(data["functions"].items(), key=lambda kv: -kv[1][0]):
        if s >= 0.05:
            lines.append(f"| {f} | {s:.2f} | {n} |")
    lines += ["", "| experiment | engine seconds |", "|---|---|"]
    for e, s in sorted(data["engine_per_experiment"].items(), key=lambda kv: -kv[1]):
        if s >= 0.05:
            lines.append(f"| {e} | {s:.2f} |")
    return lines + [""]


#: What keeps the engine's step as cheap as the C loop's (prlib/kernels.py says why at each place).
ENGINE_NOTES = [
    "What the step costs, and what it does not (prlib/kernels.py):",
    "",
    "* the helpers and the episode loop are compiled without reference counting "
    "(numba's `_nrt=False`): an inlined helper taking Q would otherwise increment and decrement "
    "Q's count, two atomic operations, on every step;",
    "* Q's rows and columns and the wall's cells are indexed unsigned, so no index is tested for "
    "Python's negative from-the-end rule on every access;",
    "* epsilon-greedy under the default walls and noise gets its own compiled copy of the one "
    "step loop (`_steps` inlined with that rule as a constant), without the other rules' branches;",
    "* every helper is compiled once, for one set of types (`N_ACTIONS` an int64, not a literal), "
    "and inlined by LLVM; each driver (`learn_runs`, `prq_runs`) has one specialization, cached "
    "on disk (`cache=True`) for every later process and notebook;",
    "* the results are the same bits as before each of these changes: no fastmath, the same "
    "random stream and the same tie-breaks (`make reproduce` leaves figures/ and notebooks/ as "
    "committed; `NUMBA_CPU_NAME=generic` gives the same arrays).",
]


def machine() -> dict:
    """The CPU model (``lscpu``'s model name), the CPU count and the load average now."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        name = next(ln.split(":", 1)[1].strip() for ln in out.splitlines() if ln.startswith("Model name"))
    except (OSError, StopIteration):
        name = _cpu_name()
    return {"cpu": name, "cpus": os.cpu_count(), "load": os.getloadavg()[0]}


def write_doc(path: Path, head: dict, rate: float, c_ratio: float, bench: list[str],
              sections: list[str], status: str, tail: dict) -> None:
    """docs/performance.md: this run's report, dated, on its machine, provisional when loaded."""
    loaded = head["load"] > 0.5 * head["cpus"]  # the end's load is the runs' own
    lines = ["# Performance: where the time of `make reproduce` goes", "",
             "<!-- Written by `make profile` (benchmarks/profile_reproduce.py); edit the script, "
             "not this page. -->", ""]
    if loaded:
        lines += [f"> **Provisional.** Measured on a loaded machine (load average {head['load']:.2f} "
                  f"at the start, {tail['load']:.2f} at the end, on {head['cpus']} CPUs): other jobs "
                  "shared the cores, so the absolute times and rates below are not budget measurements; "
                  "ratios taken in the same run (the engine against the C loop) are roughly fair. "
                  "Rerun `make profile` on an idle machine to replace this page.", ""]
    lines += [f"Measured {head['date']} on {head['cpu']}, {head['cpus']} CPUs; commit {head['commit']}; "
              f"load average {head['load']:.2f} at the start, {tail['load']:.2f} at the end.", "",
              "Regenerate: `make profile` (clones the last commit into a temporary folder, runs "
              "`make reproduce` fresh, `make bench`, then `make reproduce` warm, and rewrites this page).", "",
              "## The engine", "",
              f"Epsilon-greedy Q-learning on the office map, one thread: {rate:.2f} M steps/s, "
              f"{c_ratio:.2f} x the same episodes in C (`benchmarks/reference.c`, `gcc -O2`) timed in the "
              "same run. `make bench`'s output:", "", "```", *bench, "```", "", *ENGINE_NOTES, "",
              "## `make reproduce`, fresh and warm", "",
              "*fresh*: a new clone, no numba cache and no result cache, so every kernel it uses is "
              "compiled (the `compile: ...` rows are the compile time of each kernel on a fresh machine); "
              "*warm*: after `make clean-cache`, the numba cache kept (`cache load: ...` rows) and every "
              "result recomputed. Columns: seconds; *outside kernel* is the notebook's kernel start, "
              "papermill and nbconvert; *experiment* the experiments' own Python.", ""]
    lines += [ln.replace("## fresh:", "### fresh:").replace("## warm:", "### warm:") for ln in sections]
    lines += [f"figures/ and notebooks/ after the fresh run: {status}", ""]
    path.write_text("\n".join(lines).rstrip() + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--commit", default=None, help="profile this commit (default: HEAD)")
    ap.add_argument("--keep", type=Path, default=None, help="clone here and keep it (default: a temporary folder)")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers here")
    ap.add_argument("--doc", type=Path, default=DOC, help=f"write the report here (default {DOC.relative_to(ROOT)})")
    args = ap.parse_args(argv)
    base = args.keep or Path(tempfile.mkdtemp(prefix="prlib-profile-"))
    clone = base / "clone"
    subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", str(ROOT), str(clone)], check=True)
    if args.commit:
        subprocess.run(["git", "checkout", "--quiet", args.commit], cwd=clone, check=True)
    venv = (ROOT / ".venv").resolve() if (ROOT / ".venv").exists() else Path(sys.prefix)
    (clone / ".venv").symlink_to(venv)
    logs = base / "logs"
    logs.mkdir(exist_ok=True)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=clone, capture_output=True,
                            text=True).stdout.strip()
    head = {**machine(), "commit": commit, "date": time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}
    print(f"# make reproduce, profiled: commit {commit}, {head['date']}, "
          f"{head['cpu']}, {head['cpus']} CPUs, load average {head['load']:.2f}\n")
    results, sections = {}, []
    rate = None
    for name in ("fresh", "warm"):
        out = base / f"profile-{name}"
        shutil.rmtree(out, ignore_errors=True)
        if name == "warm":
            subprocess.run(["make", "clean-cache"], cwd=clone, check=True, capture_output=True)
        wall, cpu = _make(clone, "reproduce", _env(clone, out), logs / f"reproduce-{name}.log")
        if name == "fresh":
            status = subprocess.run(["git", "status", "--porcelain", "figures", "notebooks"], cwd=clone,
                                    capture_output=True, text=True).stdout.strip()
            # the engine rate of this run, on the compiled kernels, before the warm run
            _make(clone, "bench", _env(clone, base / "profile-bench"), logs / "bench.log")
            rate, c_ratio = engine_rate(logs / "bench.log")
            print(f"make bench: engine {rate:.2f} M steps/s on 1 thread, {c_ratio:.2f} x the C loop\n")
        results[name] = {"wall": wall, "cpu": cpu, **collect(out)}
        section = report(name, wall, cpu, results[name], rate)
        sections += section
        print("\n".join(section))
    said = "as committed (git status clean)" if not status else f"CHANGED:\n{status}"
    print("figures/ and notebooks/ after the fresh run: " + said)
    if args.doc:
        write_doc(args.doc, head, rate, c_ratio, bench_lines(logs / "bench.log"), sections, said, machine())
        print(f"wrote {args.doc}")
    if args.json:
        args.json.write_text(json.dumps({"rate": rate, "c_ratio": c_ratio, "runs": results,
                                         "git_status": status}, indent=2) + "\n")
    if not args.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0


def _cpu_name() -> str:
    for ln in Path("/proc/cpuinfo").read_text().splitlines():
        if ln.startswith("model name"):
            return ln.split(":", 1)[1].strip()
    return "unknown CPU"


if __name__ == "__main__":
    sys.exit(main())
