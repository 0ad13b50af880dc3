"""The protocol every block model implements: one step signature for all.

A block's physics or logic is a plain Python model that its FMU wrapper
(:class:`gimbal_common.fmu_slave.GimbalSlave`) only calls, so the model can be
unit-tested, linearised and benchmarked without an FMU. python-control steps
every system through one signature, ``updfcn(t, x, u, params)``; a block model
holds its own state ``x`` and parameters, so here the signature is

    y = model.step(t, h, u)

from time ``t`` (s) over the communication step ``h`` (s, > 0), with the
inputs ``u`` sampled at ``t`` and held over the step (zero-order hold, the
FMI co-simulation contract), returning the outputs that belong to ``t + h``
(FMI: the outputs after ``fmi2DoStep(t, h)``). ``u`` and ``y`` are in the
order of the block's ``INPUTS`` and ``OUTPUTS`` tables. A time-invariant
model ignores ``t``; a block without inputs takes ``u = ()``.
"""
from collections.abc import Sequence
from typing import Protocol, runtime_checkable


@runtime_checkable
class BlockModel(Protocol):
    """A block's stepping model (module docstring).

    Attributes
    ----------
    y : tuple of float
        The outputs at the model's current time, in the block's ``OUTPUTS`` order.
    """

    y: tuple

    def observe(self, t: float, u: Sequence[float]) -> tuple:
        """The outputs at time ``t`` (s) for the inputs ``u``, without advancing.

        What the FMU reports in initialisation mode, before the first step.
        """

    def step(self, t: float, h: float, u: Sequence[float]) -> tuple:
        """Advance from ``t`` (s) by ``h`` (s) with ``u`` held; the outputs at ``t + h``."""
