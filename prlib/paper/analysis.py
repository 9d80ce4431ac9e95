"""Answers over many reading sets (the factorial of :mod:`prlib.paper.experiments.factorial`):
under which readings each claim holds, which claims hold always or never, the sets where
most hold, and what each reading does to each key number.  Plain Python on records; no run here.

**The record interface.**  An *entry* is one reading set::

    {"name": "wall=endpoint+noise=after",
     "settings": {"wall": "endpoint", "noise": "after", ...},   # every factor's value
     "claims": [{"id": "C2", "verdict": "...", "holds": True,  # or {"C2": {...}, ...}
                 "parts": {"end": {"holds": True}, ...}}, ...],
     "numbers": {"fig2_end_greedy": {"mean": 0.09, "se": 0.01, "n": 10,
                                     "runs": [... one value per run ...]}, ...}}

A claim's ``holds`` is True, False or ``"inconclusive"``; without a ``holds`` of its
own it is read from its ``parts`` (all True: True; any False: False; else
inconclusive), else from its verdict ("reproduced" True, "not reproduced" False).
``runs`` is optional: with it (the same number of runs in every set, run r of every
set drawn from the same streams, as prlib's common random numbers do), intervals are
paired bootstrap intervals over runs; without it, normal intervals from ``se`` taken
as independent across sets.

* :func:`condition`  a claim's shortest exact condition over the readings: the
  fewest terms, then the fewest literals, of a sum of products over the factors'
  values (Quine-McCluskey for multi-valued factors: every prime implicant, then an
  exact minimum cover by branch and bound).  Inconclusive and missing sets are
  don't-cares unless ``inconclusive="false"``.
* :func:`always_never`, :func:`most_claims`, :func:`effects`.
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from statistics import NormalDist

import numpy as np

INCONCLUSIVE = "inconclusive"


# ------------------------------------------------------------------ reading the records
def claim_records(entry: Mapping) -> dict:
    """``{claim id: record}`` of an entry (its ``claims`` a list with ``id`` or a dict)."""
    claims = entry.get("claims", {})
    if isinstance(claims, Mapping):
        return dict(claims)
    return {c["id"]: c for c in claims}


def holds(record: Mapping):
    """True, False or ``"inconclusive"`` (see the module docstring)."""
    if "holds" in record:
        h = record["holds"]
    elif record.get("parts"):
        hs = [holds(p) for p in record["parts"].values()]
        h = True if all(x is True for x in hs) else False if any(x is False for x in hs) else INCONCLUSIVE
    else:
        h = {"reproduced": True, "not reproduced": False}.get(record.get("verdict"), INCONCLUSIVE)
    if h not in (True, False, INCONCLUSIVE):
        raise ValueError(f"holds: must be true, false or {INCONCLUSIVE!r}, got {h!r}")
    return h


def factors_of(entries: Sequence[Mapping]) -> dict:
    """The factors the entries vary, ``{name: values}`` in first-seen order (a
    setting that takes one value in every entry is no factor)."""
    seen: dict = {}
    for e in entries:
        for k, v in e["settings"].items():
            seen.setdefault(k, [])
            if v not in seen[k]:
                seen[k].append(v)
    return {k: tuple(v) for k, v in seen.items() if len(v) > 1}


def _point(entry: Mapping, factors: dict) -> tuple:
    s = entry["settings"]
    try:
        return tuple(factors[f].index(s[f]) for f in factors)
    except (KeyError, ValueError):
        raise ValueError(f"entry {entry.get('name')!r}: settings {s} do not match the factors "
                         f"{factors}") from None


# ------------------------------------------------------------------ exact minimisation
def _members(cube: tuple, sizes: tuple):
    return itertools.product(*[[i for i in range(n) if m >> i & 1] for m, n in zip(cube, sizes)])


def prime_implicants(allowed: set, sizes: tuple) -> list[tuple]:
    """Every prime implicant of the points ``allowed`` (ON and don't-care) of a space of
    multi-valued factors with ``sizes`` values each.  A cube is a tuple of bit masks,
    one per factor (bit i: value i).  Implicants are grown by merging two of them that
    differ in one factor only (their union is then exactly a cube); every implicant is
    reached so; primes are the implicants no other one contains."""
    level = {tuple(1 << i for i in p) for p in allowed}
    implicants = set(level)
    while level:
        new = set()
        for j in range(len(sizes)):
            groups: dict = {}
            for c in level | implicants:
                groups.setdefault(c[:j] + c[j + 1:], set()).add(c[j])
            for rest, masks in groups.items():
                masks = sorted(masks)
                for a, b in itertools.combinations(masks, 2):
                    u = a | b
                    if u != a and u != b:
                        c = rest[:j] + (u,) + rest[j:]
                        if c not in implicants:
                            new.add(c)
        implicants |= new
        level = new
    full = tuple((1 << n) - 1 for n in sizes)
    primes = []
    for c in implicants:
        grows = any(c[:j] + (c[j] | 1 << i,) + c[j + 1:] in implicants
                    for j in range(len(sizes)) if c[j] != full[j]
                    for i in range(sizes[j]) if not c[j] >> i & 1)
        if not grows:
            primes.append(c)
    return sorted(primes)


def _literals(cube: tuple, sizes: tuple) -> int:
    return sum(m != (1 << n) - 1 for m, n in zip(cube, sizes))


def _reduce(left: frozenset, primes: list, covers: dict, lits: dict):
    """Cyclic-core reductions that keep an optimum: take the essential primes (the only
    prime of some point), drop a prime covering no more than another of no more
    literals, drop a point whose primes include all those of another point."""
    forced = []
    while True:
        primes = [p for p in primes if covers[p] & left]
        by_point = {m: frozenset(p for p in primes if m in covers[p]) for m in left}
        essential = {next(iter(ps)) for ps in by_point.values() if len(ps) == 1}
        if essential:
            forced += sorted(essential)
            for p in essential:
                left = left - covers[p]
            continue
        kept = []
        for p in primes:
            cp = covers[p] & left
            if not any(q != p and cp <= covers[q] & left and lits[q] <= lits[p]
                       and (cp != covers[q] & left or lits[q] < lits[p] or q < p) for q in primes):
                kept.append(p)
        pts = sorted(left, key=lambda m: (len(by_point[m]), m))
        drop = set()
        for a, m in enumerate(pts):
            if any(by_point[k] <= by_point[m] for k in pts[:a] if k not in drop):
                drop.add(m)
        if len(kept) == len(primes) and not drop:
            return left, primes, forced
        left, primes = left - drop, kept


def minimum_cover(on: set, primes: list[tuple], sizes: tuple) -> list[tuple]:
    """The fewest primes covering every point of ``on``, then the fewest literals among
    them (exact: essential primes and dominance, then branch and bound over the
    uncovered point with the fewest primes)."""
    covers = {p: frozenset(m for m in _members(p, sizes) if m in on) for p in primes}
    lits = {p: _literals(p, sizes) for p in primes}
    best = [None, (math.inf, math.inf)]

    def search(left: frozenset, primes: list, chosen: list):
        left, primes, forced = _reduce(left, primes, covers, lits)
        chosen = chosen + forced
        terms, nlits = len(chosen), sum(lits[p] for p in chosen)
        if not left:
            if (terms, nlits) < best[1]:
                best[0], best[1] = chosen, (terms, nlits)
            return
        widest = max(len(covers[p] & left) for p in primes)
        if (terms + math.ceil(len(left) / widest), nlits) >= best[1]:
            return
        point = min(left, key=lambda m: (sum(m in covers[p] for p in primes), m))
        options = sorted((p for p in primes if point in covers[p]),
                         key=lambda p: (-len(covers[p] & left), lits[p], p))
        for p in options:
            search(left - covers[p], [q for q in primes if q != p], chosen + [p])

    search(frozenset(on), list(primes), [])
    return sorted(best[0] or [])


def _term(cube: tuple, factors: dict) -> str:
    parts = []
    for (f, values), m in zip(factors.items(), cube):
        inside = [v for i, v in enumerate(values) if m >> i & 1]
        if len(inside) == len(values):
            continue
        out = [v for v in values if v not in inside]
        if len(inside) == 1:
            parts.append(f"{f}={inside[0]}")
        elif len(out) == 1:
            parts.append(f"{f}≠{out[0]}")
        else:
            parts.append(f"{f}∈{{{', '.join(map(str, inside))}}}")
    return " and ".join(parts) or "always"


def condition(entries: Sequence[Mapping], claim: str, factors: dict | None = None,
              inconclusive: str = "dont-care") -> dict:
    """The shortest exact condition over ``factors`` (default :func:`factors_of`) under
    which ``claim`` holds: ``{"condition": "wall=endpoint and noise≠after" | "always" |
    "never", "terms": [...], "holds", "fails", "inconclusive", "missing": counts}``.
    It is true on every set where the claim holds and false on every set where it fails;
    inconclusive sets and combinations not run are don't-cares (``inconclusive="false"``:
    inconclusive counts as failing)."""
    if inconclusive not in ("dont-care", "false"):
        raise ValueError(f"inconclusive: must be 'dont-care' or 'false', got {inconclusive!r}")
    factors = factors_of(entries) if factors is None else dict(factors)
    sizes = tuple(len(v) for v in factors.values())
    on, off, dc = set(), set(), set()
    for e in entries:
        rec = claim_records(e).get(claim)
        if rec is None:
            continue
        p, h = _point(e, factors), holds(rec)
        if p in on | off | dc:
            raise ValueError(f"condition: two entries share the settings of {e.get('name')!r}")
        (on if h is True else off if h is False or inconclusive == "false" else dc).add(p)
    space = math.prod(sizes)
    out = {"holds": len(on), "fails": len(off), "inconclusive": len(dc) if inconclusive == "dont-care" else 0,
           "missing": space - len(on) - len(off) - len(dc)}
    if not on:
        return {"condition": "never", "terms": [], **out}
    allowed = set(itertools.product(*map(range, sizes))) - off
    if not off:
        return {"condition": "always", "terms": ["always"], **out}
    cover = minimum_cover(on, prime_implicants(allowed, sizes), sizes)
    terms = [_term(c, factors) for c in cover]
    return {"condition": " or ".join(f"({t})" if len(terms) > 1 and " and " in t else t for t in terms),
            "terms": terms, **out}


def satisfies(settings: Mapping, terms: Sequence[str]) -> bool:
    """Whether ``settings`` satisfy a condition given as :func:`condition`'s ``terms``
    (an evaluator of the printed words, independent of the minimisation)."""
    def literal(lit: str) -> bool:
        if "≠" in lit:
            f, v = lit.split("≠")
            return str(settings[f]) != v
        if "∈" in lit:
            f, vs = lit.split("∈")
            return str(settings[f]) in [x.strip() for x in vs.strip("{}").split(",")]
        f, v = lit.split("=")
        return str(settings[f]) == v

    return any(t == "always" or all(literal(x) for x in t.split(" and ")) for t in terms)


# ------------------------------------------------------------------ claims over the sets
def always_never(entries: Sequence[Mapping]) -> dict:
    """``{"all": claims that hold under every set, "none": under no set}`` (a claim
    inconclusive under some set is in neither)."""
    ids = list(dict.fromkeys(c for e in entries for c in claim_records(e)))
    table = {c: [holds(claim_records(e)[c]) for e in entries if c in claim_records(e)] for c in ids}
    return {"all": [c for c, h in table.items() if h and all(x is True for x in h)],
            "none": [c for c, h in table.items() if h and all(x is False for x in h)]}


def most_claims(entries: Sequence[Mapping]) -> dict:
    """The sets under which the most claims hold: ``{"count", "sets": [names]}``."""
    counts = [sum(holds(r) is True for r in claim_records(e).values()) for e in entries]
    top = max(counts, default=0)
    return {"count": top, "sets": [e["name"] for e, n in zip(entries, counts) if n == top]}


# ------------------------------------------------------------------ effects
def _values(entries, key):
    nums = [e["numbers"][key] for e in entries]
    runs = [n.get("runs") for n in nums]
    paired = all(r is not None for r in runs) and len({len(r) for r in runs}) == 1 and len(runs[0]) > 1
    if paired:
        return np.array(runs, dtype=float), True
    return np.array([[n["mean"]] for n in nums], dtype=float), np.array([n["se"] for n in nums], dtype=float)


def _interval(w: np.ndarray, Y: np.ndarray, se, level: float, boot: int, seed: int) -> dict:
    """The contrast sum_i w_i mean_i with its interval (no BLAS: plain sums)."""
    per_run = (w[:, None] * Y).sum(axis=0)
    est = float(per_run.mean())
    if se is True:  # paired over runs: bootstrap the runs, jointly in every set
        R = per_run.shape[0]
        idx = np.random.default_rng(seed).integers(0, R, size=(boot, R))
        means = np.sort(per_run[idx].mean(axis=1))
        lo = means[int(math.floor((1 - level) / 2 * (boot - 1)))]
        hi = means[int(math.ceil((1 + level) / 2 * (boot - 1)))]
        return {"effect": est, "low": float(lo), "high": float(hi), "interval": "paired bootstrap over runs"}
    z = NormalDist().inv_cdf(0.5 + level / 2)
    half = z * math.sqrt(float((w ** 2 * se ** 2).sum()))
    return {"effect": est, "low": est - half, "high": est + half, "interval": "normal, independent sets"}


def effects(entries: Sequence[Mapping], key: str, factors: dict | None = None,
            level: float = 0.95, boot: int = 2000, seed: int = 0) -> dict:
    """Main effects and two-way interactions of every factor on the key number ``key``.

    Needs a full factorial over ``factors`` (every combination once).  The main effect
    of ``f = v`` is the mean of ``key`` over the sets with f = v minus that over the
    sets with f at its default (its first value), averaged over every other factor.
    The interaction of ``f = v`` and ``g = w`` is the difference of differences
    (y[v, w] - y[v, 0]) - (y[0, w] - y[0, 0]), each cell averaged over the other
    factors.  Returns ``{"main": {"f=v": {...}}, "interaction": {"f=v × g=w": {...}}}``,
    each ``{"effect", "low", "high", "interval"}``."""
    factors = factors_of(entries) if factors is None else dict(factors)
    pts = [_point(e, factors) for e in entries]
    if sorted(pts) != sorted(itertools.product(*[range(len(v)) for v in factors.values()])):
        raise ValueError("effects: the entries are not a full factorial over "
                         f"{', '.join(factors)} (each combination exactly once)")
    P = np.array(pts)
    Y, se = _values(entries, key)
    names = list(factors)

    def cell(conds):
        m = np.ones(len(P), bool)
        for j, i in conds:
            m &= P[:, j] == i
        return m.astype(float) / m.sum()

    main, inter = {}, {}
    for j, f in enumerate(names):
        for i in range(1, len(factors[f])):
            w = cell([(j, i)]) - cell([(j, 0)])
            main[f"{f}={factors[f][i]}"] = _interval(w, Y, se, level, boot, seed)
    for (j, f), (k, g) in itertools.combinations(enumerate(names), 2):
        for i in range(1, len(factors[f])):
            for l in range(1, len(factors[g])):
                w = (cell([(j, i), (k, l)]) - cell([(j, i), (k, 0)])
                     - cell([(j, 0), (k, l)]) + cell([(j, 0), (k, 0)]))
                inter[f"{f}={factors[f][i]} × {g}={factors[g][l]}"] = _interval(w, Y, se, level, boot, seed)
    return {"main": main, "interaction": inter}
