"""One exception hierarchy for the whole project.

Every error the project raises on purpose derives from :class:`GimbalCosimError`
and from the built-in exception it refines, so callers may catch either
(python-control's ``ControlDimension(ValueError)`` pattern).
"""


class GimbalCosimError(Exception):
    """Base class of every error raised on purpose by gimbal-cosim."""


class ParameterError(GimbalCosimError, ValueError):
    """A model parameter is out of its physical range or malformed.

    Parameters
    ----------
    problems : list of (str, str)
        ``(parameter name, what is wrong)`` pairs; all problems found, not
        only the first.
    """

    def __init__(self, problems, where=""):
        self.problems = list(problems)
        self.where = where
        head = f"{where}: " if where else ""
        lines = [f"{name}: {why}" for name, why in self.problems]
        if len(lines) == 1:
            msg = head + "invalid parameter " + lines[0]
        else:
            msg = head + f"{len(lines)} invalid parameters:\n  " + "\n  ".join(lines)
        super().__init__(msg)


class ModelStateError(GimbalCosimError, RuntimeError):
    """A model was used out of order (stepped before initialisation, ...)."""


class BuildError(GimbalCosimError, RuntimeError):
    """A block's FMU could not be built, or a block's build declaration is wrong."""
