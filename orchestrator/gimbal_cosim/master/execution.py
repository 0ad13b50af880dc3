"""The master: an execution that owns the instances and the clock, an
algorithm that decides who steps when, and observers / manipulators that
plug in (libcosim's structure).

Time is an integer count of base steps (``tick``) over integer nanoseconds:
the time of tick ``k`` is ``(start_ns + k * base_ns) * 1e-9``, computed, never
accumulated, and a step from tick ``k`` to ``k + n`` is ``doStep(t_k, t_{k+n}
- t_k)``, so ``t + h`` lands exactly on the next communication point (as in
libcosim). An instance with communication step ``n`` base steps is *due* at
the ticks ``0, n, 2n, ...`` and then steps from ``t_k`` to ``t_{k+n}``.

Sampling: the outputs of a step belong to its end time ``t_e`` and are held
until the instance steps again. They are given to the other instances

* with ``coupling: jacobi``: for their steps that start at ``t_e`` or later
  (what libcosim does);
* with ``coupling: gauss-seidel``: one base step earlier, for steps that start
  at ``t_e - base_step`` or later, provided the instance comes after the
  producer in the order when both run in the same tick. For same-rate
  instances this is the classical Gauss-Seidel sweep (each takes the others'
  newest outputs); a fast instance sees a slow one's new output for its step
  that ends at ``t_e``.

The recorder shows at ``t_m`` the newest output that belongs to ``t_m`` or
earlier. docs/SCENARIOS.md has the timing table. A slower instance's outputs
are read (``getReal``) when they are first given to the others, not right
after its ``doStep``: nothing has stepped it since, so the values are the
same, and an instance in a worker process (``separate_process``,
:mod:`gimbal_cosim.master.remote`) computes its step meanwhile, in parallel. An
instance in a worker without inputs is given its whole step schedule after
initialisation and runs ahead.

Per macro step no dictionaries or names are looked up: every instance has
one preallocated ctypes input array and one output array (plus, for an
instance slower than the base step, copies for what the others and the
recorder see), connections are ``(destination index, source array, source
index)`` triples, and the FMI calls are fmpy's raw functions
(:mod:`gimbal_cosim.master.slave`).
"""
import ctypes
import logging
import math
import time

from gimbal_common.errors import GimbalCosimError

from .algorithms import COUPLINGS
from .errors import RunInterrupted, SlaveError
from .instance import Instance
from .remote import RemoteSlave
from .slave import Slave
from ..timebase import round_ns, seconds

log = logging.getLogger("gimbal_cosim")


class RunResult:
    """What a run did: status (completed / failed / interrupted), message, ticks."""

    def __init__(self):
        self.status = "not started"
        self.message = ""
        self.ticks = 0
        self.wall_time = 0.0
        self.simulated_time = 0.0
        self.error = None

    @property
    def ok(self):
        return self.status == "completed"

    @property
    def real_time_factor(self):
        """Simulated seconds per wall-clock second."""
        return self.simulated_time / self.wall_time if self.wall_time > 0 else float("inf")


class Execution:
    """Owns the instances and the clock; runs an algorithm with observers and manipulators.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
    separate_processes : bool
        Run the instances marked ``separate_process: true`` in worker
        processes (:mod:`gimbal_cosim.master.remote`); ``False`` runs every instance
        here (a sweep, which already uses every core for its variants).
    """

    def __init__(self, system, separate_processes=True):
        self.system = system
        self.separate_processes = separate_processes
        self.slaves = []         # every slave made, closed at the end even if set-up fails
        sc = system.scenario
        self.start_time = sc.start_time
        self.start_ns = round_ns(sc.start_time)
        self.base_ns = system.base_ns
        self.base_step = seconds(system.base_ns)
        self.stop_tick = round((sc.stop_time - sc.start_time) / self.base_step)
        self.tick = 0
        self.instances = {}
        self.observers = []
        self.manipulators = []
        self.algorithm = None

    def time_of(self, tick):
        """Simulation time of ``tick`` (s) from integer nanoseconds, formed as
        libcosim forms it (``ns * 1e-9``), so both pass the same doubles."""
        return seconds(self.start_ns + tick * self.base_ns)

    @property
    def time(self):
        return self.time_of(self.tick)

    def add_observer(self, obs):
        self.observers.append(obs)

    def add_manipulator(self, man):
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
                slaves[name] = RemoteSlave(r.spec.fmu, name, logger=_fmu_logger, reuse_key=r.sha256)
            else:
                slaves[name] = Slave(r.spec.fmu, name, logger=_fmu_logger)
            self.slaves.append(slaves[name])
        live = {n: set() for n in sys_.order}   # outputs others need at every step
        for c in sys_.scenario.connections:
            live[c.src[0]].add(c.src[1])
        for e in sys_.scenario.events:
            if sys_.instances[e.instance].variables[e.variable].causality == "output":
                live[e.instance].add(e.variable)
        recorded = {n: set() for n in sys_.order}
        for i, v in sys_.recorded:
            recorded[i].add(v)
        for name in sys_.order:
            self.instances[name] = Instance(sys_.instances[name], slaves[name], sys_.base_ns,
                                            live[name], recorded[name])
        for c in sys_.scenario.connections:
            src, dst = self.instances[c.src[0]], self.instances[c.dst[0]]
            pos = dst.add_input(c.dst[1])
            dst.linked.add(pos)
            dst.links.append((pos, src.coupled, src.out_index[c.src[1]]))
        for e in sys_.scenario.events:
            inst = self.instances[e.instance]
            var = inst.resolved.variables[e.variable]
            if var.causality == "input":
                pos = inst.add_input(e.variable)
                if pos not in inst.linked:
                    start = inst.resolved.spec.start.get(e.variable, (None,))[0]
                    inst.fixed[pos] = float(start if start is not None else (var.start or 0.0))
        for inst in self.instances.values():
            inst.finish_setup()
        self.algorithm = COUPLINGS[sys_.scenario.coupling]()
        self.slow = [i for i in self.instances.values() if i.n > 1]
        self._due = self._due_table()
        # before this tick no due instance's step can pass the stop time
        self._unguarded = self.stop_tick - max((i.n for i in self.instances.values()), default=1)

    def _due_table(self):
        order = [self.instances[n] for n in self.system.order]
        period = 1
        for inst in order:
            period = period * inst.n // math.gcd(period, inst.n)
            if period > 100_000:
                return None
        return [[i for i in order if k % i.n == 0] for k in range(period)]

    def due(self, tick):
        """Instances due at ``tick`` (in order), not stepping past the stop time."""
        if self._due is not None:
            due = self._due[tick % len(self._due)]
        else:
            due = [self.instances[n] for n in self.system.order if tick % self.instances[n].n == 0]
        if tick > self._unguarded and any(tick + i.n > self.stop_tick for i in due):
            due = [i for i in due if tick + i.n <= self.stop_tick]
        return due

    def initialize(self):
        """FMI 2.0 initialisation of every instance, initial outputs propagated.

        setupExperiment, parameters and start values, enterInitializationMode;
        then, twice in the Gauss-Seidel order, outputs read and connected
        inputs set (in initialisation mode an FMU computes its initial
        outputs from its inputs); exitInitializationMode; outputs read once
        more, and the inputs set from them before the first step.
        """
        self._instantiate()
        sc = self.system.scenario
        for inst in self.instances.values():
            spec = inst.resolved.spec
            values = {k: v for k, (v, _w) in spec.parameters.items()}
            values.update({k: v for k, (v, _w) in spec.start.items()})
            try:
                inst.slave.set_start_values(values)
            except Exception as exc:
                raise SlaveError(f"{inst.name}: setting start values failed: {exc}") from exc
            inst.slave.setup(sc.start_time, sc.stop_time)
        order = [self.instances[n] for n in self.system.order]
        for _ in range(2):
            for inst in order:
                if inst.inp is not None:
                    for pos, val in inst.fixed.items():
                        inst.inp.values[pos] = val
                    inst.pull()
                    inst.push()
                inst.slave.read(inst.out)
                if inst.n > 1:
                    inst.publish(True, True)
        for inst in order:
            inst.slave.exit_initialization()
            # initial outputs: a NaN here is named as coming from fmi2ExitInitializationMode
            inst.read(self.start_time, "fmi2ExitInitializationMode")
        for inst in order:
            if inst.inp is not None:
                inst.pull()
                inst.push()
        self._plan_sources()

    def _plan_sources(self):
        """Give an instance in its own process without inputs its whole step
        schedule (the same ``(t, h)`` the algorithm will pass), so it runs
        ahead (:meth:`gimbal_cosim.master.remote.RemoteSlave.plan`). Not one whose
        unwritten input is recorded: the recorder reads that from the FMU."""
        for inst in self.instances.values():
            reads_inputs = any(inst.resolved.variables[v].causality == "input" for v in inst.recorded_names)
            if isinstance(inst.slave, RemoteSlave) and inst.inp is None and not reads_inputs:
                ticks = range(0, self.stop_tick - inst.n + 1, inst.n)
                inst.slave.plan([(self.time_of(k), inst.step_size(self.time_of(k), self.time_of(k + inst.n)))
                                 for k in ticks])

    # ----------------------------------------------------------- running
    def run(self):
        """Initialise and run to the stop time; always terminates and frees.

        Returns
        -------
        RunResult
            ``status`` is ``completed``, ``failed`` (an FMI error or fatal
            status, a discarded step, a NaN or Inf output; ``message`` names
            instance, function or variable and time) or ``interrupted``
            (Ctrl-C). Observers have seen everything up to the failure.
        """
        result = RunResult()
        wall0 = time.perf_counter()
        try:
            self.initialize()
            for obs in self.observers:
                obs.started(self)
            step = self.algorithm.step
            lead = self.algorithm.lead
            observers, manipulators, slow = self.observers, self.manipulators, self.slow
            time_of = self.time_of
            for tick in range(self.stop_tick):
                self.tick = tick
                for inst in slow:  # a slow instance's outputs reach the others
                    if inst.coupled_at == tick:
                        inst.publish(True, False)
                for m in manipulators:
                    m.before_step(self, tick)
                due = self.due(tick)
                step(tick, due, time_of)
                for inst in due:
                    if inst.n > 1:
                        inst.coupled_at = tick + inst.n - lead
                        inst.recorded_at = tick + inst.n
                self.tick = tick + 1
                for inst in slow:  # ... and the recorder, at their time
                    if inst.recorded_at == tick + 1:
                        inst.publish(False, True)
                for obs in observers:
                    obs.stepped(self, tick + 1)
            result.status = "completed"
        except KeyboardInterrupt:
            result.status = "interrupted"
            result.message = f"interrupted (Ctrl-C) at t = {self.time:.6f} s"
            result.error = RunInterrupted(result.message)
        except GimbalCosimError as exc:
            result.status = "failed"
            result.message = str(exc)
            result.error = exc
        finally:
            result.ticks = self.tick
            result.simulated_time = self.tick * self.base_step
            for slave in self.slaves:
                slave.close()
            result.wall_time = time.perf_counter() - wall0
            for obs in self.observers:
                try:
                    obs.finished(self, result)
                except Exception as exc:  # an observer must not hide the run's own error
                    log.error("observer %s failed: %s", type(obs).__name__, exc)
        return result


_LEVELS = {0: logging.DEBUG, 1: logging.WARNING, 2: logging.WARNING, 3: logging.ERROR, 4: logging.CRITICAL}


def _fmu_logger(instance, status, category, message):
    log.log(_LEVELS.get(status, logging.INFO), "[%s] %s: %s", instance, category, message)
