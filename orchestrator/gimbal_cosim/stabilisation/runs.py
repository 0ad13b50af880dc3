"""The runs behind ``gimbal-cosim report stabilisation``: the thesis's controller and the designed one
on the same scenarios and seeds.

* **Rough sea**: scenarios/stabilise_rough_sea.yaml (the thesis's rate loops, mode ``rate``) and
  scenarios/stabilise_designed.yaml (the designed loops, mode ``stabilise``) as they stand.
* **Isolating runs** and **robustness**: every variant of scenarios/sweeps/stabilise_causes.yaml
  and scenarios/sweeps/stabilise_robustness.yaml.
* **Tracking**: scenarios/track_plane.yaml (cascade PI) and scenarios/track_plane_designed.yaml
  (mode ``point``), without the video.
* **Frequency response** (:mod:`gimbal_cosim.frequency`): both controllers as built, the
  designed one also without friction (checked against its design model) and in friction's
  linear range (its rejection free of noise and sliding).
* **Design**: the margins of :func:`gimbal_design.stabilise.design` over its grid.

Every run's figures are computed here from what it recorded, by the metric functions the
scenarios' expectations use, over the same windows (:data:`SEA_METRICS`, :data:`TRACK_METRICS`):
every row is the same measure whatever the scenario's expectation list. The expectations are
not judged (a quick run is shorter than they assume).
"""
from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gimbal_common.errors import GimbalCosimError

from .. import REPO_ROOT

SEA = {"thesis": REPO_ROOT / "scenarios/stabilise_rough_sea.yaml",
       "designed": REPO_ROOT / "scenarios/stabilise_designed.yaml"}
TRACK = {"thesis": REPO_ROOT / "scenarios/track_plane.yaml",
         "designed": REPO_ROOT / "scenarios/track_plane_designed.yaml"}
CAUSES = REPO_ROOT / "scenarios/sweeps/stabilise_causes.yaml"
ROBUSTNESS = REPO_ROOT / "scenarios/sweeps/stabilise_robustness.yaml"

#: The rough sea's figures: (metric, signal, t_from s), as stabilise_designed.yaml's expectations.
SEA_METRICS = tuple((m, f"derived.los_{d}", 2.0) for m in ("jitter_rms", "jitter_peak", "drift")
                    for d in ("right", "up"))
#: The tracking demo's, as track_plane.yaml's.
TRACK_METRICS = (("rms", "derived.pointing_error", 4.0), ("peak", "derived.pointing_error", 4.0),
                 ("rms", "tracker.pixel_err", 4.0), ("rms", "derived.estimate_error", 1.0))
#: What the plots draw of a run, recorded every :data:`SERIES_INTERVAL_S`.
SEA_SERIES = ("derived.los_right", "derived.los_up")
TRACK_SERIES = ("derived.pointing_error",)
SERIES_INTERVAL_S = 0.01
#: The run lengths of ``--quick`` (s): long enough for every metric's window.
QUICK_STOP = {"sea": 4.0, "track": 5.0}


class StabilisationRunError(GimbalCosimError):
    """A run of the comparison failed (every failure named)."""


@dataclass(frozen=True)
class Task:
    """One time-domain run: a scenario with overrides, its figures and series (picklable)."""

    group: str               # "sea", "causes", "robustness", "track"
    label: str
    scenario: str
    values: dict             # the run's overrides
    kind: str                # "sea" or "track": which metrics and series
    where: str               # the file the overrides come from, for messages
    variant: dict = field(default_factory=dict)   # a sweep variant's own values (without --quick's)
    fmu_dir: str | None = None                       # take the FMUs from there


@dataclass
class Comparison:
    """Everything ``report stabilisation`` measured.

    Attributes
    ----------
    runs : dict
        ``{group: [row]}``, a row per :class:`Task` in its order: ``label``, ``values`` (a sweep
        variant's own), ``metrics`` (``{(metric, signal): value}``), ``series`` (``{"time": ..., signal: ...}``).
    frequency : dict
        ``{"thesis": FrequencyResponse, "designed": FrequencyResponse}``.
    design : gimbal_design.stabilise.Design
    quick : bool
    wall_time_s : float
    """

    runs: dict
    frequency: dict
    design: object
    quick: bool
    wall_time_s: float = 0.0


def _sweep_tasks(group: str, path: Path, quick: bool, fmu_dir: str | None) -> list[Task]:
    from ..sweeps.spec import load_sweep

    sweep = load_sweep(path, fmu_dir)
    out = []
    for v in sweep.variants:
        values = dict(v.values)
        out.append(Task(group, ", ".join(f"{k}: {x:g}" if isinstance(x, float) else f"{k}: {x}"
                                         for k, x in values.items()), str(sweep.scenario),
                        _quick(values, "sea", quick), "sea", str(path), values, fmu_dir))
    return out


def _quick(values: dict, kind: str, quick: bool) -> dict:
    return {**values, "stop_time": QUICK_STOP[kind]} if quick else values


def tasks(quick: bool = False, fmu_dir: str | Path | None = None) -> list[Task]:
    """The time-domain runs, in report order."""
    fmu_dir = None if fmu_dir is None else str(fmu_dir)
    out = [Task("sea", who, str(path), _quick({}, "sea", quick), "sea", str(path), {}, fmu_dir)
           for who, path in SEA.items()]
    out += _sweep_tasks("causes", CAUSES, quick, fmu_dir)
    out += _sweep_tasks("robustness", ROBUSTNESS, quick, fmu_dir)
    out += [Task("track", who, str(path), _quick({}, "track", quick), "track", str(path), {}, fmu_dir)
            for who, path in TRACK.items()]
    return out


def execute(task: Task) -> dict:
    """Run ``task`` (in a worker or here): its figures and series, or its status and message."""
    from ..results import metrics
    from ..runner import run_scenario
    from ..scenario.overrides import Overrides

    values = {**task.values, "expect": {}, "plots": []}
    outcome = run_scenario(task.scenario, plots=False, separate_processes=False, fmu_dir=task.fmu_dir,
                           overrides=Overrides.of(values, file=task.where))
    row = {"group": task.group, "label": task.label, "values": task.variant, "status": outcome.result.status,
           "message": outcome.result.message}
    if not outcome.result.ok:
        return row
    col = {n: i for i, n in enumerate(outcome.names)}
    t = outcome.data[:, 0]
    specs = SEA_METRICS if task.kind == "sea" else TRACK_METRICS
    row["metrics"] = {(m, s): float(metrics.compute(m, t, outcome.data[:, col[s]], t_from=t_from))
                      for m, s, t_from in specs}
    every = max(1, int(round(SERIES_INTERVAL_S / float(np.median(np.diff(t))))))
    row["series"] = {"time": t[::every].copy(),
                     **{s: outcome.data[::every, col[s]].copy()
                        for s in (SEA_SERIES if task.kind == "sea" else TRACK_SERIES)}}
    return row


def frequency(quick: bool = False, workers: int | None = None, progress: Callable | None = None,
              fmu_dir: str | Path | None = None) -> dict:
    """Both controllers' frequency responses: as built; the designed one also without friction and in
    friction's pre-sliding range."""
    from ..frequency import LOOP_BAND
    from ..frequency.measure import measure

    band = (1.0, 500.0, 10) if quick else LOOP_BAND
    freqs = [0.1, 1.0] if quick else None
    fmu_dir = None if fmu_dir is None else Path(fmu_dir)
    return {"thesis": measure(SEA["thesis"], cases=["as_built"], loop_band=band, rejection_freqs=freqs,
                              workers=workers, progress=progress, fmu_dir=fmu_dir),
            "designed": measure(SEA["designed"], cases=["rigid", "presliding", "as_built"], loop_band=band,
                                rejection_freqs=freqs, workers=workers, progress=progress, fmu_dir=fmu_dir)}


def compare(quick: bool = False, workers: int | None = None, progress: Callable | None = None,
            fmu_dir: str | Path | None = None) -> Comparison:
    """Run everything (module docstring).

    Parameters
    ----------
    quick : bool
        Short runs (:data:`QUICK_STOP`), few frequencies and the design's small grid: for tests.
    workers : int, optional
        Runs at once (default one per core).
    progress : callable, optional
        ``progress(total=n, desc=...)`` -> a bar (tqdm).
    fmu_dir : Path, optional
        Take the FMUs from there.

    Raises
    ------
    StabilisationRunError
        A run failed (every failure named).
    """
    import time

    from gimbal_design import stabilise

    from ..frequency.measure import run_all

    t0 = time.perf_counter()
    todo = tasks(quick, fmu_dir)
    workers = max(1, min(workers or os.cpu_count() or 1, len(todo)))
    bar = progress(total=len(todo), desc="stabilisation runs", unit="run") if progress else None
    try:
        rows = run_all(todo, workers, on_done=(lambda _row: bar.update()) if bar else None, function=execute)
    finally:
        if bar:
            bar.close()
    failed = [f"{r['group']} '{r['label']}': {r['status']}: {r['message']}" for r in rows if "metrics" not in r]
    if failed:
        raise StabilisationRunError(f"{len(failed)} of {len(rows)} runs failed: " + "; ".join(failed))
    grouped = {}
    for row in rows:
        grouped.setdefault(row["group"], []).append(row)
    fr = frequency(quick, workers, progress, fmu_dir)
    design = stabilise.design(stabilise.quick_grid() if quick else None)
    return Comparison(grouped, fr, design, quick, time.perf_counter() - t0)


def robustness_factors(values: dict) -> tuple[float, float]:
    """``(inertia factor, friction factor)`` of a robustness variant: its first plant inertia and its
    first actuator friction value over their defaults (1 where it sets none)."""
    from gimbal_actuators.params import DEFAULTS as actuator_defaults
    from gimbal_plant import params as plant_params

    plant = plant_params.validate()
    inertia = next((v / plant[k.split(".", 1)[1]] for k, v in values.items()
                    if k.startswith("plant.I") and plant[k.split(".", 1)[1]] != 0.0), 1.0)
    friction = next((v / actuator_defaults[k.split(".", 1)[1]] for k, v in values.items()
                     if k.startswith("actuators.") and actuator_defaults[k.split(".", 1)[1]] != 0.0), 1.0)
    return round(inertia, 6), round(friction, 6)


__all__ = ["SEA", "TRACK", "CAUSES", "ROBUSTNESS", "SEA_METRICS", "TRACK_METRICS", "SEA_SERIES", "TRACK_SERIES",
           "SERIES_INTERVAL_S", "QUICK_STOP", "StabilisationRunError", "Task", "Comparison", "tasks", "execute",
           "frequency", "compare", "robustness_factors"]
