"""Where the time of the factorial over the readings goes (``make readings``), and a projection
of the full factorial.

Every experiment of notebooks 01-05 is run once at the paper's scale under the default
readings, from an empty cache (``PRLIB_CACHE`` pointed at a temporary folder), in
dependency order, each timed alone.  An experiment's cache key holds only the readings
it (and what it builds on) reads, so over the 768 reading sets of
:data:`prlib.paper.experiments.factorial.FACTORS` it runs once per distinct value of those
readings: its projected cost is its time times that count.  The engine's speed on the
Fig. 2 workload is measured before and after, so the timings can be scaled to an idle
machine (``--reference``: steps/s of an idle run of the same row, README's table).

    python benchmarks/bench_factorial.py [--no-theory] [--reference 74.8]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def reads_of(e) -> set:
    out = {r for r in e.reads if r.startswith("readings")}
    for n in e.needs:
        out |= reads_of(n)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--no-theory", action="store_true", help="skip notebook 05's experiments")
    ap.add_argument("--reference", type=float, default=74.8,
                    help="M steps/s of the 2-thread engine row on an idle machine (README)")
    args = ap.parse_args(argv)
    os.environ.setdefault("PRLIB_CACHE", tempfile.mkdtemp(prefix="prlib-bench-factorial-"))
    os.environ.setdefault("PRLIB_PROGRESS", "0")
    import bench_engine as be
    from prlib.paper import config
    from prlib.paper.experiments import factorial as F
    from prlib.paper.experiments import sec6_baselines as b, sec61_pi_reuse as s61, sec62_prq as s62
    from prlib.paper.experiments import sec63_plpr as s63, sec52_theory as s52

    order = [b.fig2, s61.sources, s62.past, s62.past_check, s62.reuse_gains, s62.prq, s62.prq_nu_alt,
             s62.checkpoints, s62.lockin, s63.orders, s63.plpr, s63.scratch]
    if not args.no_theory:
        order += [s52.optimal, s52.reuse_matrix, s52.audit, s52.held_out, s52.theorems]

    def rate() -> float:
        return max((lambda r: r[0] / r[1])(be.engine(2)) for _ in range(3)) / 1e6

    be.engine(2, episodes=50)  # compile
    before = rate()
    sets = F.reading_sets()
    cfg = config.PAPER
    rows = {}
    for e in order:
        for n in e.needs:
            n(cfg)
        t0 = time.perf_counter()
        e(cfg)
        dt = time.perf_counter() - t0
        rd = reads_of(e)
        names = set(F.FACTORS) if "readings" in rd else {r.split(".", 1)[1] for r in rd}
        distinct = len({json.dumps({k: v for k, v in s.items() if k in names}, sort_keys=True) for s in sets})
        rows[e.name] = {"seconds": round(dt, 2), "distinct": distinct, "projected_s": round(dt * distinct, 1)}
    after = rate()
    load = args.reference / ((before + after) / 2)
    total = sum(r["projected_s"] for r in rows.values())
    print(f"{'experiment':22s} {'s, one set':>10s} {'runs':>5s} {'projected s':>12s} {'share':>6s}")
    for k, r in sorted(rows.items(), key=lambda kv: -kv[1]["projected_s"]):
        print(f"{k:22s} {r['seconds']:10.2f} {r['distinct']:5d} {r['projected_s']:12.1f} "
              f"{r['projected_s'] / total:6.1%}")
    print(f"one reading set: {sum(r['seconds'] for r in rows.values()):.1f} s; "
          f"the factorial: {total:.0f} s on this machine now")
    print(f"engine {before:.1f} / {after:.1f} M steps/s (2 threads) before / after, idle {args.reference}: "
          f"x{load:.1f} slower; scaled to idle: one set {sum(r['seconds'] for r in rows.values()) / load:.0f} s, "
          f"the factorial {total / load / 60:.0f} min (budget 30)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
