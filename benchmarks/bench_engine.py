"""``make bench``: environment steps per second of the Q-learning engine.

The workload is Fig. 2's epsilon-greedy run (Sec. 6): task Omega, 10 runs x
2000 episodes, H = 100, alpha = 0.05, gamma = 0.95, epsilon (the probability of
the greedy action) 0 -> +0.0005 per episode.  Each implementation is a function
returning ``(steps, seconds)``; :data:`IMPLEMENTATIONS` lists them, so another
row (a C loop of the same episodes, say) is one more function and one more
entry.  All rows run in the same process, one after the other, so their ratios
are comparable even on a busy machine; each row is the best of ``--repeat``
timings (the machine is shared, the minimum is the least disturbed one).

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
TARGET = 20e6  # steps/s on one core (issue 2)


# ------------------------------------------------------------------ the engine
def engine(n_threads: int, runs: int = RUNS, episodes: int = EPISODES) -> tuple[int, float]:
    """``kernels.learn_runs`` on the epsilon-greedy workload, on ``n_threads`` threads."""
    goal = task("omega").state
    seeds = run_seeds(SEED, runs)
    goals = np.full(runs, goal, dtype=np.int64)
    library = np.zeros((1, OFFICE.n_states), dtype=np.int8)
    past_index = np.full(runs, -1, dtype=np.int64)
    Q = np.zeros((runs, OFFICE.n_states, OFFICE.n_actions))
    gains = np.zeros((runs, episodes))
    steps = np.zeros((runs, episodes), dtype=np.int32)
    with exploration.threads(n_threads):
        t0 = time.perf_counter()
        kernels.learn_runs(seeds, goals, OFFICE.wall, OFFICE.free_states, kernels.EGREEDY,
                           EPS0, DEPS, 0.0, 0.0, episodes, HORIZON, ALPHA, GAMMA, library,
                           past_index, 0.0, 1.0, False, Q, gains, steps)
        dt = time.perf_counter() - t0
    engine.last_gain = float(gains.mean())
    return int(steps.sum()), dt


def engine_1_thread() -> tuple[int, float]:
    return engine(1)


def engine_2_threads() -> tuple[int, float]:
    return engine(2)


# ------------------------------------------------------------------ plain Python
def python_loop(runs: int = 1, episodes: int = 300, seed: int = SEED) -> tuple[int, float]:
    """The same episodes in pure Python (lists and ``random``): the rules of
    ``kernels.episode`` / ``learn_runs`` for the epsilon-greedy strategy, with
    only the random generator differing.  Fewer episodes (the first ones, the
    longest), measured as steps per second."""
    wall = OFFICE.wall.tolist()
    height, width = OFFICE.shape
    free = OFFICE.free_states.tolist()
    goal = task("omega").state
    moves = ((0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0))  # N, E, S, W
    rnd = random.Random(seed)
    uniform, randrange = rnd.random, rnd.randrange
    total_steps, total_gain = 0, 0.0
    t0 = time.perf_counter()
    for _ in range(runs):
        Q = [[0.0] * 4 for _ in range(width * height)]
        for k in range(episodes):
            eps = min(EPS0 + k * DEPS, 1.0)
            s = goal
            while s == goal:
                s = free[randrange(len(free))]
            x, y = s % width + uniform(), s // width + uniform()
            gain, n = 0.0, HORIZON
            for h in range(HORIZON):
                q = Q[s]
                if uniform() < eps:  # greedy, ties at random
                    best = max(q)
                    ties = [a for a in range(4) if q[a] == best]
                    a = ties[0] if len(ties) == 1 else ties[randrange(len(ties))]
                else:
                    a = randrange(4)
                dx, dy = moves[a]
                nx = x + dx + (2.0 * uniform() - 1.0) * 0.2
                ny = y + dy + (2.0 * uniform() - 1.0) * 0.2
                if not (nx < 0.0 or ny < 0.0 or int(ny) >= height or int(nx) >= width
                        or wall[int(ny)][int(nx)]):
                    x, y = nx, ny
                s2 = int(y) * width + int(x)
                if s2 == goal:
                    q[a] = (1.0 - ALPHA) * q[a] + ALPHA
                    gain, n = GAMMA ** h, h + 1
                    break
                q[a] = (1.0 - ALPHA) * q[a] + ALPHA * GAMMA * max(Q[s2])
                s = s2
            total_steps += n
            total_gain += gain
    dt = time.perf_counter() - t0
    python_loop.last_gain = total_gain / (runs * episodes)
    return total_steps, dt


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
    return 0


if __name__ == "__main__":
    sys.exit(main())
