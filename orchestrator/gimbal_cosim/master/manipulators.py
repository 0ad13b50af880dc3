"""Manipulators of an execution (libcosim's manipulator role): the scenario's event player."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


class Manipulator:
    """Base manipulator: ``before_step`` runs before the macro step at ``tick``."""

    def before_step(self, execution, tick):
        pass


class EventPlayer(Manipulator):
    """Plays the scenario's time events (libcosim's scenario vocabulary).

    ``override`` replaces a variable's value, ``bias`` adds to it, ``reset``
    removes either. On an input the manipulated value is what the FMU is given
    from the event's tick on (instead of, or added to, the connected or start
    value); on an output it is what connections and the recorder see, from
    the event's tick on (for an instance slower than the base step: from the
    first of its outputs published to the others after the event's tick).
    """

    def __init__(self, events):
        self.events = sorted(events, key=lambda e: e.tick)
        self.next = 0

    def before_step(self, execution, tick):
        events = self.events
        while self.next < len(events) and events[self.next].tick <= tick:
            self._apply(execution, events[self.next])
            self.next += 1

    @staticmethod
    def _apply(execution, e):
        inst = execution.instances[e.instance]
        if e.variable in inst.in_index and inst.resolved.variables[e.variable].causality == "input":
            pos = inst.in_index[e.variable]
            if e.action == "reset":
                inst.in_mods.pop(pos, None)
                if pos not in inst.linked:
                    inst.inp.values[pos] = inst.fixed[pos]
            else:
                inst.in_mods[pos] = (e.action, float(e.value))
                if pos not in inst.linked:
                    inst.inp.values[pos] = (float(e.value) if e.action == "override"
                                            else inst.fixed[pos] + float(e.value))
        elif inst.n > 1:
            # a slower instance's outputs are read when published to the others:
            # the manipulation applies to the first published after this tick
            pos = inst.out_index[e.variable]
            if e.action == "reset":
                inst.out_mods.pop(pos, None)
            else:
                inst.out_mods[pos] = (e.action, float(e.value))
        else:
            pos = inst.out_index[e.variable]
            vals = inst.out.values
            if not inst.out_mods:
                inst.raw_out = list(vals)  # nothing manipulated yet: these are raw
            raw = inst.raw_out[pos]
            if e.action == "reset":
                inst.out_mods.pop(pos, None)
                vals[pos] = raw
            else:
                inst.out_mods[pos] = (e.action, float(e.value))
                vals[pos] = float(e.value) if e.action == "override" else raw + float(e.value)

@dataclass(frozen=True)
class EventAction:
    """What a scenario event does to its variable.

    Attributes
    ----------
    name : str
        The action's name in a scenario file (``events[i].action``).
    takes_value : bool
        Whether the event carries a ``value`` (override, bias) or must not (reset).
    modify : callable or None
        ``modify(v, value) -> float``: the manipulated value from the unmanipulated
        value ``v`` and the event's ``value`` (both in the variable's unit); ``None``
        when the action removes the variable's modifier.
    """

    name: str
    takes_value: bool
    modify: Callable[[float, float], float] | None


def _override(v: float, value: float) -> float:
    return value


def _bias(v: float, value: float) -> float:
    return v + value


#: The event actions by name: ``override`` replaces the value, ``bias`` adds to it,
#: ``reset`` removes either.
ACTIONS: dict[str, EventAction] = {a.name: a for a in (
    EventAction("override", True, _override),
    EventAction("bias", True, _bias),
    EventAction("reset", False, None),
)}
