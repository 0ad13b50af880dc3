"""The design pipeline's exception (the project's hierarchy, gimbal_common.errors)."""
from gimbal_common.errors import GimbalCosimError


class DesignError(GimbalCosimError, ValueError):
    """The design cannot be carried out (a subsystem is not stabilisable, a bad option, ...)."""
