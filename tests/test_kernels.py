"""The shape of prlib.kernels: functions a reader can check against the paper.

Every kernel function takes at most :data:`MAX_PARAMETERS` parameters (the rest come in
the module's named tuples, built by name in prlib.exploration and prlib.reuse), the
named tuples are the types the kernels are compiled for, and each driver has one
compiled specialization however it is called.
"""
import inspect

import numpy as np

from prlib import kernels
from prlib.settings import PRQParams, QParams
from prlib.domain import OFFICE
from prlib.exploration import q_learning
from prlib.reuse import evaluate, pi_reuse, prq_learning

MAX_PARAMETERS = 12


def kernel_functions():
    """Every function of prlib.kernels, jitted (numba dispatchers) or not."""
    out = {}
    for name, obj in vars(kernels).items():
        fn = getattr(obj, "py_func", obj)
        if inspect.isfunction(fn) and fn.__module__ == kernels.__name__:
            out[name] = fn
    return out


def test_the_module_has_its_kernels():
    fns = kernel_functions()
    for name in ("learn_runs", "prq_runs", "_episode", "_move", "_select", "arg_max", "softmax",
                 "eq4", "beyond_eq4", "choose_policy", "choose_rule", "move", "episode"):
        assert name in fns, name


def test_no_kernel_function_takes_more_than_12_parameters():
    many = {name: len(inspect.signature(fn).parameters) for name, fn in kernel_functions().items()
            if len(inspect.signature(fn).parameters) > MAX_PARAMETERS}
    assert not many, many


def test_one_tie_break_and_one_softmax():
    """arg_max is the one random tie-break and softmax the one max-shifted softmax: no other
    kernel function ranks ties at random or subtracts a maximum before an exp."""
    src = {name: inspect.getsource(fn) for name, fn in kernel_functions().items()}
    assert [n for n, s in src.items() if "n_best" in s] == ["arg_max"]
    assert [n for n, s in src.items() if "best = max(best" in s and "_weight" in s] == ["softmax"]


def test_the_drivers_have_one_specialization_each():
    """Q-learning, pi-reuse, evaluation and PRQ-Learning (with and without a library, with
    and without a trace) reach each driver with one type: compiled once."""
    q = QParams(episodes=3)
    lib = q_learning("omega1", runs=1, q=q).policies()
    q_learning("omega", "boltzmann", runs=2, q=q)
    pi_reuse(lib[0], "omega", runs=2, q=q)
    evaluate(lib[0], "omega", 1, 2)
    evaluate(np.zeros((2, OFFICE.n_states, 4)), "omega", 1, 2)
    prq_learning("omega", lib, runs=2, q=q, trace=True)
    prq_learning("omega", [], runs=2, q=q, trace=False, prq_params=PRQParams(tau0=1, dtau=0))
    assert len(kernels.learn_runs.signatures) == 1, kernels.learn_runs.signatures
    assert len(kernels.prq_runs.signatures) == 1, kernels.prq_runs.signatures
    # (_episode is compiled only where a driver is not loaded from numba's cache)
    assert len(kernels._episode.signatures) <= 1, kernels._episode.signatures
