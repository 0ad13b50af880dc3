"""pythonfmu script of the Actuators FMU: registration only, physics in gimbal_actuators."""
from gimbal_common.fmu_slave import GimbalSlave
from gimbal_actuators import INPUTS, OUTPUTS, PARAMETERS, ActuatorModel
from gimbal_actuators.params import RANGES


class Actuators(GimbalSlave):
    """FMU 2.0 co-simulation slave of both axes' motors, current loops and friction."""

    description = ("Brushed DC motors in torque-command mode with digital current loops, voltage "
                   "limit, torque ripple and saturation, plus Dahl/LuGre bearing friction and "
                   "motor Coulomb friction, both axes (gimbal-cosim, thesis 2.3-2.4)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.declare(PARAMETERS, INPUTS, OUTPUTS, ranges=RANGES)

    def build_model(self, params):
        return ActuatorModel(params)
