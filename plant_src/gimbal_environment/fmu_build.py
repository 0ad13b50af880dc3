"""How the Environment FMU is built (gimbal_build); not bundled into the FMU."""
from pathlib import Path

from gimbal_build.python_fmu import FmuSpec, package_dir

HERE = Path(__file__).resolve().parent

NOTES = """\
The world: ship deck motion (roll, pitch, yaw with exact rates and accelerations) and
the target aircraft (position and velocity, earth frame). No inputs; outputs are closed
form in time, so a step's outputs do not depend on the step sizes that led there."""

BUILD = FmuSpec(name="Environment", script=HERE.parent / "fmu_scripts/gimbal_environment_fmu.py",
                packages=(HERE, package_dir("gimbal_common")), order=30, notes=NOTES)
