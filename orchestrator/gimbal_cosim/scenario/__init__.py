"""Scenario files: loading with ``include`` merging and structural checks
(:mod:`.loader`), the specs they become (:mod:`.specs`), the checks against
the FMUs' model descriptions that give a runnable system (:mod:`.system`),
and the problems found on the way, all reported at once (:mod:`.problems`).
"""
from .loader import load_scenario, parse_connection, parse_signal
from .problems import Problem, Problems, ScenarioError
from .specs import Scenario
from .system import ResolvedInstance, System, resolve

__all__ = ["load_scenario", "parse_signal", "parse_connection", "Problem", "Problems", "ScenarioError",
           "Scenario", "System", "ResolvedInstance", "resolve"]
