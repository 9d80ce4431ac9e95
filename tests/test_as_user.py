"""prlib used as a new user would: installed with ``pip install .`` (not
editable) into a folder of its own, run from a scratch folder outside the checkout,
with the snippets of docs/using.md, PLPR on a map of one's own and a papermill run
of a notebook with ``-p output``.  Nothing may be written inside the checkout or the
installed package.

The snippets run as docs/using.md prints them, except that the paper's experiment of
Sec. 6.3 (``config.load("paper")``) runs at the ``smoke`` scale, to keep this test
at about a minute.  pip builds from a copy of the sources (an in-tree build would
write ``build/`` into the checkout); its build backend comes from the package
registry or pip's cache, and ``--no-deps`` uses this environment's numpy, numba ...
"""
import inspect
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from prlib.paper.paths import ROOT

SKIP_DIRS = {".venv", ".git", ".pytest_cache", ".hypothesis"}


def snapshot(top: Path) -> dict:
    """Every file under ``top`` with its size and modification time."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(top):
        dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS]
        for f in filenames:
            p = Path(dirpath, f)
            st = p.stat()
            out[str(p.relative_to(top))] = (st.st_size, st.st_mtime_ns)
    return out


def changed(before: dict, after: dict) -> list[str]:
    return sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))


def use_it_snippets() -> str:
    """Every python block of docs/using.md, in order, as one program."""
    text = (ROOT / "docs" / "using.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 4, "docs/using.md lost its snippets"
    return "\n".join(blocks)


@pytest.fixture(scope="module")
def user(tmp_path_factory):
    """An installed prlib (pip install .) and a scratch folder, both outside the checkout."""
    base = tmp_path_factory.mktemp("user")
    src, target, scratch = base / "src", base / "site", base / "scratch"
    src.mkdir()
    scratch.mkdir()
    for f in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / f, src / f)
    for d in ("prlib", "params"):
        shutil.copytree(ROOT / d, src / d, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                        "--no-deps", "--target", str(target), str(src)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PRLIB_", "NUMBA_CACHE"))}
    env.update(PYTHONPATH=str(target), XDG_CACHE_HOME=str(base / "home-cache"), PRLIB_PROGRESS="0",
               MPLBACKEND="Agg")
    return {"target": target, "pkg": target / "prlib", "scratch": scratch, "env": env,
            "checkout": snapshot(ROOT), "package": snapshot(target / "prlib")}


def run(user, *args, timeout=600, check=True):
    r = subprocess.run(list(args), cwd=user["scratch"], env=user["env"], capture_output=True, text=True,
                       timeout=timeout)
    if check:
        assert r.returncode == 0, (r.stdout[-3000:], r.stderr[-3000:])
    return r


def test_the_readme_snippets_run_from_a_scratch_folder(user):
    code = use_it_snippets().replace('config.load("paper")', 'config.load("smoke")')
    prog = ("import prlib, pathlib\n"
            f"assert pathlib.Path(prlib.__file__).is_relative_to({str(user['target'])!r}), prlib.__file__\n"
            + code
            + "\nimport pydoc\n"
            "assert config.load('paper') == config.PAPER and config.load('repetitions100').runs == 100\n"
            "assert 'probability of the *greedy* action' in pydoc.render_doc(config.ExplorationParams,\n"
            "                                                                 renderer=pydoc.plaintext)\n")
    r = run(user, sys.executable, "-c", prog)
    assert "Domain('fourrooms', 13x13, 4 rooms)" in r.stdout  # the own-map snippet ran to its end
    assert (user["scratch"] / "cache").is_dir()  # the experiment's cache: where the user stands
    assert f"[prlib] cache (PRLIB_CACHE moves it): {user['scratch'] / 'cache'}" in r.stdout


def test_plpr_sequence_on_a_map_of_ones_own(user):
    """PLPR over a task sequence on a custom map, the typed result the paper's experiment uses."""
    prog = textwrap.dedent("""
        import inspect, sys
        from prlib import library
        from prlib.settings import QParams
        from prlib.domain import Domain
        from prlib.library import PLPRRun
        rooms = Domain.from_text("rrr-rrr\\nrrrdrrr\\nrrr-rrr\\n--d-d--\\nrrr-rrr\\nrrrdrrr\\nrrr-rrr", name="mine")
        goals = [(0, 0), (6, 0), (0, 6), (6, 6)]
        kw = {"q": QParams(episodes=100)} if "q" in inspect.signature(library.plpr_sequence).parameters else {}
        run = library.plpr_sequence(goals, [0.0, 1.0], 2, domain=rooms, **kw)
        assert isinstance(run, PLPRRun), type(run)
        # Eq. 6 with delta = 0 never adds (W_max < 0 is impossible): only the first task is stored
        assert run.final_size(run.index(0.0)).tolist() == [1, 1], run.final_size(run.index(0.0))
        assert (run.final_size(run.index(1.0)) >= 1).all()
        print("OK")
    """)
    r = run(user, sys.executable, "-c", prog)
    assert "OK" in r.stdout


def test_a_notebook_runs_with_papermill_and_output(user):
    nb = ROOT / "notebooks" / "01_domain_and_baselines.ipynb"
    help_text = run(user, sys.executable, "-m", "papermill", "--help-notebook", str(nb)).stdout
    assert re.search(r"^\s+runs: int \(default 10\)\s+\S", help_text, re.M), help_text
    assert re.search(r"^\s+output: str \(default \"\"\)\s+where figures and claims go", help_text, re.M)
    assert "past_episodes" not in help_text  # notebook 01 does not read it
    r = run(user, sys.executable, "-m", "papermill", str(nb), "out.ipynb", "-p", "runs", "2",
            "-p", "episodes", "200", "-p", "output", "my-run", "--kernel", "python3")
    out = user["scratch"] / "my-run"
    assert (out / "fig02_exploration_baselines.png").is_file() and (out / "claims" / "01.json").is_file()
    assert f"figures and claims go to: {out}" in (user["scratch"] / "out.ipynb").read_text()
    refused = run(user, sys.executable, "-m", "papermill", str(nb), "no.ipynb", "-p", "past_episodes", "10",
                  "--kernel", "python3", check=False)
    assert refused.returncode != 0
    assert "ConfigError: notebook parameters: this notebook does not read 'past_episodes'" in refused.stderr


def test_nothing_was_written_inside_the_checkout_or_the_package(user):
    """Last in this module: after the snippets, PLPR and papermill above."""
    assert changed(user["checkout"], snapshot(ROOT)) == []
    assert changed(user["package"], snapshot(user["pkg"])) == []
