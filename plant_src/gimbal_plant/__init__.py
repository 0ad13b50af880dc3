"""Coupled nonlinear 2-DOF (yaw/pitch) gimbal on a moving base (thesis Ch. 2).

Modules
-------
params      documented defaults (thesis Table 2.4, as docs/MODEL.md reads it) and validation
kinematics  base (ship) angular velocity, acceleration and gravity in the base frame
dynamics    mass matrix M(eps), bias and gravity terms, accelerations, energy, sensors
model       :class:`PlantModel`, the fixed-step integrator the FMU wraps

Every equation is written once, as arithmetic on numbers, so it runs on Python
floats (the FMU) and on NumPy arrays (trim grids, linearisation) alike.
"""
from .params import PARAMETERS, DEFAULTS, validate
from .model import PlantModel, INPUTS, OUTPUTS, INPUT_NAMES, OUTPUT_NAMES

__all__ = ["PARAMETERS", "DEFAULTS", "validate", "PlantModel", "INPUTS", "OUTPUTS", "INPUT_NAMES", "OUTPUT_NAMES"]
