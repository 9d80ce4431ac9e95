"""prlib.transfer (GPI over a policy library) and the findings of notebook 07.

The expected values are derived by hand (a three-cell corridor whose values are
geometric sums), from another algorithm (value iteration), or from Monte Carlo
in the engine; never from transfer's own output.
"""
import numpy as np
import pytest

from prlib import streams, transfer
from prlib.paper.config import ExplorationParams, QParams, Readings
from prlib.domain import NAMED_GOALS, OFFICE, Domain, task
from prlib.exploration import learn, strategy
from prlib.library import PolicyLibrary
from prlib.reuse import evaluate

GAMMA = 0.95
#: z of "within noise" in the Monte Carlo checks.
Z = 3.0


# ------------------------------------------------------------------ a hand-made corridor
def corridor(p: float = 1.0):
    """Three cells in a row, 0 | 1 | 2; E moves right with probability p (else stays),
    W moves left with probability p; N and S stay.  Blocked moves stay."""
    dom = Domain.from_text("ccc", name="corridor")
    P = np.zeros((3, 4, 3))
    for s in range(3):
        P[s, 0, s] = P[s, 2, s] = 1.0
        for a, t in ((1, min(s + 1, 2)), (3, max(s - 1, 0))):
            P[s, a, t] += p
            P[s, a, s] += 1.0 - p
    return dom, P


EAST, WEST = np.full(3, 1, np.int8), np.full(3, 3, np.int8)


def test_successor_representation_by_hand():
    dom, P = corridor()
    M = transfer.successor_representation(P, EAST, GAMMA, dom)
    g = GAMMA
    # from cell 0: one visit now, cell 1 after one move, cell 2 from then on
    assert M[0] == pytest.approx([1.0, g, g ** 2 / (1 - g)])
    assert M[2, 2] == pytest.approx(1 / (1 - g))


def test_values_by_hand_deterministic():
    dom, P = corridor()
    g = GAMMA
    V = transfer.policy_values(P, EAST[None], [2], g, dom)[0, 0]
    assert V == pytest.approx([g, 1.0, 0.0])  # a goal on the h-th action is worth g**(h-1)
    Q = transfer.action_values(P, EAST[None], [2], g, dom)[0, 0]
    assert Q[0, 1] == pytest.approx(g)        # E, then E
    assert Q[0, 3] == pytest.approx(g ** 2)   # W is blocked: stay, then g from cell 0
    assert Q[1, 3] == pytest.approx(g ** 2)   # W to cell 0, then g
    assert Q[1, 1] == pytest.approx(1.0)
    VH = transfer.policy_values(P, EAST[None], [2], g, dom, horizon=1)[0, 0]
    assert VH == pytest.approx([0.0, 1.0, 0.0])  # one move reaches the goal from cell 1 only


def test_values_by_hand_noisy():
    p, g = 0.6, GAMMA
    dom, P = corridor(p)
    one = p / (1 - g * (1 - p))  # E[g**(T-1)], T ~ geometric(p) moves to the next cell
    V = transfer.policy_values(P, EAST[None], [2], g, dom)[0, 0]
    assert V[1] == pytest.approx(one)
    assert V[0] == pytest.approx(one * g * one)  # reach cell 1, then one more passage
    gain = transfer.predicted_gain(P, EAST[None], [2], QParams(gamma=g), Readings(), dom)[0, 0]
    assert gain == pytest.approx((V[0] + V[1]) / 2)  # starts: the two cells other than the goal
    gain_h = transfer.predicted_gain(P, EAST[None], [2], QParams(gamma=g), Readings(gain="h"), dom)[0, 0]
    assert gain_h == pytest.approx(g * gain)


def test_gpi_by_hand():
    dom, P = corridor(0.8)
    pols, Q = transfer.gpi(P, np.stack([EAST, WEST]), [2, 0], GAMMA, dom)
    assert pols[0, :2].tolist() == [1, 1]  # goal at the east end: east
    assert pols[1, 1:].tolist() == [3, 3]  # goal at the west end: west
    QE = transfer.action_values(P, EAST[None], [2], GAMMA, dom)[0, 0]
    QW = transfer.action_values(P, WEST[None], [2], GAMMA, dom)[0, 0]
    assert Q[0] == pytest.approx(np.maximum(QE, QW))


def test_sr_reproduces_value_iteration():
    """The SR of value iteration's greedy policy gives value iteration's own values."""
    from prlib.theory import value_iteration

    P = transfer.cell_model()
    goals = [task("omega").state, task("omega3").state]
    V, pol = value_iteration(P, goals, GAMMA)
    for i, g in enumerate(goals):
        Vs = transfer.policy_values(P, pol[i][None], [g], GAMMA)[0, 0]
        assert np.abs(Vs - V[i]).max() < 1e-6


# ------------------------------------------------------------------ well-learned policies
@pytest.fixture(scope="module")
def learned():
    """One well-learned policy per goal of Fig. 1 (epsilon-greedy, 50,000 episodes,
    epsilon reaching 1 at episode 20,000)."""
    goals = np.array([task(n).state for n in NAMED_GOALS])
    r = learn(goals, streams.seeds(0, "test/transfer/learn", len(goals)),
              strategy("egreedy", ExplorationParams(eps_step=1 / 20000)), QParams(episodes=50000))
    return goals, r.policies()


def _gain(policies, goals, name, episodes):
    g = evaluate(policies, goals, streams.seeds(0, f"test/transfer/{name}", len(goals)), episodes)
    return g.mean(axis=1), g.std(axis=1, ddof=1) / np.sqrt(episodes)


def _neighbours(goals):
    out = []
    for s in goals:
        x, y = OFFICE.cell(s)
        out += [OFFICE.state(c) for c in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y))
                if OFFICE.is_free(c)]
    return np.array(out)


def test_gpi_with_the_tasks_own_policy(learned):
    """A library that holds the task's own well-learned policy: GPI's gain is that
    policy's, within noise (3 SE of the difference at 10,000 episodes)."""
    goals, pols = learned
    gpi = np.stack([transfer.gpi_policy(pols, OFFICE.cell(g)) for g in goals])
    W_own, se_own = _gain(pols, goals, "own", 10000)
    W_gpi, se_gpi = _gain(gpi, goals, "gpi-own", 10000)
    assert np.all(W_own > 0.3)  # well learned (the optimum of these tasks is 0.33-0.42)
    assert np.all(np.abs(W_gpi - W_own) <= Z * np.hypot(se_own, se_gpi)), (W_gpi, W_own)


def test_gpi_theorem_on_own_and_neighbouring_tasks(learned):
    """GPI does at least as well as the best single library policy, within noise, on the
    policies' own tasks and on every free 4-neighbour of their goals."""
    goals, pols = learned
    tasks = np.concatenate([goals, _neighbours(goals)])
    n, T = len(pols), len(tasks)
    W, se = _gain(np.repeat(pols, T, axis=0), np.tile(tasks, n), "members", 4000)
    W, se = W.reshape(n, T), se.reshape(n, T)
    best = W.argmax(axis=0)
    gpi = np.stack([transfer.gpi_policy(pols, OFFICE.cell(g)) for g in tasks])
    W_gpi, se_gpi = _gain(gpi, tasks, "gpi-all", 4000)
    cols = np.arange(T)
    assert np.all(W_gpi >= W[best, cols] - Z * np.hypot(se_gpi, se[best, cols])), (W_gpi, W[best, cols])
    # and not trivially: on the neighbours no single policy is as good as GPI
    k = np.arange(len(goals), T)
    assert np.mean(W_gpi[k] - W[best[k], k]) > 0.05


def test_evaluation_matches_monte_carlo(learned):
    """The successor representation's predicted gain of each library policy on each of
    the own and neighbouring tasks is within MODEL_ERROR of Monte Carlo in the engine
    (+ 3 SE of the Monte Carlo estimate)."""
    goals, pols = learned
    tasks = np.concatenate([goals, _neighbours(goals)])
    n, T = len(pols), len(tasks)
    W, se = _gain(np.repeat(pols, T, axis=0), np.tile(tasks, n), "members", 4000)
    pred = transfer.predicted_gain(transfer.cell_model(), pols, tasks).ravel()
    assert np.all(np.abs(pred - W) <= transfer.MODEL_ERROR + Z * se), np.abs(pred - W).max()
    # the typical error is far below the stated bound
    assert np.sqrt(np.mean((pred - W) ** 2)) < transfer.MODEL_ERROR / 3


# ------------------------------------------------------------------ the API
def test_gpi_policy_accepts_every_form(learned):
    goals, pols = learned
    lib = PolicyLibrary(OFFICE, pols, [OFFICE.cell(g) for g in goals])
    a = transfer.gpi_policy(lib, "omega")
    assert a.shape == (OFFICE.n_states,) and a.dtype == np.int8
    assert np.array_equal(a, transfer.gpi_policy(pols, NAMED_GOALS["omega"]))
    assert np.array_equal(a, transfer.gpi_policy(pols, task("omega")))
    P = transfer.cell_model()
    assert np.array_equal(a, transfer.gpi(P, pols, [task("omega").state])[0][0])
    Q = transfer.gpi_q(lib, "omega")
    assert Q.shape == (OFFICE.n_states, OFFICE.n_actions)
    assert np.array_equal(np.round(Q, 10).argmax(axis=1), a)


def test_gpi_learning_starts_from_gpi():
    """With alpha = 0, GPI-guided learning keeps Q0: greedy on GPI's values throughout."""
    lib = np.stack([np.full(OFFICE.n_states, a, np.int8) for a in range(4)])
    g = task("omega1").state
    Q0 = transfer.gpi_q(lib, "omega1")
    r = transfer.gpi_learning(np.full(2, g), streams.seeds(0, "test/transfer/q0", 2),
                              np.stack([Q0, Q0]), QParams(alpha=0.0, episodes=5))
    assert np.array_equal(r.Q[0], Q0)


@pytest.mark.parametrize("call, match", [
    (lambda: transfer.gpi_policy(np.zeros((0, OFFICE.n_states), np.int8), "omega"), "library: empty"),
    (lambda: transfer.gpi_policy(np.zeros((2, 5), np.int8), "omega"), "library"),
    (lambda: transfer.gpi_policy(np.zeros((1, OFFICE.n_states), np.int8), (0, 0)), "wall"),
    (lambda: transfer.gpi_policy(np.zeros((1, OFFICE.n_states), np.int8), "omega", model=np.zeros((3, 4, 3))),
     "model"),
    (lambda: transfer.policy_values(corridor()[1], EAST[None], [2], GAMMA, corridor()[0], horizon=0),
     "horizon"),
    (lambda: transfer.action_values(corridor()[1], EAST[None], [2], 1.0, corridor()[0]), "gamma"),
    (lambda: transfer.gpi_learning([task("omega").state], np.zeros(1, np.uint64), np.zeros((1, 3, 4))),
     "Q0"),
    (lambda: transfer.gpi_learning([task("omega").state], np.zeros(1, np.uint64),
                                   np.full((1, OFFICE.n_states, 4), np.nan)), "Q0"),
    (lambda: transfer.cell_model(samples=0), "samples"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------ the experiment's held-out tasks
# ------------------------------------------------------------------ the findings' rules
def _run(gpi_early, prq_early, ne=4, nh=3, K=10, noise=0.0):
    """A hand-made GPIRun: constant gains per method, plus a +-noise pattern over executions."""
    from prlib.paper.experiments.beyond_gpi import METHODS, GPIRun

    wobble = noise * np.array([1, -1] * (ne // 2))[:, None]  # per execution
    full = lambda v: np.full((1, ne, nh), v) + wobble  # noqa: E731
    methods = {"gpi-q0": gpi_early, "gpi-reuse": 0.2, "prq": prq_early}
    early = np.stack([full(methods[m]) for m in METHODS])
    z = np.zeros((1, ne, nh))
    return GPIRun(deltas=np.array([0.25]), held=np.array([[1, 1], [2, 1], [3, 1]]), sizes=np.full((1, ne), 5),
                  pair_d=np.zeros(2, int), pair_e=np.zeros(2, int), pair_h=np.array([0, 1]),
                  pair_member=np.zeros(2, int), pair_pred=np.array([0.30, 0.10]),
                  pair_pred_h=np.array([0.30, np.nan]), pair_mc=np.array([0.28, 0.10]),
                  pair_se=np.array([0.005, 0.005]), best_member=z.astype(int), best_gain=full(0.1),
                  best_se=z + 0.001, gpi_gain=full(0.3), gpi_se=z + 0.001, gpi_pred=full(0.3),
                  gpi_same=z + 0.5, opt_gain=np.full(nh, 0.4), opt_se=np.zeros(nh),
                  methods=np.array(METHODS), curve=np.zeros((3, 1, ne, K)), early=early, end=early,
                  whole=early, scratch_curve=np.zeros((ne, K)), scratch_early=np.full((ne, nh), 0.02) + wobble[:, :1],
                  scratch_end=np.full((ne, nh), 0.02) + wobble[:, :1],
                  scratch_whole=np.full((ne, nh), 0.02) + wobble[:, :1])


def test_direction_words():
    from prlib.paper.claims.beyond import direction

    assert direction(0.1, 0.01) == "above"
    assert direction(-0.1, 0.01) == "below"
    assert direction(0.015, 0.01) == "indistinguishable from"


def test_findings_on_hand_made_results():
    from prlib.paper.claims import beyond

    up = beyond.compare(_run(0.35, 0.03, noise=0.01), "early")["δ = 0.25"]
    assert up["gpi_minus_prq"]["diff"] == pytest.approx(0.32)
    assert up["gpi_minus_prq"]["direction"] == "above"
    # equal methods: no difference
    same = beyond.compare(_run(0.1, 0.1, noise=0.01), "early")["δ = 0.25"]
    assert same["gpi_minus_prq"]["direction"] == "indistinguishable from"
    down = beyond.compare(_run(0.01, 0.2, noise=0.01), "early")["δ = 0.25"]
    assert down["gpi_minus_prq"]["direction"] == "below"
    # 0.01 against 0.02, unpaired: each has SD 0.0115 over 4 executions, so the Welch SE of the
    # difference is 0.0082 and -0.01 lies within 2 SE
    assert down["gpi_minus_egreedy"]["se"] == pytest.approx(np.sqrt(2 * (4 * 0.01 ** 2 / 3) / 4))
    assert down["gpi_minus_egreedy"]["direction"] == "indistinguishable from"
    recs = beyond.check(_run(0.35, 0.03, noise=0.01))
    assert [r["id"] for r in recs] == ["B1", "B2", "B3", "B4", "B5", "B6"]
    assert all(r["verdict"] == "finding" for r in recs)
    m = recs[0]["measured"]
    assert m["bias"] == pytest.approx(0.01) and m["max_abs"] == pytest.approx(0.02)
    assert m["horizon_max"] == pytest.approx(0.0)
    z = recs[1]["measured"]["δ = 0.25"]
    assert z["below_best_2se"] == 0 and z["share_of_optimal"] == pytest.approx(0.75)
