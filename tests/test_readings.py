"""Each reading of an open choice (prlib.paper.config.Readings), in isolation, against
values derived by hand from its definition, not from the kernels' arithmetic.

The random draws are reproduced with an independent Python SplitMix64 (the
generator of prlib.kernels, from its published definition), so a test can pick
a state whose next draws give the noise it needs.
"""
import numpy as np
import pytest

from prlib import kernels
from prlib.paper.config import QParams, Readings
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


# ------------------------------------------------------------------ noise
N_, S_, W_ = 0, 2, 3


def state_with_noises(tx: float, ty: float, tol: float = 0.01) -> tuple[int, float, float]:
    """A generator state whose next two draws give noises within ``tol`` of (tx, ty)."""
    for seed in range(1, 2_000_000):
        st, u = splitmix(seed)
        _, v = splitmix(st)
        nx, ny = (2 * u - 1) * 0.2, (2 * v - 1) * 0.2
        if abs(nx - tx) < tol and abs(ny - ty) < tol:
            return seed, nx, ny
    raise AssertionError("no such state found")


def _move(d, x, y, a, wall, noise, seed):
    rule = {"path": kernels.PATH, "endpoint": kernels.ENDPOINT}[wall] + {
        "xy": kernels.XY, "along": kernels.ALONG, "after": kernels.AFTER}[noise]
    return kernels.move(d.wall, x, y, a, rule, np.array([seed], np.uint64))


def test_noise_codes_are_the_readings():
    assert dynamics(Readings(noise="along")) == (0, kernels.PATH + kernels.ALONG)
    assert dynamics(Readings(wall="endpoint", noise="after")) == (0, kernels.ENDPOINT + kernels.AFTER)
    assert dynamics(Readings(noise="xy")) == (0, kernels.PATH)  # the paper's reading: no noise bit


@pytest.mark.parametrize("wall", ["path", "endpoint"])
def test_along_noise_only_along_the_move(wall):
    """In open space, East moves x by 1 + noise_x and leaves y exactly; North moves y by
    -1 + noise_y and leaves x exactly (the same two draws as ``xy``)."""
    d = Domain.from_text("rrrr\nrrrr\nrrrr")
    seed, nx, ny = state_with_noises(0.1, -0.12)
    assert _move(d, 1.5, 1.5, E, wall, "along", seed) == (1.5 + 1.0 + nx, 1.5)
    assert _move(d, 1.5, 1.5, N_, wall, "along", seed) == (1.5, 1.5 - 1.0 + ny)
    assert _move(d, 1.5, 1.5, E, wall, "xy", seed) == (1.5 + 1.0 + nx, 1.5 + 0.0 + ny)


@pytest.mark.parametrize("wall,jumps", [("endpoint", True), ("path", False)])
def test_along_noise_can_still_carry_a_move_past_a_one_cell_wall(wall, jumps):
    """From x = 1.95 East with noise +0.15 the move ends at 3.1, beyond the wall at
    column 2: as under ``xy``, only ``endpoint`` lets it through."""
    d = Domain.from_text("rr-rr")
    seed, nx, _ = state_with_noise(0.15)
    x1, y1 = _move(d, 1.95, 0.5, E, wall, "along", seed)
    assert y1 == 0.5
    assert (x1, int(x1)) == ((1.95 + 1.0 + nx, 3) if jumps else (1.95, 1))


@pytest.mark.parametrize("wall", ["path", "endpoint"])
def test_after_a_blocked_unit_move_still_gets_its_noise(wall):
    """Two stages: East from (1.5, 0.5) ends at 2.5, in the wall, so the unit move is
    blocked; the noise is then added from (1.5, 0.5), a free cell.  Under ``xy`` the
    whole move (one step) is blocked and the robot stays exactly where it was."""
    d = Domain.from_text("rr-rr")
    seed, nx, ny = state_with_noises(0.1, 0.05)
    assert _move(d, 1.5, 0.5, E, wall, "after", seed) == (1.5 + nx, 0.5 + ny)
    assert _move(d, 1.5, 0.5, E, wall, "xy", seed) == (1.5, 0.5)


@pytest.mark.parametrize("wall", ["path", "endpoint"])
def test_after_never_jumps_a_one_cell_wall(wall):
    """From x = 1.95 East with noise +0.15: ``xy`` + ``endpoint`` lands at 3.1 beyond the
    wall; ``after`` blocks the unit move (2.95 is in the wall), then rejects the noise
    (1.95 + 0.15 = 2.1, in the wall too): the robot stays at (1.95, 0.5)."""
    d = Domain.from_text("rr-rr")
    seed, nx, ny = state_with_noises(0.15, 0.0)
    assert _move(d, 1.95, 0.5, E, wall, "after", seed) == (1.95, 0.5)
    assert int(_move(d, 1.95, 0.5, E, "endpoint", "xy", seed)[0]) == 3


@pytest.mark.parametrize("wall", ["path", "endpoint"])
def test_after_rejects_the_noise_alone(wall):
    """From x = 1.9 East: the unit move ends at 2.9 (free); the noise +0.15 would take it
    to 3.05, in the wall, so it is rejected alone: (2.9, 0.5).  Under ``xy`` the whole
    move ends in the wall and the robot stays at (1.9, 0.5)."""
    d = Domain.from_text("rrr-")
    seed, nx, ny = state_with_noises(0.15, 0.03)
    assert _move(d, 1.9, 0.5, E, wall, "after", seed) == (1.9 + 1.0, 0.5)
    assert _move(d, 1.9, 0.5, E, wall, "xy", seed) == (1.9, 0.5)


@pytest.mark.parametrize("wall,cuts", [("endpoint", True), ("path", False)])
def test_after_the_noise_step_can_cut_a_corner(wall, cuts):
    """North from (0.95, 1.9): the unit move ends at (0.95, 0.9), free.  The noise
    (+0.15, +0.15) ends at (1.1, 1.05), a free cell, but its straight path crosses
    x = 1 at y = 0.95, inside the wall cell (1, 0): ``endpoint`` allows the corner cut,
    ``path`` rejects the noise and keeps the unit move.  (``xy`` checks the whole move
    from (0.95, 1.9), whose path crosses x = 1 at y ~ 1.62, in the free cell (1, 1).)"""
    d = Domain.from_text("r-\nrr\nrr")
    seed, nx, ny = state_with_noises(0.15, 0.15)
    x1, y1 = 0.95, 1.9 - 1.0
    after = _move(d, 0.95, 1.9, N_, wall, "after", seed)
    assert after == ((x1 + nx, y1 + ny) if cuts else (x1, y1))
    assert _move(d, 0.95, 1.9, N_, wall, "xy", seed) == (0.95 + 0.0 + nx, 1.9 - 1.0 + ny)


# ------------------------------------------------------------------ policy_ties, curve
def test_policy_ties_first_and_random():
    """Row 0 ties E and W (values 1), row 1 is all zeros (an unvisited state), row 2 has
    one best action (S).  ``first`` takes E, N, S; ``random`` keeps S, draws only among
    the tied actions, and over many seeds draws each of them about equally often."""
    from prlib.results import greedy_policy

    Q = np.array([[0.0, 1.0, 0.5, 1.0], [0.0, 0.0, 0.0, 0.0], [0.1, 0.2, 0.9, 0.3]])
    assert greedy_policy(Q).tolist() == [1, 0, 2]
    draws = np.array([greedy_policy(Q, "random", [s]) for s in range(4000)])
    assert set(draws[:, 0]) == {1, 3} and set(draws[:, 2]) == {2}
    assert abs((draws[:, 0] == 1).mean() - 0.5) < 0.03
    assert np.allclose(np.bincount(draws[:, 1], minlength=4) / 4000, 0.25, atol=0.03)
    # the draw depends on the run's seed only, not on the other runs of the call
    two = greedy_policy(np.stack([Q, Q]), "random", [7, 8])
    assert (two[0] == greedy_policy(Q, "random", [7])).all()
    assert (two[1] == greedy_policy(Q, "random", [8])).all()
    with pytest.raises(ValueError, match="seeds: random ties need one seed per run"):
        greedy_policy(Q, "random")


def test_curve_window_and_running():
    """Gains 0, 1, 2, ..., 9: the window 4..7 (episodes 5-8) averages 5.5; the running
    average at episode 8 is Eq. 1 over episodes 1-8, (0 + ... + 7) / 8 = 3.5."""
    from prlib.results import curve_value, running_average

    g = np.arange(10.0)[None].repeat(2, axis=0)
    assert curve_value(g, 4, 8, "window").tolist() == [5.5, 5.5]
    assert curve_value(g, 4, 8, "running").tolist() == [3.5, 3.5]
    assert running_average(g)[0].tolist() == [k / 2 for k in range(10)]
    with pytest.raises(ValueError, match="curve: must be one of window, running"):
        curve_value(g, 0, 5, "mean")


def test_curve_and_scratch_schedule_repeat_no_run_they_cannot_change():
    """``curve`` is measurement only: it enters no experiment's cache key.
    ``scratch_schedule`` enters only Fig. 9(b)'s from-scratch runs."""
    from prlib.paper.config import PAPER
    from test_experiments import all_experiments

    for e in all_experiments():
        assert e.digest(PAPER) == e.digest(PAPER.with_readings(curve="running")), e.name
        changed = e.digest(PAPER) != e.digest(PAPER.with_readings(scratch_schedule="continued"))
        assert changed == (e.name == "sec63/scratch"), e.name


def test_continued_schedule_leaves_random_and_greedy_alone(tmp_path, monkeypatch):
    """Fig. 9(b) under ``scratch_schedule``: on a tiny sequence, random and 1-greedy
    (which read neither epsilon nor tau) give bit-identical gains under both readings;
    epsilon-greedy does not (its later tasks start with epsilon > 0)."""
    from prlib.paper import config
    from prlib.paper.experiments import sec63_plpr

    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    cfg = config.from_flat({"runs": 2, "episodes": 40, "n_tasks": 3, "eps_step": 0.01})
    per, cont = (sec63_plpr.scratch(cfg.with_readings(scratch_schedule=s)) for s in ("per-task", "continued"))
    for s in ("random", "1-greedy"):
        assert np.array_equal(per.of(s), cont.of(s)), s
    assert np.array_equal(per.of("egreedy")[:, 0], cont.of("egreedy")[:, 0])  # task 1: same schedule
    assert not np.array_equal(per.of("egreedy"), cont.of("egreedy"))


def test_room_starts_never_start_in_a_corridor():
    """A 1 x 5 map, room 'rr' then corridor 'ccc', goal at the far corridor end (4, 0),
    H = 1 action.  A move is at most 1.2 long, so only a start in cell 3 (East, then
    x + 1 + noise in [4, 5): probability 0.9) or cell 2 (0.05) reaches the goal.  Greedy
    on Q = 0 (alpha = 0) acts at random: East with probability 1/4.  Under ``free``
    starts (4 cells) that is 1/4 * 1/4 * (0.9 + 0.05) = 0.059; under ``room`` 0."""
    d = Domain.from_text("rrccc")
    q = QParams(episodes=5000, horizon=1, alpha=0.0)
    free = q_learning(Task((4, 0), domain=d), "1-greedy", runs=2, seed=1, q=q, readings=Readings())
    room = q_learning(Task((4, 0), domain=d), "1-greedy", runs=2, seed=1, q=q,
                      readings=Readings(starts="room"))
    assert room.gains.max() == 0.0
    assert abs((free.gains > 0).mean() - 0.059375) < 0.01


def test_room_starts_need_a_room_cell_other_than_the_goal():
    d = Domain.from_text("rcc")
    with pytest.raises(ValueError, match="goals: the domain has no room cell .starts reading. other than the goal"):
        q_learning(Task((0, 0), domain=d), "1-greedy", runs=2, q=QParams(episodes=1),
                   readings=Readings(starts="room"))
