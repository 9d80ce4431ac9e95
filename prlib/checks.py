"""The one validation layer: every bad input gets a :class:`PrlibError`, one line that
names the parameter, what was given and what is allowed.

Hand-written rather than a validation library (pydantic, say): the sections are
frozen dataclasses whose fields already carry their kind and range
(:mod:`prlib.paper.config`), most inputs are numpy arrays (shapes, dtypes, finiteness),
which such libraries do not check, and their messages span several lines.
"""
from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np


class PrlibError(ValueError):
    """A bad input refused by prlib; its message is one line (newlines become spaces)."""

    def __init__(self, message):
        super().__init__(" ".join(str(message).split()))


def show(value, width: int = 60) -> str:
    """A short one-line description of ``value`` for an error message."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    try:
        text = repr(value)
    except Exception:  # a broken __repr__ must not hide the real error
        text = f"a {type(value).__name__}"
    text = " ".join(text.split())
    return text if len(text) <= width else text[:width - 3] + "..."


def check_int(name: str, value, low: int, high: int | None = None) -> int:
    """``value`` as an int in [low, high], or a PrlibError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise PrlibError(f"{name}: expected an integer, got {show(value)}")
    value = int(value)
    if value < low or (high is not None and value > high):
        rng = f"[{low}, {high}]" if high is not None else f">= {low}"
        raise PrlibError(f"{name}: must be an integer {rng}, got {value}")
    return value


def check_float(name: str, value, low: float | None = None, high: float | None = None,
                low_open: bool = False, high_open: bool = False) -> float:
    """``value`` as a finite float in the interval, or a PrlibError naming ``name``."""
    if isinstance(value, (bool, str, bytes)):
        raise PrlibError(f"{name}: expected a number, got {show(value)}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise PrlibError(f"{name}: expected a number, got {show(value)}") from None
    bad = not np.isfinite(v)
    if low is not None:
        bad |= v <= low if low_open else v < low
    if high is not None:
        bad |= v >= high if high_open else v > high
    if bad:
        lo = "-inf" if low is None else f"{low}"
        hi = "inf" if high is None else f"{high}"
        interval = (f"{'(' if low_open or low is None else '['}{lo}, "
                    f"{hi}{')' if high_open or high is None else ']'}")
        raise PrlibError(f"{name}: must be in {interval}, got {show(value)}")
    return v


def check_choice(name: str, value, allowed) -> str:
    """``value`` if it is one of ``allowed``, or a PrlibError listing them."""
    if not isinstance(value, (str, int, float)) or isinstance(value, bool) or value not in allowed:
        raise PrlibError(f"{name}: must be one of {', '.join(repr(a) for a in allowed)}, "
                         f"got {show(value)}")
    return value


def check_delta(value, name: str = "delta") -> float:
    """A similarity threshold delta in [0, 1] (Definition 6)."""
    return check_float(name, value, 0.0, 1.0)


def check_str(name: str, value) -> str:
    """``value`` if it is a str."""
    if not isinstance(value, str):
        raise PrlibError(f"{name}: expected a str, got {show(value)}")
    return value


# ------------------------------------------------------------------ arrays
def check_array(name: str, value, shape: tuple | None = None, finite: bool = True) -> np.ndarray:
    """``value`` as a float64 array (of ``shape`` if given; finite if ``finite``)."""
    if value is None or isinstance(value, (str, bytes, Mapping)):
        raise PrlibError(f"{name}: expected an array of numbers, got {show(value)}")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise PrlibError(f"{name}: expected an array of numbers, got {show(value)}") from None
    if shape is not None and a.shape != tuple(shape):
        raise PrlibError(f"{name}: expected shape {tuple(shape)}, got {a.shape}")
    if finite and not np.isfinite(a).all():
        raise PrlibError(f"{name}: values must be finite (no NaN or inf)")
    return a


def check_integers(name: str, value, low: int | None = None, high: int | None = None,
                   dtype=np.int64) -> np.ndarray:
    """``value`` as an array of integers in [low, high] (integer-valued floats are
    accepted; 42.5, NaN, bools and strings are not), C-contiguous, of ``dtype``."""
    if value is None or isinstance(value, (str, bytes, Mapping)):
        raise PrlibError(f"{name}: expected integers, got {show(value)}")
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        raise PrlibError(f"{name}: expected integers, got {show(value)}") from None
    if a.dtype.kind == "f" and not isinstance(value, np.ndarray) and _all_ints(a.size, value):
        a = np.asarray(value, dtype=object)  # numpy made floats of ints beyond int64: convert them exactly
    if a.dtype.kind == "O" and a.size:  # Python ints too large for int64, mixed types ...
        try:
            a = np.asarray(value, dtype=np.float64 if dtype == np.float64 else dtype)
        except (TypeError, ValueError, OverflowError):
            raise PrlibError(f"{name}: expected integers that fit in {np.dtype(dtype).name}, "
                             f"got {show(value)}") from None
    if a.size == 0:
        return np.zeros(a.shape, dtype)
    if a.dtype.kind == "f":
        if not np.isfinite(a).all() or not (a == np.round(a)).all():
            bad = a[~(np.isfinite(a) & (a == np.round(a)))].ravel()[0]
            raise PrlibError(f"{name}: expected integers, got {float(bad)!r}")
    elif a.dtype.kind not in "iu":
        raise PrlibError(f"{name}: expected integers, got {show(value)}")
    info = np.iinfo(dtype)
    lo = info.min if low is None else max(low, info.min)
    hi = info.max if high is None else min(high, info.max)
    if a.min() < lo or a.max() > hi:
        bad = a[(a < lo) | (a > hi)].ravel()[0]
        raise PrlibError(f"{name}: must be integers in [{lo}, {hi}], got {bad}")
    return np.ascontiguousarray(a, dtype=dtype)


def _all_ints(size: int, value) -> bool:
    """Whether every element of ``value`` (of ``size`` elements) is an int (not a bool)."""
    items = np.asarray(value, dtype=object).ravel()
    return size > 0 and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in items)


def check_model(name: str, P, shape: tuple) -> np.ndarray:
    """A transition model P[s, a, s'] of ``shape``: finite probabilities, each P[s, a] summing to 1."""
    P = check_array(name, P, shape)
    if (P < 0).any() or (P > 1).any() or not np.allclose(P.sum(axis=-1), 1.0, rtol=0, atol=1e-6):
        raise PrlibError(f"{name}: each P[s, a, :] must be a probability distribution "
                         "(values in [0, 1] summing to 1)")
    return P


def check_seeds(name: str, seeds, n: int | None = None) -> np.ndarray:
    """Run seeds as a flat uint64 array (integers in [0, 2**64 - 1]); ``n`` of them if given."""
    a = check_integers(name, seeds, 0, 2**64 - 1, dtype=np.uint64).reshape(-1)
    if n is not None and len(a) != n:
        raise PrlibError(f"{name}: expected {n} seeds (one per run), got {len(a)}")
    return a


# ------------------------------------------------------------------ memory
def _physical_memory() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 2**30


#: The most memory the arrays of one call may take: half of this machine's memory.
MEMORY_LIMIT = _physical_memory() // 2


def _size(nbytes: int) -> str:
    for unit, k in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if nbytes >= k:
            return f"{nbytes / k:.3g} {unit}"
    return f"{nbytes} bytes"


def check_memory(what: str, nbytes: int) -> None:
    """Refuse, before allocating anything, a call whose arrays would take more than
    :data:`MEMORY_LIMIT`; ``what`` names the parameters that set the size."""
    if nbytes > MEMORY_LIMIT:
        raise PrlibError(f"{what}: would need {_size(nbytes)} of memory; at most {_size(MEMORY_LIMIT)} "
                         f"(half of this machine's) is allowed")
