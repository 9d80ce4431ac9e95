"""The public API as a researcher calls it: one-call answers by task (policy_gain,
reuse_gain, evaluate, plpr) on any map, what help() shows of them, the one-line errors of
a call that mixes maps, and what pip installs (every subpackage, the params files, the
gymnasium extra)."""
import os
import pydoc
import subprocess
import sys

import numpy as np
import pytest

from prlib import reuse
from prlib.paper import paths
from prlib.paper.config import QParams
from prlib.domain import OFFICE, Domain, Task, load_map
from prlib.library import PolicyLibrary, plpr, plpr_step

#: A 1 x 2 corridor: goal on the right cell, so "always East" reaches it and "always West" never.
TWO = Domain.from_text("cc", name="two")
EAST, WEST = np.full(TWO.n_states, 1, np.int8), np.full(TWO.n_states, 3, np.int8)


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


# ---------------------------------------------------------------- what help() shows
def test_domain_repr_is_one_line_and_help_does_not_print_the_grid():
    assert repr(OFFICE) == "Domain('office', 24x21, 15 rooms)"
    rows = [r for r in OFFICE.text.splitlines() if set(r) != {"-"}]
    for obj in (reuse.evaluate, PolicyLibrary, plpr_step):
        text = pydoc.render_doc(obj, renderer=pydoc.plaintext)
        assert not any(r in text for r in rows)
        assert obj is reuse.evaluate or "Domain('office', 24x21, 15 rooms)" in text
    assert "legend" in Domain.__doc__ and "``-`` wall" in Domain.from_text.__doc__
    assert Domain.from_file.__doc__ and Domain.from_text(OFFICE.text).text == OFFICE.text


# ---------------------------------------------------------------- one-line errors, installation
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
