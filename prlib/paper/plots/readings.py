"""Notebook 06 (ours): the full factorial over the readings, drawn."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import save

#: One colour per verdict, the same wherever verdicts are drawn.
VERDICT_COLORS = {"reproduced": "#1b9e77", "reproduced under another reading": "#a6d96a",
                  "partially reproduced": "#fdae61", "inconclusive": "#ffffbf",
                  "premises not met": "#bdbdbd", "not reproduced": "#d7301f", "finding": "#80b1d3"}


# ------------------------------------------------------------------ the full factorial
HOLD_COLORS = {"holds": VERDICT_COLORS["reproduced"], "inconclusive": VERDICT_COLORS["inconclusive"],
               "fails": VERDICT_COLORS["not reproduced"]}


def claim_shares(doc: dict, name: str | None = None, output=None):
    """Per claim C1-C13: the share of the crossed reading sets under which it holds,
    cannot be decided, or fails (figures/readings/factorial.json)."""
    cond = doc["answers"]["conditions"]
    ids = list(cond)
    n = np.array([[cond[c]["holds"], cond[c]["inconclusive"], cond[c]["fails"]] for c in ids], dtype=float)
    share = n / n.sum(axis=1, keepdims=True)
    fig, ax = plt.subplots(figsize=(7.5, 0.32 * len(ids) + 1.6))
    left = np.zeros(len(ids))
    for j, (label, color) in enumerate(HOLD_COLORS.items()):
        ax.barh(range(len(ids)), share[:, j], left=left, color=color, edgecolor="white", label=label)
        left += share[:, j]
    ax.set_yticks(range(len(ids)), ids, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0, 1)
    ax.set_xlabel(f"share of the {int(n[0].sum())} reading sets")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax.set_title("Under how many reading sets each claim holds", fontsize=10)
    fig.tight_layout()
    return save(fig, name, output)


def main_effects(doc: dict, keys=None, name: str | None = None, output=None):
    """Main effect of every reading (columns) on every key number (rows): the colour is
    the effect over the row's largest, the text the effect; a cell whose 95 % interval
    holds 0 is drawn pale."""
    eff = doc["answers"]["effects"]
    keys = keys or list(eff)
    cols = list(eff[keys[0]]["main"])
    E = np.array([[eff[k]["main"][c]["effect"] for c in cols] for k in keys])
    sig = np.array([[eff[k]["main"][c]["low"] > 0 or eff[k]["main"][c]["high"] < 0 for c in cols] for k in keys])
    scale = np.maximum(np.abs(E).max(axis=1, keepdims=True), 1e-12)
    fig, ax = plt.subplots(figsize=(0.95 * len(cols) + 3.5, 0.33 * len(keys) + 1.8))
    ax.imshow(np.where(sig, E / scale, 0.25 * E / scale), cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto",
              interpolation="nearest")
    for i in range(len(keys)):
        for j in range(len(cols)):
            v = E[i, j]
            ax.text(j, i, f"{v:+.2f}" if abs(v) < 10 else f"{v:+.0f}", ha="center", va="center", fontsize=6,
                    color="black" if sig[i, j] else "0.55")
    ax.set_xticks(range(len(cols)), cols, rotation=40, ha="right", fontsize=7)
    ax.set_yticks(range(len(keys)), keys, fontsize=7)
    ax.grid(False)
    ax.set_title("Main effect of each reading on each key number (pale: interval holds 0)", fontsize=10)
    fig.tight_layout()
    return save(fig, name, output)


def closest_scatter(doc: dict, name: str | None = None, output=None):
    """Every reading set: its distance from the paper's point values (R1) against the
    number of C1-C13 that hold there; the default and the chosen sets marked."""
    r = doc["answers"]["r1"]["sets"]
    names = list(r)
    x = np.array([r[n]["claims"] for n in names], dtype=float)
    y = np.array([r[n]["distance"] for n in names])
    jitter = (np.arange(len(names)) % 7 - 3) * 0.05  # deterministic, to see the stacked points
    fig, ax = plt.subplots(figsize=(7, 4.8))
    ax.scatter(x + jitter, y, s=8, color="0.6", alpha=0.6, lw=0, label="a reading set")
    marks = {"default": ("default", "black", "o"), doc["chosen"]["best-fit"]: ("best fit", "#d95f02", "D"),
             doc["chosen"]["most-claims"]: ("most claims", "#1b9e77", "s")}
    for n, (label, color, m) in marks.items():
        i = names.index(n)
        lo, hi = r[n]["low"], r[n]["high"]
        ax.errorbar(x[i], y[i], yerr=[[y[i] - lo], [hi - y[i]]], fmt=m, color=color, ms=6, capsize=3,
                    label=f"{label}: {n}")
    ax.set_xlabel("claims C1-C13 that hold")
    ax.set_ylabel("mean |log(ours / paper)|")
    ax.set_title("Distance from the paper's point values against the claims that hold", fontsize=10)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
    fig.tight_layout()
    return save(fig, name, output)
