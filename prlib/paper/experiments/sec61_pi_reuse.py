"""Notebook 02 (Sec. 6.1, Fig. 3): who chooses each action of a pi-reuse episode,
measured in the kernel and set beside the formula
(:func:`prlib.reuse.pi_reuse_probabilities`).

The kernel does not report its actions, so :func:`sources` reads them back
from the one thing a pi-reuse run returns that records them, its Q table, on
a map built for the purpose (:data:`SOURCE_MAP`):

* the robot sits in the one free cell c, walled in, with the goal out of reach
  (whichever the wall rule): every step starts in c and no episode ends early;
* the past policy always says N and the new Q is 1 for E and 0 elsewhere, so at
  step h (with r = psi_h (1 - psi_h), the random source's share)
  P(N) = psi_h + r/4, P(E) = (1 - psi_h)^2 + r/4, P(S) = P(W) = r/4;
* with a small learning rate (:data:`PROBE`) each step changes Q(c, a) of its
  own action only and never the greedy action; runs with the same seeds and
  horizons h and h + 1 take the same first h steps, so the one entry of
  Q(c, .) in which they differ is the action of step h.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import kernels
from ..config import QParams, Readings, ReuseParams
from ...domain import Domain, Task
from ...exploration import Strategy, learn
from ...progress import progress
from ...reuse import pi_reuse_probabilities
from .base import Result, experiment

#: One free cell c = (1, 1) boxed in by walls; the goal (4, 1) lies behind two wall cells,
#: out of reach of a move (at most 1.2 long) under either wall rule.
SOURCE_MAP = "------\n-r--r-\n------\n"
#: The measurement's own Q update (ours, not the paper's): with gamma < 1 every step moves
#: the Q entry of its action, and the other entries stay below gamma Q(c, E), so the greedy
#: action E never changes; a small alpha keeps each move well above rounding.
PROBE = QParams(alpha=1e-3, gamma=0.5, episodes=1, horizon=1)


def box() -> tuple[Domain, Task, int]:
    """The measurement's map, its (unreachable) goal and the state of the free cell c."""
    d = Domain.from_text(SOURCE_MAP, name="pi-reuse sources")
    return d, Task((4, 1), domain=d), d.state((1, 1))


@dataclass
class Sources(Result):
    """``counts[h, a]``: of ``runs`` measured episodes, how many took action a (N, E, S, W)
    at step h (Table 1's h = 1 .. H, row h - 1); ``formula_*`` the probabilities of the three sources by the
    formula (Eq. 2 with epsilon = 1 - psi_h), for the same psi and upsilon."""

    counts: np.ndarray
    runs: int
    formula_past: np.ndarray
    formula_new: np.ndarray
    formula_random: np.ndarray

    @property
    def freq(self) -> np.ndarray:
        """Measured action frequencies (H x 4: N, E, S, W)."""
        return self.counts / self.runs

    @property
    def random(self) -> np.ndarray:
        """The random source's share, estimated from the two actions only it takes: 2 (f_S + f_W)."""
        return 2.0 * (self.freq[:, 2] + self.freq[:, 3])

    @property
    def past(self) -> np.ndarray:
        """The past policy's share: f_N minus the random source's quarter."""
        return self.freq[:, 0] - self.random / 4

    @property
    def new(self) -> np.ndarray:
        """The new policy's (greedy) share: f_E minus the random source's quarter."""
        return self.freq[:, 1] - self.random / 4

    def formula(self) -> dict:
        return {"past": self.formula_past, "new": self.formula_new, "random": self.formula_random}

    def action_probabilities(self) -> np.ndarray:
        """What the formula gives each action of the box (H x 4): psi_h + r/4 for N (the
        past policy's), (1 - psi_h)^2 + r/4 for E (the greedy one), r/4 for S and W."""
        r = self.formula_random
        return np.stack([self.formula_past + r / 4, self.formula_new + r / 4, r / 4, r / 4], axis=1)


def measure(reuse: ReuseParams, horizon: int, seeds: np.ndarray, n_threads: int | None = None) -> np.ndarray:
    """The action counts (horizon x 4) of ``len(seeds)`` one-episode pi-reuse runs in the box,
    read back from Q as the module docstring says.  The box never reaches its goal and no
    move leaves c, so neither the wall rule nor the gain reading can change them."""
    d, t, c = box()
    runs = len(seeds)
    past = np.zeros(d.n_states, np.int8)  # N everywhere
    Q0 = np.zeros((runs, d.n_states, d.n_actions))
    Q0[:, :, 1] = 1.0  # E greedy, with a margin PROBE's alpha never closes
    counts = np.zeros((horizon, d.n_actions), np.int64)
    rule = Strategy("pi-reuse", kernels.EGREEDY)
    before = Q0[:, c, :]
    for h in progress(range(horizon), desc="pi-reuse steps"):
        q = QParams(alpha=PROBE.alpha, gamma=PROBE.gamma, episodes=1, horizon=h + 1)
        res = learn(np.full(runs, t.state), seeds, rule, q, Readings(), d,
                    library=past[None, :], past_index=np.zeros(runs, np.int64),
                    psi=reuse.psi, nu=reuse.nu, eps_from_psi=True, Q0=Q0, n_threads=n_threads)
        after = res.Q[:, c, :]
        changed = after != before
        if not np.all(changed.sum(axis=1) == 1):
            raise RuntimeError("pi-reuse sources: a step did not change exactly one Q entry; "
                               "the measurement's assumptions do not hold")
        counts[h] = changed.sum(axis=0)
        before = after
    return counts


@experiment("sec61/sources", result=Sources, reads=("reuse", "q.horizon", "pi_reuse.measure_runs"))
def sources(c) -> Sources:
    """Fig. 3 measured: ``measure_runs`` episodes per step, the same seeds for every horizon
    (one stream)."""
    n = c.pi_reuse.measure_runs
    counts = measure(c.reuse, c.q.horizon, c.seeds("episodes", n))
    f = pi_reuse_probabilities(c.reuse, c.q.horizon)
    return Sources(counts, n, f["past"], f["new"], f["random"])
