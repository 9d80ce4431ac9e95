"""The typed settings of the algorithms: Q-learning (Sec. 6.3), the exploration schedules
(Sec. 6), pi-reuse (Table 1), PRQ-Learning (Table 2), the theory's measurements (Sec. 5.2), and
the :class:`Readings` of the choices the paper leaves open.

Each section is a frozen dataclass that checks its fields when it is made: a bad value is
refused in one line naming the field and its allowed range, an unknown field in one line
naming the fields (with "did you mean" where one is close).  :func:`checked` lets a public
function take a section as itself or as a dict of its fields.
"""
from __future__ import annotations

import difflib
import functools
import inspect
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path

from .checks import PrlibError, check_choice, check_delta, check_float, check_int, show
from .domain import MAPS, check_domain


class ConfigError(PrlibError):
    """A params file or parameter that cannot be used; the message is one line."""


def _validate(obj) -> None:
    """Check every field of a section against its ``meta`` (kind and range)."""
    for f in fields(obj):
        kind, *rng = f.metadata.get("check", (None,))
        v = getattr(obj, f.name)
        if kind == "int":
            v = check_int(f.name, v, *rng)
        elif kind == "float":
            v = check_float(f.name, v, *rng)
        elif kind == "choice":
            v = check_choice(f.name, v, rng[0])
        elif kind == "map":
            v = _check_map(f.name, v)
        elif kind == "deltas":
            if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__") or not len(v):
                raise PrlibError(f"{f.name}: expected a non-empty list of numbers in [0, 1], got {show(v)}")
            v = tuple(check_delta(d, f"{f.name}[{i}]") for i, d in enumerate(v))
        elif kind == "ints":
            if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__") or not len(v):
                raise PrlibError(f"{f.name}: expected a non-empty list of integers >= {rng[0]}, got {show(v)}")
            v = tuple(check_int(f"{f.name}[{i}]", x, rng[0]) for i, x in enumerate(v))
        elif kind == "names":
            if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__") or not len(v):
                raise PrlibError(f"{f.name}: expected a non-empty list of names from {rng[0]}, got {show(v)}")
            v = tuple(check_choice(f"{f.name}[{i}]", x, rng[0]) for i, x in enumerate(v))
        if kind in ("deltas", "ints", "names") and len(set(v)) != len(v):
            dup = next(x for i, x in enumerate(v) if x in v[:i])
            raise PrlibError(f"{f.name}: {dup!r} appears twice; each value may appear once")
        object.__setattr__(obj, f.name, v)


def _check_map(name: str, v):
    """A map field: a shipped map's name, a map file or a Domain (kept as given)."""
    from .domain import MAPS, Domain

    if isinstance(v, Domain) or (isinstance(v, str) and v in MAPS):
        return v
    if isinstance(v, (str, Path)) and Path(v).is_file():
        Domain.from_file(v)  # refuses a malformed map, naming its row and column
        return str(v)
    raise PrlibError(f"{name}: expected a shipped map name ({', '.join(MAPS)}), a map file or a "
                     f"Domain, got {v!r}")


def _f(default, kind, *rng):
    return field(default=default, metadata={"check": (kind, *rng)})


def unknown(where: str, noun: str, name, known) -> str:
    """The one-line message for an unknown ``noun`` (a key, a field): the known ones, and
    "did you mean" where one is close (``episode`` -> ``episodes``)."""
    close = difflib.get_close_matches(str(name), list(known), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"{where}: unknown {noun} {show(name)}{hint}; known {noun}s are {', '.join(known)}"


#: Every section class by name (filled as they are defined): what :func:`checked` converts.
SECTIONS: dict = {}


class _SectionType(type):
    """Refuses an unknown field in one line, naming the fields (a dataclass's own
    ``__init__`` raises a bare ``TypeError`` that lists none)."""

    def __call__(cls, *args, **kwargs):
        names = [f.name for f in fields(cls)]
        bad = [k for k in kwargs if k not in names]
        if bad:
            raise ConfigError(unknown(cls.__name__, "field", bad[0], names))
        return super().__call__(*args, **kwargs)


class _Section(metaclass=_SectionType):
    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        SECTIONS[cls.__name__] = cls

    def __post_init__(self):
        _validate(self)


# ------------------------------------------------------------------ the algorithms
@dataclass(frozen=True)
class QParams(_Section):
    """Q-learning, shared by every algorithm (Sec. 6.3)."""

    alpha: float = _f(0.05, "float", 0.0, 1.0)
    """Learning rate of the Q update (Sec. 6.3: alpha = 0.05)."""
    gamma: float = _f(0.95, "float", 0.0, 1.0)
    """Discount of Eq. 1 and of the Q update (Sec. 6.3: gamma = 0.95)."""
    episodes: int = _f(2000, "int", 1)
    """K, episodes per task (Sec. 6.3: 2000)."""
    horizon: int = _f(100, "int", 1, 2**31 - 1)
    """H, the most actions of an episode (Sec. 6.3: 100; at most 2**31 - 1, the steps' int32)."""


@dataclass(frozen=True)
class ExplorationParams(_Section):
    """The schedules of the exploration strategies of Fig. 2 (Sec. 6)."""

    eps_step: float = _f(0.0005, "float", 0.0, 1.0)
    """epsilon-greedy: epsilon (the probability of the *greedy* action) starts at 0 and
    grows by this much per episode (Sec. 6: 0.0005)."""
    tau_step: float = _f(5.0, "float", 0.0)
    """Boltzmann: tau starts at 0 and grows by this much per episode (Sec. 6: 5); the action's
    probability is proportional to exp(tau Q), so it grows greedier."""


@dataclass(frozen=True)
class ReuseParams(_Section):
    """pi-reuse (Table 1, Sec. 6.1)."""

    psi: float = _f(1.0, "float", 0.0, 1.0)
    """psi, the probability of following the past policy at the first step, h = 1 (Sec. 6.1: 1)."""
    nu: float = _f(0.95, "float", 0.0, 1.0)
    """upsilon, its decay per step, psi_h = psi nu**(h-1) at the h-th step, h = 1 .. H (Sec. 6.1: 0.95; Sec. 6.3: see Readings)."""


@dataclass(frozen=True)
class PRQParams(_Section):
    """PRQ-Learning (Table 2, Sec. 6.1).  Eq. 4 chooses policy j with probability
    P_j = exp(tau W_j) / sum_p exp(tau W_p): tau multiplies the gains, so a larger tau is
    greedier (tau = 0 chooses uniformly); it is no temperature, which would divide them."""

    tau0: float = _f(0.0, "float", 0.0)
    """tau of Eq. 4 at the first episode (Sec. 6.1: 0, a uniform choice)."""
    dtau: float = _f(0.05, "float", 0.0)
    """Its increment per episode, so the choice grows greedier (Sec. 6.1: 0.05)."""


#: The roles of a reading: it changes the dynamics (every run), one algorithm's model, or
#: only how a value is measured.
DYNAMICS, MODEL, MEASUREMENT = "dynamics", "model", "measurement"


def _r(default, role: str, alternatives: tuple, check: tuple = ()):
    """A reading: its default, role and the alternatives run (checked as a choice of them
    unless ``check`` says otherwise)."""
    kind, *rng = check or ("choice", alternatives)
    return field(default=default, metadata={"check": (kind, *rng), "role": role,
                                            "alternatives": alternatives})


@dataclass(frozen=True)
class Dynamics:
    """The readings of the dynamics as one value (:data:`DYNAMICS_READINGS`); each field
    means what the :class:`Readings` field of its name says."""

    wall: str
    """How a wall blocks a move."""
    gain: str
    """The gain of a goal reached on the h-th action."""
    noise: str
    """Where Sec. 6's noise goes."""
    starts: str
    """Where an episode starts."""
    policy_ties: str
    """The stored greedy policy where actions tie."""


@dataclass(frozen=True)
class Readings(_Section):
    """Every choice the paper leaves open, with the reading the text supports best
    as the default (argued in docs/readings.md)."""

    wall: str = _r("path", DYNAMICS, ("path", "endpoint"))
    """How a wall blocks a move (Sec. 6: "an action that would crash it into a wall keeps
    the robot in its original position"): ``path`` blocks a move whose straight path ends
    in or passes through a wall cell; ``endpoint`` checks only the cell where it ends."""
    gain: str = _r("h-1", DYNAMICS, ("h-1", "h"))
    """Gain of a goal reached on the h-th action (h = 1 .. H): ``h-1`` gives gamma**(h-1)
    (Eq. 1's sum starts at h = 0); ``h`` gives gamma**h (Table 1 counts from h = 1)."""
    nu_sec63: float = _r(0.95, MODEL, (0.95, 0.05), ("float", 0.0, 1.0))
    """upsilon of pi-reuse in the experiments of Sec. 6.3: the text prints 0.05, while it
    says it uses "the same parameter setting" as Sec. 6.1, whose value is 0.95."""
    w_omega: str = _r("running", MODEL, ("running", "greedy"))
    """W_Omega, the gain of the policy being learned, in Eq. 4 and Eq. 6: ``running`` is
    Table 2's W_0 (mean gain of every episode that chose Pi_Omega); ``greedy`` the gain of
    following the current Pi_Omega greedily (Sec. 4.3's words): in Eq. 4 a mean over its
    recent greedy episodes (``w_window``), in Eq. 6 a fresh evaluation (``w_eval_episodes``)."""
    w_window: int = _f(100, "int", 1)
    """``w_omega = "greedy"``: Eq. 4's W_Omega weighs the last ~w_window episodes of Pi_Omega
    (a running mean up to w_window episodes, then an exponential one of that length; ours)."""
    w_eval_episodes: int = _f(500, "int", 1)
    """``w_omega = "greedy"``: episodes of the greedy evaluation of Pi_Omega for Eq. 6 (ours)."""
    eq4: str = _r("sample", MODEL, ("sample", "argmax"))
    """Eq. 4 is printed as an arg max over P, the text says each policy "is chosen with
    probability" P: ``sample`` draws from P; ``argmax`` takes its largest (ties at random)."""
    first_task: str = _r("egreedy", MODEL, ("egreedy", "1-greedy"),
                         ("choice", ("egreedy", "1-greedy", "boltzmann", "random")))
    """PLPR's first task, met with an empty library (Sec. 5.1: "any exploration strategy
    could be used but" pi-reuse): the strategy of Fig. 2 it is learned with."""

    noise: str = _r("xy", DYNAMICS, ("xy", "along", "after"))
    """Where Sec. 6's noise goes ("The final position after executing an action is modified
    by adding a random value ... uniform ... (-0.20, 0.20)"): ``xy`` on both coordinates,
    with the unit move, the whole move checked against the walls; ``along`` only along the
    move's direction; ``after`` in two stages (the public re-implementation
    zhuyifengzju/Policy-Reuse): the unit move, blocked if it ends in a wall, then the noise
    on both coordinates, rejected alone if it is blocked."""
    curve: str = _r("window", MEASUREMENT, ("window", "running"))
    """How a learning curve's "average gain" is read at an episode: ``window`` the mean gain
    of the episodes of a window ending there (e.g. 401-500, the last 200); ``running``
    Eq. 1's average over every episode up to it.  Measurement only: no run depends on it."""
    scratch_schedule: str = _r("per-task", MODEL, ("per-task", "continued"))
    """Fig. 9(b)'s from-scratch strategies on a sequence of tasks: ``per-task`` restarts the
    epsilon and tau schedules of Sec. 6 at 0 with every task; ``continued`` runs them on over
    the tasks of the sequence (task t starts at episode t K of the schedule)."""
    starts: str = _r("free", DYNAMICS, ("free", "room"))
    """Where an episode starts ("a random position in the environment", Sec. 3): ``free``
    a uniform free cell other than the goal (rooms, corridors, doors); ``room`` a uniform
    room cell other than the goal."""
    policy_ties: str = _r("first", DYNAMICS, ("first", "random"))
    """The stored greedy policy arg max_a Q(s, a) where actions tie (unvisited states
    among them): ``first`` the first action in N, E, S, W order; ``random`` one of the
    tied actions drawn uniformly (the rule of the episodes' greedy steps)."""

    @property
    def dynamics(self) -> Dynamics:
        """The readings of the dynamics, as one value."""
        return Dynamics(**{k: getattr(self, k) for k in DYNAMICS_READINGS})

    @property
    def name(self) -> str:
        """``default``, or the fields that differ from it, e.g. ``wall=endpoint+gain=h``."""
        diff = [f"{f.name}={getattr(self, f.name):g}" if isinstance(getattr(self, f.name), float)
                else f"{f.name}={getattr(self, f.name)}"
                for f in fields(self) if getattr(self, f.name) != f.default]
        return "+".join(diff) or "default"


def _of(role: str) -> tuple:
    return tuple(f.name for f in fields(Readings) if f.metadata.get("role") == role)


#: Each reading's values that the notebooks and the factorial run (the default first), from
#: the declarations above; the other fields of :class:`Readings` are settings of a reading.
ALTERNATIVES = {f.name: f.metadata["alternatives"] for f in fields(Readings) if "alternatives" in f.metadata}
#: The readings of the dynamics: every episode, its gain, and the greedy policy stored from
#: its Q (:attr:`Readings.dynamics`).  The engine, the cache keys and the factorial use them.
DYNAMICS_READINGS = _of(DYNAMICS)
#: The readings of one algorithm's model (W_Omega, Eq. 4, Sec. 6.3's upsilon, ...).
MODEL_READINGS = _of(MODEL)
#: The readings of how a value is measured; no run depends on them.
MEASUREMENT_READINGS = _of(MEASUREMENT)


@dataclass(frozen=True)
class TheoryParams(_Section):
    """Notebook 05 (Sec. 5.2): the measurements behind Theorems 1-3 (all ours)."""

    theory_deltas: tuple = _f((0.25, 0.5, 0.75), "deltas")
    """The PLPR libraries whose theorems are checked (a subset of ``deltas``)."""
    n_held_out: int = _f(15, "int", 1)
    """New tasks (goal cells outside the 50) for Theorem 3."""
    optimal_episodes: int = _f(10000, "int", 2)
    """Episodes of the W* estimate of each task."""
    model_samples: int = _f(400, "int", 1)
    """Monte Carlo samples per cell and action of the planning model."""
    replicate_pairs: int = _f(150, "int", 2)
    """Pairs (both directions) of the reuse-gain matrix estimated twice, for its noise."""
    confirm: int = _f(500, "int", 2)
    """Episodes of the re-estimates of a reuse gain with a one-episode theta."""
    learn_runs: int = _f(4, "int", 1)
    """K-episode pi-reuse runs per re-estimate of W_max (>= 2 give its standard error)."""
    theory_eval_episodes: int = _f(2000, "int", 2)
    """Episodes of the greedy evaluation of a learned policy."""
    z: float = _f(2.0, "float", 0.0)
    """A violation of Definition 8 counts when beyond z standard errors."""


def as_section(name: str, value, cls):
    """A section ``cls`` given as itself or as a dict of its fields (which becomes the
    section); anything else is refused, naming the parameter ``name``."""
    if isinstance(value, cls) or getattr(value, "view_of", None) is cls:
        return value  # a section, or an experiment's read-only view of one
    names = [f.name for f in fields(cls)]
    if isinstance(value, Mapping):
        bad = [k for k in value if k not in names]
        if bad:
            raise ConfigError(unknown(f"{name} ({cls.__name__})", "field", bad[0], names))
        return cls(**value)
    raise ConfigError(f"{name}: expected a {cls.__module__}.{cls.__name__} or a dict of its fields "
                      f"({', '.join(names)}), got {show(value)}")


def checked(fn):
    """Check the arguments of a public function by their annotations: a section
    (``q: QParams``, ``readings: Readings`` ...) may be given as a dict of its fields
    and becomes the section; anything else is refused, as is a ``domain`` that is no
    :class:`prlib.domain.Domain`.  A call that does not fit the signature is refused too."""
    sig = inspect.signature(fn)
    conv = {}
    for name, p in sig.parameters.items():
        ann = p.annotation if isinstance(p.annotation, str) else getattr(p.annotation, "__name__", "")
        if ann in SECTIONS:
            conv[name] = functools.partial(as_section, name, cls=SECTIONS[ann])
        elif ann in ("Domain", "Domain | None"):
            conv[name] = functools.partial(check_domain, name, optional=ann != "Domain")

    @functools.wraps(fn)
    def wrapped(*args, **kwargs):
        try:
            bound = sig.bind(*args, **kwargs)
        except TypeError as exc:
            raise PrlibError(f"{fn.__name__}: {exc}") from None
        for name, convert in conv.items():
            if name in bound.arguments:
                bound.arguments[name] = convert(bound.arguments[name])
        return fn(*bound.args, **bound.kwargs)

    return wrapped


