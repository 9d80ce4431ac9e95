"""The notebooks' parameters cells, generated from the configuration.

Each notebook's ``parameters`` cell holds only the settings that notebook reads,
at the paper's values (:data:`prlib.paper.config.PAPER`), each with its type and the
comment of ``params/paper.yaml``, so that ``papermill --help-notebook`` lists
them with their types; then ``output``, where its figures and claims go.  What
a notebook reads is derived from its code: the configuration fields read by the
experiments of the ``prlib.paper.experiments`` modules it imports (and the experiments
they build on), and every ``cfg.<field>`` its cells use.  A papermill ``-p`` for
a setting the notebook does not read is refused (:func:`prlib.paper.config.from_namespace`).

After a change to the configuration (a new field, another default) or to what a
notebook reads, regenerate every cell with one command::

    python -m prlib.paper.parameters          # or: make parameters
    python -m prlib.paper.parameters --check  # exit 1 if a cell is not current
"""
from __future__ import annotations

import argparse
import ast
import importlib
import re
import sys
from dataclasses import fields
from pathlib import Path

from . import config
from .config import KEYS, PAPER, Config, field_docs
from .paths import ROOT

NOTEBOOKS = ROOT / "notebooks"

#: Methods and properties of Config a notebook may call, and the fields they read.
CONFIG_USES = {"flip": ("readings",), "with_readings": ("readings",), "domain": ("map",),
               "pick": (), "flat": (), "key": ()}
OUTPUT_LINE = ('output: str = ""  # where figures and claims go, relative to the working directory '
               '("": figures/ for the paper\'s settings in a checkout, else build/<name>/figures)')
HEADER = ("# Parameters: the settings this notebook reads, at the paper's values (params/paper.yaml).\n"
          "# papermill -p KEY VALUE overrides one (any other key is refused); -p output DIR moves\n"
          "# the figures and claims.  Generated: python -m prlib.paper.parameters\n")
_SKIP_TAGS = ("parameters", "injected-parameters")


def _code(nb) -> list[ast.Module]:
    trees = []
    for c in nb.cells:
        if c.cell_type != "code" or set(c.get("metadata", {}).get("tags", [])) & set(_SKIP_TAGS):
            continue
        src = "\n".join(ln for ln in c.source.splitlines() if not ln.lstrip().startswith(("%", "!")))
        trees.append(ast.parse(src))
    return trees


def _experiments(module) -> list:
    from .experiments.base import Experiment

    out, todo = [], [v for v in vars(module).values() if isinstance(v, Experiment)]
    while todo:
        e = todo.pop()
        if e not in out:
            out.append(e)
            todo += list(e.needs)
    return out


def _cfg_paths(tree) -> set[str]:
    """``a`` or ``a.b`` of every ``cfg.a`` / ``cfg.a.b`` in the code."""
    paths = set()
    inner = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    for node in ast.walk(tree):
        if id(node) in inner:  # part of a longer chain: cfg.q of cfg.q.episodes
            continue
        chain = []
        while isinstance(node, ast.Attribute):
            chain.append(node.attr)
            node = node.value
        if isinstance(node, ast.Name) and node.id == "cfg" and chain:
            chain.reverse()
            paths.add(".".join(chain[:2]))
    return paths


def _expand(path: str) -> list[str]:
    """Flat keys of a read path: a top-level field, a section, ``section.field``."""
    top, _, name = path.partition(".")
    if top in CONFIG_USES:
        return [k for p in CONFIG_USES[top] for k in _expand(p)]
    f = {f.name: f for f in fields(Config)}.get(top)
    if f is None:
        raise ValueError(f"cfg.{path}: {top!r} is no field of the configuration")
    if top not in config._SECTIONS:
        return [top]
    section = [g.name for g in fields(config._SECTIONS[top])]
    return [name] if name in section else section  # a property (readings.name) reads them all


def reads(nb) -> list[str]:
    """The flat keys notebook ``nb`` (a path or an nbformat node) reads, in the order of
    :data:`prlib.paper.config.KEYS`."""
    nb = _read(nb)
    paths: set[str] = set()
    for tree in _code(nb):
        paths |= _cfg_paths(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("prlib.paper.experiments"):
                names = [node.module] if node.module != "prlib.paper.experiments" else \
                    [f"prlib.paper.experiments.{a.name}" for a in node.names]
                for m in names:
                    for e in _experiments(importlib.import_module(m)):
                        paths |= {"seed", *e.reads}
    keys = {k for p in paths for k in _expand(p)}
    return [k for k in KEYS if k in keys]


def _read(nb):
    import nbformat

    return nbformat.read(nb, as_version=4) if isinstance(nb, (str, Path)) else nb


def _comments() -> dict:
    """The inline comment of each key of params/paper.yaml."""
    out = {}
    for ln in (config.PARAMS_DIR / "paper.yaml").read_text(encoding="utf-8").splitlines():
        m = re.match(r"^(\w+):[^#]*#\s*(.*)$", ln)
        if m:
            out[m.group(1)] = m.group(2).strip()
    return out


def _type(value) -> str:
    return "list" if isinstance(value, (list, tuple)) else type(value).__name__


def values(nb) -> dict:
    """What the parameters cell of ``nb`` sets: its keys at the paper's values, and output."""
    paper = PAPER.flat()
    return {**{k: paper[k] for k in reads(nb)}, "output": ""}


def cell(nb) -> str:
    """The parameters cell of notebook ``nb``, generated."""
    paper, comments = PAPER.flat(), _comments()
    lines = []
    for k in reads(nb):
        section, name = KEYS[k]
        doc = comments.get(k) or field_docs(config._SECTIONS[section] if section else Config)
        doc = doc if isinstance(doc, str) else doc.get(name, "").split(". ")[0]
        lines.append(f"{f'{k}: {_type(paper[k])} = {paper[k]!r}':<34}  # {doc}")
    return HEADER + "\n".join(lines + [OUTPUT_LINE])


def _parameters_cell(nb):
    tagged = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(tagged) != 1:
        raise ValueError(f"expected one cell tagged 'parameters', found {len(tagged)}")
    return tagged[0]


def declared(nb) -> list[str]:
    """The names the parameters cell of ``nb`` sets (what papermill may override)."""
    tree = ast.parse(_parameters_cell(_read(nb)).source)
    return [n.target.id for n in tree.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)] \
        + [t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)]


def write(path: Path) -> bool:
    """Regenerate the parameters cell of the notebook at ``path`` (nbformat; outputs kept).
    True if it changed."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    c = _parameters_cell(nb)
    new = cell(nb)
    if c.source == new:
        return False
    c.source = new
    tmp = path.with_name(f".{path.name}.tmp")
    nbformat.write(nb, tmp)
    tmp.replace(path)
    return True


def notebooks() -> list[Path]:
    """The notebooks ``make reproduce`` runs: ``notebooks/NN_*.ipynb``."""
    return sorted(p for p in NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Regenerate every notebook's parameters cell from the configuration.")
    ap.add_argument("--check", action="store_true", help="only check: exit 1 if a cell is not current")
    args = ap.parse_args(argv)
    stale = []
    for p in notebooks():
        if args.check:
            if _parameters_cell(_read(p)).source != cell(p):
                stale.append(p.name)
        elif write(p):
            print(f"[parameters] rewrote the parameters cell of {p.name}")
    if stale:
        print(f"not current: {', '.join(stale)}; run python -m prlib.paper.parameters", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
