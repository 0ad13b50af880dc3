"""How the Actuators FMU is built (gimbal_build); not bundled into the FMU."""
from pathlib import Path

from gimbal_actuators.params import DEFAULTS
from gimbal_build.python_fmu import FmuSpec, package_dir

HERE = Path(__file__).resolve().parent

NOTES = f"""\
Both axes' brushed DC motors in torque-command mode with bearing and motor friction.
Inputs: torque commands from the controller, angles and relative rates from the plant.
Output `tau_outer`/`tau_inner` is the net joint torque the plant receives; the motor
torque, current, voltage and friction torques are diagnostics. Torque commands are
saturated at the motors' peak torques ({DEFAULTS["T_peak_outer"]:g} N m outer, \
{DEFAULTS["T_peak_inner"]:g} N m inner by default). A
replacement must hold its inputs over the step."""

BUILD = FmuSpec(name="Actuators", script=HERE.parent / "fmu_scripts/gimbal_actuators_fmu.py",
                packages=(HERE, package_dir("gimbal_common")), order=20, notes=NOTES)
