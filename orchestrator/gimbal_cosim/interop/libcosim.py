"""The same system run in the Open Simulation Platform's libcosim (libcosimpy).

:func:`run_libcosim` runs a resolved :class:`gimbal_cosim.scenario.system.System`
in libcosim from the ``OspSystemStructure.xml`` of :mod:`.osp`
(``CosimExecution.from_osp_config_file``) to the scenario's stop time, plays
the scenario's events with libcosim's override manipulator and returns the
requested signals on the base-step grid; :func:`run_libcosim_ssp` runs an
exported SSP with the events of a libcosim scenario file. Both serve as a
cross-check of our master and as a speed reference (``bench/bench_master.py``,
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
* **Sampling.** The time-series observer (used here for Reals and
  Integers; the last-value observer would need a Python call per base
  step, and cannot read the values after initialisation) stores one sample
  after initialisation (step 0) and one after each of a simulator's own
  steps, tagged with the step number and the time at its end: outputs are
  the values at that time, inputs the values the simulator used over the
  step that ended there. For same-rate instances that is what our Recorder
  records at every base tick. For slower instances :func:`run_libcosim`
  fills the base ticks between two samples from the earlier sample for
  outputs (zero-order hold) and from the later one for inputs (the value in
  use over the step), which is our Recorder's convention. libcosim keeps no
  time series of Booleans and Strings; they are read from its file
  observer, which samples at the same points (:mod:`.libcosim_observers`).
* **Types.** Real, Integer, Boolean and String variables are connected,
  given initial values (from the SSD's bindings or the OSP file),
  overridden, reset and observed alike, and our Jacobi master agrees with
  libcosim bit for bit on all four (tests/test_libcosim.py). FMI 2.0
  Enumeration variables libcosim leaves out of the model description it
  reads; every use of one is refused before libcosim runs
  (:func:`gimbal_cosim.interop.osp.libcosim_problems`, :func:`ssd_problems`).
* **Manipulation.** An override set between two ``execution.step`` calls
  acts from the next macro step on (applied in the target's setReal before
  its doStep; on an output, to what the connections and observers read),
  as our EventPlayer's ``before_step``; :func:`run_libcosim` steps to each
  event tick with integer step counts. One difference: an event at tick 0
  is applied before libcosim's initialisation (ours: after it).
"""
import tempfile
import time
from pathlib import Path

import numpy as np

from ..master.clock import Clock
from ..master.manipulators import ACTIONS
from ..master.values import start_value
from ..timebase import seconds
from .libcosim_observers import Observation, record_plan
from .osp import (LIBCOSIM_ACTIONS, LibcosimError, import_libcosimpy, libcosim_problems, write_osp_config)
from .ssp import NSMAP
from .types import typed_value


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
    """Events as ``(tick, slave, vr, type, "override" or "reset", value)``: what libcosim's
    override manipulator can do with the actions of :data:`gimbal_cosim.master.manipulators.ACTIONS`.

    An action whose result depends on the unmanipulated value (bias) is
    played as an override with its result where that value is a constant:
    on an unconnected input, whose value is its start value.
    """
    plan = []
    connected = {c.dst for c in system.scenario.connections}
    for e in sorted(system.scenario.events, key=lambda e: e.tick):
        action = ACTIONS[e.action]
        var = system.instances[e.instance].variables[e.variable]
        if action.name not in LIBCOSIM_ACTIONS[var.type]:
            raise LibcosimError(f"event at t = {e.time} s: libcosim cannot {action.name} a {var.type} "
                                f"({e.instance}.{e.variable})")
        target = (e.tick, index[e.instance], vr(e.instance, e.variable), var.type)
        if action.modify is None:
            plan.append(target + ("reset", None))
            continue
        value = typed_value(var, e.value)
        if action.uses_original:
            if var.causality != "input" or (e.instance, e.variable) in connected:
                raise LibcosimError(f"event at t = {e.time} s: a {e.action} on {e.instance}.{e.variable} (a "
                                    "connected input or an output) cannot be played with libcosim's override "
                                    "manipulator")
            start = system.instances[e.instance].spec.start.get(e.variable, (None,))[0]
            original = typed_value(var, start) if start is not None else start_value(var)
            value = typed_value(var, action.modify(original, value))
        plan.append(target + ("override", value))
    return plan


def _clock(system):
    """The run's time grid, as our master's (:class:`gimbal_cosim.master.clock.Clock`)."""
    sc = system.scenario
    return Clock.of(sc.start_time, sc.stop_time, system.base_ns)


def _references(execution):
    """``(index, vr)``: slave index by instance name, and ``vr(instance, variable)``."""
    index = {si.name.decode(): si.index for si in execution.slave_infos()}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(idx)}
            for name, idx in index.items()}

    def vr(inst, var):
        try:
            return refs[inst][var]
        except KeyError:
            raise LibcosimError(f"libcosim has no variable {inst}.{var}") from None
    return index, vr


def _observe(execution, system, record, index, vr, clock, log_dir):
    """The observers of the ``record`` signals, added to ``execution`` (:class:`.Observation`)."""
    observation = Observation(record_plan(system, record, index, vr), clock.stop_tick, log_dir)
    observation.attach(execution)
    return observation


def _step(execution, n):
    """``n`` macro steps of libcosim (none for ``n`` = 0)."""
    from libcosimpy._internal import get_last_error_message

    if n > 0 and not execution.step(n):
        raise LibcosimError(f"libcosim step failed near t = {seconds(execution.status().current_time):.6f} s: "
                            f"{get_last_error_message()}")


def _check_stopped(execution, clock, hint=""):
    """libcosim's time is the stop time, to the nanosecond."""
    stopped = execution.status().current_time
    if stopped != clock.start_ns + clock.stop_tick * clock.base_ns:
        raise LibcosimError(f"libcosim stopped at {stopped} ns, not at the stop time{hint}")


def _times(clock):
    """The base-step grid, start to stop time, s, as our master's ``time_of``."""
    return np.array([clock.time_of(k) for k in range(clock.stop_tick + 1)])


def _play(execution, plan, clock, info):
    """Step libcosim to the stop time, applying the event ``plan`` at its ticks; times into ``info``."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy._internal import get_last_error_message

    manipulator = None
    if plan:
        manipulator = CosimManipulator.create_override()
        execution.add_manipulator(manipulator)

    def apply(tick):
        while plan and plan[0][0] <= tick:
            at, idx, ref, var_type, action, value = plan.pop(0)
            ok = (manipulator.reset_variables(idx, CosimVariableType[var_type.upper()], [ref]) if action == "reset"
                  else getattr(manipulator, f"slave_{var_type.lower()}_values")(idx, [ref], [value]))
            if not ok:
                raise LibcosimError(f"event at tick {at}: {get_last_error_message()}")

    stop_tick, tick = clock.stop_tick, 0
    apply(0)  # libcosim applies these before its initialisation (our master: after it)
    t0 = time.perf_counter()
    if stop_tick > 0:
        _step(execution, 1)
        tick = 1
    info.first_step_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    while tick < stop_tick:
        nxt = max(min(plan[0][0], stop_tick) if plan else stop_tick, tick)
        _step(execution, nxt - tick)
        tick = nxt
        apply(tick)
    info.step_s = time.perf_counter() - t0
    info.steps = stop_tick
    return manipulator


def run_libcosim(system, record, config_dir=None, log_level="WARNING", info=None):
    """Run a resolved system in libcosim to the scenario's stop time.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
    record : list of str
        ``"instance.variable"`` signals (inputs or outputs, Real, Integer,
        Boolean or String) to return.
    config_dir : Path, optional
        Keep the OspSystemStructure.xml (and the file observers' files) there
        (default: a temporary folder).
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
        (:mod:`.libcosim_observers`). float64 for a Real, int64 for an
        Integer, bool for a Boolean, str objects for a String.

    Raises
    ------
    LibcosimUnavailable
        libcosimpy is not installed.
    LibcosimError
        The system uses what libcosim cannot handle (an Enumeration
        variable, :func:`gimbal_cosim.interop.osp.libcosim_problems`),
        libcosim refused the configuration or a step failed.
    """
    import_libcosimpy()
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    _refuse(libcosim_problems(system, record), system)
    log_output_level(getattr(CosimLogLevel, log_level.upper()))
    clock = _clock(system)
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
        observation = manipulator = None
        try:
            index, vr = _references(execution)
            observation = _observe(execution, system, record, index, vr, clock, folder / "observers")
            manipulator = _play(execution, _event_plan(system, index, vr), clock, info)
            _check_stopped(execution, clock)
        finally:
            execution = manipulator = None  # libcosim closes the file observers' files with the execution
            if observation is not None:
                observation.close()
        out = observation.signals()
    return _times(clock), out


def _refuse(problems, system, tool="libcosim"):
    if problems:
        raise LibcosimError(f"{tool} cannot run {system.scenario.path.name}:\n  " + "\n  ".join(problems))


def _ssd_text(ssp_path):
    """The SSD of an ``.ssp`` archive, an SSP directory or an ``.ssd`` file, as bytes."""
    import zipfile

    path = Path(ssp_path)
    if path.is_dir():
        return (path / "SystemStructure.ssd").read_bytes()
    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as z:
            return z.read("SystemStructure.ssd")
    return path.read_bytes()


def ssd_problems(ssp_path):
    """What in an SSD libcosim 0.11.2 cannot read, as messages naming each connector.

    Its SSP parser meets an ``ssc:Enumeration`` (or ``ssc:Binary``) connector
    with an internal error that aborts the process (``COSIM_PANIC_M("Don't
    know how to handle Enumeration type!")`` in ``ssp_parser.cpp``), so such
    an SSD must not be handed to it.
    """
    from lxml import etree

    problems = []
    root = etree.fromstring(_ssd_text(ssp_path))
    for comp in root.iterfind(".//ssd:Component", NSMAP):
        for k in comp.findall("ssd:Connectors/ssd:Connector", NSMAP):
            kind = k[0].tag.split("}")[1] if len(k) else None
            if kind in ("Enumeration", "Binary"):
                problems.append(f"SystemStructure.ssd:{k.sourceline}: connector {comp.get('name')}.{k.get('name')} "
                                f"is an ssc:{kind}; libcosim 0.11.2's SSP parser aborts the process on one "
                                f"('Don't know how to handle {kind} type!')")
    return problems


def run_libcosim_ssp(system, ssp_path, record, scenario_file=None, log_level="WARNING"):
    """Run an exported SSP in libcosim (``CosimExecution.from_ssp_file``).

    Everything about the system -- components, connections, parameter
    bindings, base step and step size hints -- comes from the SSP as
    libcosim's own SSP loader reads it; ``system`` only says how long to run
    and what the recorded signals are. The events come from a libcosim
    scenario file (:func:`write_libcosim_scenario`) played by libcosim's
    scenario manager, so both exported files are what is tested.

    Before libcosim sees the SSP, what it cannot handle is refused: an
    ``ssc:Enumeration`` connector (:func:`ssd_problems`: libcosim would
    abort the process) and every use of an Enumeration variable in
    ``system`` (libcosim ignores them; it would drop a binding of one with a
    warning and run on without it).

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
        The system the SSP was exported from (stop time, variable types).
    ssp_path : str or Path
        The ``.ssp`` archive, an SSP directory or a ``.ssd`` file.
    record : list of str
        ``"instance.variable"`` signals to return (Real, Integer, Boolean, String).
    scenario_file : str or Path, optional
        A libcosim scenario file to play.
    log_level : str
        libcosim's console log level.

    Returns
    -------
    t, signals
        As :func:`run_libcosim`.

    Raises
    ------
    LibcosimError
        Naming everything libcosim cannot handle, before it runs; or what
        libcosim refused.
    """
    import_libcosimpy()
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy._internal import get_last_error_message

    _refuse(ssd_problems(ssp_path) + libcosim_problems(system, record), system)
    log_output_level(getattr(CosimLogLevel, log_level.upper()))
    clock = _clock(system)
    with tempfile.TemporaryDirectory(prefix="gimbal_ssp_") as tmp:
        try:
            execution = CosimExecution.from_ssp_file(str(ssp_path))
        except AssertionError:
            raise LibcosimError(f"libcosim refused {ssp_path}: {get_last_error_message()}") from None
        observation = manager = None
        try:
            index, vr = _references(execution)
            observation = _observe(execution, system, record, index, vr, clock, Path(tmp))
            if scenario_file is not None:
                manager = CosimManipulator.create_scenario_manager()
                execution.add_manipulator(manager)
                if not execution.load_scenario(manager, str(scenario_file)):
                    raise LibcosimError(f"libcosim refused the scenario {scenario_file}: {get_last_error_message()}")
            _step(execution, clock.stop_tick)
            _check_stopped(execution, clock, " (does the SSP's base step match the scenario's?)")
        finally:
            execution = manager = None  # libcosim closes the file observers' files with the execution
            if observation is not None:
                observation.close()
        out = observation.signals()
    return _times(clock), out


__all__ = ["run_libcosim", "run_libcosim_ssp", "LibcosimRun", "ssd_problems"]
