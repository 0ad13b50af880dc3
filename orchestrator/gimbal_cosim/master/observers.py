"""Observers of an execution (libcosim's observer role): the recorder and the progress bar.

An observer names the variables it reads (:meth:`Observer.observed`); the
execution makes sure they are read from the FMUs, and the observer finds
each one's value through :meth:`Instance.reader
<gimbal_cosim.master.instance.Instance.reader>` (libcosim's ``observable``),
once, when the run has started.
"""
from __future__ import annotations

import ctypes
import sys
import time
from collections.abc import Iterable
from typing import TextIO

from .manipulators import NEVER
from .parts import ExecutionView, RunResult


class Observer:
    """Base observer: ``started`` after initialisation, ``stepped`` after each
    macro step (with the new tick), ``finished`` after the instances are freed."""

    def observed(self) -> Iterable[tuple[str, str]]:
        """The ``(instance, variable)`` pairs this observer reads; none by default."""
        return ()

    def started(self, execution: ExecutionView) -> None:
        """The instances are initialised; the first step starts at tick 0."""

    def stepped(self, execution: ExecutionView, tick: int) -> None:
        """The macro step that ends at ``tick`` is complete (libcosim's ``step_complete``)."""

    def next_needed(self, tick: int) -> int:
        """The first tick ``>= tick`` at which :meth:`stepped` must be called; the
        execution may leave it out for the steps that end before (it is then called
        with the tick of the last step taken). ``tick`` by default: every step."""
        return tick

    def kernel_samples(self) -> tuple | None:
        """What the step kernel may sample for this observer within its spans, after :meth:`started`:
        ``(sources, every, sink, refreshes)`` (:meth:`StepKernel.sample_for
        <gimbal_cosim.master.step_kernel.StepKernel.sample_for>`), or None (the default: it looks
        at the ticks it needs itself). An observer that offers them is told by
        :meth:`sampled_in_spans` when the kernel takes them."""
        return None

    def sampled_in_spans(self) -> None:
        """The step kernel takes the samples :meth:`kernel_samples` offered, from now on."""

    def finished(self, execution: ExecutionView, result: RunResult) -> None:
        """The run ended (completed, failed or interrupted) and the instances are freed."""


class Recorder(Observer):
    """Samples the recorded signals every ``every`` base steps.

    Rows are ``(tick, value, ...)`` in :attr:`names` order; the first row is
    taken right after initialisation (t = start time), then one row after
    every ``every``-th macro step. A failed run keeps every row taken.

    Parameters
    ----------
    signals : iterable of (str, str)
        ``(instance, variable)`` of every recorded signal (inputs and outputs of any type).
    every : int
        The record interval in base steps.

    Attributes
    ----------
    names : list of str
        ``"instance.variable"`` of every signal, in column order.
    rows : list of list
        The samples: the tick, then each signal's value (its unit) as its
        kind stores it (:func:`gimbal_cosim.master.values.stored`: a
        Boolean 0 or 1, a String UTF-8 ``bytes``).
    types : list of str
        The FMI type of every signal (known once the run has started).
    """

    def __init__(self, signals: Iterable[tuple[str, str]], every: int):
        self.signals = list(signals)
        self.every = every
        self.rows: list[list] = []
        self.names = [f"{i}.{v}" for i, v in self.signals]
        self.types: list[str] = []
        self._getters = None
        self._in_spans = False   # the step kernel takes the samples within its spans (kernel_samples)
        self._kernel_last = 0    # the last tick it sampled (tick 0: started's)

    def observed(self) -> list[tuple[str, str]]:
        return self.signals

    def started(self, execution: ExecutionView) -> None:
        self._time_of = execution.time_of
        self.types = [execution.instances[i].variables[v].type for i, v in self.signals]
        readers = [execution.instances[i].reader(v) for i, v in self.signals]
        self._getters = [(r.values, r.index) for r in readers]
        self._refresh = []   # values read from the FMUs only when sampled, each once
        for r in readers:
            if r.refresh is not None and r.refresh not in self._refresh:
                self._refresh.append(r.refresh)
        self._sample(0)

    def _sample(self, tick):
        if self._refresh:
            t = self._time_of(tick)
            for refresh in self._refresh:
                refresh(t)
        self.rows.append([tick] + [arr[pos] for arr, pos in self._getters])

    def stepped(self, execution: ExecutionView, tick: int) -> None:
        if tick % self.every == 0 and tick > self._kernel_last:
            self._sample(tick)

    def next_needed(self, tick: int) -> int:
        if self._in_spans:
            return NEVER   # the spans sample for it
        return -(-tick // self.every) * self.every

    def kernel_samples(self) -> tuple | None:
        """The recorded signals' arrays and the reads that refresh them, when every signal is a Real;
        the kernel's samples become rows as Python takes them."""
        if not self._getters:
            return None
        if any(not (isinstance(arr, ctypes.Array) and arr._type_ is ctypes.c_double) for arr, _ in self._getters):
            return None
        return list(self._getters), self.every, self._take, list(self._refresh)

    def _take(self, ticks: list, rows: list) -> None:
        """Rows the step kernel sampled (:meth:`kernel_samples`), in tick order."""
        for tick, values in zip(ticks, rows):
            self.rows.append([tick] + values)
        self._kernel_last = ticks[-1]

    def sampled_in_spans(self) -> None:
        """The step kernel samples for this recorder from now on (:meth:`kernel_samples`)."""
        self._in_spans = True


class ProgressBar(Observer):
    """A progress bar on stderr for runs that last longer than ``after`` s (wall).

    ``pacer``: a real-time pacer (:mod:`gimbal_cosim.master.pacing`) whose
    achieved factor and overruns the bar shows.
    """

    def __init__(self, after: float = 1.0, stream: TextIO | None = None, pacer: Observer | None = None):
        self.after = after
        self.stream = stream or sys.stderr
        self.pacer = pacer
        self._bar = None
        self._t0 = None
        self._last = 0

    def started(self, execution: ExecutionView) -> None:
        self._t0 = time.perf_counter()
        self._total = execution.stop_tick
        self._check_every = max(1, self._total // 1000)

    def next_needed(self, tick: int) -> int:
        return -(-tick // self._check_every) * self._check_every

    def stepped(self, execution: ExecutionView, tick: int) -> None:
        if tick % self._check_every:
            return
        if self._bar is None:
            if time.perf_counter() - self._t0 < self.after:
                return
            from tqdm import tqdm
            self._bar = tqdm(total=self._total, file=self.stream, unit="step", unit_scale=True,
                             desc="simulating", leave=False, mininterval=0.2)
        if self.pacer is not None:
            self._bar.set_postfix_str(self.pacer.summary, refresh=False)
        self._bar.update(tick - self._last)
        self._last = tick

    def finished(self, execution: ExecutionView, result: RunResult) -> None:
        if self._bar is not None:
            self._bar.close()


__all__ = ["Observer", "Recorder", "ProgressBar"]
