"""prlib as a library (issue 22): outputs where the user says, one-call answers by task,
any map, and documentation where a user looks (help(), signatures, error messages)."""
import inspect
import os
import pydoc
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from prlib import reuse
from prlib.paper import config, paths
from prlib.paper.config import PAPER, ConfigError, QParams
from prlib.domain import OFFICE, Domain, Task, load_map
from prlib.library import PolicyLibrary, plpr, plpr_step

#: A 1 x 2 corridor: goal on the right cell, so "always East" reaches it and "always West" never.
TWO = Domain.from_text("cc", name="two")
EAST, WEST = np.full(TWO.n_states, 1, np.int8), np.full(TWO.n_states, 3, np.int8)


# ---------------------------------------------------------------- outputs where the user says
@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """Stand in a folder outside the checkout, with no test redirect."""
    monkeypatch.delenv("PRLIB_OUTPUT", raising=False)
    monkeypatch.delenv("PRLIB_CACHE", raising=False)
    monkeypatch.chdir(tmp_path)
    yield tmp_path


def test_outside_the_checkout_defaults_go_under_the_working_directory(elsewhere, capsys):
    cfg = config.from_flat({"runs": 3})
    out = paths.output_for(cfg)
    assert out == paths.Output(elsewhere / "build" / paths.run_name(cfg) / "figures", "std")
    assert paths.output_for(PAPER).folder == elsewhere / "build" / "paper" / "figures"  # never the checkout's
    assert paths.output_for(cfg, band="ci").band == "ci" and out.band == "std"  # what its bands show
    assert paths.cache_dir() == elsewhere / "cache"
    assert f"figures and claims go to: {out.folder}" in capsys.readouterr().out  # printed when chosen


def test_a_relative_output_is_relative_to_the_working_directory(elsewhere):
    assert paths.output_for(config.from_flat({"runs": 3}), "mine").folder == elsewhere / "mine"
    assert paths.figures_dir("other/figs") == elsewhere / "other" / "figs"


def test_a_figure_goes_where_its_output_says(elsewhere, capsys):
    from prlib.paper import plots

    fig = plots.fig1_office_domain(OFFICE, [Task((18, 1), "omega")], name="f3.png", output="here")
    assert (elsewhere / "here" / "f3.png").is_file()
    out = paths.output_for(config.from_flat({"runs": 3}), "run")  # a run's output: nothing remembered
    plots.style.save(fig, "f3b.png")
    assert not (elsewhere / "run" / "f3b.png").exists()
    assert (elsewhere / "build" / "session" / "figures" / "f3b.png").is_file()
    assert "no output folder chosen" in capsys.readouterr().out
    plots.style.save(fig, "f3c.png", out)
    assert (elsewhere / "run" / "f3c.png").is_file()


def test_nothing_is_written_inside_the_package(elsewhere):
    pkg = Path(paths.__file__).parent
    with pytest.raises(ConfigError, match="inside the installed package"):
        paths.output_for(config.from_flat({"runs": 3}), pkg / "figures")


def test_packaged_params_load_by_name_from_anywhere(elsewhere):
    assert config.load("paper") == PAPER
    assert config.load("smoke").runs == 2 and config.load("repetitions100").runs == 100
    assert set(config.PARAMS) >= {"paper", "smoke", "repetitions100"}
    with pytest.raises(ConfigError, match="no such params file .*paper, repetitions100, smoke"):
        config.load("papers")


# ---------------------------------------------------------------- one-call answers, by task
def test_policy_gain_is_the_greedy_gain_and_reuse_gain_the_gain_of_learning_with_it():
    """Following "always West" never reaches the goal (greedy gain 0), while pi-reuse of it
    still learns the task (reuse gain > 0): two different questions, two functions."""
    q = QParams(episodes=200)
    assert reuse.policy_gain(WEST, (1, 0), runs=3, q=q, domain=TWO) == (0.0, 0.0)
    g, _ = reuse.policy_gain(EAST, (1, 0), runs=3, q=q, domain=TWO)
    assert g > 0.5
    w, _ = reuse.reuse_gain(WEST, (1, 0), runs=3, q=q, domain=TWO)
    assert 0 < w < g
    assert "greedy gain" in reuse.policy_gain.__doc__ and "Def" in reuse.reuse_gain.__doc__


def test_evaluate_takes_a_task_name_a_task_or_a_goal_cell():
    pol = np.zeros(OFFICE.n_states, np.int8)
    by_state = reuse.evaluate(np.stack([pol] * 2), Task((18, 1)).state, [5, 6], 20)
    for task in ("omega", Task((18, 1)), (18, 1)):
        assert np.array_equal(reuse.evaluate(np.stack([pol] * 2), task, [5, 6], 20), by_state)
    assert np.array_equal(reuse.evaluate(pol, "omega", [5, 6], 20), by_state)  # one policy, every run


def test_a_named_office_task_on_another_map_says_so():
    with pytest.raises(ValueError, match="'omega' names a task of the office"):
        reuse.policy_gain(np.zeros(TWO.n_states, np.int8), "omega", domain=TWO)


def test_plpr_returns_plain_values():
    lib = PolicyLibrary(TWO)
    q = QParams(episodes=30)
    first = plpr(lib, (1, 0), 0.5, seed=1, q=q)
    assert first["W_max"] is None and first["added"] is True  # empty library: always stored
    second = plpr(lib, (0, 0), 0.5, seed=2, q=q)
    assert type(second["W_max"]) is float and type(second["added"]) is bool
    assert type(second["gain"]) is float and second["W_greedy"] is None


# ---------------------------------------------------------------- any map
def test_the_map_is_a_validated_configuration_field(tmp_path):
    assert PAPER.map == "office" and PAPER.domain is OFFICE
    four = config.from_flat({"map": "fourrooms"})
    assert four.domain.name == "fourrooms" and four.key != PAPER.key
    f = tmp_path / "mine.txt"
    f.write_text("rrr\nr-r\nrrr\n")
    assert config.from_flat({"map": str(f)}).domain.n_rooms == 1
    assert config.Config(map=TWO).flat()["map"] == "cc"  # a Domain keys by its cells
    with pytest.raises(ConfigError, match=r"params: map: expected a shipped map name \(office, "):
        config.from_flat({"map": "offices"})
    f.write_text("rrx\n")
    with pytest.raises(ConfigError, match="unknown symbol 'x' at row 0, column 2"):
        config.from_flat({"map": str(f)})


def test_domain_repr_is_one_line_and_help_does_not_print_the_grid():
    assert repr(OFFICE) == "Domain('office', 24x21, 15 rooms)"
    rows = [r for r in OFFICE.text.splitlines() if set(r) != {"-"}]
    for obj in (reuse.evaluate, PolicyLibrary, plpr_step):
        text = pydoc.render_doc(obj, renderer=pydoc.plaintext)
        assert not any(r in text for r in rows)
        assert obj is reuse.evaluate or "Domain('office', 24x21, 15 rooms)" in text
    assert "legend" in Domain.__doc__ and "``-`` wall" in Domain.from_text.__doc__
    assert Domain.from_file.__doc__ and Domain.from_text(OFFICE.text).text == OFFICE.text


# ---------------------------------------------------------------- documentation where a user looks
@pytest.mark.parametrize("section", [*config._SECTIONS.values(), config.Config], ids=lambda c: c.__name__)
def test_help_of_every_section_lists_each_field_with_its_meaning_and_range(section):
    text = pydoc.render_doc(section, renderer=pydoc.plaintext)
    docs = config.field_docs(section)
    for f in fields(section):
        if f.default_factory is not dataclasses_missing():
            continue
        assert docs.get(f.name), f"{section.__name__}.{f.name} has no docstring"
        assert f"{f.name} = " in text and config.allowed(f) in text
        assert docs[f.name].split()[0] in text


def dataclasses_missing():
    import dataclasses

    return dataclasses.MISSING


def test_exploration_help_shows_the_epsilon_convention():
    text = pydoc.render_doc(config.ExplorationParams, renderer=pydoc.plaintext)
    assert "probability of the *greedy* action" in text and "a number in [0.0, 1.0]" in text


def test_experiments_show_their_real_signature():
    from prlib.paper.experiments import sec6_baselines, sec63_plpr

    for e in (sec63_plpr.plpr, sec63_plpr.scratch, sec6_baselines.fig2):
        assert str(inspect.signature(e)) == "(cfg, refresh: 'bool' = False, map: 'str | None' = None)"


def test_with_readings_lists_the_readings():
    with pytest.raises(ConfigError, match="unknown reading 'walls'; the readings are wall, gain"):
        PAPER.with_readings(walls="endpoint")


def test_import_envs_without_gymnasium_says_which_extra(tmp_path):
    block = ("import sys\n"
             "class B:\n"
             "    def find_spec(self, name, path=None, target=None):\n"
             "        if name.split('.')[0] == 'gymnasium':\n"
             "            raise ModuleNotFoundError(name)\n"
             "sys.meta_path.insert(0, B())\n"
             "import prlib.envs\n")
    r = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "PYTHONPATH": str(paths.ROOT)})
    assert r.returncode != 0
    assert r.stderr.strip().splitlines()[-1].endswith("pip install 'prlib[envs]' (or pip install gymnasium)")


def test_a_notebook_refuses_a_setting_it_does_not_declare():
    """The parameters cell annotates its settings (runs: int = 10); papermill's -p for any
    other key lands unannotated in the namespace and is refused in one line."""
    ns = {"runs": 10, "output": "", "__annotations__": {"runs": int, "output": str}}
    assert config.from_namespace(ns) == PAPER
    with pytest.raises(ConfigError, match=r"^notebook parameters: this notebook does not read 'episodes'; "
                                          r"its settings are runs \(and output\)$"):
        config.from_namespace({**ns, "episodes": 200})


def test_a_library_of_another_map_is_refused_in_one_line():
    lib = PolicyLibrary(load_map("fourrooms"))
    with pytest.raises(ValueError, match=r"^library: a library of the domain 'fourrooms' \(13x13\) "
                                         r"cannot be reused on the domain 'office' \(24x21\)$"):
        reuse.prq_learning("omega", lib, runs=1, domain=OFFICE)
    # with no domain= the library's own is the task's: the office's task name is refused there
    with pytest.raises(ValueError, match=r"^task: 'omega' names a task of the office, goal \(18, 1\), "
                                         r"which on the map 'fourrooms' is not a free cell"):
        reuse.prq_learning("omega", lib, runs=1)
    assert reuse.prq_learning((1, 1), lib, runs=1, q={"episodes": 3}).extra["W_final"].shape == (1, 1)
    same_shape = Domain.from_text("c-", name="half")
    with pytest.raises(ValueError, match="a library of the domain 'two'"):
        reuse.library_policies(PolicyLibrary(TWO, [EAST], [(1, 0)]), same_shape)


def test_pyproject_lists_every_package_and_ships_the_params():
    """pip install . must install every subpackage (pyproject lists them) and the params files."""
    import tomllib

    meta = tomllib.loads((paths.ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    pkgs = {".".join(p.parent.relative_to(paths.ROOT).parts) for p in (paths.ROOT / "prlib").rglob("__init__.py")}
    assert set(meta["packages"]) == pkgs | {"prlib.params"}
    assert meta["package-dir"]["prlib.params"] == "params" and "*.yaml" in meta["package-data"]["prlib.params"]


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
