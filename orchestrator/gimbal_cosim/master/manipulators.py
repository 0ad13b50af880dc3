"""Manipulators of an execution (libcosim's manipulator role): the scenario's event player."""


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

#: What an event does to its variable: ``override`` replaces the value, ``bias`` adds to it, ``reset`` removes either.
ACTIONS = ("override", "bias", "reset")
