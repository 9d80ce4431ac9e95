"""Every claim of the paper (C1-C15) and every finding of ours (B1-B9, R1), defined once,
as data: :data:`TABLE`.

A claim's entry gives its id, section and figure; ``words``, the paper's exact words;
``quantity``, what is measured, in plain words; ``paper``, the paper's value as the
paper states it (nothing the paper does not say); ``statement``, the claim in one line
as the records show it; ``parts``, each part's name (``{δ}``-style names stand for one
part per value), the words it tests, its test and what it reads; ``readings``, the other
readings and looser rules it may be judged under, each ``of the model`` (a field of
:class:`prlib.settings.Readings`) or ``of the claim's words``; ``rule``, the rule in
words, and ``constants``, its thresholds, margins and bands.  ``rule`` and ``constants``
are what docs/rules.lock hashes (:func:`prlib.paper.claims.docs.rule_hash`); the section
modules read their thresholds from here (:func:`constant`), and docs/claims.md is
written from this table (:mod:`prlib.paper.claims.docs`).  ``judge`` (from :data:`JUDGE`)
is how the one judge of :mod:`prlib.paper.claims.rules` builds the claim's parts from its
section's values, under which readings, and its record's ``measured`` and ``ours``.

A finding's entry gives its id, the function that records it (``measure``), section,
figure, statement and notebook.
"""
from __future__ import annotations

#: The kinds of another reading (docs/claims.md, "reproduced under another reading").
OF_THE_MODEL, OF_THE_WORDS = "of the model", "of the claim's words"

#: The tests a part may have (prlib.paper.claims.rules).
TESTS = ("one-sided", "equivalence", "non-superiority", "non-inferiority", "band", "median band",
         "ratio", "exact")


def _part(part: str, words: str, test: str, reads: str, bound: str) -> dict:
    if test not in TESTS:
        raise ValueError(f"test: must be one of {', '.join(TESTS)}, got {test!r}")
    return {"part": part, "words": words, "test": test, "reads": reads, "bound": bound}


def _reading(label: str, kind: str, rule: str) -> dict:
    if kind not in (OF_THE_MODEL, OF_THE_WORDS):
        raise ValueError(f"kind: must be {OF_THE_MODEL!r} or {OF_THE_WORDS!r}, got {kind!r}")
    return {"label": label, "kind": kind, "rule": rule}


#: The rules in words (what docs/rules.lock hashes with the constants).
RULE = {
    "C1": (
        'C1 "almost 0": random\'s mean gain over the whole run and over the end are each\n'
        'below 0.03 (one-sided t-tests at 5 %; shown above 0.03 fails, else inconclusive).'
    ),
    "C2": (
        'C2 "slow increment, achieving values of almost 0.1": (a) the 95 % interval of\n'
        "1-greedy's end mean lies in [0.07, 0.12] (outside it fails, across an edge is\n"
        'inconclusive); (b) the end mean is above the start mean (one-sided Welch t-test).'
    ),
    "C3": (
        'C3 "does not offer significant improvements" (Fig. 2 draws Boltzmann on 1-greedy\'s\n'
        'curve): Boltzmann − 1-greedy lies within ±0.03 (:data:`~prlib.claims.rules.EQ_MARGIN`)\n'
        'at the end and over the whole run, each by two one-sided Welch tests (TOST, 5 %).  A\n'
        'looser rule for the words, "no improvement" alone: Boltzmann − 1-greedy is below +0.03\n'
        '(one-sided Welch test), at the end and over the whole run.'
    ),
    "C4": (
        'C4 "the highest average gain at the end of the learning": epsilon-greedy\'s end mean\n'
        "is above each other strategy's (one-sided Welch t-tests at 5 %, each must hold).  A\n"
        'looser rule for the words, "highest" as the point estimate only, drops the tests.'
    ),
    "C5": (
        'C5 "in the initial steps of each episode, the past policy is exploited … in the final\n'
        'steps of the episode, only the new policy is exploited", in three parts:\n'
        '(a) the kernel is the formula: every measured action frequency at every step lies within\n'
        '5 binomial standard deviations of the probability Eq. 2 with epsilon = 1 - psi_h gives\n'
        'it; (b) the measured past-policy share is above 1/2 (more than the new policy and random\n'
        'together) at each of the first 10 steps; (c) the measured new-policy share is at least\n'
        '0.95 at each of the last 10 steps.  Each part is exact (a measurement of many one-step\n'
        'episodes, not a mean over runs): it holds or fails.'
    ),
    "C6": (
        'C6 "when reusing Π₁ and Π₅, the average gain is greater than 0.1 in only 500\n'
        'iterations, and more than 0.25 at the end": for L2 (which holds Π₁) and L3 (which holds\n'
        "Π₅), each run's mean gain over episodes 401-500 is above 0.1 and over the last K/10\n"
        'episodes above 0.25 (one-sided t-tests at 5 % over the runs; four parts).  Judged under\n'
        "the run's own reading only (upsilon = 0.95 of Sec. 6.1): Fig. 4's sensitivity panel\n"
        'with upsilon = ``nu_alt`` is shown beside it, and is not a reading of this claim.'
    ),
    "C7": (
        'C7 "when no similar policy is available, the learning curve is similar to the\n'
        'results obtained when learning from scratch with the 1-greedy strategy … reusing the\n'
        'past policies is not useful, so it follows the best strategy available": with each\n'
        "run's mean gain over all K episodes, L1 minus 1-greedy from scratch (Fig. 2's runs)\n"
        '(a) is above −0.03 (Sec. 7: "the algorithm does not perform worse than when learning\n'
        'from scratch"; one-sided Welch test) and (b) lies within ±0.03\n'
        '(:data:`~prlib.claims.rules.EQ_MARGIN`; "similar", TOST at 5 %).  A looser rule for the\n'
        'words: (a) alone, Sec. 7\'s "does not perform worse".'
    ),
    "C8": (
        'C8 "after a few episodes, W₂, W₃ and W₄ stabilize below 0.05. However, W₅ increases up\n'
        'to 0.15 … W_Ω … achieving a value higher than 0.3 by iteration 500" (L3; one value per\n'
        "run): (a-c) each of W₂, W₃, W₄, as each run's mean over the episodes after the first 100,\n"
        'is below 0.05 (one-sided t-tests); (d) the 95 % interval of the final W₅ lies in [0.10,\n'
        '0.20]; (e) W_Ω at episode 500 is above 0.3 (one-sided t-test).  Three readings of W_Ω:\n'
        "the run's own W_0 trace (Table 2's running mean by default); a looser rule for the\n"
        'words, W_Ω as Sec. 4.3 defines it, the gain of following Π_Ω greedily, measured on the\n'
        'same run by the greedy evaluation of its Q at episode 500 (``checkpoints[0]``; part (e)\n'
        'then reads that gain); and a reading of the model, the PRQ run under the other W_Ω\n'
        '(``flipped``), with its own W_0 in Eq. 4 and in (e).'
    ),
    "C9": (
        'C9 "all the past policies have the same probability of being chosen (0.2) … the\n'
        'probability of Π₅ grows. For the other past policies, the probability decreases down to\n'
        "0 … after 400 iterations, [Pi_Omega's is] bigger than the rest … it achieves the value of\n"
        '1" (L3; one value per run): (a) every P is 0.2 in episode 1 in every run (exact); (b)\n'
        "each run's peak P(Π₅) is above 0.3 (one-sided t-test); (c) each run's largest final P of\n"
        'Π₂, Π₃, Π₄ is below 0.01 (one-sided); (d) the episode from which P(Π_Ω) stays the\n'
        'largest, its median over runs, has a 95 % bootstrap interval inside [200, 600]; (e) the\n'
        'final P(Π_Ω) is above 0.99 (one-sided).  Judged under both readings of W_Omega (a\n'
        'reading of the model), as C8.'
    ),
    "C10": (
        'C10 "only 1 policy", "around 14", "increases", "almost all": (a) with δ = 0 every\n'
        'execution ends with exactly one policy (exact); (b) with δ = 0.25 the 95 % interval of\n'
        'the mean final library size lies in [11, 17] (14 ± 3, next to the 15 rooms); (c) the\n'
        'mean final size rises with each step of δ (one-sided Welch t-tests, each must hold);\n'
        '(d) with δ = 1 it is at least 90 % of the tasks (45 of 50; one-sided t-test).'
    ),
    "C11": (
        'C11 "for most of the rooms, one and only one core-policy" (δ = 0.25): the mean over\n'
        'executions of the number of rooms holding the goal of exactly one policy of the final\n'
        'library is above half the rooms (7.5 of 15; one-sided t-test at 5 %).  The shown\n'
        "execution's counts are reported beside it."
    ),
    "C12": (
        'C12 "increases up to more than 0.2", "no significant differences", "stays low, around\n'
        '0.16": (a) for each δ in {0.25, 0.5, 0.75, 1} the end mean is above 0.2 (one-sided\n'
        't-tests) and (b) above the start mean (one-sided Welch t-tests); (c) each of the 6 pairs\n'
        'of these four end means differs by less than ±0.03 (:data:`~prlib.claims.rules.EQ_MARGIN`;\n'
        'TOST at 5 %, each must hold; a pair fails it only when shown beyond the margin at\n'
        "5 % / 6, Bonferroni over the pairs); (d) the 95 % interval of δ = 0's end mean lies in [0.13,\n"
        '0.19].'
    ),
    "C13": (
        'C13 "around 0.12 for all the strategies", "an increment of almost a 100 %", δ = 0\n'
        '"also obtains improved results": (a) the 95 % interval of each from-scratch strategy\'s\n'
        'mean gain per task (over all 50 tasks: their order does not matter) lies in [0.09,\n'
        "0.15]; (b) PLPR's level, the end mean averaged over δ in {0.25, 0.5, 0.75, 1}, is at\n"
        "least 1.7 times each strategy's (the 95 % bootstrap interval of the ratio of means above\n"
        "1.7 holds, below fails); (c) δ = 0's end mean is above each strategy's (one-sided Welch\n"
        't-tests).  Two rules for "all the strategies", each under every reading of the run: the\n'
        "four of Fig. 9(b) (first), or, a looser rule for the words, all but random (Fig. 2's\n"
        'random stays at almost 0, claim C1, so "all at 0.12" cannot include it).'
    ),
    "C14": (
        'C14 (Theorems 1-2), PLPR builds a delta-Basis-Library.  At each delta:\n'
        '\n'
        '* premise (i), PRQ-Learning "properly executed with confidence 1": in every\n'
        '  PRQ-Learning execution of PLPR (positions 1 .. of every execution), eta >= 0.95\n'
        "  and the learned policy's gain W_Pi >= 0.95 W* (Definition 10; an eta not\n"
        '  measurable fails);\n'
        '* premise (ii), the reuse distance symmetric, in the form the proof uses (delta-\n'
        '  similarity is a symmetric relation): at most 5 % of the task pairs similar in at\n'
        '  least one direction are similar in one direction only, a direction counting as\n'
        '  similar, or as not similar, only beyond z standard errors of its reuse gain;\n'
        '* (iii), infinitely many tasks, can never hold in a finite run: reported only, as\n'
        '  the policies added over the last 10 tasks;\n'
        "* the result: every execution's final library is a delta-Basis-Library\n"
        '  (Definition 8 on the tasks and the held-out tasks, each library policy taken as\n'
        "  its task's optimal policy; violations beyond z standard errors).\n"
        '\n'
        'If (i) and (ii) hold at some delta: "reproduced" if the result holds at every such\n'
        'delta, else "not reproduced".  If they hold at no delta: "premises not met", the\n'
        "evidence giving, at every delta, each premise's measured value beside its threshold\n"
        "(share of properly executed executions, share of one-way pairs) and the result's\n"
        "(share of executions whose library is a delta-Basis-Library).  Theorem 2's level\n"
        '2 eta delta (eta the minimum over executions, or their median) is reported only.'
    ),
    "C15": (
        'C15 (Theorem 3, Eq. 8), W_Omega > eta delta W*_Omega on a new task.  On each held-out\n'
        "task PRQ-Learning reuses every execution's final library; W_Omega is the average gain of\n"
        "its K episodes and eta that run's own Eq. 7 confidence (a run whose eta is not\n"
        'measurable fails).  At each delta:\n'
        '\n'
        '* the premise: the libraries reused are delta-Basis-Libraries, in every execution\n'
        "  (C14's result), and every held-out run is properly executed with its own confidence\n"
        '  eta (Definition 10: eta enters the bound, and the learned policy must be optimal:\n'
        '  W_Pi >= 0.95 W*, as in C14);\n'
        '* the bound holds if W_Omega > eta delta W* in at least 95 % of the held-out runs.\n'
        '\n'
        'If the premise holds at some delta: "reproduced" if the bound holds at every such\n'
        'delta, else "not reproduced".  If it holds at no delta: "premises not met", the\n'
        'evidence saying at which deltas Eq. 8 held anyway and at which it failed.  Reported\n'
        'only: the strongest form, eta = 1 (W_Omega > delta W*), and the share of runs with\n'
        'eta < 0.5, whose bound is under half of delta W* and nearly free to pass.'
    ),
}

#: What "start" and "end" mean in the parts' words: the first and last K / 10 episodes
#: (200 of K = 2000; Sec. 6), or of Fig. 9 the first and last 10 of the 50 tasks.
_E = "each run's mean gain over the last K/10 episodes"
#: The deltas whose curves Sec. 6.3 groups ("δ = 0.25, 0.50, 0.75 and 1").
_HIGH = (0.25, 0.5, 0.75, 1.0)

TABLE = {
    "C1": {
        "section": "Sec. 6", "figure": "Fig. 2", "notebook": "01_domain_and_baselines", "module": "sec6",
        "words": "When acting randomly, the average gain in learning is almost 0",
        "quantity": "random exploration's mean gain per episode (Eq. 1), over the whole run and at the end",
        "paper": "almost 0",
        "statement": "Acting randomly, the average gain stays almost 0.",
        "parts": [_part("whole run < 0.03", "almost 0", "one-sided", "each run's mean gain over all K episodes", "< 0.03"),
                  _part("end < 0.03", "almost 0", "one-sided", _E, "< 0.03")],
        "readings": [],
        "constants": {"C1_MAX": 0.03},
    },
    "C2": {
        "section": "Sec. 6", "figure": "Fig. 2", "notebook": "01_domain_and_baselines", "module": "sec6",
        "words": "when a greedy behavior is introduced, (strategy 1-greedy), the curve shows a slow "
                 "increment, achieving values of almost 0.1",
        "quantity": "1-greedy's mean gain per episode at the end, and its rise from the start",
        "paper": "almost 0.1",
        "statement": "Fully greedy (1-greedy) rises slowly, to almost 0.1.",
        "parts": [_part("end almost 0.1", "achieving values of almost 0.1", "band", _E, "[0.07, 0.12]"),
                  _part("rises", "a slow increment", "one-sided", "end minus start (first K/10 episodes)", "> 0")],
        "readings": [],
        "constants": {"C2_BAND": (0.07, 0.12)},
    },
    "C3": {
        "section": "Sec. 6", "figure": "Fig. 2", "notebook": "01_domain_and_baselines", "module": "sec6",
        "words": "The curve obtained by the Boltzmann strategy does not offer significant improvements",
        "quantity": "Boltzmann's mean gain minus 1-greedy's, at the end and over the whole run",
        "paper": "no significant improvement over 1-greedy",
        "statement": "Boltzmann offers no significant improvement (over 1-greedy).",
        "parts": [_part("≈ at the end", "does not offer significant improvements", "equivalence",
                        "Boltzmann − 1-greedy, end", "±0.03"),
                  _part("≈ over the run", "does not offer significant improvements", "equivalence",
                        "Boltzmann − 1-greedy, whole run", "±0.03")],
        "readings": [_reading("no improvement (non-superiority)", OF_THE_WORDS,
                              "Boltzmann − 1-greedy below +0.03 (one-sided), at the end and over the run")],
        "constants": {"EQ_MARGIN": 0.03},
    },
    "C4": {
        "section": "Sec. 6", "figure": "Fig. 2", "notebook": "01_domain_and_baselines", "module": "sec6",
        "words": "The ϵ-greedy strategy … corresponds to the highest average gain at the end of the learning",
        "quantity": "each strategy's mean gain per episode at the end",
        "paper": "ε-greedy highest",
        "statement": "ε-greedy gives the highest average gain at the end of learning.",
        "parts": [_part("above each other", "the highest average gain", "one-sided",
                        "ε-greedy's end mean minus each other strategy's (each must hold)", "> 0")],
        "readings": [_reading("highest (point estimate)", OF_THE_WORDS, "the highest end mean, with no test")],
        "constants": {},
    },
    "C5": {
        "section": "Sec. 6.1", "figure": "Fig. 3", "notebook": "02_pi_reuse", "module": "sec61",
        "words": "in the initial steps of each episode, the past policy is exploited … In the final steps "
                 "of the episode, only the new policy is exploited",
        "quantity": "who chooses the action at each step of a π-reuse episode (H = 100, ψ = 1, υ = 0.95)",
        "paper": "past policy first, new policy last",
        "statement": "With H = 100, ψ = 1, υ = 0.95 the past policy dominates the first steps of an episode, "
                     "and only the new policy is exploited in the last ones.",
        "parts": [_part("within 5 σ of the formula", "(Eq. 2)", "exact", "every measured action frequency", "≤ 5 σ"),
                  _part("past > 1/2 in the first 10 steps", "the past policy is exploited", "exact",
                        "the past policy's share at each of the first 10 steps", "> 1/2"),
                  _part("new ≥ 0.95 in the last 10 steps", "only the new policy is exploited", "exact",
                        "the new policy's share at each of the last 10 steps", "≥ 0.95")],
        "readings": [],
        "constants": {"C5_STEPS": 10, "C5_Z": 5.0, "C5_ONLY_NEW": 0.95},
    },
    "C6": {
        "section": "Sec. 6.2", "figure": "Fig. 4", "notebook": "03_reuse_gain_prq", "module": "sec62",
        "words": "when reusing Π_1 and Π_5, the average gain is greater than 0.1 in only 500 iterations, "
                 "and more than 0.25 at the end of the episode",
        "quantity": "PRQ-Learning's mean gain per episode reusing L2 (holds Π₁) and L3 (holds Π₅), "
                    "in episodes 401-500 and at the end",
        "paper": "> 0.1 by episode 500, > 0.25 at the end",
        "statement": "With a very similar policy in the library (L2 with Π₁, L3 with Π₅), the average gain "
                     "exceeds 0.1 within 500 episodes and 0.25 at the end.",
        "parts": [_part("{L} > 0.1 by episode 500", "greater than 0.1 in only 500 iterations", "one-sided",
                        "each run's mean gain over episodes 401-500, L2 and L3", "> 0.1"),
                  _part("{L} > 0.25 at the end", "more than 0.25 at the end", "one-sided", _E + ", L2 and L3", "> 0.25")],
        "readings": [],
        "constants": {"FIG4_EARLY": (400, 500), "C6_EARLY": 0.1, "C6_END": 0.25},
    },
    "C7": {
        "section": "Sec. 6.2", "figure": "Fig. 4", "notebook": "03_reuse_gain_prq", "module": "sec62",
        "words": "when no similar policy is available, the learning curve is similar to the results "
                 "obtained when learning from scratch with the 1-greedy strategy (Sec. 6.2); when the "
                 "library does not include any similar policy, the algorithm does not perform worse "
                 "than when learning from scratch (Sec. 7)",
        "quantity": "PRQ-Learning's mean gain per episode reusing L1 minus 1-greedy's from scratch, whole run",
        "paper": "L1 similar to 1-greedy",
        "statement": "With no similar policy (L1 = {Π₂, Π₃, Π₄}) the curve is like learning from scratch "
                     "with 1-greedy (Sec. 6.2), and not worse than it (Sec. 7).",
        "parts": [_part("not worse than scratch", "does not perform worse than when learning from scratch",
                        "non-inferiority", "L1 − 1-greedy, whole run", "> −0.03"),
                  _part("like 1-greedy", "similar to … learning from scratch with the 1-greedy strategy",
                        "equivalence", "L1 − 1-greedy, whole run", "±0.03")],
        "readings": [_reading("not worse (non-inferiority)", OF_THE_WORDS,
                              "Sec. 7's \"does not perform worse\" alone: L1 not below 1-greedy by 0.03 or more")],
        "constants": {"EQ_MARGIN": 0.03},
    },
    "C8": {
        "section": "Sec. 6.2", "figure": "Fig. 5", "notebook": "03_reuse_gain_prq", "module": "sec62",
        "words": "After a few episodes, W_2, W_3 and W_4 stabilize below 0.05. However, W_5 increases up "
                 "to 0.15 … W_Ω … achieving a value higher than 0.3 by iteration 500",
        "quantity": "the reuse gains W₂ … W₅ and W_Ω of PRQ-Learning reusing L3",
        "paper": "W₂, W₃, W₄ below 0.05; W₅ up to 0.15; W_Ω above 0.3 by episode 500",
        "statement": "Reusing L3: W₂, W₃, W₄ settle below 0.05 while W₅ rises to about 0.15; W_Ω passes "
                     "0.3 by episode 500.",
        "parts": [_part("W{i} < 0.05 after episode 100", "stabilize below 0.05", "one-sided",
                        "each run's mean W₂, W₃, W₄ over the episodes after 100", "< 0.05"),
                  _part("final W₅ about 0.15", "increases up to 0.15", "band", "each run's final W₅", "[0.10, 0.20]"),
                  _part("W_Ω > 0.3 at episode 500", "higher than 0.3 by iteration 500", "one-sided",
                        "each run's W_Ω at episode 500", "> 0.3")],
        "readings": [_reading("W_Ω as the greedy gain", OF_THE_WORDS,
                              "W_Ω read as Sec. 4.3's gain of following Π_Ω greedily, at episode 500"),
                     _reading("w_omega flipped", OF_THE_MODEL, "the PRQ run under the other W_Ω of Eq. 4")],
        "constants": {"C8_SETTLED": 100, "C8_LOW": 0.05, "C8_W5": (0.1, 0.2), "C8_OMEGA": 0.3},
    },
    "C9": {
        "section": "Sec. 6.2", "figure": "Fig. 5", "notebook": "03_reuse_gain_prq", "module": "sec62",
        "words": "all the past policies have the same probability of being chosen (0.2) … the probability "
                 "of Π_5 grows. For the other past policies, the probability decreases down to 0 … after "
                 "400 iterations, its bigger than the rest … it achieves the value of 1",
        "quantity": "the probabilities P(Πᵢ) of Eq. 4 while reusing L3",
        "paper": "all 0.2 first; P(Π₅) grows; the others to 0; P(Π_Ω) largest after 400 iterations, then 1",
        "statement": "P(Πᵢ) all start at 0.2; P(Π₅) grows, the other past policies go to 0; P(Π_Ω) is the "
                     "largest after about 400 episodes and then reaches 1.",
        "parts": [_part("all 0.2 in episode 1", "the same probability … (0.2)", "exact", "every P in episode 1", "= 0.2"),
                  _part("P(Π₅) peaks ≥ 0.3", "the probability of Π_5 grows", "one-sided", "each run's peak P(Π₅)", "> 0.3"),
                  _part("final P(Π₂,₃,₄) < 0.01", "decreases down to 0", "one-sided",
                        "each run's largest final P of Π₂, Π₃, Π₄", "< 0.01"),
                  _part("P(Π_Ω) largest from an episode in [200, 600]", "after 400 iterations, its bigger than the rest",
                        "median band", "the episode from which P(Π_Ω) stays the largest (median over runs)", "[200, 600]"),
                  _part("final P(Π_Ω) > 0.99", "it achieves the value of 1", "one-sided", "each run's final P(Π_Ω)", "> 0.99")],
        "readings": [_reading("w_omega flipped", OF_THE_MODEL, "the PRQ run under the other W_Ω of Eq. 4")],
        "constants": {"C9_P5": 0.3, "C9_ZERO": 0.01, "C9_CROSS": (200, 600), "C9_ONE": 0.99},
    },
    "C10": {
        "section": "Sec. 6.3", "figure": "Fig. 7", "notebook": "04_plpr_structure", "module": "sec63",
        "words": "when δ=0, only 1 policy is stored. When δ=0.25, the number of core-policies is around 14 … "
                 "While increasing δ, the number of core-policies increases and when δ=1, almost all the "
                 "learned policies are stored",
        "quantity": "the final size of PLPR's library (core-policies kept of the 50 tasks) per δ",
        "paper": "1, around 14, growing, almost all",
        "statement": "δ = 0 keeps one policy; δ = 0.25 keeps about 14 core-policies (the domain has 15 rooms); "
                     "the library grows with δ; δ = 1 keeps almost all the learned policies.",
        "parts": [_part("δ = 0: one policy in every execution", "only 1 policy is stored", "exact",
                        "δ = 0's final size in each execution", "= 1"),
                  _part("δ = 0.25: about 14", "around 14", "band", "δ = 0.25's final size", "[11, 17]"),
                  _part("grows with δ", "the number of core-policies increases", "one-sided",
                        "the mean final size at each step of δ minus the step before (each must hold)", "> 0"),
                  _part("δ = 1: almost all", "almost all the learned policies are stored", "one-sided",
                        "δ = 1's final size", "> 45 (90 % of the 50 tasks)")],
        "readings": [_reading("w_omega flipped", OF_THE_MODEL, "PLPR run under the other W_Ω of Eq. 4"),
                     _reading("nu_sec63=0.05", OF_THE_MODEL, "PLPR run with υ = 0.05 (Sec. 6.3's other υ)")],
        "constants": {"C10_ABOUT_14": (11, 17), "C10_ALMOST_ALL": 0.9},
    },
    "C11": {
        "section": "Sec. 6.3", "figure": "Fig. 8", "notebook": "04_plpr_structure", "module": "sec63",
        "words": "for most of the rooms, one and only one core-policy has been learned",
        "quantity": "the rooms (of 15) holding exactly one core-policy at δ = 0.25",
        "paper": "most of the 15 rooms: one",
        "statement": "With δ = 0.25, most rooms hold one and only one core-policy.",
        "parts": [_part("most rooms: exactly one", "for most of the rooms, one and only one", "one-sided",
                        "each execution's rooms holding exactly one core-policy", "> 7.5")],
        "readings": [_reading("w_omega flipped", OF_THE_MODEL, "PLPR run under the other W_Ω of Eq. 4"),
                     _reading("nu_sec63=0.05", OF_THE_MODEL, "PLPR run with υ = 0.05")],
        "constants": {"C11_MOST": 0.5},
    },
    "C12": {
        "section": "Sec. 6.3", "figure": "Fig. 9a", "notebook": "04_plpr_structure", "module": "sec63",
        "words": "In most of the cases, δ = 0.25, 0.50, 0.75 and 1, the average gain increases up to more "
                 "than 0.2, and no significant differences exist between them. Only in the case of δ=0, "
                 "the average gain stays low, around 0.16",
        "quantity": "PLPR's mean gain per task over the last 10 of the 50 tasks, per δ",
        "paper": "δ ≥ 0.25: more than 0.2, no significant differences; δ = 0: around 0.16",
        "statement": "For δ ∈ {0.25, 0.5, 0.75, 1} the average gain rises above 0.2, with no significant "
                     "differences among them; δ = 0 stays around 0.16.",
        "parts": [_part("δ ≥ 0.25: end > 0.2", "increases up to more than 0.2", "one-sided",
                        "each execution's end mean, each δ ≥ 0.25", "> 0.2"),
                  _part("δ ≥ 0.25: increases", "increases", "one-sided", "end minus start (first 10 tasks), each δ ≥ 0.25", "> 0"),
                  _part("no significant differences", "no significant differences exist between them", "equivalence",
                        "each of the 6 pairs of the four end means", "±0.03"),
                  _part("δ = 0: around 0.16", "stays low, around 0.16", "band", "δ = 0's end mean", "[0.13, 0.19]")],
        "readings": [_reading("w_omega flipped", OF_THE_MODEL, "PLPR run under the other W_Ω of Eq. 4"),
                     _reading("nu_sec63=0.05", OF_THE_MODEL, "PLPR run with υ = 0.05")],
        "constants": {"C12_ABOVE": 0.2, "EQ_MARGIN": 0.03, "C12_PAIRS": 6, "C12_AROUND_016": (0.13, 0.19),
                      "FIG9_WINDOW": 10},
    },
    "C13": {
        "section": "Sec. 6.3", "figure": "Fig. 9b", "notebook": "04_plpr_structure", "module": "sec63",
        "words": "The average gain obtained while new policies are learned stabilizes around 0.12 for all the "
                 "strategies … an increment of almost a 100% … when δ=0 … it also obtains improved results "
                 "over learning from scratch",
        "quantity": "the mean gain per task learning the 50 tasks from scratch, per strategy, against PLPR's",
        "paper": "around 0.12 for all the strategies; PLPR almost 100 % more; δ = 0 better too",
        "statement": "Learning the 50 tasks from scratch, every strategy stabilises around 0.12: PLPR nearly "
                     "doubles it, and even δ = 0 beats it.",
        "parts": [_part("scratch in [0.09, 0.15]", "around 0.12 for all the strategies", "band",
                        "each strategy's mean gain per task, from scratch (each must hold)", "[0.09, 0.15]"),
                  _part("PLPR ≥ 1.7 × each", "an increment of almost a 100 %", "ratio",
                        "PLPR's level (end mean over δ ≥ 0.25) over each strategy's", "≥ 1.7"),
                  _part("δ = 0 beats each", "it also obtains improved results over learning from scratch",
                        "one-sided", "δ = 0's end mean minus each strategy's", "> 0")],
        "readings": [_reading("without random", OF_THE_WORDS,
                              "\"all the strategies\" as all but random (Fig. 2's random stays at almost 0)"),
                     _reading("w_omega flipped", OF_THE_MODEL, "PLPR run under the other W_Ω of Eq. 4"),
                     _reading("nu_sec63=0.05", OF_THE_MODEL, "PLPR run with υ = 0.05")],
        "constants": {"C13_AROUND_012": (0.09, 0.15), "C13_NEARLY_DOUBLE": 1.7, "HIGH": _HIGH,
                      "C13_SETS": ("all strategies", "without random")},
    },
    "C14": {
        "section": "Sec. 5.2", "figure": "Thm. 1–2", "notebook": "05_theory_bounds", "module": "sec52",
        "words": "The PLPR algorithm builds a δ-Basis-Library of a domain D for a task distribution T if "
                 "(i) the PRQ-Learning algorithm is Properly Executed with a confidence of 1; (ii) the "
                 "Reuse Distance is symmetric; and (iii) the PLPR algorithm is executed infinite times",
        "quantity": "each premise of Theorems 1-2 and the theorem's conclusion, per δ, measured",
        "paper": "a δ-Basis-Library",
        "statement": "PLPR builds a δ-Basis-Library when PRQ-Learning is properly executed and the reuse "
                     "distance is symmetric (check each condition, and the result, empirically).",
        "parts": [_part("δ = {δ}: (i) properly executed", "Properly Executed with a confidence of 1", "exact",
                        "every PRQ-Learning run of every execution", "all"),
                  _part("δ = {δ}: (ii) symmetric", "the Reuse Distance is symmetric", "exact",
                        "the share of one-way similar pairs", "≤ 5 %"),
                  _part("δ = {δ}: δ-Basis-Library", "builds a δ-Basis-Library", "exact",
                        "every execution's final library", "all")],
        "readings": [],
        "constants": {"THEORY_TOL": 0.05, "LAST": 10},
    },
    "C15": {
        "section": "Sec. 5.2", "figure": "Thm. 3", "notebook": "05_theory_bounds", "module": "sec52",
        "words": "The average gain obtained, say W_Ω, when learning a new policy Π_Ω to solve the task Ω by "
                 "properly executing the PRQ-Learning algorithm over Ω reusing L with a confidence factor of "
                 "η is at least ηδ times the optimal gain for such a task",
        "quantity": "W_Ω on held-out tasks reusing PLPR's library, against η δ W*_Ω (Eq. 8), per δ",
        "paper": "W_Ω > η δ W*_Ω",
        "statement": "Reusing a δ-Basis-Library, the gain on a new task is above η δ W*_Ω.",
        "parts": [_part("δ = {δ}: premise", "Given a δ-Basis-Library … properly executing", "exact",
                        "every reused library and every held-out run", "all"),
                  _part("δ = {δ}: Eq. 8", "at least ηδ times the optimal gain", "exact",
                        "the share of held-out runs with W_Ω > ηδW*", "≥ 95 %")],
        "readings": [],
        "constants": {"THEORY_TOL": 0.05, "WEAK_ETA": 0.5},
    },
}
#: How each claim is judged, as data read by the one judge
#: (:func:`prlib.paper.claims.rules.readings_of`, :func:`prlib.paper.claims.rules.record`):
#: ``readings``, each with its label, which values it reads (``over``: the run's own, the
#: other readings of the model, or every reading) and its parts, each a test of
#: :data:`prlib.paper.claims.rules.PART_TESTS` on named values; ``measured`` and ``ours``,
#: the record's numbers and its short value beside the paper's, put together from measures
#: (:data:`prlib.paper.claims.rules.MEASURES`); ``runs``, the value whose length is the
#: number of runs.  Texts are formatted with the claim's constants, ``let`` and the names
#: an ``each`` binds.
_IV = ("interval", "end")
_DIFF = ("text", "{d:+.3f} [{iv[0]:+.3f}, {iv[1]:+.3f}]", ("d", ("part", 0, "value")), ("iv", ("part", 0, "interval")))
#: C8's parts, with W_Ω read from ``W_omega_500`` or, as Sec. 4.3's greedy gain, ``greedy_500``.
_W_SETTLED = {"each": {"i, w": ((0, 2), (1, 3), (2, 4))}, "parts": [
    {"test": "above", "part": "W{w} < {C8_LOW:g} after episode {C8_SETTLED}",
     "rule": "each run's mean W{w} over the episodes after {C8_SETTLED} below {C8_LOW:g}",
     "x": ("column", "W234_settled", "i"), "threshold": "C8_LOW", "below": True}]}
_W5 = {"test": "band", "part": "final W₅ about 0.15", "rule": "final W₅ in [{C8_W5[0]:g}, {C8_W5[1]:g}]",
       "x": "W5_final", "band": "C8_W5"}
_W_OMEGA = {"test": "above", "part": "W_Ω > {C8_OMEGA:g} at episode 500", "rule": "W_Ω at episode 500 above {C8_OMEGA:g}",
            "x": "W_omega_500", "threshold": "C8_OMEGA"}
_C8_PARTS = [_W_SETTLED, _W5, _W_OMEGA]
_C8_GREEDY = [_W_SETTLED, _W5, {**_W_OMEGA, "part": "greedy gain of Π_Ω > {C8_OMEGA:g} at episode 500",
                                "x": "greedy_500"}]
#: C13's two readings of "all the strategies" and the strategies each leaves out.
_C13_SETS = (("all strategies", ()), ("without random", ("random",)))
_SCRATCH = {"keys": "scratch:", "but": "drop"}

JUDGE = {
    "C1": {
        "readings": [{"label": "rule", "parts": [
            {"test": "above", "part": "whole run < 0.03", "rule": "random's mean gain over the whole run is below 0.03",
             "x": "whole", "threshold": "C1_MAX", "below": True},
            {"test": "above", "part": "end < 0.03", "rule": "random's mean gain over the end is below 0.03",
             "x": "end", "threshold": "C1_MAX", "below": True}]}],
        "measured": {"whole_run": ("mean", "whole"), "end": ("mean", "end"), "threshold": ("constant", "C1_MAX")},
        "ours": _IV, "runs": "end",
    },
    "C2": {
        "readings": [{"label": "rule", "parts": [
            {"test": "band", "part": "end almost 0.1", "rule": "1-greedy's end mean in [{C2_BAND[0]:g}, {C2_BAND[1]:g}]",
             "x": "end", "band": "C2_BAND"},
            {"test": "greater", "part": "rises", "rule": "1-greedy's end mean above its start mean", "a": "end", "b": "start"}]}],
        "measured": {"start": ("mean", "start"), "end": ("mean", "end"), "end_std": ("std", "end"),
                     "band": ("constant", "C2_BAND"), "rise": ("part", 1, "value"), "rise_interval": ("part", 1, "interval")},
        "ours": _IV, "runs": "end",
    },
    "C3": {
        "readings": [
            {"label": "≈ (TOST)", "parts": [
                {"test": "equivalent", "part": "≈ at the end", "rule": "Boltzmann − 1-greedy within ±{EQ_MARGIN:g} at the end",
                 "a": "b_end", "b": "g_end", "margin": "EQ_MARGIN"},
                {"test": "equivalent", "part": "≈ over the run",
                 "rule": "Boltzmann − 1-greedy within ±{EQ_MARGIN:g} over the whole run",
                 "a": "b_all", "b": "g_all", "margin": "EQ_MARGIN"}]},
            {"label": "no improvement (non-superiority)", "parts": [
                {"test": "not_above", "part": "no improvement at the end",
                 "rule": "Boltzmann − 1-greedy below +{EQ_MARGIN:g} at the end", "a": "b_end", "b": "g_end",
                 "margin": "EQ_MARGIN"},
                {"test": "not_above", "part": "no improvement over the run",
                 "rule": "Boltzmann − 1-greedy below +{EQ_MARGIN:g} over the whole run", "a": "b_all", "b": "g_all",
                 "margin": "EQ_MARGIN"}],
             "words": {"words": "does not offer significant improvements",
                       "rule": "Boltzmann not above 1-greedy by {EQ_MARGIN:g} or more (one-sided), not ≈"}}],
        "measured": {"end_diff": ("part", 0, "value"), "end_interval": ("part", 0, "interval"),
                     "whole_diff": ("part", 1, "value"), "whole_interval": ("part", 1, "interval"),
                     "margin": ("constant", "EQ_MARGIN")},
        "ours": _DIFF, "runs": "b_end",
    },
    "C4": {
        "readings": [
            {"label": "highest, significantly", "parts": [
                {"test": "all_of", "part": "above each other", "rule": "ε-greedy's end mean above each other strategy's",
                 "each": {"s": {"keys": "end:", "but": ("egreedy",)}},
                 "of": {"test": "greater", "part": "> {s}", "rule": "ε-greedy above {s}", "a": "end:egreedy", "b": "end:{s}"}}]},
            {"label": "highest (point estimate)", "parts": [
                {"test": "exact", "part": "highest (point estimate)", "rule": "ε-greedy has the highest end mean",
                 "ok": ("highest_mean", "end:", "egreedy")}],
             "words": {"words": "the highest average gain", "rule": "the highest end mean, with no test"}}],
        "measured": {"end": ("by", {"s": {"keys": "end:"}}, "{s}", ("mean", "end:{s}"))},
        "ours": ("text", "ε-greedy {e:.3f} vs {runner} {r:.3f}", ("e", ("mean", "end:egreedy")),
                 ("runner", ("best", {"s": {"keys": "end:", "but": ("egreedy",)}}, ("mean", "end:{s}"))),
                 ("r", ("mean", "end:{runner}"))),
        "runs": "end:egreedy",
    },
    "C5": {
        "let": {"k": ("length", "fixed:past_first")},
        "readings": [{"label": "rule", "parts": [
            {"test": "exact", "part": "within {C5_Z:g} σ of the formula",
             "rule": "every measured action frequency within {C5_Z:g} binomial σ of Eq. 2's probability",
             "ok": ("at_most", ("float", "fixed:max_z"), "C5_Z"), "value": ("float", "fixed:max_z")},
            {"test": "exact", "part": "past > 1/2 in the first {k} steps",
             "rule": "measured past-policy share above 1/2 at each of the first {k} steps",
             "ok": ("more_than", ("min", "fixed:past_first"), 0.5), "value": ("min", "fixed:past_first")},
            {"test": "exact", "part": "new ≥ {C5_ONLY_NEW} in the last {k} steps",
             "rule": "measured new-policy share at least {C5_ONLY_NEW} at each of the last {k} steps",
             "ok": ("at_least", ("min", "fixed:new_last"), "C5_ONLY_NEW"), "value": ("min", "fixed:new_last")}]}],
        "measured": {"runs_per_step": ("int", "fixed:runs"), "max_z": ("float", "fixed:max_z"),
                     "past_first_steps_min": ("min", "fixed:past_first"), "new_last_steps_min": ("min", "fixed:new_last"),
                     "past_h1": ("float", "fixed:past_h1"), "new_h_last": ("float", "fixed:new_h_last")},
        "ours": ("text", "past ≥ {p:.2f} first, new ≥ {n:.2f} last", ("p", ("min", "fixed:past_first")),
                 ("n", ("min", "fixed:new_last"))),
    },
    "C6": {
        "let": {"first": ("plus", ("item", "FIG4_EARLY", 0), 1)},
        "readings": [{"label": "{own}", "parts": [{"each": {"lib": ("L2", "L3")}, "parts": [
            {"test": "above", "part": "{lib} > {C6_EARLY:g} by episode 500",
             "rule": "{lib}'s mean gain over episodes {first}-{FIG4_EARLY[1]} above {C6_EARLY:g}",
             "x": "{lib}:early", "threshold": "C6_EARLY"},
            {"test": "above", "part": "{lib} > {C6_END:g} at the end",
             "rule": "{lib}'s mean gain over the last K/10 episodes above {C6_END:g}",
             "x": "{lib}:end", "threshold": "C6_END"}]}]}],
        "measured": ("by", {"lib": ("L2", "L3")}, "{lib}",
                     {"early": ("spread", "{lib}:early"), "end": ("spread", "{lib}:end")}),
        "ours": ("join", ", ", {"lib": ("L2", "L3")},
                 ("text", "{lib} {e:.2f} / {f:.2f}", ("e", ("mean", "{lib}:early")), ("f", ("mean", "{lib}:end")))),
        "runs": "L2:end",
    },
    "C7": {
        "readings": [
            {"label": "like (TOST)", "parts": [
                {"test": "not_below", "part": "not worse than scratch", "rule": "L1 − 1-greedy above −{EQ_MARGIN:g} (whole run)",
                 "a": "l1", "b": "g1", "margin": "EQ_MARGIN"},
                {"test": "equivalent", "part": "like 1-greedy", "rule": "L1 − 1-greedy within ±{EQ_MARGIN:g} (whole run)",
                 "a": "l1", "b": "g1", "margin": "EQ_MARGIN"}]},
            {"label": "not worse (non-inferiority)", "parts": [
                {"test": "not_below", "part": "not worse than scratch", "rule": "L1 − 1-greedy above −{EQ_MARGIN:g} (whole run)",
                 "a": "l1", "b": "g1", "margin": "EQ_MARGIN"}],
             "words": {"words": "the algorithm does not perform worse than when learning from scratch (Sec. 7)",
                       "rule": "not worse alone: L1 not below 1-greedy by {EQ_MARGIN:g} or more (one-sided)"}}],
        "measured": {"W_L1": ("spread", "l1"), "W_1greedy": ("spread", "g1"), "diff": ("part", 1, "value"),
                     "interval": ("part", 1, "interval"), "margin": ("constant", "EQ_MARGIN"),
                     "end_L1": ("spread", "end_l1"), "end_1greedy": ("spread", "end_g1")},
        "ours": ("text", "L1 − 1-greedy {d:+.3f} [{iv[0]:+.3f}, {iv[1]:+.3f}]", ("d", ("part", 1, "value")),
                 ("iv", ("part", 1, "interval"))),
        "runs": "l1",
    },
    "C8": {
        "readings": [
            {"label": "{own}", "parts": _C8_PARTS},
            {"label": "{own}, W_Ω as the greedy gain", "if": "greedy_500", "parts": _C8_GREEDY,
             "words": {"words": "W_Ω … achieving a value higher than 0.3 by iteration 500",
                       "rule": "W_Ω read as Sec. 4.3's gain of following Π_Ω greedily, measured by a "
                               "separate greedy evaluation of the run's Q at episode 500"}},
            {"label": "{label}", "over": "others", "parts": _C8_PARTS}],
        "measured": ("per_reading", {"W_234_settled": ("run_mean", "W234_settled"), "W5_final": ("spread", "W5_final"),
                                     "W_omega_500": ("spread", "W_omega_500"),
                                     "*": ("if", "greedy_500", {"greedy_gain_500": ("spread", "greedy_500")}, {})}),
        "ours": ("concat",
                 ("text", "W₂₋₄ ≤ {m:.3f}, W₅ {w5}, W_Ω(500) ", ("m", ("largest_run_mean", "W234_settled")),
                  ("w5", ("interval", "W5_final"))),
                 ("join", " / ", {"label": "readings"}, ("text", "{w:.3f}", ("w", ("mean", "W_omega_500")))),
                 ("if", "greedy_500", ("text", ", greedy gain {g}", ("g", ("interval", "greedy_500"))))),
        "runs": "W5_final",
    },
    "C9": {
        "readings": [{"label": "{label}", "over": "every", "parts": [
            {"test": "exact", "part": "all 0.2 in episode 1", "rule": "every P is 0.2 in episode 1, in every run",
             "ok": ("every_run_is", "P_first", 0.2, True)},
            {"test": "above", "part": "P(Π₅) peaks ≥ {C9_P5:g}", "rule": "each run's peak P(Π₅) above {C9_P5:g}",
             "x": "P5_peak", "threshold": "C9_P5"},
            {"test": "above", "part": "final P(Π₂,₃,₄) < {C9_ZERO:g}",
             "rule": "each run's largest final P of Π₂, Π₃, Π₄ below {C9_ZERO:g}",
             "x": "P234_final", "threshold": "C9_ZERO", "below": True},
            {"test": "median_band", "part": "P(Π_Ω) largest from an episode in [{C9_CROSS[0]}, {C9_CROSS[1]}]",
             "rule": "the median over runs of the episode from which P(Π_Ω) stays the largest in "
                     "[{C9_CROSS[0]}, {C9_CROSS[1]}]", "x": "omega_from", "band": "C9_CROSS"},
            {"test": "above", "part": "final P(Π_Ω) > {C9_ONE:g}", "rule": "the final P(Π_Ω) above {C9_ONE:g}",
             "x": "P_omega_final", "threshold": "C9_ONE"}]}],
        "measured": ("per_reading", {"P5_peak": ("spread", "P5_peak"), "P234_final": ("spread", "P234_final"),
                                     "omega_from_median": ("median", "omega_from"),
                                     "P_omega_final": ("spread", "P_omega_final"),
                                     "runs_P_omega_final_above_0.99": ("count_above", "P_omega_final", "C9_ONE"),
                                     "runs": ("length", "P_omega_final")}),
        "ours": ("text", "P(Π_Ω) largest from {m:.0f} (median), ends {f:.3f}", ("m", ("median", "omega_from")),
                 ("f", ("mean", "P_omega_final"))),
        "runs": "P_omega_final",
    },
    "C10": {
        "let": {"most": ("times", "C10_ALMOST_ALL", ("int", "fixed:tasks"))},
        "readings": [{"label": "{label}", "over": "every", "parts": [
            {"test": "exact", "part": "δ = 0: one policy in every execution",
             "rule": "δ = 0 ends with exactly one policy in every execution",
             "ok": ("every_run_is", "size:0", 1), "value": ("mean_of_runs", "size:0")},
            {"test": "band", "part": "δ = 0.25: about 14",
             "rule": "δ = 0.25's mean final size in [{C10_ABOUT_14[0]}, {C10_ABOUT_14[1]}]",
             "x": "size:0.25", "band": "C10_ABOUT_14"},
            {"test": "all_of", "part": "grows with δ", "rule": "the mean final size rises with each step of δ",
             "each": {"a, b": {"steps": {"keys": "size:", "as": float, "sort": True}}},
             "of": {"test": "greater", "part": "{b:g} > {a:g}", "rule": "size at δ = {b:g} above δ = {a:g}",
                    "a": "size:{b:g}", "b": "size:{a:g}"}},
            {"test": "above", "part": "δ = 1: almost all", "rule": "δ = 1's mean final size at least {most:g}",
             "x": "size:1", "threshold": "most", "or_equal": True}]}],
        "measured": ("per_reading", {"final_size": ("by", {"d": {"keys": "size:", "as": float, "sort": True}},
                                                    "{d:g}", ("spread", "size:{d:g}"))}),
        "ours": ("concat", ("join", " / ", {"d": {"keys": "size:", "as": float, "sort": True}},
                            ("text", "{m:.1f}", ("m", ("mean", "size:{d:g}")))),
                 ("text", " (δ = 0.25: {iv})", ("iv", ("interval", "size:0.25", 1)))),
        "runs": "size:0.25",
    },
    "C11": {
        "let": {"rooms": ("int", "fixed:rooms"), "most": ("times", "C11_MOST", ("int", "fixed:rooms"))},
        "readings": [{"label": "{label}", "over": "every", "parts": [
            {"test": "above", "part": "most rooms: exactly one",
             "rule": "the mean number of rooms holding exactly one core-policy above {most:g}",
             "x": "one", "threshold": "most"}]}],
        "measured": {"*": ("per_reading", {"rooms": ("constant", "rooms"), "*": ("each_value", "spread")}),
                     "shown_execution": ("fixed", "fixed:shown_")},
        "ours": ("text", "{m:.1f} of {rooms} rooms: one ({iv})", ("m", ("mean", "one")), ("iv", ("interval", "one", 1))),
        "runs": "one",
    },
    "C12": {
        "let": {"alpha_out": ("over", "ALPHA", "C12_PAIRS"), "HIGH": _HIGH, "ends": (0.0, *_HIGH)},
        "readings": [{"label": "{label}", "over": "every", "parts": [
            {"test": "all_of", "part": "δ ≥ 0.25: end > {C12_ABOVE:g}", "rule": "each δ ≥ 0.25's end mean above {C12_ABOVE:g}",
             "each": {"d": "HIGH"}, "of": {"test": "above", "part": "δ={d:g}", "rule": "δ = {d:g}'s end above {C12_ABOVE:g}",
                                          "x": "end:{d:g}", "threshold": "C12_ABOVE"}},
            {"test": "all_of", "part": "δ ≥ 0.25: increases", "rule": "each δ ≥ 0.25's end mean above its start mean",
             "each": {"d": "HIGH"}, "of": {"test": "greater", "part": "δ={d:g}", "rule": "δ = {d:g}'s end above its start",
                                          "a": "end:{d:g}", "b": "start:{d:g}"}},
            {"test": "all_of", "part": "no significant differences", "rule": "each pair of the four end means within ±{EQ_MARGIN:g}",
             "each": {"a, b": {"pairs": "HIGH"}},
             "of": {"test": "equivalent", "part": "{a:g}-{b:g}", "rule": "δ = {a:g} − δ = {b:g} within ±{EQ_MARGIN:g}",
                    "a": "end:{a:g}", "b": "end:{b:g}", "margin": "EQ_MARGIN", "alpha_out": "alpha_out"}},
            {"test": "band", "part": "δ = 0: around 0.16", "rule": "δ = 0's end mean in [{C12_AROUND_016[0]}, {C12_AROUND_016[1]}]",
             "x": "end:0", "band": "C12_AROUND_016"}]}],
        "measured": ("per_reading", {"end": ("by", {"d": "ends"}, "{d:g}", ("spread", "end:{d:g}")),
                                     "start": ("by", {"d": "HIGH"}, "{d:g}", ("spread", "start:{d:g}"))}),
        "ours": ("text", "δ ≥ 0.25: {lo:.3f}–{hi:.3f}; δ = 0: {iv}",
                 ("lo", ("least", {"d": "HIGH"}, ("mean", "end:{d:g}"))),
                 ("hi", ("most", {"d": "HIGH"}, ("mean", "end:{d:g}"))), ("iv", ("interval", "end:0"))),
        "runs": "end:0",
    },
    "C13": {
        "readings": [{"label": "{label} / {set}", "over": "every", "each": {"set, drop": _C13_SETS}, "parts": [
            {"test": "all_of", "part": "scratch in [{C13_AROUND_012[0]}, {C13_AROUND_012[1]}]",
             "rule": "each from-scratch strategy's mean gain per task in [{C13_AROUND_012[0]}, {C13_AROUND_012[1]}]",
             "each": {"s": _SCRATCH}, "of": {"test": "band", "part": "{s}",
                                             "rule": "{s} in [{C13_AROUND_012[0]}, {C13_AROUND_012[1]}]",
                                             "x": "scratch:{s}", "band": "C13_AROUND_012"}},
            {"test": "all_of", "part": "PLPR ≥ {C13_NEARLY_DOUBLE:g} × each",
             "rule": "PLPR's level at least {C13_NEARLY_DOUBLE:g} times each strategy's",
             "each": {"s": _SCRATCH}, "of": {"test": "ratio", "part": "{s}", "rule": "PLPR / {s} ≥ {C13_NEARLY_DOUBLE:g}",
                                             "a": "plpr", "b": "scratch:{s}", "threshold": "C13_NEARLY_DOUBLE"}},
            {"test": "all_of", "part": "δ = 0 beats each", "rule": "δ = 0's end mean above each strategy's",
             "each": {"s": _SCRATCH}, "of": {"test": "greater", "part": "{s}", "rule": "δ = 0 above {s}",
                                             "a": "end0", "b": "scratch:{s}"}}],
            "words": {"words": "around 0.12 for all the strategies",
                      "rule": "all the strategies but random (Fig. 2's random stays at almost 0, C1)"},
            "words_when": {"set": "without random"}}],
        "measured": {"scratch": ("by", {"s": {"keys": "scratch:"}}, "{s}", ("spread", "scratch:{s}")),
                     "*": ("per_reading", {"plpr_level": ("mean", "plpr"), "delta0_end": ("spread", "end0"),
                                           "ratio": ("by", {"s": {"keys": "scratch:"}}, "{s}",
                                                     ("ratio_of_means", "plpr", "scratch:{s}"))})},
        "ours": ("text", "scratch {lo:.3f}–{hi:.3f}; PLPR ≥ {r:.2f}×",
                 ("lo", ("least", {"s": {"keys": "scratch:"}}, ("mean", "scratch:{s}"))),
                 ("hi", ("most", {"s": {"keys": "scratch:"}}, ("mean", "scratch:{s}"))),
                 ("r", ("least", {"s": {"keys": "scratch:"}}, ("ratio_of_means", "plpr", "scratch:{s}")))),
        "runs": "plpr",
    },
    "C14": {
        "kind": "theorem", "report": "theorem1", "each": {"k": {"deltas": "fixed:deltas"}},
        "premises": [
            {"test": "exact", "part": "δ = {k}: (i) properly executed",
             "rule": "every PRQ-Learning run of every execution properly executed with confidence 1",
             "ok": ("all", "proper:{k}"), "value": ("run_mean_of", "proper:{k}")},
            {"test": "exact", "part": "δ = {k}: (ii) symmetric", "rule": "at most 5 % one-way similar pairs",
             "ok": ("bool", "fixed:ii:{k}")}],
        "result": {"test": "exact", "part": "δ = {k}: δ-Basis-Library",
                   "rule": "every execution's final library a δ-Basis-Library",
                   "ok": ("all", "basis:{k}"), "value": ("run_mean_of", "basis:{k}")},
    },
    "C15": {
        "kind": "theorem", "report": "theorem3", "each": {"k": {"deltas": "fixed:deltas"}},
        "let": {"most_runs": ("minus", 1, "THEORY_TOL")},
        "premises": [
            {"test": "exact", "part": "δ = {k}: premise",
             "rule": "every reused library a δ-Basis-Library and every held-out run properly executed",
             "ok": ("both", ("all", "basis:{k}"), ("all", "optimal3:{k}")), "value": ("run_mean_of", "basis:{k}")}],
        "result": {"test": "exact", "part": "δ = {k}: Eq. 8", "rule": "W_Ω > ηδW* in at least 95 % of the held-out runs",
                   "ok": ("at_least", ("mean", "holds3:{k}"), "most_runs"), "value": ("mean", "holds3:{k}")},
    },
}

for _cid, _e in TABLE.items():
    _e["rule"] = RULE[_cid]
    if _cid in JUDGE:
        _e["judge"] = JUDGE[_cid]

_B = "beyond the paper"
#: Our findings: id -> {measure (the function of ``module`` that records it), section, figure,
#: statement, notebook, module}.
FINDINGS_TABLE = {
    "B1": {"measure": "gpi_evaluation", "section": _B, "figure": "Fig. B1a", "notebook": "07_beyond_gpi", "module": "beyond",
           "statement": "GPI's evaluation of a library policy on a new task (its successor representation on "
                        "the cell-level model, no episode of the task) against Monte Carlo in the engine."},
    "B2": {"measure": "gpi_zero_shot", "section": _B, "figure": "Fig. B1b", "notebook": "07_beyond_gpi", "module": "beyond",
           "statement": "GPI zero-shot on new tasks: following GPI's policy with no learning, against the best "
                        "single library policy (the GPI theorem) and the model's optimal policy."},
    "B3": {"measure": "first_episodes", "section": _B, "figure": "Fig. B2", "notebook": "07_beyond_gpi", "module": "beyond",
           "statement": "The first 100 episodes on a new task: GPI-guided learning (GPI's Q as the initial Q) "
                        "against PRQ-Learning and ε-greedy from scratch, with PLPR's libraries at δ = 0.25 and δ = 1."},
    "B4": {"measure": "end_of_learning", "section": _B, "figure": "Fig. B2", "notebook": "07_beyond_gpi", "module": "beyond",
           "statement": "The end of learning (the last K/10 episodes) on a new task: GPI-guided learning against "
                        "PRQ-Learning and ε-greedy from scratch, per library."},
    "B5": {"measure": "larger_library", "section": _B, "figure": "Figs. B1b, B2", "notebook": "07_beyond_gpi", "module": "beyond",
           "statement": "The larger library (δ = 1 against δ = 0.25): what it does to GPI and to PRQ-Learning."},
    "B6": {"measure": "gpi_as_past_policy", "section": _B, "figure": "Fig. B2", "notebook": "07_beyond_gpi", "module": "beyond",
           "statement": "The other GPI-guided choice, GPI's policy as π-reuse's past policy from Q = 0, against "
                        "GPI's Q as the initial Q."},
    "B7": {"measure": "structure_against_rooms", "section": _B, "figure": "Fig. B3", "notebook": "08_beyond_structure", "module": "beyond_structure",
           "statement": "PLPR's structure, scored: every task assigned to the core-policy of largest reuse gain, "
                        "against the rooms (adjusted Rand index, ARI), per map and δ, beside chance (the same "
                        "library sizes, random assignments); and the core-policies per room at δ = 0.25 on the "
                        "office, the four rooms, the 2 × 2 office and the open map."},
    "B8": {"measure": "bandit_rules", "section": _B, "figure": "Fig. B4", "notebook": "08_beyond_structure", "module": "beyond_structure",
           "statement": "Eq. 4 (both eq4 readings) against UCB1, Thompson sampling and decaying ε-greedy (the "
                        "ε_n-greedy of Auer, Cesa-Bianchi & Fischer 2002) choosing the policy in PRQ-Learning: "
                        "gain per episode, regret against always reusing the best library policy, lock-outs of "
                        "the new policy over 100 runs, on Fig. 4's libraries and PLPR's sequence (there, against "
                        "the library each rule's run held when a task arrived)."},
    "B9": {"measure": "cost", "section": _B, "figure": "Fig. B5", "notebook": "08_beyond_structure", "module": "beyond_structure",
           "statement": "PLPR's time and memory against map cells and number of tasks (fits), and what a 10× "
                        "larger map would cost."},
    "R1": {"measure": "closest_set", "section": "Sec. 6, 6.2, 6.3", "figure": "factorial", "notebook": "06_readings", "module": "readings",
           "statement": "Of every reading set of the full factorial, the paper's own point values lie closest to "
                        "those of the reading set named here."},
}


def constant(cid: str, name: str):
    """A threshold, margin or band of ``cid``'s rule (the section modules read theirs here)."""
    return TABLE[cid]["constants"][name]
