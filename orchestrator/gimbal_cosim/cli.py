"""The ``gimbal-cosim`` command line: every subcommand's parser, and the commands.

Each command imports what it needs when it runs (OpenCV, Dask, matplotlib and
the master are heavy), so ``gimbal-cosim --help`` starts at once.
"""
import argparse
import logging
import math
import shlex
import sys
from pathlib import Path

from gimbal_common.errors import GimbalCosimError

from . import REPO_ROOT

log = logging.getLogger("gimbal_cosim")

DOCS = REPO_ROOT / "docs"
FMU_DIR = REPO_ROOT / "fmus"
SWEEP_CACHE = REPO_ROOT / "results/sweeps/cache"


def _setup_logging(quiet):
    """Warnings and errors on stderr (errors only when ``quiet``).

    The master takes every FMU's messages through the FMI logger and quotes an
    FMU's error in the failure it causes, so the stderr copy our Python FMUs
    make of a failure for hosts that drop log messages (gimbal_common.fmu_slave,
    the same logger in an FMU loaded here) is turned off.
    """
    logging.basicConfig(level=logging.ERROR if quiet else logging.WARNING, format="%(levelname)s %(message)s")
    logging.getLogger("gimbal_common.fmu_slave").setLevel(logging.CRITICAL + 1)


def _fmt(x):
    return "-" if x is None else f"{x:.6g}"


def print_table(name, outcome, stream=sys.stdout):
    """The judged expectations of a run as a table: metric, bounds, value, unit, verdict."""
    rows = [(c.label, _fmt(c.min), _fmt(c.max), _fmt(c.value), c.unit, "pass" if c.passed else "FAIL", c.detail)
            for c in outcome.checks]
    head = ("metric", "min", "max", "value", "unit", "", "")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(6)]
    print(f"== {name}: run {outcome.result.status}", file=stream)
    if not outcome.result.ok:
        print(f"   {outcome.result.message}", file=stream)
    print("   " + "  ".join(str(h).ljust(w) for h, w in zip(head, widths)), file=stream)
    for r in rows:
        line = "   " + "  ".join(str(c).ljust(w) for c, w in zip(r[:6], widths))
        print(line + (f"  {r[6]}" if r[6] else ""), file=stream)


# ------------------------------------------------------------ exit statuses
#: Every command's exit status (README.md, "Exit statuses"): a run that completed and
#: met every expectation; one whose expectations were not all met; bad input (the
#: scenario, sweep, command line or output location: nothing ran); a run that failed
#: (an FMU error, a NaN, a worker that died or hung: the results so far are written);
#: interrupted by Ctrl-C. A run ended by another signal exits with 128 + its number
#: (129 SIGHUP, 143 SIGTERM), as a shell reports it.
EXIT_OK, EXIT_EXPECTATIONS, EXIT_BAD_INPUT, EXIT_RUN_FAILED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def run_exit_status(result, passed=True) -> int:
    """The exit status of one run's ``RunResult`` (and whether its expectations passed)."""
    if result.status == "interrupted":
        sig = getattr(result, "signal", None)
        return 128 + int(sig) if sig else EXIT_INTERRUPTED
    if result.status != "completed":
        return EXIT_RUN_FAILED
    return EXIT_OK if passed else EXIT_EXPECTATIONS


def _worst(statuses) -> int:
    """The most severe of several exit statuses: interrupted, failed, bad input, expectations, ok."""
    rank = {EXIT_OK: 0, EXIT_EXPECTATIONS: 1, EXIT_BAD_INPUT: 2, EXIT_RUN_FAILED: 3}
    statuses = list(statuses)
    signals = [s for s in statuses if s >= 128]
    if signals:
        return signals[0]
    return max(statuses, key=lambda s: rank.get(s, 4), default=EXIT_OK)


def _signals_end_it(command):
    """Run ``command(args)`` with SIGINT, SIGTERM and SIGHUP ending it as Ctrl-C does, also
    while it loads or writes (:func:`gimbal_cosim.master.signals.interrupts`)."""
    def wrapped(args):
        from .master import signals

        with signals.interrupts():
            return command(args)
    wrapped.__name__, wrapped.__doc__ = command.__name__, command.__doc__
    return wrapped


# ------------------------------------------------------------ run, check
@_signals_end_it
def cmd_run(args):
    from .runner import run_scenario

    _setup_logging(args.quiet)
    outcome = run_scenario(args.scenario, out_dir=args.out, quiet=args.quiet, command=args.command_line,
                           real_time=args.real_time, overrides=_accuracy_overrides(args))
    res = outcome.result
    out = Path(args.out)
    if not args.quiet or not res.ok:
        wrote = [str(out / "results.csv"), "metrics.json", "run.json", "plots", "report.html"] + _instance_files(out)
        paced = ""
        if res.real_time is not None:
            rt = res.real_time
            paced = (f"; paced at x{rt['factor']:g}: {rt['checkpoints']} checkpoints, {rt['overruns']} overruns"
                     f" (worst {1e3 * rt['worst_lateness_s']:.1f} ms late)")
        print(f"{Path(args.scenario).name}: {res.status}, {res.simulated_time:.3f} s simulated in "
              f"{res.wall_time:.2f} s (real-time factor {res.real_time_factor:.1f}{paced}); wrote "
              f"{', '.join(wrote[:-1])} and {wrote[-1]}", file=sys.stderr)
    if not res.ok:
        print(f"gimbal-cosim: run {res.status}: {res.message}", file=sys.stderr)
        return run_exit_status(res)
    failed = [c for c in outcome.checks if not c.passed]
    if outcome.checks and not args.quiet:
        print_table(Path(args.scenario).name, outcome, stream=sys.stderr)
    if not args.quiet:
        print_accuracy(outcome, stream=sys.stderr)
    if failed:
        print(f"{len(failed)} expectation(s) not met (also in metrics.json)", file=sys.stderr)
    return run_exit_status(res, not failed)


def _accuracy_overrides(args):
    """``--error-estimate``: the scenario's error_estimate enabled and its bonds measured (docs/ACCURACY.md)."""
    if not getattr(args, "error_estimate", False):
        return None
    from .scenario.overrides import Overrides

    return Overrides.of({"error_estimate.enabled": True, "record.bonds": True}, "<command line>")


def print_accuracy(outcome, stream=sys.stdout):
    """The run's error estimate, bond residuals and macro steps, as far as it has them."""
    est = outcome.estimate
    if est is not None:
        if not est.ok:
            print(f"   error estimate: none ({est.message})", file=stream)
        else:
            print(f"   error estimate (steps halved, order {est.order:g}): metric +- uncertainty", file=stream)
            for c in outcome.checks:
                if c.label in est.metrics:
                    print(f"     {c.label} = {_fmt(c.value)} +- {_fmt(est.metrics[c.label][1])} {c.unit}", file=stream)
            from .runner import signal_units

            units = signal_units(outcome.system)
            print("   estimated coupling error per signal: max, rms", file=stream)
            for s, e in est.signals.items():
                unit = f" {units[s]}" if units.get(s) else ""
                print(f"     {s}: {_fmt(e.max)}, {_fmt(e.rms)}{unit}", file=stream)
    for name, b in outcome.bonds.items():
        print(f"   bond {name}: residual {_fmt(b['residual'])} J net, {_fmt(b['residual_abs'])} J in all "
              f"({_fmt(100 * b['relative'])} % of the {_fmt(b['exchanged'])} J exchanged), "
              f"{_fmt(b['max_step_residual'])} J at most in a step", file=stream)
    if outcome.steps:
        st = outcome.steps
        print(f"   macro steps: {st['steps']} (the smallest step would take {st.get('fixed_steps')}), "
              f"{_fmt(st.get('min_step'))} to {_fmt(st.get('max_step'))} s", file=stream)


def _instance_files(out):
    """The files the instances wrote (run.json's ``output_files``: a tracker's video), for the summary line."""
    import json

    try:
        entries = json.loads((out / "run.json").read_text()).get("output_files", [])
    except (OSError, ValueError):
        return []
    return [e["path"] + ("" if e.get("complete", True) else " (incomplete)") for e in entries if e.get("exists")]


@_signals_end_it
def cmd_check(args):
    from .runner import run_scenario, scenarios_with_expectations, update_reference

    _setup_logging(True)
    paths = [Path(p) for p in args.scenarios] or scenarios_with_expectations(REPO_ROOT / "scenarios")
    if args.update_reference:
        for p in paths:
            f = update_reference(p)
            print(f"{p.name}: " + (f"wrote {f}" if f else "no reference traces"))
        return 0
    statuses = []
    for p in paths:
        out = Path(args.out) / p.stem if args.out else None
        outcome = run_scenario(p, out_dir=out, quiet=args.quiet, plots=bool(args.out), command=args.command_line,
                               overrides=_accuracy_overrides(args))
        print_table(p.name, outcome)
        print_accuracy(outcome)
        statuses.append(run_exit_status(outcome.result, outcome.passed))
        if outcome.result.status == "interrupted":
            break
    failures = sum(s != EXIT_OK for s in statuses)
    print(f"{len(statuses) - failures} of {len(paths)} scenario(s) passed")
    return _worst(statuses)


# ------------------------------------------------------------ build, report, design
def cmd_build(args):
    from gimbal_build.discovery import build_all

    for f in build_all(args.dest, args.names or None, cross=("win64",) if args.win64 else ()):
        print(f)
    return 0


def cmd_report(args):
    if args.which == "blocks":
        from gimbal_build.blocks_md import report

        out = args.out or str(DOCS / "BLOCKS.md")
        report(out, args.fmu_dir)
    elif args.which == "stabilisation":
        from .stabilisation.report import report

        _setup_logging(args.quiet)
        out = args.out or str(DOCS / "STABILISATION-MEASURED.md")
        report(out, quick=args.quick, progress=_progress(args.quiet, unit="run"), fmu_dir=args.fmu_dir)
    else:
        from .thesis.report import report

        _setup_logging(args.quiet)
        out = args.out or str(DOCS / "THESIS-COMPARISON.md")
        report(out, quick=args.quick, progress=_progress(args.quiet, unit="run"))
    print(f"wrote {out}")
    return 0


def _progress(quiet, **options):
    """A tqdm bar factory on stderr (``progress(total=..., desc=...)``); bars that show nothing when ``quiet``."""
    from functools import partial

    from tqdm import tqdm

    return partial(tqdm, file=sys.stderr, disable=quiet, dynamic_ncols=True, **options)


def cmd_design(args):
    from gimbal_design.cli import DEFAULT_GAINS, DEFAULT_REPORT, run_command

    from .results.files import prepare_out_dir

    args.out = Path(args.out or DEFAULT_GAINS)
    args.report = Path(args.report or DEFAULT_REPORT)
    for path in (args.out, args.report):   # before the minutes of computing, not after
        if path.is_dir():
            raise GimbalCosimError(f"{path} is a directory; give the file to write")
        prepare_out_dir(path.parent)
    return run_command(args, progress=_progress(args.quiet, leave=False))


# ------------------------------------------------------------ info, --version
def cmd_info(args):
    """Print an FMU's model description: the model, its capabilities, every variable."""
    import json

    from gimbal_build.discovery import discover

    from .fmu_info import describe, locate, text

    blocks = [b.name for b in discover()]
    info = describe(locate(args.fmu, Path(args.fmu_dir), blocks))
    sys.stdout.write(json.dumps(info, indent=2) + "\n" if args.json else text(info))
    return 0


class _Version(argparse.Action):
    """``--version``: the package's version and those of the FMI libraries, read when asked."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from importlib.metadata import PackageNotFoundError, version

        def of(dist):
            try:
                return version(dist)
            except PackageNotFoundError:
                return "not installed"

        print(f"gimbal-cosim {of('gimbal-cosim')} (fmpy {of('fmpy')}, pythonfmu {of('pythonfmu')}, "
              f"Python {sys.version.split()[0]})")
        parser.exit()


# ------------------------------------------------------------ export-ssp
def cmd_export_ssp(args):
    from .interop.osp import (coupling_note, libcosim_scenario, osp_config_xml, write_libcosim_scenario,
                              write_osp_config)
    from .interop.ssp import export_ssp
    from .runner import load, substitute_out_dir

    system = load(args.scenario, fmu_dir=args.fmu_dir)
    substitute_out_dir(system, None)  # ${out}: no output directory in another tool ("" = none)
    if args.osp_dir:  # what libcosim cannot carry (an Enumeration) is reported before anything is written
        osp_config_xml(system)
        libcosim_scenario(system)
    out = Path(args.output)
    if out.is_dir():
        raise GimbalCosimError(f"export-ssp: {out} is a directory; give the .ssp file to write")
    out.parent.mkdir(parents=True, exist_ok=True)
    export_ssp(system, out, separate_ssv=args.ssv)
    written = [out]
    if args.osp_dir:
        d = Path(args.osp_dir)
        d.mkdir(parents=True, exist_ok=True)
        written.append(write_osp_config(system, d / "OspSystemStructure.xml"))
        written.append(write_libcosim_scenario(system, d / "scenario.json"))
    print("wrote " + ", ".join(str(p) for p in written), file=sys.stderr)
    note = coupling_note(system)
    if note:
        print(f"note: {note}", file=sys.stderr)
    return 0


# ------------------------------------------------------------ sweep
@_signals_end_it
def cmd_sweep(args):
    """Run sweep files, or (``--report``) the thesis sweeps and their report."""
    from .sweeps import output as sweep_output
    from .sweeps import run as sweep_run
    from .sweeps.spec import SweepError, load_sweep

    _setup_logging(True)
    if args.report is not None:
        from .thesis import sweeps as thesis_sweeps

        if args.sweeps:
            print("gimbal-cosim sweep: --report runs the thesis sweeps; give no sweep files with it", file=sys.stderr)
            return 2
        out = Path(args.report)
        try:
            text = thesis_sweeps.report(out, results=Path(args.out) if args.out else None, fmu_dir=args.fmu_dir,
                                        cache=None if args.no_cache else args.cache, workers=args.workers,
                                        scheduler=args.scheduler, sequential=args.sequential, quiet=args.quiet)
        except KeyboardInterrupt:
            print("gimbal-cosim sweep: interrupted; the finished rows are in the sweeps' results.csv and the "
                  "cache, a rerun computes the rest", file=sys.stderr)
            return EXIT_INTERRUPTED
        print(f"wrote {out} ({len(text.splitlines())} lines)")
        return 0
    if not args.sweeps:
        print("gimbal-cosim sweep: give sweep files, or --report", file=sys.stderr)
        return 2
    sweeps, problems = [], []
    for p in args.sweeps:  # check every file before running any
        try:
            sweeps.append(load_sweep(p, fmu_dir=args.fmu_dir, max_variants=args.max_variants))
        except SweepError as exc:
            problems += exc.problems
    if problems:
        raise SweepError(problems)
    status = 0
    with sweep_run.executor(workers=args.workers, scheduler=args.scheduler, sequential=args.sequential) as ex:
        for sw in sweeps:
            out = Path(args.out) / sw.path.stem if args.out and len(sweeps) > 1 else \
                Path(args.out) if args.out else REPO_ROOT / "results/sweeps" / sw.path.stem
            res = sweep_run.run_sweep(sw, out, ex, cache=None if args.no_cache else Path(args.cache),
                                      fmu_dir=args.fmu_dir, progress=not args.quiet, command=args.command_line)
            print(sweep_output.summary_line(sw, res, out), file=sys.stderr)
            if res.interrupted:
                sig = getattr(res, "signal", None)
                return 128 + int(sig) if sig else EXIT_INTERRUPTED
            status = max(status, EXIT_RUN_FAILED if res.count("error", "lost") else EXIT_OK)
    return status


# ------------------------------------------------------------ frequency-response
def band(text: str) -> tuple[float, float, int]:
    """``LO:HI:N``: ``N`` frequencies log-spaced from ``LO`` to ``HI`` Hz (argparse type)."""
    try:
        lo, hi, n = text.split(":")
        lo, hi, n = float(lo), float(hi), int(n)
        if not (0.0 < lo <= hi and n >= 1):
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"give LO:HI:N with 0 < LO <= HI (Hz) and N >= 1, got {text!r}") from None
    return lo, hi, n


def frequencies(text: str) -> list[float]:
    """Frequencies (Hz) given as ``LO:HI:N`` (:func:`band`, log-spaced) or ``f1,f2,...`` (argparse type)."""
    if ":" in text:
        import numpy as np

        return [float(f) for f in np.geomspace(*band(text))]
    try:
        values = sorted(float(f) for f in text.split(",") if f.strip())
        if not values or values[0] <= 0.0:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"give LO:HI:N or positive frequencies f1,f2,... in Hz, "
                                         f"got {text!r}") from None
    return values


@_signals_end_it
def cmd_frequency_response(args):
    """Measure the rate loops' frequency response; exit 1 if a linear case departs from its model."""
    from .frequency import LOOP_BAND
    from .frequency.measure import MeasurementError, measure
    from .frequency.report import MD_NAME, write_all
    from .results.files import prepare_out_dir

    _setup_logging(True)
    out = prepare_out_dir(args.out)
    axes = ("outer", "inner") if args.axis == "both" else (args.axis,)
    try:
        fr = measure(args.scenario, cases=args.cases, axes=axes, loop_band=args.loop_freqs or LOOP_BAND,
                     rejection_freqs=[] if args.no_rejection else args.rejection_freqs, seed=args.seed,
                     fmu_dir=args.fmu_dir, workers=args.workers, progress=_progress(args.quiet))
    except MeasurementError as exc:
        print(f"gimbal-cosim frequency-response: {exc}", file=sys.stderr)
        return EXIT_RUN_FAILED
    written = write_all(fr, out)
    if not args.quiet:
        sys.stdout.write((out / MD_NAME).read_text())
    print(f"wrote {', '.join(p.name for p in written)} into {out} ({len(fr.runs)} runs, {fr.wall_time:.1f} s)",
          file=sys.stderr)
    if not fr.passed:
        print("a linear case departs from the linearisation beyond the tolerance (frequency_response.md)",
              file=sys.stderr)
        return EXIT_EXPECTATIONS
    return EXIT_OK


# ------------------------------------------------------------ parsers
def _real_time_factor(text):
    try:
        value = float(text)
    except ValueError:
        value = None
    if value is None or not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a number > 0 (simulated seconds per second), got {text!r}")
    return value


def _add_run(sub):
    p = sub.add_parser("run", help="run a scenario: results.csv, metrics.json, run.json, plots")
    p.add_argument("scenario", help="scenario YAML file")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.add_argument("--real-time", nargs="?", const=1.0, default=None, type=_real_time_factor, metavar="FACTOR",
                   help="keep simulated time in step with the wall clock, FACTOR simulated seconds per "
                        "second (default 1); run.json's real_time reports the overruns")
    p.add_argument("--error-estimate", action="store_true",
                   help="also run with every communication step halved and estimate each signal's and "
                        "metric's coupling error; measure the power bonds (docs/ACCURACY.md)")
    p.set_defaults(func=cmd_run)
    c = sub.add_parser("check", help="run scenarios and judge their expect: blocks")
    c.add_argument("scenarios", nargs="*", help="scenario files (default: every scenarios/*.yaml with expect:)")
    c.add_argument("--out", help="also write each run's outputs into OUT/<scenario>/")
    c.add_argument("--update-reference", action="store_true",
                   help="rerun and rewrite the reference traces instead of checking them")
    c.add_argument("--quiet", action="store_true", help="no progress bar (the tables are printed)")
    c.add_argument("--error-estimate", action="store_true",
                   help="estimate each run's coupling error by step halving (docs/ACCURACY.md)")
    c.set_defaults(func=cmd_check)


def _add_build(sub):
    p = sub.add_parser("build", help="build the FMUs into fmus/ from the current sources")
    p.add_argument("--dest", default=str(FMU_DIR), help="output directory")
    p.add_argument("--win64", action="store_true",
                   help="build the native (C) FMUs only, each with a win64 DLL beside the host's library, "
                        "cross-compiled by zig (pip install -e '.[win64]'; docs/NATIVE.md)")
    p.add_argument("names", nargs="*", help="FMU names (default: all)")
    p.set_defaults(func=cmd_build)


def _add_report(sub):
    p = sub.add_parser("report", help="reports: `report thesis` reruns the thesis's tables "
                       "(docs/THESIS-COMPARISON.md); `report stabilisation` runs the thesis's and the designed "
                       "stabilisation side by side (docs/STABILISATION-MEASURED.md and its plots in docs/img/); "
                       "`report blocks` documents the FMU interfaces (docs/BLOCKS.md)")
    p.add_argument("which", choices=["thesis", "stabilisation", "blocks"], help="which report")
    p.add_argument("--out", default=None, help="Markdown file to write (default: the docs/ file; "
                   "stabilisation: its plots go into img/ beside it)")
    p.add_argument("--quick", action="store_true", help="thesis: one row per table; stabilisation: short runs, "
                   "few frequencies, the design's small grid (for tests)")
    p.add_argument("--fmu-dir", default=str(FMU_DIR), help="blocks, stabilisation: where the built FMUs are")
    p.add_argument("--quiet", action="store_true", help="thesis, stabilisation: no progress bar")
    p.set_defaults(func=cmd_report)


def _add_design(sub):
    p = sub.add_parser(
        "design", help="LQI design: trims, clustering, linearisation, gains file",
        description="Trim grid (thesis 2.8.3), K-means + Calinski-Harabasz, complex-step "
                    "Jacobians and gain-scheduled LQI (3.2); writes the gains file the "
                    "Controller FMU reads and a Markdown report.")
    p.add_argument("--out", type=Path, default=None,
                   help="gains file to write (default: controller_src/gains/default_gains.json)")
    p.add_argument("--report", type=Path, default=None,
                   help="Markdown report to write (default: docs/DESIGN-REPORT.md)")
    p.add_argument("--quick", action="store_true", help="coarse grid (2^8 disturbances x 5 x 5 angles), for tests")
    p.add_argument("--scaling", choices=("standardised", "raw"), default="standardised",
                   help="clustering feature scaling (both are swept and reported)")
    p.add_argument("--k", type=int, default=None, metavar="N",
                   help="clusters (subsystems) per model instead of the Calinski-Harabasz "
                        "choice; 1 gives one LTI controller per model")
    p.add_argument("--quiet", action="store_true", help="no progress bars or stage timings")
    p.set_defaults(func=cmd_design)


def cmd_design_stabilise(args):
    from gimbal_design import stabilise

    d = stabilise.design(stabilise.quick_grid() if args.quick else None)
    print(stabilise.summary(d), end="")
    return 0 if d.meets() else 1


def _add_design_stabilise(sub):
    p = sub.add_parser(
        "design-stabilise", help="the designed stabilisation modes' loop shaping: gains, margins, inertia sweep",
        description="Loop-shaping design of the controller's stabilise and point modes on the linearised "
                    "plant (docs/STABILISATION.md): the gains, their gain and phase margins at every trim "
                    "of the design grid and with the plant's inertias 20 %% off, as Markdown; exit status "
                    "1 when a requirement (6 dB, 45 deg) is not met.")
    p.add_argument("--quick", action="store_true", help="a small grid (2 x 3 angles), for tests")
    p.set_defaults(func=cmd_design_stabilise)


def _add_info(sub):
    p = sub.add_parser("info", help="an FMU's variables, capabilities and default experiment",
                       description="List every variable of an FMU (ours or another tool's) by causality, with "
                                   "its type, variability, start value, unit, range and description, after the "
                                   "model's name, description, generation tool, GUID, co-simulation "
                                   "capabilities and default experiment.")
    p.add_argument("fmu", help="an FMU (.fmu, extracted directory or modelDescription.xml), or a block's name "
                               "(GimbalPlant, Actuators, ...: FMU-DIR/<name>.fmu)")
    p.add_argument("--json", action="store_true", help="print the description as JSON")
    p.add_argument("--fmu-dir", default=str(FMU_DIR), help="where the blocks' FMUs are (default fmus/)")
    p.set_defaults(func=cmd_info)


def _add_export_ssp(sub):
    p = sub.add_parser("export-ssp", help="write a scenario as an SSP 1.0 archive (and libcosim's files)",
                       description="Write SCENARIO's system as an SSP 1.0 archive: SystemStructure.ssd "
                                   "(validated against the SSP 1.0 schema) and the FMUs in resources/.")
    p.add_argument("scenario", help="scenario YAML file")
    p.add_argument("-o", "--output", required=True, metavar="FILE.ssp", help="the archive to write")
    p.add_argument("--ssv", action="store_true",
                   help="parameter values in resources/<instance>.ssv files instead of inline")
    p.add_argument("--osp-dir", metavar="DIR",
                   help="also write DIR/OspSystemStructure.xml and DIR/scenario.json (libcosim's "
                        "scenario file with the events; it works with the .ssp too)")
    p.add_argument("--fmu-dir", metavar="DIR", help="take the FMUs from DIR instead of the scenario's paths")
    p.set_defaults(func=cmd_export_ssp)


def _add_sweep(sub):
    p = sub.add_parser(
        "sweep", help="run parameter sweeps / Monte Carlo of a scenario on Dask (docs/SWEEPS.md)",
        description="Run every variant of a sweep file (a whole co-simulation each) on a Dask "
                    "cluster; write results.csv, results.md, summary.csv and plot.png per sweep.")
    p.add_argument("sweeps", nargs="*", help="sweep YAML files (scenarios/sweeps/)")
    p.add_argument("--out", help="output directory (default results/sweeps/<sweep name>; with several "
                                 "sweeps or --report, one subdirectory per sweep)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes of the local Dask cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="use a running Dask cluster, e.g. tcp://10.0.0.5:8786 (`dask scheduler`, `dask worker`)")
    p.add_argument("--sequential", action="store_true", help="no Dask: run the variants one after another here")
    p.add_argument("--cache", default=str(SWEEP_CACHE), help="result cache directory (default results/sweeps/cache)")
    p.add_argument("--no-cache", action="store_true", help="compute every variant, read and write no cache")
    p.add_argument("--fmu-dir", default=None, help="take the FMUs from this directory instead of fmus/")
    p.add_argument("--report", nargs="?", const=str(DOCS / "SWEEPS.md"), default=None, metavar="FILE",
                   help="run the thesis sweeps (scenarios/sweeps/) and write the comparison (default docs/SWEEPS.md)")
    p.add_argument("--max-variants", type=positive_int, default=None, metavar="N",
                   help="allow up to N variants per sweep (default: the sweep file's max_variants, else 10000)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)


def _add_frequency_response(sub):
    from .frequency import CASE_NAMES, DEFAULT_SCENARIO, LOOP_BAND, REJECTION_BAND

    p = sub.add_parser(
        "frequency-response", help="rate-loop gain, margins, bandwidth and disturbance rejection per axis, "
                                   "measured through the co-simulation (docs/STABILISATION.md)",
        description="Measure each axis's rate loop through the co-simulation: a seeded multisine on the "
                    "motor command gives the loop gain, its margins, crossover and closed-loop bandwidth; "
                    "sinusoidal deck motion gives the rejection |LOS rate / base rate|. The linear cases "
                    "are cross-checked against the design pipeline's linearisation. The thesis's rate loops "
                    "(controller mode rate) or the designed ones (mode stabilise, checked against their "
                    "design's model without friction). Writes Bode plots, frequency_response.md, "
                    "frequency_response.json and report.html into OUT.")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO,
                   help="the closed loop to measure, controller in mode rate or stabilise (default scenarios/stabilise_rough_sea.yaml)")
    p.add_argument("--axis", choices=("outer", "inner", "both"), default="both", help="which axes (default both)")
    p.add_argument("--cases", nargs="+", choices=CASE_NAMES, default=list(CASE_NAMES),
                   help="rigid: no friction, ripple or noise; presliding: friction in its linear range; "
                        "as_built: the scenario's system (default: all three)")
    p.add_argument("--seed", type=int, default=1, help="seeds the multisine's phases and the gyro noise (default 1)")
    p.add_argument("--loop-freqs", type=band, default=None, metavar="LO:HI:N",
                   help=f"loop-gain multisine: N log-spaced frequencies from LO to HI Hz, on the grid of "
                        f"whole cycles in 1/LO s (default {LOOP_BAND[0]:g}:{LOOP_BAND[1]:g}:{LOOP_BAND[2]}; "
                        f"HI is capped at the Nyquist frequency)")
    p.add_argument("--rejection-freqs", type=frequencies, default=None, metavar="LO:HI:N|f1,f2,...",
                   help=f"deck-motion frequencies, Hz (default {REJECTION_BAND[0]:g}:{REJECTION_BAND[1]:g}:"
                        f"{REJECTION_BAND[2]})")
    p.add_argument("--no-rejection", action="store_true", help="measure the loop gain only")
    p.add_argument("--workers", type=positive_int, default=None, help="runs at once (default: one per core)")
    p.add_argument("--fmu-dir", default=None, help="take the FMUs from this directory instead of the scenario's paths")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table on stdout")
    p.set_defaults(func=cmd_frequency_response)


def positive_int(text: str) -> int:
    """An integer >= 1 (argparse type)."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return n


def make_parser():
    """The ``gimbal-cosim`` parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="gimbal-cosim", description="FMI 2.0 co-simulation of a stabilised "
                                     "two-axis camera gimbal: build the FMUs, inspect them, run and check "
                                     "scenarios, sweep, design, export, report.")
    parser.add_argument("--version", action=_Version, help="print the versions of gimbal-cosim, fmpy and pythonfmu")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_build, _add_run, _add_info, _add_design, _add_design_stabilise, _add_report, _add_export_ssp,
                _add_sweep, _add_frequency_response):
        add(sub)
    parser.set_defaults(command_line=None)   # main() sets it: run.json's and sweep.json's provenance
    return parser


def main(argv=None):
    """Run the command line; returns the exit status (2 for an error the user can fix)."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    args = make_parser().parse_args(argv)
    args.command_line = shlex.join(["gimbal-cosim", *argv])
    try:
        return args.func(args) or EXIT_OK
    except GimbalCosimError as exc:
        print(f"gimbal-cosim: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:   # outside a run (loading, writing): nothing half-done is kept
        from .master import signals

        signum = getattr(exc, "signum", None)
        print(f"gimbal-cosim: interrupted{' by ' + signals.signal_name(signum) if signum else ''}",
              file=sys.stderr)
        return signals.exit_status(signum)
    except OSError as exc:      # a file the command was told to read or write
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"gimbal-cosim: error:{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
