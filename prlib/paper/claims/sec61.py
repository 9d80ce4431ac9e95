"""Claim C5 (Sec. 6.1, Fig. 3): who chooses the action at each step of a pi-reuse
episode with H = 100, psi = 1, upsilon = 0.95 and epsilon = 1 - psi_h.

The evidence is :func:`prlib.paper.experiments.sec61_pi_reuse.sources`: the actions
of ``measure_runs`` one-episode runs per step, measured in the kernel, beside
the formula.  The rule was fixed from the paper's words (Sec. 6.1) before the
measurement was run; it does not depend on any reading of
:class:`prlib.settings.Readings` (the measurement never moves the robot).
"""
from __future__ import annotations

import numpy as np

from . import frame, records
from .table import constant
from .rules import mean_se

#: Steps that make "the initial steps" and "the final steps" of an episode (of H = 100).
C5_STEPS = constant("C5", "C5_STEPS")


def _z(res) -> np.ndarray:
    """|f - p| / sd per step and action; p = 0 or 1 (sd = 0) needs f = p exactly."""
    p = res.action_probabilities()
    f = res.freq
    sd = np.sqrt(p * (1 - p) / res.runs)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(sd > 0, np.abs(f - p) / np.where(sd > 0, sd, 1.0),
                        np.where(np.isclose(f, p, rtol=0, atol=1e-12), 0.0, np.inf))


def values(res) -> dict:
    """Fig. 3's measured values, once (claim id -> name -> value; none is per run: C5's parts
    are exact): the largest binomial z of a measured action frequency against Eq. 2, the
    past policy's share at each of the first :data:`C5_STEPS` steps, the new policy's at each
    of the last, and the shares at h = 1 and h = H."""
    z = _z(res)
    k = min(C5_STEPS, res.counts.shape[0])
    return {"C5": {"fixed:max_z": np.float64(z.max()), "fixed:past_first": res.past[:k],
                   "fixed:new_last": res.new[-k:], "fixed:runs": np.int64(res.runs),
                   "fixed:past_h1": np.float64(res.past[0]), "fixed:new_h_last": np.float64(res.new[-1])}}


def check(res) -> list[dict]:
    """C5 from :func:`prlib.paper.experiments.sec61_pi_reuse.sources`' result."""
    if res.runs < 2:
        raise ValueError("res: the verdict needs at least 2 measured episodes per step")
    return records(values(res))


def _share(res, h: int, action: int) -> np.ndarray:
    """Per-episode values whose mean is a source's estimated share at step h: 1 for the
    source's own action (N past, E new), -1/2 for S and W (the random quarter taken off)."""
    c = res.counts[h]
    return np.repeat([1.0, -0.5, 0.0], [c[action], c[2] + c[3], res.runs - c[action] - c[2] - c[3]])


def numbers(res, per_run: bool = False) -> dict:
    """The key numbers of the readings matrix: the past policy's share at step 10
    (``fig3_past_step10``) and the new policy's at the last step (``fig3_new_last``)."""
    H = res.counts.shape[0]
    return {"fig3_past_step10": mean_se(_share(res, min(C5_STEPS, H) - 1, 0), per_run),
            "fig3_new_last": mean_se(_share(res, H - 1, 1), per_run)}


def table(res, steps=(1, 5, 10, 20, 40, 60, 100)):
    """Fig. 3 at a few steps h (counted from 1, as Table 1): each source's probability by the
    formula (the paper's curves) beside the measured share."""
    H = res.counts.shape[0]
    f = res.formula()
    m = {"past": res.past, "new": res.new, "random": res.random}
    rows = [{"h": h, **{f"{s}: {w}": f"{v[h - 1]:.3f}" for s in ("past", "new", "random")
                        for w, v in (("formula", f[s]), ("measured", m[s]))}}
            for h in steps if h <= H]
    return frame(rows, "h")
