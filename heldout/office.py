"""A held-out implementation of Fernández & Veloso (2013)'s experiments (Secs. 6-6.3).

Written from the paper and docs/readings.md, independently of prlib: it imports nothing
from prlib (a test checks), parses the office map file itself and draws its own random
numbers.  Only the readings ``wall`` (path | endpoint) and ``noise`` (xy | along | after)
vary; every other reading is at its default (gain gamma**(h-1), upsilon 0.95 in Sec. 6.3,
Table 2's running W, Eq. 4 sampled, the first PLPR task learned epsilon-greedily, starts
in any free cell, stored policies take the first tied action).

Layout: the domain (map, moves), one jitted episode (every action-selection rule of the
paper in one place), then the learners (Fig. 2's strategies, PRQ-Learning, PLPR) and
:func:`key_numbers`, which measures the sections' key numbers per run.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from numba import njit

MAP_FILE = Path(__file__).resolve().parent.parent / "prlib" / "office.txt"

# ------------------------------------------------------------------ the paper's settings
ALPHA, GAMMA = 0.05, 0.95          # Sec. 6.3
K, H = 2000, 100                   # Sec. 6.3: episodes per task, actions per episode
RUNS = 10                          # Sec. 6, 6.3: "executed 10 times"
EPS_STEP, TAU_STEP = 0.0005, 5.0   # Sec. 6: epsilon-greedy and Boltzmann schedules
PSI, NU = 1.0, 0.95                # Sec. 6.1 (and Sec. 6.3 under the default reading)
TAU0, DTAU = 0.0, 0.05             # Sec. 6.1: Eq. 4's temperature
NOISE = 0.2                        # Sec. 6: U(-0.2, 0.2)
DELTAS = (0.0, 0.25, 0.5, 0.75, 1.0)
MODEL_SAMPLES = 2000               # Monte Carlo samples per cell and action of the planner (ours)

# Fig. 1's goal cells (x, y) of Omega and Omega_1 .. Omega_5 (prlib/office.txt's header).
OMEGA = (18, 1)
PAST_GOALS = ((15, 2), (3, 2), (3, 18), (20, 18), (20, 2))
LIBRARIES = {"L1": (2, 3, 4), "L2": (1, 2, 3, 4), "L3": (2, 3, 4, 5)}   # Sec. 6.2

WALLS = {"path": 0, "endpoint": 1}
NOISES = {"xy": 0, "along": 1, "after": 2}
# Action-selection rules of one episode.
RANDOM, GREEDY, EGREEDY, BOLTZMANN, REUSE = 0, 1, 2, 3, 4
STRATEGIES = {"random": RANDOM, "1-greedy": GREEDY, "egreedy": EGREEDY, "boltzmann": BOLTZMANN}
DX = np.array([0, 1, 0, -1])       # N, E, S, W; row 0 is the top row, so North is y - 1
DY = np.array([-1, 0, 1, 0])


# ------------------------------------------------------------------ the domain
class Office:
    """The grid of the map file: ``wall[y, x]``, the free cells and the rooms (connected
    regions of 'r' cells, 4-neighbours)."""

    def __init__(self, path=MAP_FILE):
        rows = [ln.rstrip("\n") for ln in Path(path).read_text().splitlines()
                if ln.strip() and not ln.startswith("#")]
        self.height, self.width = len(rows), len(rows[0])
        grid = np.array([list(r) for r in rows])
        self.kind = grid
        self.wall = (grid == "-").astype(np.uint8)
        ys, xs = np.nonzero(grid != "-")
        self.free = (ys * self.width + xs).astype(np.int64)        # cell index y * width + x
        self.room = np.full(grid.shape, -1)
        n = 0
        for y, x in zip(*np.nonzero(grid == "r")):
            if self.room[y, x] >= 0:
                continue
            stack = [(y, x)]
            self.room[y, x] = n
            while stack:
                cy, cx = stack.pop()
                for ny, nx in ((cy - 1, cx), (cy + 1, cx), (cy, cx - 1), (cy, cx + 1)):
                    if grid[ny, nx] == "r" and self.room[ny, nx] < 0:
                        self.room[ny, nx] = n
                        stack.append((ny, nx))
            n += 1
        self.n_rooms = n

    @property
    def n_states(self) -> int:
        return self.width * self.height

    def cell(self, xy) -> int:
        return int(xy[1]) * self.width + int(xy[0])


@njit(cache=True)
def _hits_wall(p0, p1, q0, q1, wall, swap):
    """Does the segment, crossing the integer lines of its p coordinate, enter a wall
    cell there?  The cell entered at a crossing t is the one just past the line in p,
    at floor(q(t)) in q (``swap``: p is y, q is x)."""
    if p1 == p0:
        return False
    step = 1.0 if p1 > p0 else -1.0
    k = np.floor(p0) + 1.0 if p1 > p0 else np.ceil(p0) - 1.0
    while (k < p1) if p1 > p0 else (k > p1):
        t = (k - p0) / (p1 - p0)
        pc = int(k) if p1 > p0 else int(k) - 1
        qc = int(np.floor(q0 + t * (q1 - q0)))
        if (wall[pc, qc] if swap else wall[qc, pc]) == 1:
            return True
        k += step
    return False


@njit(cache=True)
def blocked(x0, y0, x1, y1, wall, rule):
    """Is the straight move (x0, y0) -> (x1, y1) blocked?  ``endpoint`` (1): its end cell
    is a wall or off the map; ``path`` (0): some cell its segment passes through is (the
    cells it enters are those just past each grid line it crosses)."""
    h, w = wall.shape
    if x1 < 0.0 or y1 < 0.0 or x1 >= w or y1 >= h:
        return True
    if wall[int(y1), int(x1)] == 1:
        return True
    if rule == 1:
        return False
    return _hits_wall(x0, x1, y0, y1, wall, False) or _hits_wall(y0, y1, x0, x1, wall, True)


@njit(cache=True)
def move(x, y, a, u, v, wall, rule, noise):
    """One action from (x, y) with the noise draws u, v ~ U(-0.2, 0.2) (Sec. 6).
    ``xy`` (0): the unit move plus (u, v), kept in place if blocked; ``along`` (1): a move
    of length 1 + u along its direction, kept in place if blocked; ``after`` (2): the unit
    move (kept in place if blocked), then (u, v) from there, dropped alone if blocked."""
    dx, dy = DX[a], DY[a]
    if noise == 0:
        nx, ny = x + dx + u, y + dy + v
    elif noise == 1:
        nx, ny = x + dx * (1.0 + u), y + dy * (1.0 + u)
    else:
        nx, ny = x + dx, y + dy
        if blocked(x, y, nx, ny, wall, rule):
            nx, ny = x, y
        mx, my = nx + u, ny + v
        if blocked(nx, ny, mx, my, wall, rule):
            return nx, ny
        return mx, my
    if blocked(x, y, nx, ny, wall, rule):
        return x, y
    return nx, ny


# ------------------------------------------------------------------ one episode
@njit(cache=True)
def greedy_action(Qs):
    """arg max_a Q(s, a), ties broken uniformly at random (the episodes' greedy steps)."""
    best = Qs.max()
    n = 0
    for a in range(4):
        if Qs[a] == best:
            n += 1
    k = np.random.randint(n)
    for a in range(4):
        if Qs[a] == best:
            if k == 0:
                return a
            k -= 1
    return 3


@njit(cache=True)
def choose(Q, s, rule, eps, tau, past, psi_h):
    """The action of one step under a rule of Sec. 6 / Table 1."""
    if rule == RANDOM:
        return np.random.randint(4)
    if rule == GREEDY:
        return greedy_action(Q[s])
    if rule == EGREEDY:   # epsilon is the probability of the greedy action (Sec. 6)
        return greedy_action(Q[s]) if np.random.random() < eps else np.random.randint(4)
    if rule == BOLTZMANN:
        p = np.exp(tau * (Q[s] - Q[s].max()))
        r = np.random.random() * p.sum()
        for a in range(3):
            r -= p[a]
            if r < 0.0:
                return a
        return 3
    # pi-reuse (Table 1): the past policy with probability psi_h, otherwise epsilon-greedy
    # on the new Q with epsilon = 1 - psi_h (Sec. 6.1).
    if np.random.random() < psi_h:
        return past[s]
    return greedy_action(Q[s]) if np.random.random() < 1.0 - psi_h else np.random.randint(4)


@njit(cache=True)
def episode(Q, goal, free, wall, rule, noise, how, eps, tau, past, psi, nu):
    """One Q-learning episode; returns its gain gamma**(h-1) if the goal is reached on
    the h-th action (Eq. 1 from h = 0), else 0.  Starts at a uniform position of a
    uniform free cell other than the goal."""
    w = wall.shape[1]
    while True:
        c = free[np.random.randint(free.size)]
        if c != goal:
            break
    x, y = c % w + np.random.random(), c // w + np.random.random()
    s, psi_h = c, psi
    for h in range(1, H + 1):
        a = choose(Q, s, how, eps, tau, past, psi_h)
        u, v = np.random.uniform(-NOISE, NOISE), np.random.uniform(-NOISE, NOISE)
        x, y = move(x, y, a, u, v, wall, rule, noise)
        s2 = int(y) * w + int(x)
        if s2 == goal:                    # terminal: reward 1, no successor value
            Q[s, a] += ALPHA * (1.0 - Q[s, a])
            return GAMMA ** (h - 1)
        Q[s, a] += ALPHA * (GAMMA * Q[s2].max() - Q[s, a])
        s = s2
        psi_h *= nu
    return 0.0


# ------------------------------------------------------------------ the learners
@njit(cache=True)
def learn(goal, free, wall, rule, noise, how, n_states, seed):
    """Q-learning from Q = 0 for K episodes with a strategy of Fig. 2 (epsilon and tau
    from 0, + EPS_STEP / TAU_STEP per episode); returns (gains per episode, Q)."""
    np.random.seed(seed)
    Q = np.zeros((n_states, 4))
    none = np.zeros(1, np.int64)
    g = np.zeros(K)
    for k in range(K):
        g[k] = episode(Q, goal, free, wall, rule, noise, how, min(1.0, k * EPS_STEP),
                       k * TAU_STEP, none, 0.0, 1.0)
    return g, Q


@njit(cache=True)
def prq(goal, library, free, wall, rule, noise, n_states, nu, seed):
    """PRQ-Learning (Table 2) reusing the policies ``library`` (n x states): Eq. 4 drawn
    with tau from TAU0, + DTAU per episode; Pi_Omega's episodes fully greedy, the others
    pi-reuse (psi = PSI, upsilon = ``nu``); W_k the running mean of its episodes' gains.
    Returns (gains per episode, final W [W_Omega, W_1 .. W_n], Q)."""
    np.random.seed(seed)
    n = library.shape[0]
    Q = np.zeros((n_states, 4))
    W, U = np.zeros(n + 1), np.zeros(n + 1)
    g = np.zeros(K)
    tau = TAU0
    for k in range(K):
        p = np.exp(tau * (W - W.max()))
        r = np.random.random() * p.sum()
        j = n
        for i in range(n + 1):
            r -= p[i]
            if r < 0.0:
                j = i
                break
        if j == 0:
            R = episode(Q, goal, free, wall, rule, noise, GREEDY, 0.0, 0.0, library[0], 0.0, 1.0)
        else:
            R = episode(Q, goal, free, wall, rule, noise, REUSE, 0.0, 0.0, library[j - 1], PSI, nu)
        W[j] = (W[j] * U[j] + R) / (U[j] + 1.0)
        U[j] += 1.0
        g[k] = R
        tau += DTAU
    return g, W, Q


def stored_policy(Q) -> np.ndarray:
    """arg max_a Q(s, a) as a stored policy: the first tied action (N, E, S, W)."""
    return np.argmax(Q, axis=1).astype(np.int64)


class Engine:
    """The office under one pair of readings, with its seeds: ``Engine("path", "xy", 7)``."""

    def __init__(self, wall="path", noise="xy", seed=0, office: Office | None = None):
        if wall not in WALLS:
            raise ValueError(f"wall: expected one of {', '.join(WALLS)}, got {wall!r}")
        if noise not in NOISES:
            raise ValueError(f"noise: expected one of {', '.join(NOISES)}, got {noise!r}")
        self.office = office or Office()
        self.rule, self.noise = WALLS[wall], NOISES[noise]
        self.root = np.random.SeedSequence([seed, self.rule, self.noise])

    def seeds(self, name: str, n: int) -> np.ndarray:
        """n independent uint32 seeds of a named stream."""
        tag = [ord(c) for c in name]
        return np.random.SeedSequence([*self.root.entropy, *tag]).generate_state(n)

    def goal(self, xy) -> int:
        return self.office.cell(xy)

    def learn(self, goal, strategy, seed):
        o = self.office
        return learn(goal, o.free, o.wall, self.rule, self.noise, STRATEGIES[strategy],
                     o.n_states, int(seed))

    def prq(self, goal, library, seed, nu=NU):
        o = self.office
        lib = np.asarray(library, np.int64).reshape(-1, o.n_states)
        return prq(goal, lib, o.free, o.wall, self.rule, self.noise, o.n_states, nu, int(seed))

    # -------------------------------------------------------------- past policies (Sec. 6.2)
    def model(self, samples=MODEL_SAMPLES) -> np.ndarray:
        """Monte Carlo model of the cell dynamics: T[s, a, s'] (free cells, uniform
        position in s, the reading's move)."""
        o = self.office
        return _model(o.free, o.wall, self.rule, self.noise, o.n_states, samples,
                      int(self.seeds("model", 1)[0]))

    def planned_policy(self, goal, T) -> np.ndarray:
        """The optimal policy of the model T for the goal (value iteration; the gain of
        reaching the goal on the h-th action is gamma**(h-1))."""
        V = np.zeros(T.shape[0])
        r = T[:, :, goal]                              # probability of reaching the goal now
        Tn = T.copy()
        Tn[:, :, goal] = 0.0
        for _ in range(2000):
            Qm = r + GAMMA * np.einsum("sat,t->sa", Tn, V)
            V2 = Qm.max(axis=1)
            V2[goal] = 0.0
            if np.abs(V2 - V).max() < 1e-12:
                break
            V = V2
        return stored_policy(Qm)


@njit(cache=True)
def _model(free, wall, rule, noise, n_states, samples, seed):
    np.random.seed(seed)
    w = wall.shape[1]
    T = np.zeros((n_states, 4, n_states))
    for c in free:
        for a in range(4):
            for _ in range(samples):
                x, y = c % w + np.random.random(), c // w + np.random.random()
                u, v = np.random.uniform(-NOISE, NOISE), np.random.uniform(-NOISE, NOISE)
                x, y = move(x, y, a, u, v, wall, rule, noise)
                T[c, a, int(y) * w + int(x)] += 1.0 / samples
    return T


# ------------------------------------------------------------------ the experiments
def fig2(e: Engine, runs=RUNS) -> dict:
    """Fig. 2: gains (runs x K) of each strategy learning Omega from scratch."""
    g = e.goal(OMEGA)
    return {s: np.stack([e.learn(g, s, sd)[0] for sd in e.seeds(f"fig2/{s}", runs)])
            for s in STRATEGIES}


def fig4(e: Engine, runs=RUNS) -> dict:
    """Figs. 4-5: PRQ-Learning on Omega with L1, L2, L3 of planned past policies;
    returns {lib: (gains runs x K, final W runs x (n + 1))}."""
    T = e.model()
    past = np.stack([e.planned_policy(e.goal(xy), T) for xy in PAST_GOALS])
    g = e.goal(OMEGA)
    out = {}
    for lib, members in LIBRARIES.items():
        L = past[np.array(members) - 1]
        res = [e.prq(g, L, sd) for sd in e.seeds(f"fig4/{lib}", runs)]
        out[lib] = (np.stack([r[0] for r in res]), np.stack([r[1] for r in res]))
    return out


def plpr(e: Engine, goals, delta, order) -> dict:
    """PLPR (Table 3) over the tasks ``goals[order]`` from an empty library: the first task
    learned epsilon-greedily, each later one by PRQ-Learning reusing the library, its
    policy added when W_max < delta W_Omega (Eq. 6; W_max over the library's policies).
    Returns each task's average gain (in performance order), the library's goals and size."""
    o = e.office
    lib, lib_goals, gains = [], [], []
    seeds = e.seeds(f"plpr/{delta:g}/{','.join(map(str, order))}", len(order))
    for t, i in enumerate(order):
        goal = e.goal(goals[i])
        if not lib:
            g, Q = e.learn(goal, "egreedy", seeds[t])
            add = True
        else:
            g, W, Q = e.prq(goal, np.stack(lib), seeds[t])
            add = W[1:].max() < delta * W[0]
        gains.append(g.mean())
        if add:
            lib.append(stored_policy(Q))
            lib_goals.append(tuple(goals[i]))
    return {"gains": np.array(gains), "library": lib_goals, "size": len(lib)}


def scratch(e: Engine, goals, runs=RUNS) -> dict:
    """Fig. 9(b): each task learned from scratch with each strategy (schedules per task);
    {strategy: (runs x tasks) average gains}."""
    out = {}
    for s in STRATEGIES:
        sd = e.seeds(f"scratch/{s}", runs * len(goals)).reshape(runs, len(goals))
        out[s] = np.array([[e.learn(e.goal(xy), s, sd[r, t])[0].mean() for t, xy in enumerate(goals)]
                           for r in range(runs)])
    return out


SHORT = {"random": "random", "1-greedy": "greedy", "egreedy": "egreedy", "boltzmann": "boltzmann"}


def dkey(d: float) -> str:
    return "d" + f"{d:g}".replace(".", "")


def key_numbers(wall="path", noise="xy", goals=None, runs=RUNS, seed=2718) -> dict:
    """Every key number of the sections, per run: {key: [runs values]}.
    ``goals``: the 50 goal cells (x, y) of Fig. 6's task distribution."""
    e = Engine(wall, noise, seed)
    out = {}
    for s, g in fig2(e, runs).items():
        out[f"fig2_end_{SHORT[s]}"] = g[:, -K // 10:].mean(axis=1)
    f4 = fig4(e, runs)
    for lib, (g, W) in f4.items():
        out[f"fig4_500_{lib}"] = g[:, 400:500].mean(axis=1)
        out[f"fig4_end_{lib}"] = g[:, -K // 10:].mean(axis=1)
    out["fig5_end_W5"] = f4["L3"][1][:, 1 + LIBRARIES["L3"].index(5)]
    goals = [tuple(map(int, xy)) for xy in goals]
    rng = np.random.default_rng(e.seeds("orders", 1)[0])
    orders = [rng.permutation(len(goals)) for _ in range(runs)]
    runs_of = {d: [plpr(e, goals, d, o) for o in orders] for d in DELTAS}
    for d in DELTAS:
        out[f"fig7_size_{dkey(d)}"] = np.array([r["size"] for r in runs_of[d]], float)
    room = e.office.room
    out["fig8_rooms_one_core_d025"] = np.array(
        [(np.bincount([room[y, x] for x, y in r["library"]], minlength=e.office.n_rooms) == 1).sum()
         for r in runs_of[0.25]], float)
    end = {d: np.array([r["gains"][-10:].mean() for r in runs_of[d]]) for d in DELTAS}
    out["fig9_end_d0"] = end[0.0]
    out["fig9_end_plpr"] = np.mean([end[d] for d in (0.25, 0.5, 0.75, 1.0)], axis=0)
    for s, g in scratch(e, goals, runs).items():
        out[f"fig9_scratch_{SHORT[s]}"] = g.mean(axis=1)
    return {k: np.asarray(v, float).tolist() for k, v in out.items()}
