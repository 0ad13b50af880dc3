"""The execution's clock: integer ticks of the base step over integer nanoseconds."""
from __future__ import annotations

from dataclasses import dataclass

from ..timebase import Nanoseconds, Steps, round_ns, seconds


@dataclass(frozen=True)
class Clock:
    """The run's time grid (libcosim's ``time_point`` on a fixed base step).

    The time of tick ``k`` is ``seconds(start_ns + k * base_ns)``, computed,
    never accumulated, so a step from tick ``k`` to ``k + n`` ends exactly on
    the next communication point.

    Attributes
    ----------
    start_time : float
        The scenario's start time, s.
    stop_time : float
        The scenario's stop time, s.
    start_ns : int
        The start time in integer nanoseconds.
    base_ns : int
        The base step in integer nanoseconds.
    stop_tick : int
        The number of base steps from start to stop.
    """

    start_time: float
    stop_time: float
    start_ns: Nanoseconds
    base_ns: Nanoseconds
    stop_tick: Steps

    @classmethod
    def of(cls, start_time: float, stop_time: float, base_ns: Nanoseconds) -> Clock:
        """The clock of a run from ``start_time`` to ``stop_time`` (s) on a base step of ``base_ns`` ns."""
        return cls(start_time, stop_time, round_ns(start_time), base_ns,
                   round((stop_time - start_time) / seconds(base_ns)))

    @property
    def base_step(self) -> float:
        """The base step, s."""
        return seconds(self.base_ns)

    def time_of(self, tick: Steps) -> float:
        """Simulation time of ``tick`` (s), formed as libcosim forms it (``ns * 1e-9``)."""
        return seconds(self.start_ns + tick * self.base_ns)


__all__ = ["Clock"]
