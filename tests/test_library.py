"""PLPR (Table 3, Eq. 6) and the Policy Library: the update rule, which W counts in
W_max, the greedy reading of W_Omega, files, domains, and the Sec. 6.3 experiment
(its update rule, its streams, determinism on one and two threads)."""
import numba
import numpy as np
import pytest

from prlib import streams
from prlib.paper.config import Config, GPIParams, PLPRParams, QParams, Readings, ReuseParams, TheoryParams
from prlib.domain import OFFICE, Domain, Task, task, task_distribution
from prlib.exploration import learn, strategy, threads
from prlib.paper.experiments import sec63_plpr as exp
from prlib.library import PolicyLibrary, plpr, plpr_step, plpr_update, room_counts
from prlib.reuse import evaluate, prq

S = OFFICE.n_states
Q60 = QParams(episodes=60)


def seeds(name, n):
    return streams.seeds(7, f"test_library/{name}", n)


def trained_policy(goal, episodes=3000):
    """A good policy for ``goal``: epsilon-greedy Q-learning, one long run."""
    t = Task(goal)
    r = learn(np.array([t.state]), seeds(f"good-{goal}", 1), strategy("egreedy"),
              QParams(episodes=episodes))
    return r.policies()[0]


@pytest.fixture(scope="module")
def good():
    """Well-learned policies for three goals, in three different rooms."""
    return {g: trained_policy(g) for g in [(18, 1), (3, 18), (20, 18)]}


# ------------------------------------------------------------ Eq. 6 by hand
def test_delta0_never_adds():
    W_omega = np.array([0.0, 0.01, 0.3, 1.0])
    for W_max in (1e-9, 0.05, 0.5, 2.0):
        assert not plpr_update(W_max, W_omega, 0.0).any()
    # even W_max = 0 does not beat 0 * W_Omega: the first policy stays alone
    assert not plpr_update(0.0, W_omega, 0.0).any()


def test_delta1_adds_exactly_when_W_max_below_W_omega():
    W_max = np.array([0.0, 0.1, 0.29999, 0.3, 0.31, 0.9])
    assert plpr_update(W_max, 0.3, 1.0).tolist() == [True, True, True, False, False, False]


def test_intermediate_delta_threshold_is_strict():
    # 0.5 * 0.25 = 0.125 exactly in binary floating point
    assert not plpr_update(0.125, 0.25, 0.5)
    assert plpr_update(0.1249, 0.25, 0.5)
    assert not plpr_update(0.1251, 0.25, 0.5)
    assert plpr_update([0.1, 0.2], [0.25, 0.25], [0.5, 0.9]).tolist() == [True, True]


@pytest.mark.parametrize("delta", [-0.01, 1.01, 2.0, float("nan"), float("inf")])
def test_delta_outside_unit_interval_is_refused(delta):
    with pytest.raises(ValueError, match="delta"):
        plpr_update(0.1, 0.2, delta)
    with pytest.raises(ValueError, match="delta"):
        plpr(PolicyLibrary(), "omega", delta, q=Q60)
    with pytest.raises(ValueError, match="delta"):
        plpr_step([PolicyLibrary()], [(18, 1)], [delta], [1], Q60)
    with pytest.raises(ValueError, match=r"deltas\[1\]"):
        PLPRParams(deltas=(0.5, delta))


def test_the_readings_plpr_reads_are_validated():
    with pytest.raises(ValueError, match="w_omega"):
        Readings(w_omega="best")
    with pytest.raises(ValueError, match="w_eval_episodes"):
        Readings(w_eval_episodes=0)
    with pytest.raises(ValueError, match="first_task"):
        Readings(first_task="pi-reuse")
    with pytest.raises(ValueError, match="nu"):
        ReuseParams(nu=1.5)


# ------------------------------------------------------------ W_max, W_Omega through PRQ
@pytest.mark.parametrize("first", ["egreedy", "random"])
def test_empty_library_learns_from_scratch_with_first_task_and_stores(first):
    """An empty library: Q-learning from Q = 0 with the ``first_task`` strategy (the same
    run as exploration.learn with that strategy and seed), always stored."""
    lib = PolicyLibrary()
    readings = Readings(first_task=first)
    s = seeds("first", 1)
    out = plpr_step([lib], [task("omega").goal], [0.0], s, Q60, readings=readings)
    ref = learn(np.array([task("omega").state]), s, strategy(first), Q60, readings)
    assert out["added"][0] and len(lib) == 1 and np.isnan(out["W_max"][0])
    assert out["gain"][0] == ref.W[0] and out["W_running"][0] == ref.W[0]
    assert np.array_equal(out["policy"][0], ref.policies()[0])
    assert tuple(lib.goals[0]) == task("omega").goal
    assert np.array_equal(lib.policies[0], out["policy"][0])


def test_W_max_is_over_library_policies_only(good):
    """W_max is the max of the library policies' W in PRQ (recomputed here from a
    separate PRQ call with the same seeds and libraries), never Pi_Omega's own W:
    in the sequences where W_Omega exceeds every library W, delta = 1 must add,
    which it could not if W_Omega counted in W_max."""
    north = np.zeros(S, np.int8)  # always North: no use for a goal in a bottom room
    west = np.full(S, 3, np.int8)
    own = good[(20, 18)]
    libs_spec = [[north], [north, west], [north, west, good[(18, 1)]], [west], [own],
                 [north, own, west], [own, north], [own]]
    goal = (20, 18)
    n = len(libs_spec)
    q = QParams(episodes=400)
    s = seeds("W_max", n)
    libraries = [PolicyLibrary(OFFICE, np.stack(p), [(1, 1)] * len(p)) for p in libs_spec]
    out = plpr_step(libraries, [goal] * n, [1.0] * n, s, q)
    # the same PRQ runs, called directly
    m = max(len(p) for p in libs_spec)
    arr = np.zeros((n, m, S), np.int8)
    for i, p in enumerate(libs_spec):
        arr[i, :len(p)] = np.stack(p)
    sizes = np.array([len(p) for p in libs_spec])
    r = prq(np.full(n, Task(goal).state), s, arr, sizes, q)
    W = r.extra["W_final"]
    expect_max = np.array([W[i, 1:1 + sizes[i]].max() for i in range(n)])
    assert np.array_equal(out["W_max"], expect_max)
    assert np.array_equal(out["W_omega"], W[:, 0])
    assert np.array_equal(out["W_running"], W[:, 0])
    assert np.isnan(out["W_greedy"]).all()  # the running reading: no evaluation
    above = W[:, 0] > expect_max
    # the construction has both cases: libraries of useless policies (the new W larger)
    # and libraries holding a good policy of the task itself (its W larger)
    assert above.any() and not above.all()
    assert out["added"].tolist() == above.tolist()
    assert [len(lib) for lib in libraries] == [len(p) + a for p, a in zip(libs_spec, above)]
    for lib, spec, a, p in zip(libraries, libs_spec, above, out["policy"]):
        assert np.array_equal(lib.policies[:len(spec)], np.stack(spec))  # the policies it held are kept, in their order
        if a:
            assert np.array_equal(lib.policies[-1], p) and tuple(lib.goals[-1]) == goal


def test_greedy_reading_evaluates_the_learned_policy(good):
    """w_omega="greedy": W_Omega is the gain of the stored policy followed without
    learning; checked against reuse.evaluate with other seeds (5 standard errors)."""
    readings = Readings(w_omega="greedy", w_eval_episodes=2000)
    lib = PolicyLibrary(OFFICE, np.stack([good[(3, 18)]]), [(3, 18)])
    goal = (20, 18)
    out = plpr_step([lib], [goal], [0.5], seeds("greedy", 1), QParams(episodes=400),
                    readings=readings, eval_seeds=seeds("greedy/evaluation", 1))
    assert out["W_omega"][0] == out["W_greedy"][0]
    assert out["W_running"][0] != out["W_greedy"][0]
    ev = evaluate(np.repeat(out["policy"], 2, axis=0), Task(goal).state, seeds("greedy/check", 2), 2000)
    g = out["W_greedy"][0]
    se = ev.std(ddof=1) * np.sqrt(1 / ev.size + 1 / readings.w_eval_episodes)
    assert abs(g - ev.mean()) < 5 * se
    assert out["added"][0] == (out["W_max"][0] < 0.5 * g)


def test_greedy_reading_needs_evaluation_seeds():
    with pytest.raises(ValueError, match="^eval_seeds"):
        plpr_step([PolicyLibrary()], [(18, 1)], [0.5], [1], Q60, readings=Readings(w_omega="greedy"))


def test_library_from_another_domain_is_refused_by_plpr_step():
    small = Domain.from_text("-----\n-rrr-\n-----")
    lib = PolicyLibrary(small, np.zeros((1, small.n_states), np.int8), [(1, 1)])
    with pytest.raises(ValueError, match="libraries\\[0\\].*domain"):
        plpr_step([lib], [(18, 1)], [0.5], [1], Q60)


def test_plpr_step_bad_input():
    with pytest.raises(ValueError, match="^goal: cell \\(25, 1\\) is off the map"):
        plpr_step([PolicyLibrary(OFFICE)], [(25, 1)], [0.5], [1], Q60)
    with pytest.raises(ValueError, match="^libraries"):
        plpr_step([], [], [], [], Q60)


# ------------------------------------------------------------ the library object
def test_save_load_round_trip_is_bit_identical(tmp_path):
    rng = np.random.default_rng(0)
    pols = rng.integers(0, 4, size=(7, S)).astype(np.int8)
    goals = [t.goal for t in task_distribution(7, seed=1)]
    lib = PolicyLibrary(OFFICE, pols, goals)
    path = lib.save(tmp_path / "lib.npz", {"delta": 0.25})
    back = PolicyLibrary.load(path)
    assert back.policies.dtype == np.int8 and back.goals.dtype == np.int64
    assert back.policies.tobytes() == pols.tobytes()
    assert back.goals.tobytes() == np.asarray(goals, np.int64).tobytes()
    assert len(back) == 7
    empty = PolicyLibrary.load(PolicyLibrary().save(tmp_path / "empty.npz"))
    assert len(empty) == 0 and empty.policies.shape == (0, S)


def test_library_of_another_domain_is_refused(tmp_path):
    small = Domain.from_text("-----\n-rrr-\n-rcr-\n-----")
    lib = PolicyLibrary(small, np.zeros((2, small.n_states), np.int8), [(1, 1), (3, 2)])
    path = lib.save(tmp_path / "small.npz")
    with pytest.raises(ValueError, match=r"5x4 domain.*this domain is 24x21"):
        PolicyLibrary.load(path, OFFICE)
    assert len(PolicyLibrary.load(path, small)) == 2
    # same shape, other walls
    other = Domain.from_text("-----\n-rrr-\n-r-r-\n-----")
    with pytest.raises(ValueError, match="walls differ"):
        PolicyLibrary.load(path, other)
    # policies of another number of states, or actions out of range
    with pytest.raises(ValueError, match="policies"):
        PolicyLibrary(OFFICE, np.zeros((1, small.n_states), np.int8), [(1, 1)])
    with pytest.raises(ValueError, match="policies"):
        PolicyLibrary(OFFICE, np.zeros((2, S // 2), np.int8), [(1, 1)])  # 2*252 = 504 states
    with pytest.raises(ValueError, match="policies"):
        PolicyLibrary(OFFICE, np.full((1, S), 4, np.int8), [(1, 1)])
    with pytest.raises(ValueError, match="goals: 2 goals for 1 policies"):
        PolicyLibrary(OFFICE, np.zeros((1, S), np.int8), [(1, 1), (2, 2)])


def test_room_counts():
    g = [(1, 1), (2, 2), (8, 2), (5, 13), (20, 18)]  # room 0 twice, room 1, corridor, room 14
    counts = room_counts(PolicyLibrary(OFFICE, np.zeros((5, S), np.int8), g))
    assert OFFICE.room_of((5, 13)) == -1
    expect = np.zeros(OFFICE.n_rooms, int)
    for c in g:
        if OFFICE.room_of(c) >= 0:
            expect[OFFICE.room_of(c)] += 1
    assert counts.tolist() == expect.tolist() and counts.sum() == 4 and counts.max() == 2


@pytest.mark.parametrize("goal, match", [((0, 0), "wall"), ((99, 99), "off the map"),
                                         ((1.5, 1), "two integers")])
def test_library_goals_are_free_cells(goal, match):
    with pytest.raises(ValueError, match=rf"^goal: .*{match}"):
        PolicyLibrary(OFFICE, np.zeros((1, S), np.int8), [goal])
    with pytest.raises(ValueError, match=rf"^goal: .*{match}"):
        PolicyLibrary(OFFICE).add(np.zeros(S, np.int8), goal)


def test_library_refuses_float_policies_and_foreign_files(tmp_path):
    with pytest.raises(ValueError, match="^policies: actions must be integers"):
        PolicyLibrary(OFFICE, np.full((1, S), 1.7), [(1, 1)])
    from prlib.results import ResultFileError, save_npz

    f = save_npz(tmp_path / "other.npz", {"gains": np.zeros(3)}, {})
    with pytest.raises(ResultFileError, match="not a policy library"):
        PolicyLibrary.load(f)


def test_learn_refuses_non_integer_library_actions():
    """A float policy is refused before any cast to int8 (which would make 1.7 an action 1)."""
    with pytest.raises(ValueError, match="^library: actions must be integers"):
        learn(np.array([task("omega").state]), seeds("float", 1), strategy("random"),
              QParams(episodes=2), library=np.full((1, S), 1.7), past_index=np.array([0]),
              psi=1.0)


# ------------------------------------------------------------ the Sec. 6.3 experiment
def tiny(deltas=(0.0, 0.25, 1.0), **readings) -> Config:
    """Sec. 6.3 at a tiny scale: 2 executions of 5 tasks, 60 episodes each."""
    cfg = Config(runs=2, q=Q60, plpr=PLPRParams(n_tasks=5, deltas=deltas),
                 theory=TheoryParams(theory_deltas=deltas[-1:]), gpi=GPIParams(gpi_deltas=deltas[-1:]))
    return cfg.with_readings(**readings) if readings else cfg


def test_experiment_shapes_and_update_rule():
    cfg = tiny()
    r = exp.plpr(cfg)
    assert r.gain.shape == (3, 2, 5) and r.policy.shape == (3, 2, 5, S)
    assert r.order.shape == (2, 5) and all(sorted(o) == list(range(5)) for o in r.order)
    assert [tuple(g) for g in r.goals] == [t.goal for t in exp.tasks(cfg)]
    assert (r.lib_size[0] == 1).all()  # delta = 0: only the first policy
    assert r.added[:, :, 0].all()  # the first task is always stored
    assert np.isnan(r.W_max[:, :, 0]).all() and not np.isnan(r.W_max[:, :, 1:]).any()
    assert np.array_equal(r.lib_size, np.cumsum(r.added, axis=-1))
    rule = r.W_max[:, :, 1:] < r.deltas[:, None, None] * r.W_omega[:, :, 1:]
    assert np.array_equal(r.added[:, :, 1:], rule)
    assert np.array_equal(r.W_omega, r.W_running) and np.isnan(r.W_greedy).all()
    # the accessors
    assert r.final_size(r.index(1.0)).tolist() == r.lib_size[2, :, -1].tolist()
    assert np.array_equal(r.gains(r.index(0.25)), r.gain[1])
    lib = r.library(2, 1)
    keep = np.nonzero(r.added[2, 1])[0]
    assert len(lib) == r.lib_size[2, 1, -1]
    assert [tuple(g) for g in lib.goals] == [tuple(r.goals[r.order[1, t]]) for t in keep]
    assert np.array_equal(lib.policies, r.policy[2, 1, keep])
    assert r.rooms(2).sum(axis=1).tolist() == r.lib_size[2, :, -1].tolist()
    libs, sizes = r.final_libraries()
    assert np.array_equal(sizes, r.lib_size[:, :, -1])
    assert np.array_equal(libs[2, 1, :len(keep)], r.policy[2, 1, keep])
    assert r.indices([1.0, 0.0]) == [2, 0]
    sub = r.select(r.indices([1.0, 0.0]))
    assert sub.deltas.tolist() == [1.0, 0.0] and np.array_equal(sub.gain[0], r.gain[2])
    with pytest.raises(ValueError, match="^delta: 0.5 is not one of"):
        r.index(0.5)


def test_greedy_reading_in_the_experiment_uses_the_evaluation():
    r = exp.plpr(tiny(w_omega="greedy", w_eval_episodes=50))
    assert np.array_equal(r.W_omega, r.W_greedy) and not np.isnan(r.W_greedy).any()
    rule = r.W_max[:, :, 1:] < r.deltas[:, None, None] * r.W_greedy[:, :, 1:]
    assert np.array_equal(r.added[:, :, 1:], rule)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="numba has one thread")
@pytest.mark.parametrize("w_omega", ["running", "greedy"])
def test_experiment_is_the_same_on_one_and_two_threads(w_omega):
    cfg = tiny(w_omega=w_omega, w_eval_episodes=50)
    with threads(1):
        a = exp.plpr(cfg, refresh=True)
    with threads(2):
        b = exp.plpr(cfg, refresh=True)
    for k, v in a.arrays().items():
        assert np.array_equal(v, b.arrays()[k], equal_nan=True), k


def test_a_deltas_results_do_not_depend_on_the_other_deltas():
    alone = exp.plpr(tiny(deltas=(0.25,)))
    together = exp.plpr(tiny(deltas=(1.0, 0.25, 0.0)))
    for k in ("gain", "W_max", "W_omega", "added", "lib_size", "policy"):
        assert np.array_equal(getattr(alone, k)[0], getattr(together, k)[1], equal_nan=True), k


def test_scratch_uses_the_same_orders_and_tasks():
    cfg = Config(runs=2, q=Q60, plpr=PLPRParams(n_tasks=5, strategies=("random", "egreedy")))
    s = exp.scratch(cfg)
    r = exp.plpr(tiny(deltas=(0.5,)))
    assert s.gain.shape == (2, 2, 5) and s.strategies.tolist() == ["random", "egreedy"]
    assert np.array_equal(s.order, r.order)
    # a strategy's stream is named after it: its results do not depend on the others run
    alone = exp.scratch(Config(runs=2, q=Q60, plpr=PLPRParams(n_tasks=5, strategies=("egreedy",))))
    assert np.array_equal(alone.of("egreedy"), s.of("egreedy"))
    with pytest.raises(ValueError, match="^strategy: must be one of random, egreedy, got 'boltzmann'"):
        s.of("boltzmann")


def test_plpr_readings_runs_the_two_alternatives():
    cfg = tiny(deltas=(0.0, 1.0))
    runs = exp.plpr_readings(cfg)
    assert list(runs) == ["default", "w_omega=greedy", "nu_sec63=0.05"]
    assert np.array_equal(runs["default"].gain, exp.plpr(cfg).gain)
    assert np.array_equal(runs["nu_sec63=0.05"].gain, exp.plpr(cfg.with_readings(nu_sec63=0.05)).gain)
    assert not np.isnan(runs["w_omega=greedy"].W_greedy).any()
    # from another reading, the flips go back to the default one
    other = exp.plpr_readings(cfg.with_readings(nu_sec63=0.05))
    assert list(other) == ["nu_sec63=0.05", "nu_sec63=0.05+w_omega=greedy", "default"]


def test_run_accessors_take_a_delta_index_and_refuse_a_delta_value():
    run = exp.plpr(tiny())
    assert len(run.library(run.index(1.0), 0)) == run.lib_size[run.index(1.0), 0, -1]
    with pytest.raises(ValueError, match=r"^d: a delta index in \[0, 2\], got the value 1.0"):
        run.library(1.0, 0)
    with pytest.raises(ValueError, match=r"^e \(execution\): must be an integer \[0, 1\]"):
        run.members(0, 5)
    # one convention for every accessor: final_size, gains, rooms and select too
    for call in (lambda: run.final_size(1.0), lambda: run.gains(0.0), lambda: run.rooms(1.0),
                 lambda: run.select([1.0])):
        with pytest.raises(ValueError, match=r"^d: a delta index"):
            call()
