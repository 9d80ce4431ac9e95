"""Finding R1 (notebook 06): which readings the paper's own numbers point to.

The paper states a few of its results as point values ("almost 0.1", "about 14",
"around 0.16", "around 0.12", …).  Under each reading set of the matrix
(`make readings`) the same quantities are measured; the reading set whose
numbers lie closest to the paper's is the one the original implementation
most likely used, as far as these numbers can tell.
"""
from __future__ import annotations

import numpy as np

from . import FINDINGS, claim

FINDINGS["R1"] = ("Sec. 6, 6.2, 6.3", "matrix", "Of the readings run side by side, the paper's own "
                  "numbers lie closest to those of the reading set named here.")

#: The key numbers of the matrix with the paper's value: (value or None, the paper's words).
#: A value is given only where the paper states a point value ("almost", "about",
#: "around"); bounds ("more than 0.25") and orderings ("the highest") are words only.
PAPER = {
    "fig2_end_random": (None, "almost 0"),
    "fig2_end_greedy": (0.1, "almost 0.1"),
    "fig2_end_egreedy": (None, "the highest"),
    "fig2_end_boltzmann": (None, "no better than 1-greedy"),
    "fig4_500_L1": (None, "like 1-greedy"),
    "fig4_500_L2": (None, "> 0.1"),
    "fig4_500_L3": (None, "> 0.1"),
    "fig4_end_L1": (None, "like 1-greedy"),
    "fig4_end_L2": (None, "> 0.25"),
    "fig4_end_L3": (None, "> 0.25"),
    "fig5_end_W5": (0.15, "up to 0.15"),
    "fig7_size_d0": (1.0, "1"),
    "fig7_size_d025": (14.0, "around 14"),
    "fig7_size_d05": (None, "grows with δ"),
    "fig7_size_d075": (None, "grows with δ"),
    "fig7_size_d1": (50.0, "almost all 50"),
    "fig8_rooms_one_core_d025": (None, "most of the 15 rooms"),
    "fig9_end_d0": (0.16, "around 0.16"),
    "fig9_end_plpr": (None, "> 0.2"),
    "fig9_scratch_random": (0.12, "around 0.12, all strategies"),
    "fig9_scratch_greedy": (0.12, "around 0.12, all strategies"),
    "fig9_scratch_egreedy": (0.12, "around 0.12, all strategies"),
    "fig9_scratch_boltzmann": (0.12, "around 0.12, all strategies"),
}
#: The point values the closeness is measured on: the paper's "about" values, without the
#: size at delta = 0 (1 by construction of Eq. 6) and random's 0.12 (it contradicts the
#: paper's own "almost 0" of Fig. 2).
POINTS = ("fig2_end_greedy", "fig5_end_W5", "fig7_size_d025", "fig7_size_d1", "fig9_end_d0",
          "fig9_scratch_greedy", "fig9_scratch_egreedy", "fig9_scratch_boltzmann")


def distance(numbers: dict) -> dict:
    """|log(ours / paper)| of every point value, and their mean (0: the paper's numbers)."""
    d = {k: abs(float(np.log(numbers[k]["mean"] / PAPER[k][0]))) for k in POINTS if k in numbers}
    return {"per_number": d, "mean": float(np.mean(list(d.values()))) if d else float("nan"),
            "n": len(d)}


def r1(matrix: dict) -> dict:
    """R1 (a finding): for every reading set of ``matrix`` (figures/readings/matrix.json),
    the mean over the paper's point values (:data:`POINTS`) of |log(ours / paper)|; the
    reading set with the smallest is named, with its margin over the default.  Fixed
    before the matrix was run.  Its limits: the paper's values are words ("about") read
    off figures whose spread is not given; eight numbers of one domain; readings that
    act together are tried only in the combinations the matrix runs."""
    rows = {e["name"]: distance(e["numbers"]) for e in matrix["readings"]}
    best = min(rows, key=lambda k: rows[k]["mean"])
    default = rows.get("default", {}).get("mean", float("nan"))
    ranked = sorted(rows, key=lambda k: rows[k]["mean"])
    return claim("R1", {"distance": rows, "closest": best, "ranking": ranked}, "finding",
                 f"mean |log(ours / paper)| over {rows[best]['n']} point values: "
                 + ", ".join(f"{k} {rows[k]['mean']:.2f}" for k in ranked)
                 + f"; closest: {best} (default {default:.2f}).", ours=best)


def verdict_table(matrix: dict):
    """Claims x reading sets: each cell the verdict, with ✓ where the rule holds under
    that reading set alone."""
    import pandas as pd

    short = {"reproduced": "reproduced", "not reproduced": "not reproduced",
             "reproduced under another reading": "another reading", "premises not met": "premises not met"}
    cols = {}
    for e in matrix["readings"]:
        cols[e["name"]] = {c["id"]: short.get(c["verdict"], c["verdict"]) + (" ✓" if c.get("holds") else "")
                           for c in e["claims"] if not c["id"].startswith(("B", "R"))}
    return pd.DataFrame(cols)


def numbers_table(matrix: dict):
    """The key numbers (mean ± standard error over runs or executions) under every
    reading set, beside the paper's value where it gives one."""
    import pandas as pd

    rows = []
    for key, (value, words) in PAPER.items():
        row = {"number": key, "paper": words}
        for e in matrix["readings"]:
            v = e["numbers"].get(key)
            row[e["name"]] = "" if v is None else (f"{v['mean']:.3f} ± {v['se']:.3f}" if abs(v["mean"]) < 5
                                                  else f"{v['mean']:.1f} ± {v['se']:.1f}")
        rows.append(row)
    return pd.DataFrame(rows).set_index("number")


def distance_table(matrix: dict):
    """|log(ours / paper)| of every point value under every reading set, and their mean."""
    import pandas as pd

    d = {e["name"]: distance(e["numbers"]) for e in matrix["readings"]}
    t = pd.DataFrame({k: v["per_number"] for k, v in d.items()}).round(3)
    t.loc["mean"] = [round(v["mean"], 3) for v in d.values()]
    return t
