"""prlib.paper.sweep: results in grid order, the same on 1 core, 2 cores and Dask."""
import time

import numpy as np
import pytest

from prlib.paper.config import QParams
from prlib.exploration import q_learning
from prlib.paper.sweep import grid, seed_of, sweep


def _draws(delta, nu, seed):
    """A stand-in experiment: random numbers seeded by its own parameters."""
    rng = np.random.default_rng(seed_of({"delta": delta, "nu": nu, "seed": seed}))
    return rng.normal(size=4)


def _engine(task, seed):
    """The real kernels, tiny budget, one thread per call."""
    res = q_learning(task, "egreedy", runs=2, seed=seed, q=QParams(episodes=30), n_threads=1)
    return res.gains, res.steps


def _slow_first(i):
    time.sleep(0.05 * (3 - i))  # the first calls finish last
    return i


def test_grid_is_the_cartesian_product_last_axis_fastest():
    g = grid(delta=[0.1, 0.2], seed=[0, 1, 2])
    assert len(g) == 6
    assert g[0] == {"delta": 0.1, "seed": 0} and g[1] == {"delta": 0.1, "seed": 1}
    assert g[3] == {"delta": 0.2, "seed": 0}


def test_seed_of_depends_on_the_parameters_only():
    a = seed_of({"delta": 0.1, "seed": 3})
    assert a == seed_of({"seed": 3, "delta": 0.1})  # key order does not matter
    assert a != seed_of({"delta": 0.1, "seed": 4})
    assert a != seed_of({"delta": 0.1, "seed": 3}, root=1)
    assert 0 <= a < 2**63


def test_results_identical_on_one_and_two_jobs():
    params = grid(delta=[0.0, 0.5], nu=[0.9, 0.95], seed=range(3))
    direct = [_draws(**p) for p in params]
    one = sweep(_draws, params, n_jobs=1)
    two = sweep(_draws, params, n_jobs=2)
    for d, a, b in zip(direct, one, two, strict=True):
        assert np.array_equal(d, a) and np.array_equal(d, b)
    # distinct parameters really give distinct draws (the check above is not vacuous)
    assert len({tuple(r) for r in one}) == len(params)


def test_engine_sweep_identical_on_one_and_two_jobs():
    params = grid(task=["omega1", "omega2"], seed=[0, 1])
    direct = [_engine(**p) for p in params]
    two = sweep(_engine, params, n_jobs=2)
    for (g0, s0), (g2, s2) in zip(direct, two, strict=True):
        assert np.array_equal(g0, g2) and np.array_equal(s0, s2)


def test_results_come_back_in_grid_order():
    assert sweep(_slow_first, grid(i=range(4)), n_jobs=4, backend="threading") == [0, 1, 2, 3]


def test_empty_grid_and_bad_input():
    assert sweep(_draws, []) == []
    with pytest.raises(ValueError, match="func"):
        sweep(42, [{}])
    with pytest.raises(ValueError, match="grid"):
        sweep(_draws, {"delta": 0.1})
    with pytest.raises(ValueError, match="grid"):
        sweep(_draws, [(0.1, 0.9, 0)])
    with pytest.raises(ValueError, match="n_jobs"):
        sweep(_draws, [{"delta": 0, "nu": 0, "seed": 0}], n_jobs=0)
    with pytest.raises(ValueError, match="delta"):
        grid(delta=0.1)
    with pytest.raises(ValueError, match="seed"):
        grid(delta=[0.1], seed=[])


def test_dask_backend_gives_the_same_results():
    try:
        import joblib
        from dask.distributed import Client
    except ImportError as exc:  # dask is optional for prlib
        pytest.skip(f"dask.distributed does not import: {exc}")
    import numba

    params = grid(task=["omega1", "omega2"], seed=[0, 1])
    direct = [_engine(**p) for p in params]
    # Dask's in-process workers are threads; numba's workqueue layer is not
    # thread-safe, so run one call at a time there.
    layer_safe = _kernels_ran() and numba.threading_layer() in ("omp", "tbb")
    drawn = grid(delta=[0.0, 0.5], nu=[0.9], seed=range(3))
    with Client(processes=False, n_workers=1, threads_per_worker=2 if layer_safe else 1,
                dashboard_address=None) as client:
        assert client.status == "running"
        with joblib.parallel_backend("dask"):
            got = sweep(_engine, params)
            got_draws = sweep(_draws, drawn)
    for (g0, s0), (g1, s1) in zip(direct, got, strict=True):
        assert np.array_equal(g0, g1) and np.array_equal(s0, s1)
    for p, r in zip(drawn, got_draws, strict=True):
        assert np.array_equal(_draws(**p), r)


def _kernels_ran() -> bool:
    import numba

    try:
        numba.threading_layer()
        return True
    except ValueError:  # no parallel kernel launched yet in this process
        return False
