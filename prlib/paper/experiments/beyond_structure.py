"""Notebook 08 (beyond the paper): does PLPR learn *any* domain's structure, and is
Eq. 4 the right way to choose a policy?

* :func:`plpr_on` (one experiment per map of :data:`MAP_NAMES`): PLPR (Table 3) at every
  delta, ``runs`` executions, on the map's own task distribution (tasks in rooms, as in
  Fig. 6, :func:`n_tasks_of` of them).  The office's is notebook 04's run itself.
* :func:`structure` (per map): every task assigned to the final library's policy that
  serves it best (the largest reuse gain, :data:`SETTINGS` ``screen_episodes``
  one-episode pi-reuse episodes from Q = 0 per pair), scored against the rooms by the
  adjusted Rand index, beside a chance baseline (the same library size, tasks assigned
  uniformly at random).
* :func:`bandit_fig4`: PRQ-Learning on Fig. 4's libraries with Eq. 4 (both readings) and
  the other rules of :data:`RULES`, ``lockin_runs`` runs each, against always reusing each
  library policy (the regret's reference).
* :func:`bandit_plpr`: PLPR's task sequence (the office, delta :data:`SETTINGS`
  ``bandit_delta``) with each rule in PRQ-Learning, and every task's comparator: each
  policy of the library the rule's own run held when the task arrived, always reused
  (:func:`held_library_gains`), the regret's reference.
* :func:`cost`: time and memory of PLPR against map cells and number of tasks.

Every setting below was fixed before the first run (docs/claims.md, B7-B9).
"""
from __future__ import annotations

import os
import time
import tracemalloc
from dataclasses import dataclass

import numpy as np
from sklearn.metrics import adjusted_rand_score

from ...checks import check_int
from ..config import QParams, ReuseParams
from ...domain import OFFICE, load_map, task, task_distribution
from ...library import PLPRRun, plpr_sequence
from ...results import delta_index, end_window, name_index
from ...reuse import prq, reuse_runs
from .base import Result, experiment
from .sec62_prq import LIBRARIES, PRQ_READINGS, PastPolicies, past
from .sec63_plpr import PLPR_READINGS, Orders, orders, plpr

#: The maps of notebook 08 (:func:`prlib.domain.load_map`).
MAP_NAMES = ("office", "fourrooms", "office2x2", "open")


@dataclass(frozen=True)
class Settings:
    """Notebook 08's own settings (ours), fixed before any of its runs."""

    screen_episodes: int = 20
    """One-episode pi-reuse episodes (Q = 0, psi, upsilon of Sec. 6.3) per (library policy,
    task) pair: the reuse gain that assigns a task to a core-policy."""
    chance_draws: int = 200
    """Random assignments per library of the chance baseline."""
    bandit_delta: float = 0.25
    """PLPR's task sequence with each rule: the office at this delta (Fig. 8's)."""
    ucb_c: float = 1.0
    """UCB1's bonus factor: sqrt(2 ln k / U_j) as Auer et al. (2002), gains in [0, 1]."""
    thompson_c: float = 0.5
    """Gaussian Thompson sampling: the largest standard deviation of a gain in [0, 1]."""
    eps_c: float = 5.0
    """Decaying epsilon-greedy: epsilon_k = min(1, c n / (k + 1)) over n policies."""
    cost_maps: tuple = ("fourrooms", "office", "office2x2")
    """The maps of the cost against cells (169, 504 and 2016 cells)."""
    cost_tasks: tuple = (10, 20, 40)
    """The task counts of the cost against tasks (on the office)."""
    cost_map_tasks: int = 12
    """Tasks per map in the cost against cells."""
    cost_runs: int = 2
    """Executions per cost measurement (one delta, ``bandit_delta``)."""


SETTINGS = Settings()

#: The choice rules compared (name -> (kernel rule, its parameter)); the first two are
#: Eq. 4 under the two ``eq4`` readings.
RULES = {"eq4-sample": ("sample", 0.0), "eq4-argmax": ("argmax", 0.0),
         "ucb1": ("ucb1", SETTINGS.ucb_c), "thompson": ("thompson", SETTINGS.thompson_c),
         "eps-decay": ("eps-decay", SETTINGS.eps_c)}

_PLPR_READS = ("runs", "q", "exploration", "reuse.psi", "prq", "plpr.deltas", "plpr.n_tasks",
               "plpr.task_seed") + PLPR_READINGS


def n_tasks_of(dom, n_tasks: int) -> int:
    """Tasks of a map: the office's density, ``n_tasks`` per its 15 rooms (50 on the office
    and the open map, 13 on the four rooms, 200 on the 2 x 2 office)."""
    return int(round(n_tasks * dom.n_rooms / OFFICE.n_rooms))


def tasks_of(name: str, c) -> np.ndarray:
    """The goal cells (tasks x 2) of map ``name``'s task distribution (Fig. 6's rule)."""
    dom = load_map(name)
    return np.array([t.goal for t in task_distribution(n_tasks_of(dom, c.plpr.n_tasks),
                                                        c.plpr.task_seed, dom)])


def _reuse(c) -> ReuseParams:
    return ReuseParams(psi=c.reuse.psi, nu=c.readings.nu_sec63)


def _plpr_map(name: str):
    def body(c) -> PLPRRun:
        return plpr_sequence(tasks_of(name, c), c.plpr.deltas, c.runs, seeds=c.seeds, domain=load_map(name),
                             q=c.q, reuse=_reuse(c), prq_params=c.prq, readings=c.readings,
                             exploration=c.exploration)
    body.__name__ = body.__qualname__ = f"plpr_{name}"
    body.__doc__ = f"PLPR on the {name} map, every delta, ``runs`` executions."
    return experiment(f"beyond/structure/plpr-{name}", result=PLPRRun, reads=_PLPR_READS)(body)


#: PLPR per map: the office's is notebook 04's experiment.
PLPR = {"office": plpr, **{m: _plpr_map(m) for m in MAP_NAMES if m != "office"}}


def plpr_on(name: str, cfg) -> PLPRRun:
    """PLPR on map ``name`` under ``cfg`` (cached)."""
    if name not in PLPR:
        raise ValueError(f"map: must be one of {', '.join(PLPR)}, got {name!r}")
    return PLPR[name](cfg)


@dataclass
class Structure(Result):
    """The structure score of one map's PLPR run, [d, e] = (delta, execution), t a task.

    ``room[t]`` the room of task t (the partition scored against); ``size[d, e]`` the
    final library size; ``best[d, e, t]`` the library member that serves task t best and
    ``best_gain`` its reuse gain; ``in_room[d, e, t]`` whether that member's goal lies in
    task t's room; ``ari[d, e]`` the adjusted Rand index of ``best`` against ``room``;
    ``chance_mean``/``chance_hi[d, e]`` the mean and 97.5 % quantile of the index of random
    assignments to ``size`` policies; ``room_counts[d, e, r]`` the core-policies per room
    (Fig. 8); ``gain[d, e]`` the mean of the tasks' gains (Eq. 1) during PLPR."""

    map: str
    deltas: np.ndarray
    room: np.ndarray
    size: np.ndarray
    best: np.ndarray
    best_gain: np.ndarray
    in_room: np.ndarray
    ari: np.ndarray
    chance_mean: np.ndarray
    chance_hi: np.ndarray
    room_counts: np.ndarray
    gain: np.ndarray

    def index(self, delta: float) -> int:
        return delta_index(self.deltas, delta)


def reuse_gains(run: PLPRRun, d: int, e: int, seeds, episodes: int, q: QParams, reuse: ReuseParams,
                readings, chunk: int = 2048) -> np.ndarray:
    """A reuse gain of every member of the final library (d, e) on every task of the run,
    under another θ than the paper's runs (Definition 4's W_i^θ depends on θ = (K, H, ψ, υ)):
    the mean gain of ``episodes`` one-episode pi-reuse episodes from Q = 0 (alpha = 0 keeps
    Q = 0: each episode is a fresh one-episode run).  (members x tasks)"""
    lib = run.library(d, e)
    dom = run.domain
    n, nt = len(lib), len(run.goals)
    states = np.array([dom.state(tuple(g)) for g in run.goals])
    q0 = QParams(alpha=0.0, gamma=q.gamma, episodes=episodes, horizon=q.horizon)
    member, tid = np.repeat(np.arange(n), nt), np.tile(np.arange(nt), n)
    out = np.zeros(n * nt)
    for a in range(0, n * nt, chunk):  # the runs' Q tables are dropped chunk by chunk
        b = min(a + chunk, n * nt)
        out[a:b] = reuse_runs(lib.policies, member[a:b], states[tid[a:b]], seeds[a:b], q0, reuse,
                              readings, dom).gains.mean(axis=1)
    return out.reshape(n, nt)


def _structure_map(name: str):
    def body(c, run: PLPRRun) -> Structure:
        s = SETTINGS
        dom = run.domain
        room = np.array([dom.room_of(tuple(g)) for g in run.goals])
        nd, ne, nt = run.gain.shape
        size = run.added.sum(axis=2)
        best = np.zeros((nd, ne, nt), np.int64)
        best_gain, in_room = np.zeros((nd, ne, nt)), np.zeros((nd, ne, nt), bool)
        ari, chance_mean, chance_hi = (np.zeros((nd, ne)) for _ in range(3))
        rng = np.random.default_rng(c.seed("chance"))
        for d in range(nd):
            for e in range(ne):
                n = int(size[d, e])
                W = reuse_gains(run, d, e, c.seeds(f"delta-{run.deltas[d]:g}/execution-{e}/screen", n * nt),
                                s.screen_episodes, c.q, _reuse(c), c.readings)
                best[d, e] = np.argmax(W, axis=0)  # ties: the first member (no BLAS here)
                best_gain[d, e] = W[best[d, e], np.arange(nt)]
                goals = run.library(d, e).goals
                in_room[d, e] = np.array([dom.room_of(tuple(goals[b])) for b in best[d, e]]) == room
                ari[d, e] = adjusted_rand_score(room, best[d, e])
                draws = [adjusted_rand_score(room, rng.integers(n, size=nt)) for _ in range(s.chance_draws)]
                chance_mean[d, e], chance_hi[d, e] = np.mean(draws), np.quantile(draws, 0.975)
        room_counts = np.stack([run.rooms(d) for d in range(nd)])
        return Structure(name, run.deltas, room, size, best, best_gain, in_room, ari, chance_mean,
                         chance_hi, room_counts, run.gain.mean(axis=2))
    body.__name__ = body.__qualname__ = f"structure_{name}"
    body.__doc__ = f"The structure score of PLPR on the {name} map."
    return experiment(f"beyond/structure/score-{name}", result=Structure, needs=(PLPR[name],),
                      reads=("q", "reuse.psi") + PLPR_READINGS)(body)


STRUCTURE = {m: _structure_map(m) for m in MAP_NAMES}


def structure(cfg, maps=MAP_NAMES) -> dict:
    """The structure score of every map of ``maps`` (name -> :class:`Structure`)."""
    return {m: STRUCTURE[m](cfg) for m in maps}


# ------------------------------------------------------------------ Eq. 4 against bandit rules
@dataclass
class BanditFig4(Result):
    """PRQ-Learning on Fig. 4's libraries with each rule, ``lockin_runs`` runs on Omega;
    [i, l, ...] = (rule of ``rules``, library of ``libraries``).

    ``curve[i, l, k]`` the gain of episode k averaged over the runs; ``whole``/``end``/
    ``omega_end[i, l, r]`` run r's mean gain over all K and the last K / 10 episodes, and
    the share of its last K / 10 episodes that chose Pi_Omega (locked out below 1/2);
    ``regret[i, l, r]`` the mean over the K episodes of the best fixed policy's curve minus
    run r's gains.  ``fixed_curve[l, j, k]`` always reusing library policy j + 1 (NaN
    beyond the library), ``best_fixed[l]`` the one of largest mean (1-based)."""

    rules: np.ndarray
    libraries: np.ndarray
    curve: np.ndarray
    whole: np.ndarray
    end: np.ndarray
    omega_end: np.ndarray
    regret: np.ndarray
    fixed_curve: np.ndarray
    best_fixed: np.ndarray

    def rule(self, name: str) -> int:
        return name_index("rule", self.rules, name)


def _tail(K: int) -> slice:
    return slice(*end_window(K))


@experiment("beyond/structure/bandit-fig4", result=BanditFig4, needs=(past,),
            reads=("q", "prq", "reuse", "past.lockin_runs") + PRQ_READINGS)
def bandit_fig4(c, p: PastPolicies) -> BanditFig4:
    """Fig. 4's libraries L1-L3 on Omega: every rule of :data:`RULES` and every fixed policy,
    the same seeds for all (common random numbers)."""
    n, K = c.past.lockin_runs, c.q.episodes
    omega = task("omega")
    names = list(LIBRARIES)
    nl, nr, m = len(names), len(RULES), max(len(v) for v in LIBRARIES.values())
    curve = np.zeros((nr, nl, K))
    whole, end, omega_end, regret = (np.zeros((nr, nl, n)) for _ in range(4))
    fixed = np.full((nl, m, K), np.nan)
    best = np.zeros(nl, np.int64)
    tail = _tail(K)
    for li, L in enumerate(names):
        pols = p.policies[np.array(LIBRARIES[L]) - 1]
        seeds = c.seeds(L, n)
        args = (np.full(n, omega.state), seeds, np.broadcast_to(pols, (n,) + pols.shape),
                np.full(n, len(pols)), c.q, c.reuse, c.prq, c.readings)
        for j in range(len(pols)):
            fixed[li, j] = prq(*args, rule="fixed", rule_c=j + 1).gains.mean(axis=0)
        best[li] = int(np.nanargmax(fixed[li].mean(axis=1))) + 1
        ref = fixed[li, best[li] - 1]
        for i, (rule, rc) in enumerate(RULES.values()):
            r = prq(*args, rule=rule, rule_c=rc)
            g = r.gains
            curve[i, li], whole[i, li], end[i, li] = g.mean(axis=0), g.mean(axis=1), g[:, tail].mean(axis=1)
            omega_end[i, li] = (r.extra["chosen"][:, tail] == 0).mean(axis=1)
            regret[i, li] = (ref[None] - g).mean(axis=1)
    return BanditFig4(np.array(list(RULES)), np.array(names), curve, whole, end, omega_end, regret,
                      fixed, best)


def _once(seeds):
    """A stream function that draws each stream once and gives every later caller the same
    seeds: common random numbers across the rules, with one draw per stream."""
    drawn = {}

    def f(name: str, n: int):
        if name not in drawn:
            drawn[name] = seeds(name, n)
        if len(drawn[name]) != n:
            raise ValueError(f"stream {name!r}: drawn with {len(drawn[name])} seeds, asked for {n}")
        return drawn[name]
    return f


@dataclass
class BanditPLPR(Result):
    """PLPR's task sequence (the office, one delta) with each rule inside PRQ-Learning;
    [i, e, t] = (rule, execution, position): ``gain`` the task's gain, ``omega_end`` the
    share of its last K / 10 episodes that chose Pi_Omega (1 for the first task), and
    ``size[i, e]`` the final library size.

    The regret's reference (:func:`held_library_gains`): ``fixed[i, e, t, j]`` the gain of
    the same task, same seed, with the choice fixed to member j of the library rule i's run
    held when task t arrived (NaN beyond it, and at t = 0: an empty library);
    ``best_fixed[i, e, t]`` the largest of them (the best library policy in hindsight) and
    ``regret[i, e, t] = best_fixed - gain`` (per episode; NaN at t = 0)."""

    rules: np.ndarray
    delta: float
    gain: np.ndarray
    omega_end: np.ndarray
    size: np.ndarray
    fixed: np.ndarray
    best_fixed: np.ndarray
    regret: np.ndarray

    def rule(self, name: str) -> int:
        return name_index("rule", self.rules, name)


def held_library_gains(run: PLPRRun, d: int, seeds, q: QParams, reuse: ReuseParams, prq_params,
                       readings, chunk: int = 1024) -> np.ndarray:
    """Always reusing each policy of the library an execution of ``run`` held when a task
    arrived: ``out[e, t, j]`` the gain (Eq. 1) of the task at position t of execution e's
    order, learned by PRQ-Learning with the choice fixed to the library's member j (rule
    ``fixed``: every episode a pi-reuse of that policy), from the very seed ``run`` learned
    the task with (common random numbers); NaN beyond that library, so every j at t = 0.
    ``seeds`` is the stream function ``run`` was made with (:func:`plpr_sequence`'s ``seeds``),
    ``d`` a delta index.  (executions x tasks x largest library)

    Why this library, and not one library for every rule (the final one of Eq. 4, say):
    the rule at task t could only choose among these policies, so this is the bandit
    regret of that very choice, against the best arm it had; a final library would hold
    policies learned after task t (task t's own among them) and reward hindsight no rule
    could have had.  The cost: two rules' regrets are measured against different
    libraries, so compare rules by their gains, a rule with its own regret.

    The rule ``fixed`` draws no random number and reads only the policy it reuses, so each
    (member, task) pair runs as a one-policy library: one kernel call per chunk of pairs."""
    d = run._d(d)
    chunk = check_int("chunk", chunk, 1)
    _, ne, nt = run.gain.shape
    delta = run.deltas[d]
    dom = run.domain
    # plpr_sequence's stream of execution e at this delta (its t-th seed learned the t-th task)
    learn = np.stack([seeds(f"delta-{delta:g}/execution-{e}", nt) for e in range(ne)])
    rows = [(e, t, j, p) for e in range(ne) for t in range(1, nt)
            for j, p in enumerate(np.nonzero(run.added[d, e, :t])[0])]
    out = np.full((ne, nt, max(int(run.lib_size[d].max()), 1)), np.nan)
    if not rows:
        return out
    e_, t_, j_, p_ = np.array(rows).T
    states = np.array([dom.state(tuple(g)) for g in run.goals])[run.order[e_, t_]]
    for a in range(0, len(rows), chunk):  # the runs' Q tables are dropped chunk by chunk
        b = min(a + chunk, len(rows))
        r = prq(states[a:b], learn[e_[a:b], t_[a:b]], run.policy[d, e_[a:b], p_[a:b]][:, None],
                np.ones(b - a, np.int64), q, reuse, prq_params, readings, dom, rule="fixed", rule_c=1)
        out[e_[a:b], t_[a:b], j_[a:b]] = r.W
    return out


def regret_of(gain: np.ndarray, fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The best fixed library policy in hindsight, ``max_j fixed[..., t, j]``, and the regret
    per episode ``best - gain``; NaN where the library was empty (``fixed`` all NaN)."""
    gain, fixed = np.asarray(gain, float), np.asarray(fixed, float)
    if fixed.shape[:-1] != gain.shape:
        raise ValueError(f"fixed: expected shape {gain.shape} + (library size,), got {fixed.shape}")
    held = ~np.isnan(fixed).all(axis=-1)
    best = np.full(gain.shape, np.nan)
    best[held] = np.nanmax(fixed[held], axis=-1)
    return best, best - gain


@experiment("beyond/structure/bandit-plpr", result=BanditPLPR, needs=(orders,),
            reads=("q", "exploration", "reuse.psi", "prq") + PLPR_READINGS)
def bandit_plpr(c, o: Orders) -> BanditPLPR:
    """Notebook 04's orders at ``bandit_delta``, once per rule, the same seeds for all; then
    every library policy each rule's run held, always reused on every task (the regret)."""
    out = {k: [] for k in ("gain", "omega_end", "size", "fixed")}
    seeds = _once(c.seeds)
    for rule, rc in RULES.values():
        r = plpr_sequence(o.goals, [SETTINGS.bandit_delta], o.order, seeds=seeds, q=c.q, reuse=_reuse(c),
                          prq_params=c.prq, readings=c.readings, exploration=c.exploration,
                          rule=rule, rule_c=rc)
        out["gain"].append(r.gain[0])
        out["omega_end"].append(r.omega_end[0])
        out["size"].append(r.lib_size[0, :, -1])
        out["fixed"].append(held_library_gains(r, 0, seeds, c.q, _reuse(c), c.prq, c.readings))
    m = max(f.shape[-1] for f in out["fixed"])
    fixed = np.stack([np.pad(f, ((0, 0), (0, 0), (0, m - f.shape[-1])), constant_values=np.nan)
                      for f in out.pop("fixed")])
    gain = np.stack(out["gain"])
    best, regret = regret_of(gain, fixed)
    return BanditPLPR(np.array(list(RULES)), SETTINGS.bandit_delta, gain, np.stack(out["omega_end"]),
                      np.stack(out["size"]), fixed, best, regret)


# ------------------------------------------------------------------ cost
@dataclass
class Cost(Result):
    """PLPR's cost (one delta, ``cost_runs`` executions): against cells, ``cells[i]`` of
    ``cost_maps`` with ``cost_map_tasks`` tasks; against tasks, ``tasks[j]`` on the office.
    ``*_wall``/``*_cpu`` seconds (wall clock, process CPU), ``*_mem`` the peak of memory
    allocated during the run (tracemalloc, MB); ``load`` the 1-minute load average before
    and after the measurements (the machine is shared)."""

    maps: np.ndarray
    cells: np.ndarray
    cells_wall: np.ndarray
    cells_cpu: np.ndarray
    cells_mem: np.ndarray
    tasks: np.ndarray
    tasks_wall: np.ndarray
    tasks_cpu: np.ndarray
    tasks_mem: np.ndarray
    load: np.ndarray


def _measure(label: str, goals, dom, c) -> tuple[float, float, float]:
    tracemalloc.start()
    w0, c0 = time.perf_counter(), time.process_time()
    seeds = lambda name, n: c.seeds(f"{label}/{name}", n)  # noqa: E731  (one stream per measurement)
    plpr_sequence(goals, [SETTINGS.bandit_delta], SETTINGS.cost_runs, seeds=seeds, domain=dom, q=c.q,
                  reuse=_reuse(c), prq_params=c.prq, readings=c.readings, exploration=c.exploration)
    w, cpu = time.perf_counter() - w0, time.process_time() - c0
    peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return w, cpu, peak


@experiment("beyond/structure/cost", result=Cost,
            reads=("q", "exploration", "reuse.psi", "prq", "plpr.task_seed") + PLPR_READINGS)
def cost(c) -> Cost:
    """Times PLPR on maps of growing size and on growing task counts (after a warm-up run,
    so no compilation is timed)."""
    s = SETTINGS
    load0 = os.getloadavg()[0]
    small = load_map("fourrooms")
    _measure("warm-up", np.array([t.goal for t in task_distribution(4, 0, small, 1)]), small, c)
    by_cells = []
    for m in s.cost_maps:
        dom = load_map(m)
        goals = np.array([t.goal for t in task_distribution(s.cost_map_tasks, c.plpr.task_seed, dom, 1)])
        by_cells.append(_measure(m, goals, dom, c))
    by_tasks = []
    for n in s.cost_tasks:
        goals = np.array([t.goal for t in task_distribution(n, c.plpr.task_seed, OFFICE, 0)])
        by_tasks.append(_measure(f"tasks-{n}", goals, OFFICE, c))
    cells = np.array([load_map(m).n_states for m in s.cost_maps])
    a, b = np.array(by_cells), np.array(by_tasks)
    return Cost(np.array(s.cost_maps), cells, a[:, 0], a[:, 1], a[:, 2], np.array(s.cost_tasks),
                b[:, 0], b[:, 1], b[:, 2], np.array([load0, os.getloadavg()[0]]))
