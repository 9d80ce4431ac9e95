"""Where prlib reads and writes: figures, claims and the result cache.

``PRLIB_OUTPUT`` moves the figures and claims (the tests point it at a
temporary folder so they never touch the committed figures); ``PRLIB_CACHE``
moves the cache of computed experiments.
"""
from __future__ import annotations

import os
from pathlib import Path

#: The checkout holding the package (``pip install -e .``).
ROOT = Path(__file__).resolve().parent.parent


def figures_dir() -> Path:
    """Folder of the figures and of ``claims.json`` (``$PRLIB_OUTPUT`` or ``figures/``)."""
    p = Path(os.environ.get("PRLIB_OUTPUT", ROOT / "figures"))
    p.mkdir(parents=True, exist_ok=True)
    return p


def cache_dir() -> Path:
    """Folder of cached experiment results (``$PRLIB_CACHE`` or ``cache/``)."""
    p = Path(os.environ.get("PRLIB_CACHE", ROOT / "cache"))
    p.mkdir(parents=True, exist_ok=True)
    return p


def figure_path(name: str) -> Path:
    return figures_dir() / name
