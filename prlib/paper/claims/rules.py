"""What every verdict rule shares: the tests a part of a rule is decided by, the
verdict a claim's parts give, and :func:`judge`, which applies a rule under each
reading.

A claim is a list of *parts*, each ``{part, rule, test, value, interval, holds}``
with ``holds`` one of True, False or ``"inconclusive"`` (:data:`INCONCLUSIVE`).
Each part is decided by a test that fits its words, at 5 % (:data:`ALPHA`), on one
value per run (or execution):

* **order** ("above", "higher", "outperforms"): a one-sided t-test, Welch's for two
  samples (``scipy.stats.ttest_ind(equal_var=False, alternative=...)``): holds if the
  order is significant, fails if the opposite order is, else inconclusive;
* **equivalence** ("≈", "similar", "like", "no significant differences"): two one-sided
  Welch tests (TOST) against a margin written in the rule: holds if the difference is
  shown to lie inside (-margin, margin), fails if it is shown to lie outside, else
  inconclusive;
* **band** ("around 0.16", "almost 0.1"): the mean's 95 % t-interval against the band:
  holds inside it, fails outside it, inconclusive where it straddles an edge;
* **ratio** ("nearly doubles"): the 95 % bootstrap interval (``scipy.stats.bootstrap``) of
  a ratio of means against its threshold, like an order;
* **exact**: a statement about every run ("every execution ends with one policy"):
  holds or fails, no interval.

A *reading* is either a choice the paper leaves open (a field of
:class:`prlib.paper.config.Readings`, e.g. W_Omega as Table 2's running mean or as the
greedy gain) or a looser rule for the claim's own words (e.g. "like 1-greedy" as
"no harm").  :func:`judge` gives the verdict from the parts under each reading.
"""
from __future__ import annotations

import warnings
from contextlib import contextmanager

import numpy as np
from scipy import stats

from ...streams import seed as _stream_seed

#: Significance of every test (one-sided tests at 5 %, TOST at 5 %, 95 % intervals).
ALPHA = 0.05
#: The margin of "≈" between two curves ("similar", "like", "no significant
#: differences"): ±0.03 of gain, the tolerance the rules of the paper's "around" values
#: already used (C12's "around 0.16" as [0.13, 0.19], C13's "around 0.12" as [0.09, 0.15]).
EQ_MARGIN = 0.03
#: The seed of every bootstrap interval (the named stream "claims/bootstrap" under the
#: paper's root seed): the same data give the same interval.
BOOT_SEED = _stream_seed(2013, "claims/bootstrap")
#: The third outcome of a part: the interval straddles the threshold, band or margin.
INCONCLUSIVE = "inconclusive"
#: The verdicts a claim's parts give under one reading (:func:`verdict_of`).
REPRODUCED, PARTIAL, NOT, UNDECIDED = ("reproduced", "partially reproduced", "not reproduced",
                                       "inconclusive")
ANOTHER = "reproduced under another reading"


# ------------------------------------------------------------------ parts
# Every test reads its samples along axis 0 (the runs).  A sample may carry more axes after
# it (a batch of subsets of the runs, :mod:`prlib.paper.claims.stability`): every test is then
# computed for each at once (scipy's tests are vectorised), and ``holds`` is an array of
# codes (:data:`CODES`) instead of one outcome.
#: holds -> its code in a batch: 1 holds, 0 fails, 2 inconclusive.
CODES = {True: 1, False: 0, INCONCLUSIVE: 2}


def part(name: str, rule: str, test: str, value, interval, holds) -> dict:
    """One part of a claim: its name, its rule in words, the test, the value, its 95 %
    interval (or None) and whether it holds (True, False or "inconclusive"; in a batch,
    an array of :data:`CODES`)."""
    if np.ndim(holds):
        return {"part": str(name), "rule": str(rule), "test": str(test), "value": value,
                "interval": interval, "holds": np.asarray(holds, dtype=np.int8)}
    if isinstance(holds, (np.integer, int)) and not isinstance(holds, (bool, np.bool_)):
        holds = {1: True, 0: False, 2: INCONCLUSIVE}[int(holds)]
    if holds not in (True, False, INCONCLUSIVE) or isinstance(holds, np.ndarray):
        raise ValueError(f"holds: must be True, False or {INCONCLUSIVE!r}, got {holds!r}")
    iv = None if interval is None else [float(interval[0]), float(interval[1])]
    return {"part": str(name), "rule": str(rule), "test": str(test),
            "value": None if value is None else float(value), "interval": iv,
            "holds": holds if holds == INCONCLUSIVE else bool(holds)}


def _three(yes, no):
    """Holds where ``yes``, fails where ``no``, else inconclusive (codes, or one outcome)."""
    code = np.where(yes, 1, np.where(no, 0, 2)).astype(np.int8)
    return code if code.ndim else {1: True, 0: False, 2: INCONCLUSIVE}[int(code)]


def _code(h):
    return np.asarray(h, dtype=np.int8) if isinstance(h, np.ndarray) else np.int8(CODES[h])


def _x(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim == 0 or x.shape[0] < 2:
        raise ValueError(f"x: a test needs at least 2 runs, got {x.size}")
    return x


def _flat(*xs):
    """Every run the same, up to rounding (the t statistics are then 0 / 0): per batch member."""
    out = True
    for x in xs:
        out = out & (np.ptp(x, axis=0) <= 1e-12 * np.maximum(1.0, np.max(np.abs(x), axis=0)))
    return out


@contextmanager
def _quiet():
    """scipy's tests on runs all the same (masked out afterwards) warn of 0 / 0: not a result."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _one(v):
    """A 0-d result as a float; a batch stays an array."""
    return float(v) if np.ndim(v) == 0 else v


def mean_ci(x):
    """The mean over runs and its 95 % t-interval (``scipy.stats.ttest_1samp``)."""
    x = _x(x)
    m = x.mean(axis=0)
    flat = _flat(x)
    with _quiet():
        ci = stats.ttest_1samp(x, 0.0, axis=0).confidence_interval(1 - ALPHA)
    lo, hi = np.where(flat, m, ci.low), np.where(flat, m, ci.high)  # every run the same: the point
    return _one(m), (_one(lo), _one(hi))


def diff_ci(a, b):
    """mean(a) - mean(b) and its 95 % Welch interval (``scipy.stats.ttest_ind``; a sample
    whose runs are all the same enters as a constant)."""
    a, b = _x(a), _x(b)
    d = a.mean(axis=0) - b.mean(axis=0)
    fa, fb = _flat(a), _flat(b)
    with _quiet():
        ci = stats.ttest_ind(a, b, equal_var=False, axis=0).confidence_interval(1 - ALPHA)
        ca = stats.ttest_1samp(a, 0.0, axis=0).confidence_interval(1 - ALPHA)
        cb = stats.ttest_1samp(b, 0.0, axis=0).confidence_interval(1 - ALPHA)
    b0, a0 = b.mean(axis=0), a.mean(axis=0)
    lo = np.where(fa & fb, d, np.where(fb, ca.low - b0, np.where(fa, a0 - cb.high, ci.low)))
    hi = np.where(fa & fb, d, np.where(fb, ca.high - b0, np.where(fa, a0 - cb.low, ci.high)))
    return _one(d), (_one(lo), _one(hi))


def _p1(x, popmean, alternative: str):
    """One-sided p of mean(x) against ``popmean`` (runs all the same: 0 on their side, else 1)."""
    x = _x(x)
    m = x.mean(axis=0) - popmean
    side = (m > 0) if alternative == "greater" else (m < 0)
    with _quiet():
        p = stats.ttest_1samp(x, popmean, alternative=alternative, axis=0).pvalue
    return np.where(_flat(x), np.where(side, 0.0, 1.0), p)


def _p2(a, b, shift: float, alternative: str):
    """One-sided Welch p of mean(a) - mean(b) against ``shift`` (a constant sample: the
    one-sample test of the other)."""
    a, b = _x(a), _x(b)
    fa, fb = _flat(a), _flat(b)
    with _quiet():
        p = stats.ttest_ind(a - shift, b, equal_var=False, alternative=alternative, axis=0).pvalue
    other = "less" if alternative == "greater" else "greater"
    pb = _p1(a, b.mean(axis=0) + shift, alternative)  # b constant
    pa = _p1(b, a.mean(axis=0) - shift, other)  # a constant
    return np.where(fb, pb, np.where(fa, pa, p))


def above(name: str, rule: str, x, threshold: float, below: bool = False, or_equal: bool = False) -> dict:
    """Order against a value: the mean over runs is above ``threshold`` (below if
    ``below``), one-sided t-test at 5 %; the opposite significant order fails it.  Runs
    all the same are compared exactly (``or_equal``: "at least", a tie holds)."""
    m, ci = mean_ci(x)
    yes, no = ("less", "greater") if below else ("greater", "less")
    exact_ok = ((m < threshold) if below else (m > threshold)) | (or_equal & (np.asarray(m) == threshold))
    tested = _code(_three(_p1(x, threshold, yes) < ALPHA, _p1(x, threshold, no) < ALPHA))
    holds = _three(np.where(_flat(_x(x)), exact_ok, tested == 1), np.where(_flat(_x(x)), ~exact_ok, tested == 0))
    return part(name, rule, f"one-sided t-test (mean {'<' if below else '>'} {threshold:g}), 5 %",
                m, ci, holds)


def greater(name: str, rule: str, a, b, alpha: float = ALPHA) -> dict:
    """Order of two samples: mean(a) > mean(b), one-sided Welch t-test (the opposite
    significant order fails it; two samples of identical runs: compared exactly).  ``value``
    is the difference."""
    d, ci = diff_ci(a, b)
    flat = _flat(_x(a), _x(b))
    yes, no = _p2(a, b, 0.0, "greater") < alpha, _p2(a, b, 0.0, "less") < alpha
    holds = _three(np.where(flat, np.asarray(d) > 0, yes), np.where(flat, np.asarray(d) <= 0, no))
    return part(name, rule, f"one-sided Welch t-test, {100 * alpha:g} %", d, ci, holds)


def equivalent(name: str, rule: str, a, b, margin: float, alpha: float = ALPHA,
               alpha_out: float | None = None) -> dict:
    """Equivalence: |mean(a) - mean(b)| < margin by two one-sided Welch tests (TOST) at
    ``alpha``; fails if a one-sided test shows the difference beyond the margin (at
    ``alpha_out``, ``alpha`` unless given)."""
    d, ci = diff_ci(a, b)
    alpha_out = alpha if alpha_out is None else alpha_out
    inside = np.maximum(_p2(a, b, -margin, "greater"), _p2(a, b, margin, "less")) < alpha
    outside = np.minimum(_p2(a, b, margin, "greater"), _p2(a, b, -margin, "less")) < alpha_out
    return part(name, rule, f"TOST (two one-sided Welch tests), margin ±{margin:g}, {100 * alpha:g} %",
                d, ci, _three(inside, outside & ~inside))


def not_above(name: str, rule: str, a, b, margin: float) -> dict:
    """Non-superiority: mean(a) - mean(b) < margin, one-sided Welch test at 5 % (fails if
    the difference is shown above the margin)."""
    d, ci = diff_ci(a, b)
    holds = _three(_p2(a, b, margin, "less") < ALPHA, _p2(a, b, margin, "greater") < ALPHA)
    return part(name, rule, f"one-sided Welch t-test (difference < {margin:+g}), 5 %", d, ci, holds)


def not_below(name: str, rule: str, a, b, margin: float) -> dict:
    """Non-inferiority: mean(a) - mean(b) > -margin, one-sided Welch test at 5 % (fails if
    the difference is shown below -margin)."""
    d, ci = diff_ci(a, b)
    holds = _three(_p2(a, b, -margin, "greater") < ALPHA, _p2(a, b, -margin, "less") < ALPHA)
    return part(name, rule, f"one-sided Welch t-test (difference > {-margin:+g}), 5 %", d, ci, holds)


def band(name: str, rule: str, x, lo: float, hi: float) -> dict:
    """Band: the mean's 95 % t-interval inside [lo, hi] holds, outside fails, else
    inconclusive."""
    m, ci = mean_ci(x)
    c0, c1 = np.asarray(ci[0]), np.asarray(ci[1])
    holds = _three((lo <= c0) & (c1 <= hi), (c1 < lo) | (c0 > hi))
    return part(name, rule, f"95 % t-interval of the mean against [{lo:g}, {hi:g}]", m, ci, holds)


def _boot(samples, statistic, seed: int):
    """The 95 % percentile bootstrap interval (999 resamples) along axis 0, per batch member."""
    res = stats.bootstrap(samples, statistic, n_resamples=999, confidence_level=1 - ALPHA,
                          method="percentile", vectorized=True, axis=0, batch=50,
                          random_state=np.random.default_rng(seed))
    return res.confidence_interval.low, res.confidence_interval.high


def ratio_above(name: str, rule: str, a, b, threshold: float, seed: int = BOOT_SEED) -> dict:
    """mean(a) / mean(b) >= threshold by the 95 % percentile bootstrap interval of the
    ratio (``scipy.stats.bootstrap``, 999 resamples, ``seed``): holds if the interval
    lies above, fails if below, else inconclusive."""
    a, b = _x(a), _x(b)
    r = a.mean(axis=0) / b.mean(axis=0)
    flat = _flat(a, b)
    with _quiet():
        lo, hi = _boot((a, b), lambda x, y, axis=-1: x.mean(axis=axis) / y.mean(axis=axis), seed)
    lo, hi = np.where(flat, r, lo), np.where(flat, r, hi)
    return part(name, rule, f"95 % bootstrap interval of the ratio of means against {threshold:g}",
                _one(r), (_one(lo), _one(hi)), _three(lo >= threshold, hi < threshold))


def median_band(name: str, rule: str, x, lo: float, hi: float, seed: int = BOOT_SEED) -> dict:
    """Band on a median: its 95 % percentile bootstrap interval (999 resamples) inside
    [lo, hi] holds, outside fails, else inconclusive."""
    x = _x(x)
    m = np.median(x, axis=0)
    flat = _flat(x)
    with _quiet():
        c0, c1 = _boot((x,), lambda y, axis=-1: np.median(y, axis=axis), seed)
    c0, c1 = np.where(flat, m, c0), np.where(flat, m, c1)
    return part(name, rule, f"95 % bootstrap interval of the median against [{lo:g}, {hi:g}]", _one(m),
                (_one(c0), _one(c1)), _three((lo <= c0) & (c1 <= hi), (c1 < lo) | (c0 > hi)))


def exact(name: str, rule: str, ok, value=None) -> dict:
    """A statement about every run (or a measurement, not a mean over runs): holds or fails."""
    ok = np.asarray(ok, dtype=bool)
    return part(name, rule, "exact (every run)", value, None, ok.astype(np.int8) if ok.ndim else bool(ok))


def all_of(name: str, rule: str, parts: list[dict]) -> dict:
    """One part made of several tests that must all hold (e.g. one per delta): holds if
    each holds, fails if any fails, else inconclusive; the value and interval of the
    weakest (the first failing, else the first inconclusive, else the first)."""
    codes = np.stack([_code(p["holds"]) for p in parts])
    holds = _three((codes == 1).all(axis=0), (codes == 0).any(axis=0))
    if np.ndim(holds):
        return part(name, rule, parts[0]["test"], None, None, holds)
    h = [p["holds"] for p in parts]
    pick = next((p for p in parts if p["holds"] is False), None) or \
        next((p for p in parts if p["holds"] == INCONCLUSIVE), parts[0])
    return part(name, rule, pick["test"] + f" (each of {len(parts)}: "
                + ", ".join(f"{p['part']} {_word(p['holds'])}" for p in parts) + ")",
                pick["value"], pick["interval"], holds)


def _word(h) -> str:
    return "holds" if h is True else ("fails" if h is False else INCONCLUSIVE)


# ------------------------------------------------------------------ verdicts
def verdict_of(parts: list[dict]):
    """The verdict a claim's parts give (one rule, docs/claims.md): every part holds,
    "reproduced"; some hold and some fail, "partially reproduced"; some fail and none
    holds, "not reproduced"; none fails and some are inconclusive, "inconclusive"."""
    if not parts:
        raise ValueError("parts: a claim needs at least one part")
    c = np.stack([_code(p["holds"]) for p in parts])
    v = np.select([(c == 1).all(axis=0), (c == 0).any(axis=0) & (c == 1).any(axis=0), (c == 0).any(axis=0)],
                  [REPRODUCED, PARTIAL, NOT], UNDECIDED)
    return str(v) if v.ndim == 0 else v


def judge(readings: dict) -> dict:
    """The verdict of a rule applied under several readings.

    ``readings`` maps each reading's label to ``{"parts": [part, ...], "model": {field:
    value} or None, "words": {"words": ..., "rule": ...} or None}``; the first label is
    the run's own reading and its rule.  Returns {verdict, parts (the first reading's),
    reading (the other reading that reproduces it, with its kind), readings (label ->
    verdict)}: "reproduced" if every part holds under the first; "reproduced under
    another reading" if every part holds under another (the first such, its kind named);
    else the first reading's own verdict (partially reproduced, not reproduced or
    inconclusive).  On a batch only the verdicts (arrays).
    """
    if not readings:
        raise ValueError("readings: a rule needs at least one reading")
    labels = list(readings)
    per = {k: verdict_of(v["parts"]) for k, v in readings.items()}
    own = per[labels[0]]
    if np.ndim(own):  # a batch of subsets: the verdict of each
        alt = np.zeros(own.shape, bool)
        for k in labels[1:]:
            alt |= per[k] == REPRODUCED
        return {"verdict": np.where((own != REPRODUCED) & alt, ANOTHER, own), "readings": per}
    out = {"verdict": own, "parts": readings[labels[0]]["parts"], "readings": per, "reading": None,
           "by_reading": {k: {p["part"]: p["holds"] for p in v["parts"]} for k, v in readings.items()}}
    if own != REPRODUCED:
        alt = next((k for k in labels[1:] if per[k] == REPRODUCED), None)
        if alt is not None:
            r = readings[alt]
            kinds = [k for k in ("model", "words") if r.get(k)]
            out["verdict"] = ANOTHER
            out["reading"] = {"label": alt, "kind": " and ".join(
                {"model": "a reading of the model", "words": "a looser rule for the claim's words"}[k]
                for k in kinds), "model": r.get("model"), "words": r.get("words")}
    return out


def model_reading(label: str) -> dict | None:
    """``"w_omega=greedy"`` -> {"w_omega": "greedy"} (a Readings field and its value)."""
    if "=" not in label:
        return None
    k, v = label.split("=", 1)
    return {k.strip(): v.strip()}


# ------------------------------------------------------------------ statistics
#: The readings of a learning curve (:class:`prlib.paper.config.Readings`' ``curve``).
CURVES = ("window", "running")


def run_means(rows, start: int, stop: int, curve: str = "window") -> np.ndarray:
    """Per-row (run or execution) mean over columns [start, stop), clipped to the rows'
    length; under the ``running`` curve reading over [0, stop) (Eq. 1's mean over every
    episode or task up to the window's end)."""
    if curve not in CURVES:
        raise ValueError(f"curve: must be one of {', '.join(CURVES)}, got {curve!r}")
    rows = np.asarray(rows, dtype=float)
    K = rows.shape[1]
    first = 0 if curve == "running" else min(start, K - 1)
    return rows[:, first:min(stop, K)].mean(axis=1)


def spread(x) -> dict:
    """Mean and (population) std over runs."""
    x = np.asarray(x, dtype=float)
    return {"mean": float(x.mean()), "std": float(x.std())}


def mean_se(x, runs: bool = False) -> dict:
    """Mean, standard error and count over runs (the readings matrix's numbers); with
    ``runs`` also the per-run values (the full factorial's intervals over runs)."""
    x = np.asarray(x, dtype=float).ravel()
    out = {"mean": float(x.mean()), "se": float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1
           else float("nan"), "n": int(x.size)}
    if runs:
        out["runs"] = x.tolist()
    return out


def welch_diff(a, b) -> tuple[float, float]:
    """mean(a) - mean(b) and its Welch standard error sqrt(s_a²/n_a + s_b²/n_b), ddof = 1
    (reported beside a test; the tests themselves are scipy's)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    return float(a.mean() - b.mean()), float(se)


#: Kept for the findings (B1-B6), which are not verdicts: a difference is called "above" or
#: "below" beyond this many standard errors in their text.
Z = 2.0


def window_stats(gains, start: int, stop: int) -> dict:
    """Mean gain over episodes [start, stop) per run: the mean and std over runs."""
    return {"episodes": [int(start), int(stop)], **spread(run_means(gains, start, stop))}


# ------------------------------------------------------------------ the rules' registry
#: claim id -> its public claim function (``.from_data`` the rule applied to the per-run
#: values alone; the rule's words and constants are ``TABLE[cid]``, prlib.paper.claims.table).
RULES: dict = {}


def rule(cid: str, from_data, readings_of=None):
    """Register a claim function as ``cid``'s rule: ``from_data(data)`` applies it to the
    per-run values (``name -> array``, first axis the runs; a name starting with
    ``fixed:`` is not a per-run value), so that :mod:`prlib.paper.claims.stability` can apply it
    to a subset of the runs.  ``readings_of(data)`` gives the readings :func:`judge`
    takes (the parts under each), computed on a batch of subsets at once when the values
    carry a batch axis after the runs' (:mod:`prlib.paper.claims.stability`)."""
    from .table import TABLE

    if cid not in TABLE:
        raise ValueError(f"cid: {cid!r} is not in the claims' table")

    def deco(fn):
        fn.cid, fn.from_data, fn.readings_of = cid, from_data, readings_of
        fn.constants = TABLE[cid]["constants"]
        RULES[cid] = fn
        return fn
    return deco


def labelled(data: dict) -> tuple[list[str], dict]:
    """Per-reading values stored as ``r<i>:<name>`` beside ``fixed:labels``: (labels, {label:
    {name: array}})."""
    labels = [str(x) for x in np.atleast_1d(data["fixed:labels"])]
    out = {lab: {} for lab in labels}
    for k, v in data.items():
        if k.startswith("r") and ":" in k and k[1:k.index(":")].isdigit():
            out[labels[int(k[1:k.index(":")])]][k[k.index(":") + 1:]] = v
    return labels, out


def flatten(per: dict) -> dict:
    """The inverse of :func:`labelled`: {label: {name: array}} -> data."""
    data = {"fixed:labels": np.array(list(per), dtype=str)}
    for i, vals in enumerate(per.values()):
        data.update({f"r{i}:{k}": np.asarray(v) for k, v in vals.items()})
    return data
