"""A scenario checked against the FMUs' model descriptions.

:func:`resolve` reads every instance's ``modelDescription.xml`` (nothing is
instantiated) and checks what only the FMUs can tell: that variables exist,
causalities fit (a connection runs from an output to an input, no input is
driven twice), types match, values have the variables' types, event targets
can be manipulated, and recorded, measured and plotted signals exist. All
problems are reported together (:class:`gimbal_cosim.scenario.ScenarioError`).

It also fixes the instances' order (:func:`gimbal_cosim.master.algorithms.gauss_seidel_order`;
``algorithm.order`` overrides the rule).
"""
import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import read_model_description

from ..master.algorithms import gauss_seidel_order
from ..results.derived import PREFIX as DERIVED
from ..timebase import round_ns
from .loader import parse_signal
from .problems import Problems, ScenarioError

_TYPE_CHECK = {
    "Real": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "Integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Enumeration": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Boolean": lambda v: isinstance(v, bool),
    "String": lambda v: isinstance(v, str),
}


@dataclass
class ResolvedInstance:
    """An instance with its model description, ready to instantiate."""

    spec: object
    md: object
    variables: dict
    sha256: str

    @property
    def name(self):
        return self.spec.name

    def outputs(self, types=("Real",)):
        return [v.name for v in self.md.modelVariables if v.causality == "output" and v.type in types]


@dataclass
class System:
    scenario: object
    instances: dict                 # name -> ResolvedInstance, in scenario order
    order: list                     # Gauss-Seidel order (instance names)
    base_ns: int                 # base step in ns
    recorded: list = field(default_factory=list)  # [(inst, var)]


_md_cache = {}


def _model_description(path):
    key = (str(path), path.stat().st_mtime_ns)
    if key not in _md_cache:
        _md_cache[key] = read_model_description(str(path))
    return _md_cache[key]


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def resolve(scenario, problems=None):
    """Check ``scenario`` against its FMUs; return a :class:`System`.

    Parameters
    ----------
    problems : Problems, optional
        Problems already found in the scenario's structure; reported with
        these checks' own.
    """
    problems = problems if problems is not None else Problems()
    instances = {}
    for name, spec in scenario.instances.items():
        if spec.fmu is None:
            continue
        if not spec.fmu.is_file():
            continue  # already reported by load_scenario
        try:
            md = _model_description(spec.fmu)
        except Exception as exc:
            problems.add(spec.where, f"instances.{name}.fmu", f"cannot read the model description: {exc}")
            continue
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            problems.add(spec.where, f"instances.{name}.fmu", "not an FMI 2.0 co-simulation FMU")
            continue
        inst = ResolvedInstance(spec, md, {v.name: v for v in md.modelVariables}, _sha256(spec.fmu))
        instances[name] = inst
        for section, values, allowed in (("parameters", spec.parameters, ("parameter",)),
                                         ("start", spec.start, ("input",))):
            for var, (value, where) in values.items():
                fld = f"instances.{name}.{section}.{var}"
                v = inst.variables.get(var)
                if v is None:
                    problems.add(where, fld, f"{spec.fmu.name} has no variable {var!r}")
                elif v.causality not in allowed:
                    hint = {"parameter": "set it under 'parameters'", "input": "set it under 'start'"}
                    problems.add(where, fld, f"is a{'n' if v.causality[0] in 'aeiou' else ''} {v.causality}; "
                                 + hint.get(v.causality, "it cannot be set"))
                elif v.variability == "constant":
                    problems.add(where, fld, "is a constant")
                elif not _TYPE_CHECK[v.type](value):
                    problems.add(where, fld, f"is {v.type}, got {value!r}")

    def variable(inst_name, var, where, fld):
        inst = instances.get(inst_name)
        if inst is None:
            if inst_name not in scenario.instances:
                problems.add(where, fld, f"unknown instance {inst_name!r}")
            return None
        v = inst.variables.get(var)
        if v is None:
            problems.add(where, fld, f"{inst.spec.fmu.name} (instance {inst_name}) has no variable {var!r}")
        return v

    driven = {}
    for i, c in enumerate(scenario.connections):
        fld = f"connections[{i}] ({c})"
        a = variable(*c.src, c.where, fld)
        b = variable(*c.dst, c.where, fld)
        if a is not None and a.causality != "output":
            problems.add(c.where, fld, f"source {c.src[0]}.{c.src[1]} is a {a.causality}, not an output")
        if b is not None and b.causality != "input":
            problems.add(c.where, fld, f"target {c.dst[0]}.{c.dst[1]} is a{'n' if b.causality[0] in 'aeiou' else ''} "
                         f"{b.causality}, not an input")
        if a is not None and b is not None:
            if a.type != b.type:
                problems.add(c.where, fld, f"type mismatch: {a.type} -> {b.type}")
            elif a.type != "Real":
                problems.add(c.where, fld, f"only Real connections are supported, this one is {a.type}")
            if a.unit and b.unit and a.unit != b.unit:
                problems.add(c.where, fld, f"unit mismatch: {a.unit} -> {b.unit}")
        if c.dst in driven:
            first, (f, line) = driven[c.dst]
            problems.add(c.where, fld, f"input {c.dst[0]}.{c.dst[1]} is already driven by {first} "
                         f"({Path(f).name}:{line})")
        else:
            driven[c.dst] = (f"{c.src[0]}.{c.src[1]}", c.where)

    for i, e in enumerate(scenario.events):
        fld = f"events[{i}]"
        if not isinstance(e.instance, str) or not isinstance(e.variable, str):
            continue
        v = variable(e.instance, e.variable, e.where, f"{fld}.variable")
        if v is None:
            continue
        if v.causality not in ("input", "output"):
            problems.add(e.where, f"{fld}.variable", f"{e.instance}.{e.variable} is a {v.causality}; "
                         "events manipulate inputs and outputs")
        elif v.type != "Real":
            problems.add(e.where, f"{fld}.variable", f"only Real variables can be manipulated, this is {v.type}")
        elif e.action != "reset" and not _TYPE_CHECK["Real"](e.value):
            problems.add(e.where, f"{fld}.value", f"must be a number, got {e.value!r}")

    # recorded signals (default: every Real output of every instance)
    if scenario.record_signals is None:
        recorded = [(n, var) for n, inst in instances.items() for var in inst.outputs()]
    else:
        recorded = []
        for s in scenario.record_signals:
            inst_name, var = parse_signal(s)
            v = variable(inst_name, var, scenario.data.at("record"), f"record.signals ({s})")
            if v is not None:
                if v.type != "Real" or v.causality not in ("input", "output"):
                    problems.add(scenario.data.at("record"), f"record.signals ({s})",
                                 "only Real inputs and outputs can be recorded")
                else:
                    recorded.append((inst_name, var))
    rec_set = set(recorded)

    derived_names = {dv.name for dv in scenario.derived}

    def needs_recorded(sig, where, fld, allow_derived=True):
        p = parse_signal(sig)
        if p is None:
            return
        if p[0] == DERIVED:
            if not allow_derived or p[1] not in derived_names:
                problems.add(where, fld, f"{sig}: no derived signal {p[1]!r}"
                             + ("" if allow_derived else " (derived signals cannot read derived signals)")
                             + (f" (defined: {', '.join(sorted(derived_names))})" if derived_names else ""))
            return
        v = variable(*p, where, fld)
        if v is not None and p not in rec_set:
            problems.add(where, fld, f"{sig} is not recorded (add it to record.signals)")

    for dv in scenario.derived:
        for k, val in dv.args.items():
            for sig in (val if isinstance(val, list) else [val]):
                needs_recorded(sig, dv.where, f"derived[{dv.index}].args.{k}", allow_derived=False)
    for i, m in enumerate(scenario.metrics):
        needs_recorded(m.signal, m.where, f"expect.metrics[{i}].signal")
        if m.minus:
            needs_recorded(m.minus, m.where, f"expect.metrics[{i}].minus")
        for k, val in m.kwargs.items():
            if isinstance(val, str):
                needs_recorded(val, m.where, f"expect.metrics[{i}].{k}")
    if scenario.reference is not None:
        for s in scenario.reference.signals:
            needs_recorded(s, scenario.reference.where, "expect.reference.signals")
    for i, p in enumerate(scenario.plots):
        for s in p.signals:
            needs_recorded(s, p.where, f"plots[{i}].signals")
        for s in sorted(set(p.x or ())):
            needs_recorded(s, p.where, f"plots[{i}].x")

    problems.raise_if_any()
    names = list(instances)
    order = scenario.order or gauss_seidel_order(names, scenario.connections)
    base_ns = round_ns(scenario.base_step)  # valid: no problems left
    return System(scenario, instances, order, base_ns, recorded)


__all__ = ["System", "ResolvedInstance", "resolve"]
