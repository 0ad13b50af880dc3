"""The master's time vocabulary, and the one place where it is converted.

Two integer kinds of time, never a float accumulated by ``t += dt``:

* :data:`Nanoseconds`: a time or a duration in integer nanoseconds (libcosim's
  resolution). Steps, the base step, start times and event times are
  validated to be whole numbers of them (:func:`to_ns`).
* :data:`Steps`: a count of base steps. The execution's clock is the number
  of base steps taken since the start (``Execution.tick``); an instance with
  a communication step of ``n`` base steps is due every ``n`` of them.

The time of step ``k`` is ``seconds(start_ns + k * base_ns)``: formed from
integer nanoseconds as libcosim forms it (``ns * 1e-9``), so both masters pass
the FMUs the same doubles.
"""
from typing import Optional

#: A time or duration in integer nanoseconds.
Nanoseconds = int
#: A count of base steps (the execution's clock).
Steps = int

NS_PER_SECOND: Nanoseconds = 1_000_000_000


def to_ns(seconds: float) -> Optional[Nanoseconds]:
    """``seconds`` (s) as integer nanoseconds; None if it is not a whole number of them."""
    x = seconds * NS_PER_SECOND
    n = round(x)
    return n if abs(x - n) < 1e-3 else None


def round_ns(seconds: float) -> Nanoseconds:
    """``seconds`` (s) rounded to integer nanoseconds (for a time already validated by :func:`to_ns`)."""
    return round(seconds * NS_PER_SECOND)


def seconds(ns: Nanoseconds) -> float:
    """Integer nanoseconds as seconds (s), formed as libcosim forms them (``ns * 1e-9``)."""
    return ns * 1e-9


__all__ = ["Nanoseconds", "Steps", "NS_PER_SECOND", "to_ns", "round_ns", "seconds"]
