"""Steps per second of the Gymnasium environment ``prlib/Office-v0`` beside the
engine's, measured in the same run.

    python benchmarks/bench_env.py [--steps 200000] [--repeat 3]

Rows (each a function returning ``(steps, seconds)``, as in ``bench_engine.py``):

* ``env.step``: the environment made with ``gymnasium.make`` (so with its
  default wrappers, as an agent library gets it) on task Omega, actions drawn
  beforehand uniformly at random, a reset after every episode (H = 100): the
  cost of the environment alone.  :func:`env_steps_per_second` returns it
  (``unwrapped=True``: the bare ``OfficeEnv``, without Gymnasium's wrappers);
* ``env + Python Q-learning``: the README's tabular epsilon-greedy Q-learning
  loop over the same environment (the agent's own numpy work included);
* ``engine``: the paper's epsilon-greedy Q-learning of Fig. 2 in
  ``prlib.kernels.learn_runs`` (through ``prlib.exploration.learn``) on one
  thread: 10 runs x 2000 episodes on Omega, H = 100.

Each row is the best of ``--repeat`` rounds that time every row once each
(the machine is shared: the best is the least disturbed, round-robin keeps the
ratios fair), after a warm-up that compiles the kernels.
"""
from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import prlib.envs  # noqa: F401  (registers prlib/Office-v0)
from prlib import kernels
from prlib.paper.config import QParams
from prlib.domain import OFFICE, task
from prlib.exploration import Strategy, learn, threads

from bench_engine import round_robin  # benchmarks/ is sys.path[0] when run as a script
from prlib.results import run_seeds

GOAL, SEED = "omega", 2013
ENGINE_RUNS, ENGINE_EPISODES, EPS_STEP = 10, 2000, 0.0005  # Fig. 2's workload (Sec. 6)


def _make(unwrapped: bool = False):
    env = gym.make(prlib.envs.ENV_ID, goal=GOAL)
    return env.unwrapped if unwrapped else env


def env_row(steps: int = 200_000, unwrapped: bool = False, seed: int = SEED) -> tuple[int, float]:
    """``steps`` calls of ``env.step`` with random actions (and the resets between
    episodes): (steps, seconds)."""
    env = _make(unwrapped)
    actions = np.random.default_rng(seed).integers(0, 4, steps).tolist()
    step, reset = env.step, env.reset
    reset(seed=seed)
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
    return steps, time.perf_counter() - t0


def env_steps_per_second(steps: int = 200_000, repeat: int = 3, unwrapped: bool = False,
                         seed: int = SEED) -> float:
    """The best rate of ``env.step`` (steps/s) over ``repeat`` timings of :func:`env_row`."""
    env_row(1000, unwrapped, seed)  # warm-up: compiles kernels.move and start_position
    return max(s / dt for s, dt in (env_row(steps, unwrapped, seed) for _ in range(repeat)))


def python_q_learning_row(episodes: int = 300, seed: int = SEED) -> tuple[int, float]:
    """The README's loop: tabular Q-learning in Python over the environment
    (alpha 0.05, gamma 0.95, a random action with probability 0.1, greedy ties at random)."""
    env = _make()
    Q = np.zeros((env.observation_space.n, env.action_space.n))
    rng, alpha, gamma, explore = np.random.default_rng(seed), 0.05, 0.95, 0.1
    n = 0
    t0 = time.perf_counter()
    for episode in range(episodes):
        s, _ = env.reset(seed=seed if episode == 0 else None)
        done = False
        while not done:
            greedy = np.flatnonzero(Q[s] == Q[s].max())  # ties broken at random
            a = int(rng.integers(4)) if rng.random() < explore else int(rng.choice(greedy))
            s2, r, terminated, truncated, _ = env.step(a)
            Q[s, a] += alpha * (r + gamma * (not terminated) * Q[s2].max() - Q[s, a])
            s, done = s2, terminated or truncated
            n += 1
    return n, time.perf_counter() - t0


def engine_row(runs: int = ENGINE_RUNS, episodes: int = ENGINE_EPISODES) -> tuple[int, float]:
    """Fig. 2's epsilon-greedy Q-learning in the engine, on one thread."""
    goal = task(GOAL).state
    strategy = Strategy("egreedy", kernels.EGREEDY, deps=EPS_STEP)
    q = QParams(episodes=episodes)
    with threads(1):
        t0 = time.perf_counter()
        res = learn(np.full(runs, goal), run_seeds(SEED, runs), strategy, q, domain=OFFICE)
        dt = time.perf_counter() - t0
    return int(res.steps.sum()), dt


def measure(steps: int = 200_000, repeat: int = 3) -> dict:
    """steps/s of every row, best of ``repeat`` round-robin rounds."""
    rows = {"env.step (gymnasium.make)": lambda: env_row(steps),
            "env.step (unwrapped OfficeEnv)": lambda: env_row(steps, unwrapped=True),
            "env + Python Q-learning": lambda: python_q_learning_row(),
            "engine Q-learning (1 thread)": lambda: engine_row()}
    env_row(1000)
    engine_row(1, 10)  # warm-up (compiles; the kernels' cache makes it quick)
    return round_robin(rows, repeat)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200_000, help="env.step calls per timing")
    ap.add_argument("--repeat", type=int, default=3, help="round-robin rounds (best is kept)")
    args = ap.parse_args(argv)
    best = measure(args.steps, args.repeat)
    engine = best["engine Q-learning (1 thread)"]
    print(f"{'row':34s} {'steps/s':>12s} {'engine / row':>13s}")
    for key, rate in best.items():
        print(f"{key:34s} {rate:12,.0f} {engine / rate:12.0f}x")
    return best


if __name__ == "__main__":
    main()
