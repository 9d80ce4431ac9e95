"""The committed notebooks are real, executed reproductions (nbval stays meaningful),
and thin, reader-first documents.

nbval (``--nbval-lax``) only compares the cells marked ``# NBVAL_CHECK_OUTPUT``
against their *committed* outputs, so a notebook committed without outputs
would pass vacuously.  Every committed ``notebooks/NN_*.ipynb`` must therefore
carry its outputs (no errors), have one ``parameters``-tagged cell that sets the
settings the notebook reads at the paper's values, each with its type, as
``python -m prlib.paper.parameters`` generates it from the configuration (papermill
injects other values after it),
keep its code cells short and its markdown cells' prose short, show no machine path
in any output, have at most one conventions section, and be one of the notebooks
``make reproduce`` runs.
"""
import ast
import re
import subprocess
from pathlib import Path

import nbformat
import pytest
import yaml

from prlib.paper import parameters
from prlib.paper.config import KEYS, PARAMS_DIR
from prlib.paper.paths import ROOT
from prlib.paper.reproduce import notebooks

NB_DIR = ROOT / "notebooks"
#: Every key of params/paper.yaml, plus where the output goes (the checker's own tests).
PAPER_PARAMS = {**yaml.safe_load((PARAMS_DIR / "paper.yaml").read_text()), "output": ""}
#: Longest code cell (lines) of a thin notebook, the parameters cell aside.
MAX_CELL_LINES = 15
#: Most characters of prose in one markdown cell (fenced code, $$ equations and table rows
#: aside): a longer one is split, or its detail moved to a page of docs/.
MAX_PROSE = 1000
#: What a machine path in an output looks like.
MACHINE_PATH = re.compile(r"(?<![\w.])/(?:work|home|root|tmp|Users|mnt|opt|var)/\S*|[A-Z]:\\\\")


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


def assigned_values(source: str) -> dict:
    values = {}
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else (
            [node.target] if isinstance(node, ast.AnnAssign) else [])
        for t in targets:
            if isinstance(t, ast.Name):
                values[t.id] = ast.literal_eval(node.value)
    return values


def notebook_problems(nb, expected: dict | None = None) -> list[str]:
    """Everything that makes a notebook unfit to be committed (empty: fine).  ``expected``:
    what its parameters cell must set (default: the settings the notebook reads, at the
    paper's values, :func:`prlib.paper.parameters.values`)."""
    expected = parameters.values(nb) if expected is None else expected
    problems = []
    code = [c for c in nb.cells if c.cell_type == "code"]
    if not any(c.get("outputs") for c in code):
        problems.append("no code cell has outputs: execute it (python -m prlib.paper.reproduce --only NN) "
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
            got = assigned_values(c.source)
            missing = [k for k in expected if k not in got]
            extra = [k for k in got if k not in expected]
            differ = [k for k in expected if k in got and got[k] != expected[k]]
            bare = [n.targets[0].id for n in ast.parse(c.source).body if isinstance(n, ast.Assign)]
            if missing:
                problems.append(f"parameters cell: does not set {', '.join(missing)} "
                                "(a setting the notebook reads; python -m prlib.paper.parameters)")
            if extra:
                problems.append(f"parameters cell: sets {', '.join(extra)}, "
                                + ("not a setting this notebook reads" if all(k in KEYS for k in extra)
                                   else "not in params/paper.yaml"))
            if differ:
                problems.append(f"parameters cell: {', '.join(differ)} differ from params/paper.yaml")
            if bare:
                problems.append(f"parameters cell: {', '.join(bare)} without a type annotation "
                                "(runs: int = 10), so papermill --help-notebook shows no type")
    for i, c in enumerate(nb.cells):
        if c.cell_type == "code" and c not in tagged and \
                "injected-parameters" not in c.get("metadata", {}).get("tags", []):
            n = len(c.source.strip().splitlines())
            if n > MAX_CELL_LINES:
                problems.append(f"cell {i} has {n} lines of code (a thin notebook keeps <= {MAX_CELL_LINES})")
        for out in c.get("outputs", []):
            text = "".join(out.get("text", "")) + "".join(
                "".join(v) for k, v in out.get("data", {}).items() if k.startswith("text/"))
            m = MACHINE_PATH.search(text)
            if m:
                problems.append(f"cell {i} shows a machine path in its output ({m.group(0)[:40]})")
    headings = [ln for c in nb.cells if c.cell_type == "markdown" for ln in c.source.splitlines()
                if ln.startswith("#") and "convention" in ln.lower()]
    if len(headings) > 1:
        problems.append(f"{len(headings)} conventions sections (at most one, pointing to docs/readings.md)")
    for c in nb.cells:  # papermill's injected cell must stay literal as well
        if "injected-parameters" in c.get("metadata", {}).get("tags", []):
            problems += literal_assignment_problems(c.source, "injected-parameters cell")
    return problems


def prose(source: str) -> str:
    """The prose of a markdown cell: its text without fenced code blocks, ``$$`` equations
    (on one line or several) and table rows."""
    kept, fence, equation = [], False, False
    for line in source.splitlines():
        s = line.strip()
        if s.startswith(("```", "~~~")):
            fence = not fence
            continue
        if fence:
            continue
        if s.startswith("$$") or (equation and "$$" in s):
            if not (s.startswith("$$") and s.count("$$") >= 2):
                equation = not equation
            continue
        if equation or s.startswith("|"):
            continue
        kept.append(line)
    return "\n".join(kept).strip()


# ---------------------------------------------------------------- the checker itself
def _params_src(**changes) -> str:
    values = {**PAPER_PARAMS, **changes}
    return "\n".join(f"{k}: {type(v).__name__} = {v!r}" for k, v in values.items() if v is not None) + "\n"


def _notebook(params_src=None, tag="parameters", executed=True, body_src="print(runs * 2)",
              output="20\n", markdown=("# Sec. 6",)):
    nb = nbformat.v4.new_notebook()
    p = nbformat.v4.new_code_cell(_params_src() if params_src is None else params_src,
                                  metadata={"tags": [tag]})
    body = nbformat.v4.new_code_cell(body_src)
    if executed:
        p.execution_count, body.execution_count = 1, 2
        body.outputs = [nbformat.v4.new_output("stream", name="stdout", text=output)]
    nb.cells = [nbformat.v4.new_markdown_cell(m) for m in markdown] + [p, body]
    return nb


def test_checker_accepts_an_executed_thin_notebook():
    assert notebook_problems(_notebook(), PAPER_PARAMS) == []


@pytest.mark.parametrize("nb, expect", [
    (_notebook(executed=False), "no code cell has outputs"),
    (_notebook(tag="setup"), "exactly one cell tagged 'parameters'"),
    (_notebook(_params_src() + "episodes2 = 2 * 1000\n"), "non-literal"),
    (_notebook("import numpy as np\n" + _params_src()), "not an assignment"),
    (_notebook(_params_src(alpha=None)), "does not set alpha"),
    (_notebook(_params_src(episodes=200)), "episodes differ from params/paper.yaml"),
    (_notebook(_params_src() + "window2: int = 3\n"), "sets window2, not in params/paper.yaml"),
    (_notebook(_params_src() + "runs2 = 3\n"), "runs2 without a type annotation"),
    (_notebook(_params_src() + "q.alpha = 1\n"), "other than a name"),
    (_notebook("runs = = 1\n"), "not valid Python"),
    (_notebook(body_src="\n".join(f"x{i} = {i}" for i in range(16))), "16 lines of code"),
    (_notebook(output="saved to " + "/wor" + "k/main/figures/fig.png\n"), "machine path"),
    (_notebook(markdown=("## Conventions", "## More conventions")), "2 conventions sections"),
])
def test_checker_rejects(nb, expect):
    problems = notebook_problems(nb, PAPER_PARAMS)
    assert any(expect in p for p in problems), problems


def test_checker_rejects_a_setting_the_notebook_does_not_read():
    """The expected settings of a notebook come from its code: a body that reads nothing
    of the configuration expects only output."""
    nb = _notebook()
    problems = notebook_problems(nb)
    assert any("not a setting this notebook reads" in p for p in problems), problems
    nb = _notebook(params_src='output: str = ""\n', body_src="cfg.q.episodes")
    assert any("does not set episodes" in p for p in notebook_problems(nb))


def test_checker_rejects_error_outputs_and_unexecuted_cells():
    nb = _notebook()
    nb.cells[-1].outputs.append(nbformat.v4.new_output(
        "error", ename="ValueError", evalue="x", traceback=[]))
    nb.cells.append(nbformat.v4.new_code_cell("1 + 1"))
    problems = notebook_problems(nb, PAPER_PARAMS)
    assert any("error output (ValueError)" in p for p in problems)
    assert any("was never executed" in p for p in problems)


# ---------------------------------------------------------------- the committed notebooks
_COMMITTED = committed_notebooks()
_NO_NOTEBOOKS = pytest.mark.skip(reason="no notebooks/NN_*.ipynb committed yet")


@pytest.mark.parametrize("path", [pytest.param(p, id=p.name) for p in _COMMITTED]
                         or [pytest.param(None, id="none", marks=_NO_NOTEBOOKS)])
def test_committed_notebook_is_executed_with_literal_parameters(path):
    nb = nbformat.read(path, as_version=4)
    problems = notebook_problems(nb)
    assert not problems, f"{path.name}:\n  " + "\n  ".join(problems)


@pytest.mark.parametrize("path", [pytest.param(p, id=p.name) for p in _COMMITTED]
                         or [pytest.param(None, id="none", marks=_NO_NOTEBOOKS)])
def test_committed_parameters_cell_is_the_generated_one(path):
    """The cell is exactly what python -m prlib.paper.parameters writes from the configuration and
    the notebook's code (so a new field or default is one command away)."""
    nb = nbformat.read(path, as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    assert cell.source == parameters.cell(nb), f"{path.name}: run python -m prlib.paper.parameters"


def test_every_notebook_is_run_by_make_reproduce():
    present = sorted(p for p in NB_DIR.glob("*.ipynb"))
    if not present:
        pytest.skip("no notebooks in notebooks/ yet")
    run = set(notebooks())
    missed = [p.name for p in present if p not in run]
    assert not missed, (f"prlib.paper.reproduce.notebooks() does not run {missed}: "
                        "name them NN_<section>.ipynb")
    assert all(p.parent == NB_DIR for p in run)


def test_prose_leaves_out_code_equations_and_tables():
    src = ("Some words.\n\n```python\n" + "x = 1\n" * 300 + "```\n\n$$\n" + "a + b\n" * 300
           + "$$\n\n$$W = 1$$\n\n| a | b |\n| --- | --- |\n" + "| x | y |\n" * 300 + "\nMore words.")
    assert prose(src).split() == ["Some", "words.", "More", "words."]
    assert len(prose("w " * 600)) > MAX_PROSE


@pytest.mark.parametrize("path", [pytest.param(p, id=p.name) for p in _COMMITTED]
                         or [pytest.param(None, id="none", marks=_NO_NOTEBOOKS)])
def test_markdown_cells_hold_at_most_1000_characters_of_prose(path):
    nb = nbformat.read(path, as_version=4)
    long = [f"cell {i}: {len(prose(c.source))} characters" for i, c in enumerate(nb.cells)
            if c.cell_type == "markdown" and len(prose(c.source)) > MAX_PROSE]
    assert not long, (f"{path.name}: markdown cells over {MAX_PROSE} characters of prose "
                      "(split them, or move the detail to docs/):\n  " + "\n  ".join(long))
