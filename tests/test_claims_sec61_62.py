"""The verdict rules of C5 (prlib.paper.claims.sec61) and C6-C9 (prlib.paper.claims.sec62) on
hand-made results: every part passing, each part failing alone, and the reading
logic (the run's own reading first, the other W_Omega beside it).  Expected
values are derived here from the rules' words, never from the code's output."""
import json

import numpy as np
import pytest

from prlib.paper import config
from prlib.paper.claims import sec61, sec62
from prlib.paper.claims import record
from prlib.paper.experiments.sec61_pi_reuse import Sources
from prlib.paper.experiments.sec62_prq import Checkpoints, PRQRuns
from prlib.paper.experiments.sec6_baselines import Baselines


# ------------------------------------------------------------------ C5
def sources(nu=0.95, H=100, n=10000, counts_nu=None, tweak=None):
    """A Sources whose counts are the formula's expected counts (rounded) for ``counts_nu``
    (default: the same nu as the formula)."""
    def probs(v):
        psi_h = v ** np.arange(H)
        r = psi_h * (1 - psi_h)
        return psi_h, (1 - psi_h) ** 2, r

    past, new, rnd = probs(nu)
    cp, cn, cr = probs(counts_nu or nu)
    counts = np.zeros((H, 4), np.int64)
    counts[:, 1] = np.round(n * (cn + cr / 4))
    counts[:, 2] = counts[:, 3] = np.round(n * cr / 4)
    counts[:, 0] = n - counts[:, 1:].sum(axis=1)
    if tweak:
        tweak(counts)
    return Sources(counts, n, past, new, rnd)


def parts(rec):
    return rec["verdict"], rec["readings"]


def failing(rec, label=None):
    """The parts that fail, under the run's own reading or under ``label``."""
    if label is None:
        return {p["part"] for p in rec["parts"] if p["holds"] is False}
    return {k for k, v in rec["parts_by_reading"][label].items() if v is False}


def by(rec, label):
    return rec["parts_by_reading"][label]


def test_c5_passes_on_the_formula_itself():
    rec = sec61.check(sources())[0]
    assert rec["verdict"] == "reproduced" and rec["readings"] == {"rule": True}
    assert rec["measured"]["max_z"] < 1  # rounding only


def test_c5_fails_when_a_frequency_is_6_sigma_off():
    def off(c):  # step 20 (index 19): move 6 sd of E's count to N
        p = (1 - 0.95 ** 19) ** 2 + 0.95 ** 19 * (1 - 0.95 ** 19) / 4
        k = int(np.ceil(6 * np.sqrt(10000 * p * (1 - p))))
        c[19, 1] -= k
        c[19, 0] += k
    rec = sec61.check(sources(tweak=off))[0]
    assert rec["verdict"] == "partially reproduced"
    assert failing(rec) == {"within 5 σ of the formula"}


def test_c5_a_certain_action_must_be_exact():
    """Step 1 with psi = 1: N has probability 1, so one other action (sd = 0) fails part (a)."""
    def one(c):
        c[0, 0] -= 1
        c[0, 2] += 1
    assert failing(sec61.check(sources(tweak=one))[0]) == {"within 5 σ of the formula"}


def test_c5_fails_when_the_past_policy_does_not_dominate_the_first_steps():
    """nu = 0.9: psi at step 10 is 0.9^9 = 0.39 < 1/2 (the counts are that formula's, so (a) holds,
    and the new policy has all but 0.9^90 of the last steps, so (c) holds)."""
    rec = sec61.check(sources(nu=0.9))[0]
    assert rec["verdict"] == "partially reproduced"
    assert failing(rec) == {"past > 1/2 in the first 10 steps"}


def test_c5_fails_when_the_new_policy_does_not_own_the_last_steps():
    """H = 60: at step 51 the new policy's share is (1 - 0.95^50)^2 = 0.85 < 0.95."""
    rec = sec61.check(sources(H=60))[0]
    assert rec["verdict"] == "partially reproduced"
    assert failing(rec) == {"new ≥ 0.95 in the last 10 steps"}


def test_c5_numbers_are_the_shares_with_their_standard_errors():
    res = sources(n=2000)
    num = sec61.numbers(res)
    c = res.counts[9]
    n = res.runs
    mean = (c[0] - 0.5 * (c[2] + c[3])) / n  # f_N - r/4 with r = 2 (f_S + f_W)
    m2 = (c[0] + 0.25 * (c[2] + c[3])) / n
    se = np.sqrt((m2 - mean ** 2) * n / (n - 1) / n)
    assert num["fig3_past_step10"]["mean"] == pytest.approx(mean) == pytest.approx(res.past[9])
    assert num["fig3_past_step10"]["se"] == pytest.approx(se)
    assert num["fig3_past_step10"]["n"] == n
    assert num["fig3_new_last"]["mean"] == pytest.approx(res.new[-1])


def test_c5_needs_two_episodes():
    with pytest.raises(ValueError, match="res"):
        sec61.check(sources(n=1))


# ------------------------------------------------------------------ C6-C9: hand-made PRQ runs
K, RUNS = 1000, 4  # the end window is the last K/10 = 100 episodes


def prq_runs(early=(0.2, 0.2, 0.2), end=(0.3, 0.3, 0.3), spread=0.0, W=None, P=None):
    """PRQRuns for L1, L2, L3 whose gains are ``early[l]`` over episodes 401-500 and ``end[l]``
    over the last 100 (0.05 elsewhere), run r shifted by spread (r - 1.5); L3's traces W, P."""
    gains = np.full((3, RUNS, K), 0.05)
    shift = spread * (np.arange(RUNS) - 1.5)
    for l in range(3):
        gains[l, :, 400:500] = early[l] + shift[:, None]
        gains[l, :, -100:] = end[l] + shift[:, None]
    Wt = np.full((3, RUNS, K, 5), np.nan)
    Pt = np.full((3, RUNS, K, 5), np.nan)
    if W is not None:
        Wt[2] = W
    if P is not None:
        Pt[2] = P
    return PRQRuns(np.array(["L1", "L2", "L3"]), np.array([[2, 3, 4, 0], [1, 2, 3, 4], [2, 3, 4, 5]]),
                   np.zeros((3, RUNS), np.uint64), gains, np.zeros((3, RUNS, K), np.int32), Wt, Pt)


def scratch(per_run):
    g = np.repeat(np.asarray(per_run, float)[:, None], K, axis=1)
    return Baselines(np.array(["1-greedy"]), g[None])


def fig4(cid, res, scratch=None, label="default"):
    """One claim's record (C6, C7) from Fig. 4's values."""
    return record(cid, sec62.fig4_values(res, scratch, label)[cid])


def fig5(cid, own, flipped, labels=("default", "w_omega=greedy"), checkpoints=None):
    """One claim's record (C8, C9) from Fig. 5's values."""
    return record(cid, sec62.fig5_values(own, flipped, labels, checkpoints)[cid])


def test_c6_passes_and_each_part_fails_alone():
    ok = fig4("C6", prq_runs())
    assert ok["verdict"] == "reproduced" and ok["readings"] == {"default": True}
    for early, end, part in (((0.2, 0.09, 0.2), (0.3, 0.3, 0.3), "L2 > 0.1 by episode 500"),
                             ((0.2, 0.2, 0.1), (0.3, 0.3, 0.3), "L3 > 0.1 by episode 500"),  # not above
                             ((0.2, 0.2, 0.2), (0.3, 0.24, 0.3), "L2 > 0.25 at the end"),
                             ((0.2, 0.2, 0.2), (0.3, 0.3, 0.25), "L3 > 0.25 at the end")):
        rec = fig4("C6", prq_runs(early, end))
        assert rec["verdict"] == "partially reproduced"
        assert failing(rec) == {part} and f"{part}: fails" in rec["evidence"]


def test_c6_ignores_l1_and_reads_only_its_own_reading():
    rec = fig4("C6", prq_runs(early=(0.0, 0.2, 0.2), end=(0.0, 0.3, 0.3)), label="wall=endpoint")
    assert rec["verdict"] == "reproduced" and list(rec["readings"]) == ["wall=endpoint"]


def test_c6_a_mean_on_the_threshold_is_inconclusive():
    """L2's runs at 0.075, 0.095, 0.115, 0.135: the mean 0.105 is within the interval's reach
    of 0.1 with 4 runs (SE 0.013): neither above nor below, inconclusive."""
    rec = fig4("C6", prq_runs(early=(0.2, 0.105, 0.105), spread=0.02))
    assert rec["verdict"] == "inconclusive"
    assert {p["part"]: p["holds"] for p in rec["parts"]}["L2 > 0.1 by episode 500"] == "inconclusive"
    assert rec["measured"]["L2"]["early"]["mean"] == pytest.approx(0.105)


@pytest.mark.parametrize("l1, verdict, like, not_worse", [
    ([0.111, 0.112, 0.110, 0.113], "reproduced", True, True),                     # within the margin
    ([0.30, 0.31, 0.29, 0.30], "reproduced under another reading", False, True),  # far above
    ([0.01, 0.02, 0.00, 0.01], "not reproduced", False, False),                 # far below
])
def test_c7_two_readings_of_like(l1, verdict, like, not_worse):
    g1 = [0.111, 0.112, 0.110, 0.112]
    res = prq_runs()
    res.gains[0] = np.repeat(np.array(l1)[:, None], K, axis=1)
    rec = fig4("C7", res, scratch(g1))
    assert rec["measured"]["diff"] == pytest.approx(np.mean(l1) - np.mean(g1), abs=1e-4)
    assert rec["verdict"] == verdict
    assert rec["readings"] == {"like (TOST)": like, "not worse (non-inferiority)": not_worse}
    assert [p["part"] for p in rec["parts"]] == ["not worse than scratch", "like 1-greedy"]
    assert "no harm" not in json.dumps({k: v for k, v in rec.items() if k != "_data"}, default=str)  # the paper's words (Sec. 7), not a gloss
    if verdict == "reproduced under another reading":
        assert rec["reading"]["kind"] == "a looser rule for the claim's words"


def test_c7_like_is_equivalence_within_the_margin_not_two_standard_errors():
    """L1 = 1-greedy + 0.02 with a tiny spread: far beyond 2 SE (a 2-SE rule would fail it), but
    shown inside ±0.03: like.  + 0.04: shown outside, only "not worse"."""
    g1 = np.array([0.100, 0.101, 0.100, 0.101])
    for d, like in ((0.02, True), (0.04, False)):
        res = prq_runs()
        res.gains[0] = np.repeat((g1 + d)[:, None], K, axis=1)
        assert fig4("C7", res, scratch(g1))["readings"]["like (TOST)"] is like


def c8_W(w234=0.03, w5_final=0.15, omega_500=0.31, late_bump=None):
    """L3's W traces (runs x K x 5) that pass C8: noisy before episode 100 (the rule ignores it)."""
    W = np.zeros((RUNS, K, 5))
    W[:, :100, 1:4] = 0.2  # "after a few episodes": anything before episode 101
    W[:, 100:, 1:4] = w234
    W[:, :, 4] = np.linspace(0.0, w5_final, K)
    W[:, :, 0] = np.linspace(0.0, 0.4, K)
    W[:, 499, 0] = omega_500
    if late_bump:
        W[:, 100:late_bump, 1] = 0.06
    return W


def c9_P(cross=400, locked_runs=0, start=0.2, p5_peak=0.6, others_final=0.0):
    """L3's P traces: all ``start`` in episode 1; until episode ``cross``, P5 = p5_peak above
    P(Π_Ω); then P(Π_Ω) = 1 - 3 others_final; ``locked_runs`` runs keep P5 = 1 instead."""
    P = np.zeros((RUNS, K, 5))
    rest = (1 - p5_peak) / 4
    P[:, :, :] = rest
    P[:, :, 4] = p5_peak
    P[:, cross:, :] = [1 - 3 * others_final, others_final, others_final, others_final, 0.0]
    P[:, 0, :] = start
    for r in range(locked_runs):
        P[r, cross:, :] = [0.0, 0.0, 0.0, 0.0, 1.0]
    return P


def runs_with(W=None, P=None):
    return prq_runs(W=c8_W() if W is None else W, P=c9_P() if P is None else P)


def test_c8_passes_and_each_part_fails_alone():
    good = runs_with()
    assert fig5("C8", good, good)["verdict"] == "reproduced"
    # W₂ at 0.06 over episodes 101-900 of 1000: its settled mean (0.06 * 800 + 0.03 * 100) / 900 > 0.05
    for W, part in ((c8_W(late_bump=900), "W2 < 0.05 after episode 100"),
                    (c8_W(w234=0.06), "W3 < 0.05 after episode 100"),
                    (c8_W(w5_final=0.25), "final W₅ about 0.15"),
                    (c8_W(w5_final=0.09), "final W₅ about 0.15"),
                    (c8_W(omega_500=0.29), "W_Ω > 0.3 at episode 500")):
        bad = runs_with(W=W)
        rec = fig5("C8", bad, bad)
        assert rec["verdict"] == "partially reproduced"
        for lab in ("default", "w_omega=greedy"):
            assert part in failing(rec, lab)
            if part != "W3 < 0.05 after episode 100":
                assert len(failing(rec, lab)) == 1


def test_c8_reading_logic():
    good, bad = runs_with(), runs_with(W=c8_W(omega_500=0.25))
    rec = fig5("C8", bad, good, ("default", "w_omega=greedy"))
    assert rec["verdict"] == "reproduced under another reading"
    assert rec["readings"] == {"default": False, "w_omega=greedy": True}
    assert rec["reading"]["kind"] == "a reading of the model" and rec["reading"]["model"] == {"w_omega": "greedy"}
    assert "holds under w_omega=greedy (a reading of the model)" in rec["evidence"]
    assert fig5("C8", good, bad)["verdict"] == "reproduced"  # the own reading decides first
    assert fig5("C8", bad, bad)["verdict"] == "partially reproduced"


def test_c8_w_omega_as_the_greedy_gain_is_a_looser_rule_for_the_words():
    """Sec. 4.3's W_Omega, the gain of following Pi_Omega greedily, measured on the run's
    own Q at episode 500: above 0.3 while Table 2's running mean is not -> another reading."""
    bad = runs_with(W=c8_W(omega_500=0.25))
    ck = Checkpoints(np.array([100, 500]), np.array([[0.1] * RUNS, [0.35] * RUNS]))
    rec = fig5("C8", bad, bad, checkpoints=[ck, ck])
    assert rec["verdict"] == "reproduced under another reading"
    assert rec["reading"]["kind"] == "a looser rule for the claim's words"
    assert rec["measured"]["default"]["greedy_gain_500"]["mean"] == pytest.approx(0.35)
    assert list(rec["readings"]) == ["default", "default, W_Ω as the greedy gain", "w_omega=greedy"]
    low = Checkpoints(np.array([100, 500]), np.array([[0.1] * RUNS, [0.29] * RUNS]))
    assert fig5("C8", bad, bad, checkpoints=[low, low])["verdict"] == "partially reproduced"
    # the other parts still count under the greedy-gain reading
    worse = runs_with(W=c8_W(omega_500=0.25, w5_final=0.3))
    assert fig5("C8", worse, worse, checkpoints=[ck, ck])["verdict"] == "partially reproduced"


def test_omega_largest_from():
    P = np.full((10, 3), [0.2, 0.5, 0.3])
    P[4:] = [0.6, 0.3, 0.1]
    assert sec62.omega_largest_from(P) == 5  # index 3 the last not on top: episode 5 on
    P[7] = [0.3, 0.4, 0.3]
    assert sec62.omega_largest_from(P) == 9
    assert sec62.omega_largest_from(np.full((5, 3), [0.5, 0.2, 0.3])) == 1


def test_c9_passes_and_each_part_fails_alone():
    """Each part fails alone, except (c): P sums to 1, so a past policy at 0.01 or more leaves
    P(Π_Ω) at 0.99 or less and (e) fails with it."""
    good = runs_with()
    rec = fig5("C9", good, good)
    assert rec["verdict"] == "reproduced"
    assert rec["measured"]["default"]["omega_from_median"] == 401
    for P, part in ((c9_P(start=0.25), "all 0.2 in episode 1"),
                    (c9_P(p5_peak=0.29), "P(Π₅) peaks ≥ 0.3"),
                    (c9_P(cross=700), "P(Π_Ω) largest from an episode in [200, 600]"),
                    (c9_P(cross=150), "P(Π_Ω) largest from an episode in [200, 600]")):
        bad = runs_with(P=P)
        assert failing(fig5("C9", bad, bad), "default") == {part}, part
    assert failing(fig5("C9", *[runs_with(P=c9_P(others_final=0.01))] * 2), "default") == {
        "final P(Π₂,₃,₄) < 0.01", "final P(Π_Ω) > 0.99"}


def test_c9_one_locked_out_run_of_four_is_inconclusive_and_counted():
    """Three runs end at P(Π_Ω) = 1, one at 0: the mean 0.75 with 4 runs has an interval
    that reaches above 0.99 (one-sided test not significant either way)."""
    bad = runs_with(P=c9_P(locked_runs=1))
    good = runs_with()
    rec = fig5("C9", bad, good, ("default", "w_omega=greedy"))
    assert rec["verdict"] == "reproduced under another reading"
    assert by(rec, "default")["final P(Π_Ω) > 0.99"] == "inconclusive"
    m = rec["measured"]["default"]
    assert m["P_omega_final"]["mean"] == pytest.approx(0.75) and m["runs_P_omega_final_above_0.99"] == 3


def test_labels_come_from_the_configuration():
    assert sec62.labels(config.Config()) == ("default", "w_omega=greedy")
    cfg = config.Config().with_readings(w_omega="greedy", wall="endpoint")
    assert sec62.labels(cfg) == ("wall=endpoint+w_omega=greedy", "wall=endpoint")
    recs = sec62.check_fig5(runs_with(), runs_with(), cfg)
    assert [list(r["readings"]) for r in recs] == [list(sec62.labels(cfg))] * 2


def test_numbers_are_means_and_standard_errors_over_runs():
    res = runs_with()
    res.gains[1, :, 400:500] = np.array([0.1, 0.2, 0.3, 0.4])[:, None]
    num = sec62.numbers(res)
    assert set(num) == {"fig4_500_L1", "fig4_500_L2", "fig4_500_L3", "fig4_end_L1", "fig4_end_L2",
                        "fig4_end_L3", "fig5_end_W5", "fig5_end_P_omega", "fig5_omega_from"}
    assert num["fig4_500_L2"]["mean"] == pytest.approx(0.25)
    assert num["fig4_500_L2"]["se"] == pytest.approx(np.std([0.1, 0.2, 0.3, 0.4], ddof=1) / 2)
    assert num["fig4_end_L3"] == {"mean": pytest.approx(0.3), "se": pytest.approx(0.0), "n": RUNS}
    assert num["fig5_end_W5"]["mean"] == pytest.approx(0.15)
    _, P = res.traces("L3")
    assert num["fig5_end_P_omega"]["mean"] == pytest.approx(P[:, -1, 0].mean())
    assert num["fig5_omega_from"]["mean"] == pytest.approx(np.mean([sec62.omega_largest_from(p) for p in P]))


def test_check_needs_two_runs():
    res = runs_with()
    one = PRQRuns(res.libraries, res.members, res.seeds[:, :1], res.gains[:, :1], res.chosen[:, :1],
                  res.W_trace[:, :1], res.P_trace[:, :1])
    with pytest.raises(ValueError, match="res"):
        sec62.check_fig4(one, scratch([0.1]), config.Config())
