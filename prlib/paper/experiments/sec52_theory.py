"""Notebook 05 (Sec. 5.2, Theorems 1-3): the measurements behind the theorems, for
the PLPR libraries of notebook 04 (:func:`prlib.paper.experiments.sec63_plpr.plpr`).

* :func:`optimal`     W*_Omega of the 50 tasks and of ``n_held_out`` new tasks (Definition 6).
* :func:`reuse_matrix` W_ij, the reuse gain of task i's optimal policy on every task j
  (Definition 4), and a second estimate of ``replicate_pairs`` pairs for its noise.
* :func:`audit`       independent re-estimates of W_max and W_Pi for every PRQ-Learning
  execution of PLPR (the references of Eq. 7).
* :func:`held_out`    PRQ-Learning on the new tasks reusing each final library (Theorem 3).
* :func:`theorems`    everything C14 and C15 read, per delta: eta, optimality, the
  symmetry of delta-similarity, Definition 8 per execution, Theorem 2's level, Eq. 8.

The reuse gain's theta is the one PRQ-Learning estimates inside PLPR: K =
``episodes`` (Sec. 6.3's K), H, psi and upsilon by the ``nu_sec63`` reading;
the one-episode theta (K = 1) that every reuse call inside Table 2 runs is
measured beside it.  Every estimate has its own named stream: the W*
evaluation, the matrix, its replicate, each re-estimate of the audit and of
the held-out runs, the held-out runs themselves.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ... import theory
from ..config import PRQParams, QParams, Readings, ReuseParams
from ...domain import held_out_tasks
from ...reuse import prq
from .base import DYNAMICS, EPISODE, Result, experiment
from .sec63_plpr import PLPRRun, plpr, tasks

#: Draws of :func:`prlib.theory.eta_exact_estimator` per execution (ours).
EXACT_DRAWS = 200


def _theta(c) -> tuple[QParams, ReuseParams]:
    """theta of the reuse gain: Sec. 6.3's K, H, alpha, gamma; psi, and upsilon by ``nu_sec63``."""
    return (QParams(alpha=c.q.alpha, gamma=c.q.gamma, episodes=c.q.episodes, horizon=c.q.horizon),
            ReuseParams(psi=c.reuse.psi, nu=c.readings.nu_sec63))


def _dynamics(c) -> Readings:
    """The readings of the moves, starts and gains (the only ones an evaluation or pi-reuse run reads)."""
    return Readings(wall=c.readings.wall, gain=c.readings.gain, noise=c.readings.noise,
                    starts=c.readings.starts)


# ----------------------------------------------------------------- W*
@dataclass
class Optimal(Result):
    """W*_Omega of ``goals`` (the ``n_tasks`` tasks of Fig. 6, then the held-out ones):
    ``W`` (gain of the planned policy), ``se``, ``upper`` (a valid bound), ``bfs``
    (the naive shortest-path value), ``policy`` (goals x S), ``rooms`` per goal."""

    goals: np.ndarray
    n_tasks: int
    rooms: np.ndarray
    W: np.ndarray
    se: np.ndarray
    upper: np.ndarray
    bfs: np.ndarray
    policy: np.ndarray

    @property
    def held_out(self) -> slice:
        return slice(self.n_tasks, len(self.goals))


@experiment("sec52/optimal", result=Optimal, modules=("theory", "paper/experiments/sec63_plpr"),
            reads=("q.gamma", "q.horizon", "plpr.n_tasks", "plpr.task_seed", "theory.n_held_out",
                   "theory.optimal_episodes", "theory.model_samples", *EPISODE))
def optimal(c) -> Optimal:
    """W* of the tasks and of the held-out tasks: value iteration on a Monte Carlo cell
    model (stream ``model``), the planned policy followed ``optimal_episodes`` episodes
    (stream ``evaluation``, one seed per task)."""
    ts = tasks(c)
    goals = ts + held_out_tasks(ts, c.theory.n_held_out, c.seed("held-out-tasks"), c.domain)
    q = QParams(gamma=c.q.gamma, horizon=c.q.horizon)
    o = theory.optimal_gain(goals, c.theory.optimal_episodes, c.theory.model_samples, c.seed("model"),
                            c.seeds("evaluation", len(goals)), q, _dynamics(c), c.domain)
    return Optimal(np.array([t.goal for t in goals]), len(ts), np.array([t.room for t in goals]),
                   o.W, o.se, o.upper, o.bfs, o.policy)


# ----------------------------------------------------------------- the reuse-gain matrix
@dataclass
class ReuseMatrix(Result):
    """``W[i, j]``: the reuse gain (one K-episode pi-reuse run) of task i's optimal policy
    on goal j of :class:`Optimal` (tasks, then held-out tasks); ``sd``: the standard
    deviation of one estimate, from ``rep_1`` (W_ij, W_ji of the pairs ``rep_i``,
    ``rep_j`` in ``W``) and ``rep_2`` (their second, independent estimate)."""

    W: np.ndarray
    sd: float
    rep_i: np.ndarray
    rep_j: np.ndarray
    rep_1: np.ndarray
    rep_2: np.ndarray

    def replicate(self) -> theory.Replicate:
        return theory.Replicate(self.rep_i, self.rep_j, self.rep_1, self.rep_2, float(self.sd))


@experiment("sec52/reuse-matrix", result=ReuseMatrix, needs=(optimal,), modules=("theory",),
            reads=("q", "reuse.psi", "readings.nu_sec63", *EPISODE,
                   "theory.replicate_pairs"))
def reuse_matrix(c, opt: Optimal) -> ReuseMatrix:
    """W_ij for every task i and goal j (stream ``matrix``), and ``replicate_pairs`` random
    pairs of tasks (stream ``replicate-pairs``) estimated again both ways (``replicate``)."""
    q, reuse = _theta(c)
    n, m = opt.n_tasks, len(opt.goals)
    pol = opt.policy[:n]
    W, _ = theory.reuse_gain_matrix(pol, opt.goals, c.seeds("matrix", n * m), 1, q, reuse, _dynamics(c),
                                    c.domain)
    pick = theory.replicate_pairs(n, c.theory.replicate_pairs, c.seed("replicate-pairs"))
    rep = theory.replicated_estimate(pol, opt.goals[:n], W, pick, c.seeds("replicate", 2 * len(pick)),
                                     1, q, reuse, _dynamics(c), c.domain)
    return ReuseMatrix(W, rep.sd, rep.i, rep.j, rep.first, rep.second)


# ----------------------------------------------------------------- re-estimates
def _references(c, policies, goal_cells, W_max_pol, prefix: list[str]) -> dict:
    """Fresh estimates for Eq. 7: the reuse gain of ``W_max_pol[p]`` on goal p with theta
    K = 1 (``confirm`` episodes) and K = ``episodes`` (``learn_runs`` runs), and the
    greedy gain of ``policies[p]`` (``theory_eval_episodes`` episodes).  ``prefix[p]``
    names the streams of p's group (one group per delta, in order)."""
    q, reuse = _theta(c)
    dyn = _dynamics(c)
    groups = list(dict.fromkeys(prefix))
    count = {g: prefix.count(g) for g in groups}
    lr = c.theory.learn_runs

    def seeds(kind, per):
        return np.concatenate([c.seeds(f"{g}/{kind}", count[g] * per) for g in groups])

    n = np.arange(len(goal_cells))
    out = {}
    out["W_max_one"], out["W_max_one_se"] = theory.reuse_gains(
        W_max_pol, n, goal_cells, seeds("w-max-one", 1), c.theory.confirm, replace(q, episodes=1),
        reuse, dyn, c.domain)
    out["W_max_learn"], out["W_max_learn_se"] = theory.reuse_gains(
        W_max_pol, n, goal_cells, seeds("w-max-learn", theory.runs_per_pair(q, lr)), lr, q, reuse, dyn,
        c.domain)
    out["W_pi"], out["W_pi_se"] = theory.policy_gain(policies, goal_cells, seeds("w-pi", 1),
                                                     c.theory.theory_eval_episodes, q, dyn, c.domain)
    return out


@dataclass
class References(Result):
    """The independent references of Eq. 7 for PRQ-Learning executions: ``member`` the
    task whose library policy is the most similar (by the reuse-gain matrix) to the task
    learned; ``W_max_one``/``W_max_learn`` the reuse gain of that member's learned policy
    with theta K = 1 and K = ``episodes``; ``W_pi`` the greedy gain of the learned policy;
    each with its standard error ``*_se``."""

    member: np.ndarray
    W_max_one: np.ndarray
    W_max_one_se: np.ndarray
    W_max_learn: np.ndarray
    W_max_learn_se: np.ndarray
    W_pi: np.ndarray
    W_pi_se: np.ndarray


@dataclass
class Audit(References):
    """:class:`References` for every PRQ-Learning execution of PLPR, arrays [delta,
    execution, position in the order] (position 0, met with an empty library, is NaN)."""

    deltas: np.ndarray


_REFS = ("W_max_one", "W_max_one_se", "W_max_learn", "W_max_learn_se", "W_pi", "W_pi_se")


@experiment("sec52/audit", result=Audit, needs=(plpr, optimal, reuse_matrix), modules=("theory",),
            reads=("q", "reuse.psi", "readings.nu_sec63", *EPISODE,
                   "theory.theory_deltas", "theory.confirm", "theory.learn_runs",
                   "theory.theory_eval_episodes"))
def audit(c, run: PLPRRun, opt: Optimal, M: ReuseMatrix) -> Audit:
    """The references of Eq. 7 for each execution at positions 1 ..: streams
    ``delta-<d>/w-max-one``, ``/w-max-learn``, ``/w-pi``."""
    run = run.select(run.indices(c.theory.theory_deltas))
    nd, ne, nt = run.added.shape
    member = np.full((nd, ne, nt), -1, np.int64)
    best_pol, pol, cells, at, prefix = [], [], [], [], []
    for d, delta in enumerate(run.deltas):
        for e in range(ne):
            pos, tid = run.members(d, e)
            for t in range(1, nt):
                k = int(np.searchsorted(pos, t))  # library members added before t
                j = int(run.order[e, t])
                i = int(np.argmax(M.W[tid[:k], j]))
                member[d, e, t] = tid[i]
                best_pol.append(run.policy[d, e, pos[i]])
                pol.append(run.policy[d, e, t])
                cells.append(opt.goals[j])
                at.append((d, e, t))
                prefix.append(f"delta-{delta:g}")
    refs = _references(c, np.array(pol), np.array(cells), np.array(best_pol), prefix)
    d_, e_, t_ = np.array(at).T
    out = {}
    for k in _REFS:
        out[k] = np.full((nd, ne, nt), np.nan)
        out[k][d_, e_, t_] = refs[k]
    return Audit(deltas=run.deltas, member=member, **out)


# ----------------------------------------------------------------- Theorem 3's runs
@dataclass
class HeldOut(References):
    """PRQ-Learning on each held-out task reusing each final library, arrays [delta,
    execution, held-out task]: ``W_omega`` (the average gain of the learning, Eq. 1),
    ``W_max_hat``/``W_pi_hat`` (PRQ-Learning's own max_i W_i and W_0), and its
    :class:`References` (``member`` the library's most similar task)."""

    deltas: np.ndarray
    W_omega: np.ndarray
    W_max_hat: np.ndarray
    W_pi_hat: np.ndarray


@experiment("sec52/held-out", result=HeldOut, needs=(plpr, optimal, reuse_matrix), modules=("theory",),
            reads=("q", "reuse.psi", "prq", "readings.nu_sec63", *DYNAMICS, "readings.eq4", "readings.w_omega",
                   "readings.w_window", "theory.theory_deltas", "theory.confirm", "theory.learn_runs", "theory.theory_eval_episodes"))
def held_out(c, run: PLPRRun, opt: Optimal, M: ReuseMatrix) -> HeldOut:
    """One PRQ-Learning run per (delta, execution, held-out task): stream
    ``delta-<d>/prq``; then the references (``delta-<d>/w-max-one`` ...)."""
    run = run.select(run.indices(c.theory.theory_deltas))
    nd, ne, _ = run.added.shape
    held = np.arange(opt.n_tasks, len(opt.goals))
    nh = len(held)
    libs, sizes = run.final_libraries()
    dd, ee, hh = (a.ravel() for a in np.meshgrid(np.arange(nd), np.arange(ne), np.arange(nh),
                                                  indexing="ij"))
    q, reuse = _theta(c)
    readings = Readings(wall=c.readings.wall, gain=c.readings.gain, noise=c.readings.noise,
                        starts=c.readings.starts, eq4=c.readings.eq4,
                        w_omega=c.readings.w_omega, w_window=c.readings.w_window)
    seeds = np.concatenate([c.seeds(f"delta-{delta:g}/prq", ne * nh) for delta in run.deltas])
    states = theory.goal_states(opt.goals[held[hh]], c.domain)
    r = prq(states, seeds, libs[dd, ee], sizes[dd, ee], q, reuse,
            PRQParams(tau0=c.prq.tau0, dtau=c.prq.dtau), readings, c.domain)
    Wf = r.extra["W_final"]
    L = libs.shape[2]
    in_lib = np.arange(L)[None, :] < sizes[dd, ee][:, None]
    W_max_hat = np.where(in_lib, Wf[:, 1:1 + L], -np.inf).max(axis=1)
    lib_tasks = np.zeros((nd, ne, L), np.int64)
    for d in range(nd):
        for e in range(ne):
            tid = run.members(d, e)[1]
            lib_tasks[d, e, :len(tid)] = tid
    tid = lib_tasks[dd, ee]
    best = np.argmax(np.where(in_lib, M.W[tid, held[hh][:, None]], -np.inf), axis=1)
    ties = c.readings.policy_ties  # a stream of its own only when the ties are drawn
    pols = r.policies(ties, c.seeds("ties", len(seeds)) if ties == "random" else None)
    refs = _references(c, pols, opt.goals[held[hh]], libs[dd, ee, best],
                       [f"delta-{run.deltas[d]:g}" for d in dd])
    shape = (nd, ne, nh)
    return HeldOut(deltas=run.deltas, W_omega=r.W.reshape(shape), W_max_hat=W_max_hat.reshape(shape),
                   W_pi_hat=Wf[:, 0].reshape(shape), member=tid[np.arange(len(best)), best].reshape(shape),
                   **{k: v.reshape(shape) for k, v in refs.items()})


# ----------------------------------------------------------------- what the claims read
@dataclass
class Theorems(Result):
    """Everything C14 and C15 read (:mod:`prlib.paper.claims.sec52`), per delta of ``deltas``.

    PRQ-Learning inside PLPR, [delta, execution, position 1 ..]: ``eta`` (Eq. 7 with
    theta K = ``episodes``; NaN where not measurable), ``eta_one`` (theta K = 1),
    ``eta_exact`` [draw, ...] (the eta an exact estimator would get from the
    references' noise alone), ``optimal`` (W_Pi / W*), ``W_max_hat``, ``W_max_ref``,
    ``W_pi_hat``, ``W_pi_ref`` (Fig. 11's pairs); ``lib_size`` [delta, execution, position].

    delta-similarity over the tasks' pairs [delta]: ``sim_pairs``/``sim_one_way``
    (beyond ``z`` standard errors) and ``*_raw`` (point estimates).  The reuse
    distance: ``D`` (tasks x tasks), ``rooms``, ``asym`` = [relative, noise_relative,
    significant_fraction, split_half_r], ``sd``.

    Definition 8 per final library [delta, execution]: ``basis_i``, ``basis_ii``,
    ``similar_pairs`` (``pairs_tested`` in the direction Eq. 6 tested when the
    policy was added, ``pairs_untested`` the other), ``uncovered``, ``outside``.
    Theorem 2: the eta of the ``strict`` (minimum over executions, NaN as 0) and
    ``median`` readings [delta], ``t2_level_*`` = 2 eta delta and ``t2_basis_*``
    [delta, execution] (NaN where the level exceeds 1).

    Theorem 3 on the held-out runs [delta, execution, held-out task]: ``W_omega``,
    ``eta3`` (each run's own eta), ``optimal3`` (W_Pi / W*: Definition 10 asks the
    learned policy to be optimal), ``bound`` = eta delta W* (NaN without eta),
    ``holds`` (False without eta), ``bound_eta1`` = delta W*, ``holds_eta1``.
    """

    deltas: np.ndarray
    z: float
    eta: np.ndarray
    eta_one: np.ndarray
    eta_exact: np.ndarray
    optimal: np.ndarray
    W_max_hat: np.ndarray
    W_max_ref: np.ndarray
    W_pi_hat: np.ndarray
    W_pi_ref: np.ndarray
    lib_size: np.ndarray
    sim_pairs: np.ndarray
    sim_one_way: np.ndarray
    sim_pairs_raw: np.ndarray
    sim_one_way_raw: np.ndarray
    D: np.ndarray
    rooms: np.ndarray
    asym: np.ndarray
    sd: float
    basis_i: np.ndarray
    basis_ii: np.ndarray
    similar_pairs: np.ndarray
    pairs_tested: np.ndarray
    pairs_untested: np.ndarray
    uncovered: np.ndarray
    outside: np.ndarray
    t2_eta_strict: np.ndarray
    t2_eta_median: np.ndarray
    t2_level_strict: np.ndarray
    t2_level_median: np.ndarray
    t2_basis_strict: np.ndarray
    t2_basis_median: np.ndarray
    W_omega: np.ndarray
    eta3: np.ndarray
    optimal3: np.ndarray
    bound: np.ndarray
    holds: np.ndarray
    bound_eta1: np.ndarray
    holds_eta1: np.ndarray

    #: The names of the entries of ``asym``.
    ASYM = ("relative", "noise_relative", "significant_fraction", "split_half_r")

    def asymmetry(self) -> dict:
        return dict(zip(self.ASYM, np.asarray(self.asym, dtype=float).tolist()))


def _basis(run: PLPRRun, d: int, W, W_star, level: float, se, z: float) -> list:
    """Definition 8 of every execution's final library at delta index d, at ``level``."""
    return [theory.is_basis_library(W[tid], W_star, level, tid, se[tid], z)
            for tid in (run.members(d, e)[1] for e in range(run.order.shape[0]))]


@experiment("sec52/theorems", result=Theorems, needs=(plpr, optimal, reuse_matrix, audit, held_out),
            modules=("theory",), reads=("theory.theory_deltas", "theory.z"))
def theorems(c, run: PLPRRun, opt: Optimal, M: ReuseMatrix, a: Audit, h: HeldOut) -> Theorems:
    """The measurements of Theorems 1-3 from the experiments above (stream ``eta-exact``
    for the exact-estimator draws)."""
    run = run.select(run.indices(c.theory.theory_deltas))
    z = float(c.theory.z)
    n = opt.n_tasks
    W, Ws = M.W, opt.W
    se = np.full(W.shape, float(M.sd))
    later = slice(1, None)  # position 0 met an empty library: no PRQ-Learning there
    eta = theory.proper_execution(run.W_max, a.W_max_learn, run.W_omega, a.W_pi)
    eta_one = theory.proper_execution(run.W_max, a.W_max_one, run.W_omega, a.W_pi)
    exact = theory.eta_exact_estimator(a.W_max_learn, a.W_max_learn_se, a.W_pi, a.W_pi_se,
                                       EXACT_DRAWS, c.seed("eta-exact"))
    optimal_ = theory.optimality(a.W_pi, Ws[run.order][None])
    out = {"eta": eta[..., later], "eta_one": eta_one[..., later], "eta_exact": exact[..., later],
           "optimal": optimal_[..., later], "W_max_hat": run.W_max[..., later],
           "W_max_ref": a.W_max_learn[..., later], "W_pi_hat": run.W_omega[..., later],
           "W_pi_ref": a.W_pi[..., later], "lib_size": run.lib_size}
    nd, ne = len(run.deltas), run.order.shape[0]
    per_d = {k: np.zeros(nd) for k in ("sim_pairs", "sim_one_way", "sim_pairs_raw", "sim_one_way_raw",
                                       "t2_eta_strict", "t2_eta_median", "t2_level_strict",
                                       "t2_level_median")}
    per_de = {k: np.zeros((nd, ne)) for k in ("basis_i", "basis_ii", "similar_pairs", "pairs_tested",
                                              "pairs_untested", "uncovered", "outside",
                                              "t2_basis_strict", "t2_basis_median")}
    for d, delta in enumerate(run.deltas):
        s = theory.similarity_asymmetry(W[:, :n], Ws[:n], delta, se=float(M.sd), z=z)
        per_d["sim_pairs"][d], per_d["sim_one_way"][d] = s["similar_pairs"], s["one_way"]
        per_d["sim_pairs_raw"][d], per_d["sim_one_way_raw"][d] = s["similar_pairs_raw"], s["one_way_raw"]
        for e, chk in enumerate(_basis(run, d, W, Ws, delta, se, z)):
            # library order is insertion order: for a pair (i, k) with k < i, Eq. 6 saw k when
            # it added i (an estimation error); with k > i it never tested that direction
            per_de["basis_i"][d, e], per_de["basis_ii"][d, e] = chk.condition_i, chk.condition_ii
            per_de["similar_pairs"][d, e] = len(chk.similar_pairs)
            per_de["pairs_tested"][d, e] = sum(k < i for i, k in chk.similar_pairs)
            per_de["pairs_untested"][d, e] = sum(k > i for i, k in chk.similar_pairs)
            per_de["uncovered"][d, e], per_de["outside"][d, e] = len(chk.uncovered), chk.n_tasks_outside
        e_d = out["eta"][d]
        readings = {"strict": float(np.nanmin(e_d)) if np.isfinite(e_d).all() else 0.0,
                    "median": float(np.nanmedian(e_d))}
        for name, value in readings.items():
            level = theory.theorem2_level(value, delta)
            per_d[f"t2_eta_{name}"][d], per_d[f"t2_level_{name}"][d] = value, level
            per_de[f"t2_basis_{name}"][d] = (np.nan if level > 1 else
                                             [b.is_basis for b in _basis(run, d, W, Ws, level, se, z)])
    asym = theory.distance_asymmetry(W[:, :n], Ws[:n], M.replicate(), z)
    # Theorem 3 on the held-out runs
    eta3 = theory.proper_execution(h.W_max_hat, h.W_max_learn, h.W_pi_hat, h.W_pi)
    Wh = np.broadcast_to(Ws[opt.held_out][None, None, :], eta3.shape)
    optimal3 = theory.optimality(h.W_pi, Wh)
    bound, holds, bound1, holds1 = (np.zeros(eta3.shape) for _ in range(4))
    for d, delta in enumerate(run.deltas):
        bound[d], holds[d] = theory.theorem3_runs(h.W_omega[d], eta3[d], delta, Wh[d])
        bound1[d], holds1[d] = theory.theorem3_bound(h.W_omega[d], 1.0, delta, Wh[d])
    return Theorems(run.deltas, z, **out, **per_d, D=theory.reuse_distance(W[:, :n], Ws[:n]),
                    rooms=opt.rooms[:n], asym=np.array([asym[k] for k in Theorems.ASYM]),
                    sd=float(M.sd), **{k: (v.astype(bool) if k in ("basis_i", "basis_ii") else v)
                                       for k, v in per_de.items()},
                    W_omega=h.W_omega, eta3=eta3, optimal3=optimal3, bound=bound, holds=holds.astype(bool),
                    bound_eta1=bound1, holds_eta1=holds1.astype(bool))
