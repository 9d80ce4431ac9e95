"""Environment steps per second of the Q-learning engine against the same
episodes in plain Python.

(``make bench`` runs ``benchmarks/bench_reference.py``, which reuses this
file's engine and plain-Python rows and adds a C loop and the other
algorithms; this script is the short stand-alone version.)

The workload is Fig. 2's epsilon-greedy run (Sec. 6): task Omega, 10 runs x
2000 episodes, H = 100, alpha = 0.05, gamma = 0.95, epsilon (the probability of
the greedy action) 0 -> +0.0005 per episode.  Each implementation is a function
returning ``(steps, seconds)``; :data:`IMPLEMENTATIONS` lists them, so another
row (a C loop of the same episodes, say) is one more function and one more
entry.  All rows run in the same process, one after the other, so their ratios
are comparable even on a busy machine; each row is the best of ``--repeat``
timings (the machine is shared, the minimum is the least disturbed one).

The plain-Python row runs the engine's dynamics (``kernels._move``: a move
whose straight path ends in or crosses a wall cell, or leaves the map, is
blocked) and draws its random numbers in the engine's order; only the
generator differs (``random.random``, Mersenne Twister, instead of the
engine's SplitMix64, which in pure Python would time integer masking rather
than the loop).  :func:`python_matches_engine` runs the same loop on a Python
SplitMix64 and checks that it gives the engine's episode lengths exactly.

    python benchmarks/bench_engine.py [--repeat 3] [--python-episodes 300]
"""
from __future__ import annotations

import argparse
import random
import sys
import time

import numpy as np

from prlib import exploration, kernels
from prlib.domain import OFFICE, task
from prlib.results import run_seeds

RUNS, EPISODES, HORIZON, ALPHA, GAMMA, SEED = 10, 2000, 100, 0.05, 0.95, 2013
EPS0, DEPS = 0.0, 0.0005
TARGET = 20e6  # steps/s on one core, the engine's floor on the office map


# ------------------------------------------------------------------ timing
def round_robin(rows: dict, repeat: int) -> dict:
    """Best steps/s of every ``row() -> (steps, seconds)``, timing all rows
    once per round for ``repeat`` rounds, so a change of load on the shared
    machine hits every row alike and the ratios stay comparable."""
    best = dict.fromkeys(rows, 0.0)
    for _ in range(repeat):
        for key, row in rows.items():
            steps, sec = row()
            best[key] = max(best[key], steps / sec)
    return best


# ------------------------------------------------------------------ the engine
def engine(n_threads: int, runs: int = RUNS, episodes: int = EPISODES,
           wall_rule: int = kernels.PATH) -> tuple[int, float]:
    """``kernels.learn_runs`` on the epsilon-greedy workload, on ``n_threads`` threads,
    under the ``wall_rule`` reading (the default dynamics: PATH)."""
    goal = task("omega").state
    runs_ = kernels.LearnRuns(run_seeds(SEED, runs), np.full(runs, goal, dtype=np.int64),
                              np.full(runs, -1, dtype=np.int64),
                              np.zeros((runs, OFFICE.n_states, OFFICE.n_actions)),
                              np.zeros((runs, episodes)), np.zeros((runs, episodes), dtype=np.int32))
    world = kernels.World(OFFICE.wall, OFFICE.free_states, wall_rule)
    learning = kernels.Learning(HORIZON, ALPHA, GAMMA, 0)
    act = exploration.acting(kernels.EGREEDY, EPS0)
    library = np.zeros((0, OFFICE.n_states), dtype=np.int8)
    with exploration.threads(n_threads):
        t0 = time.perf_counter()
        exploration.in_parallel(kernels.learn_runs, runs_, world, learning, act,
                                kernels.Schedule(DEPS, 0.0), library)
        dt = time.perf_counter() - t0
    gains, steps = runs_.gains, runs_.steps
    engine.last_gain = float(gains.mean())
    engine.last_steps = steps
    return int(steps.sum()), dt


def engine_1_thread() -> tuple[int, float]:
    return engine(1)


def engine_2_threads() -> tuple[int, float]:
    return engine(2)


# ------------------------------------------------------------------ plain Python
_MASK = (1 << 64) - 1


def splitmix64(seed: int):
    """The engine's generator (kernels._next / kernels.uniform) in pure Python:
    a function returning the next float in [0, 1) of the stream ``seed``."""
    st = int(seed) & _MASK

    def uniform() -> float:
        nonlocal st
        st = (st + 0x9E3779B97F4A7C15) & _MASK
        z = st
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
        return ((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0)

    return uniform


def _crosses(x0: float, y0: float, x1: float, y1: float, cx: int, cy: int) -> bool:
    """kernels._crosses: does the segment pass through the inside of cell
    [cx, cx+1) x [cy, cy+1)?  (Slab test, one axis after the other.)"""
    t0, t1 = 0.0, 1.0
    for p, d, lo in ((x0, x1 - x0, cx), (y0, y1 - y0, cy)):
        if d == 0.0:
            if p < lo or p >= lo + 1.0:
                return False
        else:
            a, b = (lo - p) / d, (lo + 1.0 - p) / d
            t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 < t1


def python_loop(runs: int = 1, episodes: int = 300, seed: int = SEED,
                same_generator: bool = False) -> tuple[int, float]:
    """The same episodes in pure Python (lists and floats): the rules of
    ``kernels._episode`` / ``learn_runs`` for the epsilon-greedy strategy,
    with the engine's move rule (``kernels._move``) and its order of random
    draws (start cell, position in it, the epsilon draw, a tie-break or a
    random action, two noise draws per move).  The generator is
    ``random.Random(seed)`` for the timings, or with ``same_generator`` the
    engine's SplitMix64 seeded like ``learn_runs`` (``run_seeds(seed, runs)``),
    which reproduces the engine's episodes.  Fewer episodes than the engine
    rows (the first ones, the longest), measured as steps per second.
    ``python_loop.last_steps`` holds the episode lengths (runs x episodes)."""
    wall = OFFICE.wall.tolist()
    height, width = OFFICE.shape
    free = OFFICE.free_states.tolist()
    n_free = len(free)
    goal = task("omega").state
    moves = ((0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0))  # N, E, S, W
    noise = kernels.NOISE
    streams = ([splitmix64(s) for s in run_seeds(seed, runs)] if same_generator
               else [random.Random(seed + r).random for r in range(runs)])
    all_steps = []
    total_steps, total_gain = 0, 0.0
    t0 = time.perf_counter()
    for uniform in streams:
        Q = [[0.0] * 4 for _ in range(width * height)]
        run_steps = []
        for k in range(episodes):
            eps = min(EPS0 + k * DEPS, 1.0)
            while True:  # kernels._start: a uniform free cell other than the goal
                s = free[int(uniform() * n_free)]
                if s != goal:
                    break
            x = s % width + uniform()
            y = s // width + uniform()
            gain, n = 0.0, HORIZON
            for h in range(HORIZON):
                q = Q[s]
                if uniform() < eps:  # greedy, ties broken uniformly at random
                    best = max(q)
                    ties = [b for b in range(4) if q[b] == best]
                    a = ties[0] if len(ties) == 1 else ties[int(uniform() * len(ties))]
                else:
                    a = int(uniform() * 4)
                # kernels._move: unit move plus noise; blocked if the path ends in
                # or crosses a wall cell, or leaves the map
                dx, dy = moves[a]
                nx = x + dx + (2.0 * uniform() - 1.0) * noise
                ny = y + dy + (2.0 * uniform() - 1.0) * noise
                if nx >= 0.0 and ny >= 0.0:
                    cx, cy = int(nx), int(ny)
                    if cy < height and cx < width and not wall[cy][cx]:
                        sx, sy = int(x), int(y)
                        blocked = False
                        if abs(cx - sx) + abs(cy - sy) > 1:  # only then a third cell
                            for gy in range(min(sy, cy), max(sy, cy) + 1):
                                for gx in range(min(sx, cx), max(sx, cx) + 1):
                                    if wall[gy][gx] and _crosses(x, y, nx, ny, gx, gy):
                                        blocked = True
                        if not blocked:
                            x, y = nx, ny
                s2 = int(y) * width + int(x)
                if s2 == goal:
                    q[a] = (1.0 - ALPHA) * q[a] + ALPHA * 1.0
                    gain, n = GAMMA ** h, h + 1
                    break
                q[a] = (1.0 - ALPHA) * q[a] + ALPHA * GAMMA * max(Q[s2])
                s = s2
            run_steps.append(n)
            total_steps += n
            total_gain += gain
        all_steps.append(run_steps)
    dt = time.perf_counter() - t0
    python_loop.last_gain = total_gain / (runs * episodes)
    python_loop.last_steps = np.array(all_steps)
    return total_steps, dt


def python_matches_engine(runs: int = 2, episodes: int = 100) -> tuple[int, int]:
    """Run the plain-Python loop on the engine's SplitMix64 streams and the
    engine on the same seeds: (episodes with identical lengths, episodes).
    Equal counts mean both rows do the same work, step for step."""
    python_loop(runs=runs, episodes=episodes, same_generator=True)
    engine(1, runs=runs, episodes=episodes)
    same = int((python_loop.last_steps == engine.last_steps).sum())
    return same, runs * episodes


# ------------------------------------------------------------------ the table
#: (row name, function returning (steps, seconds)).  Add a C row here.
IMPLEMENTATIONS = [
    ("numba engine, 1 thread", engine_1_thread),
    ("numba engine, 2 threads", engine_2_threads),
    ("plain Python loop", python_loop),
]
BASELINE = "plain Python loop"


def steps_per_second(fn, repeat: int) -> tuple[float, int]:
    """Best steps/s of ``repeat`` calls of ``fn`` and the steps of one call."""
    best, steps = 0.0, 0
    for _ in range(repeat):
        steps, dt = fn()
        best = max(best, steps / dt)
    return best, steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timings per row; the best is kept")
    ap.add_argument("--python-episodes", type=int, default=300,
                    help="episodes of the plain-Python row (1 run)")
    args = ap.parse_args(argv)
    impls = [(name, (lambda: python_loop(episodes=args.python_episodes)) if fn is python_loop
              else fn) for name, fn in IMPLEMENTATIONS]

    t0 = time.perf_counter()
    engine(1, runs=2, episodes=5)  # warm-up: load or compile the kernel, outside the timings
    print(f"warm-up (load/compile learn_runs): {time.perf_counter() - t0:.2f} s")
    print(f"workload: epsilon-greedy on Omega, H = {HORIZON}; engine rows {RUNS} runs x "
          f"{EPISODES} episodes; Python row 1 run x {args.python_episodes} episodes; "
          f"best of {args.repeat}\n")

    rates = {}
    for name, fn in impls:
        rates[name], steps = steps_per_second(fn, args.repeat)
        print(f"  {name:<26} {rates[name] / 1e6:8.2f} M steps/s   ({steps:,} steps per call)",
              flush=True)
    base = rates[BASELINE]
    print(f"\n{'implementation':<28}{'M steps/s':>10}{'x ' + BASELINE:>24}")
    for name, _ in impls:
        print(f"{name:<28}{rates[name] / 1e6:>10.2f}{rates[name] / base:>24.1f}")
    two, one = rates["numba engine, 2 threads"], rates["numba engine, 1 thread"]
    print(f"\n2 threads / 1 thread: {two / one:.2f}")
    ok = one >= TARGET
    print(f"target >= {TARGET / 1e6:.0f} M steps/s on one core: "
          f"{'met' if ok else 'NOT met'} ({one / 1e6:.1f})")
    engine(1, episodes=args.python_episodes)
    print(f"mean gain of the first {args.python_episodes} episodes (sanity, same rules): "
          f"engine {engine.last_gain:.3f} ({RUNS} runs), Python {python_loop.last_gain:.3f} (1 run)")
    same, n = python_matches_engine()
    print(f"Python loop on the engine's SplitMix64 streams: episode lengths identical in "
          f"{same}/{n} episodes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
