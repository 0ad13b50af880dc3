"""``gimbal-cosim design``: run the design pipeline, write the gains file and the report.

The command line (``gimbal_cosim.cli``) parses the arguments and calls
:func:`run_command`; the heavy imports (NumPy, SciPy, scikit-learn,
python-control) happen inside it.
"""
from pathlib import Path

_CONTROLLER_SRC = Path(__file__).resolve().parents[1]
DEFAULT_GAINS = _CONTROLLER_SRC / "gains" / "default_gains.json"
DEFAULT_REPORT = _CONTROLLER_SRC.parent / "docs" / "DESIGN-REPORT.md"


def run_command(args, progress=None):
    """Run the pipeline for parsed ``args``; returns 0.

    ``progress``: the pipeline's progress-bar factory (:func:`gimbal_design.pipeline.run`),
    unused with ``--quiet``.
    """
    from . import pipeline, report
    from .gains import write

    log = None if args.quiet else (lambda s: print(f"design: {s}", flush=True))
    from .errors import DesignError

    if args.k is not None and args.k < 1:
        raise DesignError(f"--k must be >= 1, got {args.k}")
    result = pipeline.run(quick=args.quick, scaling=args.scaling, k=args.k, log=log,
                          progress=None if args.quiet else progress)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write(result.doc, args.out)
    args.report.parent.mkdir(parents=True, exist_ok=True)
    report.write(result, args.report)
    if log:
        ks = ", ".join(f"{n} k={m.k}" for n, m in result.models.items())
        log(f"{ks}; total {result.timings['total']:.1f} s")
        log(f"wrote {args.out} and {args.report}")
    return 0
