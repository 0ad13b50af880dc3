"""``gimbal-cosim design``: run the design pipeline, write the gains file and the report.

The command line (``gimbal_cosim.cli``) parses the arguments and calls
:func:`run_command`; the heavy imports (NumPy, SciPy, scikit-learn,
python-control) happen inside it.
"""
import os
import tempfile
from pathlib import Path

_CONTROLLER_SRC = Path(__file__).resolve().parents[1]
DEFAULT_GAINS = _CONTROLLER_SRC / "gains" / "default_gains.json"
DEFAULT_REPORT = _CONTROLLER_SRC.parent / "docs" / "DESIGN-REPORT.md"


def _check_writable(path, error):
    """Make ``path``'s directory and check a file can be written there, or raise ``error``."""
    if path.is_dir():
        raise error(f"{path} is a directory; give the file to write")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test-", dir=path.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise error(f"{path}: cannot be written ({exc.strerror or exc})") from None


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
    for path in (args.out, args.report):   # before the minutes of computing, not after
        _check_writable(Path(path), DesignError)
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
