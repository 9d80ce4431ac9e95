"""Claim C5 (Sec. 6.1, Fig. 3): who chooses the action at each step of a pi-reuse
episode with H = 100, psi = 1, upsilon = 0.95 and epsilon = 1 - psi_h.

The evidence is :func:`prlib.experiments.sec61_pi_reuse.sources`: the actions
of ``measure_runs`` one-episode runs per step, measured in the kernel, beside
the formula.  The rule was fixed from the paper's words (Sec. 6.1) before the
measurement was run; it does not depend on any reading of
:class:`prlib.config.Readings` (the measurement never moves the robot).
"""
from __future__ import annotations

import numpy as np

from . import claim
from .rules import judge, mean_se

#: Steps that make "the initial steps" and "the final steps" of an episode (of H = 100).
C5_STEPS = 10
#: Binomial z beyond which a measured action frequency disagrees with the formula.
C5_Z = 5.0
#: "Only the new policy is exploited": its share at each of the last steps.
C5_ONLY_NEW = 0.95


def _z(res) -> np.ndarray:
    """|f - p| / sd per step and action; p = 0 or 1 (sd = 0) needs f = p exactly."""
    p = res.action_probabilities()
    f = res.freq
    sd = np.sqrt(p * (1 - p) / res.runs)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(sd > 0, np.abs(f - p) / np.where(sd > 0, sd, 1.0),
                        np.where(np.isclose(f, p, rtol=0, atol=1e-12), 0.0, np.inf))


def c5(res) -> dict:
    """C5 "in the initial steps of each episode, the past policy is exploited … in the final
    steps of the episode, only the new policy is exploited", in three parts:
    (a) the kernel is the formula: every measured action frequency at every step lies within
    5 binomial standard deviations of the probability Eq. 2 with epsilon = 1 - psi_h gives
    it; (b) the measured past-policy share is above 1/2 (more than the new policy and random
    together) at each of the first 10 steps; (c) the measured new-policy share is at least
    0.95 at each of the last 10 steps."""
    z = _z(res)
    k = min(C5_STEPS, res.counts.shape[0])
    first, last = res.past[:k], res.new[-k:]
    parts = {f"within {C5_Z:g} σ of the formula": bool(z.max() <= C5_Z),
             f"past > 1/2 in the first {k} steps": bool(first.min() > 0.5),
             f"new ≥ {C5_ONLY_NEW} in the last {k} steps": bool(last.min() >= C5_ONLY_NEW)}
    verdict, passed, note = judge({"rule": parts})
    return claim("C5", {"runs_per_step": res.runs, "max_z": float(z.max()),
                        "past_first_steps_min": float(first.min()),
                        "new_last_steps_min": float(last.min()),
                        "past_h1": float(res.past[0]), "new_h_last": float(res.new[-1])}, verdict,
                 f"{res.runs} measured episodes per step: action frequencies within {z.max():.1f} σ "
                 f"of the formula (limit {C5_Z:g}); past policy ≥ {first.min():.3f} in steps 1-{k}, "
                 f"new policy ≥ {last.min():.3f} in the last {k}" + (f"; {note}." if note else "."),
                 ours=f"past ≥ {first.min():.2f} first, new ≥ {last.min():.2f} last", readings=passed)


def check(res) -> list[dict]:
    """C5 from :func:`prlib.experiments.sec61_pi_reuse.sources`' result."""
    if res.runs < 2:
        raise ValueError("res: the verdict needs at least 2 measured episodes per step")
    return [c5(res)]


def _share(res, h: int, action: int) -> np.ndarray:
    """Per-episode values whose mean is a source's estimated share at step h: 1 for the
    source's own action (N past, E new), -1/2 for S and W (the random quarter taken off)."""
    c = res.counts[h]
    return np.repeat([1.0, -0.5, 0.0], [c[action], c[2] + c[3], res.runs - c[action] - c[2] - c[3]])


def numbers(res) -> dict:
    """The key numbers of the readings matrix: the past policy's share at step 10
    (``fig3_past_step10``) and the new policy's at the last step (``fig3_new_last``)."""
    H = res.counts.shape[0]
    return {"fig3_past_step10": mean_se(_share(res, min(C5_STEPS, H) - 1, 0)),
            "fig3_new_last": mean_se(_share(res, H - 1, 1))}


def table(res, steps=(1, 5, 10, 20, 40, 60, 100)):
    """Fig. 3 at a few steps h (counted from 1, as Table 1): each source's probability by the
    formula (the paper's curves) beside the measured share."""
    import pandas as pd

    H = res.counts.shape[0]
    f = res.formula()
    m = {"past": res.past, "new": res.new, "random": res.random}
    rows = [{"h": h, **{f"{s}: {w}": f"{v[h - 1]:.3f}" for s in ("past", "new", "random")
                        for w, v in (("formula", f[s]), ("measured", m[s]))}}
            for h in steps if h <= H]
    return pd.DataFrame(rows).set_index("h")
