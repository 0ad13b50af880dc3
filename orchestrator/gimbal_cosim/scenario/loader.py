"""Loading a scenario: its document, the overrides, and the structural checks.

A scenario is YAML (docs/SCENARIOS.md is the reference). It may ``include``
system files (the standard wiring) and override them; the merged document
(:mod:`gimbal_cosim.scenario.document`, read once per process) takes the
caller's in-memory :class:`~gimbal_cosim.scenario.overrides.Overrides` on top,
and each section is checked for unknown keys, wrong types and missing fields
by its parser (:mod:`gimbal_cosim.scenario.sections`); the checks against the
FMUs' model descriptions follow in :mod:`gimbal_cosim.scenario.system`. Every
problem is collected with its file, line and field, and all of them are raised
at once as a :class:`ScenarioError`.
"""
from pathlib import Path

from . import sections
from .document import read_document
from .fields import parse_connection, parse_signal
from .overrides import Overrides, apply
from .problems import Problems, ScenarioError
from .specs import Scenario


def load_scenario(path: str | Path, metric_arguments: dict | None = None, problems: Problems | None = None,
                  fmu_dir: str | Path | None = None, overrides: Overrides | None = None) -> Scenario:
    """Load, merge and structurally check a scenario file.

    Parameters
    ----------
    path : str or Path
        The scenario file; it and its includes are read once per process
        (again when one of them changes).
    metric_arguments : dict, optional
        ``{metric name: set of keyword names}`` accepted in ``expect.metrics``
        (from :func:`gimbal_cosim.results.metrics.describe`); unknown names are errors.
    problems : Problems, optional
        Collect the problems here instead of raising them, so that the
        checks against the FMUs can add theirs and all are reported at once.
    fmu_dir : Path, optional
        Take each FMU of that file name from this directory instead (tests
        run the scenarios on FMUs freshly built into a temporary directory).
    overrides : Overrides, optional
        Values set on top of the file's (a sweep variant's): each problem
        they cause is reported at the override's own place and label.

    Returns
    -------
    Scenario
        ``data`` is the merged document, the overrides in it.

    Raises
    ------
    ScenarioError
        With every problem found (unless ``problems`` is given).
    """
    path = Path(path).resolve()
    collect = problems is not None
    problems = problems if collect else Problems()
    if not path.is_file():
        problems.add((str(path), 0), "file", "no such scenario file")
        raise ScenarioError(problems.items)
    d = read_document(path, problems)
    if overrides:
        d = apply(d, overrides, problems, fmu_dir)
    description, start_time, stop_time = sections.parse_top(d, problems)
    instances = sections.parse_instances(d, problems, fmu_dir)
    connections = sections.parse_connections(d, problems)
    timing = sections.parse_algorithm(d, problems, instances, start_time, stop_time)
    events = sections.parse_events(d, problems, instances, start_time, stop_time, timing)
    interval, signals = sections.parse_record(d, problems, timing)
    derived = sections.parse_derived(d, problems)
    metrics, reference = sections.parse_expect(d, problems, metric_arguments)
    plots = sections.parse_plots(d, problems)
    if not collect:
        problems.raise_if_any()
    return Scenario(path, description, start_time, stop_time, instances, connections, timing.coupling,
                    timing.order, timing.base_step, events, interval, signals, metrics, reference, plots,
                    derived=derived, data=d)


__all__ = ["load_scenario", "parse_connection", "parse_signal"]
