"""The master's exceptions (all :class:`gimbal_common.errors.GimbalCosimError`)."""
from gimbal_common.errors import GimbalCosimError


class SlaveError(GimbalCosimError, RuntimeError):
    """An FMU returned error/fatal (or discard) from an FMI call."""


class NonFiniteError(GimbalCosimError, FloatingPointError):
    """An FMU output became NaN or infinite."""


class RunInterrupted(GimbalCosimError):
    """The run was stopped by Ctrl-C."""


__all__ = ["SlaveError", "NonFiniteError", "RunInterrupted"]
