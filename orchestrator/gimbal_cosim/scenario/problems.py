"""Problems found in a scenario or sweep file, each at its file, line and field,
collected and raised together.

A place is ``(file, line)``, or ``(file, line, label)`` for a value that an
override (:mod:`gimbal_cosim.scenario.overrides`) put into the document: a
problem found there is reported under the override's label (``grid.plant.g``)
instead of the field it landed in, since that is what its author wrote.
"""
from dataclasses import dataclass

from gimbal_common.errors import GimbalCosimError

#: A place in a file: ``(file, line)`` or ``(file, line, label)``.
Where = tuple


#: Characters of a problem's message (or field) beyond which it is cut.
MAX_MESSAGE = 1000


def _cut(text: str) -> str:
    if len(text) <= MAX_MESSAGE:
        return text
    return f"{text[:MAX_MESSAGE - 100]} ... ({len(text)} characters in all)"


class ScenarioError(GimbalCosimError, ValueError):
    """One or more problems in a scenario; ``problems`` lists them all."""

    def __init__(self, problems: "list[Problem]"):
        self.problems = list(problems)
        lines = [str(p) for p in self.problems]
        n = len(lines)
        super().__init__(f"{n} problem{'s' if n != 1 else ''} in the scenario:\n  " + "\n  ".join(lines))


@dataclass(frozen=True)
class Problem:
    """A problem at ``where = (file, line)`` in ``field``."""

    where: tuple | None
    field: str
    message: str

    def __str__(self) -> str:
        f, line = self.where[:2] if self.where else ("?", 0)
        place = f"{f}:{line}" if line else str(f)   # line 0: the file as a whole
        return f"{place}: {self.field}: {self.message}"


class Problems:
    """Collects problems; :meth:`raise_if_any` raises them together."""

    def __init__(self):
        self.items: list[Problem] = []

    def add(self, where: Where | None, fld: str, message: str) -> None:
        """Add a problem; an override's place (three items) names the override's label as the field.

        A message or field longer than :data:`MAX_MESSAGE` characters (one
        quoting a huge value) is cut there, saying how long it was.
        """
        if where is not None and len(where) > 2:
            where, fld = tuple(where[:2]), where[2]
        self.items.append(Problem(where, _cut(str(fld)), _cut(message)))

    def raise_if_any(self) -> None:
        """Raise :class:`ScenarioError` with every problem collected, if there is one."""
        if self.items:
            raise ScenarioError(self.items)


__all__ = ["Problem", "Problems", "ScenarioError", "Where"]
