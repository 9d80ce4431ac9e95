"""Sweeps of many parameter sets (e.g. delta x seeds x nu) through joblib.

:func:`sweep` calls ``func(**params)`` for every ``params`` of a grid and
returns the results in grid order.  The calls are independent and each one
is seeded by its own parameters (a ``seed`` entry, or :func:`seed_of`), never
by the worker that runs it, so the results are the same on 1 core, 2 cores or
a cluster.

Locally the calls run on joblib's default backend (loky processes), on all
cores unless ``n_jobs`` says otherwise.  The same code runs on a Dask
cluster unchanged, through joblib's Dask backend::

    import joblib
    from dask.distributed import Client
    from prlib.paper.config import ReuseParams
    from prlib.exploration import q_learning
    from prlib.reuse import reuse_gain
    from prlib.paper.sweep import grid, sweep

    pi = q_learning("omega", runs=1, seed=1).policies()[0]      # a past policy
    params = grid(past_policy=[pi], task=["omega1", "omega2"],
                  reuse=[ReuseParams(nu=0.9), ReuseParams(nu=0.95)],
                  seed=range(10), n_threads=[1])               # 40 calls
    client = Client(processes=False, n_workers=1, threads_per_worker=2)
    # or Client("tcp://scheduler:8786") for a real cluster
    with joblib.parallel_backend("dask"):
        W = sweep(reuse_gain, params)      # [(mean W, s.e.), ...] in grid order
    client.close()

(or ``sweep(..., backend="dask")`` with a client running).  Ray works the
same way with ``ray.util.joblib.register_ray()`` and ``backend="ray"``.

The sweep is the parallel level: give each call one kernel thread
(``n_threads=1``), so workers do not compete for the same cores.
"""
from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..checks import PrlibError

__all__ = ["grid", "seed_of", "sweep", "sweep_unordered"]


def grid(**axes: Sequence) -> list[dict]:
    """The Cartesian product of the axes as a list of parameter dicts, the
    last axis varying fastest: ``grid(delta=[0.1, 0.2], seed=[0, 1])``."""
    for name, values in axes.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise PrlibError(f"{name}: expected a sequence of values, got {values!r}")
    names = list(axes)
    values = [list(axes[n]) for n in names]
    for n, v in zip(names, values):
        if not v:
            raise PrlibError(f"{n}: an axis of the grid needs at least one value")
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


def seed_of(params: Mapping, root: int = 0) -> int:
    """A 63-bit seed that depends only on ``params`` (and ``root``): the
    SHA-256 of their sorted JSON.  Use it when a call has no seed of its own."""
    if not isinstance(params, Mapping):
        raise PrlibError(f"params: expected a mapping of parameter: value, got {type(params).__name__}")
    blob = json.dumps({"root": int(root), "params": params}, sort_keys=True, default=_plain)
    return int.from_bytes(hashlib.sha256(blob.encode()).digest()[:8], "little") >> 1


def _plain(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    # repr() could hold a memory address, and so differ between workers
    raise TypeError(f"seed_of: cannot derive a seed from a {type(o).__name__}; pass numbers, "
                    "strings, lists, dicts or numpy arrays, or give the call its own seed")


def sweep(func: Callable, grid: Sequence[Mapping], n_jobs: int | None = None,
          backend: str | None = None, verbose: int = 0) -> list:
    """``[func(**p) for p in grid]``, computed in parallel with joblib.

    ``n_jobs``: workers (None: the enclosing ``joblib.parallel_config`` /
    ``parallel_backend`` setting, else all cores; 1: in this process, no
    workers).  ``backend``: a joblib backend name ("loky", "threading",
    "dask", ...; None: the active one).  Results come back in grid order.
    """
    return list(_parallel(func, grid, n_jobs, backend, verbose, "list"))


def sweep_unordered(func: Callable, grid: Sequence[Mapping], n_jobs: int | None = None,
                    backend: str | None = None, verbose: int = 0):
    """The results of :func:`sweep` as a generator, each as soon as its call returns
    (in whatever order the calls finish): for long sweeps that save each result at
    once.  A result that must be matched to its parameters should carry them."""
    yield from _parallel(func, grid, n_jobs, backend, verbose, "generator_unordered")


def _parallel(func, grid, n_jobs, backend, verbose, return_as):
    from joblib import Parallel, delayed
    from joblib.parallel import get_active_backend

    if not callable(func):
        raise PrlibError(f"func: expected a callable, got {func!r}")
    if isinstance(grid, Mapping) or not isinstance(grid, Sequence):
        raise PrlibError("grid: expected a list of parameter dicts (see prlib.paper.sweep.grid)")
    for i, p in enumerate(grid):
        if not isinstance(p, Mapping):
            raise PrlibError(f"grid: entry {i} is a {type(p).__name__}, expected a dict of parameters")
    if n_jobs is not None:
        if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0:
            raise PrlibError(f"n_jobs: expected a non-zero integer (or None), got {n_jobs!r}")
    if backend is not None and not isinstance(backend, str):
        raise PrlibError(f"backend: expected a joblib backend name, got {backend!r}")
    if not grid:
        return iter(())
    if n_jobs is None and backend is None and get_active_backend()[1] is None:
        n_jobs = -1  # both cores by default
    elif n_jobs is None and backend is not None:
        n_jobs = -1  # every worker of the named backend
    return Parallel(n_jobs=n_jobs, backend=backend, verbose=verbose, return_as=return_as)(
        delayed(func)(**p) for p in grid)
