"""Where prlib reads and writes: figures, claims, executed notebooks and the cache.

Every folder a user gives (``output=``, ``PRLIB_OUTPUT``, ``PRLIB_CACHE``) is
taken relative to the working directory.  The defaults, printed when first
written:

* inside a checkout of prlib (the working directory is the repository or a
  folder in it): the paper's configuration (``params/paper.yaml``) writes the
  committed ``figures/``; any other, however it was started (papermill,
  Jupyter, ``prlib.paper.reproduce``), writes ``build/<name>/figures``
  (:func:`output_for`); the cache is ``cache/``;
* anywhere else (an installed prlib): ``./build/<name>/figures`` and
  ``./cache`` in the working directory.  Nothing is ever written inside the
  installed package.

A figure or claim written with no ``output=`` (outside a run's notebook, which passes its
:func:`output_for`) goes to ``build/session/figures`` (same rule).  ``PRLIB_OUTPUT`` moves the output of
every run (the tests point it at a temporary folder); ``PRLIB_CACHE`` moves
the cache.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

from . import config
from ..checks import check_choice
from .config import ConfigError, load

#: The folder holding the package: the repository with an editable install
#: (``pip install -e .``), site-packages with an installed one.
ROOT = Path(__file__).resolve().parents[2]
#: The repository prlib is imported from, or None for an installed package.
CHECKOUT = ROOT if (ROOT / "pyproject.toml").is_file() and (ROOT / "notebooks").is_dir() else None
#: The committed figures (of the checkout) and the checkout's build folder.
FIGURES = ROOT / "figures"
BUILD = ROOT / "build"
#: The folder of the packaged params files, loaded by name (:func:`prlib.paper.config.load`).
PARAMS_DIR = config.PARAMS_DIR

_SAID: set = set()  # folders already printed (said once per process; nothing depends on it)


@dataclass(frozen=True)
class Output:
    """Where a run's figures and claims go, and what the bands of its figures show
    (``band``: "std" or "ci", the configuration's).  Given as ``output=`` to the plots and
    the claims; a path wherever a folder is expected (``os.fspath``)."""

    folder: Path
    band: str = "std"

    def __fspath__(self) -> str:
        return str(self.folder)

    __str__ = __fspath__

    def __truediv__(self, name) -> Path:
        return self.folder / name


def home() -> Path:
    """The folder the defaults live under: the checkout if the working directory is
    inside it, else the working directory."""
    cwd = Path.cwd().resolve()
    if CHECKOUT is not None and cwd.is_relative_to(CHECKOUT):
        return CHECKOUT
    return cwd


def resolve(folder: str | os.PathLike) -> Path:
    """A folder given by a user: relative to the working directory; refused inside the
    installed package."""
    p = Path(folder).expanduser()
    p = (p if p.is_absolute() else Path.cwd() / p).resolve()
    pkg = Path(__file__).resolve().parents[1]  # prlib/
    if p.is_relative_to(pkg):
        raise ConfigError(f"output: {p} is inside the installed package prlib; choose another folder")
    return p


def _say(what: str, p: Path) -> None:
    if (what, p) not in _SAID:
        _SAID.add((what, p))
        print(f"[prlib] {what}: {p}", flush=True)


def run_name(cfg) -> str:
    """The name of a configuration's output folder under ``build/``: the name of the
    packaged params file it equals (``smoke``, ``repetitions100``), ``readings/<readings>``
    if only its readings differ from the paper's, else ``custom/<the keys changed>``
    (:func:`changed`)."""
    for name in config.PARAMS:
        try:
            if load(name) == cfg:
                return name
        except ConfigError:
            continue
    if replace(cfg, readings=config.PAPER.readings) == config.PAPER:
        return f"readings/{cfg.readings.name}"
    return f"custom/{changed(cfg)}"


def changed(cfg) -> str:
    """The flat keys where ``cfg`` differs from the paper's, as a folder name a user
    recognises (``runs=3+episodes=200``); past 80 characters, the first keys and a hash of
    every setting (``runs=3+episodes=200+...-<hash>``)."""
    paper = config.PAPER.flat()
    diff = [f"{k}={_short(v)}" for k, v in cfg.flat().items() if v != paper[k]]
    name = "+".join(diff) or "paper"
    if len(name) <= 80 and all(c.isalnum() or c in "=+-._,@" for c in name):
        return name
    head = []
    for d in diff:
        if all(c.isalnum() or c in "=+-._,@" for c in d) and len("+".join(head + [d])) <= 60:
            head.append(d)
    return f"{'+'.join(head)}+...-{cfg.key}" if head else f"settings-{cfg.key}"


def _short(v) -> str:
    if isinstance(v, list):
        return ",".join(map(_short, v))
    return f"{v:g}" if isinstance(v, float) else str(v)


def output_for(cfg, output: str | os.PathLike = "", band: str = "std") -> Output:
    """The :class:`Output` of a run under ``cfg``: its folder of figures and claims
    (printed) and what the bands of its figures show (``band``, a notebook's ``cfg.band``).

    ``$PRLIB_OUTPUT`` if set (the tests' redirect); else ``output`` if given (relative
    to the working directory), refused if it is the committed ``figures/`` and ``cfg`` is
    not the paper's; else, inside a checkout, ``figures/`` for the paper's configuration
    and ``build/<run_name>/figures`` for any other; outside a checkout
    ``./build/<run_name>/figures`` (the paper's: ``./build/paper/figures``).
    """
    if os.environ.get("PRLIB_OUTPUT"):  # the tests' redirect: wins over the parameter
        out, what = resolve(os.environ["PRLIB_OUTPUT"]), "PRLIB_OUTPUT"
    elif output:
        out, what = resolve(output), "output"
    else:
        base, what = home(), ""
        paper = cfg == config.PAPER
        if paper and base == CHECKOUT:
            out = FIGURES
        else:
            out = base / "build" / ("paper" if paper else run_name(cfg)) / "figures"
    if what and out == FIGURES.resolve() and cfg != config.PAPER:
        raise ConfigError(f"{what}: {out} holds the committed figures; only the "
                          "paper's configuration (params/paper.yaml) may write there")
    out.mkdir(parents=True, exist_ok=True)
    _say("figures and claims go to", _shown(out))
    return Output(out, check_choice("band", band, ("std", "ci")))


def _shown(p: Path) -> Path:
    """``p`` relative to the checkout when inside it (no machine path in a notebook)."""
    return p.relative_to(CHECKOUT) if CHECKOUT is not None and p.is_relative_to(CHECKOUT) else p


def figures_dir(output: str | os.PathLike | None = None) -> Path:
    """Where a figure or claim is written: ``output`` if given (an :class:`Output` or a
    folder relative to the working directory); else ``$PRLIB_OUTPUT`` or
    ``build/session/figures`` (under :func:`home`, never the committed figures), printed
    when first used."""
    if isinstance(output, Output):
        return output.folder
    if output:
        p = resolve(output)
    elif os.environ.get("PRLIB_OUTPUT"):
        p = resolve(os.environ["PRLIB_OUTPUT"])
    else:
        p = home() / "build" / "session" / "figures"
        _say("no output folder chosen (output= or PRLIB_OUTPUT); figures and claims go to", _shown(p))
    p.mkdir(parents=True, exist_ok=True)
    return p


def cache_dir() -> Path:
    """Folder of cached experiment results: ``$PRLIB_CACHE`` (relative to the working
    directory), else ``cache/`` under :func:`home` (printed when first used)."""
    if os.environ.get("PRLIB_CACHE"):
        p = resolve(os.environ["PRLIB_CACHE"])
    else:
        p = home() / "cache"
        if p != ROOT / "cache":
            _say("cache (PRLIB_CACHE moves it)", p)
    p.mkdir(parents=True, exist_ok=True)
    return p


def figure_path(name: str, output: str | os.PathLike | None = None) -> Path:
    """``<figures_dir(output)>/<name>``."""
    return figures_dir(output) / name
