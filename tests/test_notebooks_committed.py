"""The committed notebooks are real, executed reproductions (nbval stays meaningful).

nbval (``--nbval-lax``) only compares the cells marked ``# NBVAL_CHECK_OUTPUT``
against their *committed* outputs, so a notebook committed without outputs
would pass vacuously.  Every committed ``notebooks/NN_*.ipynb`` must therefore
carry its outputs (no errors), have one ``parameters``-tagged cell of literal
assignments only (papermill injects the params/*.yaml values after it), and
be one of the notebooks ``make reproduce`` runs.
"""
import ast
import subprocess
from pathlib import Path

import nbformat
import pytest
import yaml

from prlib.paths import ROOT
from prlib.reproduce import notebooks

NB_DIR = ROOT / "notebooks"
#: Every notebook takes the paper's settings as parameters (params/paper.yaml).
PAPER_PARAMS = set(yaml.safe_load((ROOT / "params" / "paper.yaml").read_text()))


def committed_notebooks() -> list[Path]:
    """``notebooks/NN_*.ipynb`` tracked by git (all of them outside a checkout)."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z", "--", "notebooks"],
                             capture_output=True, check=True, text=True).stdout
        tracked = {ROOT / p for p in out.split("\0") if p}
    except (OSError, subprocess.CalledProcessError):
        tracked = None
    paths = sorted(NB_DIR.glob("[0-9][0-9]_*.ipynb"))
    return [p for p in paths if tracked is None or p in tracked]


def literal_assignment_problems(source: str, what: str) -> list[str]:
    """Problems of a cell that should hold only ``name = <literal>`` lines."""
    try:
        tree = ast.parse(source)
    except SyntaxError as exc:
        return [f"{what}: not valid Python ({exc.msg}, line {exc.lineno})"]
    problems = []
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            problems.append(f"{what}: line {node.lineno} is not an assignment "
                            f"({type(node).__name__}); move it to the next cell")
            continue
        if not all(isinstance(t, ast.Name) for t in targets):
            problems.append(f"{what}: line {node.lineno} assigns to something other than a name")
        try:
            ast.literal_eval(value)
        except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
            problems.append(f"{what}: line {node.lineno} assigns a non-literal "
                            f"({ast.unparse(value)}); derived values go in the next cell")
    return problems


def assigned_names(source: str) -> set[str]:
    names = set()
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else (
            [node.target] if isinstance(node, ast.AnnAssign) else [])
        names |= {t.id for t in targets if isinstance(t, ast.Name)}
    return names


def notebook_problems(nb) -> list[str]:
    """Everything that makes a notebook unfit to be committed (empty: fine)."""
    problems = []
    code = [c for c in nb.cells if c.cell_type == "code"]
    if not any(c.get("outputs") for c in code):
        problems.append("no code cell has outputs: execute it (python -m prlib.reproduce --only NN) "
                        "and commit the executed notebook")
    for i, c in enumerate(nb.cells):
        if c.cell_type != "code":
            continue
        if c.source.strip() and c.get("execution_count") is None:
            problems.append(f"cell {i} was never executed")
        for out in c.get("outputs", []):
            if out.get("output_type") == "error":
                problems.append(f"cell {i} holds an error output ({out.get('ename')})")
    tagged = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(tagged) != 1:
        problems.append(f"expected exactly one cell tagged 'parameters', found {len(tagged)}")
    for c in tagged:
        if c.cell_type != "code":
            problems.append("the 'parameters' cell is not a code cell")
            continue
        found = literal_assignment_problems(c.source, "parameters cell")
        problems += found
        if not found:
            missing = PAPER_PARAMS - assigned_names(c.source)
            if missing:
                problems.append(f"parameters cell: does not set {', '.join(sorted(missing))} "
                                "(the params/paper.yaml settings)")
    for c in nb.cells:  # papermill's injected cell must stay literal as well
        if "injected-parameters" in c.get("metadata", {}).get("tags", []):
            problems += literal_assignment_problems(c.source, "injected-parameters cell")
    return problems


# ---------------------------------------------------------------- the checker itself
def _notebook(params_src="runs = 10\nepisodes = 2000\nhorizon = 100\nalpha = 0.05\n"
                         "gamma = 0.95\nseed = 2013\nband = 'std'\n", tag="parameters",
              executed=True):
    nb = nbformat.v4.new_notebook()
    p = nbformat.v4.new_code_cell(params_src, metadata={"tags": [tag]})
    body = nbformat.v4.new_code_cell("print(runs * 2)")
    if executed:
        p.execution_count, body.execution_count = 1, 2
        body.outputs = [nbformat.v4.new_output("stream", name="stdout", text="20\n")]
    nb.cells = [nbformat.v4.new_markdown_cell("# Sec. 6"), p, body]
    return nb


def test_checker_accepts_an_executed_notebook_with_literal_parameters():
    assert notebook_problems(_notebook()) == []
    # comments, negative numbers, tuples, strings and annotations are literals too
    src = "# the paper's settings\nruns = 10\nepisodes: int = 2000\nhorizon = 100\n" \
          "alpha = 5e-2\ngamma = 0.95\nseed = 2013\ndelta = -0.1\ngoal = (18, 1)\nband = 'ci'\n"
    assert notebook_problems(_notebook(src)) == []


@pytest.mark.parametrize("nb, expect", [
    (_notebook(executed=False), "no code cell has outputs"),
    (_notebook(tag="setup"), "exactly one cell tagged 'parameters'"),
    (_notebook("runs = 10\nepisodes = 2 * 1000\nhorizon = 100\nalpha = 0.05\n"
               "gamma = 0.95\nseed = 2013\n"), "non-literal"),
    (_notebook("import numpy as np\nruns = 10\n"), "not an assignment"),
    (_notebook("runs = 10\nprint(runs)\n"), "not an assignment"),
    (_notebook("runs = 10\nepisodes = 2000\n"), "does not set alpha, band, gamma, horizon, seed"),
    (_notebook("runs = 10\nq.alpha = 1\n"), "other than a name"),
    (_notebook("runs = = 1\n"), "not valid Python"),
])
def test_checker_rejects(nb, expect):
    assert any(expect in p for p in notebook_problems(nb)), notebook_problems(nb)


def test_checker_rejects_error_outputs_and_unexecuted_cells():
    nb = _notebook()
    nb.cells[2].outputs.append(nbformat.v4.new_output(
        "error", ename="ValueError", evalue="x", traceback=[]))
    nb.cells.append(nbformat.v4.new_code_cell("1 + 1"))
    problems = notebook_problems(nb)
    assert any("error output (ValueError)" in p for p in problems)
    assert any("cell 3 was never executed" in p for p in problems)


# ---------------------------------------------------------------- the committed notebooks
_COMMITTED = committed_notebooks()
_NO_NOTEBOOKS = pytest.mark.skip(reason="no notebooks/NN_*.ipynb committed yet")


@pytest.mark.parametrize("path", [pytest.param(p, id=p.name) for p in _COMMITTED]
                         or [pytest.param(None, id="none", marks=_NO_NOTEBOOKS)])
def test_committed_notebook_is_executed_with_literal_parameters(path):
    nb = nbformat.read(path, as_version=4)
    problems = notebook_problems(nb)
    assert not problems, f"{path.name}:\n  " + "\n  ".join(problems)


def test_every_notebook_is_run_by_make_reproduce():
    present = sorted(p for p in NB_DIR.glob("*.ipynb"))
    if not present:
        pytest.skip("no notebooks in notebooks/ yet")
    run = set(notebooks())
    missed = [p.name for p in present if p not in run]
    assert not missed, (f"prlib.reproduce.notebooks() does not run {missed}: "
                        "name them NN_<section>.ipynb")
    assert all(p.parent == NB_DIR for p in run)
