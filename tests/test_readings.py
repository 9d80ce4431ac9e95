"""Each reading of an open choice (prlib.config.Readings), in isolation, against
values derived by hand from its definition, not from the kernels' arithmetic.

The random draws are reproduced with an independent Python SplitMix64 (the
generator of prlib.kernels, from its published definition), so a test can pick
a state whose next draws give the noise it needs.
"""
import numpy as np
import pytest

from prlib import kernels
from prlib.config import QParams, Readings
from prlib.domain import Domain, Task
from prlib.exploration import dynamics, q_learning

M64 = (1 << 64) - 1
E = 1


def splitmix(state: int) -> tuple[int, float]:
    """SplitMix64 (Steele, Lea & Flood 2014): the next state and a float in [0, 1)."""
    state = (state + 0x9E3779B97F4A7C15) & M64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    z ^= z >> 31
    return state, (z >> 11) / 2.0 ** 53


def state_with_noise(target: float, tol: float = 0.004) -> tuple[int, float, float]:
    """A generator state whose next two draws give x-noise within ``tol`` of ``target``
    (noise = (2u - 1) 0.2, Sec. 6), and the two noises."""
    for seed in range(1, 200_000):
        st, u = splitmix(seed)
        _, v = splitmix(st)
        nx = (2 * u - 1) * 0.2
        if abs(nx - target) < tol:
            return seed, nx, (2 * v - 1) * 0.2
    raise AssertionError("no such state found")


def test_python_splitmix_is_the_kernels_generator():
    st, kst = 12345, np.uint64(12345)
    for _ in range(5):
        st, u = splitmix(st)
        k, ku = kernels.uniform(kst)
        kst = np.uint64(int(k) & M64)  # numba hands the state back as a signed int
        assert (int(kst), ku) == (st, u)
    # a move in open space is x + 1 + noise_x, y + noise_y: the draws are ours
    seed, nx, ny = state_with_noise(0.1)
    r = np.array([seed], np.uint64)
    d = Domain.from_text("rrrr\nrrrr")
    x1, y1 = kernels.move(d.wall, 1.5, 0.5, E, kernels.PATH, r)
    assert x1 == pytest.approx(2.5 + nx, abs=1e-12) and y1 == pytest.approx(0.5 + ny, abs=1e-12)


@pytest.mark.parametrize("wall_rule,allowed", [(kernels.ENDPOINT, True), (kernels.PATH, False)])
def test_wall_rule_a_move_past_a_one_cell_wall(wall_rule, allowed):
    """From x = c + 0.95 a move East with noise +0.15 ends at c + 2.1, beyond the
    one-cell wall at column c + 1: ``endpoint`` checks only the end cell (free) and
    allows it; ``path`` sees the straight path cross the wall and keeps the robot."""
    d = Domain.from_text("rr-rr")  # c = 1: wall at column 2, free cell 3 beyond it
    seed, nx, ny = state_with_noise(0.15)
    x0, y0 = 1.95, 0.5
    x1, y1 = kernels.move(d.wall, x0, y0, E, wall_rule, np.array([seed], np.uint64))
    if allowed:
        assert x1 == pytest.approx(x0 + 1 + nx, abs=1e-12) and int(x1) == 3  # jumped the wall
        assert y1 == pytest.approx(y0 + ny, abs=1e-12)
    else:
        assert (x1, y1) == (x0, y0)


def test_wall_rule_both_block_a_move_that_ends_in_a_wall():
    d = Domain.from_text("rr-rr")
    seed, nx, _ = state_with_noise(-0.1)  # 1.5 + 1 - 0.1 = 2.4: inside the wall
    for rule in (kernels.PATH, kernels.ENDPOINT):
        assert kernels.move(d.wall, 1.5, 0.5, E, rule, np.array([seed], np.uint64)) == (1.5, 0.5)


def test_readings_map_onto_the_kernels_ints():
    assert dynamics(Readings()) == (0, kernels.PATH)
    assert dynamics(Readings(wall="endpoint", gain="h")) == (1, kernels.ENDPOINT)


@pytest.mark.parametrize("gain,expected", [("h-1", 1.0), ("h", 0.95)])
def test_gain_reading_on_a_goal_reached_on_the_first_action(gain, expected):
    """A goal reached on the 1st action gains gamma**(1-1) = 1 under ``h-1`` (Eq. 1
    from h = 0) and gamma**1 = 0.95 under ``h`` (Table 1 from h = 1)."""
    d = Domain.from_text("----\n-rr-\n----")  # start (1, 1), goal (2, 1) one step East
    res = q_learning(Task((2, 1), domain=d), "1-greedy", runs=200, seed=3,
                     q=QParams(episodes=1, horizon=1), readings=Readings(gain=gain))
    assert set(np.unique(res.gains)) == {0.0, expected}
