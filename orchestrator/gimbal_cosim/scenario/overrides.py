"""Overrides: changes to a scenario made in memory, each remembering where it was written.

A sweep variant, a thesis-report run or a caller of the Python API loads a
base scenario with :class:`Overrides` instead of writing a scenario file that
includes it. Each override is a key, a value and a place ``(file, line,
label)``; the value goes into the merged document at that place, so every
problem it causes (a value of the wrong type, a ``stop_time`` off the base-step
grid) is reported there, under the label (``sweep.yaml:12:
grid.controller.Kp_pos_outer: is Real, got 'x'``), and every problem of the
base at the base's own file and line.

Keys (docs/SCENARIOS.md, "Overrides"):

``instance.variable``
    A parameter or the start value of an input: the FMU's model description
    decides which (``parameters`` or ``start``), as :func:`target` reads it.
``instance.step``, ``instance.separate_process``, ``instance.fmu``
    An instance key; ``instance.parameters.name`` and ``instance.start.name``
    name the section explicitly.
``stop_time``, ``record.interval``, ``events[0].value``, ``expect.metrics[1].r``, ...
    Any field of the document, written as the problems name it: a top-level
    key, then ``.key`` into mappings and ``[i]`` into lists (the item must exist).

A value replaces what is there (a mapping or list too, whole); a key new to
its mapping is added after the mapping's own, as an including file's would be.
"""
import re
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path

from .fields import fmu_path
from .problems import Problems, Where
from .sections import INSTANCE_KEYS, TOP_KEYS
from .system import model_variables, setting_problem, setting_section
from .yamlmarks import MarkedDict, MarkedList, marked

#: Keys whose values are times or steps (s): an integer given for them is that float.
_REAL_KEYS = (("stop_time",), ("start_time",), ("algorithm", "base_step"), ("record", "interval"))
_SEGMENT = re.compile(r"\.([^.\[\]]+)|\[(\d+)\]")


class OverrideError(ValueError):
    """An override that cannot be placed; the message says why (reported as a problem)."""


@dataclass(frozen=True)
class Overrides:
    """Overrides of a scenario: key -> ``(value, where)``, applied in this order.

    ``where`` is ``(file, line, label)``: the place the value was written and
    the field name under which its problems are reported. Picklable, so a sweep
    ships it to its workers.
    """

    entries: dict = field(default_factory=dict)

    @classmethod
    def of(cls, values: dict, file: str = "<overrides>", line: int = 0) -> "Overrides":
        """Overrides given in code: every value at ``file:line``, labelled by its key."""
        return cls({k: (v, (str(file), line, k)) for k, v in values.items()})

    def values(self) -> dict:
        """``{key: value}``."""
        return {k: v for k, (v, _w) in self.entries.items()}

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self):
        return iter(self.entries)


@dataclass(frozen=True)
class Target:
    """Where an override key goes: a path into the document and the FMI type of the value
    (None when the key is no FMU variable's and not a time)."""

    path: tuple
    type: str = None


def target(key: str, instances: Collection[str] | None,
           variables: Callable[[str], tuple | None]) -> Target | None:
    """The place in the document an override ``key`` sets.

    The one reading of override keys: :func:`apply` places overrides with it,
    and a sweep checks its keys against the base scenario with it.

    Parameters
    ----------
    key : str
    instances : collection of str or None
        The scenario's instance names; None checks only the key's form
        (a sweep whose base scenario is broken) and places no instance key.
    variables : callable
        ``variables(instance) -> (fmu file name, {name: ModelVariable})``, or
        None when the FMU cannot be read (its own problem is reported elsewhere).

    Returns
    -------
    Target or None
        None when the section of ``instance.variable`` cannot be known (the FMU unreadable).

    Raises
    ------
    OverrideError
        A malformed key, an unknown instance, a variable the FMU lacks or one
        that cannot be set.
    """
    m = re.match(r"[^.\[\]]+", key) if isinstance(key, str) else None
    if m is None or " " in key:
        raise OverrideError("an override is a scenario key (stop_time, events[0].value, ...), "
                            f"'instance.variable' or 'instance.step', got {key!r}")
    head = m.group(0)
    if head == "include":
        raise OverrideError("include cannot be overridden")
    rest = key[len(head):]
    if head in TOP_KEYS and head != "instances":
        path = (head,) + _segments(key, rest)
        return Target(path, "Real" if path in _REAL_KEYS else None)
    if head == "instances":
        head, _, rest = rest[1:].partition(".") if rest.startswith(".") else ("", "", "")
        rest = "." + rest if rest else ""
    return _instance_target(key, head, rest, instances, variables)


def _segments(key: str, rest: str) -> tuple:
    """``.a[0].b`` as ``("a", 0, "b")``."""
    out, pos = [], 0
    for m in _SEGMENT.finditer(rest):
        if m.start() != pos:
            break
        out.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    if pos != len(rest):
        raise OverrideError(f"not a path of keys and [index]es: {key!r}")
    return tuple(out)


def _instance_target(key: str, inst: str, rest: str, instances, variables) -> Target | None:
    if not inst or not rest.startswith(".") or len(rest) < 2:
        raise OverrideError(f"an override of an instance is 'instance.variable' or 'instance.step', got {key!r}")
    if instances is None:
        return None
    if inst not in instances:
        raise OverrideError(f"the scenario has no instance {inst!r} (it has: {', '.join(map(str, instances))})")
    sub = rest[1:]
    section, dot, var = sub.partition(".")
    if section in ("parameters", "start") and dot and var:
        return _variable_target(inst, var, section, variables)
    if sub in INSTANCE_KEYS and sub not in ("parameters", "start"):
        return Target(("instances", inst, sub), "Real" if sub == "step" else None)
    return _variable_target(inst, sub, None, variables)


def _variable_target(inst: str, var: str, section: str | None, variables) -> Target | None:
    found = variables(inst)
    if found is None:
        return Target(("instances", inst, section, var)) if section else None
    fmu_name, vs = found
    v = vs.get(var)
    if v is None:
        raise OverrideError(f"{fmu_name} (instance {inst}) has no variable {var!r}")
    why = setting_problem(v, section)
    if why is not None:
        raise OverrideError(f"{inst}.{var} {why}")
    return Target(("instances", inst, section or setting_section(v), var), v.type)


def apply(doc: MarkedDict, overrides: Overrides, problems: Problems,
          fmu_dir: str | Path | None = None) -> MarkedDict:
    """The document with ``overrides`` set into it (a new mapping; ``doc`` is left as it is).

    An override that cannot be placed is a problem at its own place; the
    others are applied.

    Parameters
    ----------
    fmu_dir : Path, optional
        Where the instances' FMUs are taken from (as the loader does), for the
        model descriptions that place ``instance.variable`` keys.
    """
    inst_map = doc.get("instances")
    inst_map = inst_map if isinstance(inst_map, MarkedDict) else MarkedDict()

    def variables(inst):
        spec = inst_map.get(inst)
        path = fmu_path(spec, fmu_dir) if isinstance(spec, MarkedDict) else None
        return model_variables(path) if path is not None else None

    for key, (value, where) in overrides.entries.items():
        try:
            t = target(key, list(inst_map), variables)
            if t is not None:
                doc = _set(doc, t.path, marked(value, where), where, "")
        except OverrideError as exc:
            problems.add(where, str(key), str(exc))
    return doc


def _set(node, path: tuple, value, where: Where, done: str):
    """A copy of ``node`` with ``value`` at ``path``; the containers off the path are shared."""
    head, rest = path[0], path[1:]
    here = f"{done}[{head}]" if isinstance(head, int) else f"{done}.{head}" if done else head
    if isinstance(head, int):
        if not isinstance(node, MarkedList) or not 0 <= head < len(node):
            raise OverrideError(f"{done} has no item [{head}]"
                                + (f" (it has {len(node)})" if isinstance(node, list) else ""))
        out = MarkedList(node, where=node.where)
        out.item_where = list(node.item_where)
        out[head] = _set(node[head], rest, value, where, here) if rest else value
        if not rest:
            out.item_where[head] = where
        return out
    if not isinstance(node, MarkedDict):
        raise OverrideError(f"{done} is not a mapping")
    out = MarkedDict(node, where=node.where)
    out.key_where = dict(node.key_where)
    if rest:
        child = node.get(head)
        if child is None and isinstance(rest[0], str):
            child = MarkedDict(where=where)
        out[head] = _set(child, rest, value, where, here)
        out.key_where.setdefault(head, where)
    else:
        out[head] = value
        out.key_where[head] = where
    return out


__all__ = ["Overrides", "OverrideError", "Target", "target", "apply"]
