"""The runs behind ``report thesis``: the thesis's experiments on our blocks.

Every run is a base scenario (scenarios/thesis/ for the steps and the error
integrals) loaded with the row's values as
:class:`~gimbal_cosim.scenario.overrides.Overrides` (:func:`step_overrides`,
:func:`error_overrides`); nothing is written to disk.
Each function returns rows that set the thesis's figures (:mod:`.tables`) beside ours,
and calls its ``on_run`` (a progress bar's ``update``) after each run; :func:`count`
says how many runs a function makes.
"""
from pathlib import Path

from .. import REPO_ROOT
from ..runner import Outcome, run_scenario
from ..scenario.overrides import Overrides
from .tables import ERROR_PREFILTER, ERROR_STEPS, ERROR_WINDOW, TABLE_3_10, TABLE_3_11


STOP_TIME = 5.0


#: The base scenarios of the runs: a step from rest per axis, a step under platform motion per axis.
STEP_BASE = {axis: REPO_ROOT / f"scenarios/thesis/step_{axis}.yaml" for axis in ("inner", "outer")}


ERROR_BASE = {axis: REPO_ROOT / f"scenarios/thesis/error_{axis}.yaml" for axis in ("inner", "outer")}


STABILISATION_BASE = REPO_ROOT / "scenarios/stabilise_rough_sea.yaml"


def _parameters(instances: dict | None) -> dict:
    """``{instance: {parameter: value}}`` as override keys ``instance.parameter``."""
    return {f"{name}.{k}": v for name, params in (instances or {}).items() for k, v in params.items()}


def _overrides(values: dict, what: str) -> Overrides:
    return Overrides.of(values, file=f"{__name__}.{what}")


def step_overrides(axis: str, ref: float, cutoff_hz: float, anti_windup: str = "none",
                   stop_time: float = STOP_TIME, mode: str = "cascade_pi", controller: dict | None = None,
                   instances: dict | None = None) -> tuple:
    """One step from rest as the axis's base scenario and overrides.

    Parameters
    ----------
    axis : str
        ``inner`` or ``outer``.
    ref : float
        Step size, rad (the event's value and the metrics' ``r``).
    cutoff_hz : float
        Reference pre-filter cut-off, Hz.
    anti_windup, mode : str
        The controller's parameters of those names.
    stop_time : float
        Length of the run, s.
    controller : dict, optional
        Further controller parameters (``{"lqi_form": "direct"}``).
    instances : dict, optional
        Parameters of other instances, ``{instance: {parameter: value}}``.

    Returns
    -------
    (Path, Overrides)
    """
    values = {"description": f"thesis step, {axis} {ref} rad, {cutoff_hz} Hz pre-filter, anti-windup {anti_windup}",
              "stop_time": float(stop_time), "controller.mode": mode,
              f"controller.prefilter_hz_{axis}": float(cutoff_hz), "controller.anti_windup": anti_windup,
              **{f"controller.{k}": v for k, v in (controller or {}).items()}, **_parameters(instances),
              "events[0].value": float(ref), "expect.metrics[0].r": float(ref), "expect.metrics[1].r": float(ref)}
    return STEP_BASE[axis], _overrides(values, "step_overrides")


def run_step(axis: str, ref: float, cutoff_hz: float, anti_windup: str = "none", fmu_dir: Path | None = None,
             mode: str = "cascade_pi", controller: dict | None = None, instances: dict | None = None,
             on_run=None) -> tuple:
    """``(overshoot %, settling s)`` of one step run by the master (:func:`step_overrides`);
    ``(None, None)`` when the run diverges (a non-finite output stops it)."""
    outcome = run(*step_overrides(axis, ref, cutoff_hz, anti_windup, mode=mode, controller=controller,
                                  instances=instances), fmu_dir, on_run)
    if not outcome.result.ok:
        if "NaN" in outcome.result.message or "nan" in outcome.result.message or "inf" in outcome.result.message:
            return None, None
        raise outcome.result.error
    overshoot, settling = (c.value for c in outcome.checks)
    return overshoot, settling


def run(base: Path, overrides: Overrides, fmu_dir: Path | None = None, on_run=None) -> Outcome:
    """Run the scenario ``base`` with ``overrides``; the :class:`~gimbal_cosim.runner.Outcome`.
    ``on_run`` is called with no argument when it has run."""
    outcome = run_scenario(base, fmu_dir=fmu_dir, overrides=overrides)
    if on_run is not None:
        on_run()
    return outcome


def error_overrides(axis: str, mode: str, ref: float, cutoff_hz: float, preset: str = "rough") -> tuple:
    """A step with platform motion as the axis's base scenario and overrides; its
    expectations are the six error integrals over :data:`ERROR_WINDOW`.

    Parameters
    ----------
    axis : str
        ``inner`` or ``outer``.
    mode : str
        The controller's mode.
    ref : float
        Step size, rad.
    cutoff_hz : float
        Reference pre-filter cut-off, Hz.
    preset : str
        The environment's sea state.

    Returns
    -------
    (Path, Overrides)
    """
    values = {"description": f"thesis error integrals, {axis} {ref} rad, {mode}, {cutoff_hz} Hz, {preset} sea",
              "stop_time": ERROR_WINDOW, "environment.preset": preset, "controller.mode": mode,
              f"controller.prefilter_hz_{axis}": float(cutoff_hz), "events[0].value": float(ref),
              **{f"expect.metrics[{i}].t_to": ERROR_WINDOW for i in range(6)}}
    return ERROR_BASE[axis], _overrides(values, "error_overrides")


def error_rows(table_name, table, preset="rough", fmu_dir=None, on_run=None):
    """Run a table's rows: dicts with the thesis's and our (position, rate) integrals."""
    out = []
    for axis, mode, pos_t, rate_t in table:
        ref = ERROR_STEPS[(table_name, axis)]
        fc = ERROR_PREFILTER[(mode, axis)]
        o = run(*error_overrides(axis, mode, ref, fc, preset), fmu_dir, on_run)
        if not o.result.ok:
            raise o.result.error
        v = [c.value for c in o.checks]
        out.append({"axis": axis, "mode": mode, "ref": ref, "cutoff": fc, "thesis": (pos_t, rate_t),
                    "ours": (tuple(v[:3]), tuple(v[3:]))})
    return out


#: The outer steps (rad, pre-filter Hz) of :func:`direct_form_rows`.
DIRECT_FORM_STEPS = ((0.5, 1), (2.0, 2), (2.5, 2), (3.0, 10))


def direct_form_rows(fmu_dir=None, on_run=None):
    """Global LQI outer steps, velocity form (ours) against the direct form of eqs 3.8/3.11."""
    out = []
    for ref, fc in DIRECT_FORM_STEPS:
        v = run_step("outer", ref, fc, fmu_dir=fmu_dir, mode="global_lqi", on_run=on_run)
        d = run_step("outer", ref, fc, fmu_dir=fmu_dir, mode="global_lqi", controller={"lqi_form": "direct"},
                     on_run=on_run)
        thesis = next((os_, ts) for ax, r, f, os_, ts in TABLE_3_11 if ax == "outer" and r == ref and f == fc)
        out.append({"ref": ref, "cutoff": fc, "thesis": thesis, "velocity": v, "direct": d})
    return out


#: Table 2.3 as labelled (the 35.3 N m motor on the outer axis), against our swapped reading.
AS_LABELLED = {
    "actuators": {"R_outer": 1.2, "L_outer": 4.0e-3, "Km_outer": 1.5, "Kb_outer": 1.5, "T_peak_outer": 35.3,
                  "T_fric_motor_outer": 0.54, "sigma0_motor_outer": 18.0, "ripple_cycles_outer": 91.0,
                  "R_inner": 0.83, "L_inner": 0.91e-3, "Km_inner": 5.11, "Kb_inner": 5.11, "T_peak_inner": 203.0,
                  "T_fric_motor_inner": 2.71, "sigma0_motor_inner": 11.978, "ripple_cycles_inner": 181.0},
    "plant": {"I_rotor_outer": 0.0168, "I_rotor_inner": 0.149},
}


#: The outer steps (rad) of :func:`motor_rows`.
MOTOR_STEPS = (0.5, 1.0)


def motor_rows(fmu_dir=None, on_run=None):
    """Outer PI steps (1 Hz) with our motor assignment and with Table 2.3 as labelled."""
    out = []
    for ref in MOTOR_STEPS:
        ours = run_step("outer", ref, 1, fmu_dir=fmu_dir, on_run=on_run)
        lab = run_step("outer", ref, 1, fmu_dir=fmu_dir, instances=AS_LABELLED, on_run=on_run)
        thesis = next((os_, ts) for r, f, os_, ts in TABLE_3_10 if r == ref and f == 1)
        out.append({"ref": ref, "thesis": thesis, "ours": ours, "labelled": lab})
    return out


#: Variants of scenarios/stabilise_rough_sea.yaml, each removing one cause.
STAB_VARIANTS = (
    ("as specified (eps0 = 0.2 rad)", {}),
    ("no friction (bearing and motor)", {"actuators": {"friction_model": "none", "T_fric_motor_outer": 0.0,
                                                        "T_fric_motor_inner": 0.0}}),
    ("no gravity (g = 0)", {"plant": {"g": 0.0}}),
    ("boresight level (eps0 = 0)", {"plant": {"eps0": 0.0}}),
    ("no gravity, boresight level", {"plant": {"g": 0.0, "eps0": 0.0}}),
    ("calm sea", {"environment": {"preset": "calm"}}),
)


def stabilisation_rows(fmu_dir=None, on_run=None):
    """Metrics of the stabilisation scenario and its variants."""
    out = []
    for name, inst in STAB_VARIANTS:
        o = run(STABILISATION_BASE, _overrides(_parameters(inst), "stabilisation_rows"), fmu_dir, on_run)
        if not o.result.ok:
            raise o.result.error
        out.append({"variant": name, "metrics": {c.label: c.value for c in o.checks}})
    return out


def lqi_rows(table, mode, fmu_dir=None, select=None, on_run=None):
    """Run LQI table rows (``mode`` global_lqi or local_lqi)."""
    out = []
    for i, (axis, ref, fc, os_t, st_t) in enumerate(table):
        if select is not None and i not in select:
            continue
        os_o, st_o = run_step(axis, ref, fc, fmu_dir=fmu_dir, mode=mode, on_run=on_run)
        out.append({"axis": axis, "ref": ref, "cutoff": fc, "thesis": (os_t, st_t), "ours": (os_o, st_o)})
    return out


def rows(table, axis, fmu_dir=None, isolate=True, select=None, on_run=None):
    """Run a table's rows; list of dicts with the thesis's and our figures."""
    out = []
    for i, (ref, fc, os_t, st_t) in enumerate(table):
        if select is not None and i not in select:
            continue
        os_o, st_o = run_step(axis, ref, fc, fmu_dir=fmu_dir, on_run=on_run)
        row = {"ref": ref, "cutoff": fc, "thesis": (os_t, st_t), "ours": (os_o, st_o)}
        if isolate:
            row["clamp"] = run_step(axis, ref, fc, anti_windup="clamp", fmu_dir=fmu_dir, on_run=on_run)
        out.append(row)
    return out


def count(function, table=(), select=None, isolate=True) -> int:
    """How many runs ``function`` (one of this module's row functions) makes for ``table``,
    ``select`` and ``isolate`` (the functions without a table: their fixed rows)."""
    if function is direct_form_rows:
        return 2 * len(DIRECT_FORM_STEPS)
    if function is motor_rows:
        return 2 * len(MOTOR_STEPS)
    if function is stabilisation_rows:
        return len(STAB_VARIANTS)
    n = len(table) if select is None else len([i for i in range(len(table)) if i in select])
    return 2 * n if function is rows and isolate else n


__all__ = ["STOP_TIME", "STEP_BASE", "ERROR_BASE", "STABILISATION_BASE", "step_overrides", "run_step", "run",
           "error_overrides", "error_rows", "DIRECT_FORM_STEPS", "direct_form_rows", "AS_LABELLED", "MOTOR_STEPS",
           "motor_rows", "STAB_VARIANTS", "stabilisation_rows", "lqi_rows", "rows", "count"]
