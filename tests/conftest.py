"""Test set-up: figures, claims and caches go to a temporary folder, so the
suite never overwrites the committed figures; kernels run on both cores."""
import os
import tempfile

_TMP = tempfile.mkdtemp(prefix="prlib-test-")
os.environ.setdefault("PRLIB_OUTPUT", os.path.join(_TMP, "figures"))
os.environ.setdefault("PRLIB_CACHE", os.path.join(_TMP, "cache"))
os.environ.setdefault("PRLIB_PROGRESS", "0")
os.environ.setdefault("MPLBACKEND", "Agg")
