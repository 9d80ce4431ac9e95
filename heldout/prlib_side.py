"""The prlib side of the held-out comparison: prlib's own experiments and key numbers.

This is the only file of ``heldout/`` that imports prlib.  For a reading set it runs
(through prlib's cache) the experiments of notebooks 01, 03 and 04 under
``prlib.paper.config.PAPER.with_readings(**changes)`` and returns every key number of the
sections with its per-run values, measured with the claims modules' own
definitions (``prlib.paper.claims.sec6``, ``sec62``, ``sec63``; their ``numbers()`` give the
means, checked equal here).
"""
from __future__ import annotations

import numpy as np


def prlib_goals() -> list:
    """The 50 goal cells (x, y) of prlib's task distribution of Fig. 6 (``task_seed``):
    the one input the held-out side takes from prlib, as data."""
    from prlib.paper.config import PAPER
    from prlib.paper.experiments import sec63_plpr

    return [[int(v) for v in t.goal] for t in sec63_plpr.tasks(PAPER)]


def prlib_numbers(changes: dict) -> dict:
    """``{key: [per-run values]}`` of prlib under the readings ``changes``."""
    from prlib.paper.claims import sec6, sec62, sec63
    from prlib.paper.claims.sec62 import _early_end
    from prlib.paper.claims.sec6 import _windows
    from prlib.paper.claims.sec63 import SHORT, _end, _plpr_end
    from prlib.paper.config import PAPER
    from prlib.paper.experiments import sec6_baselines, sec62_prq, sec63_plpr

    cfg = PAPER.with_readings(**changes)
    out = {}
    b = sec6_baselines.fig2(cfg)
    for s in b.strategies:
        out[f"fig2_end_{SHORT[str(s)]}"] = _windows(b.of(str(s)))[0]
    p = sec62_prq.prq(cfg)
    for lib in ("L1", "L2", "L3"):
        out[f"fig4_500_{lib}"], out[f"fig4_end_{lib}"] = _early_end(p.of(lib))
    W, _ = p.traces("L3")
    out["fig5_end_W5"] = W[:, -1, 4]
    r = sec63_plpr.plpr(cfg)
    for d in r.deltas:
        out[f"fig7_size_{sec63._dkey(d)}"] = r.final_size(r.index(d))
    out["fig8_rooms_one_core_d025"] = (r.rooms(r.index(0.25)) == 1).sum(axis=1)
    out["fig9_end_d0"] = _end(r.gains(r.index(0.0)))
    out["fig9_end_plpr"] = _plpr_end(r)
    sc = sec63_plpr.scratch(cfg)
    for s in sc.strategies:
        out[f"fig9_scratch_{SHORT[str(s)]}"] = sc.of(str(s)).mean(axis=1)
    # The claims modules' numbers() are the authority on the definitions: same means.
    official = {**sec6.numbers(b), **sec62.numbers(p), **sec63.numbers({cfg.readings.name: r}, sc)}
    for k, v in out.items():
        if not np.isclose(official[k]["mean"], np.mean(v), rtol=0, atol=1e-12):
            raise AssertionError(f"{k}: per-run values disagree with prlib's numbers()")
    return {k: np.asarray(v, float).tolist() for k, v in out.items()}


if __name__ == "__main__":
    import json
    import sys
    import time

    changes = json.loads(sys.argv[1]) if len(sys.argv) > 1 else {}
    t = time.time()
    nums = prlib_numbers(changes)
    print(json.dumps({"changes": changes, "seconds": time.time() - t, "numbers": nums}))
