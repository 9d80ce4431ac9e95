"""One typed configuration of every experiment of the reproduction: the algorithms'
sections (:mod:`prlib.settings`), the notebooks' own measurement settings, and the seed.

Each setting is declared once, with a docstring citing where it comes
from.  ``params/*.yaml`` and the notebooks' parameter cells use *flat* keys
(``runs``, ``episodes``, ``wall`` ...): every field name is unique across the
sections, so a flat key names exactly one field (:data:`KEYS`).
:func:`load` reads a params file and :func:`from_flat` a dict; both refuse an
unknown key (listing the known ones) and a bad value (naming the key and its
allowed range).
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import inspect
import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from ..checks import PrlibError, check_str, show
from ..domain import MAPS
from ..settings import (ALTERNATIVES, ConfigError, ExplorationParams, PRQParams, QParams,  # noqa: F401
                        Readings, ReuseParams, TheoryParams, _f, _Section, _validate, as_section, checked)
from ..settings import unknown as unknown_name


# ------------------------------------------------------------------ the experiments
@dataclass(frozen=True)
class BaselinesParams(_Section):
    """Notebook 01 (Sec. 6, Fig. 2)."""

    window: int = _f(20, "int", 1)
    """Trailing moving average of Fig. 2's curves, in episodes (ours)."""


@dataclass(frozen=True)
class PiReuseParams(_Section):
    """Notebook 02 (Sec. 6.1, Fig. 3): the measurement of who chose each action."""

    measure_runs: int = _f(20000, "int", 1)
    """One-episode runs measured per step of Fig. 3 (ours)."""


@dataclass(frozen=True)
class PastParams(_Section):
    """Notebook 03 (Sec. 6.2): the past policies Pi_1 .. Pi_5 and the PRQ measurements."""

    past_episodes: int = _f(50000, "int", 1)
    """epsilon-greedy episodes per run that learn each Pi_i ("past optimal policies"; ours)."""
    past_runs: int = _f(10, "int", 1)
    """Runs per past task; the best greedy policy is kept (ours)."""
    past_eval_episodes: int = _f(20000, "int", 2)
    """Episodes of each evaluation of a candidate past policy (ours)."""
    past_check_episodes: int = _f(200000, "int", 1)
    """A longer learning of Pi_i, to see how far the kept policies are from the best (ours)."""
    past_check_runs: int = _f(4, "int", 1)
    """Runs of that longer learning (ours)."""
    greedy_eval_episodes: int = _f(1000, "int", 1)
    """Episodes per run of the greedy evaluation of a Q at Fig. 5's checkpoints (ours)."""
    checkpoints: tuple = _f((50, 100, 200, 300, 400, 500, 750, 1000, 1500, 2000), "ints", 1)
    """Episodes at which Fig. 5 evaluates the greedy policy of the new Q (ours)."""
    lockin_runs: int = _f(100, "int", 1)
    """Runs of L3 that count how often Pi_Omega is locked out (ours)."""
    nu_alt: float = _f(0.05, "float", 0.0, 1.0)
    """upsilon of Fig. 4's sensitivity panel: the value Sec. 6.3 prints."""
    prq_window: int = _f(50, "int", 1)
    """Trailing moving average of Fig. 4's curves, in episodes (ours)."""


@dataclass(frozen=True)
class PLPRParams(_Section):
    """Notebook 04 (Sec. 6.3): PLPR over a task distribution."""

    n_tasks: int = _f(50, "int", 1)
    """Tasks of the distribution of Fig. 6 (Sec. 6.3: 50)."""
    task_seed: int = _f(2013, "int", 0)
    """Seed of the 50 goal cells (the paper does not list them; ours)."""
    deltas: tuple = _f((0.0, 0.25, 0.5, 0.75, 1.0), "deltas")
    """The thresholds delta of Eq. 6 (Sec. 6.3)."""
    strategies: tuple = _f(("random", "1-greedy", "egreedy", "boltzmann"), "names",
                           ("random", "1-greedy", "egreedy", "boltzmann"))
    """The from-scratch strategies of Fig. 9(b) (Sec. 6.3)."""
    shown_execution: int = _f(0, "int", 0)
    """The execution drawn in Fig. 8 (fixed before looking: the first)."""


@dataclass(frozen=True)
class PremisesParams(_Section):
    """Notebook 05, "Where the premises hold" (``make premises``): C14 and C15 again, with the
    same rules, on other settings (a map and a K), each with the ``runs`` executions and the
    ``theory_deltas`` of the office's (ours)."""

    premise_episodes: tuple = _f((2000, 10000), "ints", 1)
    """K, episodes per task, of the office's settings: the paper's 2000, then 5 times more,
    where PRQ-Learning's policies and estimates may come closer to Definition 10's.  K = 50000
    would add about 6.6e8 episodes (its reuse-gain matrix and Eq. 7's references each run K
    episodes per pair), twice the other settings together: past the 5 minutes ``make
    premises`` may take on 2 cores."""
    premise_maps: tuple = _f(("fourrooms",), "names", MAPS)
    """Smaller maps (:data:`prlib.domain.MAPS`), where K = 2000 may suffice: the four-rooms
    domain of Sutton, Precup & Singh (1999), 104 free cells in 4 rooms against the office's 301 in 15."""
    premise_map_episodes: tuple = _f((2000, 10000), "ints", 1)
    """K of the smaller maps' settings (a K of 50000 there would cost as much as the office's
    10000 and more than the budget of ``make premises``)."""


@dataclass(frozen=True)
class GPIParams(_Section):
    """Notebook 07 (beyond the paper): Generalized Policy Improvement on PLPR's libraries (ours)."""

    gpi_deltas: tuple = _f((0.25, 1.0), "deltas")
    """The deltas of notebook 04 whose final libraries are reused (a subset of ``deltas``)."""
    gpi_held_out: int = _f(20, "int", 1)
    """New tasks: room cells that are no goal of the ``n_tasks`` tasks."""
    gpi_screen_episodes: int = _f(500, "int", 2)
    """Monte Carlo episodes of each library policy on each new task (model error, best policy)."""
    gpi_eval_episodes: int = _f(2000, "int", 2)
    """Episodes of each evaluation without learning (GPI's policy, the best library policy)."""
    gpi_early: int = _f(100, "int", 1)
    """"The first episodes" of a learning curve (all K of them when K is shorter)."""
    gpi_window: int = _f(50, "int", 1)
    """Trailing moving average of Fig. B2's curves, in episodes."""


@dataclass(frozen=True)
class Config(_Section):
    """Every setting of a reproduction.  ``Config()`` is the paper's (params/paper.yaml)."""

    seed: int = _f(2013, "int", 0)
    """Root of every random stream (ours; the paper gives none)."""
    runs: int = _f(10, "int", 2)
    """Repetitions of every experiment (Sec. 6, 6.3: "executed 10 times")."""
    band: str = _f("std", "choice", ("std", "ci"))
    """Bands around mean curves: +-1 std over runs (as the paper) or a 95 % CI of the mean."""
    map: object = _f("office", "map")
    """The domain: a shipped map's name (``prlib.domain.MAPS``: ``office``, Fig. 1, the
    paper's), a map file (``prlib.domain.Domain.from_file``'s legend) or a ``Domain``."""
    q: QParams = field(default_factory=QParams)
    exploration: ExplorationParams = field(default_factory=ExplorationParams)
    reuse: ReuseParams = field(default_factory=ReuseParams)
    prq: PRQParams = field(default_factory=PRQParams)
    readings: Readings = field(default_factory=Readings)
    baselines: BaselinesParams = field(default_factory=BaselinesParams)
    pi_reuse: PiReuseParams = field(default_factory=PiReuseParams)
    past: PastParams = field(default_factory=PastParams)
    plpr: PLPRParams = field(default_factory=PLPRParams)
    theory: TheoryParams = field(default_factory=TheoryParams)
    premises: PremisesParams = field(default_factory=PremisesParams)
    gpi: GPIParams = field(default_factory=GPIParams)

    def __post_init__(self):
        _validate(self)
        for f in fields(self):  # a section given as a dict of its fields becomes the section
            if f.default_factory in SECTION_TYPES:
                object.__setattr__(self, f.name, as_section(f.name, getattr(self, f.name),
                                                            f.default_factory))
        for name, sub in (("theory_deltas", self.theory.theory_deltas), ("gpi_deltas", self.gpi.gpi_deltas)):
            bad = [d for d in sub if d not in self.plpr.deltas]
            if bad:
                raise PrlibError(f"{name}: {bad[0]:g} is not one of deltas {list(self.plpr.deltas)}")
        if self.plpr.shown_execution >= self.runs:
            raise PrlibError(f"shown_execution: must be an integer in [0, {self.runs - 1}] "
                             f"(one of the {self.runs} runs), got {self.plpr.shown_execution}")

    def flat(self) -> dict:
        """The flat ``key: value`` form of params files (lists for tuples; a ``Domain`` map
        as its text, so that the key depends on its cells)."""
        out = {}
        for key, (section, name) in KEYS.items():
            v = getattr(getattr(self, section) if section else self, name)
            out[key] = list(v) if isinstance(v, tuple) else getattr(v, "text", v)
        return out

    @property
    def domain(self):
        """The :class:`prlib.domain.Domain` of the ``map`` field."""
        from ..domain import Domain, load_map

        m = self.map
        return m if isinstance(m, Domain) else load_map(m) if not Path(m).is_file() else Domain.from_file(m)

    def with_readings(self, **changes) -> "Config":
        """The same configuration under other readings (``wall="endpoint"`` ...)."""
        names = [f.name for f in fields(Readings)]
        unknown = [k for k in changes if k not in names]
        if unknown:
            raise ConfigError(f"with_readings: unknown reading {unknown[0]!r}; the readings are "
                              f"{', '.join(names)}")
        return replace(self, readings=replace(self.readings, **changes))

    def flip(self, reading: str) -> "Config":
        """The same configuration with one reading switched to its next value
        (:data:`ALTERNATIVES`, cyclically): ``cfg.flip("w_omega")`` runs the greedy W_Omega."""
        if not isinstance(reading, str) or reading not in ALTERNATIVES:
            raise PrlibError(f"reading: must be one of {', '.join(ALTERNATIVES)}, got {reading!r}")
        values = ALTERNATIVES[reading]
        now = getattr(self.readings, reading)
        nxt = values[(values.index(now) + 1) % len(values)] if now in values else values[0]
        return self.with_readings(**{reading: nxt})

    def pick(self, *paths: str) -> dict:
        """The fields named by ``paths`` (a section name or ``section.field``), as plain
        JSON values: the part of the configuration an experiment reads (its cache key)."""
        out = {}
        for p in paths:
            section, _, name = check_str("paths", p).partition(".")
            if section not in self.__dataclass_fields__ or name and (
                    section not in _SECTIONS or name not in _SECTIONS[section].__dataclass_fields__):
                raise PrlibError(f"paths: {p!r} is no section nor section.field of the configuration")
            obj = getattr(self, section)
            v = getattr(obj, name) if name else obj
            out[p] = (v.text if hasattr(v, "text") else dataclasses.asdict(v) if dataclasses.is_dataclass(v)
                      else v)
        return json.loads(json.dumps(out))

    @property
    def key(self) -> str:
        """A short hash of every setting."""
        return hashlib.sha256(json.dumps(self.flat(), sort_keys=True).encode()).hexdigest()[:10]


def _keys() -> dict:
    keys = {}
    for f in fields(Config):
        if f.default_factory is not dataclasses.MISSING:  # a section
            for g in fields(f.default_factory):
                assert g.name not in keys, f"config: duplicate flat key {g.name}"
                keys[g.name] = (f.name, g.name)
        else:
            keys[f.name] = ("", f.name)
    return keys


#: Flat key -> (section, field); section "" for the top-level fields.
KEYS: dict = _keys()


#: The section classes of a Config.
SECTION_TYPES = (QParams, ExplorationParams, ReuseParams, PRQParams, Readings, BaselinesParams,
                 PiReuseParams, PastParams, PLPRParams, TheoryParams, PremisesParams, GPIParams)


def as_config(cfg, name: str = "cfg") -> "Config":
    """A :class:`Config`, or a dict of flat keys (:func:`from_flat`)."""
    if isinstance(cfg, Config):
        return cfg
    if isinstance(cfg, Mapping):
        return from_flat(dict(cfg), source=name)
    raise ConfigError(f"{name}: expected a prlib.paper.config.Config or a dict of flat keys, got {show(cfg)}")


def from_flat(params: dict, source: str = "params") -> Config:
    """A :class:`Config` from flat keys; keys not given keep the paper's values."""
    if not isinstance(params, dict):
        raise ConfigError(f"{source}: expected a mapping of key: value, got {type(params).__name__}")
    unknown = [k for k in params if not isinstance(k, str) or k not in KEYS]
    if unknown:
        raise ConfigError(unknown_name(source, "key", unknown[0], KEYS))
    sections: dict = {}
    top = {}
    for k, v in params.items():
        section, name = KEYS[k]
        if isinstance(v, list):
            v = tuple(v)
        (sections.setdefault(section, {}) if section else top)[name] = v
    try:
        parts = {s: cls(**sections.get(s, {})) for s, cls in _SECTIONS.items()}
        return Config(**top, **parts)
    except ValueError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def _params_dir() -> Path:
    """The packaged params files: ``prlib/params/`` of an installed prlib (pyproject maps the
    repository's ``params/`` there), the repository's ``params/`` with an editable install."""
    pkg = Path(__file__).resolve().parent.parent
    return pkg / "params" if (pkg / "params").is_dir() else pkg.parent / "params"


#: The folder of the params files shipped with prlib, and their names (:func:`load` by name).
PARAMS_DIR = _params_dir()
PARAMS = tuple(sorted(p.stem for p in PARAMS_DIR.glob("*.yaml")))


def load(path: str | Path) -> Config:
    """The configuration of a params file (YAML, flat keys): a path (relative to the
    working directory), or the name of a packaged one (:data:`PARAMS`: ``"paper"``,
    ``"smoke"``, ``"repetitions100"``), from any folder."""
    import yaml

    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path: expected a params file name, got {show(path)}")
    p = Path(path)
    if str(path) in PARAMS and not p.is_file():
        p = PARAMS_DIR / f"{path}.yaml"
    try:
        if not p.is_file():
            raise ConfigError(f"{p}: no such params file (or packaged params name: {', '.join(PARAMS)})")
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not a params file: byte {exc.start} is not UTF-8 text") from None
    except (OSError, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{p}: cannot read the params file ({exc})") from None
    try:
        data = yaml.load(text, Loader=_unique_key_loader())
        data = {} if data is None else data  # an empty file: the paper's settings
    except RecursionError:
        raise ConfigError(f"{p}: malformed YAML (nested too deeply)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{p}:{where} malformed YAML ({getattr(exc, 'problem', None) or exc})") from None
    return from_flat(data, source=str(p))


#: Names of a notebook's own (not configuration) parameters.
NOTEBOOK_PARAMETERS = ("output",)


def from_namespace(ns: dict) -> Config:
    """The configuration of a notebook: the flat keys present in ``ns`` (its globals).
    A literal global that is no key (papermill's ``-p episode 200``, a typo) is refused;
    so is a key the notebook's parameters cell does not declare (``runs: int = 10``
    annotates it; :mod:`prlib.paper.parameters` generates the cell from what the notebook
    reads), when the cell declares its settings that way."""
    literal = (bool, int, float, str, list, tuple, dict, type(None))
    unknown = [k for k, v in ns.items() if isinstance(v, literal) and not k.startswith("_")
               and k not in KEYS and k not in NOTEBOOK_PARAMETERS and k not in ("In", "Out")]
    if unknown:
        declared = [k for k in ns.get("__annotations__", {}) if k in KEYS] or list(KEYS)
        raise ConfigError(unknown_name("notebook parameters", "key", unknown[0], declared + ["output"]))
    declared = [k for k in ns.get("__annotations__", {}) if k in KEYS]
    if "__annotations__" in ns:
        other = [k for k in KEYS if k in ns and k not in declared]
        if other:
            raise ConfigError(f"notebook parameters: this notebook does not read {other[0]!r}; its settings "
                              f"are {', '.join(declared) or 'none'} (and output)")
    return from_flat({k: ns[k] for k in KEYS if k in ns}, source="notebook parameters")


def _unique_key_loader():
    """A YAML loader that refuses a key given twice (``runs: 3`` ... ``runs: 4``)."""
    import yaml

    class Loader(yaml.SafeLoader):
        """PyYAML reads YAML 1.1, where ``1e-2`` is a string: numbers are read as YAML 1.2
        (and Python) write them."""

        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                try:
                    hash(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"a key must be a name, got {show(key)}", key_node.start_mark) from None
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key {key!r} appears twice", key_node.start_mark)
                seen.add(key)
            return super().construct_mapping(node, deep)

    Loader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:float"]
                                      for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))
    return Loader


#: YAML 1.2's float (core schema): ``1e-2``, ``.5``, ``-1.5E+3``, ``.inf``, ``.nan``.
_FLOAT = re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                                    |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)


_SECTIONS = {f.name: f.default_factory for f in fields(Config) if f.default_factory is not dataclasses.MISSING}
PAPER = Config()


# ------------------------------------------------------------------ help() of the sections
def field_docs(cls) -> dict:
    """Each field's docstring (the string under it in this module's source), by name: the
    text ``help()``, the API reference (pdoc) and the params files' comments share."""
    import ast
    import inspect
    import textwrap

    body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0].body
    out = {}
    for a, b in zip(body, body[1:]):
        if (isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name) and isinstance(b, ast.Expr)
                and isinstance(b.value, ast.Constant) and isinstance(b.value.value, str)):
            out[a.target.id] = " ".join(b.value.value.split())
    return out


def allowed(f) -> str:
    """The allowed values of a field, in words, from its check (the range its errors name)."""
    kind, *rng = f.metadata.get("check", (None,))
    lo, hi = (list(rng) + [None, None])[:2]
    if kind in ("int", "float"):
        what = "an integer" if kind == "int" else "a number"
        if hi is not None:
            return f"{what} in [{lo}, {hi}]"
        return f"{what} >= {lo}" if lo is not None else what
    if kind == "choice":
        return "one of " + ", ".join(map(str, lo))
    if kind == "deltas":
        return "a list of distinct numbers in [0, 1]"
    if kind == "ints":
        return f"a list of distinct integers >= {lo}"
    if kind == "names":
        return "a list of distinct names from " + ", ".join(lo)
    if kind == "map":
        return "a shipped map's name, a map file or a Domain"
    return "a section (see its own help)"


def describe(cls) -> str:
    """Every field of a section: its flat key, default, allowed values and meaning."""
    import textwrap

    docs = field_docs(cls)
    lines = []
    for f in fields(cls):
        if f.default_factory is not dataclasses.MISSING:
            lines.append(f"{f.name}: the section {f.default_factory.__name__}")
            continue
        d = f.default.text if hasattr(f.default, "text") else f.default
        lines.append(f"{f.name} = {list(d) if isinstance(d, tuple) else d!r}  ({allowed(f)})")
        lines += textwrap.wrap(docs.get(f.name, ""), 84, initial_indent="    ", subsequent_indent="    ")
    return "\n".join(lines)


for _cls in (*_SECTIONS.values(), Config):
    try:
        _fields = describe(_cls)
    except OSError:  # no source to read the field docstrings from (a bytecode-only install)
        continue
    _cls.__doc__ = (_cls.__doc__ or "") + "\n\nFields (flat key = the paper's value, allowed values):\n\n" \
        + "\n".join("    " + ln for ln in _fields.splitlines())
