"""Finalising pythonfmu's interpreter before the C++ statics of its library die.

pythonfmu 0.7.0's library (``libpythonfmu-export.so``: the FMU's binary
``binaries/<platform>/<modelIdentifier>.so`` in a plain pythonfmu FMU; beside
that binary, a front library that forwards every call to it, in ours,
:mod:`gimbal_common.fmu_front`) holds the embedded interpreter's owner in
a namespace-scope ``std::shared_ptr<PyState>`` and also resets that pointer
from a library destructor function (``__attribute__((destructor))``, which
calls the exported ``finalizePythonInterpreter``). The library is never
unloaded before the process exits (its C++ code has ``STB_GNU_UNIQUE``
symbols, which make it ``NODELETE``), so at exit glibc first runs the
``__cxa_atexit`` handlers, among them the shared pointer's destructor, which
frees the ``PyState`` block, and then, in ``_dl_fini``, the destructor
function, whose ``reset()`` decrements the reference count inside the freed
block. That write corrupts the heap in every host; glibc notices at a later
``free`` in the same exit, in whichever library's finaliser frees memory
next (numpy's bundled libgfortran closes its units there: a host that ran
GimbalPlant.fmu, e.g. the FMU Compliance Checker, aborted with
``free(): corrupted unsorted chunks``).

:func:`finalize_before_exit` registers the FMU binary's
``finalizePythonInterpreter`` (pythonfmu's, or the front's, which calls
pythonfmu's) with ``__cxa_atexit`` once the library is loaded. Exit
handlers run in the reverse order of registration, so it runs before the
shared pointer's destructor: it resets the pointer (in a C host
this finalises the interpreter, from the thread that started it, as
pythonfmu intends), the destructor then destroys an empty pointer and the
destructor function resets it again, doing nothing. In a Python host
(fmpy), pythonfmu never started an interpreter and the reset only frees the
``PyState``. An instance the host never freed keeps its reference, so the
reset is harmless then too.

The handle opened here is never closed, so the function stays mapped until
the handler runs. Nothing here imports pythonfmu; a failure to find the
library or the symbol leaves pythonfmu's behaviour as it is.
"""
import ctypes
import os
import sys
from pathlib import Path

#: The libraries whose finaliser is registered in this process (resolved paths).
_REGISTERED = set()


def library_path(resources: str | os.PathLike, model_identifier: str) -> Path:
    """The FMU's shared library for the FMU resources folder ``resources`` (Linux)."""
    return Path(resources).parent / "binaries" / "linux64" / f"{model_identifier}.so"


def loaded_library(resources: str | os.PathLike | None, model_identifier: str) -> ctypes.CDLL | None:
    """The FMU's binary as the host loaded it, or None (not Linux, no resources folder, not loaded).

    ``dlopen`` with ``RTLD_NOLOAD`` of the resolved :func:`library_path`: the
    library the host loaded, never a second copy.
    """
    if not sys.platform.startswith("linux") or not resources:
        return None
    try:
        path = library_path(resources, model_identifier).resolve(strict=True)
        return ctypes.CDLL(str(path), mode=os.RTLD_NOW | os.RTLD_NOLOAD)
    except OSError:
        return None


def finalize_before_exit(resources: str | os.PathLike | None, model_identifier: str) -> bool:
    """Run the pythonfmu library's ``finalizePythonInterpreter`` before its C++ statics are destroyed.

    Parameters
    ----------
    resources : path-like or None
        The FMU's unpacked ``resources`` folder (pythonfmu's ``resources``).
    model_identifier : str
        The FMU's model identifier: the library's file name without ``.so``.

    Returns
    -------
    bool
        True when the handler is registered (now or earlier in the process);
        False where it does not apply (not Linux, no resources folder, the
        library not loaded from there, no such symbol).
    """
    lib = loaded_library(resources, model_identifier)
    if lib is None:
        return False
    key = lib._name
    if key in _REGISTERED:
        return True
    try:
        finalize = ctypes.cast(lib.finalizePythonInterpreter, ctypes.c_void_p)
        libc = ctypes.CDLL(None)
        cxa_atexit = libc.__cxa_atexit
    except (OSError, AttributeError):
        return False
    cxa_atexit.argtypes = (ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
    cxa_atexit.restype = ctypes.c_int
    # void finalizePythonInterpreter(void) called as void (*)(void *): the extra
    # argument is ignored by the C calling conventions of the Linux platforms.
    if cxa_atexit(finalize.value, None, None) != 0:
        return False
    _REGISTERED.add(key)
    _handles.append(lib)
    return True


#: Open handles, kept so that ctypes never lets them go (the libraries stay mapped).
_handles = []
