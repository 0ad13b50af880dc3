"""``gimbal-cosim design``: run the design pipeline, write the gains file and the report.

Wire it in with ``gimbal_design.cli.add_parser(subparsers)``; the heavy
imports (NumPy, SciPy, scikit-learn, python-control) happen inside the command.
"""
from pathlib import Path

_CONTROLLER_SRC = Path(__file__).resolve().parents[1]
DEFAULT_GAINS = _CONTROLLER_SRC / "gains" / "default_gains.json"
DEFAULT_REPORT = _CONTROLLER_SRC.parent / "docs" / "DESIGN-REPORT.md"


def add_parser(subparsers):
    """Register the ``design`` subcommand on an ``argparse`` subparsers object."""
    p = subparsers.add_parser(
        "design", help="LQI design: trims, clustering, linearisation, gains file",
        description="Trim grid (thesis 2.8.3), K-means + Calinski-Harabasz, complex-step "
                    "Jacobians and gain-scheduled LQI (3.2); writes the gains file the "
                    "Controller FMU reads and a Markdown report.")
    p.add_argument("--out", type=Path, default=DEFAULT_GAINS,
                   help=f"gains file to write (default: {DEFAULT_GAINS})")
    p.add_argument("--report", type=Path, default=DEFAULT_REPORT,
                   help=f"Markdown report to write (default: {DEFAULT_REPORT})")
    p.add_argument("--quick", action="store_true",
                   help="coarse grid (2^8 disturbances x 5 x 5 angles), for tests")
    p.add_argument("--scaling", choices=("standardised", "raw"), default="standardised",
                   help="clustering feature scaling (both are swept and reported)")
    p.add_argument("--k", type=int, default=None, metavar="N",
                   help="clusters (subsystems) per model instead of the Calinski-Harabasz "
                        "choice; 1 gives one LTI controller per model")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run_command)
    return p


def run_command(args):
    """Run the pipeline for parsed ``args``; returns 0."""
    from . import pipeline, report
    from .gains import write

    log = None if args.quiet else (lambda s: print(f"design: {s}", flush=True))
    from .errors import DesignError

    if args.k is not None and args.k < 1:
        raise DesignError(f"--k must be >= 1, got {args.k}")
    result = pipeline.run(quick=args.quick, scaling=args.scaling, k=args.k, log=log)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write(result.doc, args.out)
    args.report.parent.mkdir(parents=True, exist_ok=True)
    report.write(result, args.report)
    if log:
        ks = ", ".join(f"{n} k={m.k}" for n, m in result.models.items())
        log(f"{ks}; total {result.timings['total']:.1f} s")
        log(f"wrote {args.out} and {args.report}")
    return 0
