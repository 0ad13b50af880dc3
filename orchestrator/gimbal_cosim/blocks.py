"""``gimbal-cosim report blocks``: docs/BLOCKS.md, the FMU interface of every block.

The variable tables are generated from the built FMUs' modelDescription.xml
(names, causality, type, unit, start value, description), so they cannot
drift from the FMUs; the conventions and what a replacement must do are
written here, next to the generator, once per block.
"""
from pathlib import Path

from . import REPO_ROOT
from .build import FMUS, NATIVE_FMUS

#: Frames and signs shared by every block.
CONVENTIONS = """\
## Conventions shared by every block

- **Units**: SI (rad, rad/s, rad/s2, N.m, m, m/s, s, A, V); every Real variable
  carries its unit (FMI UnitDefinitions). Pixel quantities, flags and states are
  dimensionless ("1").
- **Earth frame** (inertial): x forward (north), y starboard (east), **z down**;
  the gimbal pivot is the origin and does not move.
- **Base (ship deck)**: yaw psi about z, then pitch theta about y, then roll phi about
  x (R_eB = Rz(psi) Ry(theta) Rx(phi)); the Euler-angle rates and accelerations are
  separate signals.
- **Gimbal angles**: the outer gimbal yaws by eta about the base z axis; the inner
  gimbal pitches by eps about the outer y axis. **Positive eps raises the
  boresight** (the inner x axis); positive eta turns it to starboard. eta is
  continuous (never wrapped).
- **Torques** act on the gimbal about the positive axis of its angle; the
  actuators' `tau_*` outputs are the net joint torques (motor minus friction).
- **Time**: a block's outputs after `fmi2DoStep(t, h)` belong to `t + h`; every
  block computes its outputs at initialisation from its parameters and inputs
  (the master propagates them before the first step), so outputs are
  `initial="exact"`.
- **Sample times**: a block's sample time is its communication step
  (the standard system: 1 ms for all, 20 ms for the tracker); all our blocks
  accept variable step sizes.
"""

#: Per block: role, wiring, and what a replacement must do.
NOTES = {
    "GimbalPlant": """\
The coupled nonlinear 2-DOF gimbal (docs/MODEL.md). Inputs: the net joint torques from
the actuators and the base motion from the environment. Outputs: encoder angles and
relative rates (to the actuators and the controller), gyro rates (inertial rate of the
outer gimbal about its z axis and of the inner gimbal about its y axis, with noise; to
the controller), the boresight unit vector and the inner gimbal's attitude quaternion
in the earth frame (to the tracker and the metrics). A replacement must integrate the
dynamics over the step with the torques held (zero-order hold) and the base motion as
given at the step's start, and keep `eta` continuous.""",
    "Actuators": """\
Both axes' brushed DC motors in torque-command mode with bearing and motor friction.
Inputs: torque commands from the controller, angles and relative rates from the plant.
Output `tau_outer`/`tau_inner` is the net joint torque the plant receives; the motor
torque, current, voltage and friction torques are diagnostics. Torque commands are
saturated at the motors' peak torques (203 N m outer, 35.3 N m inner by default). A
replacement must hold its inputs over the step.""",
    "Environment": """\
The world: ship deck motion (roll, pitch, yaw with exact rates and accelerations) and
the target aircraft (position and velocity, earth frame). No inputs; outputs are closed
form in time, so a step's outputs do not depend on the step sizes that led there.""",
    "Controller": """\
Per-axis control. Inputs: position references (from the scenario or the tracker),
encoder angles and gyro rates (from the plant), rate references and torque commands
for the rate and torque modes. Outputs: torque commands (to the actuators) and
diagnostics. The sample time is the communication step; the inputs are sampled at the
step's start and the outputs command the step that follows. A replacement in
`cascade_pi` mode must reproduce: position PI (Kp + Ki/s) on the pre-filtered
reference minus the encoder angle -> rate command; rate PI on the rate command minus
the gyro -> torque command; Tustin integration; the first-order pre-filter starting at
the measured angle. ControllerC.fmu (controller_src/native, docs/NATIVE.md) is such a
replacement, written in C.""",
    "ControllerC": """\
The controller's cascade_pi, rate and torque modes as a native C FMU (no Python inside;
controller_src/native, docs/NATIVE.md), with Controller.fmu's variables, value
references, units and defaults, less the LQI parameters. It stands in for a block from
another tool; its closed loop is bit-identical to Controller.fmu's.""",
    "Tracker": """\
The camera on the inner gimbal and the target tracker (docs/TRACKER.md). One step is
one camera frame (20 ms). Inputs: base attitude, encoder angles (to form the camera
attitude and convert detections to inertial directions) and the true target state
(only to render the frame). Outputs: pointing references for the controller
(`eta_ref`, `eps_ref`, exact yaw-then-pitch angles), the filter's estimate on the
thesis's picture plane (x starboard, y up, m, at `plane_range`) and as an earth point,
pixel error, detection flag, track state (0 acquiring, 1 tracking, 2 lost). A
replacement must output references that the controller can follow as position
references (base-relative gimbal angles) and hold them over its step.""",
}


def _fmt(value):
    if value is None:
        return ""
    text = str(value)
    return text if len(text) <= 24 else text[:21] + "..."


def block_section(name, fmu_path):
    """Markdown of one block: role, capabilities and its variable tables."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    cs = md.coSimulation
    lines = [f"## {name} (`fmus/{Path(fmu_path).name}`)", "", md.description or "", "",
             NOTES.get(name, ""), "",
             f"modelIdentifier `{cs.modelIdentifier}`; can get/set FMU state: "
             f"{'yes' if cs.canGetAndSetFMUstate else 'no'}; serialize: "
             f"{'yes' if cs.canSerializeFMUstate else 'no'}; variable step sizes: "
             f"{'yes' if cs.canHandleVariableCommunicationStepSize else 'no'}.", ""]
    for causality, title in (("input", "Inputs"), ("output", "Outputs"), ("parameter", "Parameters")):
        rows = [v for v in md.modelVariables if v.causality == causality]
        if not rows:
            continue
        lines += [f"### {title} ({len(rows)})", "", "| name | type | unit | start | description |",
                  "|---|---|---|---|---|"]
        for v in rows:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
            desc = (v.description or "").replace("|", "/")
            lines.append(f"| `{v.name}` | {v.type} | {unit} | {_fmt(v.start)} | {desc} |")
        lines.append("")
    return lines


def markdown(fmu_dir):
    """The whole of docs/BLOCKS.md for the FMUs in ``fmu_dir``."""
    lines = ["# The blocks' FMU interfaces", "",
             "Generated by `gimbal-cosim report blocks` (orchestrator/gimbal_cosim/blocks.py) from the",
             "built FMUs' modelDescription.xml; do not edit, rerun. Enough to build a replacement of any",
             "block: wire it as scenarios/systems/*.yaml do, and swap it in by naming its FMU in a",
             "scenario (`instances: {controller: {fmu: path/to/Other.fmu}}`).", "", CONVENTIONS]
    for name in [spec.name for spec in FMUS] + list(NATIVE_FMUS):
        path = Path(fmu_dir) / f"{name}.fmu"
        if path.is_file():
            lines += block_section(name, path)
    return "\n".join(lines).rstrip() + "\n"


def report(out, fmu_dir=REPO_ROOT / "fmus"):
    text = markdown(fmu_dir)
    Path(out).write_text(text)
    return text
