"""Scenario files: loading, ``include`` merging and the structural checks.

A scenario is YAML (docs/SCENARIOS.md is the reference). It may ``include``
system files (the standard wiring) and override them; the result is checked
for unknown keys, wrong types and missing fields here, and against the FMUs'
model descriptions in :mod:`gimbal_cosim.scenario.system`. Every problem is collected
with its file, line and field, and all of them are raised at once as a
:class:`ScenarioError`.

Merging (an included file first, the including file on top): mappings merge
key by key, recursively; ``connections`` lists are concatenated; a
``disconnect`` list removes connections; every other value is replaced.
Paths (``include``, ``fmu``, reference files) resolve relative to the file in
which they are written.
"""
import math
from pathlib import Path

import yaml

from gimbal_common.errors import GimbalCosimError

from ..master.algorithms import COUPLINGS
from ..master.manipulators import ACTIONS
from ..results import derived as derived_mod
from ..timebase import seconds, to_ns
from .problems import Problem, Problems, ScenarioError
from .specs import (ConnectionSpec, DerivedSpec, EventSpec, InstanceSpec, MetricSpec, PlotSpec, ReferenceSpec,
                    Scenario)
from .yamlmarks import MarkedDict, MarkedList, load_marked

TOP_KEYS = ("include", "description", "start_time", "stop_time", "instances", "connections",
            "disconnect", "algorithm", "events", "record", "derived", "expect", "plots")
INSTANCE_KEYS = ("fmu", "step", "parameters", "start", "separate_process")
ALGORITHM_KEYS = ("coupling", "order", "base_step")
EVENT_KEYS = ("time", "instance", "variable", "action", "value")
RECORD_KEYS = ("interval", "signals")
EXPECT_KEYS = ("metrics", "reference")
METRIC_FIXED_KEYS = ("metric", "signal", "minus", "min", "max")
REFERENCE_KEYS = ("file", "signals", "time_tol", "value_tol", "rel_tol")
PLOT_KEYS = ("title", "signals", "ylabel", "file", "x", "equal_axes", "t_from")
DERIVED_KEYS = ("name", "function", "args", "scale", "unit")


# ------------------------------------------------------------------ loading
def _load_file(path, problems, stack):
    path = Path(path).resolve()
    if path in stack:
        problems.add(None, "include", f"include cycle: {' -> '.join(str(p) for p in stack + [path])}")
        return MarkedDict(where=(str(path), 1))
    try:
        data, dups = load_marked(path)
    except OSError as exc:
        problems.add((str(path), 0), "file", f"cannot read: {exc.strerror or exc}")
        return MarkedDict(where=(str(path), 0))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else 0
        problems.add((str(path), line), "yaml", f"syntax error: {getattr(exc, 'problem', exc)}")
        return MarkedDict(where=(str(path), line))
    for where, key in dups:
        problems.add(where, str(key), "duplicate key")
    if data is None:
        data = MarkedDict(where=(str(path), 1))
    if not isinstance(data, MarkedDict):
        problems.add((str(path), 1), "(top level)", "must be a mapping")
        return MarkedDict(where=(str(path), 1))
    includes = data.get("include", [])
    if isinstance(includes, str):
        includes = [includes]
    merged = MarkedDict(where=data.where)
    if not isinstance(includes, list):
        problems.add(data.at("include"), "include", "must be a file name or a list of them")
        includes = []
    for inc in includes:
        if not isinstance(inc, str):
            problems.add(data.at("include"), "include", f"not a file name: {inc!r}")
            continue
        sub = _load_file(path.parent / inc, problems, stack + [path])
        merged = _merge(merged, sub, problems)
    own = MarkedDict(where=data.where)
    for k, v in data.items():
        if k != "include":
            own[k] = v
            own.key_where[k] = data.at(k)
    return _merge(merged, own, problems)


def _merge(base, top, problems, path=""):
    out = MarkedDict(where=top.where or base.where)
    for k, v in base.items():
        out[k] = v
        out.key_where[k] = base.at(k)
    for k, v in top.items():
        if k == "connections" and not path and isinstance(out.get(k), list) and isinstance(v, list):
            merged = MarkedList(where=v.where)
            for src in (out[k], v):
                for i, item in enumerate(src):
                    merged.append(item)
                    merged.item_where.append(src.at(i) if isinstance(src, MarkedList) else src.where)
            out[k] = merged
        elif isinstance(out.get(k), MarkedDict) and isinstance(v, MarkedDict):
            out[k] = _merge(out[k], v, problems, f"{path}{k}.")
        else:
            out[k] = v
        out.key_where[k] = top.at(k)
    return out


# ------------------------------------------------------------------ checks
def _number(d, key, problems, fld, required=False, positive=False, non_negative=False, default=None):
    if key not in d:
        if required:
            problems.add(d.where, fld, "missing")
        return default
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        problems.add(d.at(key), fld, f"must be a finite number, got {v!r}")
        return default
    if positive and not v > 0:
        problems.add(d.at(key), fld, f"must be > 0, got {v!r}")
        return default
    if non_negative and v < 0:
        problems.add(d.at(key), fld, f"must be >= 0, got {v!r}")
        return default
    return float(v)


def unknown_keys(d, allowed, problems, prefix):
    for k in d:
        if k not in allowed:
            problems.add(d.at(k), f"{prefix}{k}", f"unknown key (allowed: {', '.join(allowed)})")


def _mapping(d, key, problems, fld):
    v = d.get(key)
    if v is None:
        return MarkedDict(where=d.at(key))
    if not isinstance(v, MarkedDict):
        problems.add(d.at(key), fld, "must be a mapping")
        return MarkedDict(where=d.at(key))
    return v


def _list(d, key, problems, fld):
    v = d.get(key)
    if v is None:
        return MarkedList(where=d.at(key))
    if not isinstance(v, MarkedList):
        problems.add(d.at(key), fld, "must be a list")
        return MarkedList(where=d.at(key))
    return v


def parse_connection(text):
    """``"a.x -> b.y"`` to ``(("a", "x"), ("b", "y"))``, or None if malformed."""
    if not isinstance(text, str) or text.count("->") != 1:
        return None
    left, right = (s.strip() for s in text.split("->"))
    ends = []
    for side in (left, right):
        inst, dot, var = side.partition(".")
        if not dot or not inst or not var or " " in side:
            return None
        ends.append((inst, var))
    return tuple(ends)


def parse_signal(text):
    """``"inst.var"`` to ``("inst", "var")``, or None."""
    if not isinstance(text, str):
        return None
    inst, dot, var = text.partition(".")
    return (inst, var) if dot and inst and var and " " not in text else None


def load_scenario(path, metric_arguments=None, problems=None, fmu_dir=None):
    """Load, merge and structurally check a scenario file.

    Parameters
    ----------
    path : str or Path
    metric_arguments : dict, optional
        ``{metric name: set of keyword names}`` accepted in ``expect.metrics``
        (from :func:`gimbal_cosim.results.metrics.describe`); unknown names are errors.

    problems : Problems, optional
        Collect the problems here instead of raising them, so that the
        checks against the FMUs can add theirs and all are reported at once.
    fmu_dir : Path, optional
        Take each FMU of that file name from this directory instead (tests
        run the scenarios on FMUs freshly built into a temporary directory).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        With every problem found (unless ``problems`` is given).
    """
    path = Path(path).resolve()
    collect = problems is not None
    problems = problems if collect else Problems()
    if not path.is_file():
        problems.add((str(path), 0), "file", "no such scenario file")
        raise ScenarioError(problems.items)
    d = _load_file(path, problems, [])
    unknown_keys(d, TOP_KEYS, problems, "")

    start_time = _number(d, "start_time", problems, "start_time", non_negative=True, default=0.0)
    stop_time = _number(d, "stop_time", problems, "stop_time", required=True, positive=True)
    if stop_time is not None and start_time is not None and stop_time <= start_time:
        problems.add(d.at("stop_time"), "stop_time", f"must be after start_time ({start_time})")
    description = d.get("description", "")
    if not isinstance(description, str):
        problems.add(d.at("description"), "description", "must be text")
        description = ""

    # instances
    instances = {}
    inst_map = _mapping(d, "instances", problems, "instances")
    if not inst_map:
        problems.add(d.at("instances") or d.where, "instances", "no instances")
    for name, spec in inst_map.items():
        fld = f"instances.{name}"
        if not isinstance(name, str) or not name.isidentifier():
            problems.add(inst_map.at(name), fld, "instance names must be identifiers (letters, digits, _)")
            continue
        if name == derived_mod.PREFIX:
            problems.add(inst_map.at(name), fld, f"{name!r} is reserved for derived signals (derived.<name>)")
            continue
        if not isinstance(spec, MarkedDict):
            problems.add(inst_map.at(name), fld, "must be a mapping with fmu and step")
            continue
        unknown_keys(spec, INSTANCE_KEYS, problems, f"{fld}.")
        fmu = spec.get("fmu")
        fmu_path = None
        if not isinstance(fmu, str):
            problems.add(spec.at("fmu") if "fmu" in spec else spec.where, f"{fld}.fmu", "missing FMU path")
        else:
            fmu_path = (Path(spec.at("fmu")[0]).parent / fmu).resolve()
            if fmu_dir is not None and (Path(fmu_dir) / fmu_path.name).is_file():
                fmu_path = Path(fmu_dir) / fmu_path.name
            if not fmu_path.is_file():
                problems.add(spec.at("fmu"), f"{fld}.fmu", f"FMU not found: {fmu_path}"
                             + (" (run `make fmus`)" if "fmus" in fmu_path.parts else ""))
        step = _number(spec, "step", problems, f"{fld}.step", required=True, positive=True)
        step_ns = None
        if step is not None:
            step_ns = to_ns(step)
            if step_ns is None:
                problems.add(spec.at("step"), f"{fld}.step", f"{step!r} s is not a whole number of nanoseconds")
        params, start = {}, {}
        for section, target in (("parameters", params), ("start", start)):
            sec = _mapping(spec, section, problems, f"{fld}.{section}")
            for k, v in sec.items():
                if isinstance(v, (MarkedDict, MarkedList)) or v is None:
                    problems.add(sec.at(k), f"{fld}.{section}.{k}", "must be a number, boolean or text")
                    continue
                target[k] = (v, sec.at(k))
        separate = spec.get("separate_process", False)
        if not isinstance(separate, bool):
            problems.add(spec.at("separate_process"), f"{fld}.separate_process",
                         f"must be true or false, got {separate!r}")
            separate = False
        instances[name] = InstanceSpec(name, fmu_path, step, step_ns, params, start, inst_map.at(name), separate)

    # connections
    connections = []
    conns = _list(d, "connections", problems, "connections")
    for i, c in enumerate(conns):
        parsed = parse_connection(c)
        if parsed is None:
            problems.add(conns.at(i), f"connections[{i}]", f"expected 'instance.variable -> instance.variable', got {c!r}")
            continue
        connections.append(ConnectionSpec(parsed[0], parsed[1], conns.at(i)))
    disc = _list(d, "disconnect", problems, "disconnect")
    for i, c in enumerate(disc):
        parsed = parse_connection(c)
        if parsed is None:
            problems.add(disc.at(i), f"disconnect[{i}]", f"expected 'instance.variable -> instance.variable', got {c!r}")
            continue
        hit = [k for k, cs in enumerate(connections) if (cs.src, cs.dst) == parsed]
        if not hit:
            problems.add(disc.at(i), f"disconnect[{i}]", f"no such connection: {c}")
        for k in reversed(hit):
            del connections[k]

    # algorithm
    alg = _mapping(d, "algorithm", problems, "algorithm")
    unknown_keys(alg, ALGORITHM_KEYS, problems, "algorithm.")
    coupling = alg.get("coupling", "gauss-seidel")
    if coupling not in COUPLINGS:
        problems.add(alg.at("coupling"), "algorithm.coupling", f"must be one of {', '.join(COUPLINGS)}, got {coupling!r}")
    order = alg.get("order")
    if order is not None:
        if not isinstance(order, list) or not all(isinstance(o, str) for o in order):
            problems.add(alg.at("order"), "algorithm.order", "must be a list of instance names")
            order = None
        else:
            unknown = [o for o in order if o not in instances]
            missing = [n for n in instances if n not in order]
            if unknown:
                problems.add(alg.at("order"), "algorithm.order", f"unknown instances {unknown}")
            if missing:
                problems.add(alg.at("order"), "algorithm.order", f"must list every instance; missing {missing}")
            if len(set(order)) != len(order):
                problems.add(alg.at("order"), "algorithm.order", "lists an instance twice")
    base_step = _number(alg, "base_step", problems, "algorithm.base_step", positive=True)
    steps = {n: s.step_ns for n, s in instances.items() if s.step_ns}
    if base_step is not None:
        base_ns = to_ns(base_step)
        if base_ns is None:
            problems.add(alg.at("base_step"), "algorithm.base_step", "not a whole number of nanoseconds")
        else:
            for n, t in steps.items():
                if t % base_ns:
                    problems.add(inst_map[n].at("step"), f"instances.{n}.step",
                                 f"{instances[n].step} s is not an integer multiple of the base step {base_step} s")
    else:
        base_ns = math.gcd(*steps.values()) if steps else None
        base_step = seconds(base_ns) if base_ns else None

    if base_ns and stop_time is not None and start_time is not None:
        span = to_ns(stop_time - start_time)
        if span is None or span % base_ns:
            problems.add(d.at("stop_time"), "stop_time",
                         f"the run ({stop_time - start_time} s) is not a whole number of base steps ({base_step} s)")

    # events
    events = []
    ev_list = _list(d, "events", problems, "events")
    for i, e in enumerate(ev_list):
        fld = f"events[{i}]"
        if not isinstance(e, MarkedDict):
            problems.add(ev_list.at(i), fld, "must be a mapping (time, instance, variable, action, value)")
            continue
        unknown_keys(e, EVENT_KEYS, problems, f"{fld}.")
        t = _number(e, "time", problems, f"{fld}.time", required=True, non_negative=True)
        action = e.get("action", "override")
        if action not in ACTIONS:
            problems.add(e.at("action"), f"{fld}.action", f"must be one of {', '.join(ACTIONS)}, got {action!r}")
        for key in ("instance", "variable"):
            if not isinstance(e.get(key), str):
                problems.add(e.at(key) if key in e else e.where, f"{fld}.{key}", "missing or not a name")
        if action in ("override", "bias") and "value" not in e:
            problems.add(e.where, f"{fld}.value", f"missing (needed by {action})")
        if action == "reset" and "value" in e:
            problems.add(e.at("value"), f"{fld}.value", "reset takes no value")
        if isinstance(e.get("instance"), str) and e["instance"] not in instances:
            problems.add(e.at("instance"), f"{fld}.instance", f"unknown instance {e['instance']!r}")
        tick = None
        if t is not None and stop_time is not None and start_time is not None:
            if t < start_time or t > stop_time:
                problems.add(e.at("time"), f"{fld}.time", f"{t} s is outside the run [{start_time}, {stop_time}] s")
            elif base_ns:
                rel = to_ns(t - start_time)
                if rel is None or rel % base_ns:
                    problems.add(e.at("time"), f"{fld}.time", f"{t} s is not on the base step grid ({base_step} s)")
                else:
                    tick = rel // base_ns
        events.append(EventSpec(t, tick, e.get("instance"), e.get("variable"), action, e.get("value"), ev_list.at(i)))

    # record
    rec = _mapping(d, "record", problems, "record")
    unknown_keys(rec, RECORD_KEYS, problems, "record.")
    interval = _number(rec, "interval", problems, "record.interval", positive=True, default=base_step)
    if interval is not None and base_ns:
        it = to_ns(interval)
        if it is None or it % base_ns:
            problems.add(rec.at("interval"), "record.interval",
                         f"{interval} s is not an integer multiple of the base step {base_step} s")
    signals = rec.get("signals")
    if signals is not None:
        if not isinstance(signals, list) or not all(parse_signal(s) for s in signals):
            problems.add(rec.at("signals"), "record.signals", "must be a list of 'instance.variable'")
            signals = None

    derived = _parse_derived(d, problems)

    # expect
    metrics, reference = [], None
    exp = _mapping(d, "expect", problems, "expect")
    unknown_keys(exp, EXPECT_KEYS, problems, "expect.")
    mlist = _list(exp, "metrics", problems, "expect.metrics")
    for i, m in enumerate(mlist):
        fld = f"expect.metrics[{i}]"
        if not isinstance(m, MarkedDict):
            problems.add(mlist.at(i), fld, "must be a mapping (metric, signal, min/max, arguments)")
            continue
        name = m.get("metric")
        if not isinstance(name, str):
            problems.add(m.where, f"{fld}.metric", "missing metric name")
            continue
        if metric_arguments is not None and name not in metric_arguments:
            problems.add(m.at("metric"), f"{fld}.metric", f"unknown metric {name!r} (known: {', '.join(sorted(metric_arguments))})")
        sig = m.get("signal")
        if parse_signal(sig) is None:
            problems.add(m.at("signal") if "signal" in m else m.where, f"{fld}.signal", "missing or not 'instance.variable'")
        minus = m.get("minus")
        if minus is not None and parse_signal(minus) is None:
            problems.add(m.at("minus"), f"{fld}.minus", "must be 'instance.variable'")
            minus = None
        lo = _number(m, "min", problems, f"{fld}.min")
        hi = _number(m, "max", problems, f"{fld}.max")
        if lo is None and hi is None:
            problems.add(m.where, fld, "needs a min or a max bound")
        if lo is not None and hi is not None and lo > hi:
            problems.add(m.at("min"), f"{fld}.min", f"min {lo} > max {hi}")
        kwargs = {}
        for k, v in m.items():
            if k in METRIC_FIXED_KEYS:
                continue
            if metric_arguments is not None and name in metric_arguments and k not in metric_arguments[name]:
                problems.add(m.at(k), f"{fld}.{k}", f"{name} takes no argument {k!r} "
                             f"(it takes: {', '.join(sorted(metric_arguments[name])) or 'none'})")
                continue
            if isinstance(v, str) and parse_signal(v) is None:
                problems.add(m.at(k), f"{fld}.{k}", f"must be a number or 'instance.variable', got {v!r}")
                continue
            if not isinstance(v, (int, float, str)) or isinstance(v, bool):
                problems.add(m.at(k), f"{fld}.{k}", f"must be a number or a signal, got {v!r}")
                continue
            kwargs[k] = v
        metrics.append(MetricSpec(name, sig, minus, kwargs, lo, hi, mlist.at(i)))
    ref = exp.get("reference")
    if ref is not None:
        if not isinstance(ref, MarkedDict):
            problems.add(exp.at("reference"), "expect.reference", "must be a mapping (file, signals, tolerances)")
        else:
            unknown_keys(ref, REFERENCE_KEYS, problems, "expect.reference.")
            rfile = ref.get("file")
            rpath = None
            if not isinstance(rfile, str):
                problems.add(ref.where, "expect.reference.file", "missing file name")
            else:
                rpath = (Path(ref.at("file")[0]).parent / rfile).resolve()
            rsig = ref.get("signals")
            if not isinstance(rsig, list) or not rsig or not all(parse_signal(s) for s in rsig):
                problems.add(ref.at("signals") if "signals" in ref else ref.where, "expect.reference.signals",
                             "must be a non-empty list of 'instance.variable'")
                rsig = []
            reference = ReferenceSpec(
                rpath, list(rsig),
                _number(ref, "time_tol", problems, "expect.reference.time_tol", non_negative=True, default=0.0),
                _number(ref, "value_tol", problems, "expect.reference.value_tol", required=True, non_negative=True, default=0.0),
                _number(ref, "rel_tol", problems, "expect.reference.rel_tol", non_negative=True, default=0.0),
                exp.at("reference"))

    # plots
    plots = []
    plist = _list(d, "plots", problems, "plots")
    for i, p in enumerate(plist):
        fld = f"plots[{i}]"
        if not isinstance(p, MarkedDict):
            problems.add(plist.at(i), fld, "must be a mapping (title, signals, ylabel)")
            continue
        unknown_keys(p, PLOT_KEYS, problems, f"{fld}.")
        sig = p.get("signals")
        if not isinstance(sig, list) or not sig or not all(parse_signal(s) for s in sig):
            problems.add(p.at("signals") if "signals" in p else p.where, f"{fld}.signals",
                         "must be a non-empty list of 'instance.variable'")
            sig = []
        title = p.get("title", f"plot {i + 1}")
        xs = p.get("x")
        if xs is not None:
            if isinstance(xs, str):
                xs = [xs] * len(sig)
            if not isinstance(xs, list) or len(xs) != len(sig) or not all(parse_signal(x) for x in xs):
                problems.add(p.at("x"), f"{fld}.x", "must be one 'instance.variable' or a list of them, "
                             "one per entry of signals")
                xs = None
            else:
                xs = list(xs)
        eq = p.get("equal_axes", False)
        if not isinstance(eq, bool):
            problems.add(p.at("equal_axes"), f"{fld}.equal_axes", "must be true or false")
            eq = False
        t_from = _number(p, "t_from", problems, f"{fld}.t_from")
        plots.append(PlotSpec(str(title), list(sig), str(p.get("ylabel", "")),
                              str(p.get("file", f"plot_{i + 1}.png")), plist.at(i), xs, eq, t_from))

    if not collect:
        problems.raise_if_any()
    return Scenario(path, description, start_time, stop_time, instances, connections, coupling,
                    list(order) if order else None, base_step, events, interval,
                    list(signals) if signals is not None else None, metrics, reference, plots,
                    derived=derived, data=d)


def _parse_derived(d, problems):
    """The ``derived:`` section: list of :class:`DerivedSpec` (problems collected)."""
    out, seen = [], set()
    dlist = _list(d, "derived", problems, "derived")
    for i, e in enumerate(dlist):
        fld = f"derived[{i}]"
        if not isinstance(e, MarkedDict):
            problems.add(dlist.at(i), fld, "must be a mapping (name, function, args, scale, unit)")
            continue
        unknown_keys(e, DERIVED_KEYS, problems, f"{fld}.")
        name, func = e.get("name"), e.get("function")
        ok = True
        if not isinstance(name, str) or not name.isidentifier():
            problems.add(e.at("name") if "name" in e else e.where, f"{fld}.name", "missing or not an identifier")
            ok = False
        elif name in seen:
            problems.add(e.at("name"), f"{fld}.name", f"derived signal {name!r} defined twice")
            ok = False
        else:
            seen.add(name)
        if func not in derived_mod.FUNCTIONS:
            problems.add(e.at("function") if "function" in e else e.where, f"{fld}.function",
                         f"unknown function {func!r} (known: {', '.join(derived_mod.FUNCTIONS)})")
            continue
        kinds = derived_mod.FUNCTIONS[func][1]
        args = e.get("args")
        if not isinstance(args, MarkedDict):
            problems.add(e.at("args") if "args" in e else e.where, f"{fld}.args",
                         f"must be a mapping of {', '.join(kinds)}")
            continue
        clean = {}
        for k in args:
            if k not in kinds:
                problems.add(args.at(k), f"{fld}.args.{k}", f"{func} takes no argument {k!r} (it takes: {', '.join(kinds)})")
        for k, kind in kinds.items():
            v = args.get(k)
            if v is None:
                problems.add(args.where, f"{fld}.args.{k}", f"missing ({kind})")
                ok = False
            elif kind == "vector":
                if not isinstance(v, list) or len(v) != 3 or not all(parse_signal(s) for s in v):
                    problems.add(args.at(k), f"{fld}.args.{k}", "must be a list of three 'instance.variable' (x, y, z)")
                    ok = False
                else:
                    clean[k] = list(v)
            elif parse_signal(v) is None:
                problems.add(args.at(k), f"{fld}.args.{k}", "must be 'instance.variable'")
                ok = False
            else:
                clean[k] = v
        scale = _number(e, "scale", problems, f"{fld}.scale", default=1.0)
        unit = e.get("unit", derived_mod.FUNCTIONS[func][2] if scale == 1.0 else None)
        if unit is not None and not isinstance(unit, str):
            problems.add(e.at("unit"), f"{fld}.unit", "must be a string")
            unit = None
        if ok:
            out.append(DerivedSpec(name, func, clean, scale, unit or "", dlist.at(i), i))
    return out
