"""Sweep throughput on Dask with 1 and 2 workers, and the scaling efficiency (``make bench``).

The sweep: the thesis's inner position step (scenarios/sweeps/base/
position_step_inner.yaml, 5 s simulated at 1 kHz, about 0.7 s of work) over
a grid of position-loop gains, every variant a whole co-simulation in a
worker (``gimbal_cosim.sweeps.run.run_sweep``, no cache). For each worker
count a LocalCluster (one single-threaded process per worker) is started and
warmed up (each worker imports the master and loads the FMUs once, as a long
sweep amortises it), then the grid is timed from the first submission to the
last row: throughput = variants per minute. Scaling efficiency = throughput
with 2 workers / (2 x throughput with 1 worker); target >= 0.85 on this
2-core machine. Best of ``REPEATS`` per worker count; the machine's other
load (printed, from /proc/loadavg) shows up in the figures.

    python bench/bench_sweep.py [--fmu-dir DIR] [--variants N] [--repeats R]
"""
import argparse
import os
import tempfile
from pathlib import Path

from gimbal_cosim import REPO_ROOT
from gimbal_cosim.sweeps.spec import load_sweep
from gimbal_cosim.sweeps.run import executor, run_sweep

BASE = REPO_ROOT / "scenarios/sweeps/base/position_step_inner.yaml"
TARGET = 0.85


def sweep_file(directory, name, n, first):
    """A sweep of ``n`` variants: inner position Kp from ``first`` in steps of 0.01 (all distinct)."""
    path = Path(directory) / f"{name}.yaml"
    values = ", ".join(f"{first + 0.01 * i:.2f}" for i in range(n))
    path.write_text(f"description: bench sweep {name}\nscenario: {BASE}\n"
                    f"grid:\n  controller.Kp_pos_inner: [{values}]\n")
    return path


def loadavg():
    try:
        return " / ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "?"


def throughput(workers, timed, warm, repeats, tmp):
    """Best variants per minute over ``repeats`` runs of the ``timed`` sweep; (best, per-variant mean s)."""
    best, per_variant = 0.0, []
    with executor(workers=workers) as ex:
        run_sweep(warm, Path(tmp) / f"warm{workers}", ex, cache=None, progress=False)
        for k in range(repeats):
            res = run_sweep(timed, Path(tmp) / f"run{workers}_{k}", ex, cache=None, progress=False)
            bad = [r for r in res.rows.values() if r["status"] not in ("pass", "fail")]
            if bad:
                raise SystemExit(f"bench sweep failed: {bad[0]['message']}")
            best = max(best, len(res.rows) / res.wall_time * 60.0)
            per_variant += [r["wall_time"] for r in res.rows.values()]
    return best, sum(per_variant) / len(per_variant)


def _model_work(n=20000):
    """CPU-bound reference work: the plain plant model stepped n times (no Dask, no FMU); seconds."""
    import time

    from gimbal_plant import PlantModel

    m = PlantModel()
    u = (1.0, 0.5) + (0.0,) * 9
    t0 = time.perf_counter()
    for k in range(n):
        m.step(k * 1e-3, 1e-3, u)
    return time.perf_counter() - t0


def machine_efficiency(repeats=3):
    """The machine's own two-process scaling: the same work alone and in two processes at once.

    ``time alone / time each when two run together`` (best of ``repeats``): the ceiling for
    any process-parallel sweep on this machine, whatever the scheduler.
    """
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        pool.map(_model_work, [300, 300])                      # start and warm both processes
        alone = min(pool.apply(_model_work) for _ in range(repeats))
        together = min(max(pool.map(_model_work, [20000, 20000])) for _ in range(repeats))
    return alone / together


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", default=None, help="FMU directory (default fmus/)")
    ap.add_argument("--variants", type=int, default=16, help="variants per timed sweep (default 16)")
    ap.add_argument("--repeats", type=int, default=2, help="timed sweeps per worker count (default 2)")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        timed = load_sweep(sweep_file(tmp, "timed", a.variants, 6.0), fmu_dir=a.fmu_dir)
        warm = load_sweep(sweep_file(tmp, "warm", 4, 9.0), fmu_dir=a.fmu_dir)
        print(f"sweep throughput: {a.variants} variants of {BASE.name} (5 s simulated each), "
              f"best of {a.repeats}; {os.cpu_count()} cores; load average before {loadavg()}")
        t1, v1 = throughput(1, timed, warm, a.repeats, tmp)
        print(f"  1 worker : {t1:6.1f} variants/min  (mean {v1:.2f} s per variant inside the worker)")
        t2, v2 = throughput(2, timed, warm, a.repeats, tmp)
        print(f"  2 workers: {t2:6.1f} variants/min  (mean {v2:.2f} s per variant inside a worker)")
        eff = t2 / (2.0 * t1)
        print(f"  scaling efficiency {eff:.2f} (target >= {TARGET}: {'met' if eff >= TARGET else 'NOT met'}); "
              f"load average after {loadavg()}")
        m = machine_efficiency()
        print(f"  the machine's own two-process efficiency on the same kind of work (plain model code, "
              f"no Dask): {m:.2f}; Dask reaches {eff / m:.2f} of it")


if __name__ == "__main__":
    main()
