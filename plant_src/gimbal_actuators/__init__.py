"""Actuator physics of the two-axis gimbal: brushed DC motors with a digital
PI current loop, torque ripple and saturation, and Dahl / LuGre friction.

Plain Python floats and :mod:`math` only (the equations are meant to be ported
to C); the FMU wrapper registers :data:`PARAMETERS`, :data:`INPUTS` and
:data:`OUTPUTS` and calls :meth:`ActuatorModel.step` (``step(t, h, u)``, the
:class:`gimbal_common.block_model.BlockModel` protocol).
"""
from .friction import dahl_torque, dahl_update, lugre_torque, lugre_update, stribeck
from .model import INPUTS, OUTPUT_NAMES, OUTPUTS, ActuatorModel
from .motor import (current_command, current_loop_substeps, current_pi_gains,
                    motor_torque, substeps)
from .params import AXES, DEFAULTS, FRICTION_MODELS, PARAMETERS, axis_params, validate

__all__ = [
    "ActuatorModel", "INPUTS", "OUTPUTS", "OUTPUT_NAMES",
    "PARAMETERS", "DEFAULTS", "AXES", "FRICTION_MODELS", "validate", "axis_params",
    "stribeck", "dahl_update", "dahl_torque", "lugre_update", "lugre_torque",
    "substeps", "current_pi_gains", "current_command", "current_loop_substeps",
    "motor_torque",
]
