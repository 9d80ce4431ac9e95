"""The one configuration (prlib.paper.config): params files map onto it one to one (and
load by name from any folder), every field is documented where help() shows it, the map
is one of its fields, a notebook's namespace becomes one, and bad input is refused in one
line naming the key."""
import ast
import dataclasses
import os
import pydoc
import subprocess
import sys
from dataclasses import fields

import pytest
import yaml

from prlib.domain import OFFICE, Domain
from prlib.paper import config
from prlib.paper.config import KEYS, PAPER, Config, ConfigError, Readings, from_flat, load
from prlib.paper.config import PARAMS_DIR as PARAMS
from prlib.paper.paths import ROOT


def test_paper_yaml_is_the_default_configuration_one_to_one():
    data = yaml.safe_load((PARAMS / "paper.yaml").read_text())
    assert list(data) == list(KEYS), "paper.yaml must hold every key, in the configuration's order"
    assert load(PARAMS / "paper.yaml") == Config() == PAPER
    assert from_flat(PAPER.flat()) == PAPER


@pytest.mark.parametrize("name", ["smoke", "repetitions100"])
def test_other_params_files_load_and_differ_from_the_paper(name):
    cfg = load(PARAMS / f"{name}.yaml")
    assert cfg != PAPER
    assert set(yaml.safe_load((PARAMS / f"{name}.yaml").read_text())) <= set(KEYS)


def test_the_papers_settings():
    """The values the paper gives (Sec. 6, 6.1, 6.3), independent of params/paper.yaml."""
    c = PAPER
    assert (c.q.alpha, c.q.gamma, c.q.episodes, c.q.horizon, c.runs) == (0.05, 0.95, 2000, 100, 10)
    assert (c.exploration.eps_step, c.exploration.tau_step) == (0.0005, 5.0)
    assert (c.reuse.psi, c.reuse.nu, c.prq.tau0, c.prq.dtau) == (1.0, 0.95, 0.0, 0.05)
    assert (c.plpr.n_tasks, c.plpr.deltas) == (50, (0.0, 0.25, 0.5, 0.75, 1.0))


def test_every_field_has_a_docstring():
    """Each field of every section (the algorithms' in prlib/settings.py, the paper's in
    prlib/paper/config.py) carries a docstring (the string after it)."""
    missing, sections = [], []
    for source in (ROOT / "prlib" / "settings.py", ROOT / "prlib" / "paper" / "config.py"):
        tree = ast.parse(source.read_text())
        sections += [n for n in tree.body if isinstance(n, ast.ClassDef)
                     and any(getattr(b, "id", "") == "_Section" for b in n.bases)]
    assert {c.name for c in sections} >= {s.__name__ for s in [*config._SECTIONS.values(), Config]}
    for cls in sections:
        body = cls.body
        for i, node in enumerate(body):
            if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                nxt = body[i + 1] if i + 1 < len(body) else None
                is_section = isinstance(node.value, ast.Call) and getattr(node.value.func, "id", "") == "field"
                documented = isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)
                if not documented and not is_section:
                    missing.append(f"{cls.name}.{node.target.id}")
    assert not missing, f"fields without a docstring: {missing}"


def test_flat_keys_are_unique_and_cover_every_field():
    n = sum(len(fields(f.default_factory)) if f.default_factory is not config.dataclasses.MISSING else 1
            for f in fields(Config))
    assert len(KEYS) == n


def test_unknown_key_names_it_and_lists_the_known_keys():
    with pytest.raises(ConfigError, match=r"^params: unknown key 'episode' \(did you mean 'episodes'\?\); "
                                          r"known keys are seed, runs, .*episodes"):
        from_flat({"episode": 10})


@pytest.mark.parametrize("key,value,message", [
    ("runs", -1, r"runs: must be an integer >= 2, got -1"),
    ("episodes", 0, r"episodes: must be an integer >= 1"),
    ("alpha", 1.5, r"alpha: must be in \[0.0, 1.0\]"),
    ("deltas", [0.2, 1.3], r"deltas\[1\]: must be in \[0.0, 1.0\]"),
    ("wall", "door", r"wall: must be one of 'path', 'endpoint', got 'door'"),
    ("gain", "h+1", r"gain: must be one of 'h-1', 'h'"),
    ("strategies", ["random", "softmax"], r"strategies\[1\]: must be one of"),
    ("theory_deltas", [0.3], r"theory_deltas: 0.3 is not one of deltas"),
])
def test_bad_value_names_the_key_and_its_range(key, value, message):
    with pytest.raises(ConfigError, match=message):
        from_flat({key: value})


def test_malformed_yaml_names_the_file_and_line(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("runs: 3\nepisodes: [1, 2\nseed: 1\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: line \d+, column \d+ malformed YAML"):
        load(p)


def test_readings_name_and_flip():
    assert Readings().name == "default"
    assert PAPER.with_readings(wall="endpoint", nu_sec63=0.05).readings.name == "wall=endpoint+nu_sec63=0.05"
    assert PAPER.flip("w_omega").readings.w_omega == "greedy"
    assert PAPER.flip("w_omega").flip("w_omega") == PAPER
    for r, (default, *_) in config.ALTERNATIVES.items():
        assert getattr(PAPER.readings, r) == default
    with pytest.raises(ValueError, match=r"^reading: must be one of"):
        PAPER.flip("alpha")


@pytest.mark.parametrize("text,message", [
    ("episode: 10\n", "unknown key 'episode' (did you mean 'episodes'?)"),
    ("runs: -3\n", "runs: must be an integer >= 2, got -3"),
    ("runs: [\n", "malformed YAML"),
])
def test_reproduce_refuses_bad_params_in_one_line_touching_nothing(tmp_path, text, message):
    p = tmp_path / "p.yaml"
    p.write_text(text)
    cache, out = tmp_path / "cache", tmp_path / "out"
    env = dict(os.environ, PRLIB_CACHE=str(cache), PRLIB_OUTPUT=str(out))
    r = subprocess.run([sys.executable, "-m", "prlib.paper.reproduce", "--params", str(p)],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and message in r.stderr and "Traceback" not in r.stderr
    assert not cache.exists() and not out.exists()


def test_make_reproduce_refuses_bad_params(tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text("episode: 10\n")
    env = dict(os.environ, PRLIB_CACHE=str(tmp_path / "cache"), PRLIB_OUTPUT=str(tmp_path / "out"))
    r = subprocess.run(["make", "-s", "reproduce", f"PARAMS={p}"], capture_output=True, text=True,
                       env=env, cwd=ROOT, timeout=300)
    assert r.returncode != 0 and "unknown key 'episode'" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "cache").exists()


@pytest.mark.parametrize("params,message", [
    ({"deltas": [0.25, 0.25]}, r"deltas: 0.25 appears twice"),
    ({"strategies": ["random", "random"]}, r"strategies: 'random' appears twice"),
    ({"shown_execution": 10}, r"shown_execution: must be an integer in \[0, 9\]"),
])
def test_cross_field_and_duplicate_values_are_refused(params, message):
    with pytest.raises(ConfigError, match=message):
        from_flat(params)


def test_a_key_given_twice_in_yaml_is_refused(tmp_path):
    p = tmp_path / "twice.yaml"
    p.write_text("runs: 3\nseed: 1\nruns: 4\n")
    with pytest.raises(ConfigError, match=r"twice.yaml: line 3, column 1 malformed YAML .*'runs' appears twice"):
        load(p)


def test_a_notebook_refuses_a_parameter_that_is_no_key():
    ns = {**PAPER.flat(), "output": "", "_i": "x", "In": [], "np": __import__("numpy")}
    assert config.from_namespace(ns) == PAPER
    with pytest.raises(ConfigError, match=r"^notebook parameters: unknown key 'episode' "
                                          r"\(did you mean 'episodes'\?\); known keys are seed, runs, "):
        config.from_namespace({**ns, "episode": 200})


def test_a_section_refuses_an_unknown_field_in_one_line_with_did_you_mean():
    from prlib.settings import QParams

    with pytest.raises(ConfigError, match=r"^QParams: unknown field 'episode' \(did you mean 'episodes'\?\); "
                                          r"known fields are alpha, gamma, episodes, horizon$"):
        QParams(episode=200)
    with pytest.raises(ConfigError, match=r"^q \(QParams\): unknown field 'episode' \(did you mean 'episodes'\?\)"):
        Config(q={"episode": 200})
    with pytest.raises(ConfigError, match=r"unknown field 'zzz'; known fields"):  # nothing close: no hint
        QParams(zzz=1)


def test_every_section_given_as_a_dict_becomes_the_section():
    """Config(premises={}) and every other section: a dict of its fields is the typed section."""
    for f in dataclasses.fields(Config):
        if f.default_factory is not dataclasses.MISSING:
            c = Config(**{f.name: {}})
            assert type(getattr(c, f.name)) is f.default_factory, f.name
    assert Config(premises={"premise_maps": ["fourrooms"]}).premises.premise_maps == ("fourrooms",)


def test_a_params_file_reads_numbers_as_yaml_1_2_writes_them(tmp_path):
    """PyYAML alone reads 1e-2 as a string (YAML 1.1 wants a dot); a user writing a number
    means one: 1e-2 is 0.01, 5E-1 is 0.5, .5 is 0.5; an integer stays an int, a word a string."""
    p = tmp_path / "p.yaml"
    p.write_text("alpha: 1e-2\ngamma: 5E-1\ndtau: .5\nruns: 3\nwall: endpoint\n")
    c = load(p)
    assert (c.q.alpha, c.q.gamma, c.prq.dtau) == (0.01, 0.5, 0.5)
    assert c.runs == 3 and type(c.runs) is int and c.readings.wall == "endpoint"


def test_a_notebook_parameter_typo_says_did_you_mean():
    ns = {**PAPER.flat(), "output": ""}
    with pytest.raises(ConfigError, match=r"unknown key 'run' \(did you mean 'runs'\?\)"):
        config.from_namespace({**ns, "run": 2})


# ---------------------------------------------------------------- from any folder, the map, help(), a notebook
#: A 1 x 2 corridor, a map of the user's own.
TWO = Domain.from_text("cc", name="two")


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """Stand in a folder outside the checkout."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_packaged_params_load_by_name_from_anywhere(elsewhere):
    assert config.load("paper") == PAPER
    assert config.load("smoke").runs == 2 and config.load("repetitions100").runs == 100
    assert set(config.PARAMS) >= {"paper", "smoke", "repetitions100"}
    with pytest.raises(ConfigError, match="no such params file .*paper, repetitions100, smoke"):
        config.load("papers")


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


@pytest.mark.parametrize("section", [*config._SECTIONS.values(), config.Config], ids=lambda c: c.__name__)
def test_help_of_every_section_lists_each_field_with_its_meaning_and_range(section):
    text = pydoc.render_doc(section, renderer=pydoc.plaintext)
    docs = config.field_docs(section)
    for f in fields(section):
        if f.default_factory is not dataclasses.MISSING:
            continue
        assert docs.get(f.name), f"{section.__name__}.{f.name} has no docstring"
        assert f"{f.name} = " in text and config.allowed(f) in text
        assert docs[f.name].split()[0] in text


def test_exploration_help_shows_the_epsilon_convention():
    text = pydoc.render_doc(config.ExplorationParams, renderer=pydoc.plaintext)
    assert "probability of the *greedy* action" in text and "a number in [0.0, 1.0]" in text


def test_with_readings_lists_the_readings():
    with pytest.raises(ConfigError, match="unknown reading 'walls'; the readings are wall, gain"):
        PAPER.with_readings(walls="endpoint")


def test_a_notebook_refuses_a_setting_it_does_not_declare():
    """The parameters cell annotates its settings (runs: int = 10); papermill's -p for any
    other key lands unannotated in the namespace and is refused in one line."""
    ns = {"runs": 10, "output": "", "__annotations__": {"runs": int, "output": str}}
    assert config.from_namespace(ns) == PAPER
    with pytest.raises(ConfigError, match=r"^notebook parameters: this notebook does not read 'episodes'; "
                                          r"its settings are runs \(and output\)$"):
        config.from_namespace({**ns, "episodes": 200})
