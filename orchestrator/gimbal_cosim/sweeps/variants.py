"""The variant blocks of a sweep file: ``grid``, ``list`` and ``random``.

:func:`read_sweep` reads the file and expands each block into its variants'
override values, each value with the ``(file, line)`` it was written at, so
that a problem a value causes is reported there. A ``grid`` is the product of
its axes (last key fastest); a ``random`` block draws sample ``i`` from its own
generator seeded with ``(seed, i)``.
"""
import itertools
import math
from pathlib import Path

import numpy as np
import yaml

from ..scenario.fields import unknown_keys
from ..scenario.problems import Problems
from ..scenario.yamlmarks import MarkedDict, MarkedList, load_marked

SWEEP_KEYS = ("description", "scenario", "set", "grid", "list", "random", "plot")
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


def _grid_values(spec, where: tuple, fld: str, problems: Problems) -> list:
    """A grid entry's values: a list of scalars, or ``{range: [...]}`` / ``{linspace: [...]}``."""
    if isinstance(spec, MarkedList):
        if not spec:
            problems.add(where, fld, "empty list of values")
        out = []
        for i, v in enumerate(spec):
            if not scalar_ok(v):
                problems.add(spec.at(i), f"{fld}[{i}]", f"must be a number, text or true/false, got {v!r}")
            else:
                out.append((v, spec.at(i)))
        return out
    if isinstance(spec, MarkedDict) and len(spec) == 1 and next(iter(spec)) in GENERATORS:
        name, args = next(iter(spec.items()))
        at = spec.at(name)
        if not isinstance(args, list) or len(args) not in GENERATORS[name] or not all(_number(a) for a in args):
            problems.add(at, f"{fld}.{name}", f"must be a list of {' or '.join(map(str, GENERATORS[name]))} numbers")
            return []
        if name == "range":
            if not all(_integer(a) for a in args):
                problems.add(at, f"{fld}.range", "takes integers: [start, stop] or [start, stop, step] (stop excluded)")
                return []
            if len(args) == 3 and args[2] == 0:
                problems.add(at, f"{fld}.range", "step must not be 0")
                return []
            vals = list(range(*args))
        else:
            a, b, n = args
            if not _integer(n) or n < 1:
                problems.add(at, f"{fld}.linspace", f"the count must be an integer >= 1, got {n!r}")
                return []
            vals = [float(x) for x in np.linspace(a, b, n)]
        if not vals:
            problems.add(at, f"{fld}.{name}", f"gives no values: {args}")
        return [(v, at) for v in vals]
    problems.add(where, fld, "must be a list of values, {range: [start, stop, step]} or {linspace: [a, b, n]}")
    return []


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
    if name in ("uniform", "loguniform") and not a < b:
        problems.add(at, f"{fld}.{name}", f"needs low < high, got {args}")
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


def read_sweep(path: Path, problems: Problems) -> tuple:
    """The sweep document and its variant blocks: ``(doc, blocks)``.

    Returns
    -------
    (doc, blocks)
        ``doc`` is the marked sweep document (None if the file cannot be
        used); ``blocks`` a list of ``(origin, [{key: (value, (file, line))}])``,
        origin ``grid``, ``list`` or ``random``, in that order.
    """
    try:
        doc, dups = load_marked(path)
    except OSError as exc:
        problems.add((str(path), 0), "file", f"cannot read: {exc.strerror or exc}")
        return None, []
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problems.add((str(path), mark.line + 1 if mark else 0), "yaml", f"syntax error: {getattr(exc, 'problem', exc)}")
        return None, []
    for where, key in dups:
        problems.add(where, str(key), "duplicate key")
    if not isinstance(doc, MarkedDict):
        problems.add((str(path), 1), "(top level)", "must be a mapping (scenario, set, grid, list, random, plot)")
        return None, []
    unknown_keys(doc, SWEEP_KEYS, problems, "")
    blocks = []
    for origin, read in (("grid", _grid), ("list", _list), ("random", _random)):
        if doc.get(origin) is not None:
            items = read(doc, problems)
            if items is not None:
                blocks.append((origin, items))
    return doc, blocks


def _grid(doc: MarkedDict, problems: Problems) -> list | None:
    grid = doc["grid"]
    if not isinstance(grid, MarkedDict) or not grid:
        problems.add(doc.at("grid"), "grid", "must be a mapping of override -> list of values")
        return None
    axes = [[(k, v, w) for v, w in _grid_values(spec, grid.at(k), f"grid.{k}", problems)]
            for k, spec in grid.items()]
    return [{k: (v, w) for k, v, w in combo} for combo in itertools.product(*axes)]


def _list(doc: MarkedDict, problems: Problems) -> list:
    lst, items = doc["list"], []
    if not isinstance(lst, MarkedList) or not lst:
        problems.add(doc.at("list"), "list", "must be a non-empty list of mappings override -> value")
        return items
    for i, item in enumerate(lst):
        if not isinstance(item, MarkedDict) or not item:
            problems.add(lst.at(i), f"list[{i}]", "must be a mapping override -> value")
            continue
        for k, v in item.items():
            if not scalar_ok(v):
                problems.add(item.at(k), f"list[{i}].{k}", f"must be a number, text or true/false, got {v!r}")
        items.append({k: (v, item.at(k)) for k, v in item.items()})
    return items


def _random(doc: MarkedDict, problems: Problems) -> list | None:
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
    return [{k: (v, params.at(k)) for k, v in s.items()} for s in random_samples(seed, n, dists)]


__all__ = ["read_sweep", "random_samples", "draw", "scalar_ok", "SWEEP_KEYS", "RANDOM_KEYS", "DISTRIBUTIONS",
           "GENERATORS"]
