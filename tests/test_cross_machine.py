"""The same numbers on every machine: every experiment gives the same bits under other
CPU-dependent code paths than this machine's own.

Two child processes compute every experiment from an empty cache (GPI's, notebook 07's,
at a small but full scale: every method, both deltas; the others at ``params/smoke.yaml``)
and hash each array of each result.  They differ in everything a CPU picks for itself:

* numpy's BLAS kernel (``OPENBLAS_CORETYPE``: Haswell or Sandybridge against Prescott,
  kernels any x86-64 CPU of their generation runs) and its thread count (2 against 1);
* numba's target (the host CPU against ``NUMBA_CPU_NAME=generic``) and its threads;
* numpy's SIMD loops, of exp, log and power among others (``NPY_DISABLE_CPU_FEATURES``:
  every dispatch target off, numpy's baseline alone, as on a CPU without AVX2 or AVX-512).

Not varied: glibc's libm, which numba's ``np.exp`` calls (the softmax of Eq. 4, Boltzmann).
glibc runs its FMA variant of exp on every x86-64 CPU with AVX2 and FMA (Intel since 2013,
AMD since 2015); on an older one (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA``) PRQ's
probabilities ``P_trace`` differ in their last bit, though no choice changed at this scale.

Each child also reports what it ran (threadpoolctl's BLAS architecture, numba's CPU
name, numpy's features) and the bits of a few calls that do depend on the machine (an
``np.linalg.inv``, ``np.exp``): the test first checks that the two children
really ran different code, then that every result is identical, bit for bit.  GPI's
successor representation is solved by prlib.kernels without BLAS; on ``np.linalg.inv``
this test would fail.
"""
from __future__ import annotations

import hashlib
import json
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
#: notebook 07's experiment at a scale that runs in seconds but exercises all of it.
GPI_SCALE = dict(runs=2, n_tasks=15, episodes=300, gpi_held_out=4, gpi_screen_episodes=100,
                 gpi_eval_episodes=100, model_samples=100)


def _cpu_flags() -> set:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    m = re.search(r"^flags\s*:(.*)$", text, re.M)
    return set(m.group(1).split()) if m else set()


def _digest(a) -> str:
    a = np.ascontiguousarray(a)
    return hashlib.sha256(str((a.dtype.str, a.shape)).encode() + a.tobytes()).hexdigest()[:16]


# ------------------------------------------------------------------ the child
def child(out: str) -> None:
    """Compute every experiment from an empty cache; write what ran and the hashes."""
    import importlib
    import pkgutil

    import numba
    from threadpoolctl import threadpool_info

    import prlib.paper.experiments as experiments_pkg
    from prlib.paper import config
    from prlib.paper.experiments.base import Experiment

    found = {}
    for m in pkgutil.iter_modules(experiments_pkg.__path__):
        mod = importlib.import_module(f"prlib.paper.experiments.{m.name}")
        found.update({v.name: v for v in vars(mod).values() if isinstance(v, Experiment)})
    smoke = config.load(ROOT / "params" / "smoke.yaml")
    gpi_cfg = config.from_flat({**smoke.flat(), **GPI_SCALE})
    results, seconds = {}, {}
    for name in sorted(found):
        t0 = time.perf_counter()
        cfg = gpi_cfg if name == "beyond/gpi" else smoke
        results[name] = {k: _digest(v) for k, v in found[name](cfg).arrays().items()}
        seconds[name] = round(time.perf_counter() - t0, 2)
    blas = [i for i in threadpool_info() if i["user_api"] == "blas"]
    x = np.random.default_rng(0).uniform(-50.0, 5.0, 100000)
    A = np.eye(200) - 0.95 * np.random.default_rng(1).dirichlet(np.full(200, 0.1), 200)
    probes = {"np.linalg.inv": _digest(np.linalg.inv(A)), "np.exp": _digest(np.exp(x))}
    Path(out).write_text(json.dumps({
        "blas": [(i.get("architecture"), i["num_threads"]) for i in blas],
        "numba_cpu": numba.config.CPU_NAME or "host", "numba_threads": numba.config.NUMBA_NUM_THREADS,
        "numpy_simd": _numpy_simd(),
        "probes": probes, "results": results, "seconds": seconds}, indent=1))


# ------------------------------------------------------------------ the test
def _environments(tmp: Path) -> dict:
    flags = _cpu_flags()
    fast = "Haswell" if {"avx2", "fma"} <= flags else "Sandybridge" if "avx" in flags else None
    if fast is None:
        pytest.skip("this CPU runs no OpenBLAS kernel besides Prescott's (no AVX)")
    base = {k: v for k, v in os.environ.items()
            if not k.startswith(("OPENBLAS_", "NUMBA_CPU", "NPY_DISABLE", "GLIBC_TUNABLES",
                                 "OMP_NUM", "MKL_NUM", "NUMBA_NUM_THREADS"))}
    envs = {"host": dict(OPENBLAS_CORETYPE=fast, OPENBLAS_NUM_THREADS="2", NUMBA_NUM_THREADS="2"),
            "generic": dict(OPENBLAS_CORETYPE="Prescott", OPENBLAS_NUM_THREADS="1",
                            NUMBA_NUM_THREADS="1", NUMBA_CPU_NAME="generic",
                            NPY_DISABLE_CPU_FEATURES=" ".join(_numpy_simd()))}
    return {name: {**base, **e, "PRLIB_CACHE": str(tmp / name / "cache"),
                   "PRLIB_OUTPUT": str(tmp / name / "figures"), "PRLIB_PROGRESS": "0"}
            for name, e in envs.items()}


def _numpy_simd() -> list:
    """numpy's dispatch targets that this process runs (X86_V3, X86_V4 (AVX-512), ...)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return [t for t in __cpu_dispatch__ if __cpu_features__.get(t)]


#: Fields that measure the machine itself (seconds taken, peak memory the allocator saw, the
#: load), so differ by nature; every other field of those experiments (sizes) must still agree.
MEASURES_THE_MACHINE = {"beyond/structure/cost": ("cells_wall", "cells_cpu", "cells_mem", "tasks_wall",
                                                  "tasks_cpu", "tasks_mem", "load")}


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="OpenBLAS's x86-64 kernels")
def test_every_experiment_gives_the_same_bits_on_other_cpu_code_paths(tmp_path):
    envs = _environments(tmp_path)
    t0 = time.perf_counter()
    procs = {}
    for name, env in envs.items():  # both at once: one core each
        with open(tmp_path / f"{name}.log", "wb") as log:
            procs[name] = subprocess.Popen([sys.executable, __file__, str(tmp_path / f"{name}.json")],
                                           env=env, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    for name, p in procs.items():
        p.wait(timeout=900)
        assert p.returncode == 0, f"the {name} child failed:\n{(tmp_path / f'{name}.log').read_text()[-3000:]}"
    host, gen = (json.loads((tmp_path / f"{n}.json").read_text()) for n in ("host", "generic"))
    print(f"\ncross-machine children: {time.perf_counter() - t0:.0f} s; "
          f"host {host['seconds']}; generic {gen['seconds']}")

    # the children really ran different code: BLAS kernel, numba target, numpy SIMD
    assert host["blas"] and gen["blas"]
    assert host["blas"][0][0] != gen["blas"][0][0], (host["blas"], gen["blas"])
    assert gen["blas"][0][1] == 1 and host["blas"][0][1] == min(2, os.cpu_count() or 1)
    assert gen["numba_cpu"] == "generic" and host["numba_cpu"] == "host"
    assert host["probes"]["np.linalg.inv"] != gen["probes"]["np.linalg.inv"], \
        "the two BLAS kernels gave the same bits: the test would not see a BLAS dependence"
    assert gen["numpy_simd"] == []
    if "X86_V4" in host["numpy_simd"]:  # numpy's AVX-512 exp
        assert host["probes"]["np.exp"] != gen["probes"]["np.exp"]

    # ... and every experiment gave the same bits
    assert sorted(host["results"]) == sorted(gen["results"])
    differ = {name: [k for k in host["results"][name] if host["results"][name][k] != gen["results"][name].get(k)
                     and k not in MEASURES_THE_MACHINE.get(name, ())]
              for name in host["results"]}
    differ = {k: v for k, v in differ.items() if v}
    assert not differ, f"results that depend on the machine: {differ}"


# ------------------------------------------------------------------ no BLAS in prlib
#: numpy calls that go through BLAS/LAPACK (their bits depend on the kernel the CPU picks).
BLAS_NAMES = {"linalg", "dot", "matmul", "inner", "vdot", "tensordot", "einsum", "cov", "corrcoef"}


def _blas_calls(path: Path) -> list:
    """(line, call) of every matrix product (``@``, not a decorator) and every ``.name`` of
    :data:`BLAS_NAMES` but ``kernels.name`` in the code of ``path`` (comments and strings aside)."""
    import io
    import tokenize

    found, last = [], [None, None]  # the two code tokens before this one
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
        if tok.type == tokenize.OP and tok.string in ("@", "@="):
            if last[1] is not None and last[1].type not in (tokenize.NEWLINE, tokenize.NL,
                                                            tokenize.INDENT, tokenize.DEDENT):
                found.append((tok.start[0], tok.string))
        elif (tok.type == tokenize.NAME and tok.string in BLAS_NAMES and last[1] is not None
              and last[1].string == "." and last[0].string != "kernels"):
            found.append((tok.start[0], tok.string))
        if tok.type != tokenize.COMMENT:
            last = [last[1], tok]
    return found


def test_the_scan_finds_blas_calls(tmp_path):
    f = tmp_path / "x.py"
    f.write_text('@njit\ndef f(a, b):\n    """a @ b"""  # np.linalg.inv\n'
                 "    return a @ b + np.linalg.inv(a) + a.dot(b) + np.einsum('ij', a) + kernels.matmul(a, b)\n")
    assert [c for _, c in _blas_calls(f)] == ["@", "linalg", "dot", "einsum"]


def test_prlib_calls_no_blas():
    """Every product and solve of prlib is prlib.kernels' (matmul, solve), whose bits are the
    same on any machine; a BLAS call anywhere could feed an arg max, a tie or a threshold."""
    calls = {str(f.relative_to(ROOT)): c for f in sorted((ROOT / "prlib").rglob("*.py"))
             if (c := _blas_calls(f))}
    assert not calls, calls


def test_blas_free_solve_and_matmul():
    """kernels.solve and kernels.matmul against numpy's (BLAS) on a sparse system like the
    successor representation's: I - gamma P, P a random sparse stochastic matrix."""
    from prlib import kernels

    rng = np.random.default_rng(0)
    n = 80
    P = rng.random((n, n)) * (rng.random((n, n)) < 0.08) + np.eye(n)
    A = np.eye(n) - 0.95 * P / P.sum(axis=1, keepdims=True)
    B = rng.random((n, 5))
    A0, B0 = A.copy(), B.copy()
    X = kernels.solve(A, B)
    assert np.array_equal(A, A0) and np.array_equal(B, B0)  # inputs untouched
    assert np.abs(A @ X - B).max() < 1e-12
    assert np.allclose(X, np.linalg.solve(A, B), rtol=1e-11, atol=0)
    assert np.allclose(kernels.matmul(A, X), A @ X, rtol=1e-13, atol=1e-15)
    assert np.array_equal(kernels.matmul(np.eye(n), B), B)


if __name__ == "__main__":
    child(sys.argv[1])
