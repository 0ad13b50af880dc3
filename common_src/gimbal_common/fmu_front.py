"""The slave's side of the FMU's front library: making the current FMI call return fmi2Error.

pythonfmu 0.7.0 gives a Python slave no way to answer fmi2Error: every
callback that returns normally is fmi2OK (a ``do_step`` that returns False
is fmi2Discard), and an exception is fmi2Fatal, on a path that also drops
the C++ wrapper's references to the slave without clearing them
(docs/INTEROP.md, "How an FMU fails"). So the Linux binary of each of the
project's pythonfmu FMUs is a small C library in front of pythonfmu's
(``gimbal_build/pythonfmu_front.c``, built by ``gimbal_build.python_fmu``):
it forwards every FMI call to pythonfmu and returns fmi2Error from a call
during which the slave called its ``gimbal_front_report_error``.

:func:`error_reporter` finds that function in the library the host loaded.
Where there is none (pythonfmu's own binary, as on Windows, or the slave
outside an FMU) it returns None, and a failure stays what pythonfmu makes
of it: fmi2OK with an error message from exitInitializationMode, fmi2Discard
from doStep.
"""
import os
from collections.abc import Callable

from .host_exit import loaded_library


def error_reporter(resources: str | os.PathLike | None, model_identifier: str) -> Callable[[], None] | None:
    """The front's ``gimbal_front_report_error`` in the loaded FMU binary, or None where there is none.

    ``resources`` and ``model_identifier`` are as for
    :func:`gimbal_common.host_exit.loaded_library`. Called with no arguments
    during an FMI call, the function makes that call return fmi2Error (in
    the calling thread: pythonfmu runs the slave there).
    """
    lib = loaded_library(resources, model_identifier)
    try:
        report = lib.gimbal_front_report_error
    except AttributeError:   # no library (None), or pythonfmu's own
        return None
    report.argtypes = ()
    report.restype = None
    return report
