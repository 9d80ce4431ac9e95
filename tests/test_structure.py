"""The package's structure: two layers, the algorithms (prlib/) under the reproduction of the
paper (prlib/paper/), one way down; no import cycle anywhere in prlib, not even one hidden in
a function-level import; gymnasium imported only by prlib.envs; no class that passes for
another."""
import ast
from pathlib import Path

import prlib

PKG = Path(prlib.__file__).parent


def module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports(path: Path) -> set[str]:
    """Every prlib module ``path`` imports, at module level or inside a function."""
    me = module_name(path)
    package = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("prlib")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("prlib"):
                continue
            for a in node.names:  # "from . import x" may name a submodule
                sub = f"{mod}.{a.name}"
                out.add(sub if (PKG.parent / sub.replace(".", "/")).with_suffix(".py").exists()
                        or (PKG.parent / sub.replace(".", "/")).is_dir() else mod)
    out.discard(me)
    return out


def graph() -> dict:
    return {module_name(p): imports(p) for p in PKG.rglob("*.py")}


def find_cycle(g: dict):
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(g.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                c = visit(m)
                if c:
                    return c
        state[n] = 2
        stack.pop()
        return None

    for n in sorted(g):
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None


def test_no_import_cycle_in_prlib():
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_only_envs_imports_gymnasium():
    users = [module_name(p) for p in PKG.rglob("*.py") if "gymnasium" in {
        (n.names[0].name if isinstance(n, ast.Import) else n.module or "").split(".")[0]
        for n in ast.walk(ast.parse(p.read_text())) if isinstance(n, (ast.Import, ast.ImportFrom))}]
    assert users == ["prlib.envs"]


def test_one_jitted_module():
    jitted = [module_name(p) for p in PKG.rglob("*.py") if "from numba import" in p.read_text()
              and ("njit" in p.read_text() or "@jit" in p.read_text())]
    assert jitted == ["prlib.kernels"]


def test_the_algorithms_import_nothing_of_the_reproduction():
    """Every module outside prlib/paper/ (kernels, exploration, reuse, library, domain, theory,
    transfer, envs, settings ...) imports no module of prlib.paper, at any depth of the file."""
    g = graph()
    crossing = {m: sorted(i for i in imps if i == "prlib.paper" or i.startswith("prlib.paper."))
                for m, imps in g.items() if not m.startswith("prlib.paper")}
    assert {m: i for m, i in crossing.items() if i} == {}
    assert "prlib.paper.experiments.factorial" in g and "prlib.kernels" in g  # the graph sees both layers


def test_the_layer_check_sees_a_crossing(tmp_path):
    """imports() resolves a relative import out of the algorithms into prlib.paper."""
    f = PKG / "_probe_layer.py"
    f.write_text("from .paper.experiments import base\n")
    try:
        assert "prlib.paper.experiments.base" in imports(f)
    finally:
        f.unlink()


def test_no_class_overrides_its_class():
    """No ``__class__`` property or assignment in prlib: a view of a section says what it
    shows (``view_of``) instead of passing for it."""
    users = [module_name(p) for p in PKG.rglob("*.py")
             if any(isinstance(n, (ast.FunctionDef, ast.Assign)) and (
                 getattr(n, "name", None) == "__class__"
                 or any(getattr(t, "attr", getattr(t, "id", None)) == "__class__" for t in getattr(n, "targets", ())))
                 for n in ast.walk(ast.parse(p.read_text())))]
    assert users == []
