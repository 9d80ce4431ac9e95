"""Result containers, seeds, and safe ``.npz``/JSON files.

Every array result is a plain ``numpy`` array (runs x episodes ...).  Files
are written atomically (temporary file, then rename) and read with
``allow_pickle=False``; each file records the package version and the
parameters that produced it, and :func:`load_npz` refuses a file whose
version or parameters differ from the ones asked for.
"""
from __future__ import annotations

import json
import os
import tempfile
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .checks import PrlibError, check_array, check_float, check_int, check_memory

FORMAT = "prlib-npz-1"


# ---------------------------------------------------------------- seeds
def run_seeds(root: int, runs: int, *key: int) -> np.ndarray:
    """One 64-bit seed per run, derived from ``root`` (and an optional key
    such as (execution, task)) with ``numpy.random.SeedSequence``: the seeds of
    the library functions that take an int ``seed``.  (The paper's experiments
    use named streams instead, :mod:`prlib.streams`.)"""
    root = check_int("seed", root, 0)
    runs = check_int("runs", runs, 1)
    check_memory(f"runs={runs}", runs * 400)  # numpy's SeedSequence children, before spawning them
    ss = np.random.SeedSequence(entropy=root, spawn_key=tuple(int(k) for k in key))
    return np.array([c.generate_state(1, np.uint64)[0] for c in ss.spawn(runs)],
                    dtype=np.uint64)


# ---------------------------------------------------------------- results
@dataclass
class LearningResult:
    """Per-episode results of many learning runs.

    ``gains[r, k]`` is the discounted gain of episode k of run r (Eq. 1's
    inner sum, first action at h = 0), ``steps[r, k]`` its length and
    ``Q[r]`` the final action-value table (states x actions).
    """

    gains: np.ndarray
    steps: np.ndarray
    Q: np.ndarray
    params: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)  # algorithm-specific arrays

    @property
    def runs(self) -> int:
        return self.gains.shape[0]

    @property
    def episodes(self) -> int:
        return self.gains.shape[1]

    @property
    def W(self) -> np.ndarray:
        """The gain of each run, W = (1/K) sum_k gains (Eq. 1)."""
        return self.gains.mean(axis=1)

    def policies(self, ties: str = "first", seeds=None) -> np.ndarray:
        """The greedy policy of each run's Q (runs x states, int8); ties as :func:`greedy_policy`."""
        return greedy_policy(self.Q, ties, seeds)


#: Spawn key of the tie-breaking generator of :func:`greedy_policy` (ASCII "ties").
_TIES = 0x74696573


def greedy_policy(Q: np.ndarray, ties: str = "first", seeds=None) -> np.ndarray:
    """arg max_a Q(s, a) over the last axis, as int8 (the ``policy_ties`` reading):
    ``first`` takes the first tied action (N, E, S, W order); ``random`` one of the
    tied actions uniformly, drawn for run r (leading axis of ``Q``; a 2-D ``Q`` is one
    run) from a numpy generator seeded by ``seeds[r]`` and a fixed key, so the draw
    depends on the run's seed only.  Ties are exact equalities (no tolerance)."""
    Q = np.asarray(Q)
    if ties == "first":
        return np.argmax(Q, axis=-1).astype(np.int8)
    if ties != "random":
        raise ValueError(f"ties: must be one of first, random, got {ties!r}")
    one = Q.ndim == 2
    Qr = Q[None] if one else Q
    seeds = np.asarray(seeds, dtype=np.uint64).reshape(-1) if seeds is not None else None
    if seeds is None or len(seeds) != len(Qr):
        raise ValueError(f"seeds: random ties need one seed per run ({len(Qr)}), got "
                         f"{None if seeds is None else len(seeds)}")
    out = np.empty(Qr.shape[:-1], np.int8)
    for r in range(len(Qr)):
        key = np.random.default_rng([int(seeds[r]), _TIES]).random(Qr[r].shape)
        tied = Qr[r] == Qr[r].max(axis=-1, keepdims=True)
        out[r] = np.argmax(np.where(tied, key, -1.0), axis=-1)
    return out[0] if one else out


def end_window(K: int, fraction: float = 0.1) -> tuple[int, int]:
    """"The end of learning": the last ``fraction`` of K episodes (200 of K = 2000),
    as (first, stop) episode indices."""
    K = check_int("K", K, 1)
    fraction = check_float("fraction", fraction, 0.0, 1.0)
    n = max(1, int(round(fraction * K)))
    return K - n, K


def running_average(gains: np.ndarray) -> np.ndarray:
    """Eq. 1's average gain up to each episode along the last axis: entry k is
    (1 / (k + 1)) sum_{j <= k} gains[..., j] (the ``running`` reading of ``curve``)."""
    g = np.asarray(gains, dtype=float)
    return np.cumsum(g, axis=-1) / np.arange(1, g.shape[-1] + 1)


def curve_value(gains: np.ndarray, first: int, stop: int, curve: str = "window") -> np.ndarray:
    """A learning curve's "average gain" read at episode ``stop`` (the ``curve`` reading):
    ``window`` the mean over episodes ``first .. stop - 1`` (e.g. 400, 500: episodes
    401-500); ``running`` Eq. 1's average over every episode up to ``stop`` (``first``
    unused).  ``gains`` has episodes on its last axis; the result drops that axis."""
    g = np.asarray(gains, dtype=float)
    K = g.shape[-1]
    stop = check_int("stop", stop, 1, K)
    if curve == "window":
        first = check_int("first", first, 0, stop - 1)
        return g[..., first:stop].mean(axis=-1)
    if curve == "running":
        return g[..., :stop].mean(axis=-1)
    raise ValueError(f"curve: must be one of window, running, got {curve!r}")


def delta_index(deltas, delta: float) -> int:
    """The position of ``delta`` in ``deltas`` (a ValueError naming both if absent)."""
    hit = np.nonzero(np.isclose(check_array("deltas", deltas), check_float("delta", delta)))[0]
    if not len(hit):
        raise PrlibError(f"delta: {delta} is not one of this run's deltas {np.asarray(deltas).tolist()}")
    return int(hit[0])


def name_index(kind: str, names, name: str) -> int:
    """The position of ``name`` among a result's ``names`` (strategies, libraries, rules ...);
    a one-line error naming ``kind`` and the names there are if absent."""
    names = [str(n) for n in names]
    if name not in names:
        raise PrlibError(f"{kind}: must be one of {', '.join(names)}, got {name!r}")
    return names.index(name)


def smooth(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis (shorter at the start)."""
    window = check_int("window", window, 1)
    x = check_array("x", x, finite=False)
    if x.ndim == 0:
        raise PrlibError("x: expected an array with episodes on its last axis, got a number")
    if window == 1:
        return np.asarray(x, dtype=float)
    c = np.cumsum(np.asarray(x, dtype=float), axis=-1)
    out = c.copy()
    out[..., window:] = c[..., window:] - c[..., :-window]
    n = np.minimum(np.arange(1, x.shape[-1] + 1), window)
    return out / n


def mean_std(x: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Mean and (population) standard deviation over ``axis``."""
    return x.mean(axis=axis), x.std(axis=axis)


def mean_ci(x: np.ndarray, axis: int = 0, level: float = 0.95):
    """Mean and the half-width of a normal confidence interval of the mean."""
    from statistics import NormalDist

    z = NormalDist().inv_cdf(0.5 + level / 2)
    n = x.shape[axis]
    return x.mean(axis=axis), z * x.std(axis=axis, ddof=1) / np.sqrt(n)


# ---------------------------------------------------------------- files
def _atomic_write(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _path(path) -> Path:
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bytes):
        raise PrlibError(f"path: expected a file name, got {path!r}"[:200])
    return Path(path)


def save_npz(path: str | Path, arrays: dict, params: dict) -> Path:
    """Write arrays and their parameters to ``path`` atomically."""
    path = _path(path)
    meta = _canonical({"format": FORMAT, "version": __version__, "params": params})
    payload = {k: np.asarray(v) for k, v in arrays.items()}
    if "__meta__" in payload:
        raise PrlibError("arrays: the name '__meta__' is reserved")
    payload["__meta__"] = np.array(meta)
    _atomic_write(path, lambda f: np.savez(f, **payload))
    return path


class ResultFileError(PrlibError):
    """A result file that cannot be used: corrupt, foreign, or from other parameters."""


def load_npz(path: str | Path, params: dict | None = None) -> tuple[dict, dict]:
    """Read a file written by :func:`save_npz`; returns (arrays, params).

    Raises :class:`ResultFileError` if the file is unreadable, was written by
    another prlib version, or (when ``params`` is given) by other parameters.
    """
    path = _path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(str(arrays.pop("__meta__")))
    except FileNotFoundError:
        raise ResultFileError(f"{path}: no such file") from None
    except Exception as exc:  # zipfile, json, KeyError ...
        raise ResultFileError(f"{path}: not a readable prlib result file ({exc})") from exc
    if meta.get("format") != FORMAT or meta.get("version") != __version__:
        raise ResultFileError(
            f"{path}: written by prlib {meta.get('version')!r} (format {meta.get('format')!r}); "
            f"this is prlib {__version__!r} ({FORMAT}); recompute it"
        )
    stored = meta.get("params", {})
    if params is not None:
        want = json.loads(_canonical(params))
        if stored != want:
            diff = sorted(k for k in set(stored) | set(want) if stored.get(k) != want.get(k))
            raise ResultFileError(f"{path}: computed with other parameters (differ in: {', '.join(diff)})")
    return arrays, stored


def _canonical(params) -> str:
    """Parameters as canonical JSON: numpy scalars and arrays as plain numbers
    and lists, keys sorted; anything else not JSON raises a ValueError (a
    ``str()`` fallback could truncate arrays or hide memory addresses)."""
    try:
        return json.dumps(params, sort_keys=True, default=_json_default, allow_nan=True)
    except TypeError as exc:
        raise PrlibError(f"params: {exc}; pass numbers, strings, lists or dicts") from None


def _nan_to_none(o):
    if isinstance(o, float) and not np.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _nan_to_none(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_nan_to_none(v) for v in o]
    return o


def save_json(path: str | Path, obj) -> Path:
    """Write ``obj`` as JSON atomically; NaN and infinities become null (valid JSON)."""
    path = _path(path)
    try:
        plain = json.loads(json.dumps(obj, default=_json_default))
    except (TypeError, ValueError) as exc:
        raise PrlibError(f"obj: {exc}; pass numbers, strings, lists or dicts") from None
    text = json.dumps(_nan_to_none(plain), indent=2, sort_keys=False, allow_nan=False) + "\n"
    _atomic_write(path, lambda f: f.write(text.encode()))
    return path


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


class Result:
    """Base of the typed results: dataclasses of arrays, strings and numbers, saved as ``.npz``."""

    def arrays(self) -> dict:
        return {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_arrays(cls, a: dict):
        kw = {}
        for f in dataclasses.fields(cls):
            if f.name not in a:
                raise ResultFileError(f"{cls.__name__}: the cached file has no {f.name!r}")
            v = a[f.name]
            kw[f.name] = v.item() if v.ndim == 0 else v
        return cls(**kw)
