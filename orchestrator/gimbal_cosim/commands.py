"""The ``run`` and ``check`` subcommands of ``gimbal-cosim``."""
import logging
import sys
from pathlib import Path

from . import REPO_ROOT

log = logging.getLogger("gimbal_cosim")


def _setup_logging(quiet):
    logging.basicConfig(level=logging.ERROR if quiet else logging.WARNING,
                        format="%(levelname)s %(message)s")


def cmd_run(args):
    from .runner import run_scenario

    _setup_logging(args.quiet)
    outcome = run_scenario(args.scenario, out_dir=args.out, quiet=args.quiet)
    res = outcome.result
    out = Path(args.out)
    if not args.quiet or not res.ok:
        print(f"{Path(args.scenario).name}: {res.status}, {res.simulated_time:.3f} s simulated in "
              f"{res.wall_time:.2f} s (real-time factor {res.real_time_factor:.1f}); wrote "
              f"{out / 'results.csv'}, metrics.json, run.json and plots", file=sys.stderr)
    if not res.ok:
        print(f"gimbal-cosim: run {res.status}: {res.message}", file=sys.stderr)
        return 1
    failed = [c for c in outcome.checks if not c.passed]
    if outcome.checks and not args.quiet:
        print_table(Path(args.scenario).name, outcome, stream=sys.stderr)
    if failed and not args.quiet:
        print(f"{len(failed)} expectation(s) not met (also in metrics.json)", file=sys.stderr)
    return 0


def _fmt(x):
    if x is None:
        return "-"
    return f"{x:.6g}"


def print_table(name, outcome, stream=sys.stdout):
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


def scenarios_with_expectations(root=REPO_ROOT / "scenarios"):
    """Every scenario file under ``root`` (systems excluded) with an ``expect:`` block,
    its own or one it includes."""
    import yaml

    def has_expect(path, depth=0):
        try:
            doc = yaml.safe_load(Path(path).read_text()) or {}
        except (OSError, yaml.YAMLError):
            return True  # let the checker report the problem
        if not isinstance(doc, dict):
            return False
        if doc.get("expect"):
            return True
        inc = doc.get("include") or []
        inc = [inc] if isinstance(inc, str) else inc
        return depth < 8 and any(isinstance(i, str) and has_expect(Path(path).parent / i, depth + 1)
                                 for i in inc)

    return [p for p in sorted(Path(root).glob("*.yaml")) if has_expect(p)]


def cmd_check(args):
    from .runner import run_scenario, update_reference

    _setup_logging(True)
    paths = [Path(p) for p in args.scenarios] or scenarios_with_expectations()
    if args.update_reference:
        for p in paths:
            f = update_reference(p)
            print(f"{p.name}: " + (f"wrote {f}" if f else "no reference traces"))
        return 0
    failures = 0
    for p in paths:
        out = Path(args.out) / p.stem if args.out else None
        outcome = run_scenario(p, out_dir=out, quiet=True, plots=bool(args.out))
        print_table(p.name, outcome)
        failures += not outcome.passed
    print(f"{len(paths) - failures} of {len(paths)} scenario(s) passed")
    return 1 if failures else 0


def add_parsers(sub):
    p = sub.add_parser("run", help="run a scenario: results.csv, metrics.json, run.json, plots")
    p.add_argument("scenario", help="scenario YAML file")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=cmd_run)
    c = sub.add_parser("check", help="run scenarios and judge their expect: blocks")
    c.add_argument("scenarios", nargs="*", help="scenario files (default: every scenarios/*.yaml with expect:)")
    c.add_argument("--out", help="also write each run's outputs into OUT/<scenario>/")
    c.add_argument("--update-reference", action="store_true",
                   help="rerun and rewrite the reference traces instead of checking them")
    c.set_defaults(func=cmd_check)
