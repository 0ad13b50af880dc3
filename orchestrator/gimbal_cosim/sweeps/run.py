"""Running a sweep's variants: on Dask distributed, or one after another here.

Each variant is a whole co-simulation, run by :func:`run_variant` in a worker
process: ``run_scenario`` on the base scenario with the variant's overrides.
A task is the base's path, the overrides and the FMU directory; a worker reads
the base's files once and builds every variant it runs from them
(:mod:`gimbal_cosim.scenario.document`). The default cluster is a LocalCluster
with one single-threaded worker process per core: pythonfmu FMUs run inside
the worker's Python, so every worker loads its FMUs itself, and a process runs
its co-simulations one after another, which pythonfmu supports (master/slave.py).

Failures: a run that fails (an FMU error, a NaN) is a row with status
``error`` and the run's message; the others go on. A worker that dies (killed,
out of memory, a crashing FMU) loses its running variant; the scheduler gives
it to another worker, up to :data:`ALLOWED_FAILURES` times (Dask's
``distributed.scheduler.allowed-failures``), after which the row is ``lost``.
Ctrl-C, SIGTERM and SIGHUP (:mod:`gimbal_cosim.master.signals`) cancel what
is left and keep the rows finished so far; the cluster is shut down.

Temporary files: the local cluster's workers write theirs (extracted FMUs,
Dask's scratch space) in one directory the client makes and removes when the
cluster is shut down, so a worker that was killed leaves nothing behind.

Cache (:mod:`gimbal_cosim.sweeps.cache`): a finished run (pass, fail or
error: deterministic outcomes) is stored under its variant's hash, so a rerun
or an extended sweep computes only what is new. ``lost`` rows and exceptions
of the master itself are not cached.
"""
import contextlib
import logging
from collections.abc import Callable, Iterator
import os
import shutil
import tempfile
import time
from pathlib import Path

from gimbal_common.errors import GimbalCosimError

from ..master import reaper, signals
from ..master.errors import SignalInterrupt
from . import output as sweep_output
from .cache import ResultCache
from .output import SweepResult
from .report import write_sweep_report
from .spec import Sweep, Variant
from .worker import run_variant, worker_guard

log = logging.getLogger("gimbal_cosim")

#: How often a variant may lose its worker before it is given up (``lost``).
ALLOWED_FAILURES = 2
#: Statuses of a finished co-simulation: cached, counted as done.
FINISHED = ("pass", "fail", "error")
#: How long starting the cluster may go on after a signal (s) before the process ends without it.
STARTUP_LIMIT = 10.0

# ------------------------------------------------------------------ executors
class Executor:
    """Runs tasks on a Dask cluster (local or ``scheduler``) or sequentially here.

    Use as a context manager: the cluster is connected to (or the local one
    started) when the first sweep has something to compute, so a rerun served
    by the cache starts none, and it is shut down on exit.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    scheduler : str, optional
        Address of a running Dask scheduler (``dask scheduler``).
    sequential : bool
        No Dask: :func:`run_variant` in this process, one variant after another.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None, sequential: bool = False):
        if sequential and (scheduler or workers):
            raise GimbalCosimError("--sequential runs here: it takes no --workers or --scheduler")
        if scheduler and workers:
            raise GimbalCosimError("--workers sizes the local cluster; a --scheduler's cluster has its own")
        if workers is not None and workers < 1:
            raise GimbalCosimError(f"--workers must be >= 1, got {workers}")
        self.workers, self.scheduler, self.sequential = workers, scheduler, sequential
        self.client = self.cluster = None
        self.temp_dir = None     # the local cluster's workers' temporary directory
        self._signals = contextlib.ExitStack()

    def __enter__(self):
        self._signals.enter_context(signals.interrupts(on_abandon=self._abandon))
        return self

    def _start(self):
        """Connect to the cluster, or start the local one: only when there is work (not for a cached rerun)."""
        if self.sequential or self.client is not None:
            return
        import dask
        from dask.distributed import Client, LocalCluster

        # Dask's INFO lines (scheduler and nannies starting) would bury the progress bar
        logging.getLogger("distributed").setLevel(logging.WARNING)
        with signals.held(limit=STARTUP_LIMIT):   # no cluster half started: a signal is raised after
            if self.scheduler:
                self.client = Client(self.scheduler, timeout="30s")
                self.client.register_plugin(worker_guard())  # Ctrl-C is the client's to handle
            else:
                n = self.workers or os.cpu_count() or 1
                self.temp_dir = tempfile.mkdtemp(prefix="gimbal_sweep_")
                reaper.watch_dir(self.temp_dir)   # removed even if this process is killed
                _resource_tracker_deaf_to_hangups()
                # one task per worker at a time: a variant is long, and a worker that dies then
                # takes only its own variant with it (every task assigned to a dead worker counts a failure)
                with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                                      "distributed.scheduler.worker-saturation": 1.0,
                                      "temporary-directory": self.temp_dir}):   # Dask's own lock files
                    self.cluster = LocalCluster(n_workers=n, processes=True, threads_per_worker=1,
                                                dashboard_address=":0",  # no fixed port to collide on
                                                local_directory=self.temp_dir,
                                                env={"DASK_LOGGING__DISTRIBUTED": "error",  # workers' logs
                                                     "TMPDIR": self.temp_dir})
                self.client = Client(self.cluster)
                self.client.register_plugin(worker_guard(self.temp_dir))
        signals.check()

    def __exit__(self, *exc):
        try:
            with signals.held():   # a second signal must not leave the cluster running
                for thing in (self.client, self.cluster):
                    if thing is not None:
                        with contextlib.suppress(Exception):  # shutting down after Ctrl-C may race the workers
                            thing.close()
                self.client = self.cluster = None
                if self.temp_dir is not None:
                    shutil.rmtree(self.temp_dir, ignore_errors=True)
                    reaper.forget_dir(self.temp_dir)
                    self.temp_dir = None
        finally:
            self._signals.close()   # a signal that came meanwhile goes to the handler before ours

    def _abandon(self, signum, why):
        """The last resort after a signal (:mod:`gimbal_cosim.master.signals`), from the watchdog
        thread: the cluster's processes killed, their temporary directory removed."""
        import psutil

        for child in psutil.Process().children(recursive=True):
            with contextlib.suppress(psutil.Error):
                child.kill()
        if self.temp_dir is not None:
            shutil.rmtree(self.temp_dir, ignore_errors=True)

    @property
    def n_workers(self) -> int:
        """Workers of the cluster (1 when sequential, 0 before one is started)."""
        if self.client is None:
            return 1 if self.sequential else 0
        return len(self.client.scheduler_info()["workers"])

    @property
    def name(self) -> str:
        """What ran the variants, for the outputs."""
        if self.sequential:
            return "sequential (this process)"
        if self.client is None:
            return "no cluster started (nothing to compute)"
        return f"{'Dask cluster ' + self.scheduler if self.scheduler else 'Dask LocalCluster'}, " \
               f"{self.n_workers} worker{'s' if self.n_workers != 1 else ''}"

    def run(self, tasks: list) -> Iterator[tuple]:
        """Yield ``(task, row)`` as each task finishes (in completion order)."""
        if not tasks:
            return
        self._start()
        if self.client is None:
            for task in tasks:
                row = run_variant(task)
                if row["status"] == "interrupted":  # Ctrl-C or a signal inside the co-simulation
                    raise SignalInterrupt(row["signal"]) if row.get("signal") else KeyboardInterrupt
                yield task, row
            return
        from dask.distributed import as_completed
        from distributed.scheduler import KilledWorker

        futures = {}
        for task in tasks:
            f = self.client.submit(run_variant, task, key=f"gimbal-variant-{task['hash']}", pure=False)
            futures[f] = task
        try:
            for f in as_completed(list(futures)):
                task = futures.pop(f)
                if f.status == "finished":
                    row = f.result()
                else:  # not a co-simulation's result: never cached
                    exc = f.exception() if f.status == "error" else None
                    if isinstance(exc, KilledWorker):
                        status, message = "lost", (f"its worker died {ALLOWED_FAILURES + 1} times while running it"
                                                   if self.cluster is not None else f"KilledWorker: {exc}")
                    elif exc is not None:  # the master itself raised: a bug, shown, not hidden
                        status, message = "error", f"{type(exc).__name__}: {exc}"
                    else:
                        status, message = "lost", f"the cluster gave up the task ({f.status})"
                    row = {"hash": task["hash"], "worker": "", "metrics": {}, "wall_time": float("nan"),
                           "status": status, "message": message, "uncacheable": True}
                f.release()
                yield task, row
        finally:
            for f in futures:  # Ctrl-C or an error here: cancel what has not finished
                f.cancel()


def _resource_tracker_deaf_to_hangups():
    """Start multiprocessing's resource tracker (the local cluster's workers share it) with
    SIGHUP blocked, as Python blocks SIGINT and SIGTERM for it: a closed terminal then does
    not kill it, and the workers' semaphores are not reported as leaked and unknown."""
    import signal
    from multiprocessing import resource_tracker

    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGHUP})
    try:
        resource_tracker.ensure_running()
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGHUP})


def executor(workers: int | None = None, scheduler: str | None = None, sequential: bool = False) -> "Executor":
    """An :class:`Executor` (a context manager)."""
    return Executor(workers, scheduler, sequential)


# ------------------------------------------------------------------ a sweep
def variant_task(sweep: Sweep, variant: Variant, fmu_dir: str | Path | None = None) -> dict:
    """What a worker is given for a variant: hash, base scenario path, overrides, FMU directory.

    The overrides are a picklable :class:`~gimbal_cosim.scenario.overrides.Overrides`;
    the worker must see the base scenario's files and the FMUs (a shared file
    system for a cluster of several machines).
    """
    return {"hash": variant.hash, "scenario": str(sweep.scenario), "overrides": variant.overrides,
            "fmu_dir": str(fmu_dir) if fmu_dir else None}


def run_sweep(sweep: Sweep, out: str | Path, executor_: Executor, cache: str | Path | None = None,
              fmu_dir: str | Path | None = None, progress: bool = True,
              on_row: Callable[[Variant, dict], None] | None = None, command: str | None = None) -> SweepResult:
    """Run the variants of ``sweep`` not in the cache; write the results into ``out``.

    Rows are appended to ``out/results.csv`` as they finish, so Ctrl-C, a
    signal (or a crash of this process) keeps them; at the end the file is
    rewritten in variant order with results.md, summary.csv, plot.png,
    sweep.json and report.html. ``result.signal`` is the number of the signal that stopped
    it (None: Ctrl-C by no signal, or not interrupted).

    Parameters
    ----------
    sweep : gimbal_cosim.sweeps.spec.Sweep
    out : Path
    executor_ : Executor
        Entered (``with``).
    cache : Path, optional
        Result cache directory; None: compute everything, store nothing.
    fmu_dir : Path, optional
        FMU directory for the workers (they must see it: a shared file system).
    on_row : callable, optional
        ``on_row(variant, row)`` after each finished row (tests interrupt through it).
    command : str, optional
        The command line that ran the sweep, for sweep.json and the report.

    Returns
    -------
    SweepResult
    """
    from tqdm import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    store = ResultCache(cache) if cache is not None else None
    by_hash = {}
    for v in sweep.variants:
        by_hash.setdefault(v.hash, []).append(v)
    result = SweepResult({}, command=command)
    writer = sweep_output.RowWriter(out / "results.csv", sweep)
    todo = []
    for h, vs in by_hash.items():
        row = store.get(h) if store is not None else None
        if row is not None and row.get("status") in FINISHED:
            for v in vs:
                result.rows[v.index] = dict(row, cached=True)
                writer.write(v, result.rows[v.index])
            result.cached += len(vs)
        else:
            todo.append(variant_task(sweep, vs[0], fmu_dir))
    bar = tqdm(total=len(sweep.variants), initial=result.cached, unit="variant", disable=not progress,
               desc=sweep.path.stem, leave=True)
    t0 = time.perf_counter()
    result.signal = None
    with signals.interrupts():
        finished = executor_.run(todo)
        try:
            for task, row in finished:
                vs = by_hash[task["hash"]]
                with signals.held():   # a row is stored and written whole
                    if store is not None and row["status"] in FINISHED and not row.get("uncacheable"):
                        store.put(task["hash"], row)
                    for v in vs:
                        result.rows[v.index] = dict(row, cached=False)
                        writer.write(v, result.rows[v.index])
                    result.computed += len(vs)
                    bar.update(len(vs))
                signals.check()
                if on_row is not None:
                    for v in vs:
                        on_row(v, result.rows[v.index])
        except KeyboardInterrupt as exc:
            result.interrupted = True
            result.signal = getattr(exc, "signum", None)
        finally:
            with signals.held(limit=None):   # the sweep's files are written whole; a signal then ends it after
                finished.close()  # cancels the variants not finished
                bar.close()
                writer.close()
                result.wall_time = time.perf_counter() - t0
                result.executor, result.workers = executor_.name, executor_.n_workers
                result.statuses = {s: result.count(s) for s in ("pass", "fail", "error", "lost")}
                late = signals.consume()
                if late is not None and not result.interrupted:
                    result.interrupted, result.signal = True, late
                info = sweep_output.write_all(out, sweep, result)
                try:   # last, from the files above, which a report that cannot be written does not cost
                    write_sweep_report(out, sweep, result, info)
                except Exception as exc:
                    log.error("report of sweep %s could not be written: %s", sweep.path.name, exc)
                late = signals.consume()
                if late is not None and not result.interrupted:   # the files say it finished; it was stopped after
                    result.interrupted, result.signal = True, late
    return result


__all__ = ["variant_task", "Executor", "executor", "SweepResult", "run_sweep", "ALLOWED_FAILURES", "FINISHED"]
