"""A scenario checked against the FMUs' model descriptions.

:func:`resolve` reads every instance's ``modelDescription.xml`` (nothing is
instantiated) and checks what only the FMUs can tell: that variables exist,
causalities fit (a connection runs from an output to an input, no input is
driven twice), types match, values have the variables' types, event targets
can be manipulated, and recorded, measured and plotted signals exist. All
problems are reported together (:class:`gimbal_cosim.scenario.ScenarioError`).

It also fixes the instances' order (:func:`gimbal_cosim.master.algorithms.gauss_seidel_order`;
``algorithm.order`` overrides the rule).

:func:`setting_problem` is the one check of a value given to an FMU variable,
by a scenario's ``parameters`` and ``start`` here and by an override
(:mod:`gimbal_cosim.scenario.overrides`, which a sweep's keys go through too).
Model descriptions and FMU checksums are read once per file version.
"""
import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import read_model_description
from fmpy.model_description import ModelDescription, ModelVariable

from ..master.algorithms import gauss_seidel_order
from ..master.manipulators import ACTIONS
from ..results.derived import PREFIX as DERIVED
from ..timebase import round_ns
from .fields import parse_signal
from .problems import Problems
from .specs import Scenario

_TYPE_CHECK = {
    "Real": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "Integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Enumeration": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Boolean": lambda v: isinstance(v, bool),
    "String": lambda v: isinstance(v, str),
}


#: The section of an instance's mapping that gives a variable of each causality its value.
SECTION_OF = {"parameter": "parameters", "input": "start"}


@dataclass
class ResolvedInstance:
    """An instance with its model description, ready to instantiate."""

    spec: object
    md: object
    variables: dict
    sha256: str

    @property
    def name(self) -> str:
        """The instance's name in the scenario."""
        return self.spec.name

    def outputs(self, types: tuple = ("Real",)) -> list:
        """Names of the outputs of these FMI types."""
        return [v.name for v in self.md.modelVariables if v.causality == "output" and v.type in types]


@dataclass
class System:
    """A scenario whose every name the FMUs confirmed: ready to run."""

    scenario: object
    instances: dict                 # name -> ResolvedInstance, in scenario order
    order: list                     # Gauss-Seidel order (instance names)
    base_ns: int                    # base step in ns
    recorded: list = field(default_factory=list)  # [(inst, var)]


_md_cache = {}
_sha_cache = {}


def _stamp(path: Path) -> tuple:
    st = path.stat()
    return (str(path), st.st_mtime_ns, st.st_size)


def model_description(path: Path) -> ModelDescription:
    """The FMU's parsed ``modelDescription.xml``, read once per file version."""
    key = _stamp(path)
    if key not in _md_cache:
        _md_cache[key] = read_model_description(str(path))
    return _md_cache[key]


def model_variables(path: Path) -> tuple | None:
    """``(file name, {variable name: ModelVariable})`` of an FMU, or None if it cannot be read."""
    try:
        md = model_description(Path(path))
    except Exception:  # a missing or broken FMU: reported by the loader and resolve
        return None
    return Path(path).name, {v.name: v for v in md.modelVariables}


def file_sha256(path: Path) -> str:
    """SHA-256 (hex) of a file, computed once per file version (path, mtime, size)."""
    key = _stamp(path)
    if key not in _sha_cache:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
        _sha_cache[key] = h.hexdigest()
    return _sha_cache[key]


def setting_section(v: ModelVariable) -> str | None:
    """``parameters`` or ``start``: the section that sets the variable ``v``; None if none can."""
    return SECTION_OF.get(v.causality)


def setting_problem(v: ModelVariable, section: str | None, value: object = None,
                    check_value: bool = False) -> str | None:
    """What is wrong with giving variable ``v`` a value under ``section``, or None.

    The one check of a value set on an FMU variable, by a scenario's
    ``parameters`` and ``start`` and by an override (``section`` None: the
    section its causality takes).

    Parameters
    ----------
    v : fmpy ModelVariable
    section : str or None
        ``parameters``, ``start`` or None.
    value : optional
        Checked against the variable's type when ``check_value``.
    """
    article = f"a{'n' if v.causality[0] in 'aeiou' else ''} {v.causality}"
    if v.causality not in SECTION_OF:
        return f"is {article}; it cannot be set"
    if section is not None and SECTION_OF[v.causality] != section:
        return f"is {article}; set it under '{SECTION_OF[v.causality]}'"
    if v.variability == "constant":
        return "is a constant"
    if check_value and not _TYPE_CHECK[v.type](value):
        return f"is {v.type}, got {value!r}"
    return None


def resolve(scenario: Scenario, problems: Problems | None = None) -> System:
    """Check ``scenario`` against its FMUs; return a :class:`System`.

    Parameters
    ----------
    scenario : Scenario
    problems : Problems, optional
        Problems already found in the scenario's structure; reported with
        these checks' own.

    Raises
    ------
    ScenarioError
        With every problem found, those given in ``problems`` included.
    """
    problems = problems if problems is not None else Problems()
    names = _Names(scenario, _resolve_instances(scenario, problems), problems)
    _check_connections(scenario, names, problems)
    _check_events(scenario, names, problems)
    recorded = _recorded(scenario, names, problems)
    _check_signals_recorded(scenario, names, set(recorded), problems)
    problems.raise_if_any()
    order = scenario.order or gauss_seidel_order(list(names.instances), scenario.connections)
    base_ns = round_ns(scenario.base_step)  # valid: no problems left
    return System(scenario, names.instances, order, base_ns, recorded)


def _resolve_instances(scenario, problems: Problems) -> dict:
    """``{name: ResolvedInstance}`` of the instances whose FMU is an FMI 2.0 co-simulation
    FMU; their parameters and start values checked against it."""
    instances = {}
    for name, spec in scenario.instances.items():
        if spec.fmu is None or not spec.fmu.is_file():
            continue  # already reported by load_scenario
        try:
            md = model_description(spec.fmu)
        except Exception as exc:  # fmpy raises what the zip and XML libraries raise
            problems.add(spec.where, f"instances.{name}.fmu", f"cannot read the model description: {exc}")
            continue
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            problems.add(spec.where, f"instances.{name}.fmu", "not an FMI 2.0 co-simulation FMU")
            continue
        inst = ResolvedInstance(spec, md, {v.name: v for v in md.modelVariables}, file_sha256(spec.fmu))
        instances[name] = inst
        for section, values in (("parameters", spec.parameters), ("start", spec.start)):
            for var, (value, where) in values.items():
                v = inst.variables.get(var)
                why = (f"{spec.fmu.name} has no variable {var!r}" if v is None
                       else setting_problem(v, section, value, check_value=True))
                if why is not None:
                    problems.add(where, f"instances.{name}.{section}.{var}", why)
    return instances


class _Names:
    """Looks up ``instance.variable`` names in the resolved instances, reporting the unknown."""

    def __init__(self, scenario, instances: dict, problems: Problems):
        self.scenario, self.instances, self.problems = scenario, instances, problems

    def variable(self, inst_name: str, var: str, where: tuple, fld: str):
        """The model variable, or None (a problem reported unless the instance's FMU itself failed)."""
        inst = self.instances.get(inst_name)
        if inst is None:
            if inst_name not in self.scenario.instances:
                self.problems.add(where, fld, f"unknown instance {inst_name!r}")
            return None
        v = inst.variables.get(var)
        if v is None:
            self.problems.add(where, fld, f"{inst.spec.fmu.name} (instance {inst_name}) has no variable {var!r}")
        return v


def _check_connections(scenario, names: _Names, problems: Problems) -> None:
    """Each connection runs from an output to an input of the same type and unit; no input is driven twice."""
    driven = {}
    for i, c in enumerate(scenario.connections):
        fld = f"connections[{i}] ({c})"
        a = names.variable(*c.src, c.where, fld)
        b = names.variable(*c.dst, c.where, fld)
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
            first, (f, line) = driven[c.dst][0], driven[c.dst][1][:2]
            problems.add(c.where, fld, f"input {c.dst[0]}.{c.dst[1]} is already driven by {first} "
                         f"({Path(f).name}:{line})")
        else:
            driven[c.dst] = (f"{c.src[0]}.{c.src[1]}", c.where)


def _check_events(scenario, names: _Names, problems: Problems) -> None:
    """Events manipulate Real inputs and outputs, with numbers."""
    for i, e in enumerate(scenario.events):
        fld = f"events[{i}]"
        if not isinstance(e.instance, str) or not isinstance(e.variable, str):
            continue
        v = names.variable(e.instance, e.variable, e.where, f"{fld}.variable")
        if v is None:
            continue
        if v.causality not in ("input", "output"):
            problems.add(e.where, f"{fld}.variable", f"{e.instance}.{e.variable} is a {v.causality}; "
                         "events manipulate inputs and outputs")
        elif v.type != "Real":
            problems.add(e.where, f"{fld}.variable", f"only Real variables can be manipulated, this is {v.type}")
        elif e.action in ACTIONS and ACTIONS[e.action].takes_value and not _TYPE_CHECK["Real"](e.value):
            problems.add(e.value_where or e.where, f"{fld}.value", f"must be a number, got {e.value!r}")


def _recorded(scenario, names: _Names, problems: Problems) -> list:
    """``[(instance, variable)]`` recorded: ``record.signals``, or every Real output of every instance."""
    if scenario.record_signals is None:
        return [(n, var) for n, inst in names.instances.items() for var in inst.outputs()]
    recorded = []
    where = scenario.data.at("record")
    for s in scenario.record_signals:
        inst_name, var = parse_signal(s)
        v = names.variable(inst_name, var, where, f"record.signals ({s})")
        if v is None:
            continue
        if v.type != "Real" or v.causality not in ("input", "output"):
            problems.add(where, f"record.signals ({s})", "only Real inputs and outputs can be recorded")
        else:
            recorded.append((inst_name, var))
    return recorded


def _check_signals_recorded(scenario, names: _Names, rec_set: set, problems: Problems) -> None:
    """Derived signals, metrics, references and plots read only recorded (or derived) signals."""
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
        v = names.variable(*p, where, fld)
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


__all__ = ["System", "ResolvedInstance", "resolve", "model_description", "model_variables", "setting_section",
           "setting_problem", "SECTION_OF", "file_sha256"]
