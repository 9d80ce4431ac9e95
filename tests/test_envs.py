"""prlib.envs: the Gymnasium environment ``prlib/Office-v0``.

Expected values come from the Gymnasium API, from hand-computed move
probabilities and from an independent numpy simulation of a corridor; the
comparisons with the engine check that the environment runs the engine's
dynamics and random stream, not a copy of them.
"""
import re
import subprocess
import sys
import warnings
from collections import deque
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import check_env

import prlib.envs as envs
from prlib import kernels, reuse
from prlib.paper.config import QParams, Readings
from prlib.domain import OFFICE, Domain, task

N, E, S, W = range(4)
GAMMA = 0.95
TWO_CELLS = Domain.from_text("----\n-rr-\n----")  # start cell (1, 1), goal (2, 1)
ROOT = Path(__file__).resolve().parents[1]


def make(**kw):
    return gym.make(envs.ENV_ID, **kw)


def within_binomial(k, n, p, z=4.0):
    return abs(k - n * p) <= z * np.sqrt(n * p * (1 - p)) + 1e-9


def run_episode(env, policy, seed=None, options=None):
    """Follow ``policy`` (one action per cell) for one episode: (return discounted
    by GAMMA, actions taken, positions visited, last reward, terminated)."""
    obs, info = env.reset(seed=seed, options=options)
    positions = [info["position"]]
    G, t = 0.0, 0
    while True:
        obs, r, terminated, truncated, _ = env.step(int(policy[obs]))
        positions.append(env.unwrapped.position)
        G += GAMMA ** t * r
        t += 1
        if terminated or truncated:
            return G, t, positions, r, terminated


def bfs_policy(domain, goal):
    """A shortest-path policy over the 4-neighbour graph of free cells (independent of
    the engine): in every free cell the first action, in N, E, S, W order, toward a
    neighbour one step closer to ``goal``."""
    dist = np.full(domain.shape, -1)
    gx, gy = goal
    dist[gy, gx] = 0
    todo = deque([goal])
    moves = ((0, -1), (1, 0), (0, 1), (-1, 0))
    while todo:
        x, y = todo.popleft()
        for dx, dy in moves:
            nx, ny = x + dx, y + dy
            if domain.is_free((nx, ny)) and dist[ny, nx] < 0:
                dist[ny, nx] = dist[y, x] + 1
                todo.append((nx, ny))
    policy = np.zeros(domain.n_states, np.int8)
    for s in domain.free_states:
        x, y = domain.cell(s)
        for a, (dx, dy) in enumerate(moves):
            if domain.is_free((x + dx, y + dy)) and dist[y + dy, x + dx] == dist[y, x] - 1:
                policy[s] = a
                break
    return policy


# ------------------------------------------------------------------ registration, API
def test_make_registers_the_id_and_the_spaces():
    env = make(goal=(20, 2))
    assert env.spec.id == "prlib/Office-v0"
    u = env.unwrapped
    assert isinstance(u, envs.OfficeEnv)
    assert u.task.goal == (20, 2)
    assert env.action_space == gym.spaces.Discrete(4)
    assert env.observation_space == gym.spaces.Discrete(24 * 21)
    box = make(obs="position").observation_space
    assert isinstance(box, gym.spaces.Box) and box.shape == (2,) and box.dtype == np.float64
    assert np.all(box.low == 0) and tuple(box.high) == (24.0, 21.0)
    assert make().unwrapped.task.goal == (18, 1)  # default: Omega of Sec. 6
    assert make(goal="omega5").unwrapped.task.goal == (20, 2)
    assert make(goal=task("omega3")).unwrapped.task.goal == (3, 18)


def _checker_warnings(env):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    return [str(w.message) for w in caught]


@pytest.mark.parametrize("kw", [dict(goal=(20, 2)),
                                dict(goal="omega", obs="position", render_mode="rgb_array"),
                                dict(goal=(2, 1), domain=TWO_CELLS, horizon=5,
                                     readings=Readings(wall="endpoint"), render_mode="ansi")])
def test_check_env_passes_without_warnings(kw):
    """Gymnasium's checker (every render mode of the metadata included) raises nothing
    and warns nothing on the environment; through gym.make's wrappers it warns only
    that it was handed a wrapped environment."""
    env = make(**kw)
    assert _checker_warnings(env.unwrapped) == []
    other = [w for w in _checker_warnings(env) if "unwrapped version" not in w]
    assert other == []


def test_import_registers_once():
    import importlib

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.reload(envs)
    assert gym.spec(envs.ENV_ID).entry_point == "prlib.envs:OfficeEnv"


def test_gymnasium_is_imported_only_by_prlib_envs():
    imports = re.compile(r"^\s*(import|from)\s+gymnasium\b", re.M)
    users = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "prlib").rglob("*.py")
                   if imports.search(p.read_text()))
    assert users == ["prlib/envs.py"]
    code = ("import sys, prlib, prlib.kernels, prlib.domain, prlib.exploration, prlib.reuse, "
            "prlib.paper.config; assert 'gymnasium' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


# ------------------------------------------------------------------ rewards and episode ends
def test_goal_gives_reward_1_and_terminates():
    env = make(goal=(2, 1), domain=TWO_CELLS).unwrapped
    east = np.full(TWO_CELLS.n_states, E, np.int8)
    for seed in range(20):
        G, t, pos, r, terminated = run_episode(env, east, seed=seed)
        if terminated:
            assert r == 1.0 and G == pytest.approx(GAMMA ** (t - 1))
            x, y = pos[-1]
            assert (int(x), int(y)) == (2, 1)
        else:
            assert t == 100 and G == 0.0
    with pytest.raises(ResetNeeded):
        env.step(E)


def test_truncated_after_horizon_actions_with_reward_0():
    env = make(goal=(2, 1), domain=TWO_CELLS, horizon=7).unwrapped
    env.reset(seed=3)
    for h in range(1, 8):
        _, r, terminated, truncated, info = env.step(W)  # West of (1, 1) is a wall
        assert (r, terminated, truncated, info) == (0.0, False, h == 7, {})
        assert env.steps == h
    with pytest.raises(ResetNeeded):
        env.step(W)


def test_step_before_reset_is_refused():
    with pytest.raises(ResetNeeded):
        envs.OfficeEnv().step(0)


def test_observations_are_the_cell_index_or_the_position():
    cell, pos = make(obs="cell").unwrapped, make(obs="position").unwrapped
    o1, i1 = cell.reset(seed=5)
    o2, i2 = pos.reset(seed=5)
    x, y = i1["position"]
    assert i2["position"] == (x, y)
    assert isinstance(o1, int) and o1 == int(y) * 24 + int(x)
    assert o2.dtype == np.float64 and tuple(o2) == (x, y)
    for a in (E, E, S, N, W):
        o1, *_ = cell.step(a)
        o2, *_ = pos.step(a)
        assert tuple(o2) == cell.position and o1 == int(o2[1]) * 24 + int(o2[0])


# ------------------------------------------------------------------ one implementation of the dynamics
def test_same_seed_and_actions_give_the_engines_positions():
    """reset(seed=s) starts the engine's SplitMix64 stream at SeedSequence(s)'s first
    64-bit word: kernels.start_position and kernels.move on that state, with the same
    actions, visit exactly the environment's positions, across several episodes."""
    goal = task("omega")
    env = make(goal="omega").unwrapped
    actions = np.random.default_rng(1).integers(0, 4, 1000)
    rng = np.array([np.random.SeedSequence(42).generate_state(1, np.uint64)[0]], np.uint64)
    assert rng[0] == envs.engine_seed(42)
    _, info = env.reset(seed=42)
    k = 0
    for episode in range(5):
        if episode:
            _, info = env.reset()
        x, y = kernels.start_position(OFFICE.free_states, goal.state, OFFICE.width, rng)
        assert info["position"] == (x, y)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(int(actions[k % 1000]))
            x, y = kernels.move(OFFICE.wall, x, y, int(actions[k % 1000]), kernels.PATH, rng)
            assert env.position == (x, y)
            k += 1
            done = terminated or truncated
    assert k > 100


@pytest.mark.parametrize("readings", [Readings(), Readings(wall="endpoint", gain="h"),
                                      Readings(noise="along", wall="endpoint"),
                                      Readings(noise="after", starts="room")])
def test_episodes_equal_the_engines_evaluation_with_the_same_stream(readings):
    """The engine's greedy evaluation (reuse.evaluate) of a Q without ties draws no
    random number for its actions, so seeded with engine_seed(s) it runs the very
    episodes the environment runs after reset(seed=s): the same gains, episode by
    episode, once the return is mapped to the gain of the reading."""
    goal = task("omega")
    policy = bfs_policy(OFFICE, goal.goal)
    Q = np.zeros((1, OFFICE.n_states, 4))
    Q[0, np.arange(OFFICE.n_states), policy] = 1.0
    episodes = 200
    gains = reuse.evaluate(Q, goal.state, [envs.engine_seed(11)], episodes,
                           QParams(gamma=GAMMA), readings)[0]
    env = make(goal="omega", readings=readings).unwrapped
    ours = [env.to_gain(run_episode(env, policy, seed=11 if k == 0 else None)[0], GAMMA)
            for k in range(episodes)]
    np.testing.assert_allclose(ours, gains, rtol=1e-12, atol=0)
    assert 0 < np.mean(gains) < 1


def test_fixed_policy_return_matches_the_engines_evaluation_within_noise():
    """A shortest-path policy on Omega: the mean return over environment episodes and
    the engine's evaluation of the same int8 policy on independent seeds agree
    within 4 standard errors of their difference."""
    goal = task("omega")
    policy = bfs_policy(OFFICE, goal.goal)
    n = 1500
    engine = reuse.evaluate(policy[None, :], goal.state, [envs.engine_seed(1)], n,
                            QParams(gamma=GAMMA))[0]
    env = make(goal="omega").unwrapped
    ours = np.array([run_episode(env, policy, seed=2 if k == 0 else None)[0] for k in range(n)])
    se = np.sqrt(engine.var(ddof=1) / n + ours.var(ddof=1) / n)
    assert abs(ours.mean() - engine.mean()) < 4 * se
    assert ours.mean() > 0.3  # the policy does reach the goal


# ------------------------------------------------------------------ independent checks
def test_one_step_to_the_goal_has_probability_0_9_squared():
    """Two cells, the goal one step East, H = 1: the start is uniform in (1, 1); the
    move lands in the goal iff x + 1 + noise stays in [2, 3) and y + noise in [1, 2);
    each fails with probability 2 * 0.05 (noise U(-0.2, 0.2)), so P = 0.9**2."""
    env = make(goal=(2, 1), domain=TWO_CELLS, horizon=1).unwrapped
    env.reset(seed=9)
    n, hits = 4000, 0
    for _ in range(n):
        env.reset()
        _, r, terminated, truncated, _ = env.step(E)
        assert terminated != truncated and r == float(terminated)
        hits += terminated
    assert within_binomial(hits, n, 0.81)


@pytest.mark.parametrize("start, p", [((1.5, 1.5), 1.0), ((1.1, 1.1), 0.75 ** 2)])
def test_given_start_and_one_step_east(start, p):
    """From (1.5, 1.5) East always lands in (2, 1); from (1.1, 1.1) x + 1 + noise < 2
    and y + noise < 1 (a wall: blocked) each have probability 0.1 / 0.4."""
    env = make(goal=(2, 1), domain=TWO_CELLS, horizon=1).unwrapped
    env.reset(seed=4)
    n, hits = 2000, 0
    for _ in range(n):
        _, info = env.reset(options={"start": start})
        assert info["position"] == start and env.position == start
        hits += env.step(E)[2]
    assert hits == n if p == 1.0 else within_binomial(hits, n, p)


@pytest.mark.parametrize("wall, p", [("path", 0.0), ("endpoint", 0.15 / 0.4)])
def test_the_wall_reading_decides_whether_a_move_jumps_a_wall(wall, p):
    """Map 'r-r', start (0.95, 0.5), East: the move ends at x = 1.95 + U(-0.2, 0.2),
    beyond the wall cell (x >= 2) with probability 0.15 / 0.4.  The path reading
    blocks every such move, the endpoint reading lets it land in the goal (2, 0)."""
    d = Domain.from_text("r-r")
    env = make(goal=(2, 0), domain=d, horizon=1, readings=Readings(wall=wall)).unwrapped
    env.reset(seed=8)
    n = 2000
    hits = sum(env.reset(options={"start": (0.95, 0.5)}) and env.step(E)[2] for _ in range(n))
    assert hits == 0 if p == 0.0 else within_binomial(hits, n, p)


def simulate_corridor(n, horizon, rng):
    """Always East along a one-row corridor of free cells x = 1..6 (walls around),
    goal (6, 1), in plain numpy: the return gamma**(h-1) of each of n episodes.  In
    one row no path can cross a wall cell that its end point misses, so a move is
    blocked iff it ends outside the row or in the wall at x = 7."""
    x = rng.integers(1, 6, n) + rng.random(n)  # a uniform start cell 1..5, uniform in it
    y = 1.0 + rng.random(n)
    G = np.zeros(n)
    alive = np.ones(n, bool)
    for h in range(horizon):
        nx = x + 1.0 + rng.uniform(-0.2, 0.2, n)
        ny = y + rng.uniform(-0.2, 0.2, n)
        ok = alive & (ny >= 1.0) & (ny < 2.0) & (nx < 7.0)
        x = np.where(ok, nx, x)
        y = np.where(ok, ny, y)
        reached = alive & (np.floor(x) == 6)
        G[reached] = GAMMA ** h
        alive &= ~reached
    return G


def test_corridor_return_matches_an_independent_simulation():
    d = Domain.from_text("-" * 8 + "\n-" + "r" * 6 + "-\n" + "-" * 8)
    env = make(goal=(6, 1), domain=d, horizon=6).unwrapped
    east = np.full(d.n_states, E, np.int8)
    n = 3000
    ours = np.array([run_episode(env, east, seed=21 if k == 0 else None)[0] for k in range(n)])
    ref = simulate_corridor(40000, 6, np.random.default_rng(22))
    se = np.sqrt(ours.var(ddof=1) / n + ref.var(ddof=1) / len(ref))
    assert abs(ours.mean() - ref.mean()) < 4 * se
    assert 0.0 < (ours == 0).mean() < 0.5  # some episodes truncate: the check has teeth


def test_to_gain_follows_the_gain_reading():
    """Reached on the 3rd action: return gamma**2; gain gamma**2 (h-1) or gamma**3 (h)."""
    G = GAMMA ** 2
    assert make().unwrapped.to_gain(G, GAMMA) == pytest.approx(GAMMA ** 2)
    assert make(readings={"gain": "h"}).unwrapped.to_gain(G, GAMMA) == pytest.approx(GAMMA ** 3)
    assert make(readings={"gain": "h"}).unwrapped.to_gain(0.0, GAMMA) == 0.0


def test_tabular_q_learning_over_the_environment_learns_the_corridor():
    """docs/using.md's loop on a six-cell corridor: after 300 episodes the greedy policy
    goes East in every cell, and the last 100 episodes return more than 0.8 on
    average (from 1 to 5 steps away, a return of gamma**4 = 0.81 or more is an
    episode without detours)."""
    d = Domain.from_text("-" * 8 + "\n-" + "r" * 6 + "-\n" + "-" * 8)
    env = make(goal=(6, 1), domain=d, horizon=20)
    Q = np.zeros((env.observation_space.n, env.action_space.n))
    rng, alpha, gamma, explore = np.random.default_rng(0), 0.5, GAMMA, 0.1
    returns = []
    for episode in range(300):
        s, _ = env.reset(seed=0 if episode == 0 else None)
        done, G, t = False, 0.0, 0
        while not done:
            greedy = np.flatnonzero(Q[s] == Q[s].max())
            a = int(rng.integers(4)) if rng.random() < explore else int(rng.choice(greedy))
            s2, r, terminated, truncated, _ = env.step(a)
            Q[s, a] += alpha * (r + gamma * (not terminated) * Q[s2].max() - Q[s, a])
            s, done, G, t = s2, terminated or truncated, G + gamma ** t * r, t + 1
        returns.append(G)
    assert all(Q[d.state((x, 1))].argmax() == E for x in range(1, 6))
    assert np.mean(returns[-100:]) > 0.8


# ------------------------------------------------------------------ seeding
def test_seeded_resets_are_reproducible_and_continue_one_stream():
    a, b = make().unwrapped, make().unwrapped
    runs = []
    for env in (a, b):
        env.reset(seed=7)
        starts, ends = [env.position], []
        for _ in range(3):
            for action in (E, S, W, N, E):
                env.step(action)
            ends.append(env.position)
            env.reset()
            starts.append(env.position)
        runs.append((starts, ends))
    assert runs[0] == runs[1]
    starts = runs[0][0]
    assert len(set(starts)) == len(starts)  # the stream moves on between episodes
    a.reset(seed=8)
    assert a.position != starts[0]
    c = make().unwrapped  # never seeded: works, from fresh entropy
    c.reset()
    c.step(N)


def test_a_given_start_draws_no_random_number():
    env = make().unwrapped
    env.reset(seed=3)
    state = env._rng[0]
    env.reset(options={"start": (1.5, 1.5)})
    assert env._rng[0] == state


# ------------------------------------------------------------------ rendering
def test_ansi_shows_the_map_goal_and_robot():
    env = make(goal=(2, 1), domain=TWO_CELLS, render_mode="ansi")
    env.reset(seed=0, options={"start": (1.25, 1.5)})
    text = env.render()
    assert text.splitlines()[:3] == ["----", "-RG-", "----"]
    assert "1.25" in text.splitlines()[3]


def test_rgb_array_draws_goal_and_robot():
    k = 10
    env = make(goal=(2, 1), domain=TWO_CELLS, render_mode="rgb_array", cell_pixels=k)
    env.reset(seed=0, options={"start": (1.5, 1.5)})
    img = env.render()
    assert img.shape == (3 * k, 4 * k, 3) and img.dtype == np.uint8
    robot, goal, wall = img[15, 15], img[15, 25], img[5, 5]
    assert len({tuple(robot), tuple(goal), tuple(wall)}) == 3
    assert tuple(goal) == tuple(img[12, 28])  # the whole goal cell
    env.step(E)
    moved = env.render()
    assert tuple(moved[15, 15]) != tuple(robot)  # the robot left (1, 1)


def test_render_without_a_mode_warns_and_returns_none():
    env = envs.OfficeEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kw, match", [
    (dict(goal=(0, 0)), "goal: cell \\(0, 0\\) is a wall"),
    (dict(goal=(24, 1)), "goal: cell \\(24, 1\\) is off the map"),
    (dict(goal="omega9"), "goal: unknown task name"),
    (dict(goal=1.5), "goal: expected a Task"),
    (dict(goal=(1.5, 1)), "goal: expected a cell"),
    (dict(goal=task("omega"), domain=TWO_CELLS), "goal: the Task omega is on another map"),
    (dict(goal=(0, 0), domain=Domain.from_text("r")), "goal: .*no free cell other than the goal"),
    (dict(horizon=0), "horizon: must be an integer >= 1"),
    (dict(obs="pixels"), "obs: must be one of 'cell', 'position'"),
    (dict(readings={"walls": "path"}), "readings.*'walls' .did you mean 'wall'"),
    (dict(readings={"wall": "through"}), "wall: must be one of 'path', 'endpoint'"),
    (dict(readings="path"), "readings: expected a prlib.settings.Readings"),
    (dict(domain=OFFICE.grid), "domain: expected a prlib.domain.Domain"),
    (dict(render_mode="svg"), "render_mode: must be one of 'ansi', 'rgb_array'"),
    (dict(cell_pixels=0), "cell_pixels: must be an integer >= 1"),
])
def test_bad_parameters_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        envs.OfficeEnv(**kw)


def test_bad_parameters_are_refused_through_make():
    with pytest.raises(ValueError, match="goal: cell \\(0, 0\\) is a wall"):
        make(goal=(0, 0))


@pytest.mark.parametrize("options, match", [
    ({"start": (0.5, 0.5)}, "start: position \\(0.5, 0.5\\) is in the wall cell \\(0, 0\\)"),
    ({"start": (18.2, 1.7)}, "start: .* is in the goal cell \\(18, 1\\)"),
    ({"start": (-0.1, 1.5)}, "start: .* is off the map"),
    ({"start": (1.5, 21.0)}, "start: .* is off the map"),
    ({"start": (1.5,)}, "start: expected a position"),
    ({"start": "11"}, "start: expected a position"),
    ({"start": (float("nan"), 1.5)}, "start: expected a position"),
    ({"begin": (1.5, 1.5)}, "options: unknown option 'begin'"),
    ([("start", (1.5, 1.5))], "options: expected a dict"),
])
def test_bad_options_are_refused(options, match):
    env = make()
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize("action", [4, -1, 1.0, "1", None])
def test_bad_actions_are_refused(action):
    env = make().unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: must be an integer in \\[0, 3\\]"):
        env.step(action)
    env.step(np.int64(1))  # numpy integers are fine


def test_bad_seeds_are_refused():
    with pytest.raises(ValueError, match="seed: must be an integer >= 0"):
        make().reset(seed=-1)
    with pytest.raises(ValueError, match="seed: expected an integer"):
        envs.engine_seed("1")


@pytest.mark.parametrize("noise", ["along", "after"])
def test_the_environment_moves_under_the_noise_reading(noise):
    """Each step is kernels.move under the noise reading's code (and not always ``xy``'s)."""
    env = make(goal="omega", readings={"noise": noise}).unwrapped
    rng = np.array([envs.engine_seed(7)], np.uint64)
    env.reset(seed=7)
    x, y = kernels.start_position(OFFICE.free_states, task("omega").state, OFFICE.width, rng)
    code = kernels.PATH + {"along": kernels.ALONG, "after": kernels.AFTER}[noise]
    moved_differently = 0
    for k in range(60):
        a = k % 4
        xy_rng = rng.copy()
        xy = kernels.move(OFFICE.wall, x, y, a, kernels.PATH, xy_rng)
        _, _, terminated, truncated, _ = env.step(a)
        x, y = kernels.move(OFFICE.wall, x, y, a, code, rng)
        assert env.position == (x, y)
        moved_differently += xy != (x, y)
        if terminated or truncated:
            break
    assert moved_differently > 0


def test_room_starts_draw_only_room_cells():
    env = make(goal="omega", readings={"starts": "room"}).unwrapped
    cells = {OFFICE.cell(s) for s in OFFICE.room_states}
    starts = set()
    for i in range(300):
        _, info = env.reset(seed=i)
        x, y = info["position"]
        starts.add((int(x), int(y)))
    assert starts <= cells - {task("omega").goal} and len(starts) > 100
    free = make(goal="omega").unwrapped
    assert any(OFFICE.room_of((int(p[0]), int(p[1]))) < 0
               for p in (free.reset(seed=i)[1]["position"] for i in range(100)))
