"""Beyond the paper: Generalized Policy Improvement (GPI) over a policy library.

GPI (Barreto et al., 2017, "Successor features for transfer in reinforcement
learning") answers PRQ-Learning's question, *which past policy helps on a new
task?*, without spending episodes on it: it evaluates every library policy
Pi_i on the new task and acts greedily over the best of them,

    pi(s) = arg max_a max_i Q^{Pi_i}_new(s, a).

The GPI theorem: if each Q^{Pi_i} is exact, pi's value is at least every
Pi_i's, in every state.  With errors of at most eps in the Q^{Pi_i}, it loses at
most 2 eps / (1 - gamma) against that.

**The evaluation (Q^{Pi_i} for a new goal).**  We use each policy's *successor
representation* (SR) on the cell-level model of the domain,
:func:`prlib.theory.transition_model`: with P_pi[s, s'] = P[s, pi(s), s'],

    M = (I - gamma P_pi)^-1,   F[s, g] = M[s, g] / M[g, g] = E[gamma**T_g | s],

the discounted first passage to g (T_g the moves to reach g; the renewal
identity M[s, g] = F[s, g] M[g, g] of a Markov chain).  One matrix inverse per
policy gives its values for *every* goal at once, and no episode of the new
task: Q^{Pi_i}_g(s, a) = sum_s' P[s, a, s'] F_i[s', g] (F[g, g] = 1: entering
the goal ends the episode with reward 1).  These are the engine's Q values: a
goal reached on the h-th action is worth gamma**(h-1) (:func:`predicted_gain`
applies the ``gain`` reading to gains).  Why not the alternatives:
evaluating each policy on the model goal by goal (value iteration with a fixed
policy, :func:`policy_values` with a ``horizon``) gives the same numbers, one
goal at a time, with the horizon H kept: we use it only to measure the part of
the error the SR's infinite horizon costs (at most gamma**H = 0.006; notebook 07
measures it).  Monte Carlo in the engine would spend episodes of the new task, which
is what GPI is meant to save, and needs one estimate per state, action and
policy to act greedily, not one per policy.

**Its error.**  The cell model assumes the robot's position inside its cell is
uniform.  The true process is not Markov in the cell: the noise of every move
accumulates, so where the robot is inside a cell depends on how it got there.
That assumption, and the model's Monte Carlo noise (``model_samples`` draws per
cell and action), are the error of every prediction here; it is largest next to
doors, where getting through depends on the position inside the cell.  Notebook
07 measures it against Monte Carlo in the engine (:data:`MODEL_ERROR`).

**GPI-guided learning** (:func:`gpi_learning`): Q-learning on the new task
from Q0 = max_i Q^{Pi_i}, GPI's own action values, with fully greedy action
choice, the rule of PRQ-Learning's own Pi_Omega episodes (Table 2).  Its first
episode follows GPI's policy; the Q update (alpha, gamma of Sec. 6.3) then
corrects both the model's error and GPI's sub-optimality where the robot goes.

The model is domain knowledge that PRQ-Learning does not have (the SR stands
in for the successor features a GPI agent learns alongside its policies):
``samples`` x 4 simulated moves per free cell, shared by every task.
"""
from __future__ import annotations

import functools

import numpy as np

from . import kernels
from .checks import PrlibError, check_array, check_float, check_int, check_model, check_seeds
from .settings import QParams, Readings, TheoryParams, checked
from .domain import OFFICE, Domain, as_task, check_policies
from .exploration import check_goals, dynamics, learn, strategy
from .results import LearningResult
from .reuse import library_policies
from .theory import transition_model

#: The stated error of :func:`predicted_gain` against Monte Carlo in the engine, with the
#: office model of ``model_samples`` = 400: a fixed policy's gain on a goal, from the
#: engine's random starts, is predicted within this (absolute, per policy and goal).
#: Stated from notebook 07's measurement on held-out tasks (finding B1: its largest
#: error, at a goal beside a door, was 0.083; its RMS 0.006) and checked on other
#: policies and goals by tests/test_transfer.py.  GPI's *own* policy is predicted less
#: well (B1): the max over policies and actions picks the model's optimistic errors.
MODEL_ERROR = 0.1


# ----------------------------------------------------------------- the model
def _check_model(P, domain: Domain) -> np.ndarray:
    S, A = domain.n_states, domain.n_actions
    return check_model("model", P, (S, A, S))


@functools.lru_cache(maxsize=4)
def _cached_model(domain: Domain, wall: str, samples: int, seed: int, noise: str = "xy") -> np.ndarray:
    P = transition_model(samples, seed, domain, Readings(wall=wall, noise=noise))
    P.setflags(write=False)
    return P


@checked
def cell_model(domain: Domain = OFFICE, readings: Readings = Readings(),
               samples: int = TheoryParams().model_samples, seed: int = 0) -> np.ndarray:
    """The cell-level model P[s, a, s'] of :func:`prlib.theory.transition_model`
    (``samples`` Monte Carlo moves per free cell and action, under the ``wall``
    reading and the ``noise`` one), kept in memory: it is the same for every task."""
    return _cached_model(domain, readings.wall, check_int("samples", samples, 1),
                         check_int("seed", seed, 0), readings.noise)


def _free_model(P, domain: Domain) -> tuple[np.ndarray, np.ndarray]:
    """The model restricted to the free cells (F x A x F) and the free states."""
    free = domain.free_states
    return np.ascontiguousarray(P[np.ix_(free, np.arange(domain.n_actions), free)]), free


# ----------------------------------------------------------------- successor representation
@checked
def successor_representation(P, policy, gamma: float = QParams().gamma,
                             domain: Domain = OFFICE) -> np.ndarray:
    """M^pi = sum_t gamma**t P_pi**t = (I - gamma P_pi)^-1 of ``policy`` on the model
    ``P`` (S x S; zero rows and columns for wall cells): M[s, s'] is the discounted
    expected number of visits to s' from s when following ``policy`` for ever."""
    P = _check_model(P, domain)
    pol = check_policies("policy", policy, domain, ndim=1)
    gamma = check_float("gamma", gamma, 0.0, 1.0, high_open=True)
    Pf, free = _free_model(P, domain)
    F = free.size
    M = np.zeros((domain.n_states, domain.n_states))
    M[np.ix_(free, free)] = kernels.solve(_system(Pf, pol[free], gamma), np.eye(F))
    return M


def _system(Pf, pol_free, gamma) -> np.ndarray:
    """I - gamma P_pi on the free cells (F x F), the matrix of the successor representation."""
    F = Pf.shape[0]
    return np.eye(F) - gamma * Pf[np.arange(F), pol_free]


def _first_passage(Pf, pol_free, gamma, cols) -> np.ndarray:
    """F[s, j] = E[gamma**T | s] = M[s, g_j] / M[g_j, g_j] for the goals ``cols``
    (indices among the free cells): the successor representation's columns of the
    goals, normalised by their diagonal (F = 1 at the goal).  F x G."""
    goals = np.zeros((Pf.shape[0], len(cols)))
    goals[cols, np.arange(len(cols))] = 1.0  # the goals' unit columns
    M = kernels.solve(_system(Pf, pol_free, gamma), goals)
    return M / M[cols, np.arange(len(cols))][None, :]


def _goal_columns(goal_states, domain: Domain) -> np.ndarray:
    goals = check_goals(goal_states, domain).reshape(-1)
    return np.searchsorted(domain.free_states, goals)


def _q_free(Pf, pol_free, gamma, cols) -> np.ndarray:
    """Q^pi_g(s, a) on the free cells, G x F x A (0 at the goal)."""
    F, A = Pf.shape[:2]
    G = len(cols)
    Q = kernels.matmul(Pf.reshape(F * A, F), _first_passage(Pf, pol_free, gamma, cols))
    Q = Q.reshape(F, A, G).transpose(2, 0, 1).copy()
    Q[np.arange(G), cols] = 0.0
    return Q


def _prepare(P, policies, goal_states, gamma, domain):
    P = _check_model(P, domain)
    pols = check_policies("policies", policies, domain)
    gamma = check_float("gamma", gamma, 0.0, 1.0, high_open=True)
    cols = _goal_columns(goal_states, domain)
    Pf, free = _free_model(P, domain)
    return Pf, free, pols, gamma, cols


@checked
def action_values(P, policies, goal_states, gamma: float = QParams().gamma,
                  domain: Domain = OFFICE) -> np.ndarray:
    """Q^{Pi_i}_g(s, a) of each policy for each goal, from its successor representation
    (the module docstring): the engine's discounted return of taking a in s, then
    following Pi_i until g (a goal on the h-th action worth gamma**(h-1)).
    ``policies`` n x S; returns n x G x S x A (0 at wall cells and at the goal)."""
    Pf, free, pols, gamma, cols = _prepare(P, policies, goal_states, gamma, domain)
    out = np.zeros((len(pols), len(cols), domain.n_states, domain.n_actions))
    for i, pol in enumerate(pols):
        out[i][:, free] = _q_free(Pf, pol[free], gamma, cols)
    return out


@checked
def policy_values(P, policies, goal_states, gamma: float = QParams().gamma,
                  domain: Domain = OFFICE, horizon: int | None = None) -> np.ndarray:
    """V^{Pi_i}_g(s) = E[gamma**(h-1)] of following Pi_i from s to goal g (n x G x S;
    0 at walls and at the goal).  ``horizon=None``: the successor representation
    (no limit on the moves); an int H: policy evaluation on the model with at most
    H moves, as an episode of the engine."""
    Pf, free, pols, gamma, cols = _prepare(P, policies, goal_states, gamma, domain)
    F, G = Pf.shape[0], len(cols)
    if horizon is not None:
        horizon = check_int("horizon", horizon, 1)
    out = np.zeros((len(pols), G, domain.n_states))
    for i, pol in enumerate(pols):
        if horizon is None:
            Fp = _first_passage(Pf, pol[free], gamma, cols)
            # E[gamma**(T-1)] = F / gamma; for gamma = 0 it is P(T = 1), one move to the goal
            V = Fp / gamma if gamma > 0 else kernels.matmul(Pf[np.arange(F), pol[free]], Fp)
        else:
            Ppi = Pf[np.arange(F), pol[free]]
            V = np.zeros((F, G))
            for _ in range(horizon):
                T = gamma * V
                T[cols, np.arange(G)] = 1.0  # entering the goal: reward 1, the episode ends
                V = kernels.matmul(Ppi, T)
        V[cols, np.arange(G)] = 0.0
        out[i][:, free] = V.T
    return out


def _start_mean(V_free) -> np.ndarray:
    """Mean of values (... x G x F, 0 at the goal) over the engine's start cells:
    the free cells other than the goal."""
    return V_free.sum(axis=-1) / (V_free.shape[-1] - 1)


@checked
def predicted_gain(P, policies, goal_states, q: QParams = QParams(),
                   readings: Readings = Readings(), domain: Domain = OFFICE,
                   horizon: int | None = None) -> np.ndarray:
    """The gain (Eq. 1) the model predicts for following each policy on each goal from
    the engine's random starts (a uniform free cell other than the goal; uniform in
    the cell, as the model assumes): the mean of :func:`policy_values` over those
    cells, under the ``gain`` reading.  n x G."""
    gain_shift, _ = dynamics(readings)
    V = policy_values(P, policies, goal_states, q.gamma, domain, horizon)
    return _start_mean(V[:, :, domain.free_states]) * q.gamma ** gain_shift


@checked
def library_values(P, policies, goal_states, q: QParams = QParams(),
                   readings: Readings = Readings(), domain: Domain = OFFICE):
    """Everything GPI needs from a library, one successor representation per policy:
    (GPI's policies G x S int8 and action values G x S x A, as :func:`gpi`; each
    policy's predicted gain n x G, as :func:`predicted_gain`)."""
    Pf, free, pols, gamma, cols = _prepare(P, policies, goal_states, q.gamma, domain)
    if len(pols) == 0:
        raise PrlibError("library: empty; GPI needs at least one policy")
    gain_shift, _ = dynamics(readings)
    G = len(cols)
    Qmax = np.full((G, free.size, domain.n_actions), -np.inf)
    gains = np.zeros((len(pols), G))
    for i, pol in enumerate(pols):
        Q = _q_free(Pf, pol[free], gamma, cols)
        Qmax = np.maximum(Qmax, Q)
        V = np.take_along_axis(Q, np.broadcast_to(pol[free][None, :, None], (G, free.size, 1)),
                               axis=2)[..., 0]
        gains[i] = _start_mean(V) * gamma ** gain_shift
    Q = np.zeros((G, domain.n_states, domain.n_actions))
    Q[:, free] = Qmax
    # rounded so that float noise in the last digits never decides a tie (first action wins)
    return np.round(Q, 10).argmax(axis=2).astype(np.int8), Q, gains


# ----------------------------------------------------------------- GPI
@checked
def gpi(P, policies, goal_states, gamma: float = QParams().gamma,
        domain: Domain = OFFICE) -> tuple[np.ndarray, np.ndarray]:
    """GPI over ``policies`` (n x S, n >= 1) for each goal: (the GPI policies G x S
    int8, arg max_a max_i Q^{Pi_i}(s, a), ties to the first action; their action
    values max_i Q^{Pi_i}, G x S x A)."""
    pol, Q, _ = library_values(P, policies, goal_states, QParams(gamma=gamma), Readings(), domain)
    return pol, Q


def _library_policies(library, domain: Domain) -> np.ndarray:
    pols = library_policies(library, domain)
    if len(pols) == 0:
        raise PrlibError("library: empty; GPI needs at least one policy")
    return pols


def _gpi_on(library, task, domain, model, q, readings, samples, seed):
    """GPI's (policy, action values) on one task, for :func:`gpi_policy` and :func:`gpi_q`."""
    t = as_task(task, domain or getattr(library, "domain", None))
    d = t.domain
    pols = _library_policies(library, d)
    P = cell_model(d, readings, samples, seed) if model is None else model
    pol, Q = gpi(P, pols, [t.state], q.gamma, d)
    return pol[0], Q[0]


@checked
def gpi_policy(library, task, domain: Domain | None = None, model=None,
               q: QParams = QParams(), readings: Readings = Readings(),
               samples: int = TheoryParams().model_samples, seed: int = 0) -> np.ndarray:
    """The (S,) int8 GPI policy of ``library`` (a PolicyLibrary or an n x S array of
    actions) on ``task`` (a Task, a task name or a goal cell):
    pi(s) = arg max_a max_i Q^{Pi_i}(s, a), each Q^{Pi_i} from the policy's successor
    representation on the cell model ``model`` (default :func:`cell_model` of the
    domain with ``samples`` and ``seed``, under ``readings``' wall rule)."""
    return _gpi_on(library, task, domain, model, q, readings, samples, seed)[0]


@checked
def gpi_q(library, task, domain: Domain | None = None, model=None,
          q: QParams = QParams(), readings: Readings = Readings(),
          samples: int = TheoryParams().model_samples, seed: int = 0) -> np.ndarray:
    """GPI's action values max_i Q^{Pi_i}(s, a) (S x A) on ``task``; arguments as
    :func:`gpi_policy`.  The Q0 of :func:`gpi_learning`."""
    return _gpi_on(library, task, domain, model, q, readings, samples, seed)[1]


@checked
def gpi_learning(goals, seeds, Q0, q: QParams = QParams(), readings: Readings = Readings(),
                 domain: Domain = OFFICE, n_threads: int | None = None) -> LearningResult:
    """GPI-guided learning: run r learns goal state ``goals[r]`` for ``q.episodes``
    episodes by Q-learning from ``Q0[r]`` (GPI's action values, :func:`gpi`), acting
    fully greedily (ties at random), as PRQ-Learning's Pi_Omega episodes do."""
    Q0 = check_array("Q0", Q0, finite=False)
    S, A = domain.n_states, domain.n_actions
    seeds = check_seeds("seeds", seeds)
    if Q0.shape != (len(seeds), S, A):
        raise PrlibError(f"Q0: expected one S x A table per run, shape ({len(seeds)}, {S}, {A}), "
                         f"got {Q0.shape}")
    if not np.isfinite(Q0).all():
        raise PrlibError("Q0: action values must be finite")
    return learn(goals, seeds, strategy("1-greedy"), q, readings, domain, Q0=Q0,
                 n_threads=n_threads)
