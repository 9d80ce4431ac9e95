"""Notebook 03 (Sec. 6.2, Figs. 4, 5): the reuse gain and PRQ-Learning on Omega.

* :func:`past` learns the "past optimal policies" Pi_1 .. Pi_5 of the tasks
  Omega_1 .. Omega_5 (Fig. 1); :func:`past_check` learns them four times longer,
  to see how far from the best they are.
* :func:`reuse_gains`: Definition 4 directly, one pi-reuse run per policy and run.
* :func:`prq`: PRQ-Learning on Omega with the libraries L1, L2, L3 of Sec. 6.2
  (Fig. 4; Fig. 5 is its L3 run), under the run's readings of Eq. 4 and W_Omega;
  :func:`prq_nu_alt` the same with upsilon = ``nu_alt`` (Fig. 4's sensitivity panel).
* :func:`checkpoints`: the greedy gain of L3's Q at a few episodes (Fig. 5).
* :func:`lockin`: ``lockin_runs`` more runs of L3, to count how often Pi_Omega is locked out.

The 1-greedy curve of Fig. 4 is notebook 01's (:func:`prlib.paper.experiments.sec6_baselines.fig2`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..config import ExplorationParams, QParams, ReuseParams
from ...domain import OFFICE, task
from ...exploration import learn, strategy
from ...results import name_index
from ...progress import progress
from ...reuse import evaluate, prq as prq_runs, reuse_runs
from .base import DYNAMICS, EPISODE, Result, experiment

#: The tasks whose policies are Pi_1 .. Pi_5 (Fig. 1 (a)-(e)).
PAST_TASKS = ("omega1", "omega2", "omega3", "omega4", "omega5")
#: The libraries of Sec. 6.2, as the indices i of their Pi_i.
LIBRARIES = {"L1": (2, 3, 4), "L2": (1, 2, 3, 4), "L3": (2, 3, 4, 5)}
#: What PRQ-Learning reads of the readings (:func:`prlib.reuse.prq`).
PRQ_READINGS = (*EPISODE, "readings.eq4", "readings.w_omega", "readings.w_window")


# ------------------------------------------------------------------ the past policies
@dataclass
class PastPolicies(Result):
    """Pi_1 .. Pi_5: ``policies`` (5 x S) and the ``goals`` (5 x 2) of their tasks;
    ``gain``/``gain_se`` the kept policy's greedy gain on its own task (fresh episodes);
    ``run_gains`` (5 x runs) every run's policy's gain (the episodes it was chosen by);
    ``learning_gain`` (5 x runs) each run's mean gain over its last tenth of learning."""

    tasks: np.ndarray
    policies: np.ndarray
    goals: np.ndarray
    gain: np.ndarray
    gain_se: np.ndarray
    run_gains: np.ndarray
    learning_gain: np.ndarray


def _learn_past(c, episodes: int, runs: int) -> PastPolicies:
    """Per task: ``runs`` epsilon-greedy runs of ``episodes`` episodes, the paper's
    schedule stretched (epsilon, the probability of the greedy action, from 0 to 1
    over the episodes); each run's greedy policy is followed for ``past_eval_episodes``
    episodes, the best kept and followed again on a fresh stream (so its reported
    gain is not biased by the choice)."""
    q = QParams(alpha=c.q.alpha, gamma=c.q.gamma, episodes=episodes, horizon=c.q.horizon)
    rule = strategy("egreedy", ExplorationParams(eps_step=1.0 / episodes))
    n_eval = c.past.past_eval_episodes
    out = {k: [] for k in ("policies", "goals", "gain", "gain_se", "run_gains", "learning_gain")}
    for name in progress(PAST_TASKS, desc="past policies"):
        t = task(name)
        res = learn(np.full(runs, t.state), c.seeds(f"{name}/learning", runs), rule, q, c.readings)
        ties = c.readings.policy_ties  # a stream of its own only when the ties are drawn
        pols = res.policies(ties, c.seeds(f"{name}/ties", runs) if ties == "random" else None)
        choice = evaluate(pols, t.state, c.seeds(f"{name}/choice", runs), n_eval, q, c.readings)
        best = int(np.argmax(choice.mean(axis=1)))
        fresh = evaluate(pols[best:best + 1], t.state, c.seeds(f"{name}/fresh", 1), n_eval, q,
                         c.readings)[0]
        out["policies"].append(pols[best])
        out["goals"].append(t.goal)
        out["gain"].append(fresh.mean())
        out["gain_se"].append(fresh.std(ddof=1) / np.sqrt(len(fresh)))
        out["run_gains"].append(choice.mean(axis=1))
        out["learning_gain"].append(res.gains[:, -max(1, episodes // 10):].mean(axis=1))
    return PastPolicies(np.array(PAST_TASKS), **{k: np.array(v) for k, v in out.items()})


_PAST_READS = ("q.alpha", "q.gamma", "q.horizon", "past.past_eval_episodes", *DYNAMICS)


@experiment("sec62/past", result=PastPolicies,
            reads=_PAST_READS + ("past.past_episodes", "past.past_runs"))
def past(c) -> PastPolicies:
    """Pi_1 .. Pi_5, learned with ``past_episodes`` episodes in each of ``past_runs`` runs."""
    return _learn_past(c, c.past.past_episodes, c.past.past_runs)


@experiment("sec62/past-check", result=PastPolicies,
            reads=_PAST_READS + ("past.past_check_episodes", "past.past_check_runs"))
def past_check(c) -> PastPolicies:
    """The same learning, ``past_check_episodes`` episodes in each of ``past_check_runs`` runs."""
    return _learn_past(c, c.past.past_check_episodes, c.past.past_check_runs)


# ------------------------------------------------------------------ Definition 4, Eq. 3
@dataclass
class ReuseGains(Result):
    """``W[i, r]``: the reuse gain of Pi_{i+1} on Omega in run r (Definition 4: the gain of
    a K-episode pi-reuse run with it)."""

    W: np.ndarray

    def most_useful(self) -> int:
        """Eq. 3: the i of the Pi_i of largest mean reuse gain."""
        return int(np.argmax(self.W.mean(axis=1))) + 1


@experiment("sec62/reuse-gains", result=ReuseGains, needs=(past,),
            reads=("runs", "q", "reuse", *EPISODE))
def reuse_gains(c, p: PastPolicies) -> ReuseGains:
    """One pi-reuse run of K episodes per policy and run; one stream per policy."""
    n, omega = len(p.policies), task("omega")
    seeds = np.concatenate([c.seeds(f"pi{i + 1}", c.runs) for i in range(n)])
    r = reuse_runs(p.policies, np.repeat(np.arange(n), c.runs), np.full(n * c.runs, omega.state),
                   seeds, c.q, c.reuse, c.readings)
    return ReuseGains(r.W.reshape(n, c.runs))


# ------------------------------------------------------------------ PRQ-Learning, Figs. 4, 5
@dataclass
class PRQRuns(Result):
    """PRQ-Learning on Omega with each library of :data:`LIBRARIES`, ``runs`` runs each;
    arrays indexed [library, run, ...].

    ``members[l]`` the i of the library's Pi_i (0-padded); ``seeds`` each run's seed;
    ``gains``/``chosen`` (... x K) each episode's gain and chosen policy (0: Pi_Omega,
    j: the library's j-th); ``W_trace``/``P_trace`` (... x K x 5, NaN-padded) W after
    episode k and the P of Eq. 4 it was chosen with (index 0: Pi_Omega)."""

    libraries: np.ndarray
    members: np.ndarray
    seeds: np.ndarray
    gains: np.ndarray
    chosen: np.ndarray
    W_trace: np.ndarray
    P_trace: np.ndarray

    def index(self, lib: str) -> int:
        return name_index("library", self.libraries, lib)

    def of(self, lib: str) -> np.ndarray:
        """The gains (runs x K) of one library."""
        return self.gains[self.index(lib)]

    def traces(self, lib: str) -> tuple[np.ndarray, np.ndarray]:
        """W and P (runs x K x n+1) of one library, without the padding."""
        i = self.index(lib)
        n = int((self.members[i] > 0).sum()) + 1
        return self.W_trace[i, :, :, :n], self.P_trace[i, :, :, :n]

    def labels(self, lib: str) -> list[str]:
        """Names of the trace columns: Π_Ω, then Π_i of the library's members."""
        sub = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
        return ["Π_Ω"] + [f"Π{str(int(m)).translate(sub)}" for m in self.members[self.index(lib)] if m > 0]


def run_prq(policies: np.ndarray, seeds: dict, q: QParams, reuse: ReuseParams, prq_params,
            readings, trace: bool = True) -> PRQRuns:
    """PRQ-Learning on Omega with every library of :data:`LIBRARIES` in one kernel call;
    ``seeds[lib]`` the runs' seeds of each library (``policies[i - 1]`` is Pi_i)."""
    omega = task("omega")
    names = list(LIBRARIES)
    width = max(len(m) for m in LIBRARIES.values())
    members = np.zeros((len(names), width), np.int64)
    for l, lib in enumerate(names):
        members[l, :len(LIBRARIES[lib])] = LIBRARIES[lib]
    runs = len(seeds[names[0]])
    libs = np.zeros((len(names) * runs, width, OFFICE.n_states), np.int8)
    sizes = np.zeros(len(names) * runs, np.int64)
    for l, lib in enumerate(names):
        ids = np.array(LIBRARIES[lib]) - 1
        libs[l * runs:(l + 1) * runs, :len(ids)] = policies[ids]
        sizes[l * runs:(l + 1) * runs] = len(ids)
    all_seeds = np.concatenate([seeds[lib] for lib in names])
    r = prq_runs(np.full(len(all_seeds), omega.state), all_seeds, libs, sizes, q, reuse, prq_params,
                 readings, trace=trace)
    K, n1 = q.episodes, width + 1
    shape = (len(names), runs)
    W = np.full(shape + (K if trace else 0, n1), np.nan)
    P = np.full_like(W, np.nan)
    if trace:
        for l, lib in enumerate(names):
            n = len(LIBRARIES[lib]) + 1
            W[l, :, :, :n] = r.extra["W_trace"][l * runs:(l + 1) * runs, :, :n]
            P[l, :, :, :n] = r.extra["P_trace"][l * runs:(l + 1) * runs, :, :n]
    return PRQRuns(np.array(names), members, np.stack([seeds[lib] for lib in names]),
                   r.gains.reshape(shape + (K,)), r.extra["chosen"].reshape(shape + (K,)), W, P)


_PRQ_READS = ("runs", "q", "prq") + PRQ_READINGS  # [1:]: the same without "runs"


@experiment("sec62/prq", result=PRQRuns, needs=(past,), reads=_PRQ_READS + ("reuse",))
def prq(c, p: PastPolicies) -> PRQRuns:
    """Figs. 4 and 5: PRQ-Learning with L1, L2, L3 (psi, upsilon of Sec. 6.1); one stream per library."""
    return run_prq(p.policies, {lib: c.seeds(lib, c.runs) for lib in LIBRARIES}, c.q, c.reuse,
                   c.prq, c.readings)


@experiment("sec62/prq-nu-alt", result=PRQRuns, needs=(past,),
            reads=_PRQ_READS + ("reuse.psi", "past.nu_alt"))
def prq_nu_alt(c, p: PastPolicies) -> PRQRuns:
    """Fig. 4's sensitivity panel: the same with upsilon = ``nu_alt`` (no traces)."""
    return run_prq(p.policies, {lib: c.seeds(lib, c.runs) for lib in LIBRARIES}, c.q,
                   ReuseParams(psi=c.reuse.psi, nu=c.past.nu_alt), c.prq, c.readings, trace=False)


@dataclass
class Checkpoints(Result):
    """``gain[i, r]``: the greedy gain (ties at random, no learning, ``greedy_eval_episodes``
    episodes) of run r's Q after ``episodes[i]`` episodes of PRQ-Learning with L3."""

    episodes: np.ndarray
    gain: np.ndarray


@experiment("sec62/checkpoints", result=Checkpoints, needs=(past, prq),
            reads=_PRQ_READS[1:] + ("reuse", "past.checkpoints", "past.greedy_eval_episodes"))
def checkpoints(c, p: PastPolicies, runs: PRQRuns) -> Checkpoints:
    """Fig. 5's squares.  The first k episodes of a run do not depend on K, so a run of k
    episodes with the seeds of :func:`prq`'s L3 runs has the Q those runs had at episode k
    (checked: its gains are theirs).  One evaluation stream per checkpoint."""
    i = runs.index("L3")
    seeds = runs.seeds[i]
    L3 = np.array(LIBRARIES["L3"]) - 1
    libs = np.broadcast_to(p.policies[L3], (len(seeds),) + p.policies[L3].shape)
    omega = task("omega")
    ks = [int(k) for k in c.past.checkpoints if k <= c.q.episodes]
    gain = np.zeros((len(ks), len(seeds)))
    for j, k in enumerate(progress(ks, desc="checkpoints")):
        r = prq_runs(np.full(len(seeds), omega.state), seeds, libs, np.full(len(seeds), len(L3)),
                     replace(c.q, episodes=k),
                     c.reuse, c.prq, c.readings)
        if not np.array_equal(r.gains, runs.gains[i, :, :k]):
            raise RuntimeError(f"checkpoints: the {k}-episode runs differ from Fig. 4's L3 runs")
        gain[j] = evaluate(r.Q, omega.state, c.seeds(f"episode-{k}", len(seeds)),
                           c.past.greedy_eval_episodes, c.q, c.readings).mean(axis=1)
    return Checkpoints(np.array(ks, np.int64), gain)


@dataclass
class Lockin(Result):
    """``lockin_runs`` runs of L3: the P of Eq. 4 of the last episode (``P_final``), W and U
    after it (runs x 5, index 0 Pi_Omega), and the greedy gain of the final Q."""

    P_final: np.ndarray
    W_final: np.ndarray
    U_final: np.ndarray
    greedy_gain: np.ndarray

    @property
    def locked_out(self) -> np.ndarray:
        """Runs whose final P(Pi_Omega) is below 1/2: Pi_Omega no longer chosen."""
        return self.P_final[:, 0] < 0.5


@experiment("sec62/lockin", result=Lockin, needs=(past,),
            reads=_PRQ_READS[1:] + ("reuse", "past.lockin_runs", "past.greedy_eval_episodes"))
def lockin(c, p: PastPolicies) -> Lockin:
    """``lockin_runs`` runs of L3 on their own stream, and a greedy evaluation of each final Q."""
    n = c.past.lockin_runs
    L3 = np.array(LIBRARIES["L3"]) - 1
    omega = task("omega")
    r = prq_runs(np.full(n, omega.state), c.seeds("L3", n),
                 np.broadcast_to(p.policies[L3], (n,) + p.policies[L3].shape), np.full(n, len(L3)),
                 c.q, c.reuse, c.prq, c.readings, trace=True)
    g = evaluate(r.Q, omega.state, c.seeds("evaluation", n), c.past.greedy_eval_episodes, c.q,
                 c.readings).mean(axis=1)
    return Lockin(r.extra["P_trace"][:, -1], r.extra["W_final"], r.extra["U_final"], g)
