"""libcosim's files for a resolved system: ``OspSystemStructure.xml`` and the scenario file.

:func:`write_osp_config` writes an ``OspSystemStructure.xml`` for a resolved
:class:`gimbal_cosim.scenario.system.System` and validates it against the
schema that libcosim itself embeds; :func:`write_libcosim_scenario` writes the
scenario's events as a libcosim scenario file. :mod:`.libcosim` runs them;
how libcosim's algorithm compares with ours is in its docstring.
"""
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from gimbal_common.errors import GimbalCosimError

from ..master.algorithms import COUPLINGS
from ..master.manipulators import ACTIONS
from ..master.clock import Clock
from ..timebase import NS_PER_SECOND

OSP_NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"

#: FMI 2.0 variable type -> OSP InitialValue element (OSP has no Enumeration:
#: an enumeration value is an integer in FMI 2.0's C API).
_INITIAL_TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
                  "Boolean": "Boolean", "String": "String"}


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


def _value_text(var_type, value):
    if var_type == "Real":
        return repr(float(value))
    if var_type in ("Integer", "Enumeration"):
        return str(int(value))
    if var_type == "Boolean":
        return "true" if value else "false"
    return str(value)


def osp_config_xml(system):
    """The ``OspSystemStructure.xml`` text of a resolved system (see :func:`write_osp_config`)."""
    sc = system.scenario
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
        values = {k: v for k, (v, _w) in spec.parameters.items()}
        values.update({k: v for k, (v, _w) in spec.start.items()})
        if values:
            ivs = ET.SubElement(sim, f"{q}InitialValues")
            for var, value in values.items():
                vtype = inst.variables[var].type
                iv = ET.SubElement(ivs, f"{q}InitialValue", variable=var)
                ET.SubElement(iv, f"{q}{_INITIAL_TYPES[vtype]}", value=_value_text(vtype, value))
    if sc.connections:
        conns = ET.SubElement(root, f"{q}Connections")
        for c in sc.connections:
            vc = ET.SubElement(conns, f"{q}VariableConnection")
            ET.SubElement(vc, f"{q}Variable", simulator=c.src[0], name=c.src[1])
            ET.SubElement(vc, f"{q}Variable", simulator=c.dst[0], name=c.dst[1])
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
    description (Real / Integer / Boolean / String); a variable connection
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
    """
    path = Path(path)
    if path.is_dir():
        path = path / "OspSystemStructure.xml"
    path.write_text(osp_config_xml(system), encoding="utf-8")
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
    ``action`` (``override``, ``bias``, ``reset``) and ``value``; and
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
        Naming every pair of events that libcosim could play in either order.
    """
    sc = system.scenario
    base = system.base_ns
    stop_tick = Clock.of(sc.start_time, sc.stop_time, base).stop_tick
    problems, seen, events = [], {}, []
    for e in sorted(sc.events, key=lambda e: e.tick):
        key = (e.tick, e.instance, e.variable)
        if key in seen:
            problems.append(f"events at t = {e.time} s on {e.instance}.{e.variable} ({seen[key]} and "
                            f"{e.action}): libcosim plays events due at one step in no defined order")
        seen[key] = e.action
        event = {"time": float(libcosim_seconds(e.tick * base)), "model": e.instance,
                 "variable": e.variable, "action": ACTIONS[e.action].name}
        if ACTIONS[e.action].takes_value:
            event["value"] = float(e.value)
        events.append(event)
    if problems:
        raise LibcosimError("the scenario's events cannot be written as a libcosim scenario:\n  "
                            + "\n  ".join(problems))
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
           "LibcosimError", "LibcosimUnavailable", "import_libcosimpy", "OSP_NAMESPACE", "libcosim_seconds", "libcosim_scenario",
           "write_libcosim_scenario"]
