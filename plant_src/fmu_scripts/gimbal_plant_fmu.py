"""pythonfmu script of the GimbalPlant FMU: registration only, physics in gimbal_plant."""
from gimbal_common.fmu_slave import GimbalSlave
from gimbal_plant import INPUTS, OUTPUTS, PARAMETERS, PlantModel
from gimbal_plant.params import RANGES
from gimbal_plant.model import N_STEP_OUTPUTS


class GimbalPlant(GimbalSlave):
    """FMU 2.0 co-simulation slave of the coupled 2-DOF gimbal."""

    description = ("Coupled nonlinear 2-DOF (yaw/pitch) gimbal on a moving base: Newton-Euler "
                   "dynamics with full inertia tensors, static and dynamic mass unbalance, "
                   "end stops, gyro noise (gimbal-cosim, thesis Ch. 2)")

    # boresight, quaternion, energy, stop torque: computed when read (a master that
    # records them at 100 Hz does not pay for them at 1 kHz)
    lazy_outputs = tuple(v[0] for v in OUTPUTS[N_STEP_OUTPUTS:])

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.declare(PARAMETERS, INPUTS, OUTPUTS, ranges=RANGES)

    def build_model(self, params):
        return PlantModel(params)

    def step(self, current_time, step_size):
        self.write_step_outputs(self.model.advance(current_time, step_size, self.read_inputs(self)))

    def refresh_lazy(self):
        self.__dict__.update(zip(self.lazy_outputs, self.model.state_outputs()))
