"""Code shared by every gimbal-cosim FMU: the exception hierarchy and the thin
pythonfmu slave base class.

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
