"""libcosim's files for a resolved system: ``OspSystemStructure.xml`` and the scenario file.

:func:`write_osp_config` writes an ``OspSystemStructure.xml`` for a resolved
:class:`gimbal_cosim.scenario.system.System` and validates it against the
schema that libcosim itself embeds; :func:`write_libcosim_scenario` writes the
scenario's events as a libcosim scenario file. :mod:`.libcosim` runs them;
how libcosim's algorithm compares with ours is in its docstring.

Types (libcosim 0.11.2, read in its source and measured, docs/INTEROP.md):
Real, Integer, Boolean and String variables are connected, given initial
values, manipulated and observed. FMI 2.0 Enumeration variables are not:
libcosim leaves them out of the model description it reads (it logs "FMI
2.0 Enumeration variable type not supported, variable with name ... will be
ignored"), so it knows no such variable. :func:`libcosim_problems` names
every use a scenario makes of one, and the files are not written then; an
Enumeration variable the scenario does not use is no obstacle.
"""
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from gimbal_common.errors import GimbalCosimError

from ..master.algorithms import COUPLINGS
from ..master.manipulators import ACTIONS
from ..master.clock import Clock
from ..timebase import NS_PER_SECOND
from .types import bound_values, typed_value, xml_value

OSP_NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"

#: What libcosim 0.11.2 does not do with FMI 2.0 Enumeration variables (it ignores them).
LIBCOSIM_ENUMERATIONS = ("libcosim 0.11.2 ignores FMI 2.0 Enumeration variables (it logs 'FMI 2.0 "
                         "Enumeration variable type not supported')")

#: The actions of libcosim's scenario files on each type (its scenario_parser.cpp; our
#: :data:`gimbal_cosim.master.manipulators.ACTIONS` names them the same).
LIBCOSIM_ACTIONS = {"Real": ("override", "bias", "reset"), "Integer": ("override", "bias", "reset"),
                    "Boolean": ("override", "reset"), "String": ("override", "reset")}


class LibcosimError(GimbalCosimError, RuntimeError):
    """libcosim refused the configuration or failed while running it."""


class LibcosimUnavailable(LibcosimError, ImportError):
    """libcosimpy is not installed (``pip install -e '.[bench]'``)."""


def import_libcosimpy():
    try:
        from libcosimpy import CosimExecution, CosimLogging, CosimManipulator, CosimObserver  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise LibcosimUnavailable(f"libcosimpy is not installed ({exc}); "
                                  "install the bench extra: pip install -e '.[bench]'") from exc
    import libcosimpy
    return libcosimpy


def _seconds(ns):
    """Seconds as text libcosim reads back as exactly ``ns`` ns (:func:`libcosim_seconds`)."""
    return libcosim_seconds(ns)


def libcosim_problems(system, record=()):
    """Every use ``system`` makes of a variable libcosim cannot handle, as messages.

    Uses are bindings (``parameters``, ``start``), connections, events and
    the ``record`` signals asked of a libcosim run; each message names the
    variable, where the scenario uses it and why libcosim cannot. Empty
    when libcosim can run the system.
    """
    from ..scenario.fields import parse_signal

    sc = system.scenario
    problems = []

    def enum(inst, var):
        v = system.instances[inst].variables.get(var) if inst in system.instances else None
        return v is not None and v.type == "Enumeration"

    for name, inst in system.instances.items():
        bound = bound_values(inst)
        for section, values in (("parameters", inst.spec.parameters), ("start", inst.spec.start)):
            for var in values:
                if enum(name, var) and var in bound:
                    problems.append(f"instances.{name}.{section}.{var}: {name}.{var} is an Enumeration; "
                                    f"{LIBCOSIM_ENUMERATIONS}")
    for c in sc.connections:
        for end in (c.src, c.dst):
            if enum(*end):
                problems.append(f"connection {c}: {end[0]}.{end[1]} is an Enumeration; {LIBCOSIM_ENUMERATIONS}")
                break
    for i, e in enumerate(sc.events):
        if enum(e.instance, e.variable):
            problems.append(f"events[{i}] (t = {e.time} s): {e.instance}.{e.variable} is an Enumeration; "
                            f"{LIBCOSIM_ENUMERATIONS}")
    for sig in record:
        p = parse_signal(sig)
        if p is not None and enum(*p):
            problems.append(f"recording {sig}: it is an Enumeration; {LIBCOSIM_ENUMERATIONS}")
    return problems


def _raise_if(problems, what):
    if problems:
        raise LibcosimError(f"{what}:\n  " + "\n  ".join(problems))


def osp_config_xml(system):
    """The ``OspSystemStructure.xml`` text of a resolved system (see :func:`write_osp_config`).

    Raises
    ------
    LibcosimError
        Naming every use of a variable libcosim cannot handle (:func:`libcosim_problems`).
    """
    sc = system.scenario
    problems = libcosim_problems(system)
    ET.register_namespace("", OSP_NAMESPACE)
    q = f"{{{OSP_NAMESPACE}}}"
    root = ET.Element(f"{q}OspSystemStructure", version="0.1")
    ET.SubElement(root, f"{q}StartTime").text = repr(float(sc.start_time))
    ET.SubElement(root, f"{q}EndTime").text = repr(float(sc.stop_time))
    ET.SubElement(root, f"{q}BaseStepSize").text = _seconds(system.base_ns)
    ET.SubElement(root, f"{q}Algorithm").text = "fixedStep"
    sims = ET.SubElement(root, f"{q}Simulators")
    for name, inst in system.instances.items():
        spec = inst.spec
        sim = ET.SubElement(sims, f"{q}Simulator", name=name, source=Path(spec.fmu).resolve().as_uri(),
                            stepSize=_seconds(spec.step_ns))
        values = bound_values(inst)
        if values:
            ivs = ET.SubElement(sim, f"{q}InitialValues")
            for var, value in values.items():
                v = inst.variables[var]
                if v.type == "Enumeration":
                    continue  # in the problems
                try:
                    value = typed_value(v, value)
                except ValueError as exc:
                    problems.append(f"instances.{name}: {exc}")
                    continue
                iv = ET.SubElement(ivs, f"{q}InitialValue", variable=var)
                ET.SubElement(iv, f"{q}{v.type}", value=xml_value(v.type, value))
    if sc.connections:
        conns = ET.SubElement(root, f"{q}Connections")
        for c in sc.connections:
            vc = ET.SubElement(conns, f"{q}VariableConnection")
            ET.SubElement(vc, f"{q}Variable", simulator=c.src[0], name=c.src[1])
            ET.SubElement(vc, f"{q}Variable", simulator=c.dst[0], name=c.dst[1])
    _raise_if(problems, f"{sc.path.name} cannot be written as an OspSystemStructure.xml")
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def osp_schema():
    """The OspSystemStructure XSD that libcosim validates against, or None.

    libcosim embeds its schema in the shared library (it validates every
    configuration it loads with it); this reads it from there, so no schema
    file has to be shipped or fetched. None when libcosimpy is missing.
    """
    try:
        libcosimpy = import_libcosimpy()
    except LibcosimUnavailable:
        return None
    lib_dir = Path(libcosimpy.__file__).parent / "libcosimc"
    for lib in sorted(lib_dir.glob("*cosimc*")):
        data = lib.read_bytes()
        start = 0
        while (start := data.find(b"<xs:schema", start)) >= 0:
            end = data.find(b"</xs:schema>", start)
            if end < 0:
                break
            text = data[start:end + len(b"</xs:schema>")]
            if f'targetNamespace="{OSP_NAMESPACE}"'.encode() in text:
                return text.decode("utf-8")
            start = end
    return None


def validate_osp_config(path):
    """Validate ``path`` against libcosim's own OSP schema (:func:`osp_schema`).

    Returns True when valid, None when no schema or no lxml is available
    (libcosim still validates when it loads the file); raises
    :class:`LibcosimError` naming the problems otherwise.
    """
    schema_text = osp_schema()
    if schema_text is None:
        return None
    try:
        from lxml import etree
    except ImportError:  # pragma: no cover - lxml comes with fmpy
        return None
    schema = etree.XMLSchema(etree.fromstring(schema_text.encode()))
    doc = etree.parse(str(path))
    if not schema.validate(doc):
        errors = "; ".join(f"line {e.line}: {e.message}" for e in schema.error_log)
        raise LibcosimError(f"{path} does not conform to the OSP system structure schema: {errors}")
    return True


def write_osp_config(system, path):
    """Write an ``OspSystemStructure.xml`` for a resolved system.

    Simulators: one per instance, ``source`` the FMU's absolute ``file:``
    URI, ``stepSize`` the instance's step in seconds; initial values for the
    scenario's ``parameters`` and ``start`` values, typed from the model
    description (Real / Integer / Boolean / String: the OSP schema's
    elements; libcosim ignores Enumeration variables); a variable connection
    for every scenario connection (source first); base step = the system's
    base step; start and end time = the scenario's; algorithm ``fixedStep``.
    Validated against libcosim's schema when available.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
    path : str or Path
        The file to write; a directory gets ``OspSystemStructure.xml`` in it.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    LibcosimError
        The system uses what libcosim cannot handle (:func:`libcosim_problems`);
        nothing is written then.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "OspSystemStructure.xml"
    text = osp_config_xml(system)
    path.write_text(text, encoding="utf-8")
    validate_osp_config(path)
    return path


def coupling_note(system):
    """Why libcosim and fmpy.ssp may give other numbers than our master for ``system``, or None.

    Both couple as the algorithms of :data:`gimbal_cosim.master.algorithms.COUPLINGS`
    marked ``same_as_libcosim`` do (Jacobi); another coupling moves the
    results by the difference of the two couplings' errors (docs/INTEROP.md).
    """
    coupling = system.scenario.coupling
    if COUPLINGS[coupling].same_as_libcosim:
        return None
    theirs = " or ".join(a.__name__ for a in COUPLINGS.values() if a.same_as_libcosim)
    return f"the scenario couples {coupling}; libcosim and fmpy.ssp couple {theirs} (docs/INTEROP.md)"


def libcosim_seconds(ns):
    """Seconds as text that libcosim reads back as exactly ``ns`` integer nanoseconds.

    libcosim converts a time in seconds with ``to_duration``, a
    ``duration_cast`` that multiplies by 1e9 in double and *truncates*: the
    shortest decimal of 20 ms (0.02) comes back as 20,000,000 ns, but that of
    65 us comes back as 64,999 ns, and a step size hint one nanosecond short
    makes the fixed-step algorithm's integer division pick the wrong
    decimation factor. This returns the shortest decimal when it survives
    the round trip, else the next double up that does.
    """
    x = ns / NS_PER_SECOND
    while int(x * NS_PER_SECOND) < ns:
        x = float(np.nextafter(x, np.inf))
    return repr(x)


def libcosim_scenario(system):
    """The scenario's events as a libcosim scenario document (a dict).

    libcosim's scenario format (read by its scenario manager; JSON or
    YAML): ``events`` with ``time`` (s, relative to when the scenario is
    loaded: the start time here), ``model`` (our instance), ``variable``,
    ``action`` (``override``, ``bias``, ``reset``) and ``value``, of the
    variable's type (a number, an integer, ``true`` / ``false``, a string:
    libcosim reads it as the type of the variable, which it looks up; a
    String or Boolean takes no ``bias``, :data:`LIBCOSIM_ACTIONS`); and
    ``end``, the scenario's end (s, relative). ``end`` is always written:
    without it libcosim ends the scenario -- and removes every override and
    bias it made -- at the first step after its last event.

    The manager applies an event in its ``step_commencing``, before the
    macro step that starts at or after the event's time and after
    libcosim's initialisation, as our EventPlayer; ``bias`` adds to the
    unmanipulated value and replaces an earlier override, ``reset`` removes
    either, as ours. It runs the events due at one step in no defined
    order, so two events on one variable at the same time are refused.

    Raises
    ------
    LibcosimError
        Naming every pair of events that libcosim could play in either order,
        and every event libcosim cannot play (an Enumeration, a ``bias`` on a
        String or Boolean).
    """
    sc = system.scenario
    base = system.base_ns
    stop_tick = Clock.of(sc.start_time, sc.stop_time, base).stop_tick
    problems, seen, events = [], {}, []
    for i, e in sorted(enumerate(sc.events), key=lambda ie: ie[1].tick):
        var = system.instances[e.instance].variables[e.variable]
        if var.type == "Enumeration":
            problems.append(f"events[{i}] (t = {e.time} s): {e.instance}.{e.variable} is an Enumeration; "
                            f"{LIBCOSIM_ENUMERATIONS}")
            continue
        action = ACTIONS[e.action].name
        if action not in LIBCOSIM_ACTIONS[var.type]:
            problems.append(f"events[{i}] (t = {e.time} s): a {action} on {e.instance}.{e.variable}, a "
                            f"{var.type}: libcosim's scenario files {'/'.join(LIBCOSIM_ACTIONS[var.type])} "
                            f"a {var.type}")
            continue
        key = (e.tick, e.instance, e.variable)
        if key in seen:
            problems.append(f"events at t = {e.time} s on {e.instance}.{e.variable} ({seen[key]} and "
                            f"{e.action}): libcosim plays events due at one step in no defined order")
        seen[key] = e.action
        event = {"time": float(libcosim_seconds(e.tick * base)), "model": e.instance,
                 "variable": e.variable, "action": action}
        if ACTIONS[e.action].takes_value:
            event["value"] = typed_value(var, e.value)
        events.append(event)
    _raise_if(problems, "the scenario's events cannot be written as a libcosim scenario")
    return {"description": sc.description or sc.path.stem, "events": events,
            "end": float(libcosim_seconds(stop_tick * base))}


def write_libcosim_scenario(system, path):
    """Write :func:`libcosim_scenario` as JSON (``cosim run --scenario``, ``load_scenario``).

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
    path : str or Path
        The file; a directory gets ``scenario.json`` in it.

    Returns
    -------
    Path
        The file written.
    """
    import json

    doc = libcosim_scenario(system)
    path = Path(path)
    if path.is_dir():
        path = path / "scenario.json"
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return path


__all__ = ["coupling_note", "write_osp_config", "osp_config_xml", "osp_schema", "validate_osp_config",
           "LibcosimError", "LibcosimUnavailable", "import_libcosimpy", "OSP_NAMESPACE", "libcosim_seconds",
           "libcosim_scenario", "write_libcosim_scenario", "libcosim_problems", "LIBCOSIM_ENUMERATIONS",
           "LIBCOSIM_ACTIONS"]
