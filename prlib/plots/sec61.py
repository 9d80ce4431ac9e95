"""Fig. 3 (notebook 02, Sec. 6.1)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns

from . import BAND, PAPER_STYLE, STRATEGY_COLORS, band, draw_map, paper_line, save

#: The three sources of a pi-reuse action (Fig. 3), in the paper's words.
FIG3_LABELS = {"past": "past policy, ψ_h", "new": "new policy (greedy), (1 − ψ_h)²",
               "random": "random, ψ_h (1 − ψ_h)"}


def fig3_pi_reuse_probabilities(formula: dict, measured: dict | None = None,
                                name: str | None = None):
    """Fig. 3: the probabilities of the three sources of a pi-reuse action
    over the steps of an episode, from Eq. 2 with epsilon = 1 - psi_h (lines)
    and, if given, as measured in the kernel (markers, ±2 binomial std bars;
    :func:`prlib.reuse.measure_pi_reuse_sources`)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    H = len(formula["past"])
    h = np.arange(1, H + 1)  # Table 1 counts steps from h = 1
    for key, label in FIG3_LABELS.items():
        line, = ax.plot(h, formula[key], lw=1.8, label=label)
        if measured is not None:
            m = np.asarray(measured[key])
            n = measured["runs"]
            sd = np.sqrt(np.clip(m * (1 - m), 0, None) / n)
            ax.errorbar(h[::2], m[::2], yerr=2 * sd[::2], fmt="o", ms=3, lw=0.8,
                        color=line.get_color(), alpha=0.8,
                        label=f"{key}, measured" if key == "past" else None)
    if measured is not None:
        ax.plot([], [], "o", color="0.4", ms=3, label=f"measured in the kernel ({measured['runs']} "
                                                       "episodes per step, every 2nd step)")
        handles, labels = ax.get_legend_handles_labels()
        keep = [i for i, lab in enumerate(labels) if not lab.endswith(", measured")]
        ax.legend([handles[i] for i in keep], [labels[i] for i in keep], fontsize=8, loc="center right")
    else:
        ax.legend(fontsize=8, loc="center right")
    ax.set_xlabel("step h of the episode")
    ax.set_ylabel("probability")
    ax.set_xlim(0, H + 1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("π-reuse (ψ = 1, υ = 0.95, ε = 1 − ψ_h): who chooses the action", fontsize=10)
    fig.tight_layout()
    return save(fig, name)
