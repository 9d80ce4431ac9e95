"""The reproduction run (prlib.paper.reproduce): `make reproduce` killed mid-way resumes
(finished experiments are not recomputed, unfinished ones are, and the results equal an
uninterrupted run), and a notebook run with other parameters writes under build/, never
the committed figures/ or notebooks/."""
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from prlib.paper.paths import ROOT
from prlib.paper.reproduce import OWN_TARGET, notebooks

pytestmark = pytest.mark.skipif(len(notebooks()) < 2, reason="needs at least two notebooks")


def _cmd(out):
    return [sys.executable, "-m", "prlib.paper.reproduce", "--params", str(ROOT / "params" / "smoke.yaml"),
            "--output", str(out)]


def _env(cache):
    env = {k: v for k, v in os.environ.items() if k != "PRLIB_OUTPUT"}  # --output decides
    return dict(env, PRLIB_CACHE=str(cache), CI="true", PRLIB_PROGRESS="0")


def _arrays(cache):
    out = {}
    for f in sorted(cache.glob("*.npz")):
        with np.load(f, allow_pickle=False) as z:
            out[f.name] = {k: z[k] for k in z.files if k != "__meta__"}
    return out


def test_killed_reproduce_resumes(tmp_path):
    cache, run = tmp_path / "cache", tmp_path / "run"
    first = notebooks()[0].stem[:2]
    marker = run / "figures" / "claims" / f"{first}.json"
    p = subprocess.Popen(_cmd(run), env=_env(cache), cwd=ROOT, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 300
        while not marker.exists() and p.poll() is None and time.time() < deadline:
            time.sleep(0.05)
        assert p.poll() is None, "reproduce finished (or failed) before it could be interrupted"
        assert marker.exists(), "the first notebook did not finish within 300 s"
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # the kernel too
        p.wait()
    done = {f.name: f.stat().st_mtime_ns for f in cache.glob("*.npz")}
    assert done, "the first notebook cached nothing"

    subprocess.run(_cmd(run), env=_env(cache), cwd=ROOT, check=True, capture_output=True)
    after = {f.name: f.stat().st_mtime_ns for f in cache.glob("*.npz")}
    assert all(after[name] == t for name, t in done.items()), "a finished experiment was recomputed"
    assert len(after) > len(done), "the unfinished experiments were not computed"

    ref_cache, ref = tmp_path / "ref-cache", tmp_path / "ref"
    subprocess.run(_cmd(ref), env=_env(ref_cache), cwd=ROOT, check=True, capture_output=True)
    a, b = _arrays(cache), _arrays(ref_cache)
    assert a.keys() == b.keys()
    for name in a:
        for k in a[name]:
            x, y = a[name][k], b[name][k]
            assert np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"), (name, k)
    claims_a = json.loads((run / "figures" / "claims.json").read_text())
    claims_b = json.loads((ref / "figures" / "claims.json").read_text())
    assert claims_a == claims_b and claims_a
    figs = sorted(f.name for f in (ref / "figures").glob("*.png"))
    assert figs == sorted(f.name for f in (run / "figures").glob("*.png"))
    for f in figs:
        assert (run / "figures" / f).read_bytes() == (ref / "figures" / f).read_bytes(), f
    # the executed notebooks keep no clock time or duration: the same cells, the same metadata
    nbs = sorted(f.name for f in (ref / "notebooks").glob("*.ipynb"))
    assert nbs == [nb.name for nb in notebooks() if nb.name[:2] not in OWN_TARGET]
    for f in nbs:
        a, b = (_computed(d / "notebooks" / f) for d in (run, ref))
        assert a == b, f
        assert not re.search(r'"(start_time|end_time|duration|iopub\.[a-z_.]+|shell\.execute_reply)"',
                             (ref / "notebooks" / f).read_text()), f
    # the machine's timings go beside them, never into the figures
    assert "seconds" in json.loads((ref / "timings.json").read_text())
    assert not (ref / "figures" / "timings.json").exists()


def _computed(path):
    """An executed notebook but papermill's injected parameters and the output folder each
    notebook prints (they name the run's --output)."""
    nb = json.loads(path.read_text())
    cells = [c for c in nb["cells"] if "injected-parameters" not in c["metadata"].get("tags", [])]
    for c in cells:
        for out in c.get("outputs", []):
            if out.get("output_type") == "stream":
                out["text"] = [t for t in out["text"] if not t.startswith("[prlib] figures and claims go to: ")]
    meta = {k: v for k, v in nb["metadata"].get("papermill", {}).items() if k not in ("parameters", "output_path")}
    return cells, {**nb["metadata"], "papermill": meta}


def _figures_state():
    from prlib.paper.paths import FIGURES

    return {p: p.read_bytes() for p in sorted(FIGURES.rglob("*")) if p.is_file()}


def _git_status():
    return subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--", "figures", "notebooks"],
                          capture_output=True, text=True).stdout


def test_other_parameters_never_write_the_committed_figures(tmp_path):
    """papermill with other parameters (as a user would run it) writes under build/,
    chosen by the notebook from its own parameters: figures/ and notebooks/ stay as they were."""
    import shutil

    from prlib.paper import config
    from prlib.paper.paths import BUILD, run_name

    cfg = config.from_flat({"runs": 3, "episodes": 200})
    out_dir = BUILD / run_name(cfg)
    before, status = _figures_state(), _git_status()
    env = {k: v for k, v in os.environ.items() if k != "PRLIB_OUTPUT"}
    env.update(PRLIB_CACHE=str(tmp_path / "cache"), PRLIB_PROGRESS="0")
    try:
        subprocess.run([sys.executable, "-m", "papermill", str(ROOT / "notebooks" / "01_domain_and_baselines.ipynb"),
                        str(tmp_path / "out.ipynb"), "-p", "runs", "3", "-p", "episodes", "200"],
                       env=env, cwd=ROOT, check=True, capture_output=True, timeout=300)
        assert _figures_state() == before and _git_status() == status
        assert (out_dir / "figures" / "fig02_exploration_baselines.png").exists()
        assert (out_dir / "figures" / "claims" / "01.json").exists()
    finally:
        shutil.rmtree(out_dir, ignore_errors=True)
