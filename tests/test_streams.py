"""Named random streams (prlib.streams): a stream is its root seed and its name."""
import numpy as np
import pytest

from prlib import streams


def test_same_name_same_seeds_and_prefixes_agree():
    a = streams.seeds(2013, "sec63/plpr/delta-0.25/execution-3", 50)
    assert np.array_equal(a, streams.seeds(2013, "sec63/plpr/delta-0.25/execution-3", 50))
    assert np.array_equal(a[:10], streams.seeds(2013, "sec63/plpr/delta-0.25/execution-3", 10))
    assert a.dtype == np.uint64 and len(set(a.tolist())) == 50


def test_names_and_roots_separate_streams():
    """The ``seed + 1`` trap: root r with name n must not meet root r + 1 with any name."""
    base = set(streams.seeds(7, "a", 100).tolist())
    for root, name in ((7, "b"), (8, "a"), (7, "a/"), (7, "A")):
        assert not base & set(streams.seeds(root, name, 100).tolist()), (root, name)


def test_seed_is_a_non_negative_int63():
    s = streams.seed(1, "x")
    assert isinstance(s, int) and 0 <= s < 2 ** 63
    np.random.default_rng(s)  # usable by numpy


def test_recording_collects_names():
    with streams.recording() as names:
        streams.seeds(1, "one", 3)
        with streams.recording() as inner:
            streams.seeds(1, "two", 3)
    assert inner == ["two"] and names == ["one", "two"]
    streams.seeds(1, "three", 1)
    assert names == ["one", "two"]


@pytest.mark.parametrize("kw,param", [(dict(root=-1), "seed"), (dict(n=-2), "n"), (dict(name=""), "name")])
def test_bad_input(kw, param):
    args = dict(root=1, name="x", n=3) | kw
    with pytest.raises(ValueError, match=rf"^{param}:"):
        streams.seeds(args["root"], args["name"], args["n"])
