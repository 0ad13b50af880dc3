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
  reports as a failed run naming the instance.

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
from multiprocessing.connection import Connection
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from fmpy import read_model_description

from gimbal_common.errors import GimbalCosimError

from .errors import SlaveError
from .slave import AbstractSlave, Port

_PACKAGE_PARENT = str(Path(__file__).resolve().parents[2])
_OWNER = os.getpid()    # a forked child must not take or end its parent's workers
_DOUBLE = ctypes.sizeof(ctypes.c_double)


# --------------------------------------------------------------- workers
#: Released workers by reuse key (the FMU's SHA-256): a worker that has
#: imported an FMU's modules starts the same FMU again in milliseconds. Only
#: the same FMU file: a different one with the same script module name would
#: find the first one's modules.
_IDLE = {}
#: Idle workers kept at most (each holds its FMU's imports in memory).
MAX_IDLE = 4


def _spawn_worker():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (_PACKAGE_PARENT, env.get("PYTHONPATH")) if p)
    ours, theirs = socket.socketpair()
    try:
        proc = subprocess.Popen([sys.executable, "-m", "gimbal_cosim.master.slave_worker", str(theirs.fileno())],
                                pass_fds=(theirs.fileno(),), env=env)
    finally:
        theirs.close()
    return proc, Connection(ours.detach())


def _take_worker(key):
    idle = _IDLE.get(key) if key is not None and os.getpid() == _OWNER else None
    while idle:
        proc, conn = idle.pop()
        if proc.poll() is None:
            return proc, conn
        conn.close()
    return _spawn_worker()


def _give_back(key, proc, conn):
    if os.getpid() != _OWNER:
        _stop_worker(proc, conn)
        return
    _IDLE.setdefault(key, []).append((proc, conn))
    while sum(len(v) for v in _IDLE.values()) > MAX_IDLE:
        oldest = next(k for k, v in _IDLE.items() if v)
        _stop_worker(*_IDLE[oldest].pop(0))
        if not _IDLE[oldest]:
            del _IDLE[oldest]


def _stop_worker(proc, conn):
    """End a worker: ask, then SIGTERM, then SIGKILL."""
    try:
        if proc.poll() is None:
            conn.send(("close",))
            proc.wait(timeout=30)
    except Exception:
        pass
    finally:
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        try:
            conn.close()
        except OSError:
            pass


@atexit.register
def stop_idle_workers() -> None:
    """End every idle worker (at exit; also for tests)."""
    if os.getpid() != _OWNER:   # a forked child's copy of the table: its parent's workers
        _IDLE.clear()
        return
    while _IDLE:
        for proc, conn in _IDLE.popitem()[1]:
            _stop_worker(proc, conn)


class _Plan:
    """A planned run's schedule and the streamed chunk at hand."""

    def __init__(self, steps):
        self.steps = steps
        self.next = 0          # index of the next step
        self.first = 0         # the chunk's first step ...
        self.count = 0         # ... and its number of steps
        self.data = None       # its outputs, step after step (a ctypes array of doubles)
        self.base = 0          # ... and its address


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

    Attributes
    ----------
    md : fmpy.model_description.ModelDescription
    vars : dict
        The model variables by name.
    messages : list of (int, str)
        The FMU's log messages received so far: FMI status and text.
    time : float or None
        The simulation time of the last step requested (s).
    """

    can_run_ahead = True
    step_returns_outputs = True

    def __init__(self, fmu_path: str | Path, instance_name: str,
                 logger: Callable[[str, int, str, str], None] | None = None, reuse_key: str | None = None):
        self.name = instance_name
        self.md = read_model_description(str(fmu_path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = []
        self.time = None
        self._step_outputs = ()    # the ports read after every step: their values come with the reply
        self._step_ids = []
        self._logger = logger
        self._writes = []          # (port id, values) sent with the next request
        self._owed = []            # replies not yet received, in order: "load", "step"
        self._step_values = {}     # outputs of the last step by port id, once received
        self._plan = None          # a _Plan while running ahead
        self._key = reuse_key
        self._dir = None           # where the worker extracted the FMU
        self._proc, self._conn = _take_worker(reuse_key)
        self._send(("load", str(fmu_path), instance_name), "fmi2Instantiate")
        self._owed.append("load")

    # ------------------------------------------------------------ transport
    def _died(self, what):
        code = self._proc.poll()
        state = f"exited with code {code}" if code is not None else "stopped answering"
        return SlaveError(f"{self.name}: its worker process (pid {self._proc.pid}) {state} during {what}")

    def _send(self, msg, what):
        try:
            self._conn.send(msg)
        except (OSError, EOFError) as exc:
            raise self._died(what) from exc

    def _receive(self, what):
        try:
            reply = self._conn.recv()
        except (OSError, EOFError) as exc:
            self._proc.wait(timeout=5)
            raise self._died(what) from exc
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
            kind = self._owed.pop(0)
            result = self._receive("fmi2Instantiate" if kind == "load" else "fmi2DoStep")[1]
            if kind == "step":
                self._step_values = dict(zip(self._step_ids, result)) if result is not None else {}
            else:
                self._dir = result

    def _call(self, op, *args, what):
        self._settle()
        self._send((op,) + args, what)
        return self._receive(what)[1]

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
            self._send(("step", writes, t, h, self._step_ids or None), "fmi2DoStep")
            self._owed.append("step")
            self._step_values = {}
        self.time = t + h

    def read(self, port: Port) -> ctypes.Array:
        """The port's values; for the step outputs after a step, those the step returned."""
        if self._plan is not None:
            if port is not self._step_outputs[0]:
                raise GimbalCosimError(f"{self.name}: runs ahead of the master; only its step outputs can be read")
            return self._planned_read(port)
        pid = port.remote_id
        if "step" in self._owed:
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
        self._send(("plan", steps, self._step_ids[0]), "fmi2DoStep")
        self._plan = _Plan(steps)

    def _planned_step(self, t, h):
        plan = self._plan
        i = plan.next
        if i >= len(plan.steps) or plan.steps[i] != (t, h):
            raise GimbalCosimError(f"{self.name}: step ({t!r}, {h!r}) is not step {i} of its plan")
        while i >= plan.first + plan.count:   # not in the chunk at hand: the next one
            reply = self._receive("fmi2DoStep")     # a failed step raises here, at its turn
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
        """Terminate and free the instance; keep the worker for reuse or end it. Never raises."""
        if self._proc is None:
            return
        proc, conn, self._proc, self._conn = self._proc, self._conn, None, None
        released = False
        try:
            if proc.poll() is None:
                conn.send(("release",))
                # skip what is still on its way (a step's reply, streamed chunks)
                while conn.poll(30):
                    reply = conn.recv()
                    if reply[0] == "ok" and reply[1] == "released":
                        released = True
                        break
        except Exception:
            pass
        self.terminated = released   # the worker terminated and freed the instance
        if released and self._key is not None:
            _give_back(self._key, proc, conn)
        else:
            _stop_worker(proc, conn)
        if not released and self._dir is not None:   # a worker that died left its files
            shutil.rmtree(self._dir, ignore_errors=True)


__all__ = ["RemoteSlave", "stop_idle_workers", "MAX_IDLE"]
