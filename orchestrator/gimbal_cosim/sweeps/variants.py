"""The variant blocks of a sweep file: ``grid``, ``list`` and ``random``.

:func:`read_sweep` reads the file and expands each block into its variants'
override values, each value with the ``(file, line)`` it was written at, so
that a problem a value causes is reported there. A ``grid`` is the product of
its axes (last key fastest); a ``random`` block draws sample ``i`` from its own
generator seeded with ``(seed, i)``.

The variants are counted before any is expanded (a grid's product of its
axes' lengths, a ``range`` or ``linspace`` by its arguments, a random block by
its ``samples``), and a sweep of more than :data:`MAX_VARIANTS` is refused at
once, naming the limit: the sweep file's ``max_variants`` raises it, and so
does the caller (``load_sweep(..., max_variants=N)``, ``gimbal-cosim sweep
--max-variants N``), whose value comes first.
"""
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..scenario.fields import unknown_keys
from ..scenario.problems import Problems
from ..scenario.yamlmarks import MarkedDict, MarkedList, read_marked

SWEEP_KEYS = ("description", "scenario", "set", "grid", "list", "random", "plot", "max_variants")
#: Variants a sweep may have unless raised: each is a whole co-simulation (seconds to
#: minutes) and checked against the FMUs before anything runs (about 1.5 ms each).
MAX_VARIANTS = 10_000
RANDOM_KEYS = ("samples", "seed", "parameters")
#: Distributions of ``random.parameters``: name -> number of arguments.
DISTRIBUTIONS = {"uniform": 2, "loguniform": 2, "normal": 2, "integers": 2, "choice": None}
#: Generated value lists of a ``grid`` entry: name -> allowed numbers of arguments.
GENERATORS = {"range": (2, 3), "linspace": (3,)}


def scalar_ok(v: object) -> bool:
    """A value a sweep may give an override: a number, text or true/false."""
    return isinstance(v, (bool, int, str)) or (isinstance(v, float) and math.isfinite(v))


def _integer(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _number(v) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool)) and math.isfinite(v)


@dataclass
class _Block:
    """A variant block counted, not yet expanded: ``expand()`` gives its items."""

    origin: str
    count: int
    where: tuple
    expand: Callable[[], list]
    detail: str = ""          # what it is, for messages: "a 5 x 4 grid"


def _range_count(r: range) -> int:
    """``len(r)``, which overflows for a range of more than 2**63 values."""
    return max(0, (r.stop - r.start + r.step - (1 if r.step > 0 else -1)) // r.step)


def _grid_values(spec, where: tuple, fld: str, problems: Problems) -> tuple | None:
    """A grid entry as ``(count, expand)``: a list of scalars (those that are sound), or
    ``{range: [...]}`` / ``{linspace: [...]}`` counted from its arguments; None (a problem
    reported) if malformed."""
    if isinstance(spec, MarkedList):
        if not spec:
            problems.add(where, fld, "empty list of values")
        out = []
        for i, v in enumerate(spec):
            if not scalar_ok(v):
                problems.add(spec.at(i), f"{fld}[{i}]", f"must be a number, text or true/false, got {v!r}")
            else:
                out.append((v, spec.at(i)))
        return len(out), lambda: out
    if isinstance(spec, MarkedDict) and len(spec) == 1 and next(iter(spec)) in GENERATORS:
        name, args = next(iter(spec.items()))
        at = spec.at(name)
        if not isinstance(args, list) or len(args) not in GENERATORS[name] or not all(_number(a) for a in args):
            problems.add(at, f"{fld}.{name}", f"must be a list of {' or '.join(map(str, GENERATORS[name]))} numbers")
            return None
        if name == "range":
            if not all(_integer(a) for a in args):
                problems.add(at, f"{fld}.range", "takes integers: [start, stop] or [start, stop, step] (stop excluded)")
                return None
            if len(args) == 3 and args[2] == 0:
                problems.add(at, f"{fld}.range", "step must not be 0")
                return None
            values = range(*args)
            count, expand = _range_count(values), lambda: [(v, at) for v in values]
        else:
            a, b, n = args
            if not _integer(n) or n < 1:
                problems.add(at, f"{fld}.linspace", f"the count must be an integer >= 1, got {n!r}")
                return None
            if not math.isfinite(b - a):
                problems.add(at, f"{fld}.linspace", f"the span {b!r} - {a!r} is beyond the range of a double")
                return None
            count, expand = n, lambda: [(float(x), at) for x in np.linspace(a, b, n)]
        if not count:
            problems.add(at, f"{fld}.{name}", f"gives no values: {args}")
        return count, expand
    problems.add(where, fld, "must be a list of values, {range: [start, stop, step]} or {linspace: [a, b, n]}")
    return None


def _distribution(spec, where: tuple, fld: str, problems: Problems) -> tuple | None:
    """``(name, args)`` of a ``random.parameters`` entry, or None."""
    if not (isinstance(spec, MarkedDict) and len(spec) == 1 and next(iter(spec)) in DISTRIBUTIONS):
        problems.add(where, fld, "must be one of " + ", ".join(f"{{{d}: [...]}}" for d in DISTRIBUTIONS))
        return None
    name, args = next(iter(spec.items()))
    at = spec.at(name)
    if name == "choice":
        if not isinstance(args, list) or not args or not all(scalar_ok(a) for a in args):
            problems.add(at, f"{fld}.choice", "must be a non-empty list of values")
            return None
        return name, list(args)
    if not isinstance(args, list) or len(args) != 2 or not all(_number(a) for a in args):
        problems.add(at, f"{fld}.{name}", "must be a list of two numbers")
        return None
    a, b = args
    if name == "integers" and not (_integer(a) and _integer(b) and a <= b):
        problems.add(at, f"{fld}.integers", f"must be two integers low <= high (both included), got {args}")
        return None
    if name == "integers" and not -(1 << 63) <= a <= b < (1 << 63):
        problems.add(at, f"{fld}.integers", f"draws 64-bit signed integers: both ends within [-2**63, 2**63 - 1], "
                     f"got {args}")
        return None
    if name in ("uniform", "loguniform") and not a < b:
        problems.add(at, f"{fld}.{name}", f"needs low < high, got {args}")
        return None
    if name == "uniform" and not math.isfinite(b - a):
        problems.add(at, f"{fld}.uniform", f"the span {b!r} - {a!r} is beyond the range of a double")
        return None
    if name == "loguniform" and not a > 0:
        problems.add(at, f"{fld}.loguniform", f"needs low > 0, got {args}")
        return None
    if name == "normal" and not b >= 0:
        problems.add(at, f"{fld}.normal", f"the standard deviation must be >= 0, got {b}")
        return None
    return name, [a, b]


def draw(rng: np.random.Generator, dist: tuple) -> object:
    """One value of ``dist`` = ``(name, args)`` from the numpy Generator ``rng``."""
    name, args = dist
    if name == "uniform":
        return float(rng.uniform(*args))
    if name == "loguniform":
        return float(math.exp(rng.uniform(math.log(args[0]), math.log(args[1]))))
    if name == "normal":
        return float(rng.normal(*args))
    if name == "integers":
        return int(rng.integers(args[0], args[1], endpoint=True))
    return args[int(rng.integers(len(args)))]


def random_samples(seed: int, count: int, dists: dict) -> list:
    """``count`` samples of ``dists`` (key -> distribution), as a list of dicts.

    Sample ``i`` is drawn from its own generator seeded with ``(seed, i)``, in
    the keys' order, so it does not depend on ``count``: a sweep extended from
    50 to 100 samples keeps its first 50 variants (and their cached results).
    """
    out = []
    for i in range(count):
        rng = np.random.default_rng(np.random.SeedSequence([seed, i]))
        out.append({k: draw(rng, d) for k, d in dists.items()})
    return out


def read_sweep(path: Path, problems: Problems, max_variants: int | None = None) -> tuple:
    """The sweep document and its variant blocks: ``(doc, blocks)``.

    Parameters
    ----------
    max_variants : int, optional
        The most variants the sweep may have; None: the file's ``max_variants``,
        else :data:`MAX_VARIANTS`.

    Returns
    -------
    (doc, blocks)
        ``doc`` is the marked sweep document (None if the file cannot be
        used, or has more variants than the limit); ``blocks`` a list of
        ``(origin, [{key: (value, (file, line))}])``, origin ``grid``,
        ``list`` or ``random``, in that order.
    """
    loaded = read_marked(path, problems)
    if loaded is None:
        return None, []
    doc = loaded.data
    if not isinstance(doc, MarkedDict):
        problems.add((str(path), 1), "(top level)", "must be a mapping (scenario, set, grid, list, random, plot)")
        return None, []
    unknown_keys(doc, SWEEP_KEYS, problems, "")
    limit = _limit(doc, problems, max_variants)
    counted = []
    for origin, read in (("grid", _grid), ("list", _list), ("random", _random)):
        if doc.get(origin) is not None:
            block = read(doc, problems)
            if block is not None:
                counted.append(block)
    total = sum(b.count for b in counted)
    if total > limit:
        biggest = max(counted, key=lambda b: b.count)
        problems.add(biggest.where, biggest.origin,
                     f"the sweep has {total} variants ({', '.join(b.detail for b in counted if b.count)}), "
                     f"more than the limit of {limit} "
                     "(max_variants); raise it with max_variants: N in the sweep file, gimbal-cosim sweep "
                     "--max-variants N or load_sweep(..., max_variants=N)")
        return None, []
    return doc, [(b.origin, b.expand()) for b in counted]


def _limit(doc: MarkedDict, problems: Problems, max_variants: int | None) -> int:
    """The most variants: the caller's, else the file's ``max_variants``, else :data:`MAX_VARIANTS`."""
    if max_variants is not None:
        if not _integer(max_variants) or max_variants < 1:
            raise ValueError(f"max_variants must be an integer >= 1, got {max_variants!r}")
        return max_variants
    n = doc.get("max_variants")
    if n is None:
        return MAX_VARIANTS
    if not _integer(n) or n < 1:
        problems.add(doc.at("max_variants"), "max_variants", f"must be an integer >= 1, got {n!r}")
        return MAX_VARIANTS
    return n


def _grid(doc: MarkedDict, problems: Problems) -> _Block | None:
    grid = doc["grid"]
    if not isinstance(grid, MarkedDict) or not grid:
        problems.add(doc.at("grid"), "grid", "must be a mapping of override -> list of values")
        return None
    axes = [(k, _grid_values(spec, grid.at(k), f"grid.{k}", problems) or (0, list)) for k, spec in grid.items()]
    counts = [n for _k, (n, _e) in axes]

    def expand():
        if not all(counts):
            return []
        values = [[(k, v, w) for v, w in e()] for k, (_n, e) in axes]
        return [{k: (v, w) for k, v, w in combo} for combo in itertools.product(*values)]

    return _Block("grid", math.prod(counts), doc.at("grid"), expand, f"a {' x '.join(map(str, counts))} grid")


def _list(doc: MarkedDict, problems: Problems) -> _Block:
    lst, items = doc["list"], []
    if not isinstance(lst, MarkedList) or not lst:
        problems.add(doc.at("list"), "list", "must be a non-empty list of mappings override -> value")
        return _Block("list", 0, doc.at("list"), lambda: items)
    for i, item in enumerate(lst):
        if not isinstance(item, MarkedDict) or not item:
            problems.add(lst.at(i), f"list[{i}]", "must be a mapping override -> value")
            continue
        for k, v in item.items():
            if not scalar_ok(v):
                problems.add(item.at(k), f"list[{i}].{k}", f"must be a number, text or true/false, got {v!r}")
        items.append({k: (v, item.at(k)) for k, v in item.items()})
    return _Block("list", len(items), doc.at("list"), lambda: items, f"{len(items)} listed")


def _random(doc: MarkedDict, problems: Problems) -> _Block | None:
    rnd = doc["random"]
    if not isinstance(rnd, MarkedDict):
        problems.add(doc.at("random"), "random", "must be a mapping (samples, seed, parameters)")
        return None
    unknown_keys(rnd, RANDOM_KEYS, problems, "random.")
    n, seed = rnd.get("samples"), rnd.get("seed")
    ok = True
    if not _integer(n) or n < 1:
        problems.add(rnd.at("samples"), "random.samples", f"must be an integer >= 1, got {n!r}")
        ok = False
    if not _integer(seed) or seed < 0:
        problems.add(rnd.at("seed"), "random.seed",
                     "must be an integer >= 0 (random samples are always seeded)" if seed is not None
                     else "missing (random samples are always seeded)")
        ok = False
    params = rnd.get("parameters")
    dists = {}
    if not isinstance(params, MarkedDict) or not params:
        problems.add(rnd.at("parameters"), "random.parameters", "must be a mapping override -> distribution")
        ok = False
    else:
        for k, spec in params.items():
            dists[k] = _distribution(spec, params.at(k), f"random.parameters.{k}", problems)
            ok = ok and dists[k] is not None
    if not ok:
        return None

    def expand():
        samples = random_samples(seed, n, dists)
        for k in dists:
            bad = [i for i, s in enumerate(samples) if not scalar_ok(s[k])]
            if bad:
                which = ", ".join(map(str, bad[:5])) + (", ..." if len(bad) > 5 else "")
                problems.add(params.at(k), f"random.parameters.{k}",
                             f"samples {which} ({len(bad)} of {n}) drew {samples[bad[0]][k]!r}: the distribution "
                             "reaches beyond the range of a double")
        return [{k: (v, params.at(k)) for k, v in s.items()} for s in samples]

    return _Block("random", n, rnd.at("samples"), expand, f"{n} random samples")


__all__ = ["read_sweep", "random_samples", "draw", "scalar_ok", "MAX_VARIANTS", "SWEEP_KEYS", "RANDOM_KEYS",
           "DISTRIBUTIONS", "GENERATORS"]
