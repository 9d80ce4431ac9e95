"""The notebooks' parameters cells (prlib.paper.parameters): what a notebook reads is derived
from its code (every cfg.<field> of its cells, the fields read by the experiments it imports
and those they build on, and the root seed); the generated cell sets exactly those keys at
the paper's values, each with its type and the comment of params/paper.yaml, then output;
regenerating leaves the committed notebooks unchanged byte for byte, and --check says which
notebook is not current."""
import ast
import importlib
import re
import shutil
from dataclasses import fields

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook

from prlib.paper import config, parameters
from prlib.paper.config import KEYS, PAPER, Config
from prlib.paper.experiments.base import Experiment

NOTEBOOKS = parameters.notebooks()


def _nb(*sources, parameters_cell="output: str = ''"):
    """A notebook of code cells, after a parameters cell."""
    p = new_code_cell(parameters_cell)
    p.metadata["tags"] = ["parameters"]
    return new_notebook(cells=[p, *(new_code_cell(s) for s in sources)])


def _section_keys(section: str) -> list[str]:
    return [k for k, (s, _) in KEYS.items() if s == section]


# ---------------------------------------------------------------- what a notebook reads
def test_a_field_a_section_and_a_property_read_their_keys():
    assert parameters.reads(_nb("cfg.q.episodes")) == ["episodes"]
    assert parameters.reads(_nb("x = cfg.runs + cfg.q.horizon")) == ["runs", "horizon"]  # in KEYS' order
    assert parameters.reads(_nb("f(cfg.q)")) == _section_keys("q")  # a whole section
    assert parameters.reads(_nb("cfg.readings.name")) == _section_keys("readings")  # a property reads all
    assert parameters.reads(_nb("cfg.flip('wall')")) == _section_keys("readings")
    assert parameters.reads(_nb("cfg.domain")) == ["map"]
    assert parameters.reads(_nb("cfg.key, cfg.flat(), cfg.pick('runs')")) == []
    assert parameters.reads(_nb("other.q.episodes", "%matplotlib inline\n!ls")) == []  # not cfg; magics skipped


def test_the_parameters_cell_itself_is_not_read():
    nb = _nb("cfg.runs", parameters_cell="episodes: int = cfg.q.episodes")
    assert parameters.reads(nb) == ["runs"]


def test_an_imported_experiment_module_reads_its_experiments_and_what_they_build_on():
    nb = _nb("from prlib.paper.experiments import sec63_plpr")
    module = importlib.import_module("prlib.paper.experiments.sec63_plpr")
    seen, todo = set(), [v for v in vars(module).values() if isinstance(v, Experiment)]
    while todo:  # the experiments and, transitively, the ones they need
        e = todo.pop()
        if e.name not in seen:
            seen.add(e.name)
            todo += list(e.needs)
    expected = {"seed"}
    for name in seen:
        e = next(x for x in _all_experiments() if x.name == name)
        for r in e.reads:
            top, _, f = r.partition(".")
            expected |= {f} if f else (set(_section_keys(top)) if top in config._SECTIONS else {top})
    assert set(parameters.reads(nb)) == expected
    assert parameters.reads(_nb("from prlib.paper.experiments.sec63_plpr import plpr")) == parameters.reads(nb)


def test_a_field_the_configuration_lacks_is_refused():
    with pytest.raises(ValueError, match=r"^cfg\.nonsense: 'nonsense' is no field of the configuration$"):
        parameters.reads(_nb("cfg.nonsense"))


def _all_experiments():
    import pkgutil

    import prlib.paper.experiments as pkg

    out = []
    for m in pkgutil.iter_modules(pkg.__path__):
        mod = importlib.import_module(f"{pkg.__name__}.{m.name}")
        out += [v for v in vars(mod).values() if isinstance(v, Experiment) and v not in out]
    return out


# ---------------------------------------------------------------- the generated cell
def test_the_cell_sets_each_key_read_at_the_papers_value_with_its_type_and_comment():
    nb = _nb("cfg.q.episodes, cfg.readings.wall, cfg.plpr.deltas")
    source = parameters.cell(nb)
    assert source.startswith(parameters.HEADER) and source.endswith(parameters.OUTPUT_LINE)
    body = source[len(parameters.HEADER):].splitlines()
    assert [ln.split(":")[0] for ln in body] == ["episodes", "wall", "deltas", "output"]
    assert body[0].startswith("episodes: int = 2000 ") and "# K, episodes per task" in body[0]
    assert body[1].startswith("wall: str = 'path' ")
    assert body[2].startswith("deltas: list = [0.0, 0.25, 0.5, 0.75, 1.0] ")
    tree = ast.parse(source)
    assert all(isinstance(n, ast.AnnAssign) for n in tree.body)  # typed: papermill --help-notebook shows them
    assert {n.target.id: ast.literal_eval(n.value) for n in tree.body} == \
        {"episodes": 2000, "wall": "path", "deltas": [0.0, 0.25, 0.5, 0.75, 1.0], "output": ""}
    assert parameters.values(nb) == {"episodes": 2000, "wall": "path", "deltas": [0.0, 0.25, 0.5, 0.75, 1.0],
                                     "output": ""}


def test_every_key_has_its_comment_of_params_paper_yaml():
    """A notebook reading every key: one line per key, in KEYS' order, each with the inline
    comment of its line in params/paper.yaml."""
    comments = parameters._comments()
    assert comments["episodes"] == "K, episodes per task" and set(comments) == set(KEYS)
    nb = _nb(*(f"cfg.{s}.{n}" if s else f"cfg.{n}" for s, n in KEYS.values()))
    lines = parameters.cell(nb)[len(parameters.HEADER):].splitlines()[:-1]
    assert [ln.split(":")[0] for ln in lines] == list(KEYS)
    for k, line in zip(KEYS, lines):
        assert line.endswith(f"  # {comments[k]}"), line


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_each_committed_cell_declares_exactly_the_keys_its_notebook_reads(path):
    nb = nbformat.read(path, as_version=4)
    read = parameters.reads(nb)
    assert parameters.declared(nb) == read + ["output"]
    assert list(parameters.values(nb)) == read + ["output"]
    assert all(k in KEYS for k in read)
    # the namespace the cell makes is the paper's configuration, and any other key is refused
    ns = {}
    exec(parameters._parameters_cell(nb).source, ns)
    assert config.from_namespace(ns) == PAPER
    unread = next(k for k in KEYS if k not in read)
    with pytest.raises(config.ConfigError, match=f"this notebook does not read '{unread}'"):
        config.from_namespace({**ns, unread: PAPER.flat()[unread]})


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_each_notebook_reads_every_cfg_field_its_cells_use(path):
    """A check beside reads(): every ``cfg.<section>.<field>`` and ``cfg.<field>`` written in
    the notebook's cells is a key its cell declares."""
    nb = nbformat.read(path, as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code"
                     and "parameters" not in c.metadata.get("tags", []))
    top = {f.name for f in fields(Config)}
    used = set()
    for section, name in re.findall(r"\bcfg\.(\w+)(?:\.(\w+))?", code):
        if section in config._SECTIONS:
            names = {f.name for f in fields(config._SECTIONS[section])}
            used |= {name} if name in names else set(_section_keys(section))
        elif section in top:
            used.add(section)
    assert used <= set(parameters.declared(nb)), sorted(used - set(parameters.declared(nb)))


# ---------------------------------------------------------------- regenerating
@pytest.fixture
def copies(tmp_path, monkeypatch):
    """The committed notebooks copied to a folder the module regenerates."""
    for p in NOTEBOOKS:
        shutil.copy(p, tmp_path / p.name)
    monkeypatch.setattr(parameters, "NOTEBOOKS", tmp_path)
    return tmp_path


def test_regenerating_leaves_the_committed_notebooks_unchanged(copies, capsys):
    assert [p.name for p in parameters.notebooks()] == [p.name for p in NOTEBOOKS]
    assert parameters.main(["--check"]) == 0
    assert parameters.main([]) == 0
    assert capsys.readouterr().out == ""  # nothing rewritten
    for p in NOTEBOOKS:
        assert (copies / p.name).read_bytes() == p.read_bytes(), p.name


def test_a_stale_cell_is_named_by_check_and_rewritten_with_every_other_cell_kept(copies, capsys):
    name = NOTEBOOKS[0].name
    nb = nbformat.read(copies / name, as_version=4)
    parameters._parameters_cell(nb).source = "runs: int = 3\noutput: str = ''"
    nbformat.write(nb, copies / name)
    assert parameters.main(["--check"]) == 1
    assert capsys.readouterr().err.startswith(f"not current: {name}; run python -m prlib.paper.parameters")
    assert (copies / name).read_bytes() != NOTEBOOKS[0].read_bytes()  # --check writes nothing
    assert parameters.main([]) == 0
    assert capsys.readouterr().out == f"[parameters] rewrote the parameters cell of {name}\n"
    assert (copies / name).read_bytes() == NOTEBOOKS[0].read_bytes()  # outputs and other cells as committed
    assert not list(copies.glob(".*.tmp"))
    assert parameters.write(copies / name) is False  # current: not written again


def test_a_notebook_needs_exactly_one_parameters_cell():
    nb = _nb("cfg.runs")
    nb.cells[0].metadata["tags"] = []
    with pytest.raises(ValueError, match="expected one cell tagged 'parameters', found 0"):
        parameters.declared(nb)
