"""Timers for ``benchmarks/profile_reproduce.py``, loaded by every Python process whose
PYTHONPATH starts with this folder and whose environment sets ``PRLIB_PROFILE`` (a
folder): ``make reproduce`` and each notebook's kernel.

Each process writes ``$PRLIB_PROFILE/<pid>.json``: its start and end (wall clock), its
CPU time, and the seconds spent, exclusive of nested timers, per category and per the
experiment being computed around them:

* ``compile``    numba compiling a function (per function, in ``compile``);
* ``cache load`` numba loading a compiled function from its cache (per function);
* ``engine``     the kernels running (prlib.exploration.in_parallel, or the drivers);
* ``judging``    the claims modules' functions (statistics and verdicts);
* ``plotting``   the plots modules' functions and matplotlib drawing a figure;
* ``experiment`` an experiment's own Python around the above (prlib's experiments);
* ``notebook``   in ``make reproduce``'s process: each notebook's execution (per notebook,
  timed around ``papermill.execute_notebook``).

Nothing here changes what runs: the timers wrap functions and return their results.
"""
import atexit
import functools
import importlib.abc
import importlib.machinery
import json
import os
import sys
import threading
import time

_OUT = os.environ.get("PRLIB_PROFILE")
_T0 = time.time()
_local = threading.local()
_lock = threading.Lock()
_totals = {}       # (category, experiment label) -> seconds, exclusive
_functions = {}    # (category, function name) -> [seconds, calls], compile and cache load
_windows = []      # [label, start, end]: notebooks executed by this process
_pooled = [0.0]    # compile and cache-load seconds on the engine's pool threads, so far


def _stack():
    s = getattr(_local, "stack", None)
    if s is None:
        s = _local.stack = []
    return s


def _label():
    for cat, label, *_ in reversed(_stack()):
        if cat == "experiment":
            return label
    return ""


class _Timer:
    """A timed frame; its time, minus its children's, goes to (category, experiment)."""

    def __init__(self, category, label="", function=None):
        self.frame = [category, label, 0.0]
        self.function = function

    def __enter__(self):
        self.t0 = time.perf_counter()
        self.pooled0 = _pooled[0]
        _stack().append(self.frame)

    def __exit__(self, *exc):
        dt = time.perf_counter() - self.t0
        stack = _stack()
        stack.pop()
        cat = self.frame[0]
        if stack:
            stack[-1][2] += dt
        elif cat in ("compile", "cache load") and threading.current_thread() is not threading.main_thread():
            with _lock:
                _pooled[0] += dt  # a kernel compiled by a pool thread, which the engine frame waited for
        if cat == "engine":
            self.frame[2] += _pooled[0] - self.pooled0  # counted as compile, not as engine
        with _lock:
            key = (cat, self.frame[1] if cat == "experiment" else _label())
            _totals[key] = _totals.get(key, 0.0) + dt - self.frame[2]
            if self.function:
                f = _functions.setdefault((cat, self.function), [0.0, 0])
                f[0] += dt - self.frame[2]
                f[1] += 1


def _timed(category, fn, label=None):
    if getattr(fn, "_prlib_profiled", False):
        return fn

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with _Timer(category, label or ""):
            return fn(*args, **kwargs)

    wrapper._prlib_profiled = True
    return wrapper


def _wrap_module_functions(module, category):
    for name, obj in list(vars(module).items()):
        if callable(obj) and getattr(obj, "__module__", None) == module.__name__ \
                and type(obj).__name__ == "function":
            setattr(module, name, _timed(category, obj))


# ---------------------------------------------------------------- numba
def _patch_numba():
    from numba.core import caching, event

    class Compile(event.Listener):
        def on_start(self, ev):
            name = ev.data["dispatcher"].py_func.__qualname__
            t = _Timer("compile", function=name)
            ev.data["_prlib_timer"] = t
            t.__enter__()

        def on_end(self, ev):
            ev.data["_prlib_timer"].__exit__()

    event.register("numba:compile", Compile())
    load = caching.Cache.load_overload

    def load_overload(self, sig, target_context):
        with _Timer("cache load", function=self._py_func.__qualname__):
            return load(self, sig, target_context)

    caching.Cache.load_overload = load_overload


# ---------------------------------------------------------------- prlib, matplotlib
def _patch(name, module):
    parts = name.split(".")
    if name == "numba.core.caching":
        _patch_numba()
    elif name == "prlib.exploration":
        if hasattr(module, "in_parallel"):  # the drivers over a thread pool: time the whole call
            module.in_parallel = _timed("engine", module.in_parallel)
        else:  # the drivers called directly (parallel kernels)
            for k in ("learn_runs", "prq_runs"):
                setattr(module.kernels, k, _timed("engine", getattr(module.kernels, k)))
    elif parts[-2:] == ["experiments", "base"]:
        call = module.Experiment.__call__

        def __call__(self, cfg, *args, **kwargs):
            with _Timer("experiment", self.name):
                return call(self, cfg, *args, **kwargs)

        module.Experiment.__call__ = __call__
    elif parts[0] == "prlib" and "claims" in parts[1:]:
        _wrap_module_functions(module, "judging")
    elif parts[0] == "prlib" and "plots" in parts[1:]:
        _wrap_module_functions(module, "plotting")
    elif name == "matplotlib.backend_bases":
        module.FigureCanvasBase.print_figure = _timed("plotting", module.FigureCanvasBase.print_figure)
    elif name == "papermill":
        # Each notebook's execution, timed where make reproduce calls papermill: reproduce
        # itself runs as __main__ (python -m), which no import hook sees.
        execute = module.execute_notebook

        def execute_notebook(input_path, *args, **kwargs):
            label = os.path.basename(str(input_path))
            t0 = time.time()
            with _Timer("notebook", label):
                try:
                    return execute(input_path, *args, **kwargs)
                finally:
                    with _lock:
                        _windows.append([label, t0, time.time()])

        module.execute_notebook = execute_notebook


_WATCH = ("numba.core.caching", "prlib.", "matplotlib.backend_bases", "papermill")


class _Finder(importlib.abc.MetaPathFinder):
    """Patches a watched module right after it has run, before any importer sees it."""

    def find_spec(self, name, path, target=None):
        if not (name == "prlib.exploration" or name.startswith(_WATCH)):
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None:
            return spec
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            _patch(name, module)

        spec.loader.exec_module = exec_module
        return spec


def _write():
    cpu = os.times()
    data = {"pid": os.getpid(), "argv": sys.argv, "start": _T0, "end": time.time(),
            "cpu": cpu.user + cpu.system,
            "totals": [[c, lab, s] for (c, lab), s in _totals.items()],
            "functions": [[c, f, s, n] for (c, f), (s, n) in _functions.items()],
            "notebooks": _windows}
    path = os.path.join(_OUT, f"{os.getpid()}.json")
    with open(path + ".tmp", "w") as f:
        json.dump(data, f)
    os.replace(path + ".tmp", path)


if _OUT:
    os.makedirs(_OUT, exist_ok=True)
    sys.meta_path.insert(0, _Finder())
    atexit.register(_write)
