"""The paper's domain as a Gymnasium environment: ``prlib/Office-v0``.

Importing this module registers the environment (it is the only prlib module
that imports ``gymnasium``)::

    import gymnasium as gym
    import prlib.envs

    env = gym.make("prlib/Office-v0", goal=(20, 2))   # or goal="omega5", a Task ...
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(1)   # East

``gym.make("prlib.envs:prlib/Office-v0", ...)`` imports the module itself.

The environment (Sec. 3, Sec. 6; :class:`OfficeEnv`):

* **Actions** ``Discrete(4)``: N, E, S, W, in the kernels' order
  (:data:`prlib.domain.ACTIONS`).
* **Observation** ``obs="cell"`` (default): the state ``y * width + x`` of the
  robot's cell, ``Discrete(width * height)`` (wall cells included, never
  visited; the index of :class:`prlib.domain.Domain`).  ``obs="position"``:
  the continuous position ``(x, y)``, a float64 ``Box`` over
  ``[0, width] x [0, height]``.
* **Dynamics**: every step is the engine's move, :func:`prlib.kernels.move`
  (unit move plus U(-0.2, 0.2) noise, placed by the ``noise`` reading and blocked
  by walls under the ``wall`` reading of ``readings``); there is no second copy of it.
* **Reward** 1 on the action that reaches the goal cell, and the episode
  *terminates*; otherwise 0, and the episode is *truncated* after ``horizon``
  actions (H of Sec. 6.3).  A goal reached on the H-th action terminates.
* **Start**: without ``options={"start": (x, y)}`` a reset draws the start as
  an engine episode does (:func:`prlib.kernels.start_position`: a uniform cell
  other than the goal, free or room by the ``starts`` reading, a uniform position inside it).
* **Render modes** ``ansi`` (the map's text with ``G`` at the goal and ``R``
  at the robot) and ``rgb_array`` (``cell_pixels`` pixels per cell).

**Seeding.**  The dynamics draw from the engine's generator, a SplitMix64
state held by the environment.  ``reset(seed=s)`` sets it to
``numpy.random.SeedSequence(s).generate_state(1, numpy.uint64)[0]``
(:func:`engine_seed`), and also seeds Gymnasium's ``self.np_random`` as every
environment does; later resets without a seed continue the same stream, so an
environment seeded once and then reset episode after episode consumes its
random numbers exactly as one engine run with that seed: a policy that draws
nothing from the engine's stream (the engine's greedy rule on a Q without
ties, say) gets the engine's episodes, bit for bit.  A first reset without any
seed draws the state from ``self.np_random`` (fresh entropy).  A reset with a
``start`` draws nothing.

**Return and the paper's gain.**  The reward does not depend on the readings.
With discount gamma an agent's discounted return ``G = sum_t gamma**t r_(t+1)``
of an episode that reaches the goal on its h-th action is ``gamma**(h-1)``, and
0 if it does not: that is the paper's gain (Eq. 1) under the default ``gain``
reading ``"h-1"``; under ``"h"`` (Table 1 counting from h = 1) the gain is
``gamma * G``.  :meth:`OfficeEnv.to_gain` applies the reading.  Only ``wall``
and ``gain`` of :class:`prlib.settings.Readings` concern the environment.
"""
from __future__ import annotations

import operator
from collections.abc import Mapping

try:
    import gymnasium as gym
except ModuleNotFoundError as exc:  # the optional extra: say how to get it
    raise ModuleNotFoundError("prlib.envs needs gymnasium, an optional dependency: "
                              "pip install 'prlib[envs]' (or pip install gymnasium)",
                              name=exc.name) from None
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from . import kernels
from .checks import PrlibError, check_choice, check_float, check_int, check_memory
from .settings import QParams, Readings, as_section
from .domain import ACTIONS, CORRIDOR, DOOR, ROOM, WALL, Domain, Task, as_task
from .exploration import check_goals, dynamics, start_states

ENV_ID = "prlib/Office-v0"
OBSERVATIONS = ("cell", "position")
RENDER_MODES = ("ansi", "rgb_array")
OPTIONS = ("start",)

#: rgb_array colours: wall, room, corridor, door; goal; robot.
_COLORS = {WALL: (51, 51, 64), ROOM: (245, 245, 245), CORRIDOR: (222, 222, 222),
           DOOR: (200, 180, 140)}
_GOAL_COLOR = (0, 158, 115)
_ROBOT_COLOR = (213, 94, 0)


def engine_seed(seed: int) -> np.uint64:
    """The SplitMix64 state that ``reset(seed=seed)`` gives the environment: pass
    it as a run's seed to the engine (``prlib.reuse.evaluate(..., seeds=[it])``)
    to run the same random stream there."""
    seed = check_int("seed", seed, 0)
    return np.random.SeedSequence(seed).generate_state(1, np.uint64)[0]


def _action(action) -> int:
    """An action that is not a Python int (a numpy integer, say) as one."""
    try:
        return operator.index(action)
    except TypeError:
        raise PrlibError(f"action: must be an integer in [0, 3] (N, E, S, W), got {action!r}") \
            from None


def _as_readings(readings) -> Readings:
    return Readings() if readings is None else as_section("readings", readings, Readings)


def _as_task(goal, domain: Domain | None) -> Task:
    if isinstance(goal, Task):
        if domain is not None and goal.domain is not domain and (
                goal.domain.shape != domain.shape
                or not np.array_equal(goal.domain.wall, domain.wall)):
            raise PrlibError(f"goal: the Task {goal.name} is on another map than `domain`")
        return goal
    try:
        return as_task(goal, domain)
    except ValueError as e:
        msg = str(e)
        raise PrlibError(msg if msg.startswith("goal:") else "goal: " + msg.removeprefix("task: ")) \
            from None


class OfficeEnv(gym.Env):
    """The office domain (or any :class:`prlib.domain.Domain`) with one goal cell.

    Parameters
    ----------
    goal : a cell ``(x, y)``, a task name (``"omega"``, ``"omega1"`` ... ``"omega5"``)
        or a :class:`prlib.domain.Task`.  Default ``"omega"``, the task of Sec. 6.
    horizon : actions before an episode is truncated (H, Sec. 6.3).
    readings : a :class:`prlib.settings.Readings`, a dict of its fields, or None (the
        default readings).  ``wall`` and ``noise`` set the dynamics, ``starts`` the starts;
        ``gain`` only :meth:`to_gain`.
    obs : ``"cell"`` (``Discrete(width * height)``) or ``"position"`` (``Box``).
    domain : the map (default the office of Fig. 1).
    render_mode : None, ``"ansi"`` or ``"rgb_array"``.
    cell_pixels : pixels per cell side of ``rgb_array`` frames.

    See the module docstring for the dynamics, the seeding and the gain.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

    def __init__(self, goal="omega", horizon: int = QParams().horizon, readings=None,
                 obs: str = "cell", domain: Domain | None = None, render_mode: str | None = None,
                 cell_pixels: int = 16):
        if domain is not None and not isinstance(domain, Domain):
            raise PrlibError(f"domain: expected a prlib.domain.Domain or None, got {domain!r}")
        task = _as_task(goal, domain)
        d = task.domain
        self.task = task
        self.domain = d
        self.horizon = check_int("horizon", horizon, 1)
        self.readings = _as_readings(readings)
        self.obs = check_choice("obs", obs, OBSERVATIONS)
        if render_mode is not None:
            check_choice("render_mode", render_mode, RENDER_MODES)
        self.render_mode = render_mode
        self.cell_pixels = check_int("cell_pixels", cell_pixels, 1)
        # an rgb_array frame, its background and the robot's pixel grid: ~30 bytes a pixel
        check_memory(f"cell_pixels={self.cell_pixels}", 30 * d.n_states * self.cell_pixels**2)

        # Everything a step needs, computed once.
        try:
            self._goal = int(check_goals([task.state], d, start_states(self.readings, d))[0])
        except ValueError as e:
            raise PrlibError("goal: " + str(e).removeprefix("goals: ")) from None
        self._gain_shift, self._wall_rule = dynamics(self.readings)
        self._wall = np.ascontiguousarray(d.wall)
        self._free = np.ascontiguousarray(start_states(self.readings, d))
        self._ncols = d.width
        self._rng = np.zeros(1, dtype=np.uint64)  # the engine's SplitMix64 state
        self._stream = False  # whether the state has been set
        self._x = self._y = float("nan")
        self._h = 0
        self._done = True  # no episode yet

        self.action_space = spaces.Discrete(len(ACTIONS))
        if self.obs == "cell":
            self.observation_space = spaces.Discrete(d.n_states)
        else:
            self.observation_space = spaces.Box(
                low=np.zeros(2), high=np.array([d.width, d.height], dtype=np.float64),
                dtype=np.float64)

    # ------------------------------------------------------------ the API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode: at ``options["start"]`` (a position (x, y) in a free cell
        other than the goal's) or, without one, where an engine episode would.
        ``seed`` (an integer >= 0) reseeds the engine's stream (module docstring)."""
        if seed is not None:
            seed = check_int("seed", seed, 0)
        start = None
        if options is not None:
            if not isinstance(options, Mapping):
                raise PrlibError(f"options: expected a dict or None, got {options!r}")
            unknown = [k for k in options if k not in OPTIONS]
            if unknown:
                raise PrlibError(f"options: unknown option {unknown[0]!r}; the options are "
                                 f"{', '.join(OPTIONS)}")
            start = options.get("start")
            if start is not None:
                start = self._check_start(start)
        super().reset(seed=seed)
        if seed is not None:
            self._rng[0] = engine_seed(seed)
            self._stream = True
        elif not self._stream:
            self._rng[0] = self.np_random.integers(0, 2**64, dtype=np.uint64)
            self._stream = True
        if start is None:
            x, y = kernels.start_position(self._free, self._goal, self._ncols, self._rng)
        else:
            x, y = start
        self._x, self._y = x, y
        self._h = 0
        self._done = False
        return self._observation(int(y) * self._ncols + int(x)), {"position": (x, y)}

    def step(self, action):
        """One action (0..3 = N, E, S, W): the engine's move."""
        if self._done:
            raise ResetNeeded("step: the episode is over (or has not started); call reset()")
        a = action if action.__class__ is int else _action(action)
        if a < 0 or a > 3:
            raise PrlibError(f"action: must be an integer in [0, 3] (N, E, S, W), got {action!r}")
        x, y = kernels.move(self._wall, self._x, self._y, a, self._wall_rule, self._rng)
        self._x = x
        self._y = y
        self._h += 1
        s = int(y) * self._ncols + int(x)
        if s == self._goal:
            self._done = True
            return self._observation(s), 1.0, True, False, {}
        truncated = self._h >= self.horizon
        self._done = truncated
        return self._observation(s), 0.0, False, truncated, {}

    def _observation(self, s: int):
        if self.obs == "cell":
            return s
        return np.array((self._x, self._y))

    def _check_start(self, start) -> tuple[float, float]:
        d = self.domain
        try:
            if isinstance(start, (str, bytes)):
                raise TypeError
            sx, sy = start
            x = check_float("start", sx)
            y = check_float("start", sy)
        except (TypeError, ValueError):
            raise PrlibError(f"start: expected a position (x, y) of two finite numbers, "
                             f"got {start!r}") from None
        if not (0.0 <= x < d.width and 0.0 <= y < d.height):
            raise PrlibError(f"start: position ({x:g}, {y:g}) is off the map; x must be in "
                             f"[0, {d.width}), y in [0, {d.height})")
        cx, cy = int(x), int(y)
        if d.wall[cy, cx]:
            raise PrlibError(f"start: position ({x:g}, {y:g}) is in the wall cell ({cx}, {cy})")
        if cy * self._ncols + cx == self._goal:
            raise PrlibError(f"start: position ({x:g}, {y:g}) is in the goal cell ({cx}, {cy}); "
                             "an episode never starts at the goal")
        return x, y

    # ------------------------------------------------------------ helpers
    @property
    def position(self) -> tuple[float, float]:
        """The robot's position (x, y) (NaN before the first reset)."""
        return self._x, self._y

    @property
    def steps(self) -> int:
        """Actions taken in the current episode."""
        return self._h

    def to_gain(self, discounted_return, gamma: float = QParams().gamma):
        """The paper's gain (Eq. 1) of an episode whose return discounted by ``gamma``
        is ``discounted_return``: the return itself under the gain reading ``h-1``,
        ``gamma`` times it under ``h`` (module docstring)."""
        gamma = check_float("gamma", gamma, 0.0, 1.0)
        return np.asarray(discounted_return, dtype=float) * gamma ** self._gain_shift

    # ------------------------------------------------------------ rendering
    def render(self):
        """``ansi``: the map's text, ``G`` the goal, ``R`` the robot, and a status line;
        ``rgb_array``: an image (uint8, height x width x 3) of the map, the goal
        cell and the robot at its position."""
        if self.render_mode is None:
            gym.logger.warn("render: no render_mode was given; make the environment with "
                            f"render_mode= one of {', '.join(RENDER_MODES)}")
            return None
        if self.render_mode == "ansi":
            return self._ansi()
        return self._rgb()

    def _ansi(self) -> str:
        rows = [list(r) for r in self.domain.grid]
        gx, gy = self.task.goal
        rows[gy][gx] = "G"
        started = np.isfinite(self._x)
        if started:
            rows[int(self._y)][int(self._x)] = "R"
        status = (f"goal ({gx}, {gy}); robot at ({self._x:.2f}, {self._y:.2f}), "
                  f"{self._h}/{self.horizon} actions" if started
                  else f"goal ({gx}, {gy}); not reset yet")
        return "\n".join("".join(r) for r in rows) + "\n" + status + "\n"

    def _rgb(self) -> np.ndarray:
        if getattr(self, "_background", None) is None:
            k = self.cell_pixels
            cells = np.array([[_COLORS[c] for c in row] for row in self.domain.grid], np.uint8)
            gx, gy = self.task.goal
            cells[gy, gx] = _GOAL_COLOR
            img = np.repeat(np.repeat(cells, k, axis=0), k, axis=1)
            img[::k, :] = img[::k, :] * 0.9  # faint grid lines
            img[:, ::k] = img[:, ::k] * 0.9
            self._background = img
        img = self._background.copy()
        if np.isfinite(self._x):
            k = self.cell_pixels
            yy, xx = np.mgrid[0:img.shape[0], 0:img.shape[1]]
            r = max(0.25 * k, 1.0)
            disc = (xx + 0.5 - self._x * k) ** 2 + (yy + 0.5 - self._y * k) ** 2 <= r * r
            img[disc] = _ROBOT_COLOR
        return img


if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="prlib.envs:OfficeEnv")

__all__ = ["ENV_ID", "OfficeEnv", "engine_seed"]
