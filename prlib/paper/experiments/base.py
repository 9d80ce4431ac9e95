"""What every experiment of the paper shares: a name, the configuration fields it
reads, the experiments it builds on, named random streams, a typed result and a
cache file.

An experiment is a function decorated with :func:`experiment`::

    @experiment("sec6/fig2", reads=("runs", "q", "exploration", "readings.wall", "readings.gain"),
                result=Fig2)
    def fig2(c):
        ...  c.runs, c.q, c.readings.wall; c.seeds("egreedy", c.runs) ...
        return Fig2(...)

Calling ``fig2(cfg)`` with a :class:`prlib.paper.config.Config` returns the cached
result if there is one, else runs the body once and caches it.  The body sees
only the fields it declares in ``reads`` (any other raises), so its cache key
(name, those fields, the keys of the experiments in ``needs``, a hash of the
modules it runs) cannot miss a setting it depends on, and a setting it does not
read, a reading among them, never changes it.  Results of the ``needs`` are
passed to the body after ``c``.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import inspect
import json
import warnings
from pathlib import Path

import numpy as np

from ... import streams
from ...checks import PrlibError, check_choice, show
from ..config import as_config
from ...domain import MAPS, load_map
from ..paths import cache_dir
from ...settings import DYNAMICS_READINGS
from ...results import Result, ResultFileError, load_npz, save_npz  # noqa: F401  (Result: the base of every result)

PKG = Path(__file__).resolve().parents[2]  # prlib/

#: The modules every experiment runs: editing any of them invalidates every cached result.
#: (``plots``, ``claims`` and the notebooks are not among them.)
CORE = ("checks", "kernels", "domain", "exploration", "reuse", "library", "streams", "results",
        "paper/experiments/base")


def readings(*names: str) -> tuple:
    """The ``reads=`` paths of the readings ``names``."""
    return tuple(f"readings.{n}" for n in names)


#: What every episode reads: the readings of the dynamics but the stored policy's ties.
EPISODE = readings(*(n for n in DYNAMICS_READINGS if n != "policy_ties"))
#: What a run that stores greedy policies reads: every reading of the dynamics.
DYNAMICS = readings(*DYNAMICS_READINGS)


def source_hash(modules) -> str:
    """A hash of the source of ``modules`` (``name`` for ``prlib/name.py``, or a
    package folder), and of the office map."""
    h = hashlib.sha256()
    files = [PKG / "office.txt"]
    for m in sorted(set(modules)):
        p = PKG / m
        files += sorted(p.glob("*.py")) if p.is_dir() else [p.with_suffix(".py")]
    for f in files:
        h.update(f.relative_to(PKG).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:12]


def map_hash(name: str) -> str:
    """A hash of a shipped map's text (``prlib/maps/<name>.txt``)."""
    return hashlib.sha256((PKG / "maps" / f"{name}.txt").read_bytes()).hexdigest()[:12]


class _View:
    """The part of a configuration an experiment declared it reads."""

    def __init__(self, obj, allowed, where: str, exp: str):
        self._obj, self._allowed, self._where, self._exp = obj, allowed, where, exp

    @property
    def view_of(self) -> type:
        """The class of the section shown: the argument checks of the algorithms
        (:func:`prlib.settings.as_section`) accept a view where that section is expected."""
        return type(self._obj)

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        sub = self._allowed.get(name)
        if sub is None:
            raise AttributeError(f"experiment {self._exp!r} reads {self._where}{name}, which it does "
                                 f"not declare in reads=; add it (it is part of the cache key)")
        v = getattr(self._obj, name)
        return v if sub is True else _View(v, sub, f"{self._where}{name}.", self._exp)

    def __repr__(self):
        return f"<{self._exp}: {self._where or 'config'} {sorted(self._allowed)}>"


class Context(_View):
    """What an experiment's body receives: its part of the configuration, and its streams."""

    def __init__(self, cfg, reads, name: str, map: str = "office"):
        allowed: dict = {}
        for p in reads:
            section, _, field = p.partition(".")
            if field:
                if allowed.get(section) is not True:
                    allowed.setdefault(section, {})[field] = True
            else:
                allowed[section] = True
        super().__init__(cfg, allowed, "", name)
        self._root = cfg.seed
        self._domain = load_map(map)

    @property
    def domain(self):
        """The map the experiment runs on (:func:`prlib.domain.load_map`; the office by default)."""
        return self._domain

    def seeds(self, name: str, n: int) -> np.ndarray:
        """``n`` seeds of this experiment's stream ``name`` (:func:`prlib.streams.seeds`)."""
        return streams.seeds(self._root, f"{self._exp}/{name}", n)

    def seed(self, name: str) -> int:
        """One int seed of this experiment's stream ``name`` (for numpy's generators)."""
        return streams.seed(self._root, f"{self._exp}/{name}")


@dataclasses.dataclass(eq=False)
class Experiment:
    name: str
    reads: tuple
    needs: tuple
    modules: tuple
    result: type
    body: object

    def __repr__(self) -> str:
        return (f"experiment {self.name!r}: (cfg) -> {self.result.__name__}, "
                f"reads {', '.join(self.reads)}")

    def key(self, cfg, map: str = "office") -> dict:
        """The cache key: name, root seed (of every stream), fields read, the keys of
        ``needs``, the modules' source; on another map than the office, its name and text."""
        key = {"experiment": self.name, "seed": cfg.seed, "reads": cfg.pick(*self.reads),
               "needs": {n.name: n.digest(cfg, map) for n in self.needs},
               "code": source_hash(CORE + self.modules)}
        if map != "office":
            key["map"] = {"name": map, "text": map_hash(map)}
        return key

    def digest(self, cfg, map: str = "office") -> str:
        return hashlib.sha256(json.dumps(self.key(cfg, map), sort_keys=True).encode()).hexdigest()[:16]

    def path(self, cfg, map: str = "office") -> Path:
        return cache_dir() / f"{self.name.replace('/', '-')}-{self.digest(cfg, map)}.npz"

    def __call__(self, cfg, refresh: bool = False, map: str | None = None):
        """The result under ``cfg`` on ``map`` (a name of :data:`prlib.domain.MAPS`; by default
        the configuration's own ``map`` field), cached."""
        cfg = as_config(cfg)  # a dict of flat keys becomes a Config; anything else is refused
        if map is None:
            map = cfg.map
            if not isinstance(map, str) or map not in MAPS:
                raise PrlibError(f"map: the experiments run on a shipped map ({', '.join(MAPS)}), the "
                                 f"configuration's map is {show(map)}; for a map of your own call "
                                 "prlib.library.plpr_sequence or prlib.exploration.q_learning with "
                                 "domain=cfg.domain")
        map = check_choice("map", map, MAPS)
        upstream = [n(cfg, map=map) for n in self.needs]
        path, key = self.path(cfg, map), self.key(cfg, map)
        if path.exists() and not refresh:
            try:
                return self.result.from_arrays(load_npz(path, key)[0])
            except ResultFileError as exc:
                warnings.warn(f"cache: {exc}; recomputing", stacklevel=2)
        res = self.body(Context(cfg, self.reads, self.name, map), *upstream)
        if not isinstance(res, self.result):
            raise TypeError(f"experiment {self.name!r} returned {type(res).__name__}, "
                            f"expected {self.result.__name__}")
        save_npz(path, res.arrays(), key)
        return res


def experiment(name: str, reads, result: type, needs=(), modules=()):
    """Declare an experiment (see the module docstring)."""
    def wrap(body):
        mod = body.__module__
        own = (mod.split(".", 1)[1].replace(".", "/"),) if mod.startswith("prlib.") else ()
        exp = Experiment(name, tuple(reads), tuple(needs), tuple(modules) + own, result, body)
        functools.update_wrapper(exp, body, updated=())
        # Called as exp(cfg), not as the body's (c, *needs): show that signature (__call__'s).
        exp.__signature__ = inspect.signature(Experiment.__call__).replace(
            parameters=list(inspect.signature(Experiment.__call__).parameters.values())[1:])
        return exp
    return wrap
