"""Running the measurement: the cases' systems and models, the runs (in parallel), the estimates and the cross-check.

Every run is the base scenario (by default the stabilisation scenario, rate
mode: the thesis's rate loops; or a scenario in mode ``stabilise``: the
designed ones) loaded with its case's and its own overrides
(:class:`gimbal_cosim.scenario.overrides.Overrides`), its controller the
native twin ControllerC.fmu when the scenario's is Controller.fmu (the same
results bit for bit, docs/NATIVE.md, in less time), run by
:func:`gimbal_cosim.runner.run_system` with a
:class:`gimbal_cosim.master.manipulators.SignalInjector` adding the trim and
the excitation to the motor commands. A worker process runs one at a time
and sends back only the phasors (:mod:`.estimate`) of what it recorded.

The loop gain is ``L = -U_c / U`` of the controller's command ``u_c`` (the
recorded output) and the actuators' input ``u = u_c + trim + d``; the
rejection is the LOS deviation's phasor over the base angle's (equal to the
ratio of their rates). A linear case the model describes (:attr:`Setup.checked`:
in rate mode every linear case, in mode ``stabilise`` the one without friction, whose design
model has no bristles) is judged against the sampled linearisation point by point: within
:data:`GAIN_TOL_DB` and :data:`PHASE_TOL_DEG`, and its margins and bandwidth
against the model's evaluated at the same points (the interpolation then is
the same for both).
"""
from __future__ import annotations

import math
import os
import signal
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gimbal_common.errors import GimbalCosimError

from . import DEFAULT_SCENARIO, LOOP_BAND, REJECTION_BAND
from . import model as lm
from .estimate import log_frequencies, phasors, ratio
from .margins import Margins, margins
from .plan import CASES, Case, Run, loop_frequencies, loop_run, rejection_runs

#: Agreement of a linear case with the sampled linearisation, per frequency.
GAIN_TOL_DB = 0.1
PHASE_TOL_DEG = 0.5
#: Agreement of the margins and bandwidth (relative for frequencies).
FREQ_TOL = 0.01
#: Points of the models' dense curves (plots, margins).
DENSE_POINTS = 1500
#: The instances and the Gauss-Seidel order the sampled model describes.
ORDER = ("environment", "actuators", "plant", "controller")
#: The controller modes measured: the thesis's rate loops and the designed ones.
MODES = ("rate", "stabilise")


class NotMeasurable(GimbalCosimError, ValueError):
    """The system, cases or axes asked for are not ones this measurement describes (bad input)."""


class MeasurementError(GimbalCosimError):
    """A run of the measurement failed (an FMU error, a NaN, a worker that died)."""


@dataclass(frozen=True)
class Setup:
    """One case's system, read from the loaded scenario, and its linear model.

    Attributes
    ----------
    case : Case
    overrides : dict
        The case's overrides with the controller and the recording made for the measurement.
    loop : gimbal_cosim.frequency.model.Loop
    step_s : float
    peak_torque_nm, coulomb_nm, presliding_rad, tau_s : dict
        Per axis: motor peak torque, friction's Coulomb level (bearing + motor), pre-sliding angle
        ``Tc / sigma0``, slowest time constant of the linear loop.
    mode : str
        The controller's mode (:data:`MODES`).
    checked : bool
        The case is linear and its model describes it: the measurement is judged against the model.
    rate_factor : dict
        Per base angle, the relative rate (per unit base rate, sign reversed) at which the gimbal's loop
        holds its gyros still on that motion: a deck-motion run starts there when the model does not
        give its steady state (:func:`gimbal_cosim.frequency.model.start_rate`).
    """

    case: Case
    overrides: dict
    loop: lm.Loop | lm.DesignedLoop
    step_s: float
    peak_torque_nm: dict
    coulomb_nm: dict
    presliding_rad: dict
    tau_s: dict
    mode: str = "rate"
    checked: bool = False
    rate_factor: dict = field(default_factory=lambda: {"yaw": 1.0, "pitch": 1.0, "roll": 0.0})

    @property
    def modelled(self) -> bool:
        """The model describes this case's loop gain (its curves are drawn and tabled)."""
        return self.checked or (self.case.name == "as_built" and lm.describes_friction(self.loop))


@dataclass
class Curve:
    """A measured response: frequencies (Hz), complex values, relative standard errors."""

    f_hz: np.ndarray
    values: np.ndarray
    rel_err: np.ndarray


@dataclass
class Check:
    """A linear case against the sampled model: the largest deviations and the verdict."""

    loop_gain_db: float
    loop_phase_deg: float
    rejection_gain_db: float | None
    rejection_phase_deg: float | None
    margins: dict
    passed: bool
    problems: list = field(default_factory=list)


@dataclass
class Rejection:
    """The rejection of one base angle's motion in one axis's LOS deviation: measured, and the sampled and
    continuous models (None where the model does not describe it)."""

    base: str
    curve: Curve
    model: np.ndarray | None = None
    continuous: np.ndarray | None = None


@dataclass
class AxisResult:
    """Everything measured and modelled for one case and axis; ``rejections`` per base angle
    (:data:`gimbal_cosim.frequency.model.REJECTION_BASES`), ``rejection*`` the axis's own base's."""

    case: str
    axis: str
    loop: Curve
    loop_model: np.ndarray
    loop_continuous: np.ndarray
    margins: Margins
    margins_model: Margins
    margins_continuous: Margins
    margins_model_on_grid: Margins
    rejections: dict = field(default_factory=dict)
    peak_friction: float = 0.0
    check: Check | None = None

    def _own(self) -> Rejection | None:
        return self.rejections.get(lm.BASE_AXIS[self.axis])

    @property
    def rejection(self) -> Curve | None:
        own = self._own()
        return None if own is None else own.curve

    @property
    def rejection_model(self) -> np.ndarray | None:
        own = self._own()
        return None if own is None else own.model

    @property
    def rejection_continuous(self) -> np.ndarray | None:
        own = self._own()
        return None if own is None else own.continuous


@dataclass
class FrequencyResponse:
    """The measurement: per case and axis results, the cases' models, what ran."""

    scenario: Path
    seed: int
    results: list
    setups: dict
    runs: list
    wall_time: float
    workers: int

    @property
    def passed(self) -> bool:
        """Every linear case agreed with its model."""
        return all(r.check is None or r.check.passed for r in self.results)


def _parameters(system, instance: str) -> dict:
    return {name: value for name, (value, _where) in system.scenario.instances[instance].parameters.items()}


def _controller_fmu(system, fmu_dir) -> dict:
    fmu = Path(system.scenario.instances["controller"].fmu)
    if fmu.name != "Controller.fmu":
        return {}
    native = (Path(fmu_dir) if fmu_dir else fmu.parent) / "ControllerC.fmu"
    return {"controller.fmu": str(native.resolve())} if native.is_file() else {}


def prepare(case: Case, scenario: Path = DEFAULT_SCENARIO, fmu_dir: Path | None = None) -> Setup:
    """Load ``scenario`` with the case's overrides, check it is a system the model describes, linearise it.

    Raises
    ------
    ScenarioError
        The scenario or the overrides are invalid.
    NotMeasurable
        Not the standard closed loop in rate or stabilise mode (:data:`MODES`) at one step.
    """
    from ..runner import load
    from ..scenario.overrides import Overrides

    base = {**case.overrides, "plots": [], "derived": [], "expect": {}}
    system = load(scenario, fmu_dir=fmu_dir, overrides=Overrides.of(base, file=str(scenario)))
    problems = []
    if tuple(system.order) != ORDER:
        problems.append(f"instances {', '.join(system.order)} in that order; the measurement models "
                        f"{', '.join(ORDER)} (Gauss-Seidel)")
    steps = {n: r.spec.step for n, r in system.instances.items()}
    if len(set(steps.values())) != 1:
        problems.append(f"the instances' steps differ ({steps}); the sampled model has one")
    controller = _parameters(system, "controller") if "controller" in system.instances else {}
    mode = str(controller.get("mode", "cascade_pi"))
    if mode not in MODES:
        problems.append(f"the controller is in mode {mode}; the rate loops alone are measured, in mode "
                        f"{' or '.join(MODES)}")
    elif mode == "stabilise" and str(controller.get("los_sensor", "cross_gyro")) != "cross_gyro":
        problems.append("the stabilise mode's los_sensor is outer_gyro; its design model has the "
                        "cross-elevation gyro (los_sensor: cross_gyro)")
    if system.scenario.coupling != "gauss-seidel":
        problems.append(f"coupling {system.scenario.coupling}; the sampled model is Gauss-Seidel's")
    if problems:
        raise NotMeasurable(f"{scenario}: " + "; ".join(problems))
    step = float(next(iter(steps.values())))
    plant, actuators = _parameters(system, "plant"), _parameters(system, "actuators")
    if mode == "rate":
        loop = lm.linearise(plant, actuators, controller, step, friction=case.friction)
    else:
        loop = lm.linearise_designed(plant, actuators, controller, step)
    from gimbal_actuators.params import validate as actuator_params

    ap = actuator_params(actuators)
    coulomb, presliding = {}, {}
    for axis in lm.AXES:
        bearing = ap["friction_model"] != "none"
        coulomb[axis] = (ap[f"Tc_{axis}"] if bearing else 0.0) + ap[f"T_fric_motor_{axis}"]
        presliding[axis] = ap[f"Tc_{axis}"] / ap[f"sigma0_{axis}"]
    from gimbal_plant.params import validate as plant_params

    # the outer gyro (rate mode) sees no roll at eta = 0; the cross-elevation gyro sees sin(eps) of it
    roll = math.tan(plant_params(plant)["eps0"]) if mode == "stabilise" else 0.0
    return Setup(case, {**base, **_controller_fmu(system, fmu_dir)}, loop, step,
                 {a: ap[f"T_peak_{a}"] for a in lm.AXES}, coulomb, presliding,
                 {a: lm.slowest_time_constant(loop, a) for a in lm.AXES}, mode,
                 checked=case.linear and (not case.friction or lm.describes_friction(loop)),
                 rate_factor={"yaw": 1.0, "pitch": 1.0, "roll": roll})


def plan_runs(setups: dict, axes: Sequence[str], loop_band: tuple, rejection_freqs: Sequence[float],
              seed: int) -> list[Run]:
    """Every run of the measurement, the longest first."""
    runs = []
    for setup in setups.values():
        lo, hi, n = loop_band
        f, window = loop_frequencies(lo, hi, n, setup.step_s)
        for axis in axes:
            runs.append(loop_run(setup.case, axis, f, window, setup.step_s, setup.peak_torque_nm[axis],
                                 setup.loop.trim_nm, setup.tau_s[axis], seed))
            if setup.case.rejection and len(rejection_freqs):
                for deck in lm.REJECTION_BASES[axis]:
                    # On its own base angle the loop counter-rotates the gimbal: a run starts so, the LOS
                    # still and the bristles at rest. Across it (roll) the start is the model's steady state.
                    start = None
                    if deck != lm.BASE_AXIS[axis] and lm.describes_rejection(setup.loop):
                        def start(f, amps, loop=setup.loop, axis=axis, deck=deck):
                            return lm.start_rate(loop, axis, deck, f, amps)
                    runs += rejection_runs(setup.case, axis, rejection_freqs, setup.step_s,
                                           setup.presliding_rad[axis], setup.loop.trim_nm, setup.tau_s[axis], seed,
                                           base=deck, rate_factor=setup.rate_factor[deck], start_rate=start)
    return sorted(runs, key=lambda r: -r.stop_time)


def _recorded(run: Run) -> list[str]:
    if run.kind == "loop":
        return [f"controller.torque_cmd_{run.axis}", f"actuators.friction_{run.axis}"]
    return ["plant.los_x", "plant.los_y", "plant.los_z", f"environment.{run.deck}",
            f"actuators.friction_{run.axis}"]


def execute(task: tuple) -> dict:
    """Run one :class:`~gimbal_cosim.frequency.plan.Run` and estimate its phasors (in a worker or here).

    Parameters
    ----------
    task : tuple
        ``(scenario, fmu_dir, overrides, run)``: the base scenario, the FMU directory (or None), the
        case's overrides and the run.

    Returns
    -------
    dict
        ``label``, ``status`` (the run's), ``message``, ``num`` and ``den``
        (:class:`~gimbal_cosim.frequency.estimate.Phasors` whose ratio is the response),
        ``peak_friction_nm``, ``wall_time`` (s).
    """
    from ..master.manipulators import SignalInjector
    from ..results.derived import deviation_right, deviation_up
    from ..results.files import results_array
    from ..runner import load, run_system
    from ..scenario.overrides import Overrides

    scenario, fmu_dir, overrides, run = task
    t0 = time.perf_counter()
    values = {**overrides, **run.overrides(), "record.signals": _recorded(run)}
    system = load(scenario, fmu_dir=fmu_dir, overrides=Overrides.of(values, file=str(scenario)))
    torques = run.torques() if run.kind == "loop" else {}
    result, recorder, execution = run_system(system, separate_processes=False,
                                             manipulators=[SignalInjector(torques)] if torques else [])
    out = {"label": run.label, "status": result.status, "message": result.message,
           "wall_time": time.perf_counter() - t0}
    if not result.ok:
        return out
    names, data = results_array(recorder, execution)
    col = {n: i for i, n in enumerate(names)}
    t = data[:, 0]
    n_window = int(round(run.window_s / run.record_s))
    first = int(round(run.settle_s / run.record_s))
    sel = slice(first, first + n_window)
    if run.kind == "loop":
        uc = data[:, col[f"controller.torque_cmd_{run.axis}"]]
        added = torques[("actuators", f"torque_cmd_{run.axis}")][::int(round(run.record_s / run.step_s))]
        num = phasors(t[sel], uc[sel], run.freqs_hz, run.step_s)
        den = phasors(t[sel], (uc + added[:len(uc)])[sel], run.freqs_hz, run.step_s)
    else:
        los = data[:, [col["plant.los_x"], col["plant.los_y"], col["plant.los_z"]]]
        dev = deviation_right(los) if run.axis == "outer" else deviation_up(los)
        num = phasors(t[sel], dev[sel], run.freqs_hz, run.step_s)
        den = phasors(t[sel], data[sel, col[f"environment.{run.deck}"]], run.freqs_hz, run.step_s)
    out.update(num=num, den=den, peak_friction_nm=float(np.max(np.abs(data[:, col[f"actuators.friction_{run.axis}"]]))))
    return out


def _quiet_worker():
    """A pool worker leaves Ctrl-C to the process that started it (which ends the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_all(tasks: list, workers: int, on_done: Callable[[dict], None] | None = None,
            function: Callable[[tuple], dict] = execute) -> list[dict]:
    """``function`` (default :func:`execute`, a module-level function a worker can import) on every
    task, ``workers`` at a time (1: here, one after another); in task order.

    Workers are fresh processes (``spawn``): each loads its FMUs itself. A worker that dies fails the
    measurement (``BrokenProcessPool``); an interrupt or an error ends the workers still running.
    """
    done = [None] * len(tasks)
    if workers <= 1:
        for i, task in enumerate(tasks):
            done[i] = function(task)
            if on_done:
                on_done(done[i])
        return done
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=_quiet_worker)
    finished = False
    try:
        pending = {pool.submit(function, task): i for i, task in enumerate(tasks)}
        while pending:
            ready, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in ready:
                i = pending.pop(future)
                done[i] = future.result()
                if on_done:
                    on_done(done[i])
        finished = True
    finally:
        if not finished:
            for process in list(getattr(pool, "_processes", {}).values()):   # the pool's own workers
                process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
    return done


def _curve(rows: list[dict], sign: float) -> Curve:
    f, v, e = [], [], []
    for row in rows:
        value, rel = ratio(row["num"], row["den"])
        f.append(row["f_hz"])
        v.append(sign * value)
        e.append(rel)
    f, v, e = np.concatenate(f), np.concatenate(v), np.concatenate(e)
    order = np.argsort(f)
    return Curve(f[order], v[order], e[order])


def dense_frequencies(lo_hz: float, step_s: float) -> np.ndarray:
    """The models' dense grid from ``lo_hz`` to the Nyquist frequency (included)."""
    return log_frequencies(lo_hz, 0.5 / step_s, DENSE_POINTS)


def _deviation(measured, modelled):
    r = np.asarray(measured) / np.asarray(modelled)
    return float(np.max(np.abs(20.0 * np.log10(np.abs(r))))), float(np.max(np.abs(np.degrees(np.angle(r)))))


def _margin_problems(m: Margins, ref: Margins) -> tuple[dict, list]:
    pairs = {"crossover_hz": "f", "phase_margin_deg": PHASE_TOL_DEG, "phase_crossover_hz": "f",
             "gain_margin_db": GAIN_TOL_DB, "bandwidth_hz": "f"}
    diffs, problems = {}, []
    for name, tol in pairs.items():
        a, b = getattr(m, name), getattr(ref, name)
        if a is None or b is None:
            if (a is None) != (b is None):
                problems.append(f"{name}: measured {a}, model {b}")
            continue
        d = (a / b - 1.0) if tol == "f" else (a - b)
        diffs[name] = d
        limit = FREQ_TOL if tol == "f" else tol
        if abs(d) > limit:
            kind = " relative" if tol == "f" else ""
            problems.append(f"{name}: measured {a:.5g}, model {b:.5g} (limit {limit:g}{kind})")
    return diffs, problems


def assemble(setup: Setup, axis: str, rows: list[dict]) -> AxisResult:
    """The results of one case and axis from its runs' rows (each with the run's ``f_hz`` added)."""
    loop_rows = [r for r in rows if r["kind"] == "loop"]
    rej_rows = [r for r in rows if r["kind"] == "rejection"]
    loop = _curve(loop_rows, -1.0)
    L = setup.loop
    dense = dense_frequencies(loop.f_hz[0], setup.step_s)
    res = AxisResult(
        case=setup.case.name, axis=axis, loop=loop,
        loop_model=lm.loop_gain(L, loop.f_hz, axis), loop_continuous=lm.loop_gain(L, loop.f_hz, axis, False),
        margins=margins(loop.f_hz, loop.values),
        margins_model=margins(dense, lm.loop_gain(L, dense, axis)),
        margins_continuous=margins(dense, lm.loop_gain(L, dense, axis, False)),
        margins_model_on_grid=None)
    res.margins_model_on_grid = margins(loop.f_hz, res.loop_model)
    for deck in lm.REJECTION_BASES[axis]:
        mine = [r for r in rej_rows if r["base"] == deck]
        if mine:
            rej = _curve(mine, 1.0)
            res.rejections[deck] = Rejection(deck, rej, lm.rejection(L, rej.f_hz, axis, base=deck),
                                             lm.rejection(L, rej.f_hz, axis, False, base=deck))
    peak = max(r["peak_friction_nm"] for r in rows)
    res.peak_friction = peak / setup.coulomb_nm[axis] if setup.coulomb_nm[axis] > 0 else 0.0
    if setup.checked:
        g, p = _deviation(loop.values, res.loop_model)
        rg = rp = None
        problems = []
        if g > GAIN_TOL_DB or p > PHASE_TOL_DEG:
            problems.append(f"loop gain: {g:.3g} dB, {p:.3g} deg from the model")
        for deck, rej in res.rejections.items():
            if rej.model is None:
                continue
            dg, dp = _deviation(rej.curve.values, rej.model)
            rg, rp = max(rg or 0.0, dg), max(rp or 0.0, dp)
            if dg > GAIN_TOL_DB or dp > PHASE_TOL_DEG:
                problems.append(f"rejection of the {deck}: {dg:.3g} dB, {dp:.3g} deg from the model")
        diffs, mp = _margin_problems(res.margins, res.margins_model_on_grid)
        res.check = Check(g, p, rg, rp, diffs, not (problems or mp), problems + mp)
    return res


def measure(scenario: Path = DEFAULT_SCENARIO, cases: Sequence[str] = tuple(CASES),
            axes: Sequence[str] = lm.AXES, loop_band: tuple = LOOP_BAND,
            rejection_freqs: Sequence[float] | None = None, seed: int = 1, fmu_dir: Path | None = None,
            workers: int | None = None, progress: Callable | None = None) -> FrequencyResponse:
    """Measure the frequency response of ``scenario``'s rate loops (module docstring).

    Parameters
    ----------
    scenario : Path
        A closed loop (:data:`ORDER`) in rate or stabilise mode (:data:`MODES`).
    cases : sequence of str
        Keys of :data:`gimbal_cosim.frequency.plan.CASES`.
    axes : sequence of str
        ``outer`` and/or ``inner``.
    loop_band : (float, float, int)
        Lowest and highest frequency (Hz) and number of the loop multisine's components.
    rejection_freqs : sequence of float, optional
        Deck-motion frequencies, Hz (default :data:`REJECTION_BAND`); empty: no rejection runs.
    seed : int
        Seeds the multisine's phases and the gyro noise.
    fmu_dir : Path, optional
        Take the FMUs from there.
    workers : int, optional
        Runs at once (default: one per core, at most the number of runs).
    progress : callable, optional
        ``progress(total=n, desc=...)`` -> a bar with ``update()`` and ``close()`` (tqdm).

    Raises
    ------
    NotMeasurable
        The system is not one this measures, or no such case or axis.
    MeasurementError
        A run failed (every failure named).
    """
    t0 = time.perf_counter()
    scenario = Path(scenario)
    unknown = [c for c in cases if c not in CASES]
    bad_axes = [a for a in axes if a not in lm.AXES]
    if unknown or bad_axes or not cases or not axes:
        raise NotMeasurable(f"cases are {', '.join(CASES)} and axes {', '.join(lm.AXES)}; got "
                               f"{', '.join(cases) or 'no case'} and {', '.join(axes) or 'no axis'}")
    if rejection_freqs is None:
        rejection_freqs = log_frequencies(*REJECTION_BAND)
    setups = {c: prepare(CASES[c], scenario, fmu_dir) for c in cases}
    runs = plan_runs(setups, axes, loop_band, rejection_freqs, seed)
    tasks = [(str(scenario), None if fmu_dir is None else str(fmu_dir), setups[r.case].overrides, r) for r in runs]
    workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    bar = progress(total=len(tasks), desc="frequency response", unit="run") if progress else None
    try:
        rows = run_all(tasks, workers, on_done=(lambda _row: bar.update()) if bar else None)
    finally:
        if bar:
            bar.close()
    failed = [f"{row['label']}: {row['status']}: {row['message']}" for row in rows if row["status"] != "completed"]
    if failed:
        raise MeasurementError(f"{len(failed)} of {len(rows)} runs failed: " + "; ".join(failed))
    for row, run in zip(rows, runs):
        row.update(kind=run.kind, case=run.case, axis=run.axis, base=run.deck if run.kind == "rejection" else "",
                   f_hz=np.array(run.freqs_hz))
    results = [assemble(setups[c], a, [r for r in rows if r["case"] == c and r["axis"] == a])
               for c in cases for a in axes]
    summary = [{"run": r.label, "kind": r.kind, "case": r.case, "axis": r.axis,
                "base": r.deck if r.kind == "rejection" else None, "freqs_hz": list(r.freqs_hz),
                "amplitudes": list(r.amplitudes), "settle_s": r.settle_s, "window_s": r.window_s,
                "record_s": r.record_s, "wall_time_s": row["wall_time"]} for r, row in zip(runs, rows)]
    return FrequencyResponse(scenario, seed, results, setups, summary, time.perf_counter() - t0, workers)


__all__ = ["DEFAULT_SCENARIO", "LOOP_BAND", "REJECTION_BAND", "GAIN_TOL_DB", "PHASE_TOL_DEG", "FREQ_TOL",
           "DENSE_POINTS", "ORDER", "MODES", "NotMeasurable", "MeasurementError", "Setup", "Curve", "Check", "AxisResult",
           "FrequencyResponse", "Rejection", "prepare", "plan_runs", "execute", "run_all", "dense_frequencies", "assemble",
           "measure"]
