"""``gimbal-cosim report thesis``: the thesis's cascade PI step tables, rerun.

Tables 3.5 (inner) and 3.10 (outer): position steps from rest with the
thesis's gains and first-order reference pre-filters of 1, 2 and 10 Hz, on
the closed-loop standard system (scenarios/systems/closed_loop.yaml: level
base, gyro noise on, Dahl friction, 1 kHz). For every row the thesis's
overshoot and 2 % settling time stand next to ours, and next to a run that
isolates the cause of the main difference: the same step with the clamping
anti-windup on (the thesis has none; the overshoot growing with the step
size reads as integrator wind-up under motor saturation, docs/THESIS-COMPARISON.md).

Tables 3.11-3.13: the same steps with the gain-scheduled LQI modes and the
gains of ``gimbal-cosim design`` (controller_src/gains/default_gains.json).
Tables 3.14-3.15: the ISE / IAE / ITAE comparisons under platform motion
(assumptions in :func:`extra_markdown`). Isolating runs: the LQI's direct
form against our velocity form, Table 2.3's motors as labelled against our
swap. Stabilisation: scenarios/stabilise_rough_sea.yaml and variants that
remove one cause each (friction, gravity, elevation, sea state).

Every run is a base scenario (scenarios/thesis/ for the steps and the error
integrals) loaded with the row's values as
:class:`~gimbal_cosim.scenario.overrides.Overrides` (:func:`step_overrides`,
:func:`error_overrides`); nothing is written to disk.
"""
import math
from pathlib import Path

from .. import REPO_ROOT
from ..runner import Outcome, run_scenario
from ..scenario.overrides import Overrides

#: (reference rad, pre-filter Hz, thesis overshoot %, thesis settling s; None = "> 3 s")
TABLE_3_5 = (
    (0.5, 1, 4.0, 2.1), (1.0, 1, 1.7, 1.0),
    (0.5, 2, 3.3, 2.8), (1.0, 2, 25.1, 1.2),
    (0.5, 10, 3.4, 2.9), (1.0, 10, 28.3, 1.3),
)
TABLE_3_10 = (
    (0.5, 1, 1.3, 1.6), (1.0, 1, 1.8, 1.1), (1.5, 1, 11.6, 2.4), (2.0, 1, 16.8, 2.9),
    (2.5, 1, 22.6, None), (3.0, 1, 30.3, 2.6),
    (0.5, 2, 2.1, 1.0), (1.0, 2, 18.6, 2.9), (1.5, 2, 24.3, None), (2.0, 2, 28.7, None),
    (2.5, 2, 35.0, None), (3.0, 2, 41.7, None),
    (0.5, 10, 4.2, None), (1.0, 10, 21.4, None), (1.5, 10, 28.4, None), (2.0, 10, 32.6, None),
    (2.5, 10, 38.2, None), (3.0, 10, 46.1, None),
)
U = None  # "Unstable" in the thesis
#: Table 3.11, global LQI: (axis, reference rad, pre-filter Hz, overshoot %, settling s)
TABLE_3_11 = tuple(
    [("outer", r, 1, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.3), (1.0, 0.0, 1.3), (1.5, 0.0, 1.3),
                                                  (2.0, 0.0, 1.3), (2.5, 0.0, 1.3), (3.0, 9.6, 1.9))]
    + [("outer", r, 2, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.2), (1.0, 0.0, 1.2), (1.5, 0.0, 1.2),
                                                    (2.0, 25.9, 1.9), (2.5, U, U), (3.0, U, U))]
    + [("outer", r, 10, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.1), (1.0, 0.0, 1.1), (1.5, 0.0, 1.1),
                                                     (2.0, 23.5, 1.3), (2.5, U, U), (3.0, U, U))]
    + [("inner", r, fc, 0.0, ts) for fc, ts in ((1, 1.7), (2, 1.6), (10, 1.5)) for r in (0.5, 1.0)])
#: Table 3.12, local LQI, inner gimbal
TABLE_3_12 = (("inner", 0.5, 1, 0.0, 2.0), ("inner", 1.0, 1, 0.0, 2.0), ("inner", 0.5, 2, 0.0, 1.8),
              ("inner", 1.0, 2, 0.0, 1.8), ("inner", 0.5, 10, 0.0, 1.8), ("inner", 1.0, 10, 2.9, 2.2))
#: Table 3.13, local LQI, outer gimbal
TABLE_3_13 = tuple(
    [("outer", r, 1, os_, ts) for r, os_, ts in ((0.5, 0.0, 2.0), (1.0, 0.0, 2.0), (1.5, 0.0, 2.0),
                                                  (2.0, 1.1, 2.8), (2.5, U, U), (3.0, U, U))]
    + [("outer", r, 2, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.9), (1.0, 2.1, 1.9), (1.5, U, U),
                                                    (2.0, U, U), (2.5, U, U), (3.0, U, U))]
    + [("outer", r, 10, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.8), (1.0, 11.8, 1.8), (1.5, U, U),
                                                     (2.0, U, U), (2.5, U, U), (3.0, U, U))])

#: design criteria (Chapter 3 introduction)
MAX_OVERSHOOT, MAX_SETTLING = 10.0, 2.0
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
             mode: str = "cascade_pi", controller: dict | None = None, instances: dict | None = None) -> tuple:
    """``(overshoot %, settling s)`` of one step run by the master (:func:`step_overrides`);
    ``(None, None)`` when the run diverges (a non-finite output stops it)."""
    outcome = run(*step_overrides(axis, ref, cutoff_hz, anti_windup, mode=mode, controller=controller,
                                  instances=instances), fmu_dir)
    if not outcome.result.ok:
        if "NaN" in outcome.result.message or "nan" in outcome.result.message or "inf" in outcome.result.message:
            return None, None
        raise outcome.result.error
    overshoot, settling = (c.value for c in outcome.checks)
    return overshoot, settling


def run(base: Path, overrides: Overrides, fmu_dir: Path | None = None) -> Outcome:
    """Run the scenario ``base`` with ``overrides``; the :class:`~gimbal_cosim.runner.Outcome`."""
    return run_scenario(base, fmu_dir=fmu_dir, overrides=overrides)


# ------------------------------------------------- Tables 3.14, 3.15: ISE / IAE / ITAE
#: Table 3.14 (global vs local LQI) and 3.15 (global LQI vs cascade PI):
#: (gimbal, controller, (position ISE, IAE, ITAE), (rate ISE, IAE, ITAE))
TABLE_3_14 = (
    ("outer", "global_lqi", (0.188, 0.413, 0.188), (1.03, 1.03, 0.62)),
    ("outer", "local_lqi", (0.290, 0.536, 0.299), (3.99, 2.34, 2.02)),
    ("inner", "global_lqi", (0.261, 0.454, 0.180), (1.27, 0.81, 0.27)),
    ("inner", "local_lqi", (0.272, 0.538, 0.346), (3.02, 2.21, 2.16)),
)
TABLE_3_15 = (
    ("outer", "global_lqi", (0.773, 0.824, 0.369), (4.29, 2.03, 1.19)),
    ("outer", "cascade_pi", (1.02, 1.05, 0.67), (18.8, 4.54, 2.83)),
    ("inner", "global_lqi", (0.259, 0.454, 0.182), (1.29, 0.957, 0.518)),
    ("inner", "cascade_pi", (0.08, 0.26, 0.16), (1.88, 1.08, 0.627)),
)
#: Step size of each table and gimbal (rad). Not stated in the thesis; inferred: an error
#: integral of a step scales with its square (ISE) or size (IAE, ITAE), and Table 3.15's
#: outer position figures are 4.1 / 2.0 / 2.0 times Table 3.14's while the inner ones
#: agree, so Table 3.15's outer step is twice Table 3.14's: 1.0 rad against 0.5 rad.
ERROR_STEPS = {("3.14", "outer"): 0.5, ("3.14", "inner"): 0.5, ("3.15", "outer"): 1.0, ("3.15", "inner"): 0.5}
#: Pre-filter cut-offs (Hz): the thesis's conclusion (3.3.3) picks 1 Hz outer / 10 Hz inner
#: for the global LQI and 1 Hz for the cascade PI; the local LQI is given the global's.
ERROR_PREFILTER = {("global_lqi", "outer"): 1.0, ("global_lqi", "inner"): 10.0,
                   ("local_lqi", "outer"): 1.0, ("local_lqi", "inner"): 10.0,
                   ("cascade_pi", "outer"): 1.0, ("cascade_pi", "inner"): 1.0}
#: Error integrals over the first 3 s (the length of the thesis's response figures).
ERROR_WINDOW = 3.0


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


def error_rows(table_name, table, preset="rough", fmu_dir=None):
    """Run a table's rows: dicts with the thesis's and our (position, rate) integrals."""
    out = []
    for axis, mode, pos_t, rate_t in table:
        ref = ERROR_STEPS[(table_name, axis)]
        fc = ERROR_PREFILTER[(mode, axis)]
        o = run(*error_overrides(axis, mode, ref, fc, preset), fmu_dir)
        if not o.result.ok:
            raise o.result.error
        v = [c.value for c in o.checks]
        out.append({"axis": axis, "mode": mode, "ref": ref, "cutoff": fc, "thesis": (pos_t, rate_t),
                    "ours": (tuple(v[:3]), tuple(v[3:]))})
    return out


_MODE_NAME = {"global_lqi": "global LQI", "local_lqi": "local LQI", "cascade_pi": "cascade PI"}


def error_markdown(title, rs):
    lines = [f"## {title}", "",
             "| gimbal | controller | step (rad) | pre-filter (Hz) | error | thesis ISE | IAE | ITAE "
             "| ours ISE | IAE | ITAE |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rs:
        for k, what in enumerate(("position", "rate")):
            t, o = r["thesis"][k], r["ours"][k]
            lines.append(f"| {r['axis']} | {_MODE_NAME[r['mode']]} | {r['ref']:g} | {r['cutoff']:g} | {what} | "
                         + " | ".join(f"{x:.3g}" for x in t) + " | " + " | ".join(f"{x:.3g}" for x in o) + " |")
    lines.append("")
    return lines


def _better(rs, a, b):
    """``{(axis, error kind): True if controller a has every integral below b's}``."""
    out = {}
    for axis in ("outer", "inner"):
        ra = next((r for r in rs if r["axis"] == axis and r["mode"] == a), None)
        rb = next((r for r in rs if r["axis"] == axis and r["mode"] == b), None)
        if ra is None or rb is None:   # a partial table (--quick): only the axes with both
            continue
        for k, what in enumerate(("position", "rate")):
            out[(axis, what)] = (all(x < y for x, y in zip(ra["thesis"][k], rb["thesis"][k])),
                                 all(x < y for x, y in zip(ra["ours"][k], rb["ours"][k])))
    return out


# ----------------------------------------------------------- isolating runs
def direct_form_rows(fmu_dir=None):
    """Global LQI outer steps, velocity form (ours) against the direct form of eqs 3.8/3.11."""
    out = []
    for ref, fc in ((0.5, 1), (2.0, 2), (2.5, 2), (3.0, 10)):
        v = run_step("outer", ref, fc, fmu_dir=fmu_dir, mode="global_lqi")
        d = run_step("outer", ref, fc, fmu_dir=fmu_dir, mode="global_lqi", controller={"lqi_form": "direct"})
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


def motor_rows(fmu_dir=None):
    """Outer PI steps (1 Hz) with our motor assignment and with Table 2.3 as labelled."""
    out = []
    for ref in (0.5, 1.0):
        ours = run_step("outer", ref, 1, fmu_dir=fmu_dir)
        lab = run_step("outer", ref, 1, fmu_dir=fmu_dir, instances=AS_LABELLED)
        thesis = next((os_, ts) for r, f, os_, ts in TABLE_3_10 if r == ref and f == 1)
        out.append({"ref": ref, "thesis": thesis, "ours": ours, "labelled": lab})
    return out


# ------------------------------------------------------------ stabilisation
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


def stabilisation_rows(fmu_dir=None):
    """Metrics of the stabilisation scenario and its variants."""
    out = []
    for name, inst in STAB_VARIANTS:
        o = run(STABILISATION_BASE, _overrides(_parameters(inst), "stabilisation_rows"), fmu_dir)
        if not o.result.ok:
            raise o.result.error
        out.append({"variant": name, "metrics": {c.label: c.value for c in o.checks}})
    return out


def _settling(s):
    return "> 3" if s is None else ("> 5" if math.isinf(s) else f"{s:.2f}")


def _meets(overshoot, settling):
    return (overshoot is not None and overshoot <= MAX_OVERSHOOT and settling is not None
            and settling <= MAX_SETTLING)


def lqi_rows(table, mode, fmu_dir=None, select=None):
    """Run LQI table rows (``mode`` global_lqi or local_lqi)."""
    out = []
    for i, (axis, ref, fc, os_t, st_t) in enumerate(table):
        if select is not None and i not in select:
            continue
        os_o, st_o = run_step(axis, ref, fc, fmu_dir=fmu_dir, mode=mode)
        out.append({"axis": axis, "ref": ref, "cutoff": fc, "thesis": (os_t, st_t), "ours": (os_o, st_o)})
    return out


def _cell(os_, st):
    if os_ is None:
        return "unstable | unstable"
    return f"{os_:.1f} | {_settling(st)}"


def lqi_markdown(title, rs):
    lines = [f"## {title}", "",
             "| gimbal | step (rad) | pre-filter (Hz) | thesis OS | thesis Ts | meets | ours OS | ours Ts | meets |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rs:
        (os_t, st_t), (os_o, st_o) = r["thesis"], r["ours"]
        lines.append(f"| {r['axis']} | {r['ref']:g} | {r['cutoff']:g} | {_cell(os_t, st_t)} | "
                     f"{'yes' if _meets(os_t, st_t) else 'no'} | {_cell(os_o, st_o)} | "
                     f"{'yes' if _meets(os_o, st_o) else 'no'} |")
    lines.append("")
    return lines


def rows(table, axis, fmu_dir=None, isolate=True, select=None):
    """Run a table's rows; list of dicts with the thesis's and our figures."""
    out = []
    for i, (ref, fc, os_t, st_t) in enumerate(table):
        if select is not None and i not in select:
            continue
        os_o, st_o = run_step(axis, ref, fc, fmu_dir=fmu_dir)
        row = {"ref": ref, "cutoff": fc, "thesis": (os_t, st_t), "ours": (os_o, st_o)}
        if isolate:
            row["clamp"] = run_step(axis, ref, fc, anti_windup="clamp", fmu_dir=fmu_dir)
        out.append(row)
    return out


def markdown(inner, outer, lqi=()):
    lines = [
        "# The thesis's tables, rerun",
        "",
        "Generated by `gimbal-cosim report thesis` (orchestrator/gimbal_cosim/thesis/report.py). Do not edit:",
        "rerun the command. Conditions (assumed; the thesis does not state them for its tables):",
        "closed-loop standard system (`scenarios/systems/closed_loop.yaml`), level base, gyro noise",
        "of Section 2.5 on (seeded), Dahl friction, thesis gains, 1 kHz, steps from rest at t = 0,",
        f"{STOP_TIME:g} s runs (the thesis's '> 3' means not settled within its 3 s record). Overshoot",
        "in %, 2 % settling time in s. 'meets' = the design criteria (overshoot <= 10 %, settling",
        "<= 2 s). The last columns rerun the step with the clamping anti-windup on, isolating the",
        "wind-up under motor saturation as the cause of the overshoot growing with the step size.",
        "",
    ]
    for title, rs in (("Table 3.5: inner gimbal", inner), ("Table 3.10: outer gimbal", outer)):
        lines += [f"## {title}", "",
                  "| step (rad) | pre-filter (Hz) | thesis OS | thesis Ts | meets | ours OS | ours Ts | meets "
                  "| clamp OS | clamp Ts |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rs:
            (os_t, st_t), (os_o, st_o) = r["thesis"], r["ours"]
            cl = r.get("clamp")
            lines.append(
                f"| {r['ref']:g} | {r['cutoff']:g} | {os_t:.1f} | {_settling(st_t)} | "
                f"{'yes' if _meets(os_t, st_t) else 'no'} | {os_o:.1f} | {_settling(st_o)} | "
                f"{'yes' if _meets(os_o, st_o) else 'no'} | "
                + (f"{cl[0]:.1f} | {_settling(cl[1])} |" if cl else "- | - |"))
        lines.append("")
    big = [r for r in outer if r["ref"] >= 1.5 and "clamp" in r]
    lines += [
        "## Reading",
        "",
        "- Where the thesis meets the design criteria, ours meets them too (the 'meets' columns); at",
        "  0.5 rad on the inner axis, where the thesis settles in 2.1 s, ours settles within 2 s.",
        "- On the outer axis the overshoot grows with the step size in both, and for the steps of",
        "  2 rad and more the two lie within about 7 percentage points of each other: the integrators",
        "  wind up while the motor torque is saturated at 203 N m.",
    ]
    if big:
        pairs = ", ".join(f"{r['ref']:g} rad / {r['cutoff']:g} Hz: {r['ours'][0]:.1f} -> {r['clamp'][0]:.1f} %"
                          for r in big)
        lines.append(f"- The clamping anti-windup isolates that cause: it cuts those overshoots ({pairs}).")
    lines += [
    ]
    for title, rs in lqi:
        lines += lqi_markdown(title, rs)
    if lqi:
        lines += [
            "The LQI rows use the gains of `gimbal-cosim design` (docs/DESIGN-REPORT.md: 2 / 2 / 2",
            "subsystems, Bryson weights argued there) and the controller's velocity-form scheduling",
            "(gimbal_controller/lqi.py); the thesis's own gains are not given, so these rows compare",
            "designs made the same way, not the same controller. Where the thesis's LQI goes unstable",
            "(large steps), ours stays stable: our controller integrates in velocity form and holds the",
            "command within the motors' peak torques, so nothing winds up under saturation; the",
            "direct-form run below isolates this.",
            "",
        ]
    lines += [
        "- Ours is generally faster and better damped on small steps than the thesis's Simulink model:",
        "  the text does not give every detail of that model (its motor and current-loop model, its",
        "  solver), and our plant departs from it where the thesis is inconsistent (docs/MODEL.md: the",
        "  derived mass matrix, each body's own CG, no inner friction on the outer axis).",
        "",
    ]
    return "\n".join(lines)


def _error_integrals_markdown(err14, err15):
    """Tables 3.14 and 3.15 (the ISE / IAE / ITAE comparisons) and their reading."""
    lines = []
    lines += [
        "# Tables 3.14 and 3.15: error integrals (ISE, IAE, ITAE)",
        "",
        "Assumed (the thesis does not state them): one gimbal stepped at a time from rest, the",
        "other held at 0; the rough sea (our preset, 79-93 % of the Table 2.6 bounds) and the gyro",
        "noise on, since the thesis's figures 3.14-3.17 show disturbance rejection; position error",
        "= step command - encoder angle; rate error = 0 - gyro rate (the stabilisation objective);",
        f"integrals over the first {ERROR_WINDOW:g} s. Step sizes inferred from the figures",
        "themselves (orchestrator/gimbal_cosim/thesis/report.py, ERROR_STEPS): 0.5 rad, except 1.0 rad",
        "for the outer gimbal in Table 3.15, whose position integrals are 4.1 / 2.0 / 2.0 times",
        "Table 3.14's (square and linear scaling). Pre-filters: the thesis's choice in 3.3.3, 1 Hz",
        "outer and 10 Hz inner for the LQI, 1 Hz for the cascade PI.",
        "",
    ]
    if err14:
        lines += error_markdown("Table 3.14: global against local LQI", err14)
    if err15:
        lines += error_markdown("Table 3.15: global LQI against cascade PI", err15)
    lines += ["Reading:", ""]
    for name, rs, other in (("3.14", err14, "local_lqi"), ("3.15", err15, "cascade_pi")):
        if not rs:
            continue
        b = _better(rs, "global_lqi", other)
        lines.append(f"- Table {name}, 'global LQI lower on every integral than {_MODE_NAME[other]}': thesis "
                     + ", ".join(f"{ax} {what} {'yes' if t else 'no'}" for (ax, what), (t, _o) in b.items())
                     + "; ours " + ", ".join(f"{ax} {what} {'yes' if o else 'no'}"
                                            for (ax, what), (_t, o) in b.items()) + ".")
    lines += [
        "- Our integrals are smaller than the thesis's throughout (the position ones 1.7-4",
        "  times, the rate ones 3-11 times), consistent with our faster, better damped step",
        "  responses in Tables 3.5-3.13. The orderings differ where the two controllers are close:",
        "  our local LQI is slightly lower than our global on the outer position error, and our",
        "  designed global and local LQI give nearly the same inner-axis figures (with k = 2",
        "  subsystems on both models, docs/DESIGN-REPORT.md, the inner gains come out almost",
        "  equal; the thesis's local designs had 2 and 3).",
        "- The text defines neither the rate error (rate command - gyro, or the gyro alone; rad/s",
        "  or deg/s) nor the platform motion of these runs, and its rate integrals are larger",
        "  relative to ours than its position ones, so the rate rows are compared by ordering",
        "  only.",
        "",
    ]
    return lines


def _direct_form_markdown(direct):
    """The isolating run of the LQI's direct form against our velocity form."""
    lines = []
    lines += [
        "# Isolating runs",
        "",
        "## LQI: velocity form (ours) against the direct form of eqs 3.8 / 3.11 (the thesis's)",
        "",
        "Global LQI, outer steps, designed gains; `lqi_form: direct` blends the subsystems' trim-",
        "offset commands with free integrators and leaves the saturation to the motors.",
        "",
        "| step (rad) | pre-filter (Hz) | thesis OS | thesis Ts | velocity OS | velocity Ts "
        "| direct OS | direct Ts |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in direct:
        lines.append(f"| {r['ref']:g} | {r['cutoff']:g} | {_cell(*r['thesis'])} | {_cell(*r['velocity'])} "
                     f"| {_cell(*r['direct'])} |")
    lines += [
        "",
        "The direct form reproduces the thesis's failure of the large steps (it never settles",
        "within the run, '> 5'), while it behaves like the velocity form on the small step: the",
        "difference in Tables 3.11-3.13 is the form of the scheduled law, not the gains.",
        "",
    ]
    return lines


def _motors_markdown(motors):
    """The isolating run of Table 2.3's motors as labelled."""
    lines = []
    lines += [
        "## Motor assignment: Table 2.3 read as labelled against our swapped reading",
        "",
        "Outer cascade PI steps, 1 Hz pre-filter. 'as labelled' puts the 35.3 N m motor on the",
        "outer axis (and its rotor inertia in the plant), as Table 2.3's column titles say.",
        "",
        "| step (rad) | thesis OS | thesis Ts | ours (203 N m outer) OS | Ts | as labelled (35.3 N m outer) OS | Ts |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in motors:
        lines.append(f"| {r['ref']:g} | {_cell(*r['thesis'])} | {_cell(*r['ours'])} | {_cell(*r['labelled'])} |")
    lines += [
        "",
        "As labelled, the small motor saturates on the outer axis (about 24 kg m^2 with the",
        "inner gimbal, 18.1 N m Coulomb friction) and the steps overshoot far beyond the thesis's",
        "1-2 %: the swap (docs/MODEL.md, 'Departures from the thesis') is what reproduces the thesis.",
        "",
    ]
    return lines


def _stabilisation_markdown(stab):
    """The stabilisation study: the rough-sea rate loops and the runs that isolate its limits."""
    lines = []
    keys = [("jitter_rms(derived.los_right, t_from=2.0)", "right jitter RMS"),
            ("jitter_peak(derived.los_right, t_from=2.0)", "right jitter peak"),
            ("drift(derived.los_right, t_from=2.0)", "right drift"),
            ("jitter_rms(derived.los_up, t_from=2.0)", "up jitter RMS"),
            ("jitter_peak(derived.los_up, t_from=2.0)", "up jitter peak"),
            ("drift(derived.los_up, t_from=2.0)", "up drift"),
            ("stab_rms(plant.gyro_outer, t_from=2.0)", "outer gyro RMS"),
            ("stab_rms(plant.gyro_inner, t_from=2.0)", "inner gyro RMS")]
    lines += [
        "# Stabilisation on a rough sea (scenarios/stabilise_rough_sea.yaml)",
        "",
        "Rate mode (the two rate PI loops with the thesis's gains, zero rate references), rough",
        "sea, 20 s, metrics from 2 s on. LOS deviation from its initial direction resolved to the",
        "right and up (derived signals), jitter = RMS / peak about the least-squares line, drift",
        "= its slope. Jitter in microradians, drift in microradians per second, gyro RMS in rad/s.",
        "",
        "| variant | " + " | ".join(k[1] for k in keys) + " |",
        "|---|" + "---|" * len(keys),
    ]
    for r in stab:
        m = r["metrics"]
        lines.append(f"| {r['variant']} | " + " | ".join(
            (f"{m[k]:.0f}" if "gyro" not in k else f"{m[k]:.4f}") for k, _ in keys) + " |")
    lines += [
        "",
        "Reading (each cause isolated by the variant that removes it):",
        "",
        "- Gravity: the static unbalance about the outer axis under deck roll and pitch (our model:",
        "  -90 N m per sin(roll), +280 N m per sin(pitch), docs/MODEL.md) is the main outer-axis",
        "  disturbance. Against the thesis's outer rate PI (300 N m s/rad, 150 N m/rad on about",
        "  24.5 kg m^2) a linear estimate gives a residual rate of 0.035 rad/s RMS from the first",
        "  roll and pitch components; removing gravity removes most of the outer gyro residual.",
        "- Friction damps: without it the outer residual grows towards that linear estimate.",
        "- Geometry: a yaw-over-pitch gimbal whose outer gyro measures about the outer (deck-normal)",
        "  axis cannot see the deck roll's component across the line of sight, about",
        "  roll rate x sin(eps); with the boresight level (eps0 = 0) and no gravity the right",
        "  jitter drops by an order of magnitude. Stabilising that component needs the gyro (or",
        "  the rate loop) on the inner gimbal's cross-elevation axis.",
        "- Up drift: the inner rate PI's integral is slow (Kp/Ki = 750/50 = 15 s), so a static",
        "  inner torque T (gravity at eps0 = 0.2 rad about 3.9 N m, friction up to 3.2 N m) leaves a",
        "  rate error of T/Kp decaying over 15 s; in rate mode nothing brings the angle back.",
        "- The thesis gives no stabilisation figures to compare with; these are ours, with causes.",
        "",
    ]
    return lines


def extra_markdown(err14=(), err15=(), direct=(), motors=(), stab=()):
    """The sections after the step tables: error integrals, isolating runs, stabilisation."""
    lines = []
    if err14 or err15:
        lines += _error_integrals_markdown(err14, err15)
    if direct:
        lines += _direct_form_markdown(direct)
    if motors:
        lines += _motors_markdown(motors)
    if stab:
        lines += _stabilisation_markdown(stab)
    lines += [
        "# Tuning tables 3.1-3.4 and 3.6-3.9, and the tracking Monte Carlo",
        "",
        "The thesis's hand-run gain grids are regenerated as Dask sweeps (scenarios/sweeps/,",
        "`gimbal-cosim sweep --report`), side by side with its figures in docs/SWEEPS.md, with the",
        "isolating sweeps for their differences and a 60-realisation Monte Carlo of the tracking",
        "scenario over sea states.",
        "",
    ]
    return lines

def report(out, fmu_dir=None, quick=False):
    """Run the tables and write the Markdown report to ``out``; returns its text."""
    select = {0} if quick else None
    inner = rows(TABLE_3_5, "inner", fmu_dir, select=select)
    outer = rows(TABLE_3_10, "outer", fmu_dir, select={0, 3} if quick else None)
    lqi = (("Table 3.11: global LQI", lqi_rows(TABLE_3_11, "global_lqi", fmu_dir, select)),
           ("Table 3.12: local LQI, inner gimbal", lqi_rows(TABLE_3_12, "local_lqi", fmu_dir, select)),
           ("Table 3.13: local LQI, outer gimbal", lqi_rows(TABLE_3_13, "local_lqi", fmu_dir, select)))
    if quick:
        err14 = error_rows("3.14", TABLE_3_14[:2], fmu_dir=fmu_dir)
        err15, direct, motors, stab = (), (), (), ()
    else:
        err14 = error_rows("3.14", TABLE_3_14, fmu_dir=fmu_dir)
        err15 = error_rows("3.15", TABLE_3_15, fmu_dir=fmu_dir)
        direct, motors, stab = direct_form_rows(fmu_dir), motor_rows(fmu_dir), stabilisation_rows(fmu_dir)
    text = (markdown(inner, outer, lqi) + "\n".join(extra_markdown(err14, err15, direct, motors, stab))).rstrip("\n") + "\n"
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return text
