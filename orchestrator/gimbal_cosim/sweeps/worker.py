"""What runs inside a Dask worker: one variant's co-simulation, and the Ctrl-C guard.

Kept apart from :mod:`gimbal_cosim.sweeps.run` (the client side) so a worker
imports only this and the master (``run_scenario``). The worker is given the
base scenario's path and the variant's overrides
(:func:`gimbal_cosim.sweeps.run.variant_task`): it reads the base's files the
first time and builds each variant from them in memory, writing nothing. So
workers need to see the base scenario and the FMUs (absolute paths; a shared
file system for a cluster of several machines), nothing of the client's.
"""
import logging
import os
import signal
import socket
import tempfile
import threading
import time

from gimbal_common.errors import GimbalCosimError


def run_variant(task: dict) -> dict:
    """Run one variant's co-simulation; a row dict (status, message, metrics, wall time).

    Runs in a Dask worker (or in this process). A failing run is a row, not an
    exception: ``error`` with the run's message (an FMU error, a NaN, an
    invalid parameter), ``fail`` when it ran but missed an expectation,
    ``pass`` otherwise; ``interrupted`` after Ctrl-C (never cached).

    Parameters
    ----------
    task : dict
        ``hash``, ``scenario`` (the base scenario's path), ``overrides``
        (:class:`~gimbal_cosim.scenario.overrides.Overrides`) and ``fmu_dir`` (str or None).

    Returns
    -------
    dict
        ``hash``, ``worker`` (host:pid), ``status``, ``message``, ``metrics``
        (expectation label -> value), ``wall_time`` (s, loading included).
    """
    from ..runner import run_scenario

    t0 = time.perf_counter()
    row = {"hash": task["hash"], "worker": f"{socket.gethostname()}:{os.getpid()}", "metrics": {}, "message": ""}
    logger = logging.getLogger("gimbal_cosim")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # FMU messages are in the row; keep worker logs quiet
    try:
        # one process per variant: the sweep already runs a variant per core
        outcome = run_scenario(task["scenario"], fmu_dir=task["fmu_dir"], plots=False, separate_processes=False,
                               overrides=task["overrides"])
        res = outcome.result
        if res.ok:
            row["metrics"] = {c.label: c.value for c in outcome.checks}
            unmet = [c for c in outcome.checks if not c.passed]
            row["status"] = "fail" if unmet else "pass"
            if unmet:
                row["message"] = "not met: " + "; ".join(
                    f"{c.label} = {c.value:.4g}" + (f" ({c.detail})" if c.detail else "") for c in unmet)
        else:
            row["status"] = "interrupted" if res.status == "interrupted" else "error"
            row["message"] = res.message
            if res.signal is not None:
                row["signal"] = res.signal
    except GimbalCosimError as exc:  # e.g. an FMU that cannot be instantiated
        row["status"], row["message"] = "error", str(exc)
    finally:
        logger.setLevel(level)
    row["wall_time"] = time.perf_counter() - t0
    return row


def ignore_interrupt() -> None:
    """Ignore SIGINT and SIGHUP in this process (a local cluster's worker).

    Ctrl-C in a terminal, and its hang-up, reach the whole process group, the
    local cluster's workers included; they leave them to the client, which
    cancels the sweep, keeps the finished rows and shuts the cluster down,
    instead of dying one by one with their tracebacks.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGHUP, signal.SIG_IGN)


def use_temp_dir(path: str) -> None:
    """Write this process's temporary files (extracted FMUs, the FMUs' own) under ``path``."""
    os.environ["TMPDIR"] = path
    tempfile.tempdir = path


def worker_guard(temp_dir: str | None = None) -> object:
    """A Dask WorkerPlugin for every worker, restarted ones too: :func:`ignore_interrupt`, and
    with ``temp_dir`` (the client's, which removes it with everything a worker left there,
    one that was killed too) :func:`use_temp_dir`."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class Guard(WorkerPlugin):
        name = "gimbal-worker-guard"

        def setup(self, worker):
            ignore_interrupt()
            if temp_dir is not None:
                use_temp_dir(temp_dir)

    return Guard()


__all__ = ["run_variant", "ignore_interrupt", "use_temp_dir", "worker_guard"]
