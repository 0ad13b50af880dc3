"""Problems found in a scenario or sweep file, each at its file, line and field,
collected and raised together."""
from dataclasses import dataclass

from gimbal_common.errors import GimbalCosimError


class ScenarioError(GimbalCosimError, ValueError):
    """One or more problems in a scenario; ``problems`` lists them all."""

    def __init__(self, problems):
        self.problems = list(problems)
        lines = [str(p) for p in self.problems]
        n = len(lines)
        super().__init__(f"{n} problem{'s' if n != 1 else ''} in the scenario:\n  " + "\n  ".join(lines))


@dataclass(frozen=True)
class Problem:
    """A problem at ``file:line`` in ``field``."""

    where: tuple
    field: str
    message: str

    def __str__(self):
        f, line = self.where if self.where else ("?", 0)
        return f"{f}:{line}: {self.field}: {self.message}"


class Problems:
    """Collects problems; :meth:`raise_if_any` raises them together."""

    def __init__(self):
        self.items = []

    def add(self, where, fld, message):
        self.items.append(Problem(where, fld, message))

    def raise_if_any(self):
        if self.items:
            raise ScenarioError(self.items)


__all__ = ["Problem", "Problems", "ScenarioError"]
