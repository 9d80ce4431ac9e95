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
:class:`prlib.settings.Readings`, e.g. W_Omega as Table 2's running mean or as the
greedy gain) or a looser rule for the claim's own words (e.g. "like 1-greedy" as
"no harm").  :func:`judge` gives the verdict from the parts under each reading.

The table's judge (the end of this module) builds every claim's parts from its section's
values as its entry of :data:`prlib.paper.claims.table.JUDGE` says: :func:`readings_of`,
and :func:`theorem` for a theorem's premises and result (:func:`prlib.paper.claims.record`
writes the record).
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
#: The readings of a learning curve (:class:`prlib.settings.Readings`' ``curve``).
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


#: The findings' threshold (B1-B6, which are not verdicts): a difference is called "above" or
#: "below" beyond this many standard errors in their text.
Z = 2.0


def window_stats(gains, start: int, stop: int) -> dict:
    """Mean gain over episodes [start, stop) per run: the mean and std over runs."""
    return {"episodes": [int(start), int(stop)], **spread(run_means(gains, start, stop))}


# ------------------------------------------------------------------ the rules' registry
#: claim id -> its rule (:class:`Rule`: ``.from_data`` the record from the per-run values,
#: ``.readings_of`` the readings; the rule's words, constants and judge spec are
#: ``TABLE[cid]``, prlib.paper.claims.table), registered for every claim of the table when
#: :mod:`prlib.paper.claims` is imported.
RULES: dict = {}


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


# ------------------------------------------------------------------ the table's judge
# Every claim (C1-C15) says in its table entry (``TABLE[cid]["judge"]``) which values its
# parts read, which test decides each, under which readings, and how its ``measured`` and
# ``ours`` are put together; :func:`readings_of`, :func:`theorem` and
# :func:`prlib.paper.claims.record` read that spec, so one judge serves every claim.  A section module only computes the per-run values (its
# ``values`` functions: name -> array, first axis the runs, ``fixed:`` names not per run).
#
# A spec names a value by its key (formatted with the context first: ``"{lib}:early"``),
# or computes one by a *measure*, a tuple ``(kind, *args)`` of a kind in :data:`MEASURES`;
# a number in a spec is a literal, a name of the context (the claim's constants, ``let``,
# the variables of an ``each``) or a measure.

#: The tests a part spec may name, as the functions above.
PART_TESTS = {"above": above, "greater": greater, "equivalent": equivalent, "not_above": not_above,
              "not_below": not_below, "band": band, "ratio": ratio_above, "median_band": median_band,
              "exact": exact, "all_of": all_of}
#: measure kind -> fn(scope, *args): a quantity computed from a scope's values.
MEASURES: dict = {}


def measure(kind: str):
    """Register a measure kind (a quantity several claims compute the same way)."""
    def deco(fn):
        MEASURES[kind] = fn
        return fn
    return deco


class Scope:
    """What a spec is evaluated against: one reading's values (``vals``), the claim's whole
    data (``data``: values not per reading, ``fixed:`` ones), the context of names, and the
    run's own parts once judged (for ``measured``)."""

    def __init__(self, data: dict, vals: dict, ctx: dict, parts=None, labels=None, per=None):
        self.data, self.vals, self.ctx, self.parts = data, vals, ctx, parts
        self.labels, self.per = labels, per

    def but(self, **ctx) -> "Scope":
        return Scope(self.data, self.vals, {**self.ctx, **ctx}, self.parts, self.labels, self.per)

    def at(self, label: str) -> "Scope":
        return Scope(self.data, self.per[label], {**self.ctx, "label": label}, self.parts, self.labels, self.per)

    def text(self, s: str) -> str:
        return s.format(**self.ctx)

    def key(self, k: str):
        k = self.text(k)
        return self.vals[k] if k in self.vals else self.data[k]

    def value(self, spec):
        """A value spec: a key, or a measure."""
        return self.key(spec) if isinstance(spec, str) else self.eval(spec)

    def number(self, spec):
        """A number spec: a literal, a name of the context, or a measure."""
        if isinstance(spec, str):
            return self.ctx[spec]
        return self.eval(spec) if isinstance(spec, tuple) else spec

    def eval(self, spec):
        """A measure's quantity; a dict of specs, each evaluated (a ``"*"`` entry merged in)."""
        if isinstance(spec, dict):
            out = {}
            for k, v in spec.items():
                if k == "*":
                    out.update(self.eval(v))
                else:
                    out[self.text(k)] = self.eval(v)
            return out
        if isinstance(spec, tuple) and spec and isinstance(spec[0], str) and spec[0] in MEASURES:
            return MEASURES[spec[0]](self, *spec[1:])
        return spec

    def items(self, src) -> list:
        """A list an ``each`` runs over: literal, a constant's name, ``{"keys": prefix}`` (the
        value names with that prefix, in their order; ``but`` drops some, ``as`` converts,
        ``sort``), ``{"pairs": src}`` (every pair i < j), ``{"steps": src}`` (each with the next)
        or ``{"deltas": key}`` (the deltas a value lists, as text)."""
        if isinstance(src, str):
            src = self.ctx[src]
        if not isinstance(src, dict):
            return list(src)
        if "pairs" in src:
            x = self.items(src["pairs"])
            return [(a, b) for i, a in enumerate(x) for b in x[i + 1:]]
        if "steps" in src:
            x = self.items(src["steps"])
            return list(zip(x, x[1:]))
        if "deltas" in src:  # the deltas a value lists, as the keys name them ("0.25")
            return [f"{float(d):g}" for d in np.atleast_1d(self.data[src["deltas"]])]
        pre = src["keys"]
        but = src.get("but", ())
        but = self.ctx[but] if isinstance(but, str) else but
        names = [k[len(pre):] for k in (*self.vals, *(k for k in self.data if k not in self.vals))
                 if k.startswith(pre) and k[len(pre):] not in but]
        names = [src["as"](k) for k in names] if "as" in src else names
        return sorted(names) if src.get("sort") else names

    def each(self, binds: dict):
        """The scopes of an ``each``: ``{"a,b": src}`` binds a and b to each item's two parts."""
        ((names, src),) = binds.items()
        names = [n.strip() for n in names.split(",")]
        for item in self.items(src):
            yield self.but(**dict(zip(names, item if len(names) > 1 else (item,))))


# ---- measures
@measure("mean")
def _mean(s, key):
    return float(np.mean(s.value(key)))


@measure("run_mean_of")
def _run_mean_of(s, key):
    """``value.mean()`` as numpy gives it (a part's value)."""
    return s.value(key).mean()


@measure("std")
def _std(s, key):
    return float(np.std(s.value(key)))


@measure("spread")
def _spread(s, key):
    return spread(s.value(key))


@measure("median")
def _median(s, key):
    return float(np.median(s.value(key)))


@measure("min")
def _min(s, key):
    return np.min(s.value(key))


@measure("run_mean")
def _run_mean(s, key):
    """The mean over runs, per item (a value with one column per item: W₂, W₃, W₄)."""
    return np.asarray(s.value(key)).mean(axis=0)


@measure("largest_run_mean")
def _largest_run_mean(s, key):
    return np.asarray(s.value(key)).mean(axis=0).max()


@measure("column")
def _column(s, key, i):
    """The i-th item of each run's value (a value with one column per item)."""
    return np.asarray(s.value(key), dtype=float)[..., s.number(i)]


@measure("int")
def _int(s, key):
    return int(s.value(key))


@measure("float")
def _float(s, key):
    return float(s.value(key))


@measure("length")
def _length(s, key):
    return len(s.value(key))


@measure("constant")
def _constant(s, name):
    return s.ctx[name]


@measure("item")
def _item(s, name, i):
    return s.ctx[name][i]


@measure("plus")
def _plus(s, a, b):
    return s.number(a) + s.number(b)


@measure("times")
def _times(s, a, b):
    return s.number(a) * s.number(b)


@measure("over")
def _over(s, a, b):
    return s.number(a) / s.number(b)


@measure("count_above")
def _count_above(s, key, threshold):
    return int((np.asarray(s.value(key)) > s.number(threshold)).sum())


@measure("ratio_of_means")
def _ratio_of_means(s, a, b):
    return float(np.mean(s.value(a)) / np.asarray(s.value(b), dtype=float).mean())


@measure("all")
def _all(s, key):
    return np.all(s.value(key))


@measure("both")
def _both(s, a, b):
    return s.value(a) and s.value(b)


@measure("bool")
def _bool(s, key):
    return bool(s.value(key))


@measure("minus")
def _minus(s, a, b):
    return s.number(a) - s.number(b)


@measure("at_most")
def _at_most(s, x, bound):
    return s.value(x) <= s.number(bound)


@measure("at_least")
def _at_least(s, x, bound):
    return s.value(x) >= s.number(bound)


@measure("more_than")
def _more_than(s, x, bound):
    return s.value(x) > s.number(bound)


@measure("every_run_is")
def _every_run_is(s, key, target, items: bool = False):
    """Every run's value is ``target`` (each of its items too, with ``items``), up to rounding."""
    x = np.asarray(s.value(key), dtype=float)
    return np.all(np.abs(x - s.number(target)) <= 1e-12, axis=(0, -1) if items else 0)


@measure("mean_of_runs")
def _mean_of_runs(s, key):
    """The mean over runs, or None on a batch of subsets (a value then has more axes)."""
    x = np.asarray(s.value(key), dtype=float)
    return x.mean() if x.ndim == 1 else None


@measure("highest_mean")
def _highest_mean(s, prefix, name):
    """``prefix + name``'s mean over runs is above every other ``prefix`` value's (per subset)."""
    others = [k for k in s.items({"keys": prefix}) if k != name]
    a = s.key(prefix + name)
    return np.all([a.mean(axis=0) > s.key(prefix + o).mean(axis=0) for o in others], axis=0)


@measure("best")
def _best(s, binds, spec):
    """The item of ``binds`` whose ``spec`` is largest."""
    ((names, _),) = binds.items()
    return max(s.each(binds), key=lambda t: t.eval(spec)).ctx[names]


@measure("least")
def _least(s, binds, spec):
    return min(t.eval(spec) for t in s.each(binds))


@measure("most")
def _most(s, binds, spec):
    return max(t.eval(spec) for t in s.each(binds))


@measure("interval")
def _interval(s, key, digits: int = 3):
    """The mean over runs and its 95 % t-interval, as text: "0.123 [0.100, 0.146]"."""
    m, (lo, hi) = mean_ci(s.value(key))
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


@measure("part")
def _part_of(s, i, field):
    """The ``field`` ("value", "interval") of the run's own i-th part."""
    return s.parts[i][field]


@measure("text")
def _text(s, template, *named):
    """``template`` formatted with the context and ``named`` = ((name, spec), ...), each
    evaluated in turn (a later one may read an earlier one)."""
    for name, spec in named:
        s = s.but(**{name: s.eval(spec)})
    return s.text(template)


@measure("join")
def _join(s, sep, binds, spec):
    """``spec`` for each item of ``binds`` (``{"label": "readings"}``: each reading's values),
    joined by ``sep``."""
    if binds == {"label": "readings"}:
        return sep.join(s.at(lab).eval(spec) for lab in s.labels)
    return sep.join(t.eval(spec) for t in s.each(binds))


@measure("concat")
def _concat(s, *specs):
    return "".join(s.eval(x) for x in specs)


@measure("if")
def _if(s, key, spec, otherwise=""):
    """``spec`` where the values have ``key``, else ``otherwise``."""
    return s.eval(spec) if s.text(key) in s.vals else otherwise


@measure("by")
def _by(s, binds, key, spec):
    """{key: spec} for each item of ``binds``."""
    return {t.text(key): t.eval(spec) for t in s.each(binds)}


@measure("each_value")
def _each_value(s, kind):
    """{name: measure of it} for each of the reading's values."""
    return {k: MEASURES[kind](s, k) for k in s.vals}


@measure("fixed")
def _fixed(s, prefix):
    """{name: int} of the whole-data values named ``prefix`` + name."""
    return {k[len(prefix):]: int(v) for k, v in s.data.items() if k.startswith(prefix)}


@measure("per_reading")
def _per_reading(s, spec):
    """{label: spec evaluated on that reading's values} (marks a ``measured`` entry to merge)."""
    return {lab: s.at(lab).eval(spec) for lab in s.labels}


# ---- parts and readings
def _parts(s: Scope, specs: list) -> list[dict]:
    """The parts of a reading: each spec a part, or ``{"each": binds, "parts": [...]}``."""
    out = []
    for p in specs:
        if "parts" in p:
            for t in s.each(p["each"]):
                out += _parts(t, p["parts"])
        else:
            out.append(_one_part(s, p))
    return out


def _one_part(s: Scope, p: dict) -> dict:
    name, words, test = s.text(p["part"]), s.text(p["rule"]), p["test"]
    fn = PART_TESTS[test]
    if test == "all_of":
        return all_of(name, words, [_one_part(t, p["of"]) for t in s.each(p["each"])])
    if test == "exact":
        return exact(name, words, s.eval(p["ok"]), s.eval(p.get("value")))
    if test == "above":
        return above(name, words, s.value(p["x"]), s.number(p["threshold"]), below=p.get("below", False),
                     or_equal=p.get("or_equal", False))
    if test in ("band", "median_band"):
        return fn(name, words, s.value(p["x"]), *s.number(p["band"]))
    a, b = s.value(p["a"]), s.value(p["b"])
    if test == "greater":
        return greater(name, words, a, b)
    if test == "ratio":
        return ratio_above(name, words, a, b, s.number(p["threshold"]))
    if test == "equivalent" and "alpha_out" in p:
        return equivalent(name, words, a, b, s.number(p["margin"]), alpha_out=s.number(p["alpha_out"]))
    return fn(name, words, a, b, s.number(p["margin"]))


def _scope(cid: str, data: dict) -> Scope:
    """The claim's whole-data scope: its constants, :data:`EQ_MARGIN`, :data:`ALPHA` and its
    ``let`` in the context; per-reading values (:func:`labelled`) where the data has them."""
    from .table import TABLE

    e = TABLE[cid]
    spec = e["judge"]
    s = Scope(data, data, {**e["constants"], "EQ_MARGIN": EQ_MARGIN, "ALPHA": ALPHA})
    if "fixed:labels" in data:
        s.labels, s.per = labelled(data)
        s.vals, s.ctx["own"] = s.per[s.labels[0]], s.labels[0]
    for name, v in spec.get("let", {}).items():
        s = s.but(**{name: s.number(v)})
    return s


def readings_of(cid: str, data: dict) -> dict:
    """:func:`judge`'s readings of ``cid`` on ``data``, from its table entry: each reading
    spec gives one reading (``over`` "own", the run's own values, the default), one per
    other reading of the model (``over`` "others") or one per reading (``over`` "every",
    the first the run's own), each again per item of its ``each``."""
    from .table import TABLE

    s = _scope(cid, data)
    out = {}
    for r in TABLE[cid]["judge"]["readings"]:
        if "if" in r and r["if"] not in s.vals:
            continue
        over = r.get("over", "own")
        labels = [s.ctx.get("own")] if over == "own" else s.labels[1:] if over == "others" else s.labels
        for lab in labels:
            t = s if lab is None else s.at(lab)
            model = model_reading(lab) if lab is not None and lab != s.ctx.get("own") else None
            for u in (t.each(r["each"]) if "each" in r else (t,)):
                reading = {"parts": _parts(u, r["parts"])}
                if over != "own":
                    reading["model"] = model
                words = r.get("words")
                if words and all(u.ctx.get(k) == v for k, v in r.get("words_when", {}).items()):
                    reading["words"] = {k: u.text(v) for k, v in words.items()}
                out[u.text(r["label"])] = reading
    return out


def theorem(cid: str, data: dict) -> tuple[str, list[dict], list[str]]:
    """A theorem's verdict (C14, C15) from its table entry: at each delta of its ``each``
    the ``premises`` and the ``result``, each an exact part; "reproduced" if the result holds
    at every delta whose premises hold, "not reproduced" if it fails at one, "premises not
    met" where they hold at no delta.  Returns (verdict, parts, the deltas tested)."""
    from .table import TABLE

    spec = TABLE[cid]["judge"]
    parts, tested, results = [], [], {}
    for t in _scope(cid, data).each(spec["each"]):
        prem = [_one_part(t, p) for p in spec["premises"]]
        res = _one_part(t, spec["result"])
        parts += prem + [res]
        k = t.ctx["k"]
        if all(p["holds"] for p in prem):
            tested.append(k)
        results[k] = res["holds"]
    if not tested:
        return "premises not met", parts, tested
    return ("reproduced" if all(results[k] for k in tested) else "not reproduced"), parts, tested


class Rule:
    """A claim's rule as :mod:`prlib.paper.claims.stability` applies it: ``from_data(data)``
    its record (``record(cid, data)``), ``readings_of(data)`` its readings (a batch of subsets
    at once; None for a theorem, whose subsets are judged one by one)."""

    def __init__(self, cid: str, record):
        from .table import TABLE

        self.cid, self.constants = cid, TABLE[cid]["constants"]
        self.from_data = lambda data: record(cid, data)
        theorem_kind = TABLE[cid]["judge"].get("kind") == "theorem"
        self.readings_of = None if theorem_kind else (lambda data: readings_of(cid, data))
