"""The master's exceptions (all :class:`gimbal_common.errors.GimbalCosimError` but one).

:class:`SignalInterrupt` is the exception to the project's rule: it is a
``KeyboardInterrupt`` and no ``GimbalCosimError``, because it must pass
every ``except Exception`` (an FMU error handler, a sweep worker's) exactly
as Ctrl-C does.
"""
import signal

from gimbal_common.errors import GimbalCosimError


class SlaveError(GimbalCosimError, RuntimeError):
    """An FMU returned error/fatal (or discard) from an FMI call."""


class WorkerDied(SlaveError):
    """An instance's worker process ended (a crash, a kill) during a call."""


class WorkerHung(SlaveError):
    """An instance's worker process gave no reply within the instance's ``timeout``."""


class NonFiniteError(GimbalCosimError, FloatingPointError):
    """An FMU output became NaN or infinite."""


class RunInterrupted(GimbalCosimError):
    """The run was stopped by Ctrl-C or a signal (the error a :class:`RunResult` holds)."""


class SignalInterrupt(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP arrived during a run (:func:`gimbal_cosim.master.signals.interrupts`).

    Parameters
    ----------
    signum : int
        The signal's number.

    Attributes
    ----------
    signum : int
    """

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(signal.Signals(self.signum).name)

    def __reduce__(self):
        return SignalInterrupt, (self.signum,)


__all__ = ["SlaveError", "WorkerDied", "WorkerHung", "NonFiniteError", "RunInterrupted", "SignalInterrupt"]
