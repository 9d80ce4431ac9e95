"""Fig. 3 (notebook 02, Sec. 6.1)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import save

#: The three sources of a pi-reuse action (Fig. 3), in the paper's words, and their colours.
FIG3_LABELS = {"past": "past policy, ψ_h", "new": "new policy (greedy), (1 − ψ_h)²",
               "random": "random, ψ_h (1 − ψ_h)"}
FIG3_COLORS = {"past": "#D55E00", "new": "#0072B2", "random": "#009E73"}


def fig3_pi_reuse_probabilities(res, psi: float, nu: float, name: str | None = None, output=None):
    """Fig. 3: the probability of each source of a pi-reuse action over the steps of an
    episode: the formula (Eq. 2 with epsilon = 1 - psi_h, the paper's curves; lines) and the
    shares measured in the kernel (markers every second step, bars ±2 binomial standard
    deviations; :class:`prlib.paper.experiments.sec61_pi_reuse.Sources`)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    f = res.formula()
    m = {"past": res.past, "new": res.new, "random": res.random}
    H = len(f["past"])
    h = np.arange(1, H + 1)  # Table 1 counts steps from h = 1
    for key, label in FIG3_LABELS.items():
        c = FIG3_COLORS[key]
        ax.plot(h, f[key], lw=1.8, color=c, label=label)
        sd = np.sqrt(np.clip(m[key] * (1 - m[key]), 0, None) / res.runs)
        ax.errorbar(h[::2], m[key][::2], yerr=2 * sd[::2], fmt="o", ms=3, lw=0.8, color=c, alpha=0.8)
    ax.plot([], [], "-", color="0.3", lw=1.8, label="formula (the paper's curves)")
    ax.plot([], [], "o", color="0.3", ms=3, label=f"measured in the kernel ({res.runs} episodes per step)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_xlabel("step h of the episode")
    ax.set_ylabel("probability")
    ax.set_xlim(0, H + 1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"π-reuse (ψ = {psi:g}, υ = {nu:g}, ε = 1 − ψ_h): who chooses the action", fontsize=10)
    fig.tight_layout()
    return save(fig, name, output)
