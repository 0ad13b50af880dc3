"""What the fixed-step couplings share: the FMI 2.0 initialisation, the
multi-rate due schedule, when a slower instance's outputs are published,
and the order of the instances.

An instance with communication step ``n`` base steps is *due* at the ticks
``0, n, 2n, ...`` and then steps from ``t_k`` to ``t_{k+n}``; it does not
take a step that would pass the stop time.

Sampling: the outputs of a step belong to its end time ``t_e`` and are held
until the instance steps again. They are given to the other instances
``lead`` base steps before ``t_e`` (:attr:`FixedStepAlgorithm.lead`):

* ``coupling: jacobi`` (lead 0): for their steps that start at ``t_e`` or
  later (what libcosim does);
* ``coupling: gauss-seidel`` (lead 1): for steps that start at
  ``t_e - base_step`` or later, provided the instance comes after the
  producer in the order when both run in the same tick. For same-rate
  instances this is the classical Gauss-Seidel sweep (each takes the others'
  newest outputs); a fast instance sees a slow one's new output for its step
  that ends at ``t_e``.

Observers see at ``t_m`` the newest output that belongs to ``t_m`` or
earlier. docs/SCENARIOS.md has the timing table. A slower instance's outputs
are read (``getReal``) when they are first published, not right after its
``doStep``: nothing has stepped it since, so the values are the same, and
an instance in a worker process computes its step meanwhile, in parallel.
An instance in a worker without inputs is given its whole step schedule
after initialisation and runs ahead.
"""
from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, ClassVar

from ..step_kernel import StepKernel
from .algorithm import Algorithm

if TYPE_CHECKING:
    from ..clock import Clock
    from ..instance import Instance

#: Due tables longer than this many ticks are not made; the due instances are then found per tick.
MAX_PERIOD = 100_000


def gauss_seidel_order(names: Sequence[str], connections: Iterable) -> list[str]:
    """Instance order for Gauss-Seidel: Kahn's topological sort of the instance graph.

    An edge for every connection, source before destination; where the
    remaining instances form a loop, the one listed first in the scenario is
    taken next, so its inputs from the loop are the values of the previous
    macro step.

    Parameters
    ----------
    names : sequence of str
        The instances, in the scenario's order.
    connections : iterable
        Objects with ``src`` and ``dst``, each ``(instance, variable)``.
    """
    deps = {n: set() for n in names}
    for c in connections:
        if c.src[0] != c.dst[0]:
            deps[c.dst[0]].add(c.src[0])
    order, left = [], list(names)
    while left:
        ready = [n for n in left if not (deps[n] & set(left))]
        pick = ready[0] if ready else left[0]  # loop: cut at the first listed
        order.append(pick)
        left.remove(pick)
    return order


class _Publication:
    """When a slower instance's pending outputs reach the others and the observers (ticks)."""

    __slots__ = ("instance", "n", "coupled_at", "recorded_at")

    def __init__(self, instance):
        self.instance = instance
        self.n = instance.n
        self.coupled_at = 0
        self.recorded_at = 0


class FixedStepAlgorithm(Algorithm):
    """A fixed base step, instances due every ``n`` base steps, outputs published ``lead`` early.

    A subclass says in :meth:`step` how the due instances take their
    inputs and step, and sets :attr:`lead`.

    Attributes
    ----------
    lead : int
        Base steps before the end of a slower instance's step at which its
        outputs reach the others (at most 1).
    instances : list of Instance
        In the system's order (after :meth:`setup`).
    clock : Clock
    """

    lead: ClassVar[int] = 0
    #: How the step kernel (:mod:`gimbal_cosim.master.step_kernel`) takes a span of
    #: this coupling's steps: ``"sequential"``, each due instance takes its inputs
    #: and steps in turn (Gauss-Seidel); ``"simultaneous"``, all take their inputs,
    #: then all step (Jacobi); ``None``, it cannot (a coupling whose :meth:`step`
    #: does something else): the execution calls :meth:`do_step` for every tick.
    kernel_sweep: ClassVar[str | None] = None

    def setup(self, instances: Sequence[Instance], clock: Clock) -> None:
        self.instances = list(instances)
        self.clock = clock
        self.time_of = clock.time_of
        self._slow = [_Publication(i) for i in self.instances if i.n > 1]
        self._stop = clock.stop_tick
        self._table = self._due_table()
        self._period = len(self._table) if self._table is not None else 0
        # before this tick no due instance's step can pass the stop time
        self._unguarded = clock.stop_tick - max((i.n for i in self.instances), default=1)
        fast = [i for i in self.instances if i.n == 1]
        self._kernel = (StepKernel.of(fast, clock, self.kernel_sweep == "simultaneous")
                        if fast and self.kernel_sweep is not None else None)
        self.takes_spans = self._kernel is not None

    def _due_at(self, tick):
        return ([i for i in self.instances if tick % i.n == 0],
                [p for p in self._slow if tick % p.n == 0])

    def _due_table(self):
        """Per tick of the period (the lcm of the steps): the due instances and their publications."""
        period = 1
        for inst in self.instances:
            period = period * inst.n // math.gcd(period, inst.n)
            if period > MAX_PERIOD:
                return None
        entries = {}   # ticks with the same due instances share one entry
        table = []
        for k in range(period):
            due, slow = self._due_at(k)
            table.append(entries.setdefault(tuple(map(id, due)), (due, slow)))
        return table

    def due(self, tick: int) -> list[Instance]:
        """Instances due at ``tick`` (in order), not stepping past the stop time."""
        return self._due(tick)[0]

    def _due(self, tick):
        due = self._table[tick % self._period] if self._table is not None else self._due_at(tick)
        if tick > self._unguarded and any(tick + i.n > self._stop for i in due[0]):
            stop = self._stop
            due = ([i for i in due[0] if tick + i.n <= stop], [p for p in due[1] if tick + p.n <= stop])
        return due

    # ------------------------------------------------------ initialisation
    def initialize(self) -> None:
        """FMI 2.0 initialisation of every instance, initial outputs propagated.

        setupExperiment, parameters and start values, enterInitializationMode;
        then, twice in the order, outputs read and connected inputs set (in
        initialisation mode an FMU computes its initial outputs from its
        inputs); exitInitializationMode; outputs read once more, and the
        inputs set from them before the first step. Then an instance that can
        run ahead is given its whole step schedule.
        """
        clock = self.clock
        order = self.instances
        for inst in order:
            inst.set_start_values()
            inst.setup(clock.start_time, clock.stop_time)
        for _ in range(2):
            for inst in order:
                if inst.has_inputs:
                    inst.reset_fixed_inputs()
                    inst.pull()
                    inst.push()
                inst.read_all()
                if inst.n > 1:
                    inst.publish(True, True)
        for inst in order:
            inst.exit_initialization()
            # initial outputs: a NaN here is named as coming from fmi2ExitInitializationMode
            inst.read(clock.start_time, "fmi2ExitInitializationMode")
        for inst in order:
            if inst.has_inputs:
                inst.pull()
                inst.push()
        self._plan_run_ahead()

    def _plan_run_ahead(self):
        """Give an instance that can run ahead (:attr:`Instance.can_run_ahead
        <gimbal_cosim.master.instance.Instance.can_run_ahead>`) its whole step
        schedule: the same ``(t, h)`` :meth:`do_step` will pass."""
        time_of = self.time_of
        for inst in self.instances:
            if inst.can_run_ahead:
                ticks = range(0, self._stop - inst.n + 1, inst.n)
                inst.plan([(time_of(k), inst.step_size(time_of(k), time_of(k + inst.n))) for k in ticks])

    # ----------------------------------------------------------- stepping
    def step_commencing(self, tick: int) -> None:
        """Publish to the others the slower instances' outputs that reach them at ``tick``."""
        for p in self._slow:
            if p.coupled_at == tick:
                p.instance.publish(True, False)

    def do_step(self, tick: int) -> None:
        due, slow = self._due(tick)
        self.step(tick, due)
        if slow:
            lead = self.lead
            for p in slow:
                p.coupled_at = tick + p.n - lead
                p.recorded_at = tick + p.n
        if self._slow:
            t1 = tick + 1
            for p in self._slow:  # ... and to the observers, at their time
                if p.recorded_at == t1:
                    p.instance.publish(False, True)

    def span(self, tick: int, limit: int) -> int:
        """Up to the next tick a slower instance is due at or publishes at (its
        outputs to the others, or to the observers after the step); the one-base-step
        instances must all go to the step kernel (:mod:`gimbal_cosim.master.step_kernel`)."""
        kernel = self._kernel
        if kernel is None or not kernel.ready():
            return tick
        end = min(limit, kernel.span_limit(tick))
        for p in self._slow:
            n = p.n
            end = min(end, -(-tick // n) * n)
            if p.coupled_at >= tick:
                end = min(end, p.coupled_at)
            if p.recorded_at > tick:
                end = min(end, p.recorded_at - 1)
        return max(end, tick)

    def take_span(self, start: int, end: int) -> int:
        return self._kernel.run(start, end)

    def abandoned(self) -> None:
        if self._kernel is not None:
            self._kernel.hand_over_samples()

    def sample_in_spans(self, observers: Sequence) -> None:
        """The first observer whose samples the step kernel can take (a recorder of Reals) has them
        taken within the spans; a span then ends before the kernel's buffer fills."""
        if self._kernel is None:
            return
        for obs in observers:
            offer = getattr(obs, "kernel_samples", None)
            samples = offer() if offer is not None else None
            if samples is not None and self._kernel.sample_for(*samples):
                obs.sampled_in_spans()
                return

    def save_state(self) -> list[tuple[int, int]]:
        """When the slower instances' pending outputs are published: ``(coupled_at, recorded_at)`` each."""
        return [(p.coupled_at, p.recorded_at) for p in self._slow]

    def restore_state(self, state: list[tuple[int, int]]) -> None:
        for p, (coupled_at, recorded_at) in zip(self._slow, state):
            p.coupled_at, p.recorded_at = coupled_at, recorded_at

    @abstractmethod
    def step(self, tick: int, due: Sequence[Instance]) -> None:
        """Give the due instances their inputs and step them from ``tick``
        (each to ``tick + inst.n``), calling ``inst.stepped`` after."""


__all__ = ["FixedStepAlgorithm", "gauss_seidel_order", "MAX_PERIOD"]
