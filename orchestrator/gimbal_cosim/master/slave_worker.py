"""The process that hosts one FMU instance for the master (``separate_process: true``).

Started by :class:`gimbal_cosim.master.remote.RemoteSlave` as ``python -m
gimbal_cosim.master.slave_worker FD DIR``, where ``FD`` is this end of a socket
pair and ``DIR`` the temporary directory the master made for it: the FMU is
extracted there, and so is anything else written to the temporary directory. It
loads the FMU with the same :class:`gimbal_cosim.master.slave.Slave` the master uses
in-process, so the FMI calls, their order and their arguments are the same
and so are the results, bit for bit.

Protocol: every request is a tuple ``(operation, *arguments)`` (pickled by
:class:`multiprocessing.connection.Connection`); every reply is
``("ok", result, log)`` or ``("error", message, log)``, where ``log`` holds the
FMU's log messages ``(status, category, text)`` since the previous reply. The
one exception is ``plan``: the worker then steps through the whole given
schedule on its own and streams the outputs as ``("chunk", (first step,
steps), log, bytes of doubles)`` messages (``("error", message, log, step)``
for a failed step), every :data:`CHUNK_STEPS` steps or :data:`CHUNK_SECONDS`
s, until the schedule ends or ``close`` arrives.

``release`` frees the instance and keeps the process for the next
``load`` (of the same FMU: :mod:`gimbal_cosim.master.remote`). SIGINT and
SIGHUP are ignored here: a terminal's Ctrl-C or hang-up reaches the master
too, which releases the instance. SIGTERM and a vanished master end the
process after the instance is freed; a master that is gone (killed) while
the FMU computes is noticed within :data:`PARENT_POLL` s, and the process
then ends without the FMU if it has not let go within :data:`LET_GO` s.
Whichever way it ends, the process removes ``DIR``.
"""
from __future__ import annotations

import array
import gc
import logging
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from multiprocessing.connection import Connection
from typing import Any

from gimbal_common.errors import GimbalCosimError

from .slave import Slave

#: Steps per streamed chunk of a planned run ...
CHUNK_STEPS = 50
#: ... or the wall time after which a chunk goes out (s), so that a slow FMU's chunk
#: arrives within one step's time of it and the master's timeout applies to a step.
CHUNK_SECONDS = 0.5
#: How often the master's presence is checked (s).
PARENT_POLL = 0.5
#: How long the FMU may take to let go once the master is gone (s).
LET_GO = 2.0


class _Terminated(Exception):
    pass


def _on_sigterm(signum, frame):
    raise _Terminated()


class _Chunks:
    """A planned run's outputs not sent yet, and the lock that one message at a time is sent under."""

    def __init__(self, conn: Connection, seconds: float):
        self.conn = conn
        self.seconds = seconds  # the longest a computed step waits to be sent
        self.lock = threading.Lock()
        self.buf = array.array("d")
        self.first = 0          # the chunk's first step ...
        self.count = 0          # ... and its steps
        self.started = None     # when its first step was added (time.monotonic)
        self.busy_since = None  # when the step in progress began
        self.done = threading.Event()

    def step_started(self):
        with self.lock:
            self.busy_since = time.monotonic()

    def add(self, values):
        with self.lock:
            self.buf.extend(values)
            self.count += 1
            self.busy_since = None
            if self.started is None:
                self.started = time.monotonic()

    def age(self):
        return time.monotonic() - self.started if self.started is not None else 0.0

    def flush(self, log=()):
        """Send the chunk (with ``log``); under :attr:`lock`."""
        if self.count:
            self.conn.send(("chunk", (self.first, self.count), list(log), self.buf.tobytes()))
        self.first += self.count
        self.count, self.buf, self.started = 0, array.array("d"), None

    def flush_while_busy(self):
        """The watcher thread: send what is computed while a step takes :attr:`seconds` or more."""
        while not self.done.wait(self.seconds / 4):
            with self.lock:
                busy = self.busy_since is not None and time.monotonic() - self.busy_since >= self.seconds
                if busy and self.count:
                    try:
                        self.flush()
                    except OSError:   # the master is gone
                        return


class Host:
    """Serves one instance over ``conn``: ``op_<operation>`` answers the request
    ``(operation, *arguments)`` (module docstring).

    Parameters
    ----------
    conn : multiprocessing.connection.Connection
        This end of the socket pair to the master.
    """

    def __init__(self, conn: Connection):
        self.conn = conn
        self.slave = None
        self.name = "?"
        self.ports = []
        self.states = []
        self.log = []

    def _logger(self, instance, status, category, message):
        self.log.append((status, category, message))

    def _reply(self, kind, payload, *extra):
        self.conn.send((kind, payload, self._take_log()) + extra)

    # ------------------------------------------------------------ operations
    def op_load(self, fmu_path: str, name: str) -> str:
        """Load and instantiate the FMU; returns where it was extracted."""
        self.name = name
        self.slave = Slave(fmu_path, name, logger=self._logger)
        return self.slave.extracted   # the master removes it if this process dies

    def op_port(self, names: list[str], kind: str) -> int:
        """Make a port of ``names`` (of ``kind``); returns its id."""
        self.ports.append(self.slave.port(names, kind))
        return len(self.ports) - 1

    def op_start_values(self, values: dict[str, Any]) -> None:
        """Set parameters and start values by name."""
        self.slave.set_start_values(values)

    def op_setup(self, start_time: float, stop_time: float | None) -> None:
        """fmi2SetupExperiment and fmi2EnterInitializationMode (times in s)."""
        self.slave.setup(start_time, stop_time)

    def op_exit_init(self) -> None:
        """fmi2ExitInitializationMode."""
        self.slave.exit_initialization()

    def _write(self, writes):
        for pid, values in writes:
            port = self.ports[pid]
            port.values[:] = values
            self.slave.write(port)

    def _read(self, pid):
        return None if pid is None else self.slave.read(self.ports[pid])[:]

    def op_io(self, writes: list[tuple[int, list]], read_id: int | None) -> list | None:
        """Write ``(port id, values)`` pairs, then read the port ``read_id`` (if any)."""
        self._write(writes)
        return self._read(read_id)

    def op_step(self, writes: list[tuple[int, list]], t: float, h: float,
                read_ids: list[int] | None) -> list[list] | None:
        """Write, fmi2DoStep from ``t`` over ``h`` (s), read the ports ``read_ids`` (if any)."""
        self._write(writes)
        self.slave.do_step(t, h)
        return None if read_ids is None else [self._read(pid) for pid in read_ids]

    def op_save_state(self, writes: list[tuple[int, list]]) -> int:
        """Write, then fmi2GetFMUstate; returns the state's id here."""
        self._write(writes)
        self.states.append(self.slave.save_state())
        return len(self.states) - 1

    def op_restore_state(self, sid: int) -> None:
        """fmi2SetFMUstate of the state ``sid``."""
        self.slave.restore_state(self.states[sid])

    def op_release_state(self, sid: int) -> None:
        """fmi2FreeFMUstate of the state ``sid``."""
        if self.states[sid] is not None:
            self.slave.release_state(self.states[sid])
            self.states[sid] = None

    def plan(self, steps: list[tuple[float, float]], read_id: int, timeout: float | None = None) -> None:
        """Step through ``steps`` ((t, h) pairs), streaming the outputs; stop early on ``close``.

        A chunk goes out every :data:`CHUNK_STEPS` steps, or once it is
        :data:`CHUNK_SECONDS` old (a quarter of the master's ``timeout`` if
        that is less), or while a step has run that long: so a step that
        never returns still lets the master have the ones before it, and the
        master's timeout applies to one step, not to a chunk.
        """
        port = self.ports[read_id]
        out = _Chunks(self.conn, min(CHUNK_SECONDS, timeout / 4) if timeout else CHUNK_SECONDS)
        watcher = threading.Thread(target=out.flush_while_busy, daemon=True, name="gimbal-chunks")
        watcher.start()
        try:
            for i, (t, h) in enumerate(steps):
                out.step_started()
                try:
                    self.slave.do_step(t, h)
                    values = self.slave.read(port)
                except GimbalCosimError as exc:
                    with out.lock:
                        out.flush(self._take_log())
                        self._reply("error", str(exc), i)
                    return
                out.add(values)
                if out.count == CHUNK_STEPS or i + 1 == len(steps) or out.age() >= out.seconds:
                    with out.lock:
                        out.flush(self._take_log())
                    if self.conn.poll():
                        return  # a request (close) arrived: the master stopped early
        finally:
            out.done.set()

    def _take_log(self):
        log, self.log = self.log, []
        return log

    # ----------------------------------------------------------------- loop
    def serve(self) -> None:
        """Answer requests until ``close``, SIGTERM or the master's end; the instance is always freed."""
        try:
            while True:
                try:
                    msg = self.conn.recv()
                except (EOFError, OSError):
                    return  # the master is gone
                op, args = msg[0], msg[1:]
                if op == "close":
                    self._close()
                    self._reply("ok", None)
                    return
                if op == "release":   # the instance ends, the process waits for the next load
                    self._close()
                    gc.collect()      # its Python objects sit in reference cycles (pythonfmu)
                    self.ports, self.states, self.name = [], [], "?"
                    self._reply("ok", "released")
                    continue
                if op == "plan":
                    self.plan(*args)
                    continue
                try:
                    result = getattr(self, "op_" + op)(*args)
                except GimbalCosimError as exc:
                    self._reply("error", str(exc))
                except Exception as exc:  # a bug here, not in the FMU: say so
                    self._reply("error", f"{self.name}: slave worker: {op} failed: {type(exc).__name__}: {exc}")
                else:
                    self._reply("ok", result)
        except (_Terminated, BrokenPipeError, ConnectionResetError):
            pass
        finally:
            self._close()

    def _close(self):
        if self.slave is not None:
            self.slave.close()
            self.slave = None


def _watch_master(master: int, workdir: str | None) -> None:
    """End this process once the master is gone (this process then has another parent)."""
    while os.getppid() == master:
        time.sleep(PARENT_POLL)
    os.kill(os.getpid(), signal.SIGTERM)   # the instance freed, if the FMU lets go ...
    time.sleep(LET_GO)
    if workdir:                            # ... else without it
        shutil.rmtree(workdir, ignore_errors=True)
    os._exit(1)


def main(argv: list[str] | None = None) -> None:
    """``python -m gimbal_cosim.master.slave_worker FD [DIR]``: serve the master on the socket ``FD``,
    working in the temporary directory ``DIR`` (removed at the end)."""
    argv = sys.argv[1:] if argv is None else argv
    workdir = argv[1] if len(argv) > 1 else None
    if workdir:
        tempfile.tempdir = workdir
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)
    # every FMU message goes to the master with the replies: no stderr copy of a failure here
    logging.getLogger("gimbal_common.fmu_slave").setLevel(logging.CRITICAL + 1)
    threading.Thread(target=_watch_master, args=(os.getppid(), workdir), daemon=True,
                     name="gimbal-worker-watch").start()
    try:
        Host(Connection(int(argv[0]))).serve()
    finally:
        if workdir:
            shutil.rmtree(workdir, ignore_errors=True)


__all__ = ["Host", "main", "CHUNK_STEPS", "CHUNK_SECONDS", "PARENT_POLL", "LET_GO"]


if __name__ == "__main__":
    main()
