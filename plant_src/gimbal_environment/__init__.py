"""Ship (gimbal base) motion generator: the Environment FMU's physics.

Modules
-------
params  documented defaults (preset, scale, seed, custom components) and validation
motion  presets, seeded phases, closed-form evaluation and the Table 2.6 margins
model   :class:`EnvironmentModel`, what the FMU wraps

Plain Python floats and :mod:`math` in the stepping path; :func:`motion.evaluate`
also takes NumPy arrays of times (``xp=numpy``).
"""
from .model import INPUTS, INPUT_NAMES, OUTPUTS, OUTPUT_NAMES, EnvironmentModel
from .motion import (PRESET_NAMES, PRESETS, TABLE_2_6_BOUNDS, evaluate, peak_values,
                     random_phases, realise, table_2_6_margins)
from .params import DEFAULTS, PARAMETERS, components, validate

__all__ = [
    "EnvironmentModel", "INPUTS", "INPUT_NAMES", "OUTPUTS", "OUTPUT_NAMES",
    "PARAMETERS", "DEFAULTS", "validate", "components",
    "PRESET_NAMES", "PRESETS", "TABLE_2_6_BOUNDS", "evaluate", "peak_values",
    "random_phases", "realise", "table_2_6_margins",
]
