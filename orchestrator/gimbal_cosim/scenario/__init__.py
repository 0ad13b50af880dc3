"""Scenario files: the merged document of a file and its includes, read once per
process (:mod:`.document`), in-memory overrides that keep their provenance
(:mod:`.overrides`), one parser per section (:mod:`.sections`, with the field
checks of :mod:`.fields`) called by :func:`load_scenario` (:mod:`.loader`), the
specs they give (:mod:`.specs`), the checks against the FMUs' model
descriptions that give a runnable system (:mod:`.system`), and the problems
found on the way, all reported at once (:mod:`.problems`, over the marked YAML
of :mod:`.yamlmarks`), within the limits on what a file may hold (:mod:`.limits`).
"""
from .fields import parse_connection, parse_signal
from .limits import Limits, set_limits
from .loader import load_scenario
from .overrides import OverrideError, Overrides
from .problems import Problem, Problems, ScenarioError
from .specs import Scenario
from .system import ResolvedInstance, System, resolve

__all__ = ["load_scenario", "Overrides", "OverrideError", "parse_signal", "parse_connection", "Problem", "Problems",
           "ScenarioError", "Scenario", "System", "ResolvedInstance", "resolve", "Limits", "set_limits"]
