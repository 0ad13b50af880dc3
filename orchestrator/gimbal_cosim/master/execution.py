"""The execution: it owns the clock, the instances and the parts that plug in
(libcosim's ``execution``).

The parts: the coupling algorithm (:mod:`gimbal_cosim.master.algorithms`),
which initialises the instances and decides who steps when with whose
outputs; observers (:mod:`gimbal_cosim.master.observers`), which read the
instances through :meth:`Instance.reader
<gimbal_cosim.master.instance.Instance.reader>`; manipulators
(:mod:`gimbal_cosim.master.manipulators`), which act through the instances'
modifiers. Before initialisation each part names what it reads
(``Observer.observed``) or modifies (``Manipulator.manipulated``), and the
execution lays out the instances' arrays for exactly that.

Time is an integer count of base steps (``tick``) over integer nanoseconds
(:class:`gimbal_cosim.master.clock.Clock`): the time of tick ``k`` is
``(start_ns + k * base_ns) * 1e-9``, computed, never accumulated, and a
step from tick ``k`` to ``k + n`` is ``doStep(t_k, t_{k+n} - t_k)``, so
``t + h`` lands exactly on the next communication point (as in libcosim).

Per macro step no dictionaries or names are looked up: every instance has
one preallocated ctypes input array and one output array, connections are
``(destination index, source array, source index)`` triples
(:mod:`gimbal_cosim.master.instance`), and the FMI calls are fmpy's raw
functions (:mod:`gimbal_cosim.master.slave`).
"""
from __future__ import annotations

import logging
import shutil
import time
from typing import TYPE_CHECKING, Any

from gimbal_common.errors import GimbalCosimError

from . import reaper, signals
from .algorithms import COUPLINGS
from .algorithms.algorithm import Algorithm
from .clock import Clock
from .errors import RunInterrupted, SlaveError
from .instance import Instance
from .manipulators import NEVER
from .parts import RunResult
from .remote import STOP_GRACE, RemoteSlave, close_slaves
from .slave import AbstractSlave, Slave

if TYPE_CHECKING:
    from .manipulators import Manipulator
    from .observers import Observer

log = logging.getLogger("gimbal_cosim")


class Execution:
    """Owns the clock and the instances; runs an algorithm with observers and manipulators.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
        The resolved system (the master imports nothing of the scenario
        package: it reads ``scenario``, ``instances``, ``order``, ``base_ns``).
    separate_processes : bool
        Run the instances marked ``separate_process: true`` in worker
        processes (:mod:`gimbal_cosim.master.remote`); ``False`` runs every instance
        here (a sweep, which already uses every core for its variants).

    Attributes
    ----------
    system : gimbal_cosim.scenario.system.System
    clock : Clock
    tick : int
        The current tick: the macro step in progress starts at it.
    instances : dict of str to Instance
        In the system's order; made by :meth:`initialize`.
    slaves : list of AbstractSlave
        Every slave made, closed at the end even if the set-up fails.
    algorithm : Algorithm
        The scenario's coupling (:data:`gimbal_cosim.master.algorithms.COUPLINGS`).
    observers : list of Observer
    manipulators : list of Manipulator
    """

    def __init__(self, system: Any, separate_processes: bool = True):
        self.system = system
        self.separate_processes = separate_processes
        sc = system.scenario
        self.clock = Clock.of(sc.start_time, sc.stop_time, system.base_ns)
        self.tick = 0
        self.instances: dict[str, Instance] = {}
        self.slaves: list[AbstractSlave] = []
        self.algorithm: Algorithm = COUPLINGS[sc.coupling].for_system(system)
        self.observers: list[Observer] = []
        self.manipulators: list[Manipulator] = []
        self._fmu_log = _FmuLog()

    # ----------------------------------------------------------- the clock
    @property
    def start_time(self) -> float:
        """The start time, s."""
        return self.clock.start_time

    @property
    def base_ns(self) -> int:
        """The base step, ns."""
        return self.clock.base_ns

    @property
    def base_step(self) -> float:
        """The base step, s."""
        return self.clock.base_step

    @property
    def stop_tick(self) -> int:
        """The number of base steps of the run."""
        return self.clock.stop_tick

    def time_of(self, tick: int) -> float:
        """Simulation time of ``tick`` (s), formed as libcosim forms it (``ns * 1e-9``)."""
        return self.clock.time_of(tick)

    @property
    def time(self) -> float:
        """The current time, s."""
        return self.clock.time_of(self.tick)

    # ----------------------------------------------------------- the parts
    def add_observer(self, obs: Observer) -> None:
        """Plug in an observer (before :meth:`run`)."""
        self.observers.append(obs)

    def add_manipulator(self, man: Manipulator) -> None:
        """Plug in a manipulator (before :meth:`run`)."""
        self.manipulators.append(man)

    # ----------------------------------------------------------- set-up
    def _instantiate(self):
        sys_ = self.system
        # Worker processes first: they start (and import) while the others load here.
        remote = {n for n in sys_.order if self.separate_processes and sys_.instances[n].spec.separate_process}
        slaves = {}
        for name in sorted(sys_.order, key=lambda n: n not in remote):
            r = sys_.instances[name]
            if name in remote:
                slaves[name] = RemoteSlave(r.spec.fmu, name, logger=self._fmu_log, reuse_key=r.sha256,
                                           timeout=r.spec.timeout)
            else:
                slaves[name] = Slave(r.spec.fmu, name, logger=self._fmu_log)
            self.slaves.append(slaves[name])
            extracted = _extracted(slaves[name])
            if extracted:   # removed even if this process dies (reaper)
                reaper.watch_dir(extracted)
        manipulated = [(i, v) for m in self.manipulators for i, v in m.manipulated()]
        live = {n: set() for n in sys_.order}   # outputs others need at every step
        for c in sys_.scenario.connections:
            live[c.src[0]].add(c.src[1])
        for i, v in manipulated:
            if sys_.instances[i].variables[v].causality == "output":
                live[i].add(v)
        observed = {n: set() for n in sys_.order}
        for obs in self.observers:
            for i, v in obs.observed():
                observed[i].add(v)
        for name in sys_.order:
            self.instances[name] = Instance(sys_.instances[name], slaves[name], sys_.base_ns,
                                            live[name], observed[name])
        for c in sys_.scenario.connections:
            self.instances[c.dst[0]].connect(c.dst[1], self.instances[c.src[0]].source(c.src[1]))
        for i, v in manipulated:
            self.instances[i].expose_for_setting(v)
        for inst in self.instances.values():
            inst.finish_setup()

    def initialize(self) -> None:
        """Instantiate and wire every instance, then let the algorithm initialise them."""
        self._instantiate()
        self.algorithm.setup(list(self.instances.values()), self.clock)
        self.algorithm.breakpoints(self._next_manipulation)
        self.algorithm.initialize()

    def _next_manipulation(self, tick: int) -> int:
        """The first tick ``>= tick`` at which a manipulator may act (:meth:`Algorithm.breakpoints
        <gimbal_cosim.master.algorithms.algorithm.Algorithm.breakpoints>`)."""
        return min((m.next_needed(tick) for m in self.manipulators), default=NEVER)

    # ----------------------------------------------------------- running
    def start(self) -> None:
        """Initialise the instances and tell the observers (the first step starts at tick 0)."""
        self.initialize()
        for obs in self.observers:
            obs.started(self)
        self.algorithm.sample_in_spans(self.observers)

    def simulate_until(self, tick: int) -> None:
        """Take macro steps until the current tick is ``tick`` (at most the stop tick), after :meth:`start`.

        Where no part has anything to do for a while (the manipulators act
        and the observers look only at some ticks: ``next_needed``), the
        algorithm may take the steps in between as one span
        (:meth:`Algorithm.span <gimbal_cosim.master.algorithms.algorithm.Algorithm.span>`:
        the step kernel, :mod:`gimbal_cosim.master.step_kernel`); the
        observers then see the span's last step.
        """
        algorithm = self.algorithm
        commencing, do_step = algorithm.step_commencing, algorithm.do_step
        span, take_span = algorithm.span, algorithm.take_span
        observers, manipulators = self.observers, self.manipulators
        stop = signals.current()   # a signal held while an FMU computed is raised here, between ticks
        end = min(tick, self.clock.stop_tick)
        k = self.tick
        while k < end:
            if stop.pending is not None:
                signals.check()
            self.tick = k
            k1 = k
            if algorithm.takes_spans:   # which ticks the parts need: asked only where it can matter
                quiet = end
                for m in manipulators:
                    quiet = min(quiet, m.next_needed(k))
                for obs in observers:
                    quiet = min(quiet, obs.next_needed(k + 1))
                if quiet > k:
                    k1 = span(k, quiet)
            if k1 > k:
                try:
                    reached = take_span(k, k1)
                    if reached is not None:
                        k1 = reached
                except GimbalCosimError as exc:
                    self.tick = getattr(exc, "tick", k)
                    raise
            else:
                k1 = k + 1
                commencing(k)
                for m in manipulators:
                    m.before_step(self, k)
                do_step(k)
            # The step's end and its observers are one: a signal waits for the next tick, so
            # the time a run reports is always that of its last recorded step.
            stop.holding += 1
            try:
                self.tick = k1
                for obs in observers:
                    obs.stepped(self, k1)
            finally:
                stop.holding -= 1
            k = k1

    def run(self) -> RunResult:
        """Initialise and run to the stop time; always terminates and frees.

        SIGINT (Ctrl-C), SIGTERM and SIGHUP end the run as Ctrl-C does
        (:func:`gimbal_cosim.master.signals.interrupts`): the instances are
        freed, the workers ended (given :data:`~gimbal_cosim.master.remote.STOP_GRACE`
        s to release their instances, then killed), their files removed.

        Returns
        -------
        RunResult
            ``status`` is ``completed``, ``failed`` (an FMI error or fatal
            status, a discarded step, a NaN or Inf output, a worker that died
            or did not answer within its instance's ``timeout``; ``message``
            names instance, function or variable and time) or ``interrupted``
            (Ctrl-C or a signal, named in ``message`` and ``signal``; also a
            run during whose end a signal arrived). Observers have seen
            everything up to the failure.
        """
        result = RunResult()
        wall0 = time.perf_counter()
        with signals.interrupts(on_abandon=self._abandon, watch=True):
            try:
                self.start()
                self.simulate_until(self.clock.stop_tick)
                result.status = "completed"
            except KeyboardInterrupt as exc:
                self._interrupted(result, getattr(exc, "signum", None))
            except GimbalCosimError as exc:
                result.status = "failed"
                result.message = str(exc)
                result.error = exc
            finally:
                with signals.held():   # a second signal must not cut the clean-up short
                    self.finish(result, wall0)
                    late = signals.consume()   # one that came while the observers finished
                    if late is not None and result.status != "interrupted":
                        self._interrupted(result, late)
        return result

    def finish(self, result: RunResult, wall0: float | None = None) -> None:
        """Free every slave and tell the observers how the run ended (also after a failure).

        After a signal the workers get :data:`~gimbal_cosim.master.remote.STOP_GRACE`
        s together to release their instances; otherwise each gets its
        instance's ``timeout``. A signal that arrived and was not raised (it
        waited for an FMU call, or for this clean-up) makes the run interrupted.
        """
        result.ticks = self.tick
        result.simulated_time = self.tick * self.base_step
        signalled = result.status == "interrupted" or signals.current().pending is not None
        close_slaves(self.slaves, grace=STOP_GRACE if signalled else None)
        for slave in self.slaves:
            extracted = _extracted(slave)
            if extracted:
                reaper.forget_dir(extracted)
        late = signals.consume()
        if late is not None and result.status != "interrupted":
            self._interrupted(result, late)
        self._fmu_log.flush(result.message)
        if wall0 is not None:
            result.wall_time = time.perf_counter() - wall0
        for obs in self.observers:
            try:
                obs.finished(self, result)
            except Exception as exc:  # an observer must not hide the run's own error
                log.error("observer %s failed: %s", type(obs).__name__, exc)

    def _interrupted(self, result: RunResult, signum: int | None) -> None:
        failed = result.message if result.status == "failed" else ""
        result.status = "interrupted"
        result.signal = signum
        by = f"by {signals.describe(signum)}" if signum else "(Ctrl-C)"
        result.message = (f"interrupted {by} at t = {self.time:.6f} s"
                          + (f"; the run had failed: {failed}" if failed else ""))
        result.error = RunInterrupted(result.message)

    def _abandon(self, signum: int, why: str) -> None:
        """The last resort after a signal the main thread cannot take (an FMU call here that
        never returns; :mod:`gimbal_cosim.master.signals`), from the watchdog thread: nothing
        that calls into an FMU. Workers are killed, every extracted FMU is removed, the
        observers are told (the rows streamed so far, and those a span had taken, are written)."""
        for slave in self.slaves:
            abandon = getattr(slave, "abandon", None)
            if abandon is not None:
                abandon()
            else:   # an in-process Slave: its FMU cannot be freed; its files can
                extracted = _extracted(slave)
                if extracted:
                    shutil.rmtree(extracted, ignore_errors=True)
        result = RunResult()
        result.ticks, result.simulated_time = self.tick, self.tick * self.base_step
        self._interrupted(result, signum)
        result.message += f": {why}"
        try:
            self.algorithm.abandoned()   # the rows a span took before the call that hangs
        except Exception:
            pass
        for obs in self.observers:
            try:
                obs.finished(self, result)
            except Exception:
                pass

    # ----------------------------------------------------------- state
    def save_state(self) -> ExecutionState:
        """The state between two macro steps: every FMU's (fmi2GetFMUstate), the master's
        arrays and modifiers, the tick.

        Every instance's FMU must declare ``canGetAndSetFMUstate``. Observers
        keep what they saw: after :meth:`restore_state` they see the steps
        again (a recorder's rows carry their tick). Free it with
        :meth:`release_state` (or leave it to the end of the run).

        Raises
        ------
        SlaveError
            Naming every instance whose FMU cannot save its state.
        """
        cannot = [n for n, inst in self.instances.items() if not inst.slave.can_save_state]
        if cannot:
            raise SlaveError(f"cannot save the execution's state: the FMU of {', '.join(cannot)} "
                             "cannot save its state (canGetAndSetFMUstate is false)")
        states = {}
        try:
            for name, inst in self.instances.items():
                states[name] = inst.save_state()
        except GimbalCosimError:
            for name, st in states.items():
                self.instances[name].release_state(st)
            raise
        return ExecutionState(self.tick, states, self.algorithm.save_state())

    def restore_state(self, state: ExecutionState) -> None:
        """Return to a state :meth:`save_state` gave: the instances, the tick, the manipulators' place."""
        for name, inst in self.instances.items():
            inst.restore_state(state.instances[name])
        self.tick = state.tick
        self.algorithm.restore_state(state.algorithm)
        for m in self.manipulators:
            m.state_restored(self, state.tick)

    def release_state(self, state: ExecutionState) -> None:
        """Free the FMU states of a :meth:`save_state` (fmi2FreeFMUstate)."""
        for name, inst in self.instances.items():
            inst.release_state(state.instances[name])


class ExecutionState:
    """A saved execution state (:meth:`Execution.save_state`).

    Attributes
    ----------
    tick : int
        The tick the next macro step starts at.
    instances : dict of str to tuple
        Every instance's state (:meth:`Instance.save_state
        <gimbal_cosim.master.instance.Instance.save_state>`).
    algorithm : object
        The algorithm's (``Algorithm.save_state``).
    """

    def __init__(self, tick: int, instances: dict, algorithm: object = None):
        self.tick = tick
        self.instances = instances
        self.algorithm = algorithm


def _extracted(slave):
    """Where an in-process slave extracted its FMU (a worker's is inside the worker's own directory)."""
    return None if getattr(slave, "releases_apart", False) else getattr(slave, "extracted", None)


#: The logging level of an FMU log message of each FMI status (ok, warning, discard, error, fatal).
_LEVELS = {0: logging.INFO, 1: logging.WARNING, 2: logging.WARNING, 3: logging.ERROR, 4: logging.CRITICAL}


class _FmuLog:
    """The FMUs' log messages of one execution, to the ``gimbal_cosim`` logger at their
    status's level (fmi2OK as information: a quiet command line shows none).

    An error or fatal message is held until the run ends. The failure it
    causes quotes it in the run's message (the slave's error names the
    instance, the FMI function and the time), which the caller reports anyway;
    so it is logged then only if that message does not hold it: an FMU that
    reported an error and went on, or more messages than the failure quotes.
    """

    def __init__(self):
        self.held = []

    def __call__(self, instance, status, category, message):
        level = _LEVELS.get(status, logging.INFO)
        if level >= logging.ERROR:
            self.held.append((level, instance, category, message))
        else:
            log.log(level, "[%s] %s: %s", instance, category, message)

    def flush(self, quoted):
        """Log the held messages that ``quoted`` (the run's message) does not contain."""
        held, self.held = self.held, []
        for level, instance, category, message in held:
            if message not in (quoted or ""):
                log.log(level, "[%s] %s: %s", instance, category, message)


__all__ = ["Execution", "ExecutionState", "RunResult"]
