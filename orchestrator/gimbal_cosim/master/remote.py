"""An FMU instance in its own process (scenario key ``separate_process: true``).

:class:`RemoteSlave` is a :class:`gimbal_cosim.master.slave.AbstractSlave`
(libcosim's ``remote_slave`` is a ``slave``) and forwards every call to a worker process (:mod:`gimbal_cosim.master.slave_worker`)
that runs a ``Slave`` of the same FMU: the FMU makes the same calls with the
same arguments, so a run gives the same numbers in either place. What the
process buys (libcosim's proxy-fmu has the same purpose):

* **Parallel stepping.** ``do_step`` only sends the request; the reply (the
  outputs) is received when the master reads them. The master reads a slower
  instance's outputs when they are first due to the others
  (:mod:`gimbal_cosim.master.execution`), so a 50 Hz tracker frame is computed on
  another core while the 1 kHz instances take their 19 steps.
* **Running ahead.** An instance without inputs (nothing connected, no input
  events) computes the same outputs whatever the others do; :meth:`plan`
  hands it the run's whole step schedule (``can_run_ahead``) and it streams its outputs in
  chunks, ahead of the master.
* **Isolation.** The FMU's own imports and module names stay in its
  process: two pythonfmu FMUs whose scripts share a module name can run
  together, and an FMU that crashes ends its process, which the master
  reports as a failed run naming the instance (:class:`WorkerDied`).

What the master bounds: every reply is awaited at most the instance's
``timeout`` (scenario key, default :data:`DEFAULT_TIMEOUT`); a worker that
does not answer in time (an FMU that never returns, a stopped process) fails
the run naming the instance, the call and the time (:class:`WorkerHung`) and
is killed. After a signal (:mod:`gimbal_cosim.master.signals`) the workers
get :data:`STOP_GRACE` s together to release their instances
(:func:`close_slaves`), then they are killed. Each worker works in a
temporary directory of its own that the master made (its extracted FMU,
anything the FMU writes to the temporary directory), and whoever ends it
(the master, or the worker when the master is gone) removes it.

The price is a process start and the FMU's imports (in parallel with the
master's own set-up), and about 50 us per request and reply; it pays for a
slow, heavy instance or one without inputs, not for a 1 kHz instance that
exchanges signals every step.
"""
from __future__ import annotations

import atexit
import ctypes
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from multiprocessing.connection import Connection
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from fmpy import read_model_description

from gimbal_common.errors import GimbalCosimError

from . import reaper
from .errors import SlaveError, WorkerDied, WorkerHung
from .slave import AbstractSlave, Port

_PACKAGE_PARENT = str(Path(__file__).resolve().parents[2])
_OWNER = os.getpid()    # a forked child must not take or end its parent's workers
_DOUBLE = ctypes.sizeof(ctypes.c_double)

#: How long the master waits for any one reply of a worker (s) unless the instance's
#: ``timeout`` says otherwise: far above the slowest call measured (the tracker's
#: fmi2Instantiate, which imports OpenCV and SciPy: 1.2 s warm; its first frame 0.09 s),
#: so that a loaded machine does not fail a sound run, and a hang still ends in a minute.
DEFAULT_TIMEOUT = 60.0
#: How long the workers get together, after a signal, to release their instances (s).
STOP_GRACE = 0.5
#: How long an idle worker gets to end when told to (s) before it is killed.
END_WAIT = 5.0


# --------------------------------------------------------------- workers
class _Worker:
    """A worker process: its ``Popen``, this end of its socket pair, the temporary directory it works in."""

    __slots__ = ("proc", "conn", "dir")

    def __init__(self, proc: subprocess.Popen, conn: Connection, workdir: str):
        self.proc, self.conn, self.dir = proc, conn, workdir


#: Released workers by reuse key (the FMU's SHA-256): a worker that has
#: imported an FMU's modules starts the same FMU again in milliseconds. Only
#: the same FMU file: a different one with the same script module name would
#: find the first one's modules.
_IDLE: dict[str, list[_Worker]] = {}
#: Idle workers kept at most (each holds its FMU's imports in memory).
MAX_IDLE = 4


def _spawn_worker() -> _Worker:
    workdir = tempfile.mkdtemp(prefix="gimbal_worker_")
    env = dict(os.environ, TMPDIR=workdir)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (_PACKAGE_PARENT, env.get("PYTHONPATH")) if p)
    ours, theirs = socket.socketpair()
    try:
        proc = subprocess.Popen([sys.executable, "-m", "gimbal_cosim.master.slave_worker", str(theirs.fileno()),
                                 workdir], pass_fds=(theirs.fileno(),), env=env)
    except BaseException:
        ours.close()
        shutil.rmtree(workdir, ignore_errors=True)
        raise
    finally:
        theirs.close()
    reaper.watch_process(proc.pid)   # if this process dies: killed and removed all the same
    reaper.watch_dir(workdir)
    return _Worker(proc, Connection(ours.detach()), workdir)


def _take_worker(key) -> _Worker:
    idle = _IDLE.get(key) if key is not None and os.getpid() == _OWNER else None
    while idle:
        worker = idle.pop()
        if worker.proc.poll() is None:
            return worker
        _kill(worker)
    return _spawn_worker()


def _give_back(key, worker):
    if os.getpid() != _OWNER:
        _end_worker(worker)
        return
    _IDLE.setdefault(key, []).append(worker)
    while sum(len(v) for v in _IDLE.values()) > MAX_IDLE:
        oldest = next(k for k, v in _IDLE.items() if v)
        _end_worker(_IDLE[oldest].pop(0))
        if not _IDLE[oldest]:
            del _IDLE[oldest]


def _end_worker(worker):
    """End a worker that holds no instance: tell it to, then kill it if it has not ended in :data:`END_WAIT` s."""
    try:
        if worker.proc.poll() is None:
            worker.conn.send(("close",))
            worker.proc.wait(timeout=END_WAIT)
    except Exception:
        pass
    finally:
        _kill(worker)


def _kill(worker):
    """SIGKILL (if it still runs; a stopped process too), and its socket and directory removed. Never raises."""
    try:
        if worker.proc.poll() is None:
            worker.proc.kill()
        worker.proc.wait(timeout=END_WAIT)
        reaper.forget_process(worker.proc.pid)
    except Exception:
        pass
    try:
        worker.conn.close()
    except OSError:
        pass
    shutil.rmtree(worker.dir, ignore_errors=True)
    reaper.forget_dir(worker.dir)


@atexit.register
def stop_idle_workers() -> None:
    """End every idle worker (at exit; also for tests)."""
    if os.getpid() != _OWNER:   # a forked child's copy of the table: its parent's workers
        _IDLE.clear()
        return
    while _IDLE:
        for worker in _IDLE.popitem()[1]:
            _end_worker(worker)


def close_slaves(slaves: Iterable[AbstractSlave], grace: float | None = None) -> None:
    """Close every slave, the workers together; never raises.

    The workers are asked to release their instances first, so they do it
    in parallel while the instances here are closed. Each worker then has its
    instance's ``timeout`` from the request, or with ``grace`` all of them
    ``grace`` s from now (after a signal), before it is killed and its
    directory removed.
    """
    slaves = list(slaves)
    apart = [s for s in slaves if getattr(s, "releases_apart", False)]
    for s in apart:
        s.ask_release()
    for s in slaves:
        if s not in apart:
            s.close()
    deadline = None if grace is None else time.monotonic() + grace
    for s in apart:
        s.end(deadline)


class _Plan:
    """A planned run's schedule and the streamed chunk at hand."""

    def __init__(self, steps):
        self.steps = steps
        self.next = 0          # index of the next step
        self.first = 0         # the chunk's first step ...
        self.count = 0         # ... and its number of steps
        self.data = None       # its outputs, step after step (a ctypes array of doubles)
        self.base = 0          # ... and its address


def _at(t, ahead=False):
    if t is None:
        return ""
    # running ahead, the worker may be past the step the master waits for
    return f" at t = {t:.6f} s" + (" or later (running ahead of the master)" if ahead else "")


class RemoteSlave(AbstractSlave):
    """A slave whose FMU runs in a worker process, as :class:`~gimbal_cosim.master.slave.Slave` there.

    Parameters
    ----------
    fmu_path : str or Path
    instance_name : str
    logger : callable, optional
        ``logger(instance, status, category, message)`` for the FMU's log
        messages, called in this process as they arrive with the replies.
    reuse_key : str, optional
        The FMU file's SHA-256: a released worker that ran the same file is
        taken if one waits, and this one is kept for reuse when closed.
        ``None``: a new worker, ended at :meth:`close`.
    timeout : float, optional
        The longest wait for any one reply (s; default :data:`DEFAULT_TIMEOUT`).

    Attributes
    ----------
    md : fmpy.model_description.ModelDescription
    vars : dict
        The model variables by name.
    messages : list of (int, str)
        The FMU's log messages received so far: FMI status and text.
    time : float or None
        The simulation time of the last step requested (s).
    timeout : float
    """

    can_run_ahead = True
    step_returns_outputs = True
    #: Its worker releases the instance while others close (:meth:`ask_release`, :meth:`end`).
    releases_apart = True

    def __init__(self, fmu_path: str | Path, instance_name: str,
                 logger: Callable[[str, int, str, str], None] | None = None, reuse_key: str | None = None,
                 timeout: float | None = None):
        self.name = instance_name
        self.md = read_model_description(str(fmu_path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = []
        self.time = None
        self.timeout = DEFAULT_TIMEOUT if timeout is None else float(timeout)
        self._step_outputs = ()    # the ports read after every step: their values come with the reply
        self._step_ids = []
        self._logger = logger
        self._writes = []          # (port id, values) sent with the next request
        self._owed = []            # replies not yet received, in order: (kind, FMI call, t)
        self._step_values = {}     # outputs of the last step by port id, once received
        self._plan = None          # a _Plan while running ahead
        self._key = reuse_key
        self._dir = None           # where the worker extracted the FMU
        self._broken = False       # a request or reply cut part way (a signal): the stream is lost
        self._asked = None         # when the release was asked for (time.monotonic), None: not (yet)
        self._worker = _take_worker(reuse_key)
        self._pid = self._worker.proc.pid
        self._send(("load", str(fmu_path), instance_name), "fmi2Instantiate", None)
        self._owed.append(("load", "fmi2Instantiate", None))

    @property
    def pid(self) -> int | None:
        """The worker's process id; None once the slave is closed."""
        return self._worker.proc.pid if self._worker is not None else None

    # ------------------------------------------------------------ transport
    def _died(self, what, t):
        code = self._worker.proc.poll()
        state = f"exited with code {code}" if code is not None else "stopped answering"
        return WorkerDied(f"{self.name}: its worker process (pid {self._pid}) {state} during "
                          f"{what}{_at(t, self._plan is not None)}")

    def _send(self, msg, what, t):
        try:
            self._worker.conn.send(msg)
        except (OSError, EOFError) as exc:
            raise self._died(what, t) from exc
        except BaseException:   # a signal part way through
            self._broken = True
            raise

    def _receive(self, what, t):
        conn = self._worker.conn
        try:
            ready = conn.poll(self.timeout)
        except (OSError, EOFError) as exc:
            raise self._died(what, t) from exc
        if not ready:
            worker, self._worker = self._worker, None
            _kill(worker)
            self._worker = _Dead(worker)
            raise WorkerHung(f"{self.name}: no reply from its worker process (pid {self._pid}) within "
                             f"{self.timeout:g} s during {what}{_at(t, self._plan is not None)}; it was killed")
        try:
            reply = conn.recv()
        except (OSError, EOFError) as exc:
            try:
                self._worker.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
            raise self._died(what, t) from exc
        except BaseException:   # a signal part way through
            self._broken = True
            raise
        for status, category, text in reply[2]:
            self.messages.append((status, text))
            if self._logger is not None:
                self._logger(self.name, status, category, text)
        if reply[0] == "error":
            raise SlaveError(reply[1])
        return reply

    def _settle(self):
        """Receive what is owed: the load's reply, the step in flight's outputs."""
        while self._owed:
            kind, what, t = self._owed[0]
            result = self._receive(what, t)[1]
            self._owed.pop(0)
            if kind == "step":
                self._step_values = dict(zip(self._step_ids, result)) if result is not None else {}
            else:
                self._dir = result

    def _call(self, op, *args, what):
        self._settle()
        self._send((op,) + args, what, self.time)
        return self._receive(what, self.time)[1]

    # ---------------------------------------------------------------- setup
    def port(self, names: Sequence[str], kind: str | None = None) -> Port:
        if self._plan is not None:
            raise GimbalCosimError(f"{self.name}: runs ahead of the master; no new ports")
        p = Port(names, self.vars, kind)
        p.remote_id = self._call("port", list(names), p.kind, what="port set-up")
        return p

    def set_start_values(self, values: Mapping[str, Any]) -> None:
        self._call("start_values", dict(values), what="setting start values")

    def setup(self, start_time: float, stop_time: float | None = None) -> None:
        self._call("setup", start_time, stop_time, what="fmi2SetupExperiment")
        self.time = start_time

    def exit_initialization(self) -> None:
        self._call("exit_init", what="fmi2ExitInitializationMode")

    # ------------------------------------------------------------- stepping
    def set_step_outputs(self, ports: Sequence[Port]) -> None:
        """The ports read after every step: the worker sends their values with each step's reply."""
        self._step_outputs = tuple(ports)
        self._step_ids = [p.remote_id for p in ports]

    def write(self, port: Port) -> None:
        """Queue the port's current values; they go with the next request."""
        self._writes.append((port.remote_id, list(port.values)))

    def do_step(self, t: float, h: float) -> None:
        """Start the step (or, in a planned run, take its streamed result)."""
        if self._plan is not None:
            self._planned_step(t, h)
        else:
            self._settle()
            writes, self._writes = self._writes, []
            self._send(("step", writes, t, h, self._step_ids or None), "fmi2DoStep", t)
            self._owed.append(("step", "fmi2DoStep", t))
            self._step_values = {}
        self.time = t + h

    def read(self, port: Port) -> ctypes.Array:
        """The port's values; for the step outputs after a step, those the step returned."""
        if self._plan is not None:
            if port is not self._step_outputs[0]:
                raise GimbalCosimError(f"{self.name}: runs ahead of the master; only its step outputs can be read")
            return self._planned_read(port)
        pid = port.remote_id
        if self._owed:
            self._settle()
        values = self._step_values.pop(pid, None)
        if values is None:
            writes, self._writes = self._writes, []
            values = self._call("io", writes, pid, what=f"fmi2Get{port.kind}")
        port.values[:] = values
        return port.values

    def plan(self, steps: Iterable[tuple[float, float]]) -> None:
        """Run ahead through ``steps`` ((t, h) for every step to come, in order).

        Only for an instance whose inputs never change: later ``do_step``
        calls must follow the schedule, and only the step outputs can be read.
        """
        self._settle()
        steps = list(steps)
        if len(self._step_outputs) != 1 or self._step_outputs[0].kind != "Real":
            raise GimbalCosimError(f"{self.name}: a planned run streams one port of Real outputs")
        self._send(("plan", steps, self._step_ids[0], self.timeout), "fmi2DoStep", self.time)
        self._plan = _Plan(steps)

    def _planned_step(self, t, h):
        plan = self._plan
        i = plan.next
        if i >= len(plan.steps) or plan.steps[i] != (t, h):
            raise GimbalCosimError(f"{self.name}: step ({t!r}, {h!r}) is not step {i} of its plan")
        while i >= plan.first + plan.count:   # not in the chunk at hand: the next one
            reply = self._receive("fmi2DoStep", t)     # a failed step raises here, at its turn
            (plan.first, plan.count), data = reply[1], reply[3]
            plan.data = (ctypes.c_double * (len(data) // _DOUBLE)).from_buffer_copy(data)
            plan.base = ctypes.addressof(plan.data)
        plan.next = i + 1

    def _planned_read(self, port):
        plan, m = self._plan, port.n
        offset = (plan.next - 1 - plan.first) * m * _DOUBLE
        ctypes.memmove(port.values, plan.base + offset, m * _DOUBLE)
        return port.values

    # ---------------------------------------------------------------- state
    def save_state(self) -> Any:
        """fmi2GetFMUstate in the worker; the handle is the worker's id of the state."""
        if self._plan is not None:
            raise GimbalCosimError(f"{self.name}: runs ahead of the master; its state cannot be saved")
        writes, self._writes = self._writes, []
        return (self._call("save_state", writes, what="fmi2GetFMUstate"), self.time)

    def restore_state(self, state: Any) -> None:
        """fmi2SetFMUstate in the worker."""
        self._writes = []
        self._call("restore_state", state[0], what="fmi2SetFMUstate")
        self._step_values = {}
        self.time = state[1]

    def release_state(self, state: Any) -> None:
        """fmi2FreeFMUstate in the worker."""
        self._call("release_state", state[0], what="fmi2FreeFMUstate")

    # ------------------------------------------------------------ teardown
    def close(self) -> None:
        """Terminate and free the instance; keep the worker for reuse or end it. Never raises.

        The worker has the instance's ``timeout`` to release it; then it is
        killed (:func:`close_slaves` closes several together).
        """
        close_slaves([self])

    def ask_release(self) -> None:
        """Ask the worker to terminate and free the instance (:meth:`end` waits for it)."""
        worker = self._worker
        if worker is None or isinstance(worker, _Dead) or self._asked is not None:
            return
        self._asked = time.monotonic()
        if self._broken or worker.proc.poll() is not None:
            return
        try:
            worker.conn.send(("release",))
        except Exception:
            self._broken = True

    def end(self, deadline: float | None = None) -> None:
        """Wait for the release until ``deadline`` (time.monotonic; default the instance's ``timeout``
        from the request), then keep the worker for reuse or end it; one that has not released is
        killed. Never raises."""
        worker, self._worker = self._worker, None
        if worker is None:
            return
        if isinstance(worker, _Dead):   # killed when it did not answer
            return
        if self._asked is None:
            self.ask_release()
        released = False
        if not self._broken and worker.proc.poll() is None:
            if deadline is None:
                deadline = self._asked + self.timeout
            try:   # skip what is still on its way (a step's reply, streamed chunks)
                while True:
                    left = deadline - time.monotonic()
                    if left <= 0 or not worker.conn.poll(left):
                        break
                    reply = worker.conn.recv()
                    if reply[0] == "ok" and reply[1] == "released":
                        released = True
                        break
            except Exception:
                pass
        self.terminated = released   # the worker terminated and freed the instance
        if released and self._key is not None:
            _give_back(self._key, worker)
        elif released:
            _end_worker(worker)
        else:   # it did not let go in time, or died: killed, its files removed
            _kill(worker)

    def abandon(self) -> None:
        """Kill the worker and remove its files without asking (the last resort after a signal,
        :mod:`gimbal_cosim.master.signals`; safe from another thread). Never raises."""
        worker, self._worker = self._worker, None
        if worker is not None and not isinstance(worker, _Dead):
            _kill(worker)


class _Dead:
    """A worker killed for not answering: its process (pid, exit code); a request to it is an OSError."""

    def __init__(self, worker):
        self.proc = worker.proc
        self.conn = self

    def send(self, *args):
        raise OSError("the worker was killed")

    poll = recv = send


__all__ = ["RemoteSlave", "close_slaves", "stop_idle_workers", "MAX_IDLE", "DEFAULT_TIMEOUT", "STOP_GRACE",
           "END_WAIT"]
