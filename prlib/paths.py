"""Where prlib reads and writes: figures, claims, executed notebooks and the cache.

Only the paper's configuration (``params/paper.yaml``) writes the committed
``figures/``.  Any other configuration, however it was started (papermill,
Jupyter, ``prlib.reproduce``), writes under ``build/<name>/``
(:func:`output_for`).  ``PRLIB_OUTPUT`` moves the output of every run (the
tests point it at a temporary folder); ``PRLIB_CACHE`` moves the cache.
"""
from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from .config import PAPER, ConfigError, load

#: The checkout holding the package (``pip install -e .``).
ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "figures"
BUILD = ROOT / "build"
PARAMS = ROOT / "params"

_OUTPUT: list = []  # the folder chosen by output_for, for this process


def run_name(cfg) -> str:
    """The name of a configuration's output folder under ``build/``: the stem of the
    params file it equals, ``readings/<readings>`` if only its readings differ from
    the paper's, else ``custom-<hash>``."""
    for p in sorted(PARAMS.glob("*.yaml")):
        try:
            if load(p) == cfg:
                return p.stem
        except ConfigError:
            continue
    if replace(cfg, readings=PAPER.readings) == PAPER:
        return f"readings/{cfg.readings.name}"
    return f"custom-{cfg.key}"


def output_for(cfg, output: str | os.PathLike = "") -> Path:
    """Choose, and remember for this process, the folder of figures and claims.

    ``$PRLIB_OUTPUT`` if set (the tests' redirect); else ``output`` if given (relative
    to the checkout), refused if it is the committed ``figures/`` and ``cfg`` is not
    the paper's; else ``figures/`` for the paper's configuration and
    ``build/<run_name>/figures`` for any other.
    """
    if os.environ.get("PRLIB_OUTPUT"):  # the tests' redirect: wins over the parameter
        out, what = Path(os.environ["PRLIB_OUTPUT"]), "PRLIB_OUTPUT"
    elif output:
        out, what = Path(output), "output"
    else:
        out, what = (FIGURES if cfg == PAPER else BUILD / run_name(cfg) / "figures"), ""
    out = (out if out.is_absolute() else ROOT / out).resolve()
    if what and out == FIGURES.resolve() and cfg != PAPER:
        raise ConfigError(f"{what}: {out.relative_to(ROOT)} holds the committed figures; only the "
                          "paper's configuration (params/paper.yaml) may write there")
    out.mkdir(parents=True, exist_ok=True)
    _OUTPUT[:] = [out]
    return out


def figures_dir() -> Path:
    """The folder chosen by :func:`output_for`; before it, ``$PRLIB_OUTPUT`` or
    ``build/session/figures`` (never the committed figures)."""
    if _OUTPUT:
        return _OUTPUT[0]
    p = Path(os.environ.get("PRLIB_OUTPUT", BUILD / "session" / "figures"))
    p.mkdir(parents=True, exist_ok=True)
    return p


def cache_dir() -> Path:
    """Folder of cached experiment results (``$PRLIB_CACHE`` or ``cache/``)."""
    p = Path(os.environ.get("PRLIB_CACHE", ROOT / "cache"))
    p.mkdir(parents=True, exist_ok=True)
    return p


def figure_path(name: str) -> Path:
    return figures_dir() / name
