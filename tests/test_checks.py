"""The validation layer (prlib.checks): each check returns the value in its canonical
type or raises :class:`prlib.checks.PrlibError` with one line naming the parameter, what
was given and what is allowed; the memory check refuses before any allocation."""
import numpy as np
import pytest

from prlib import checks
from prlib.checks import (PrlibError, check_choice, check_delta, check_float, check_int, check_integers,
                          check_memory, check_model, check_seeds, show)


# ---------------------------------------------------------------- the error
def test_a_prlib_error_is_one_line_and_a_value_error():
    e = PrlibError("runs: must be\n   an integer\t>= 2")
    assert str(e) == "runs: must be an integer >= 2"
    assert isinstance(e, ValueError)  # callers that caught ValueError still do


def test_show_describes_a_value_in_one_short_line():
    assert show(np.zeros((2, 3), np.int8)) == "an array of shape (2, 3) and dtype int8"
    assert show("x" * 100) == "'" + "x" * 56 + "..."  # 60 characters: the quote, 56 x, ...
    assert len(show(list(range(100)))) == 60

    class Broken:
        def __repr__(self):
            raise RuntimeError("no repr")

    assert show(Broken()) == "a Broken"


# ---------------------------------------------------------------- scalars
@pytest.mark.parametrize("value", [-1, 0.5, "3", None, True])
def test_check_int_names_parameter(value):
    with pytest.raises(ValueError, match="episodes"):
        check_int("episodes", value, 1)


def test_check_int_accepts_integral_floats_and_says_its_range():
    assert check_int("runs", 3.0, 2) == 3 and type(check_int("runs", np.int64(3), 2)) is int
    with pytest.raises(PrlibError) as e:
        check_int("runs", 1, 2)
    assert str(e.value) == "runs: must be an integer >= 2, got 1"
    with pytest.raises(PrlibError) as e:
        check_int("k", 6, 1, 5)
    assert str(e.value) == "k: must be an integer [1, 5], got 6"
    with pytest.raises(PrlibError) as e:
        check_int("runs", True, 0)  # a bool is not a count, though True == 1
    assert str(e.value) == "runs: expected an integer, got True"


@pytest.mark.parametrize("value", [-0.1, 1.5, float("nan"), "x"])
def test_check_float_names_parameter_and_range(value):
    with pytest.raises(ValueError, match=r"delta: must be in \[0.0, 1.0\]|delta: expected a number"):
        check_float("delta", value, 0.0, 1.0)


def test_check_float_writes_open_and_unbounded_intervals():
    with pytest.raises(PrlibError) as e:
        check_float("tau", 0.0, 0.0, low_open=True)
    assert str(e.value) == "tau: must be in (0.0, inf), got 0.0"
    with pytest.raises(PrlibError) as e:
        check_float("x", float("inf"))  # no bounds: still finite
    assert str(e.value) == "x: must be in (-inf, inf), got inf"
    assert check_float("tau", 1e-300, 0.0, low_open=True) == 1e-300


def test_check_delta_1_5_is_refused_in_one_line_naming_delta_and_the_unit_interval():
    """Definition 6: delta is a similarity threshold in [0, 1]; both ends are valid."""
    with pytest.raises(PrlibError) as e:
        check_delta(1.5)
    assert str(e.value) == "delta: must be in [0.0, 1.0], got 1.5"
    assert check_delta(0) == 0.0 and check_delta(1) == 1.0 and type(check_delta(1)) is float
    with pytest.raises(PrlibError, match=r"^deltas\[2\]: must be in \[0.0, 1.0\], got -0.25$"):
        check_delta(-0.25, "deltas[2]")
    with pytest.raises(PrlibError, match=r"^delta: expected a number, got True$"):
        check_delta(True)


def test_check_choice_lists_the_choices_and_refuses_a_bool_equal_to_one():
    assert check_choice("wall", "path", ("path", "endpoint")) == "path"
    with pytest.raises(PrlibError) as e:
        check_choice("wall", "door", ("path", "endpoint"))
    assert str(e.value) == "wall: must be one of 'path', 'endpoint', got 'door'"
    with pytest.raises(PrlibError):  # True == 1 and 1 is allowed, yet True is no choice
        check_choice("n", True, (1, 2))


# ---------------------------------------------------------------- arrays
def test_check_integers_accepts_integral_floats_and_names_the_first_bad_value():
    a = check_integers("goals", [1.0, 2.0])
    assert a.dtype == np.int64 and a.tolist() == [1, 2]
    with pytest.raises(PrlibError) as e:
        check_integers("goals", [1, 42.5, 3.5])
    assert str(e.value) == "goals: expected integers, got 42.5"
    with pytest.raises(PrlibError) as e:
        check_integers("goals", [3, 7, 9], 0, 5)
    assert str(e.value) == "goals: must be integers in [0, 5], got 7"
    assert check_integers("goals", []).shape == (0,)


def test_check_seeds_spans_uint64_and_counts_one_seed_per_run():
    s = check_seeds("seeds", [0, 2**64 - 1])
    assert s.dtype == np.uint64 and s.tolist() == [0, 2**64 - 1]
    # a list mixing small and large ints is no float64 (2**63 + 1 has no float64; 2**64 - 1 would wrap to 0)
    assert check_seeds("seeds", [5, 2**63 + 1]).tolist() == [5, 2**63 + 1]
    assert check_seeds("seeds", [[1], [2**64 - 2]]).tolist() == [1, 2**64 - 2]  # flattened
    with pytest.raises(PrlibError, match=r"^seeds: expected integers that fit in uint64"):
        check_seeds("seeds", [-1, 2**64 - 1])
    with pytest.raises(PrlibError, match=r"^seeds: must be integers in \[0, 18446744073709551615\], got -1$"):
        check_seeds("seeds", [-1])
    with pytest.raises(PrlibError) as e:
        check_seeds("seeds", [1, 2], n=3)
    assert str(e.value) == "seeds: expected 3 seeds (one per run), got 2"


def test_check_model_wants_each_row_a_distribution():
    uniform = np.full((2, 1, 2), 0.5)
    assert np.array_equal(check_model("model", uniform, (2, 1, 2)), uniform)
    half = uniform.copy()
    half[1, 0] = [0.5, 0.4]  # sums to 0.9
    with pytest.raises(PrlibError, match=r"^model: each P\[s, a, :\] must be a probability distribution"):
        check_model("model", half, (2, 1, 2))
    with pytest.raises(PrlibError) as e:
        check_model("model", uniform, (2, 2, 2))
    assert str(e.value) == "model: expected shape (2, 2, 2), got (2, 1, 2)"


# ---------------------------------------------------------------- memory
def test_check_memory_refuses_above_the_limit_and_says_both_sizes(monkeypatch):
    monkeypatch.setattr(checks, "MEMORY_LIMIT", 2**30)
    check_memory("runs=2", 2**30)  # exactly the limit: allowed
    with pytest.raises(PrlibError) as e:
        check_memory("runs=2, episodes=9", 3 * 2**39)  # 1.5 TiB
    assert str(e.value) == ("runs=2, episodes=9: would need 1.5 TiB of memory; at most 1 GiB "
                            "(half of this machine's) is allowed")
