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
import ctypes
import os
import sys
from collections.abc import Callable

from .host_exit import library_path


def error_reporter(resources: str | os.PathLike | None, model_identifier: str) -> Callable[[], None] | None:
    """The front's ``gimbal_front_report_error`` of the loaded FMU, or None where there is no front.

    Parameters
    ----------
    resources : path-like or None
        The FMU's unpacked ``resources`` folder (pythonfmu's ``resources``).
    model_identifier : str
        The FMU's model identifier: its binary's file name without ``.so``.

    Returns
    -------
    callable or None
        Called with no arguments during an FMI call, it makes that call return
        fmi2Error (in the calling thread: pythonfmu runs the slave there).
    """
    if not sys.platform.startswith("linux") or not resources:
        return None
    try:
        path = library_path(resources, model_identifier).resolve(strict=True)
        # RTLD_NOLOAD: the library the host loaded, never a second copy.
        report = ctypes.CDLL(str(path), mode=os.RTLD_NOW | os.RTLD_NOLOAD).gimbal_front_report_error
    except (OSError, AttributeError):
        return None
    report.argtypes = ()
    report.restype = None
    return report
