"""The same system in the Open Simulation Platform's libcosim (libcosimpy).

:func:`write_osp_config` writes an ``OspSystemStructure.xml`` for a resolved
:class:`gimbal_cosim.scenario.system.System` and validates it against the schema that
libcosim itself embeds; :func:`run_libcosim` runs the system in libcosim
(``CosimExecution.from_osp_config_file``) to the scenario's stop time, plays
the scenario's events with libcosim's override manipulator and returns the
requested signals on the base-step grid. Both serve as a cross-check of our
master and as a speed reference (``bench/bench_master.py``,
``tests/test_libcosim.py``). libcosimpy is an optional dependency
(``pip install -e '.[bench]'``); nothing here imports it at module level.

libcosim's fixed-step algorithm (libcosim 0.11.2 in libcosimpy 0.0.6, read in
its ``fixed_step_algorithm.cpp`` and measured with our FMUs):

* **Coupling: Jacobi.** A macro step from base tick ``k`` steps every due
  simulator (``k`` a multiple of its decimation factor ``stepSize /
  BaseStepSize``) from ``t_k``, in a thread pool, all with the inputs set
  before the step. Then the outputs of the simulators that *finished* a
  step are copied to the connected inputs (only where ``k + 1`` is a
  multiple of the lcm of both decimation factors), to be applied before the
  target's next ``fmi2DoStep``. There is no Gauss-Seidel option. For
  same-rate instances this is exactly our ``coupling: jacobi``: on the
  standard system the two agree to about 5e-14 rad over 5 s (the doubles
  passed as doStep's t and h differ in the last bit now and then).
* **Times.** libcosim keeps integer nanoseconds and calls
  ``fmi2DoStep(t_k, t_{k+n} - t_k)`` with ``t = ns * 1e-9`` in double, so
  ``t + h`` is exactly the next communication point. Our master forms its
  times from integer nanoseconds too (``Execution.time_of``, ``ns * 1e-9``,
  ``h = t_{k+n} - t_k``); the last-bit differences that remain between the
  two (about 5e-14 rad in eta over 5 s) were not chased further.
* **Multi-rate.** A slow simulator's outputs become visible (to the
  connections and the observers) when the time reaches the end of its step,
  ``t_k + n h``; between its steps they hold the value of its last step end.
  Our master does the same with ``coupling: jacobi`` (and records them at
  their time with either coupling; Gauss-Seidel couples them one base step
  earlier). Outputs made visible right after the ``fmi2DoStep`` at ``t_k``,
  ``n - 1`` base steps early, would cost 2.5e-3 rad in eta over 2 s with
  the environment at 4 ms and the plant at 2 ms; with the outputs visible
  at the step end, our Jacobi matches libcosim bit for bit there too.
* **Initialisation.** Start values in the instantiated state, then
  setupExperiment (start, ``EndTime``) and enterInitializationMode, N =
  number of simulators rounds of setReal/getReal with the connections
  transferred, exitInitializationMode, outputs read and transferred -- the
  same initial outputs as ours (deviation 0 at t = 0).
* **Sampling.** The time-series observer (used here; the last-value
  observer would need a Python call per base step) stores one sample after
  initialisation (step 0) and one after each of a simulator's own steps,
  tagged with the step number and the time at its end: outputs are the
  values at that time, inputs the values the simulator used over the step
  that ended there. For same-rate instances that is what our Recorder
  records at every base tick. For slower instances :func:`run_libcosim`
  fills the base ticks between two samples from the earlier sample for
  outputs (zero-order hold) and from the later one for inputs (the value in
  use over the step), which is our Recorder's convention.
* **Manipulation.** An override set between two ``execution.step`` calls
  acts from the next macro step on (applied in the target's setReal before
  its doStep; on an output, to what the connections and observers read),
  as our EventPlayer's ``before_step``; :func:`run_libcosim` steps to each
  event tick with integer step counts. One difference: an event at tick 0
  is applied before libcosim's initialisation (ours: after it).
"""
import ctypes
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from gimbal_common.errors import GimbalCosimError

from ..master.algorithms import COUPLINGS
from ..master.manipulators import ACTIONS
from ..scenario.loader import parse_signal

OSP_NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"

#: FMI 2.0 variable type -> OSP InitialValue element (OSP has no Enumeration:
#: an enumeration value is an integer in FMI 2.0's C API).
_INITIAL_TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
                  "Boolean": "Boolean", "String": "String"}


class LibcosimError(GimbalCosimError, RuntimeError):
    """libcosim refused the configuration or failed while running it."""


class LibcosimUnavailable(LibcosimError, ImportError):
    """libcosimpy is not installed (``pip install -e '.[bench]'``)."""


def _import_libcosimpy():
    try:
        from libcosimpy import CosimExecution, CosimLogging, CosimManipulator, CosimObserver  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise LibcosimUnavailable(f"libcosimpy is not installed ({exc}); "
                                  "install the bench extra: pip install -e '.[bench]'") from exc
    import libcosimpy
    return libcosimpy


def _seconds(ticks):
    """Seconds as text libcosim reads back as exactly ``ticks`` ns (:func:`libcosim_seconds`)."""
    return libcosim_seconds(ticks)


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
        libcosimpy = _import_libcosimpy()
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


# ---------------------------------------------------------------- running
def _real_samples_function(libcosimpy):
    """``cosim_observer_slave_get_real_samples`` called directly.

    libcosimpy's ``time_series_real_samples`` trims its result by counting
    step numbers equal to 0, which drops a sample whenever the series
    starts at step 0 (the sample after initialisation).
    """
    from libcosimpy._internal import libcosimc
    f = libcosimc().cosim_observer_slave_get_real_samples
    f.restype = ctypes.c_int64
    f.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint32, ctypes.c_int64, ctypes.c_size_t,
                  ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_int64)]
    return f


class LibcosimRun:
    """What :func:`run_libcosim` measured besides the signals.

    Attributes
    ----------
    setup_s : float
        Wall time to create the execution (load and instantiate the FMUs).
    first_step_s : float
        Wall time of the first macro step, which includes libcosim's
        initialisation.
    step_s : float
        Wall time of the remaining macro steps (``steps - 1``).
    steps : int
        Macro steps run.
    config : Path
        The OspSystemStructure.xml used (deleted with its temporary folder
        unless ``config_dir`` was given).
    """

    def __init__(self):
        self.setup_s = self.first_step_s = self.step_s = 0.0
        self.steps = 0
        self.config = None

    @property
    def per_step_s(self):
        """Wall time per macro step after the first one, s."""
        return self.step_s / (self.steps - 1) if self.steps > 1 else float("nan")


def _event_plan(system, index, vr):
    """Events as ``(tick, slave, vr, "override" or "reset", value)``: what libcosim's override
    manipulator can do with the actions of :data:`gimbal_cosim.master.manipulators.ACTIONS`.

    An action whose result depends on the unmanipulated value (bias) is
    played as an override with its result where that value is a constant:
    on an unconnected input, whose value is its start value.
    """
    plan = []
    connected = {c.dst for c in system.scenario.connections}
    for e in sorted(system.scenario.events, key=lambda e: e.tick):
        action = ACTIONS[e.action]
        target = (e.tick, index[e.instance], vr(e.instance, e.variable))
        if action.modify is None:
            plan.append(target + ("reset", None))
            continue
        value = float(e.value)
        if action.uses_original:
            var = system.instances[e.instance].variables[e.variable]
            if var.causality != "input" or (e.instance, e.variable) in connected:
                raise LibcosimError(f"event at t = {e.time} s: a {e.action} on {e.instance}.{e.variable} (a "
                                    "connected input or an output) cannot be played with libcosim's override "
                                    "manipulator")
            start = system.instances[e.instance].spec.start.get(e.variable, (None,))[0]
            value = action.modify(float(start if start is not None else (var.start or 0.0)), value)
        plan.append(target + ("override", value))
    return plan


def run_libcosim(system, record, config_dir=None, log_level="WARNING", info=None):
    """Run a resolved system in libcosim to the scenario's stop time.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
    record : list of str
        ``"instance.variable"`` signals (Real) to return.
    config_dir : Path, optional
        Keep the OspSystemStructure.xml there (default: a temporary folder).
    log_level : str
        libcosim's console log level (TRACE ... FATAL).
    info : LibcosimRun, optional
        Filled with the wall times of set-up and stepping.

    Returns
    -------
    t : numpy.ndarray
        Times of the base-step grid, start to stop time, s.
    signals : dict
        ``{"instance.variable": numpy.ndarray}`` on that grid: after
        initialisation, then after every base step; a slower instance's
        values filled in between its steps as our Recorder does
        (time-series observer, see the module docstring).

    Raises
    ------
    LibcosimUnavailable
        libcosimpy is not installed.
    LibcosimError
        libcosim refused the configuration or a step failed.
    """
    libcosimpy = _import_libcosimpy()
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message

    log_output_level(getattr(CosimLogLevel, log_level.upper()))
    sc = system.scenario
    base = system.base_ns
    stop_tick = round((sc.stop_time - sc.start_time) * 1e9 / base)
    info = LibcosimRun() if info is None else info
    with tempfile.TemporaryDirectory(prefix="gimbal_osp_") as tmp:
        folder = Path(config_dir) if config_dir is not None else Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        cfg = write_osp_config(system, folder / "OspSystemStructure.xml")
        info.config = cfg
        t0 = time.perf_counter()
        try:
            execution = CosimExecution.from_osp_config_file(str(cfg))
        except AssertionError as exc:
            raise LibcosimError(f"libcosim refused {cfg}: {exc}") from None
        info.setup_s = time.perf_counter() - t0
        index = {si.name.decode(): si.index for si in execution.slave_infos()}
        refs = {}
        for name, idx in index.items():
            refs[name] = {v.name.decode(): v.reference for v in execution.slave_variables(idx)}

        def vr(inst, var):
            try:
                return refs[inst][var]
            except KeyError:
                raise LibcosimError(f"libcosim has no variable {inst}.{var}") from None

        signals = _record_plan(system, record, index, vr)
        observer = CosimObserver.create_time_series(buffer_size=stop_tick + 1)
        execution.add_observer(observer)
        for sig, idx, ref, _input in signals:
            if not observer.start_time_series(idx, ref, CosimVariableType.REAL):
                raise LibcosimError(f"cannot observe {sig}: {get_last_error_message()}")
        plan = _event_plan(system, index, vr)
        manipulator = None
        if plan:
            manipulator = CosimManipulator.create_override()
            execution.add_manipulator(manipulator)

        def apply(tick):
            while plan and plan[0][0] <= tick:
                _tick, idx, ref, action, value = plan.pop(0)
                ok = (manipulator.reset_variables(idx, CosimVariableType.REAL, [ref]) if action == "reset"
                      else manipulator.slave_real_values(idx, [ref], [value]))
                if not ok:
                    raise LibcosimError(f"event at tick {_tick}: {get_last_error_message()}")

        def step(n):
            if n > 0 and not execution.step(n):
                raise LibcosimError(f"libcosim step failed near t = {execution.status().current_time / 1e9:.6f} s: "
                                    f"{get_last_error_message()}")

        tick = 0
        apply(0)  # libcosim applies these before its initialisation (our master: after it)
        t0 = time.perf_counter()
        if stop_tick > 0:
            step(1)
            tick = 1
        info.first_step_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        while tick < stop_tick:
            nxt = min(plan[0][0], stop_tick) if plan else stop_tick
            nxt = max(nxt, tick)
            step(nxt - tick)
            tick = nxt
            apply(tick)
        info.step_s = time.perf_counter() - t0
        info.steps = stop_tick
        state = execution.status()
        if state.current_time != round(sc.start_time * 1e9) + stop_tick * base:
            raise LibcosimError(f"libcosim stopped at {state.current_time} ns, not at the stop time")

        out = _time_series(libcosimpy, observer, signals, stop_tick)
        del execution, observer, manipulator
    t0 = round(sc.start_time * 1e9)
    t = np.array([(t0 + k * base) * 1e-9 for k in range(stop_tick + 1)])  # as our master's time_of
    return t, out


# ------------------------------------------------- scenario files and SSP runs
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


def libcosim_seconds(ticks):
    """Seconds as text that libcosim reads back as exactly ``ticks`` ns.

    libcosim converts a time in seconds with ``to_duration``, a
    ``duration_cast`` that multiplies by 1e9 in double and *truncates*: the
    shortest decimal of 20 ms (0.02) comes back as 20,000,000 ns, but that of
    65 us comes back as 64,999 ns, and a step size hint one nanosecond short
    makes the fixed-step algorithm's integer division pick the wrong
    decimation factor. This returns the shortest decimal when it survives
    the round trip, else the next double up that does.
    """
    x = ticks / 1e9
    while int(x * 1e9) < ticks:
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
    stop_tick = round((sc.stop_time - sc.start_time) * 1e9 / base)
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


def _record_plan(system, record, index, vr):
    """``[(signal, slave index, value reference, is_input)]``; all problems at once."""
    plan, problems = [], []
    for sig in record:
        p = parse_signal(sig)
        if p is None or p[0] not in index:
            problems.append(f"{sig!r}: not 'instance.variable' of this system")
            continue
        var = system.instances[p[0]].variables.get(p[1]) if p[0] in system.instances else None
        if var is None or var.type != "Real":
            problems.append(f"{sig!r}: {p[0]} has no Real variable {p[1]!r}")
            continue
        plan.append((sig, index[p[0]], vr(*p), var.causality == "input"))
    if problems:
        raise LibcosimError("cannot record: " + "; ".join(problems))
    return plan


def _time_series(libcosimpy, observer, plan, stop_tick):
    """Samples of a time-series observer on the base-step grid, a slower instance's values
    filled in between its steps as our Recorder does (:func:`run_libcosim`, :func:`run_libcosim_ssp`)."""
    from libcosimpy._internal import get_last_error_message

    get = _real_samples_function(libcosimpy)
    n_max = stop_tick + 1
    values = (ctypes.c_double * n_max)()
    steps = (ctypes.c_int64 * n_max)()
    times = (ctypes.c_int64 * n_max)()
    ticks = np.arange(stop_tick + 1)
    out = {}
    for name, idx, ref, is_input in plan:
        got = get(observer.ptr(), idx, ref, 0, n_max, values, steps, times)
        if got < 0:
            raise LibcosimError(f"cannot read the samples of {name}: {get_last_error_message()}")
        st = np.frombuffer(steps, dtype=np.int64, count=got).copy()
        va = np.frombuffer(values, dtype=np.float64, count=got).copy()
        if got == 0 or st[0] != 0:
            raise LibcosimError(f"{name}: no sample after initialisation (step 0)")
        # a slow instance has samples only at its own step ends (step numbers
        # count base steps): an output holds its value until the next sample,
        # an input sample stands for the step it ends
        if is_input:
            pos = np.minimum(np.searchsorted(st, ticks, side="left"), got - 1)
        else:
            pos = np.searchsorted(st, ticks, side="right") - 1
        out[name] = va[pos]
    return out


def run_libcosim_ssp(system, ssp_path, record, scenario_file=None, log_level="WARNING"):
    """Run an exported SSP in libcosim (``CosimExecution.from_ssp_file``).

    Everything about the system -- components, connections, parameter
    bindings, base step and step size hints -- comes from the SSP as
    libcosim's own SSP loader reads it; ``system`` only says how long to run
    and what the recorded signals are. The events come from a libcosim
    scenario file (:func:`write_libcosim_scenario`) played by libcosim's
    scenario manager, so both exported files are what is tested.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
        The system the SSP was exported from (stop time, variable types).
    ssp_path : str or Path
        The ``.ssp`` archive, an SSP directory or a ``.ssd`` file.
    record : list of str
        ``"instance.variable"`` Real signals to return.
    scenario_file : str or Path, optional
        A libcosim scenario file to play.
    log_level : str
        libcosim's console log level.

    Returns
    -------
    t, signals
        As :func:`run_libcosim`.
    """
    libcosimpy = _import_libcosimpy()
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message

    log_output_level(getattr(CosimLogLevel, log_level.upper()))
    sc = system.scenario
    base = system.base_ns
    stop_tick = round((sc.stop_time - sc.start_time) * 1e9 / base)
    try:
        execution = CosimExecution.from_ssp_file(str(ssp_path))
    except AssertionError:
        raise LibcosimError(f"libcosim refused {ssp_path}: {get_last_error_message()}") from None
    index = {si.name.decode(): si.index for si in execution.slave_infos()}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(idx)}
            for name, idx in index.items()}

    def vr(inst, var):
        try:
            return refs[inst][var]
        except KeyError:
            raise LibcosimError(f"libcosim has no variable {inst}.{var}") from None

    plan = _record_plan(system, record, index, vr)
    observer = CosimObserver.create_time_series(buffer_size=stop_tick + 1)
    execution.add_observer(observer)
    for sig, idx, ref, _input in plan:
        if not observer.start_time_series(idx, ref, CosimVariableType.REAL):
            raise LibcosimError(f"cannot observe {sig}: {get_last_error_message()}")
    manager = None
    if scenario_file is not None:
        manager = CosimManipulator.create_scenario_manager()
        execution.add_manipulator(manager)
        if not execution.load_scenario(manager, str(scenario_file)):
            raise LibcosimError(f"libcosim refused the scenario {scenario_file}: {get_last_error_message()}")
    if stop_tick > 0 and not execution.step(stop_tick):
        raise LibcosimError(f"libcosim step failed near t = {execution.status().current_time / 1e9:.6f} s: "
                            f"{get_last_error_message()}")
    state = execution.status()
    if state.current_time != round(sc.start_time * 1e9) + stop_tick * base:
        raise LibcosimError(f"libcosim stopped at {state.current_time} ns, not at the stop time "
                            "(does the SSP's base step match the scenario's?)")
    out = _time_series(libcosimpy, observer, plan, stop_tick)
    del execution, observer, manager
    t0 = round(sc.start_time * 1e9)
    return np.array([(t0 + k * base) * 1e-9 for k in range(stop_tick + 1)]), out


__all__ = ["coupling_note", "write_osp_config", "osp_config_xml", "osp_schema", "validate_osp_config", "run_libcosim",
           "LibcosimRun", "LibcosimError", "LibcosimUnavailable", "OSP_NAMESPACE",
           "libcosim_seconds", "libcosim_scenario", "write_libcosim_scenario", "run_libcosim_ssp"]
