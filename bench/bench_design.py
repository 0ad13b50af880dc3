"""Benchmark of the control design pipeline on the full thesis grid (``make bench``).

Prints the wall time of each stage of ``gimbal-cosim design`` (trims,
residual check, Calinski-Harabasz sweep, final clustering, linearisation,
LQI design with step responses) and the total, for the 793,881 coupled and
2 x 72,171 decoupled trims. Nothing is written: the gains file and report
are the CLI's job. One run, ``time.perf_counter``; read as indicative.
"""
import sys

from gimbal_design import pipeline


def main(argv=None):
    quick = "--quick" in (argv if argv is not None else sys.argv[1:])
    result = pipeline.run(quick=quick)
    counts = ", ".join(f"{n} {m.n_trims} trims k={m.k}" for n, m in result.models.items())
    print(f"design pipeline ({'quick' if quick else 'thesis'} grid: {counts})")
    for stage, seconds in result.timings.items():
        print(f"  {stage:<30s} {seconds:8.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
