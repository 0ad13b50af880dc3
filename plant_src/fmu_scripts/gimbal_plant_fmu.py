"""pythonfmu script of the GimbalPlant FMU: registration only, physics in gimbal_plant."""
from gimbal_common.fmu_slave import GimbalSlave
from gimbal_plant import INPUTS, OUTPUTS, PARAMETERS, PlantModel


class GimbalPlant(GimbalSlave):
    """FMU 2.0 co-simulation slave of the coupled 2-DOF gimbal."""

    description = ("Coupled nonlinear 2-DOF (yaw/pitch) gimbal on a moving base: Newton-Euler "
                   "dynamics with full inertia tensors, static and dynamic mass unbalance, "
                   "end stops, gyro noise (gimbal-cosim, thesis Ch. 2)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.declare(PARAMETERS, INPUTS, OUTPUTS)

    def build_model(self, params):
        return PlantModel(params)

    def publish(self):
        self.write_outputs(self.model.observe(self.read_inputs(self)))

    def step(self, current_time, step_size):
        self.write_outputs(self.model.step(step_size, self.read_inputs(self)))
