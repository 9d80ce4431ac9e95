"""Notebook 01 (Sec. 6, Fig. 2): Q-learning from scratch on Omega with the four
exploration strategies, ``runs`` runs each from Q = 0."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...domain import task
from ...exploration import STRATEGY_NAMES, learn, strategy
from ...results import name_index
from .base import EPISODE, Result, experiment


@dataclass
class Baselines(Result):
    """``gains[s, r, k]``: the gain of episode k of run r with ``strategies[s]``."""

    strategies: np.ndarray
    gains: np.ndarray

    def of(self, name: str) -> np.ndarray:
        """The gains (runs x K) of one strategy."""
        return self.gains[name_index("strategy", self.strategies, name)]


@experiment("sec6/fig2", result=Baselines,
            reads=("runs", "q", "exploration", *EPISODE))
def fig2(c) -> Baselines:
    """Fig. 2: every strategy learns Omega ``runs`` times; one stream per strategy."""
    omega = task("omega")
    gains = [learn(np.full(c.runs, omega.state), c.seeds(name, c.runs), strategy(name, c.exploration),
                   c.q, c.readings).gains for name in STRATEGY_NAMES]
    return Baselines(np.array(STRATEGY_NAMES), np.stack(gains))
