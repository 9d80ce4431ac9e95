"""Property-based tests of the domain dynamics (hypothesis), on random maps.

For random rectangular maps of '-', 'r', 'c', 'd', random seeds and random
action sequences: the robot never enters a wall, never leaves the map, every
state stays in [0, n_states), a move is a unit move plus at most 0.2 of noise
per coordinate or no move at all (Sec. 6), and every episode ends by H.
The kernels are called directly (``kernels.move``, ``kernels.episode``).
"""
import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from prlib import kernels
from prlib.domain import MOVES, Domain  # MOVES: (dx, dy) of N, E, S, W, row 0 on top
from prlib.exploration import acting
from strategies import maps

SETTINGS = settings(max_examples=80, deadline=None,  # numba compiles on the first call
                    suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(min_value=0, max_value=2**64 - 1)


def _rng(seed):
    return np.array([seed], dtype=np.uint64)


def _start(d: Domain, pick: int, u: float, v: float) -> tuple[float, float]:
    """A uniform position inside a free cell, as the kernels start episodes."""
    s = int(d.free_states[pick % len(d.free_states)])
    x, y = d.cell(s)
    return kernels.in_cell(x, u), kernels.in_cell(y, v)


def _assert_inside_free_cell(d: Domain, x: float, y: float):
    assert 0.0 <= x < d.width and 0.0 <= y < d.height, (x, y)
    cx, cy = int(x), int(y)
    assert d.wall[cy, cx] == 0, f"entered the wall cell ({cx}, {cy})"
    assert 0 <= cy * d.width + cx < d.n_states


@SETTINGS
@given(text=maps(), seed=seeds, pick=st.integers(0, 10**6),
       u=st.floats(0.0, 1.0, exclude_max=True), v=st.floats(0.0, 1.0, exclude_max=True),
       actions=st.lists(st.integers(0, 3), min_size=1, max_size=60),
       wall_rule=st.sampled_from([kernels.PATH, kernels.ENDPOINT]))
def test_moves_never_enter_a_wall_nor_leave_the_map(text, seed, pick, u, v, actions, wall_rule):
    """Under either wall reading a move never ends inside a wall cell or off the map."""
    d = Domain.from_text(text)
    x, y = _start(d, pick, u, v)
    rng = _rng(seed)
    for a in actions:
        nx, ny = kernels.move(d.wall, x, y, a, wall_rule, rng)
        _assert_inside_free_cell(d, nx, ny)
        # Sec. 6: either the move is blocked (the robot stays exactly where it
        # was) or it is the unit move of `a` plus U(-0.2, 0.2) per coordinate.
        if (nx, ny) != (x, y):
            dx, dy = MOVES[a]
            assert abs(nx - x - dx) <= 0.2 + 1e-12 and abs(ny - y - dy) <= 0.2 + 1e-12
        x, y = nx, ny



@SETTINGS
@given(text=maps(), seed=seeds, pick=st.integers(0, 10**6),
       actions=st.lists(st.integers(0, 3), min_size=1, max_size=60),
       wall=st.sampled_from([kernels.PATH, kernels.ENDPOINT]),
       noise=st.sampled_from([kernels.XY, kernels.ALONG, kernels.AFTER]))
def test_every_noise_reading_keeps_the_robot_in_free_cells(text, seed, pick, actions, wall, noise):
    """Under every wall and noise reading a move ends in a free cell of the map, displaced
    by k times the unit move (k = 1, or 0 when blocked; under ``after`` the unit move and
    the noise are blocked apart) plus at most 0.2 per coordinate; ``along`` adds no noise
    across the move's direction."""
    d = Domain.from_text(text)
    x, y = _start(d, pick, 0.5, 0.5)
    rng = _rng(seed)
    for a in actions:
        nx, ny = kernels.move(d.wall, x, y, a, wall + noise, rng)
        _assert_inside_free_cell(d, nx, ny)
        dx, dy = MOVES[a]
        assert any(abs(nx - x - k * dx) <= 0.2 + 1e-12 and abs(ny - y - k * dy) <= 0.2 + 1e-12
                   for k in (0, 1))
        if noise == kernels.ALONG:
            assert (nx == x) if dx == 0 else (ny == y)
        x, y = nx, ny


@SETTINGS
@given(text=maps(), seed=seeds, pick=st.integers(0, 10**6), a=st.integers(0, 3),
       wall_rule=st.sampled_from([kernels.PATH, kernels.ENDPOINT]))
def test_a_move_into_a_wall_or_off_the_map_keeps_the_position(text, seed, pick, a, wall_rule):
    d = Domain.from_text(text)
    x, y = _start(d, pick, 0.5, 0.5)  # the cell's centre: noise cannot leave the target cell
    tx, ty = int(x) + MOVES[a][0], int(y) + MOVES[a][1]
    nx, ny = kernels.move(d.wall, x, y, a, wall_rule, _rng(seed))
    if d.is_free((tx, ty)):
        assert (int(nx), int(ny)) == (tx, ty)
    else:
        assert (nx, ny) == (x, y)


@SETTINGS
@given(text=maps(), seed=seeds, goal_pick=st.integers(0, 10**6),
       policy_seed=st.integers(0, 2**32 - 1), H=st.integers(1, 100),
       rule=st.integers(0, 3), eps=st.floats(0.0, 1.0), tau=st.floats(0.0, 20.0),
       psi=st.floats(0.0, 1.0), nu=st.floats(0.0, 1.0), eps_from_psi=st.booleans(),
       alpha=st.floats(0.0, 1.0), gamma=st.floats(0.5, 1.0), n_episodes=st.integers(1, 4))
def test_episodes_end_by_H_and_only_touch_free_states(text, seed, goal_pick, policy_seed, H,
                                                      rule, eps, tau, psi, nu, eps_from_psi,
                                                      alpha, gamma, n_episodes):
    d = Domain.from_text(text)
    free = d.free_states
    assume(len(free) >= 2)  # an episode starts on a free cell other than the goal
    goal = int(free[goal_pick % len(free)])
    S, A = d.n_states, d.n_actions
    # a random past policy: the actions psi_h hands to the robot
    past = np.random.default_rng(policy_seed).integers(0, A, size=S).astype(np.int8)
    Q = np.zeros((S, A))
    rng = _rng(seed)
    for _ in range(n_episodes):
        g, n = kernels.episode(kernels.World(d.wall, free, kernels.PATH),
                               kernels.Learning(int(H), float(alpha), float(gamma), 0),
                               acting(rule, eps, tau, psi, nu, eps_from_psi), Q, goal, past, rng)
        assert 1 <= n <= H
        # the gain is gamma**(n-1) if the n-th action reached the goal, else 0;
        # only reaching the goal ends an episode before H  (1-ulp slack: numba's pow)
        # (gamma >= 0.5 keeps gamma**99 far from underflow, so a reached goal has g > 0)
        reached = g > 0.0
        assert reached or n == H
        if reached:
            assert np.isclose(g, gamma ** (n - 1), rtol=1e-12, atol=0.0)
        assert 0.0 <= g <= 1.0
    # Q is a convex mix of rewards in [0, 1] and discounted Q values: it stays in [0, 1]
    assert np.all((Q >= 0.0) & (Q <= 1.0))
    # only states of free cells are ever updated (the robot is never in a wall)
    wall_states = np.flatnonzero(d.wall.ravel())
    assert not Q[wall_states].any()
    # the goal is terminal: the robot never acts from it
    assert not Q[goal].any()


@SETTINGS
@given(text=maps(max_side=5), seed=seeds)
def test_start_states_are_free_and_never_the_goal(text, seed):
    d = Domain.from_text(text)
    free = d.free_states
    assume(len(free) >= 2)
    goal = int(free[0])
    rng = _rng(seed)
    for _ in range(20):
        s = kernels.start_state(free, goal, rng)
        assert 0 <= s < d.n_states and s != goal
        assert d.wall.ravel()[s] == 0
