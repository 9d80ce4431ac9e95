"""Throughput of prlib's engine against a C loop and a plain-Python loop of the
same episodes, and the wall time of ``make reproduce``.

    python benchmarks/bench_reference.py [--runs 20] [--repeat 5] [--json out.json]

Prints, in one run, environment steps per second for

* the engine (prlib.kernels through the public API) on 1 and 2 threads, for
  epsilon-greedy Q-learning, pi-reuse and PRQ-Learning on the office map;
* the same epsilon-greedy episodes in plain Python (``bench_engine.python_loop``:
  the engine's move rule and order of random draws, on ``random.random``) and
  in C (``benchmarks/reference.c``, compiled here with ``gcc -O2`` into the
  git-ignored ``benchmarks/_build/``; skipped with a message without a compiler);
* the ratios engine/C per core and engine/Python, against the target
  engine >= 1.0 x C per core (the engine as fast as plain compiled code);
* a check that the C loop runs the same workload: its mean gain and mean
  episode length over many runs agree with the engine's (a two-sample z test
  on independent seeds), and with the same seeds its episode lengths match;
  and the same-seeds check for the Python loop (run on a Python SplitMix64);
* ``build/timings.json`` (written by ``python -m prlib.paper.reproduce``, untracked): the wall
  time of every notebook and in total.

Each implementation is one function returning ``(steps, seconds)``, as in
``bench_engine.py`` (whose engine and plain-Python rows are reused here); speeds
are the best of ``--repeat`` rounds that time every row once each (the machine
is shared: the best is the least disturbed, and round-robin keeps the ratios
fair), after a warm-up that compiles the kernels.  The load average
is printed: with other work on the machine the 2-thread rows drop first.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import bench_engine as be  # benchmarks/ is sys.path[0] when run as a script
import bench_env
from prlib.domain import OFFICE, Domain, task
from prlib import kernels as K
from prlib.paper.config import PRQParams, QParams, ReuseParams
from prlib.exploration import learn, q_learning, strategy
from prlib.paper.paths import BUILD as OUTPUTS  # build/ of the checkout (this file has its own BUILD)
from prlib.results import run_seeds
from prlib.reuse import pi_reuse, prq_learning

HERE = Path(__file__).resolve().parent
BUILD = HERE / "_build"  # git-ignored
SOURCE = HERE / "reference.c"
TARGET_C_RATIO = 1.0  # engine >= 1.0 x C per core: as fast as the same loop in C
TARGET_REPRODUCE_S = {"paper": 90.0, "repetitions100": 900.0}


@dataclass(frozen=True)
class Workload:
    """The benchmark's episodes, bench_engine's workload: the paper's settings
    (params/paper.yaml) on task Omega, with the paper's epsilon-greedy schedule
    eps = min(0.0005 k, 1) as the probability of the greedy action."""

    task: str = "omega"
    runs: int = 20  # 2 x bench_engine.RUNS: longer timings, less noise
    episodes: int = be.EPISODES
    horizon: int = be.HORIZON
    alpha: float = be.ALPHA
    gamma: float = be.GAMMA
    eps0: float = be.EPS0
    deps: float = be.DEPS
    seed: int = be.SEED

    @property
    def goal(self) -> int:
        return task(self.task).state

    @property
    def q(self) -> QParams:
        return QParams(alpha=self.alpha, gamma=self.gamma, episodes=self.episodes,
                       horizon=self.horizon)

    def seeds(self, root: int | None = None, runs: int | None = None) -> np.ndarray:
        return run_seeds(self.seed if root is None else root, runs or self.runs)


# ---------------------------------------------------------------- timing
def _timed(fn):
    t0 = time.perf_counter()
    res = fn()
    return int(res.steps.sum()), time.perf_counter() - t0


# ---------------------------------------------------------------- the engine
def engine_egreedy(w: Workload, n_threads: int) -> tuple[int, float]:
    """Q-learning with the paper's epsilon-greedy (kernels.learn_runs), bench_engine's row."""
    return be.engine(n_threads, runs=w.runs, episodes=w.episodes)


def engine_endpoint(w: Workload, n_threads: int) -> tuple[int, float]:
    """The same under the ``endpoint`` wall reading (the rule's cost, both readings)."""
    return be.engine(n_threads, runs=w.runs, episodes=w.episodes, wall_rule=K.ENDPOINT)


def fixed_library(w: Workload, names=("omega1", "omega2", "omega3", "omega4")) -> np.ndarray:
    """A few fixed past policies: greedy policies learned on the tasks of Fig. 1."""
    return np.stack([q_learning(n, "egreedy", runs=1, seed=w.seed + i, q=w.q).policies()[0]
                     for i, n in enumerate(names)])


def engine_pi_reuse(w: Workload, n_threads: int, library: np.ndarray) -> tuple[int, float]:
    """pi-reuse (Table 1) of the first fixed policy, psi = 1, nu = 0.95."""
    return _timed(lambda: pi_reuse(library[0], w.task, ReuseParams(psi=1.0, nu=0.95), runs=w.runs,
                                   seed=w.seed, q=w.q, n_threads=n_threads))


def engine_prq(w: Workload, n_threads: int, library: np.ndarray) -> tuple[int, float]:
    """PRQ-Learning (Table 2) reusing all the fixed policies, tau += 0.05 per episode."""
    return _timed(lambda: prq_learning(w.task, library, runs=w.runs, seed=w.seed, q=w.q,
                                       prq_params=PRQParams(tau0=0.0, dtau=0.05), trace=False,
                                       n_threads=n_threads))


# ---------------------------------------------------------------- C
def compile_reference() -> tuple[Path | None, str]:
    """``gcc -O2`` benchmarks/reference.c into benchmarks/_build/; (None, why) if impossible."""
    cc = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if not cc:
        return None, "no C compiler (gcc/cc) on PATH: the C loop is skipped"
    BUILD.mkdir(exist_ok=True)
    exe = BUILD / "reference"
    cmd = [cc, "-O2", "-o", str(exe), str(SOURCE), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return None, f"{' '.join(cmd)} failed: the C loop is skipped\n{r.stderr.strip()}"
    return exe, " ".join(Path(c).name if i == 0 else c for i, c in enumerate(cmd))


def write_map(domain: Domain, path: Path) -> Path:
    """The map as the C loop reads it: one row of '-', 'r', 'c', 'd' per line."""
    path.write_text("\n".join("".join(row) for row in domain.grid) + "\n")
    return path


def c_loop(exe: Path, w: Workload, seeds: np.ndarray) -> dict:
    """Run the C loop; its own clock times the learning loops only."""
    mp = write_map(OFFICE, BUILD / "office.map")
    args = [str(exe), str(mp), str(w.goal), str(w.episodes), str(w.horizon), repr(w.alpha),
            repr(w.gamma), repr(w.eps0), repr(w.deps), *(str(int(s)) for s in seeds)]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout.split("\n")
    runs = [ln.split() for ln in out if ln.startswith("run ")]
    last = next(ln.split() for ln in out if ln.startswith("elapsed "))
    return {"W": np.array([float(r[1]) for r in runs]),
            "mean_steps": np.array([float(r[2]) for r in runs]),
            "steps": np.array([int(r[3]) for r in runs]),
            "seconds": float(last[1]), "total_steps": int(last[3])}


def c_egreedy(exe: Path, w: Workload) -> tuple[int, float]:
    r = c_loop(exe, w, w.seeds())
    return r["total_steps"], r["seconds"]


def validate_c(exe: Path, w: Workload, runs: int = 100, z_max: float = 4.0) -> tuple[bool, list[str]]:
    """Is the C loop the engine's workload?  (1) Statistically: per-run mean
    gain W and mean episode length on independent seeds (engine root seed,
    C root seed + 1), two-sample z test |z| < z_max.  (2) With the same seeds
    the SplitMix64 streams are drawn in the same order, so the episode lengths
    should agree run by run."""
    eng = learn(np.full(runs, w.goal), w.seeds(runs=runs), strategy("egreedy"), w.q)
    c = c_loop(exe, w, w.seeds(root=w.seed + 1, runs=runs))
    lines, ok = [], True
    for name, e, cv in (("mean gain W", eng.W, c["W"]),
                        ("mean steps/episode", eng.steps.mean(axis=1), c["mean_steps"])):
        z = (cv.mean() - e.mean()) / np.sqrt(e.var(ddof=1) / len(e) + cv.var(ddof=1) / len(cv))
        ok &= abs(z) < z_max
        lines.append(f"{name:>20}: engine {e.mean():.4f} ± {e.std(ddof=1) / np.sqrt(len(e)):.4f}, "
                     f"C {cv.mean():.4f} ± {cv.std(ddof=1) / np.sqrt(len(cv)):.4f} "
                     f"(s.e., {runs} runs each); z = {z:+.2f} {'ok' if abs(z) < z_max else 'DIFFERENT'}"
                     f" (|z| < {z_max:g})")
    same = c_loop(exe, w, w.seeds(runs=runs))
    eq = int((same["steps"] == eng.steps.sum(axis=1)).sum())
    dW = float(np.abs(same["W"] - eng.W).max())
    lines.append(f"{'same seeds':>20}: episode lengths identical in {eq}/{runs} runs, "
                 f"max |W_C - W_engine| = {dW:.1e}")
    return bool(ok), lines


# ---------------------------------------------------------------- make reproduce
def reproduce_timings(path: Path | None = None) -> list[str]:
    path = path or OUTPUTS / "timings.json"
    if not path.exists():
        return [f"{path} not found: run `make reproduce` first"]
    data = json.loads(path.read_text())
    secs = data.get("seconds", {})
    lines = [f"run: {data.get('run', '?')}"]
    lines += [f"{name:>32}: {s:8.1f} s" for name, s in secs.items() if name != "total"]
    total = secs.get("total")
    if total is not None:
        target = TARGET_REPRODUCE_S.get(data.get("run"))
        verdict = f" (target <= {target:.0f} s: {'met' if total <= target else 'NOT met'})" if target else ""
        lines.append(f"{'total':>32}: {total:8.1f} s{verdict}")
    return lines


# ---------------------------------------------------------------- main
def measure(w: Workload, repeat: int, python_episodes: int = 300) -> dict:
    """Steps/s of every implementation (a dict, printed by :func:`report`)."""
    import numba

    two = min(2, numba.config.NUMBA_NUM_THREADS)
    library = fixed_library(w)
    kernels = {"egreedy": engine_egreedy, "endpoint": engine_endpoint,
               "pi_reuse": lambda w, t: engine_pi_reuse(w, t, library),
               "prq": lambda w, t: engine_prq(w, t, library)}
    small = Workload(**{**asdict(w), "runs": 2, "episodes": 5})
    for fn in kernels.values():  # compile / load the kernels before timing
        fn(small, two)
    exe, how = compile_reference()
    rows = {(name, t): (lambda fn=fn, t=t: fn(w, t)) for name, fn in kernels.items() for t in (1, two)}
    rows["python"] = lambda: be.python_loop(episodes=python_episodes)
    rows["env"] = lambda: bench_env.env_row()  # gymnasium.make("prlib/Office-v0"), random actions
    rows["env_q"] = lambda: bench_env.python_q_learning_row()  # the README's Q-learning over it
    if exe:
        rows["c"] = lambda: c_egreedy(exe, w)
    out = {"workload": asdict(w), "repeat": repeat, "threads": [1, two], "engine": {},
           "load": [os.getloadavg()[0]], "python_episodes": python_episodes, "c_build": how}
    best = be.round_robin(rows, repeat)
    for name in kernels:
        out["engine"][name] = {t: best[(name, t)] for t in (1, two)}
    out["python"], out["c"] = best["python"], best.get("c")
    out["env"], out["env_q"] = best["env"], best["env_q"]
    if exe:
        out["c_valid"], out["c_validation"] = validate_c(exe, w)
    out["python_same"] = be.python_matches_engine()
    out["load"].append(os.getloadavg()[0])
    return out


def report(m: dict) -> None:
    w = m["workload"]
    t1, t2 = m["threads"]
    print(f"Workload: task {w['task']}, {w['runs']} runs x {w['episodes']} episodes, H={w['horizon']}, "
          f"alpha={w['alpha']}, gamma={w['gamma']}, eps=min({w['eps0']:g} + {w['deps']:g} k, 1) "
          f"greedy; best of {m['repeat']}")
    print(f"Machine: {os.cpu_count()} CPUs ({_cpu_name()}); load average before timing "
          f"{m['load'][0]:.2f}, after {m['load'][1]:.2f}")
    print(f"\n{'implementation':<34}{'M steps/s':>12}")
    for name, rates in m["engine"].items():
        for t in (t1, t2):
            print(f"{'engine ' + name + f', {t} thread' + ('s' if t > 1 else ''):<34}{rates[t] / 1e6:>12.2f}")
    print(f"{'plain Python loop (egreedy)':<34}{m['python'] / 1e6:>12.3f}"
          f"   (1 run x {m['python_episodes']} episodes)")
    print(f"{'env.step, gymnasium (random)':<34}{m['env'] / 1e6:>12.3f}")
    print(f"{'Python Q-learning over the env':<34}{m['env_q'] / 1e6:>12.3f}")
    if m["c"]:
        print(f"{'C loop gcc -O2 (egreedy), 1 core':<34}{m['c'] / 1e6:>12.2f}")
    else:
        print(f"C loop: {m['c_build']}")
    e1, e2 = m["engine"]["egreedy"][t1], m["engine"]["egreedy"][t2]
    same, n = m["python_same"]
    print(f"  Python loop on the engine's SplitMix64 streams, same seeds: episode lengths "
          f"identical in {same}/{n} episodes")
    print("\nRatios (epsilon-greedy):")
    print(f"  engine / plain Python, 1 thread : {e1 / m['python']:8.1f} x")
    print(f"  engine / env.step, 1 thread     : {e1 / m['env']:8.1f} x  (the engine also learns)")
    if m["c"]:
        per_core = e1 / m["c"]
        print(f"  engine / C per core, 1 thread   : {per_core:8.3f}  "
              f"(target >= {TARGET_C_RATIO}: {'met' if per_core >= TARGET_C_RATIO else 'NOT met'})")
        print(f"  engine / C per core, {t2} threads  : {e2 / t2 / m['c']:8.2f}  (engine {t2}-thread rate / {t2} / C)")
        print(f"  engine {t2} threads / 1 thread     : {e2 / e1:8.2f}")
        print(f"\nSame workload?  ({m['c_build']})")
        for ln in m["c_validation"]:
            print("  " + ln)
        print(f"  -> C loop {'runs the engine workload' if m['c_valid'] else 'DIFFERS from the engine'}")
    print("\nmake reproduce (build/timings.json):")
    for ln in reproduce_timings():
        print("  " + ln)


def _cpu_name() -> str:
    try:
        for ln in Path("/proc/cpuinfo").read_text().splitlines():
            if ln.startswith("model name"):
                return ln.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=20, help="runs per timing (default 20)")
    ap.add_argument("--episodes", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5, help="timings per implementation; the best counts")
    ap.add_argument("--python-episodes", type=int, default=300,
                    help="episodes of the plain-Python row (1 run, the first and longest)")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers here")
    args = ap.parse_args(argv)
    w = Workload(runs=args.runs, episodes=args.episodes)
    m = measure(w, args.repeat, args.python_episodes)
    report(m)
    if args.json:
        args.json.write_text(json.dumps(m, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
