"""Progress bars for long work: tqdm, silent under CI and when not on a terminal
or notebook (papermill's log mode), or when ``PRLIB_PROGRESS=0``."""
from __future__ import annotations

import os
import sys


def enabled() -> bool:
    if os.environ.get("PRLIB_PROGRESS") is not None:
        return os.environ["PRLIB_PROGRESS"] not in ("0", "", "false")
    if os.environ.get("CI", "").lower() in ("1", "true"):
        return False
    if "ipykernel" in sys.modules:
        return "PAPERMILL_EXECUTION" not in os.environ
    return sys.stderr.isatty()


def progress(iterable=None, desc: str = "", total: int | None = None,
             disable_below: int = 0, **kw):
    """``tqdm(iterable)`` when progress is enabled (and the work has at least
    ``disable_below`` steps), else the iterable itself, untouched."""
    n = total if total is not None else (len(iterable) if hasattr(iterable, "__len__") else None)
    if not enabled() or (n is not None and n < disable_below):
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, desc=desc, total=n, leave=False, **kw)
