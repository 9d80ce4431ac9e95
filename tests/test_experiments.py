"""The experiments layer (prlib.paper.experiments.base): an experiment sees only the
configuration fields it declares, its cache key is made of those fields, the
keys of the experiments it builds on and the source of the modules it runs,
every random stream it draws has its own name, it shows its real signature, and it
runs on the configuration's map (a map of the user's own is refused)."""
import dataclasses
import importlib
import inspect
import pkgutil
import shutil
import warnings

import numpy as np
import pytest

import prlib.paper.experiments as experiments_pkg
from prlib import streams
from prlib.paper import config
from prlib.paper.config import PAPER
from prlib.paper.experiments import base
from prlib.paper.experiments.base import Experiment, Result, experiment


def all_experiments() -> list[Experiment]:
    found = {}
    for m in pkgutil.iter_modules(experiments_pkg.__path__):
        mod = importlib.import_module(f"prlib.paper.experiments.{m.name}")
        for v in vars(mod).values():
            if isinstance(v, Experiment):
                found[id(v)] = v
    return list(found.values())


def test_experiment_names_are_unique():
    names = [e.name for e in all_experiments()]
    assert len(names) == len(set(names)) and len(names) >= 3


@pytest.mark.parametrize("reading", list(config.ALTERNATIVES))
def test_a_reading_changes_exactly_the_keys_of_the_experiments_that_read_it(reading):
    """A reading an experiment (or anything it builds on) does not read leaves its
    cache key alone; one it reads changes it."""
    flipped = PAPER.flip(reading)

    def reads(e):
        own = any(r in ("readings", f"readings.{reading}") for r in e.reads)
        return own or any(reads(n) for n in e.needs)

    for e in all_experiments():
        assert (e.digest(PAPER) != e.digest(flipped)) == reads(e), e.name


def test_an_upstream_setting_changes_the_downstream_key():
    from prlib.paper.experiments import sec63_plpr

    cfg = config.from_flat({"n_tasks": 20})
    assert sec63_plpr.orders.digest(cfg) != sec63_plpr.orders.digest(PAPER)
    assert sec63_plpr.plpr.digest(cfg) != sec63_plpr.plpr.digest(PAPER)  # through needs=(orders,)
    assert "plpr.n_tasks" not in sec63_plpr.plpr.reads


def test_plots_and_claims_are_not_in_any_cache_key():
    """Editing plots.py (or the claims, or a notebook) must not invalidate a cached run."""
    for e in all_experiments():
        mods = base.CORE + e.modules
        assert not any(m.startswith(("plots", "claims")) for m in mods), e.name


def test_source_hash_follows_the_modules_it_covers(tmp_path, monkeypatch):
    pkg = tmp_path / "prlib"
    shutil.copytree(base.PKG, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(base, "PKG", pkg)
    h0 = base.source_hash(base.CORE)
    (pkg / "paper" / "plots" / "sec6.py").write_text("# edited\n")
    assert base.source_hash(base.CORE) == h0
    with open(pkg / "kernels.py", "a") as f:
        f.write("\n# edited\n")
    assert base.source_hash(base.CORE) != h0


@dataclasses.dataclass
class Toy(Result):
    x: np.ndarray
    label: str


calls = []


@experiment("test/toy", reads=("runs", "q.episodes", "readings.wall"), result=Toy)
def toy(c):
    calls.append(1)
    return Toy(c.seeds("draw", c.runs).astype(float) + c.q.episodes, c.readings.wall)


@experiment("test/nosy", reads=("runs",), result=Toy)
def nosy(c):
    return Toy(np.zeros(1), str(c.q.alpha))  # reads a field it did not declare


@experiment("test/wrong", reads=(), result=Toy)
def wrong(c):
    return {"x": 1}


def test_cached_once_then_loaded_identically(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    calls.clear()
    a = toy(PAPER)
    b = toy(PAPER)
    assert calls == [1] and np.array_equal(a.x, b.x) and b.label == "path"
    toy(PAPER.with_readings(eq4="argmax"))  # not read: same key, no recompute
    assert calls == [1]
    toy(PAPER.with_readings(wall="endpoint"))
    assert calls == [1, 1]


def test_a_corrupt_cache_file_is_reported_and_recomputed(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    calls.clear()
    toy(PAPER)
    toy.path(PAPER).write_bytes(b"not a zip")
    with pytest.warns(UserWarning, match="cache: .*recomputing"):
        toy(PAPER)
    assert calls == [1, 1]


def test_an_undeclared_field_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    with pytest.raises(AttributeError, match=r"'test/nosy' reads q, which it does not declare"):
        nosy(PAPER)


def test_a_result_of_the_wrong_type_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    with pytest.raises(TypeError, match="returned dict, expected Toy"):
        wrong(PAPER)


def test_streams_are_named_after_the_experiment(tmp_path, monkeypatch):
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    with streams.recording() as names:
        toy(PAPER.with_readings(wall="endpoint"), refresh=True)
    assert names == ["test/toy/draw"]


def test_every_stream_of_a_smoke_reproduction_is_distinct(tmp_path, monkeypatch):
    """Run every experiment at the smoke scale from an empty cache, recording the
    streams each one draws: no name is drawn twice (two draws of one stream would
    correlate estimates the text treats as independent).  Under another reading an
    experiment draws the same names on purpose (common random numbers: a reading's
    effect is not drowned in other noise); that is one draw per configuration."""
    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    cfg = config.load(config.Path(base.PKG.parent / "params" / "smoke.yaml"))
    with warnings.catch_warnings(), streams.recording() as names:
        warnings.simplefilter("ignore")
        for e in all_experiments():
            e(cfg)
    dup = sorted({n for n in names if names.count(n) > 1})
    assert names and not dup, dup[:5]


def test_the_root_seed_is_in_every_key():
    """Every stream derives from the root seed: another seed is another result."""
    other = config.from_flat({"seed": 7})
    for e in all_experiments():
        assert e.digest(other) != e.digest(PAPER), e.name


def test_experiments_show_their_real_signature():
    from prlib.paper.experiments import sec6_baselines, sec63_plpr

    for e in (sec63_plpr.plpr, sec63_plpr.scratch, sec6_baselines.fig2):
        assert str(inspect.signature(e)) == "(cfg, refresh: 'bool' = False, map: 'str | None' = None)"


def test_an_experiment_runs_on_the_configurations_map_or_refuses_it(tmp_path, monkeypatch):
    """Config.map is the experiments' map unless map= says otherwise; a map of the user's own
    (a Domain) is refused in one line pointing at the functions that take domain=."""
    from dataclasses import replace

    from prlib.paper import config
    from prlib.checks import PrlibError
    from prlib.domain import Domain
    from prlib.paper.experiments import sec63_plpr

    monkeypatch.setenv("PRLIB_CACHE", str(tmp_path))
    cfg = config.load("smoke")
    four = replace(cfg, map="fourrooms")
    sec63_plpr.orders(four)  # no map=: the configuration's
    assert sec63_plpr.orders.path(four, "fourrooms").exists()
    assert not sec63_plpr.orders.path(four, "office").exists()
    with pytest.raises(PrlibError, match="map: the experiments run on a shipped map") as e:
        sec63_plpr.orders(replace(cfg, map=Domain.from_text("rrr\nrrr", name="mine")))
    assert "\n" not in str(e.value) and "domain=cfg.domain" in str(e.value)
