"""Test set-up: figures, claims and caches go to a temporary folder, so the
suite (the notebooks under nbval included) never overwrites the committed
figures nor reuses the developer's cache."""
import atexit
import os
import shutil
import tempfile

import pytest

_TMP = tempfile.mkdtemp(prefix="prlib-test-")
atexit.register(shutil.rmtree, _TMP, ignore_errors=True)
os.environ.setdefault("PRLIB_OUTPUT", os.path.join(_TMP, "figures"))
os.environ.setdefault("PRLIB_CACHE", os.path.join(_TMP, "cache"))
os.environ.setdefault("PRLIB_PROGRESS", "0")
os.environ.setdefault("MPLBACKEND", "Agg")

#: Notebook 08 runs under its own make target (``make beyond-structure``: minutes at the
#: paper's scale, beyond ``make test``'s budget), as the 100-repetition run does; its
#: committed outputs are checked by tests/test_notebooks_committed.py, and its office
#: score at delta = 0.25 is recomputed by tests/test_beyond_structure.py.
collect_ignore = ["notebooks/08_beyond_structure.ipynb"]


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """Stand in a folder outside the checkout, with no test redirect of the output or cache."""
    monkeypatch.delenv("PRLIB_OUTPUT", raising=False)
    monkeypatch.delenv("PRLIB_CACHE", raising=False)
    monkeypatch.chdir(tmp_path)
    yield tmp_path
