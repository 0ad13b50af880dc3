"""Code shared by every gimbal-cosim FMU: the exception hierarchy and the thin
pythonfmu slave base class.

Modules: :mod:`.errors` (the exceptions), :mod:`.params` (parameter tables
merged and checked), :mod:`.enumerations` (choices as FMI Enumeration
types), :mod:`.units` (the units and their SI definitions),
:mod:`.block_model` (the one step signature), :mod:`.fmu_slave` (the
pythonfmu base class), :mod:`.host_exit` (pythonfmu's interpreter reset
ordered before its library's statics die at exit) and :mod:`.fmu_front` (a
failure the slave reports made the FMI call's fmi2Error by the FMU's front
library).

This package is bundled into each FMU (pythonfmu project files), so it must not
import anything from the orchestrator.
"""
from .errors import (
    BuildError,
    GimbalCosimError,
    ParameterError,
    ModelStateError,
)

__all__ = ["GimbalCosimError", "ParameterError", "ModelStateError", "BuildError"]
