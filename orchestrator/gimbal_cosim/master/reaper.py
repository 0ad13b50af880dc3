"""What this process leaves behind if it dies: removed by a small process that outlives it.

A process that segfaults, calls ``os._exit`` (an FMU in it can do either) or
is killed (SIGKILL) runs no clean-up of its own, so the FMUs it extracted and
the worker processes it started would stay. The reaper is a process of its
own (``python -S``, a few milliseconds to start, in a session of its own so
that a terminal's signals do not reach it), started at the first
:func:`watch_dir` or :func:`watch_process` and fed those over a pipe. When
the pipe closes, which happens however this process ends, it kills the
processes still on its list and removes the directories still on it, then
exits. A normal end forgets everything first (:func:`forget_dir`,
:func:`forget_process`), so the reaper has nothing to do.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading

_CODE = r"""
import os, shutil, signal, sys
for s in (signal.SIGINT, signal.SIGHUP, signal.SIGTERM):
    signal.signal(s, signal.SIG_IGN)
dirs, pids = set(), set()
for line in sys.stdin.buffer:
    op, _, arg = line.rstrip(b"\n").partition(b" ")
    if op == b"+d": dirs.add(arg)
    elif op == b"-d": dirs.discard(arg)
    elif op == b"+p": pids.add(int(arg))
    elif op == b"-p": pids.discard(int(arg))
for pid in pids:
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass
for d in dirs:
    shutil.rmtree(d, ignore_errors=True)
"""

_lock = threading.Lock()
_proc: subprocess.Popen | None = None
_owner = None   # the pid that started it: a forked child has none of its own


def _tell(op: bytes, arg: bytes) -> None:
    global _proc, _owner
    with _lock:
        mine = _proc is not None and _owner == os.getpid()
        if op.startswith(b"-") and not mine:   # nothing was watched here
            return
        try:
            if not mine:
                _proc = subprocess.Popen([sys.executable, "-S", "-c", _CODE], stdin=subprocess.PIPE,
                                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                         start_new_session=True)
                _owner = os.getpid()
            _proc.stdin.write(op + b" " + arg + b"\n")
            _proc.stdin.flush()
        except OSError:   # no reaper (it was killed): nothing to fall back on, nothing to stop for
            pass


def watch_dir(path: str | os.PathLike) -> None:
    """Remove ``path`` if this process dies before :func:`forget_dir`."""
    _tell(b"+d", os.fsencode(os.path.abspath(path)))


def forget_dir(path: str | os.PathLike) -> None:
    """``path`` is removed (or kept) by this process itself."""
    _tell(b"-d", os.fsencode(os.path.abspath(path)))


def watch_process(pid: int) -> None:
    """Kill the process ``pid`` (a worker) if this process dies before :func:`forget_process`."""
    _tell(b"+p", str(int(pid)).encode())


def forget_process(pid: int) -> None:
    """The process ``pid`` has ended (and been waited for)."""
    _tell(b"-p", str(int(pid)).encode())


def pid() -> int | None:
    """The reaper's process id (None before it is needed)."""
    return _proc.pid if _proc is not None and _owner == os.getpid() else None


__all__ = ["watch_dir", "forget_dir", "watch_process", "forget_process", "pid"]
