"""Bad input to every public function gets a clear error: a table of bad inputs by kind,
each refused with prlib's own error (:class:`prlib.checks.PrlibError`) in one line that
names the parameter, before any work; valid edge cases that must run; the command line,
which answers every bad params file in one line, without a traceback, touching nothing;
and hypothesis fuzzing: random ill-typed and out-of-range arguments, with which every
public function runs or refuses in one line."""
import functools
import math
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from prlib import streams
from prlib.paper import config
from prlib.checks import MEMORY_LIMIT, PrlibError
from prlib.paper.config import (KEYS, Config, ExplorationParams, PRQParams, QParams, Readings, ReuseParams,
                                from_flat, load)
from prlib.domain import (OFFICE, Domain, Task, as_task, held_out_tasks, load_map, summary,
                          task_distribution)
from prlib.envs import OfficeEnv
from prlib.paper.experiments import sec6_baselines
from prlib.exploration import learn, q_learning, strategy
from prlib.library import PolicyLibrary, plpr, plpr_step, plpr_update, room_counts
from prlib.paper.paths import ROOT
from prlib.results import delta_index, run_seeds, save_json, smooth
from prlib.reuse import evaluate, mean_se, pi_reuse, pi_reuse_probabilities, prq, prq_learning, reuse_runs
from prlib.theory import (asymmetry, eta_exact_estimator, is_basis_library, min_moves, policy_gain,
                          replicate_pairs, reuse_distance, theorem2_level, transition_model, value_iteration)
from prlib.transfer import gpi_learning, gpi_policy, policy_values, predicted_gain
from strategies import maps

#: A 3 x 2 map of six room cells: every valid run below is tiny.
SMALL = Domain.from_text("rrr\nrrr", name="small")
FOUR = load_map("fourrooms")
S, A = SMALL.n_states, SMALL.n_actions
TINY = QParams(episodes=3, horizon=5)
POL = np.zeros(S, np.int8)
OPOL = np.zeros(OFFICE.n_states, np.int8)
GOAL = SMALL.state((2, 1))
MODEL = np.full((S, A, S), 1.0 / S)
HUGE = 10**12


def _lib():
    return PolicyLibrary(SMALL, [POL], [(2, 1)])


def _model(value):
    P = MODEL.copy()
    P[0, 0, 0] = value
    return P


# (kind, what, call, the parameter the message must name)
BAD = [
    # ---------------------------------------------------------------- sizes: refused before any allocation
    ("size", "q_learning runs=10**9", lambda: q_learning("omega", runs=10**9), "runs"),
    ("size", "q_learning episodes=10**10", lambda: q_learning("omega", q=QParams(episodes=10**10)), "episodes"),
    ("size", "prq_learning episodes=10**10",
     lambda: prq_learning("omega", [OPOL], q=QParams(episodes=10**10)), "episodes"),
    ("size", "prq_learning runs", lambda: prq_learning("omega", [OPOL], runs=HUGE), "runs"),
    ("size", "pi_reuse runs", lambda: pi_reuse(OPOL, "omega", runs=HUGE), "runs"),
    ("size", "pi_reuse episodes", lambda: pi_reuse(OPOL, "omega", q=QParams(episodes=HUGE)), "episodes"),
    ("size", "evaluate episodes", lambda: evaluate([POL], [GOAL], [1], HUGE, domain=SMALL), "episodes"),
    ("size", "evaluate seeds", lambda: evaluate(np.zeros((1, S), np.int8), GOAL, np.arange(2, dtype=np.uint64),
                                                HUGE, domain=SMALL), "episodes"),
    ("size", "reuse_runs episodes", lambda: reuse_runs([POL], [0], [GOAL], [1], QParams(episodes=HUGE),
                                                       domain=SMALL), "episodes"),
    ("size", "learn episodes", lambda: learn([GOAL], [1], strategy("random"), QParams(episodes=HUGE),
                                             domain=SMALL), "episodes"),
    ("size", "prq episodes", lambda: prq([GOAL], [1], np.zeros((1, 1, S), np.int8), [1],
                                         QParams(episodes=HUGE), domain=SMALL), "episodes"),
    ("size", "plpr episodes", lambda: plpr(_lib(), (1, 1), 0.5, q=QParams(episodes=HUGE)), "episodes"),
    ("size", "run_seeds runs", lambda: run_seeds(0, HUGE), "runs"),
    ("size", "streams.seeds n", lambda: streams.seeds(0, "x", HUGE), "n="),
    ("size", "transition_model samples", lambda: transition_model(HUGE, 0, SMALL), "samples"),
    ("size", "policy_gain episodes", lambda: policy_gain([POL], [GOAL], [1], HUGE, domain=SMALL), "episodes"),
    ("size", "task_distribution n", lambda: task_distribution(HUGE), "n"),
    ("size", "held_out_tasks n", lambda: held_out_tasks([], HUGE, 0), "n_held_out"),
    ("size", "horizon beyond int32", lambda: QParams(horizon=2**31), "horizon"),
    ("size", "min_moves bins", lambda: min_moves([(18, 1)], bins=10**6), "bins"),
    ("size", "env cell_pixels", lambda: OfficeEnv(render_mode="rgb_array", cell_pixels=10**6), "cell_pixels"),
    ("size", "replicate_pairs n_square", lambda: replicate_pairs(10**12, 2, 0), "n_square"),
    ("size", "eta_exact_estimator draws", lambda: eta_exact_estimator(1, 0.1, 1, 0.1, HUGE, 0), "draws"),
    ("size", "pi_reuse_probabilities horizon", lambda: pi_reuse_probabilities(horizon=HUGE), "horizon"),
    ("size", "runs=0", lambda: q_learning("omega", runs=0), "runs"),
    ("size", "runs=-1", lambda: q_learning("omega", runs=-1), "runs"),
    ("size", "runs=2.5", lambda: q_learning("omega", runs=2.5), "runs"),
    ("size", "runs='3'", lambda: q_learning("omega", runs="3"), "runs"),
    ("size", "runs=None", lambda: q_learning("omega", runs=None), "runs"),
    ("size", "runs=True", lambda: q_learning("omega", runs=True), "runs"),
    ("size", "runs=nan", lambda: q_learning("omega", runs=float("nan")), "runs"),
    ("size", "episodes=0", lambda: QParams(episodes=0), "episodes"),
    ("size", "Config runs=1", lambda: Config(runs=1), "runs"),
    ("size", "n_tasks=0", lambda: from_flat({"n_tasks": 0}), "n_tasks"),
    ("size", "env horizon=0", lambda: OfficeEnv(horizon=0), "horizon"),
    # ---------------------------------------------------------------- wrong types
    ("type", "q a str", lambda: q_learning("omega", runs=2, q="fast"), "q"),
    ("type", "q a number", lambda: q_learning("omega", runs=2, q=5), "q"),
    ("type", "q a dict of unknown fields", lambda: q_learning("omega", runs=2, q={"episode": 3}), "q"),
    ("type", "readings a str", lambda: q_learning("omega", runs=2, readings="endpoint"), "readings"),
    ("type", "readings a dict, bad value", lambda: q_learning("omega", runs=2, q=TINY, readings={"wall": 1}),
     "wall"),
    ("type", "reuse a list", lambda: pi_reuse(OPOL, "omega", reuse=[1.0, 0.9]), "reuse"),
    ("type", "prq_params None", lambda: prq_learning("omega", [OPOL], prq_params=None), "prq_params"),
    ("type", "exploration a str", lambda: q_learning("omega", exploration="x"), "exploration"),
    ("type", "Config q a str", lambda: Config(q="x"), "q"),
    ("type", "Config readings a str", lambda: Config(readings="endpoint"), "readings"),
    ("type", "Config readings a dict, unknown field", lambda: Config(readings={"walls": "path"}), "readings"),
    ("type", "experiment given a list", lambda: sec6_baselines.fig2([1, 2]), "cfg"),
    ("type", "experiment given a dict, bad value", lambda: sec6_baselines.fig2({"runs": "x"}), "runs"),
    ("type", "experiment given a dict, unknown key", lambda: sec6_baselines.fig2({"run": 3}), "run"),
    ("type", "strategy a list", lambda: q_learning("omega", ["egreedy"]), "strategy"),
    ("type", "strategy None", lambda: q_learning("omega", None), "strategy"),
    ("type", "strategy unknown", lambda: strategy("greedyy"), "strategy"),
    ("type", "learn strategy a str", lambda: learn([GOAL], [1], "egreedy", TINY, domain=SMALL), "strategy"),
    ("type", "prq_learning library None", lambda: prq_learning("omega", None), "library"),
    ("type", "prq_learning library a str", lambda: prq_learning("omega", "lib"), "library"),
    ("type", "prq_learning library an int", lambda: prq_learning("omega", 3), "library"),
    ("type", "gpi_policy library None", lambda: gpi_policy(None, (1, 1), domain=SMALL, model=MODEL), "library"),
    ("type", "plpr library a list", lambda: plpr([OPOL], "omega", 0.5), "library"),
    ("type", "plpr library None", lambda: plpr(None, "omega", 0.5), "library"),
    ("type", "plpr_step libraries one library", lambda: plpr_step(_lib(), [(1, 1)], [0.5], [1], domain=SMALL),
     "libraries"),
    ("type", "plpr_step libraries of lists", lambda: plpr_step([[POL]], [(1, 1)], [0.5], [1], domain=SMALL),
     "libraries[0]"),
    ("type", "from_text bytes", lambda: Domain.from_text(b"rrr"), "text"),
    ("type", "from_text None", lambda: Domain.from_text(None), "text"),
    ("type", "from_text a list", lambda: Domain.from_text(["rr"]), "text"),
    ("type", "Domain grid a str", lambda: Domain("rrr"), "grid"),
    ("type", "Domain grid of numbers", lambda: Domain(np.zeros((2, 2))), "grid"),
    ("type", "Q0 a str", lambda: pi_reuse(OPOL, "omega", Q0="abc"), "Q0"),
    ("type", "Q0 a dict", lambda: pi_reuse(OPOL, "omega", Q0={"a": 1}), "Q0"),
    ("type", "Q0 ragged", lambda: pi_reuse(POL, (1, 1), domain=SMALL, Q0=[[1], [1, 2]]), "Q0"),
    ("type", "policy_values goal NaN", lambda: policy_values(MODEL, [POL], [np.nan], domain=SMALL), "goals"),
    ("type", "policy_values goal a str", lambda: policy_values(MODEL, [POL], ["x"], domain=SMALL), "goals"),
    ("type", "domain a str", lambda: q_learning("omega", domain="office"), "domain"),
    ("type", "domain a number", lambda: evaluate([POL], [GOAL], [1], 2, domain=3), "domain"),
    ("type", "task None", lambda: q_learning(None), "task"),
    ("type", "task a float", lambda: q_learning(3.5), "task"),
    ("type", "task bytes", lambda: q_learning(b"omega"), "task"),
    ("type", "task unknown name", lambda: q_learning("omega9"), "task"),
    ("type", "Task goal a str", lambda: Task("ab"), "goal"),
    ("type", "Task goal inf", lambda: Task((float("inf"), 1)), "goal"),
    ("type", "Task domain None", lambda: Task((1, 1), domain=None), "domain"),
    ("type", "PolicyLibrary domain None", lambda: PolicyLibrary(None), "domain"),
    ("type", "PolicyLibrary goals of odd length", lambda: PolicyLibrary(SMALL, [POL], [1, 1, 1]), "goal"),
    ("type", "policies ragged", lambda: evaluate([[0, 1], [0]], [GOAL], [1], 2, domain=SMALL), "policies"),
    ("type", "policies of floats", lambda: evaluate(np.full((1, S), 0.5), [GOAL], [1], 2, domain=SMALL),
     "policies"),
    ("type", "seeds a str", lambda: evaluate([POL], [GOAL], "seed", 2, domain=SMALL), "seeds"),
    ("type", "seeds negative", lambda: evaluate([POL], [GOAL], [-1], 2, domain=SMALL), "seeds"),
    ("type", "seeds 1.5", lambda: evaluate([POL], [GOAL], [1.5], 2, domain=SMALL), "seeds"),
    ("type", "seeds beyond 64 bits", lambda: evaluate([POL], [GOAL], [2**64], 2, domain=SMALL), "seeds"),
    ("type", "alpha a str", lambda: QParams(alpha="fast"), "alpha"),
    ("type", "alpha a list", lambda: QParams(alpha=[0.1]), "alpha"),
    ("type", "wall a list", lambda: Readings(wall=["path"]), "wall"),
    ("type", "deltas a str", lambda: from_flat({"deltas": "0.5"}), "deltas"),
    ("type", "plpr delta a str", lambda: plpr(_lib(), (1, 1), "0.5x", q=TINY), "delta"),
    ("type", "plpr_update delta NaN", lambda: plpr_update(0.1, 0.2, float("nan")), "delta"),
    ("type", "env action a float", lambda: _env_step(1.5), "action"),
    ("type", "env action 7", lambda: _env_step(7), "action"),
    ("type", "env goal a wall", lambda: OfficeEnv(goal=(0, 0)), "goal"),
    ("type", "env readings a str", lambda: OfficeEnv(readings="path"), "readings"),
    ("type", "task_distribution domain a str", lambda: task_distribution(3, domain="office"), "domain"),
    ("type", "held_out_tasks known None", lambda: held_out_tasks(None, 3, 0), "known"),
    ("type", "smooth of a str", lambda: smooth("gains", 3), "x"),
    ("type", "value_iteration tol NaN", lambda: value_iteration(MODEL, [GOAL], tol=float("nan")), "tol"),
    ("type", "reuse_distance of strings", lambda: reuse_distance([["a"]], [1.0]), "W"),
    ("type", "asymmetry ragged", lambda: asymmetry([[1, 2], [3]]), "D"),
    ("type", "is_basis_library own of strings", lambda: is_basis_library(np.eye(2), [1, 1], 0.5, ["x"]), "own"),
    ("type", "theorem2_level eta a list", lambda: theorem2_level([], 0.5), "eta"),
    ("type", "replicate_pairs seed a str", lambda: replicate_pairs(5, 2, "x"), "seed"),
    ("type", "eta_exact_estimator seed 1.5", lambda: eta_exact_estimator(1, 0.1, 1, 0.1, 3, 1.5), "seed"),
    ("type", "held_out_tasks seed None", lambda: held_out_tasks([], 2, None), "seed"),
    ("type", "mean_se of None", lambda: mean_se(None), "gains"),
    ("type", "delta_index of a str", lambda: delta_index([0.5], "x"), "delta"),
    ("type", "room_counts of None", lambda: room_counts(None), "library"),
    ("type", "summary of a str", lambda: summary("office"), "domain"),
    ("type", "Config.flip a list", lambda: Config().flip([]), "reading"),
    ("type", "Config.pick unknown", lambda: Config().pick("x.y"), "paths"),
    ("type", "PolicyLibrary.save to None", lambda: PolicyLibrary().save(None), "path"),
    ("type", "save_json of an object", lambda: save_json("/nonexistent/x.json", {"a": object()}), "obj"),
    ("type", "a call that does not fit the signature", lambda: q_learning("omega", rnus=3), "q_learning"),
    # ---------------------------------------------------------------- files
    ("file", "config.load non-UTF-8", lambda p: load(_write(p, b"runs: 3\n\xff\xfe\n")), "params"),
    ("file", "config.load binary", lambda p: load(_write(p, bytes(range(256)) * 4)), "params"),
    ("file", "config.load missing", lambda p: load(p / "none.yaml"), "none.yaml"),
    ("file", "config.load a folder", lambda p: load(p), "params file"),
    ("file", "config.load None", lambda p: load(None), "path"),
    ("file", "config.load a YAML list", lambda p: load(_write(p, b"- runs\n- 3\n")), "mapping"),
    ("file", "config.load a key that is a list", lambda p: load(_write(p, b"? [a, b]\n: 1\n")), "key"),
    ("file", "config.load a key twice", lambda p: load(_write(p, b"runs: 3\nruns: 4\n")), "runs"),
    ("file", "config.load a scalar", lambda p: load(_write(p, b"0\n")), "mapping"),
    ("file", "config.load malformed", lambda p: load(_write(p, b"runs: [3\n")), "YAML"),
    ("file", "config.load a date", lambda p: load(_write(p, b"runs: 2020-01-01\n")), "runs"),
    ("file", "Domain.from_file non-UTF-8", lambda p: Domain.from_file(_write(p, b"rr\n\xff\xfe\n", "m.txt")),
     "map file"),
    ("file", "Domain.from_file missing", lambda p: Domain.from_file(p / "none.txt"), "none.txt"),
    ("file", "Domain.from_file None", lambda p: Domain.from_file(None), "path"),
    ("file", "PolicyLibrary.load missing", lambda p: PolicyLibrary.load(p / "none.npz"), "none.npz"),
    ("file", "PolicyLibrary.load not a npz", lambda p: PolicyLibrary.load(_write(p, b"xyz", "l.npz")), "l.npz"),
    ("file", "Domain.from_file not a map", lambda p: Domain.from_file(_write(p, b"xyz\n", "m.txt")), "map"),
    # ---------------------------------------------------------------- shapes
    ("shape", "plpr_step fewer goals", lambda: plpr_step([_lib(), _lib()], [(1, 1)], [0.5, 0.5], [1, 2],
                                                         q=TINY, domain=SMALL), "goals"),
    ("shape", "plpr_step fewer deltas", lambda: plpr_step([_lib(), _lib()], [(1, 1), (0, 0)], [0.5], [1, 2],
                                                          q=TINY, domain=SMALL), "deltas"),
    ("shape", "plpr_step fewer seeds", lambda: plpr_step([_lib(), _lib()], [(1, 1), (0, 0)], [0.5, 0.5], [1],
                                                         q=TINY, domain=SMALL), "seeds"),
    ("shape", "plpr_step delta a scalar", lambda: plpr_step([_lib()], [(1, 1)], 0.5, [1], q=TINY,
                                                            domain=SMALL), "deltas"),
    ("shape", "evaluate fewer policies", lambda: evaluate([POL], [GOAL, GOAL], [1, 2], 2, domain=SMALL),
     "policies"),
    ("shape", "evaluate fewer goals", lambda: evaluate([POL, POL, POL], [GOAL, GOAL], [1, 2, 3], 2,
                                                       domain=SMALL), "goals"),
    ("shape", "reuse_runs fewer indices", lambda: reuse_runs([POL], [0], [GOAL, GOAL], [1, 2], TINY,
                                                             domain=SMALL), "past_index"),
    ("shape", "reuse_runs Q0 of other runs", lambda: reuse_runs([POL], [0], [GOAL], [1], TINY, domain=SMALL,
                                                                Q0=np.zeros((2, S, A))), "Q0"),
    ("shape", "prq lib_sizes too large", lambda: prq([GOAL], [1], np.zeros((1, 1, S), np.int8), [2], TINY,
                                                     domain=SMALL), "lib_sizes"),
    ("shape", "model of another shape", lambda: policy_values(np.zeros((S, A)), [POL], [GOAL], domain=SMALL),
     "model"),
    ("shape", "policy of another domain", lambda: pi_reuse(POL, "omega"), "past_policy"),
    ("shape", "value_iteration P 2-d", lambda: value_iteration(np.zeros((3, 3)), [0]), "P"),
    ("shape", "gpi_learning Q0 of other runs", lambda: gpi_learning([GOAL], [1], np.zeros((2, S, A)), TINY,
                                                                    domain=SMALL), "Q0"),
    # ------------------------------------------ inputs that would run on silently, refused
    ("silent", "a Task of another map with domain=OFFICE",
     lambda: q_learning(Task((1, 1), domain=FOUR), domain=OFFICE), "task"),
    ("silent", "as_task: a Task of another map", lambda: as_task(Task((1, 1), domain=FOUR), OFFICE), "task"),
    ("silent", "prq_learning: a Task of another map",
     lambda: prq_learning(Task((1, 1), domain=FOUR), [], domain=SMALL), "task"),
    ("silent", "Q0 of 3 runs for 2", lambda: pi_reuse(OPOL, "omega", runs=2, Q0=np.zeros((3, 504, 4))), "Q0"),
    ("silent", "Q0 NaN", lambda: pi_reuse(POL, (1, 1), domain=SMALL, Q0=np.full((S, A), np.nan)), "Q0"),
    ("silent", "Q0 inf", lambda: pi_reuse(POL, (1, 1), domain=SMALL, Q0=np.full((S, A), np.inf)), "Q0"),
    ("silent", "learn Q0 NaN", lambda: learn([GOAL], [1], strategy("random"), TINY, domain=SMALL,
                                             Q0=np.full((1, S, A), np.nan)), "Q0"),
    ("silent", "goal state 42.5", lambda: policy_values(MODEL, [POL], [4.5], domain=SMALL), "goals"),
    ("silent", "goal state 42.5 in evaluate", lambda: evaluate([POL], [4.5], [1], 2, domain=SMALL), "goals"),
    ("silent", "NaN model in policy_values", lambda: policy_values(_model(np.nan), [POL], [GOAL], domain=SMALL),
     "model"),
    ("silent", "NaN model in gpi_policy", lambda: gpi_policy([POL], (2, 1), SMALL, model=_model(np.nan)), "model"),
    ("silent", "model rows not summing to 1", lambda: policy_values(_model(0.5), [POL], [GOAL], domain=SMALL),
     "model"),
    ("silent", "negative model", lambda: predicted_gain(-MODEL, [POL], [GOAL], domain=SMALL), "model"),
    ("silent", "a library of another map", lambda: prq_learning((1, 1), PolicyLibrary(), domain=SMALL),
     "library"),
    ("silent", "Config readings a str", lambda: Config(readings="endpoint"), "readings"),
    ("silent", "plpr_step library of another map", lambda: plpr_step([_lib()], [(18, 1)], [0.5], [1]),
     "libraries[0]"),
    ("silent", "psi of learn out of range", lambda: learn([GOAL], [1], strategy("random"), TINY, domain=SMALL,
                                                          psi=2.0), "psi"),
]


def _write(folder, data: bytes, name: str = "params.yaml"):
    p = folder / name
    p.write_bytes(data)
    return p


def _env_step(action):
    env = OfficeEnv()
    env.reset(seed=0)
    return env.step(action)


def test_the_table_covers_every_kind_with_many_cases():
    kinds = {}
    for kind, *_ in BAD:
        kinds[kind] = kinds.get(kind, 0) + 1
    assert set(kinds) == {"size", "type", "file", "shape", "silent"}
    assert min(kinds.values()) >= 10 and len(BAD) >= 130, kinds


@pytest.mark.parametrize("kind, what, call, name", BAD, ids=[f"{k}: {w}" for k, w, _, _ in BAD])
def test_a_bad_input_gets_one_line_naming_the_parameter(kind, what, call, name, tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(PrlibError) as info:
        call(tmp_path) if kind == "file" else call()
    # a refusal comes before any work; 10 s only tells a hang from an answer
    assert time.perf_counter() - t0 < 10
    msg = str(info.value)
    assert "\n" not in msg and msg.strip() == msg and len(msg) < 1000, msg
    assert name in msg, f"the message does not name {name!r}: {msg}"


def test_a_size_error_says_how_much_memory_it_would_need():
    with pytest.raises(PrlibError, match=r"runs=10, episodes=10000000000: would need 1\.09 TiB of memory"):
        q_learning("omega", q=QParams(episodes=10**10))
    assert MEMORY_LIMIT > 2**28  # the limit is half of the machine's memory: far above every valid run here


def test_every_error_type_of_the_package_is_prlib_error():
    from prlib.results import ResultFileError
    assert issubclass(config.ConfigError, PrlibError) and issubclass(ResultFileError, PrlibError)
    assert issubclass(PrlibError, ValueError)  # callers that caught ValueError still do


# ------------------------------------------------------------------ valid edge cases that must run
def test_a_dict_for_a_section_becomes_the_section():
    assert Config(q={"episodes": 5}).q == QParams(episodes=5)
    assert Config(readings={"wall": "endpoint"}).readings == Readings(wall="endpoint")
    assert from_flat(Config(q={"episodes": 5}).flat()) == Config(q=QParams(episodes=5))
    a = q_learning((2, 1), runs=2, q={"episodes": 3, "horizon": 5}, domain=SMALL)
    b = q_learning((2, 1), runs=2, q=TINY, domain=SMALL)
    assert np.array_equal(a.gains, b.gains) and a.gains.shape == (2, 3)
    r = pi_reuse(POL, (2, 1), reuse={"psi": 0.5}, runs=2, q=TINY, domain=SMALL)
    assert r.params["psi"] == 0.5


@pytest.mark.parametrize("dtau", [1e308, float(np.finfo(float).max)])
def test_eq4_stays_a_distribution_for_any_temperature(dtau):
    """PRQParams(dtau=1e308): tau overflows to inf at episode 2; P must be the arg max
    of W (ties sharing it), never NaN."""
    lib = np.zeros((2, S), np.int8)
    res = prq_learning((2, 1), lib, runs=3, q=QParams(episodes=30, horizon=5), prq_params=PRQParams(dtau=dtau),
                       domain=SMALL)
    P, W = res.extra["P_trace"], res.extra["W_trace"]
    assert np.isfinite(P).all() and np.allclose(P.sum(axis=-1), 1.0)
    for r in range(3):
        for k in range(2, 30):  # tau = inf from episode 2 on: P is uniform over the arg max of W
            w = W[r, k - 1]
            best = w == w.max()
            assert np.allclose(P[r, k][best], 1.0 / best.sum()) and not P[r, k][~best].any()


def test_the_stable_softmax_is_exp_over_its_sum_for_normal_temperatures():
    """The same bits as exp(tau (W - max W)) / its sum, for finite tau (the plain formula:
    the kernel's weight of the maximum is 1 without computing inf * 0, which changes no bit
    for a finite tau)."""
    from prlib import kernels

    rng = np.random.default_rng(0)
    for tau in (0.0, 0.05, 1.0, 37.5, 1e4):
        W = rng.random(5)
        out = kernels.probabilities(W, tau)
        e = [math.exp(tau * (w - W.max())) for w in W]  # libm's exp, summed in order
        total = 0.0
        for x in e:
            total += x
        assert np.array_equal(out, np.array(e) / total)


def test_boltzmann_with_an_infinite_temperature_runs():
    r = q_learning((2, 1), "boltzmann", runs=2, q=TINY, exploration=ExplorationParams(tau_step=1e308),
                   domain=SMALL)
    assert np.isfinite(r.Q).all() and r.gains.shape == (2, 3)


def test_gamma_zero_gives_the_one_move_gain():
    """gamma = 0: a goal reached on the first action gains 0**0 = 1, later ones 0; the
    prediction is the chance of entering the goal in one move, not a NaN."""
    P = np.zeros((S, A, S))
    P[:, :, GOAL] = 0.5
    P[np.arange(S), :, np.arange(S)] += 0.5
    V = policy_values(P, [POL], [GOAL], gamma=0.0, domain=SMALL)
    free = [s for s in range(S) if s != GOAL]
    assert np.allclose(V[0, 0, free], 0.5)
    g = predicted_gain(P, [POL], [GOAL], q=QParams(gamma=0.0), domain=SMALL)
    assert np.allclose(g, 0.5)
    assert np.isfinite(q_learning((2, 1), runs=2, q=QParams(gamma=0.0, episodes=3), domain=SMALL).gains).all()


@pytest.mark.parametrize("call", [
    lambda: q_learning((2, 1), runs=1, q=QParams(episodes=1, horizon=1), domain=SMALL),
    lambda: q_learning((2, 1), "1-greedy", runs=2, q=QParams(alpha=0.0, gamma=1.0, episodes=2), domain=SMALL),
    lambda: q_learning((2, 1), "random", runs=2, q=QParams(alpha=1.0, episodes=2), domain=SMALL),
    lambda: q_learning(Task((2, 1), domain=SMALL), runs=2, q=TINY, domain=SMALL),
    lambda: q_learning(Task((2, 1), domain=Domain.from_text("rrr\nrrr")), runs=2, q=TINY, domain=SMALL),
    lambda: q_learning(np.array([2, 1]), runs=np.int64(2), q=TINY, domain=SMALL),
    lambda: q_learning((2.0, 1.0), runs=2.0, q=TINY, domain=SMALL),
    lambda: pi_reuse(POL, (2, 1), reuse=ReuseParams(psi=0.0, nu=0.0), runs=1, q=TINY, domain=SMALL),
    lambda: pi_reuse(POL.astype(float), (2, 1), runs=2, q=TINY, domain=SMALL, Q0=np.zeros((2, S, A))),
    lambda: prq_learning((2, 1), [], runs=2, q=TINY, domain=SMALL),
    lambda: prq_learning((2, 1), np.zeros((0, S), np.int8), runs=2, q=TINY, domain=SMALL),
    lambda: prq_learning((2, 1), _lib(), runs=2, q=TINY, prq_params=PRQParams(tau0=0.0, dtau=0.0), domain=SMALL),
    lambda: plpr(_lib(), (1, 1), 0.0, q=TINY),
    lambda: plpr(_lib(), (1, 1), 1, q=TINY),
    lambda: plpr(PolicyLibrary(SMALL), (0, 0), 0.5, q=TINY),
    lambda: evaluate([POL], GOAL, [2**64 - 1], 1, domain=SMALL),
    lambda: evaluate(np.zeros((1, S, A)), [float(GOAL)], np.array([1.0]), 1, domain=SMALL),
    lambda: policy_values(MODEL, [POL], [float(GOAL)], domain=SMALL, horizon=1),
    lambda: q_learning((1, 0), runs=2, q=TINY, domain=Domain.from_text("rr")),
    lambda: OfficeEnv(goal=Task((2, 1), domain=SMALL), domain=SMALL, horizon=2**40).reset(seed=0),
    lambda: load(ROOT / "params" / "smoke.yaml"),
    lambda: Config(q=QParams(horizon=2**31 - 1)),
], ids=lambda c: "")
def test_a_valid_edge_case_runs(call):
    call()


# ------------------------------------------------------------------ the command line
BAD_PARAMS = {
    "binary.yaml": bytes(range(256)) * 8,
    "latin1.yaml": "runs: 3\n# café\n".encode("latin-1"),
    "unknown.yaml": b"runs: 3\nrnus: 4\n",
    "value.yaml": b"runs: -3\n",
    "type.yaml": b"alpha: fast\n",
    "list.yaml": b"- 1\n- 2\n",
    "deep.yaml": b"deltas: " + b"[" * 2000 + b"]" * 2000 + b"\n",
    "empty-key.yaml": b": 3\n",
}


def _git_status():
    return subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT,
                          capture_output=True, text=True).stdout


@pytest.mark.parametrize("args", [*([f] for f in BAD_PARAMS), ["--no-such-flag"], ["missing.yaml"],
                                  ["--only", "99"]], ids=str)
def test_the_cli_answers_a_bad_input_in_one_line(args, tmp_path):
    before = _git_status()
    if args[0] in BAD_PARAMS:
        args = ["--params", str(_write(tmp_path, BAD_PARAMS[args[0]], args[0]))]
    elif args == ["missing.yaml"]:
        args = ["--params", str(tmp_path / "missing.yaml")]
    elif args[0] == "--only":
        args = ["--params", str(ROOT / "params" / "smoke.yaml"), "--output", str(tmp_path / "out"), *args]
    p = subprocess.run([sys.executable, "-m", "prlib.paper.reproduce", *args], cwd=ROOT, capture_output=True,
                       text=True, env={"PATH": "/usr/bin:/bin", "PRLIB_CACHE": str(tmp_path / "cache")},
                       timeout=120)
    assert p.returncode != 0
    assert "Traceback" not in p.stderr and "Traceback" not in p.stdout
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), p.stderr
    assert _git_status() == before, "a refused run changed the checkout"


# ------------------------------------------------------------------ fuzzing (hypothesis)
# Every public function, called with random ill-typed and out-of-range arguments mixed
# with tiny valid ones, either runs or raises prlib's own error, PrlibError, in one line,
# within the deadline (sizes that would not fit in memory are refused before any work).
#: A 3 x 2 map with one wall cell (the table above uses SMALL, six room cells).
WALLED = Domain.from_text("rrr\nrr-", name="small")
WS, WA = WALLED.n_states, WALLED.n_actions
BAD_SETTINGS = settings(max_examples=60, deadline=2000, suppress_health_check=list(HealthCheck))

#: Values of the wrong type or out of every range.
junk = st.one_of(
    st.sampled_from([None, True, -1, 0, 10**12, 2**64, -2**70, 2.5, float("nan"), float("inf"), -1e308,
                     "", "3", "omega", b"x", [], [1, 2, 3], (1.5, 2), {}, {"a": 1}, {"episodes": -1},
                     np.array([np.nan]), np.zeros((2, 2, 2)), object()]),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4), st.binary(max_size=4),
    st.lists(st.integers(-3, 10), max_size=4))


def _or_junk(valid):
    return st.one_of(valid, junk)


q_params = st.builds(QParams, episodes=st.integers(1, 4), horizon=st.integers(1, 6),
                     alpha=st.floats(0, 1), gamma=st.floats(0, 1))
q_dicts = st.fixed_dictionaries({}, optional={"episodes": _or_junk(st.integers(1, 4)),
                                              "horizon": _or_junk(st.integers(1, 6)),
                                              "alpha": _or_junk(st.floats(0, 1))})
tasks = st.one_of(st.sampled_from([(1, 0), (2, 0), Task((0, 1), domain=WALLED), (1, 1), (2, 1), (5, 5), "omega"]),
                  junk)
policies = st.one_of(st.just(np.zeros(WS, np.int8)), st.just(np.full(WS, 3)), st.just(np.zeros(504, np.int8)),
                     junk)
libraries = st.one_of(st.just([]), st.just([np.zeros(WS, np.int8)]),
                      st.builds(lambda: PolicyLibrary(WALLED, [np.ones(WS, np.int8)], [(0, 0)])), junk)
sizes = _or_junk(st.integers(1, 3))


def runs_or_refuses(fn):
    """Call ``fn``: it runs, or raises PrlibError with a one-line message."""
    @functools.wraps(fn)
    def wrapped(**kw):
        try:
            fn(**kw)
        except PrlibError as exc:
            msg = str(exc)
            assert msg and "\n" not in msg, msg
    return wrapped


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    """Compile the kernels once, so the deadline measures the calls."""
    q_learning((1, 0), runs=1, q=QParams(episodes=1, horizon=1), domain=WALLED)
    prq_learning((1, 0), [np.zeros(WS, np.int8)], runs=1, q=QParams(episodes=1, horizon=1), domain=WALLED)
    env = OfficeEnv(goal=(1, 0), domain=WALLED)
    env.reset(seed=0)
    env.step(0)


@BAD_SETTINGS
@given(task=tasks, strategy_name=_or_junk(st.sampled_from(["random", "egreedy", "boltzmann", "greedy"])),
       runs=sizes, seed=_or_junk(st.integers(0, 2**70)), q=st.one_of(q_params, q_dicts, junk),
       readings=st.one_of(st.just(Readings()), st.just({"wall": "endpoint"}), junk),
       domain=st.one_of(st.just(WALLED), st.none(), junk))
@runs_or_refuses
def test_q_learning_runs_or_refuses(**kw):
    q_learning(**kw)


@BAD_SETTINGS
@given(past_policy=policies, task=tasks, reuse=st.one_of(st.builds(ReuseParams, psi=st.floats(0, 1)), junk),
       eps=st.one_of(st.none(), _or_junk(st.floats(0, 1))), runs=sizes, q=st.one_of(q_params, junk),
       Q0=st.one_of(st.none(), st.just(np.zeros((WS, WA))), st.just(np.zeros((2, WS, WA))), junk),
       domain=st.one_of(st.just(WALLED), junk))
@runs_or_refuses
def test_pi_reuse_runs_or_refuses(**kw):
    pi_reuse(**kw)


@BAD_SETTINGS
@given(task=tasks, library=libraries, runs=sizes, q=st.one_of(q_params, junk),
       prq_params=st.one_of(st.builds(PRQParams, tau0=st.floats(0, 1e308), dtau=st.floats(0, 1e308)), junk),
       readings=st.one_of(st.just(Readings(eq4="argmax")), junk), domain=st.one_of(st.just(WALLED), junk))
@runs_or_refuses
def test_prq_learning_runs_or_refuses(**kw):
    res = prq_learning(**kw)
    assert np.isfinite(res.extra["P_trace"]).all()  # Eq. 4 is a distribution for any temperature


@BAD_SETTINGS
@given(library=libraries, task=tasks, delta=_or_junk(st.floats(0, 1)), seed=_or_junk(st.integers(0, 10)),
       q=st.one_of(q_params, junk))
@runs_or_refuses
def test_plpr_runs_or_refuses(**kw):
    plpr(**kw)


@BAD_SETTINGS
@given(policies=st.one_of(st.just(np.zeros((2, WS), np.int8)), st.just(np.zeros((2, WS, WA))), junk),
       goals=_or_junk(st.sampled_from([1, [1, 2], 4.0, 3])), seeds=_or_junk(st.just([1, 2])),
       episodes=sizes, q=st.one_of(q_params, junk), domain=st.one_of(st.just(WALLED), junk))
@runs_or_refuses
def test_evaluate_runs_or_refuses(**kw):
    evaluate(**kw)


@BAD_SETTINGS
@given(P=st.one_of(st.just(np.full((WS, WA, WS), 1.0 / WS)), junk), policies=st.one_of(policies, st.just([])),
       goal_states=_or_junk(st.sampled_from([[1], [0, 2], [4.0]])), gamma=_or_junk(st.floats(0, 1)),
       horizon=st.one_of(st.none(), sizes))
@runs_or_refuses
def test_policy_values_runs_or_refuses(P, policies, goal_states, gamma, horizon):
    V = policy_values(P, np.atleast_2d(np.asarray(policies, dtype=object)) if isinstance(policies, list)
                      else policies, goal_states, gamma, WALLED, horizon)
    assert np.isfinite(V).all()


@BAD_SETTINGS
@given(params=st.dictionaries(st.one_of(st.sampled_from(list(KEYS)), st.text(max_size=3)),
                              st.one_of(junk, st.integers(0, 5), st.floats(0, 1),
                                        st.sampled_from(["path", "h", "ci", "greedy"])), max_size=3))
@runs_or_refuses
def test_configurations_are_valid_when_built_or_refused(params):
    cfg = from_flat(params)
    assert from_flat(cfg.flat()) == cfg and cfg.key  # a Config built is a valid one


@BAD_SETTINGS
@given(q=st.one_of(q_dicts, junk), readings=st.one_of(st.just({"gain": "h"}), junk),
       runs=_or_junk(st.integers(2, 5)))
@runs_or_refuses
def test_config_sections_given_as_anything(**kw):
    cfg = Config(**kw)
    assert isinstance(cfg.q, QParams) and isinstance(cfg.readings, Readings) and cfg.key


@BAD_SETTINGS
@given(text=st.one_of(maps(max_side=4), junk), t=tasks)
@runs_or_refuses
def test_maps_and_tasks_run_or_refuse(text, t):
    as_task(t, Domain.from_text(text))


@BAD_SETTINGS
@given(goal=tasks, horizon=sizes, readings=st.one_of(st.none(), junk), obs=_or_junk(st.just("position")),
       actions=st.lists(_or_junk(st.integers(0, 3)), max_size=5), seed=_or_junk(st.integers(0, 5)))
@runs_or_refuses
def test_the_environment_runs_or_refuses(goal, horizon, readings, obs, actions, seed):
    env = OfficeEnv(goal=goal, horizon=horizon, readings=readings, obs=obs, domain=WALLED)
    env.reset(seed=seed)
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
