"""Observers of an execution (libcosim's observer role): the recorder and the progress bar."""
import sys
import time


class Observer:
    """Base observer: ``started`` after initialisation, ``stepped`` after each
    macro step (with the new tick), ``finished`` after the instances are freed."""

    def started(self, execution):
        pass

    def stepped(self, execution, tick):
        pass

    def finished(self, execution, result):
        pass


class Recorder(Observer):
    """Samples the recorded signals every ``interval`` base steps.

    Rows are ``(tick, value, ...)`` in :attr:`names` order; the first row is
    taken right after initialisation (t = start time), then one row after
    every ``interval``-th macro step. A failed run keeps every row taken.
    """

    def __init__(self, signals, every):
        self.signals = list(signals)     # [(instance, variable)]
        self.every = every
        self.rows = []
        self.names = [f"{i}.{v}" for i, v in self.signals]
        self._getters = None

    def started(self, execution):
        self._execution = execution
        # outputs read only for the recorder (gimbal_cosim.master.execution.Instance), before each row
        self._rec = [inst for inst in execution.instances.values() if inst.rec is not None]
        getters, live = [], []
        for k, (inst_name, var) in enumerate(self.signals):
            inst = execution.instances[inst_name]
            if var in inst.out_index:  # the newest output that belongs to now or earlier
                getters.append((inst.recorded, inst.out_index[var]))
            elif var in inst.in_index:
                getters.append((inst.inp.values, inst.in_index[var]))
            else:  # an input nothing writes (it keeps its start value): read it
                port = inst.slave.port([var])
                getters.append((port.values, 0))
                live.append((inst.slave, port))
        self._getters, self._live = getters, live
        self._sample(0)

    def _sample(self, tick):
        if self._rec:
            t = self._execution.time_of(tick)
            for inst in self._rec:
                inst.read_recorded(t)
        for slave, port in self._live:
            slave.read(port)
        self.rows.append([tick] + [arr[pos] for arr, pos in self._getters])

    def stepped(self, execution, tick):
        if tick % self.every == 0:
            self._sample(tick)


class ProgressBar(Observer):
    """A progress bar on stderr for runs that last longer than ``after`` s (wall)."""

    def __init__(self, after=1.0, stream=None):
        self.after = after
        self.stream = stream or sys.stderr
        self._bar = None
        self._t0 = None
        self._last = 0

    def started(self, execution):
        self._t0 = time.perf_counter()
        self._total = execution.stop_tick
        self._check_every = max(1, self._total // 1000)

    def stepped(self, execution, tick):
        if tick % self._check_every:
            return
        if self._bar is None:
            if time.perf_counter() - self._t0 < self.after:
                return
            from tqdm import tqdm
            self._bar = tqdm(total=self._total, file=self.stream, unit="step", unit_scale=True,
                             desc="simulating", leave=False, mininterval=0.2)
        self._bar.update(tick - self._last)
        self._last = tick

    def finished(self, execution, result):
        if self._bar is not None:
            self._bar.close()
