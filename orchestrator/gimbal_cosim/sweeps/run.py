"""Running a sweep's variants: on Dask distributed, or one after another here.

Each variant is a whole co-simulation, run by :func:`run_variant` in a worker
process: ``run_scenario`` on the base scenario with the variant's overrides.
A task is the base's path, the overrides and the FMU directory; a worker reads
the base's files once and builds every variant it runs from them
(:mod:`gimbal_cosim.scenario.document`). The default cluster is a LocalCluster
with one single-threaded worker process per core: pythonfmu FMUs run inside
the worker's Python, so every worker loads its FMUs itself, and a process runs
its co-simulations one after another, which pythonfmu supports (slave.py).

Failures: a run that fails (an FMU error, a NaN) is a row with status
``error`` and the run's message; the others go on. A worker that dies (killed,
out of memory, a crashing FMU) loses its running variant; the scheduler gives
it to another worker, up to :data:`ALLOWED_FAILURES` times (Dask's
``distributed.scheduler.allowed-failures``), after which the row is ``lost``.
Ctrl-C cancels what is left and keeps the rows finished so far.

Cache: a finished run (pass, fail or error: deterministic outcomes) is stored
under :func:`variant_hash`, the SHA-256 of the variant's merged scenario
document, its overrides, the SHA-256 of each FMU file, the reference CSV and
the master's code a run executes, so a rerun or an extended sweep computes
only what is new. ``lost`` rows and exceptions of the master itself are not cached.
"""
import contextlib
import hashlib
import json
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from gimbal_common.errors import GimbalCosimError

from .worker import interrupt_guard, run_variant

#: Bumped when a cached row would no longer mean the same thing.
CACHE_VERSION = 1
#: How often a variant may lose its worker before it is given up (``lost``).
ALLOWED_FAILURES = 2
#: Statuses of a finished co-simulation: cached, counted as done.
FINISHED = ("pass", "fail", "error")

_master_digest = None


def master_modules(entry: str = "runner") -> list:
    """The master's modules a run executes: ``entry`` and every module of the
    ``gimbal_cosim`` package it imports, directly or not (relative and absolute
    imports, also those inside functions), found by parsing the sources (so the
    answer does not depend on what this process imported).

    Returns
    -------
    list of str
        Dotted module names relative to the package (``"master.execution"``;
        a package's ``__init__`` as the package's name).
    """
    import ast

    root = Path(__file__).resolve().parents[1]

    def source(parts):
        path = root.joinpath(*parts)
        if path.is_dir() and (path / "__init__.py").is_file():
            return path / "__init__.py"
        path = path.with_suffix(".py")
        return path if path.is_file() else None

    seen, todo = set(), [tuple(entry.split("."))]
    while todo:
        parts = todo.pop()
        path = source(parts)
        if not parts or parts in seen or path is None:
            continue
        seen.add(parts)
        package = parts if path.name == "__init__.py" else parts[:-1]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                module = tuple(node.module.split(".")) if node.module else ()
                if node.level:
                    target = package[:len(package) - (node.level - 1)] + module
                elif module[:1] == (root.name,):
                    target = module[1:]
                else:
                    continue
                todo += [target[:k] for k in range(1, len(target) + 1)]  # the packages run their __init__
                todo += [target + (a.name,) for a in node.names]  # a submodule imported by name
            elif isinstance(node, ast.Import):
                for a in node.names:
                    parts = tuple(a.name.split("."))
                    if parts[0] == root.name:
                        todo += [parts[1:k] for k in range(2, len(parts) + 1)]
    return sorted(".".join(p) for p in seen if p)


def master_digest() -> str:
    """SHA-256 over the sources of :func:`master_modules`.

    A cached metric is valid only for the code that computed it: the master's
    stepping, recording, metrics and derived signals. Modules a run does not
    execute (the report generators, SSP export, this sweep machinery) do not
    count, so editing them keeps the cache.
    """
    global _master_digest
    if _master_digest is None:
        h = hashlib.sha256()
        root = Path(__file__).resolve().parents[1]
        for name in master_modules():
            path = root.joinpath(*name.split("."))
            path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
            h.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
        _master_digest = h.hexdigest()
    return _master_digest


def variant_hash(variant) -> str:
    """Cache key of a variant (after :func:`gimbal_cosim.sweeps.spec.load_sweep` has resolved it).

    ``description`` and ``plots`` are left out of the scenario document: they do
    not change a result.

    Returns
    -------
    str
        Hex SHA-256 of the JSON of the merged document (overrides in it), the
        override values, the FMUs' and the reference's checksums and :func:`master_digest`.
    """
    doc = {k: v for k, v in variant.data.items() if k not in ("description", "plots")}
    payload = {"version": CACHE_VERSION, "scenario": doc, "overrides": variant.values,
               "fmus": variant.fmus, "reference": variant.reference, "master": master_digest()}
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


class ResultCache:
    """Finished rows as JSON files ``DIR/ab/abcdef....json`` keyed by the variant hash."""

    def __init__(self, directory: Path):
        self.dir = Path(directory)

    def _path(self, key: str) -> Path:
        return self.dir / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict | None:
        """The row stored under ``key``, or None."""
        p = self._path(key)
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError):
            return None

    def put(self, key: str, row: dict) -> None:
        """Store ``row`` under ``key`` (atomically)."""
        p = self._path(key)
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(row, sort_keys=True))  # inf / nan as JSON's Infinity / NaN
        os.replace(tmp, p)  # atomic: a reader sees the old file or the new one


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

    def __enter__(self):
        return self

    def _start(self):
        """Connect to the cluster, or start the local one: only when there is work (not for a cached rerun)."""
        if self.sequential or self.client is not None:
            return
        import dask
        from dask.distributed import Client, LocalCluster

        # Dask's INFO lines (scheduler and nannies starting) would bury the progress bar
        logging.getLogger("distributed").setLevel(logging.WARNING)
        if self.scheduler:
            self.client = Client(self.scheduler, timeout="30s")
        else:
            n = self.workers or os.cpu_count() or 1
            # one task per worker at a time: a variant is long, and a worker that dies then
            # takes only its own variant with it (every task assigned to a dead worker counts a failure)
            with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                                  "distributed.scheduler.worker-saturation": 1.0}):
                self.cluster = LocalCluster(n_workers=n, processes=True, threads_per_worker=1,
                                            dashboard_address=":0",  # no fixed port to collide on
                                            env={"DASK_LOGGING__DISTRIBUTED": "error"})  # workers' logs
            self.client = Client(self.cluster)
            self.client.register_plugin(interrupt_guard())  # Ctrl-C is the client's to handle

    def __exit__(self, *exc):
        for thing in (self.client, self.cluster):
            if thing is not None:
                with contextlib.suppress(Exception):  # shutting down after Ctrl-C may race the workers
                    thing.close()
        self.client = self.cluster = None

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

    def run(self, tasks: list):
        """Yield ``(task, row)`` as each task finishes (in completion order)."""
        if not tasks:
            return
        self._start()
        if self.client is None:
            for task in tasks:
                row = run_variant(task)
                if row["status"] == "interrupted":  # Ctrl-C inside the co-simulation
                    raise KeyboardInterrupt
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


def executor(workers: int | None = None, scheduler: str | None = None, sequential: bool = False) -> "Executor":
    """An :class:`Executor` (a context manager)."""
    return Executor(workers, scheduler, sequential)


# ------------------------------------------------------------------ a sweep
def variant_task(sweep, variant, fmu_dir=None) -> dict:
    """What a worker is given for a variant: hash, base scenario path, overrides, FMU directory.

    The overrides are a picklable :class:`~gimbal_cosim.scenario.overrides.Overrides`;
    the worker must see the base scenario's files and the FMUs (a shared file
    system for a cluster of several machines).
    """
    return {"hash": variant.hash, "scenario": str(sweep.scenario), "overrides": variant.overrides,
            "fmu_dir": str(fmu_dir) if fmu_dir else None}


@dataclass
class SweepResult:
    """Rows by variant index, and how the run went."""

    rows: dict
    computed: int = 0
    cached: int = 0
    interrupted: bool = False
    wall_time: float = 0.0
    executor: str = ""
    workers: int = 1
    statuses: dict = field(default_factory=dict)

    def count(self, *statuses: str) -> int:
        """Rows with one of ``statuses``."""
        return sum(1 for r in self.rows.values() if r["status"] in statuses)


def run_sweep(sweep, out, executor_: Executor, cache=None, fmu_dir=None, progress: bool = True,
              on_row=None) -> SweepResult:
    """Run the variants of ``sweep`` not in the cache; write the results into ``out``.

    Rows are appended to ``out/results.csv`` as they finish, so Ctrl-C (or a
    crash of this process) keeps them; at the end the file is rewritten in
    variant order with results.md, summary.csv, plot.png and sweep.json.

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

    Returns
    -------
    SweepResult
    """
    from tqdm import tqdm

    from . import output as sweep_output

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    store = ResultCache(cache) if cache is not None else None
    by_hash = {}
    for v in sweep.variants:
        by_hash.setdefault(v.hash, []).append(v)
    result = SweepResult({})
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
    finished = executor_.run(todo)
    try:
        for task, row in finished:
            vs = by_hash[task["hash"]]
            if store is not None and row["status"] in FINISHED and not row.get("uncacheable"):
                store.put(task["hash"], row)
            for v in vs:
                result.rows[v.index] = dict(row, cached=False)
                writer.write(v, result.rows[v.index])
                if on_row is not None:
                    on_row(v, result.rows[v.index])
            result.computed += len(vs)
            bar.update(len(vs))
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        finished.close()  # cancels the variants not finished
        bar.close()
        writer.close()
        result.wall_time = time.perf_counter() - t0
    result.executor, result.workers = executor_.name, executor_.n_workers
    result.statuses = {s: result.count(s) for s in ("pass", "fail", "error", "lost")}
    sweep_output.write_all(out, sweep, result)
    return result
