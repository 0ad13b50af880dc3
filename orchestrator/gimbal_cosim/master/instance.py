"""One running FMU instance in the execution, its preallocated exchange
arrays, and the interfaces the execution's other parts use.

* The algorithm steps it: :meth:`Instance.pull` (connected outputs and
  input modifiers into the input arrays), :meth:`~Instance.push`,
  :meth:`~Instance.do_step`, :meth:`~Instance.stepped`,
  :meth:`~Instance.publish`, and the initialisation calls.
* Observers read it as libcosim's ``observable``: :meth:`Instance.reader`
  gives where a variable's value is, once, before the run.
* Manipulators act on it as libcosim's ``manipulable``:
  :meth:`Instance.set_input_modifier`, :meth:`~Instance.set_output_modifier`,
  :meth:`~Instance.clear_modifier`.
* The execution saves and restores it (:meth:`Instance.save_state`).

Per macro step no dictionaries or names are looked up: every instance has,
per kind of value it exchanges (:data:`gimbal_cosim.master.values.KINDS`:
Real, Integer for Integer and Enumeration, Boolean, String), one ctypes
input array and one output array (plus, for an instance slower than the
base step, copies for what the others and the recorder see), and
connections are ``(destination index, source array, source index)`` triples
within one kind.
"""
from __future__ import annotations

import ctypes
import math
from collections.abc import Callable, Collection, Sequence
from typing import Any, NamedTuple

from gimbal_common.errors import GimbalCosimError

from .errors import NonFiniteError, SlaveError
from .slave import AbstractSlave
from .values import KIND_OF, KINDS, start_value, stored, to_value
from ..timebase import Nanoseconds, seconds

#: A modifier: the manipulated value from the unmanipulated one, both as the
#: variable's kind stores them (:func:`gimbal_cosim.master.values.stored`).
Modifier = Callable[[Any], Any]


def _copier(kind: str) -> Callable[[ctypes.Array, ctypes.Array], None]:
    """``copy(dst, src)`` of two equal arrays of ``kind``: their memory for numbers, the
    strings themselves for String (a pointer copy would outlive the strings)."""
    if kind == "String":
        def copy(dst, src):
            dst[:] = src[:]
    else:
        def copy(dst, src):
            ctypes.memmove(dst, src, ctypes.sizeof(src))
    return copy


class _Outputs:
    """An instance's outputs of one kind, as read from the FMU and as the others and observers see them.

    ``port`` holds the outputs, the live ones first, then those observed,
    then the rest when the instance reads only what it needs (``split``);
    ``live`` and ``rec`` are the parts read after every step and when an
    observer samples; ``coupled`` and ``recorded`` what the others and the
    observers see (``port.values`` itself for a one-base-step instance).
    """

    __slots__ = ("kind", "names", "index", "port", "live", "rec", "n_read", "coupled", "recorded",
                 "raw", "mods", "mod_list", "copy")

    def __init__(self, kind: str, names: list[str], slave: AbstractSlave, n: int,
                 live: Collection[str] | None, observed: Collection[str], split: bool):
        split = split and kind != "String"
        if split:  # the live outputs first, then those observed, then the rest (each in FMU order)
            rank = {v: 0 if v in live else 1 if v in observed else 2 for v in names}
            names = sorted(names, key=rank.__getitem__)
        self.kind = kind
        self.names = names
        self.index = {v: i for i, v in enumerate(names)}
        self.port = slave.port(names, kind)
        if split:
            n_live = sum(1 for v in names if rank[v] == 0)
            n_rec = sum(1 for v in names if rank[v] == 1)
            self.live = self.port.part(0, n_live)
            self.rec = self.port.part(n_live, n_live + n_rec) if n_rec else None
        else:
            self.live, self.rec = self.port, None
        self.n_read = self.live.n + (self.rec.n if self.rec is not None else 0)
        if n > 1:
            self.coupled = self.port.new_values()
            self.recorded = self.port.new_values()
        else:
            self.coupled = self.recorded = self.port.values
        self.raw = self.port.new_values()   # the outputs before manipulation, while modifiers exist
        self.mods = {}                      # position -> modifier
        self.mod_list = ()                  # (position, modifier)
        self.copy = _copier(kind)


class _Inputs:
    """An instance's inputs of one kind that the master writes: connected or manipulated."""

    __slots__ = ("kind", "names", "index", "links", "linked", "fixed", "mods", "mod_list", "port")

    def __init__(self, kind: str):
        self.kind = kind
        self.names = []
        self.index = {}
        self.links = []      # (dst position, source values array, source position)
        self.linked = set()  # positions fed by a connection
        self.fixed = {}      # unconnected position -> its unmanipulated value
        self.mods = {}       # position -> modifier
        self.mod_list = ()   # (position, unmanipulated value or None if connected, modifier)
        self.port = None

    def add(self, name: str) -> int:
        if name not in self.index:
            self.index[name] = len(self.names)
            self.names.append(name)
        return self.index[name]

    def rebuild(self) -> None:
        self.mod_list = tuple((pos, None if pos in self.linked else self.fixed[pos], modify)
                              for pos, modify in self.mods.items())


class Reader(NamedTuple):
    """Where an observer finds a variable's value: ``values[index]``.

    Attributes
    ----------
    values : ctypes array
        The array that holds the value (shared with the instance; read, never
        written), of the variable's kind (:func:`gimbal_cosim.master.values.stored`).
    index : int
        The variable's position in it.
    refresh : callable or None
        ``refresh(t)`` reads the value from the FMU into ``values`` (``t``
        in s, for the messages of a NaN check); an observer calls it before
        reading ``values``. ``None``: the value is kept current by stepping.
        Readers of one instance may share one ``refresh``: call each
        distinct one once.
    """

    values: ctypes.Array
    index: int
    refresh: Callable[[float], None] | None


def _kernel_op(modifier: Modifier) -> bool:
    """Whether the step kernel can apply ``modifier`` itself: an event's override or bias."""
    action = getattr(getattr(modifier, "action", None), "name", None)
    return action in ("override", "bias")


class KernelParts(NamedTuple):
    """An instance's step as the step kernel takes it (:meth:`Instance.kernel_parts`).

    Attributes
    ----------
    copies : list of (ctypes array, int, ctypes array, int)
        ``(input values, position, source values, position)`` of every connection.
    in_mods : list of (ctypes array, int, (ctypes array, int), ActionModifier)
        ``(input values, position, (array, position) of the unmanipulated value, modifier)``.
    sets : list of Port
        The input ports, written in this order.
    gets : list of Port
        The live outputs read after the step: the Real ones first.
    out_mods : list of (ctypes array, tuple)
        Per port of ``gets``: where its unmanipulated values are kept, and its
        ``(position, ActionModifier)`` pairs.
    """

    copies: list
    in_mods: list
    sets: list
    gets: list
    out_mods: list


class Instance:
    """One running FMU instance and its preallocated exchange arrays.

    Parameters
    ----------
    resolved : gimbal_cosim.scenario.system.ResolvedInstance
        The instance's specification and model description (``spec``,
        ``md``, ``variables``, ``outputs()``).
    slave : AbstractSlave
        The FMU instance it drives (here or in a worker process).
    base_ns : int
        The base step, ns.
    live : collection of str, optional
        The outputs the others need at every step (connected ones and those
        manipulated); ``None``: all.
    observed : collection of str, optional
        The variables observers read (:meth:`reader`).

    For an instance in this process stepping every base step, only the live
    outputs are read after each step; the outputs only observed are read
    when an observer samples them (their reader's ``refresh``), and the rest
    never: an FMU computing outputs on demand (the plant's attitude) then
    does that work at the record rate.

    Attributes
    ----------
    name : str
    variables : dict
        The model variables by name (fmpy ``ScalarVariable``).
    slave : AbstractSlave
    n : int
        The communication step in base steps (libcosim's decimation factor).
    has_inputs : bool
        Whether any input is connected or manipulated (set by :meth:`finish_setup`).
    out_names : list of str
        The Real outputs, in the order of :attr:`out`.
    out : Port
        Every Real output.
    live : Port
        The Real outputs read after every step (the first ones of :attr:`out`).
    rec : Port or None
        The Real outputs read only when observed (after :attr:`live` in :attr:`out`).
    outputs : dict of str to _Outputs
        The outputs by kind (Real always; another kind where the FMU has such outputs).
    """

    def __init__(self, resolved: Any, slave: AbstractSlave, base_ns: Nanoseconds,
                 live: Collection[str] | None = None, observed: Collection[str] = ()):
        spec = resolved.spec
        self.name = spec.name
        self.variables = resolved.variables
        self.slave = slave
        self._spec = spec
        self.n = spec.step_ns // base_ns
        # A slave that cannot handle variable step sizes gets the one constant step
        # n * base (the same double every time); the others get t_{k+n} - t_k from
        # integer nanoseconds, as libcosim passes it (it varies in the last bits).
        cs = resolved.md.coSimulation
        self.fixed_h = (None if cs is None or cs.canHandleVariableCommunicationStepSize
                        else seconds(spec.step_ns))
        self._observed = frozenset(observed)
        split = live is not None and self.n == 1 and not slave.step_returns_outputs
        by_kind = {k: [] for k in KINDS}
        for v in resolved.md.modelVariables:
            if v.causality == "output":
                by_kind[KIND_OF[v.type]].append(v.name)
        self.outputs = {k: _Outputs(k, names, slave, self.n, live, observed, split)
                        for k, names in by_kind.items() if names or k == "Real"}
        self._outs = tuple(self.outputs.values())
        self._others = tuple(o for o in self._outs if o.kind != "Real")
        real = self.outputs["Real"]
        self.out_names, self.out, self.live, self.rec = real.names, real.port, real.live, real.rec
        self._real = real
        self._pending = None     # end time of a slower instance's step whose outputs are unread
        slave.set_step_outputs([o.port for o in self._outs])
        self._out_kind = {v: o for o in self._outs for v in o.names}
        self.out_index = real.index
        self._ins = {}            # kind -> _Inputs
        self._in_lanes = ()
        self.has_inputs = False

    # -------------------------------------------------------- wiring (execution)
    def _inputs(self, variable: str) -> _Inputs:
        kind = KIND_OF[self.variables[variable].type]
        if kind not in self._ins:
            self._ins[kind] = _Inputs(kind)
        return self._ins[kind]

    def source(self, output: str) -> tuple[ctypes.Array, int]:
        """``(values, index)`` where the others read ``output`` (what is coupled to them)."""
        o = self._out_kind[output]
        return o.coupled, o.index[output]

    def connect(self, input: str, source: tuple[ctypes.Array, int]) -> None:
        """Feed ``input`` from ``source`` (another instance's :meth:`source`, same kind) before every step."""
        lane = self._inputs(input)
        pos = lane.add(input)
        lane.linked.add(pos)
        lane.links.append((pos, source[0], source[1]))

    def expose_for_setting(self, variable: str) -> None:
        """Prepare ``variable`` for modifiers (libcosim's ``expose_for_setting``).

        An input gets its place in its kind's input array, holding its start
        value when nothing is connected to it (call after :meth:`connect`).
        An output needs no preparation here: it was named ``live``.
        """
        var = self.variables[variable]
        if var.causality == "input":
            lane = self._inputs(variable)
            pos = lane.add(variable)
            if pos not in lane.linked:
                given = self._spec.start.get(variable)
                value = start_value(var) if given is None else given[0]
                lane.fixed[pos] = self.stored_value(variable, value)

    def stored_value(self, variable: str, value: Any) -> Any:
        """``value`` (a scenario's: an Enumeration by item name or value, ...) as
        ``variable``'s kind stores it (:func:`gimbal_cosim.master.values.stored`)."""
        var = self.variables[variable]
        return stored(KIND_OF[var.type], to_value(var, value))

    def finish_setup(self) -> None:
        """Make the input arrays, once every input is connected or exposed."""
        for lane in self._ins.values():
            lane.port = self.slave.port(lane.names, lane.kind)
        self._in_lanes = tuple(self._ins[k] for k in KINDS if k in self._ins)
        self.has_inputs = bool(self._in_lanes)

    # ------------------------------------------------------- initialisation
    def set_start_values(self) -> None:
        """Set the scenario's parameters and start values."""
        values = {k: v for k, (v, _w) in self._spec.parameters.items()}
        values.update({k: v for k, (v, _w) in self._spec.start.items()})
        try:
            self.slave.set_start_values(values)
        except Exception as exc:
            raise SlaveError(f"{self.name}: setting start values failed: {exc}") from exc

    def setup(self, start_time: float, stop_time: float | None) -> None:
        """fmi2SetupExperiment and fmi2EnterInitializationMode (times in s)."""
        self.slave.setup(start_time, stop_time)

    def exit_initialization(self) -> None:
        """fmi2ExitInitializationMode."""
        self.slave.exit_initialization()

    def reset_fixed_inputs(self) -> None:
        """Put the unconnected inputs' unmanipulated values into the input arrays."""
        for lane in self._in_lanes:
            values = lane.port.values
            for pos, val in lane.fixed.items():
                values[pos] = val

    def read_all(self) -> None:
        """Read every output (in initialisation mode; no modifiers, no NaN check)."""
        for o in self._outs:
            self.slave.read(o.port)

    @property
    def can_run_ahead(self) -> bool:
        """Whether the instance may be handed its whole step schedule (:meth:`plan`):
        its slave can run ahead, nothing writes its inputs, no observer
        reads one (that would be read from the FMU), and its outputs are all
        Real (what a planned run streams)."""
        reads_inputs = any(self.variables[v].causality == "input" for v in self._observed)
        return self.slave.can_run_ahead and not self.has_inputs and not reads_inputs and not self._others

    def plan(self, steps: Sequence[tuple[float, float]]) -> None:
        """Hand the slave every step to come, ``(t, h)`` in s (:attr:`can_run_ahead`)."""
        self.slave.plan(steps)

    # ---------------------------------------------------------- per step
    def pull(self) -> None:
        """Copy connected outputs, then the input modifiers' values, into the input arrays."""
        for lane in self._in_lanes:
            v = lane.port.values
            for dst, arr, src in lane.links:
                v[dst] = arr[src]
            if lane.mod_list:
                for pos, fixed, modify in lane.mod_list:
                    v[pos] = modify(v[pos] if fixed is None else fixed)

    def push(self) -> None:
        """fmi2SetReal (Integer, Boolean, String) of the input arrays."""
        write = self.slave.write
        for lane in self._in_lanes:
            write(lane.port)

    def step_size(self, t: float, t1: float) -> float:
        """``h`` of the step from ``t`` to ``t1`` (s): the one constant step for a slave that
        cannot handle variable steps, else ``t1 - t`` (see ``fixed_h``)."""
        return self.fixed_h or t1 - t

    def do_step(self, t: float, t1: float) -> None:
        """fmi2DoStep from ``t`` to ``t1`` (s)."""
        self.slave.do_step(t, self.step_size(t, t1))

    def stepped(self, t1: float) -> None:
        """After the step to ``t1`` (s): read the outputs now or, for a slower instance,
        when they are published (:meth:`publish`)."""
        if self.n > 1:
            self._pending = t1
        else:
            self.read(t1)

    def publish(self, coupled: bool, recorded: bool) -> None:
        """Copy the outputs into what the others see (``coupled``) and/or what observers see.

        A slower instance's outputs are read here, when they are first due
        (:mod:`gimbal_cosim.master.algorithms.fixed_step`): an instance in its
        own process has meanwhile computed them in parallel.
        """
        if self._pending is not None:
            t, self._pending = self._pending, None
            self.read(t)
        for o in self._outs:
            if coupled:
                o.copy(o.coupled, o.port.values)
            if recorded:
                o.copy(o.recorded, o.port.values)

    def read(self, t: float, after: str = "fmi2DoStep") -> None:
        """Read the live outputs, apply the output modifiers, check the Reals for NaN/Inf.

        ``t`` (s) and ``after`` (the FMI function) name the failure.
        """
        real = self._real
        vals = self.slave.read(real.live)
        if real.mod_list:
            ctypes.memmove(real.raw, vals, ctypes.sizeof(vals))
            for pos, modify in real.mod_list:
                vals[pos] = modify(vals[pos])
        if not math.isfinite(sum(vals)):
            self._non_finite(vals, 0, t, after)
        for o in self._others:
            if o.live.n:
                vals = self.slave.read(o.live)
                if o.mod_list:
                    o.copy(o.raw, o.port.values)
                    for pos, modify in o.mod_list:
                        vals[pos] = modify(vals[pos])

    def read_recorded(self, t: float) -> None:
        """Read the outputs only observers need (after the live ones in each kind's port)."""
        for o in self._outs:
            if o.rec is not None:
                vals = self.slave.read(o.rec)
                if o.kind == "Real" and not math.isfinite(sum(vals)):
                    self._non_finite(vals, o.live.n, t, "fmi2DoStep")

    def kernel_recorded_ports(self) -> list:
        """The ports :meth:`read_recorded` reads (for the step kernel's samples)."""
        return [o.rec for o in self._outs if o.rec is not None]

    def check_finite(self, t: float, after: str = "fmi2DoStep") -> None:
        """Raise :class:`NonFiniteError` if a live Real output is NaN or infinite (``t`` in s)."""
        self._non_finite(self._real.live.values, 0, t, after)

    def _non_finite(self, vals, offset, t, after):
        bad = [self.out_names[offset + i] for i, x in enumerate(vals) if not math.isfinite(x)]
        if bad:
            raise NonFiniteError(f"{self.name}: output {', '.join(bad)} is "
                                 f"{vals[self.out_index[bad[0]] - offset]} at t = {t:.6f} s (after {after})")

    # ------------------------------------------------- the step kernel
    def kernel_parts(self) -> KernelParts | None:
        """What :mod:`gimbal_cosim.master.step_kernel` does for this instance's step, or
        ``None`` where it cannot: String inputs or outputs, or a modifier in force
        that is not an event's override or bias (:class:`~.manipulators.ActionModifier`).

        The kernel copies the connections, applies the input modifiers, writes
        every input port, steps, reads the live outputs (the Real ones first,
        checked finite after their modifiers), as :meth:`pull`, :meth:`push`,
        :meth:`do_step` and :meth:`read` do.
        """
        if "String" in self._ins or any(o.kind == "String" and o.live.n for o in self._others):
            return None
        copies, in_mods = [], []
        for lane in self._in_lanes:
            values = lane.port.values
            copies += [(values, dst, arr, src) for dst, arr, src in lane.links]
            for pos, fixed, modify in lane.mod_list:
                if not _kernel_op(modify):
                    return None
                # a connected input is modified after its copy; an unconnected one from its value
                base = (values, pos) if fixed is None else ((values._type_ * 1)(fixed), 0)
                in_mods.append((values, pos, base, modify))
        outs = [self._real] + [o for o in self._others if o.live.n]
        out_mods = []
        for o in outs:
            if not all(_kernel_op(modify) for _pos, modify in o.mod_list):
                return None
            out_mods.append((o.raw, o.mod_list))
        return KernelParts(copies, in_mods, [lane.port for lane in self._in_lanes], [o.live for o in outs],
                           out_mods)

    @property
    def modifiers(self) -> tuple:
        """The modifiers in force, as one value that changes whenever they do (compared by identity)."""
        return tuple(lane.mod_list for lane in self._in_lanes) + tuple(o.mod_list for o in self._outs)

    # ------------------------------------------------- observable (observers)
    def reader(self, variable: str) -> Reader:
        """Where ``variable``'s value is, for an observer (libcosim's ``get_real``,
        ``get_integer``, ...).

        An output: the newest value that belongs to the current time or
        earlier (for a slower instance, its copy published at its time). An
        input the master writes: the value given to the FMU for its current
        or next step. Any other variable: read from the FMU by ``refresh``.

        Raises
        ------
        GimbalCosimError
            For an output that is neither live nor observed (read never);
            name it in :meth:`gimbal_cosim.master.observers.Observer.observed`.
        """
        o = self._out_kind.get(variable)
        if o is not None:
            pos = o.index[variable]
            if pos >= o.n_read:
                raise GimbalCosimError(f"{self.name}.{variable} is not read from the FMU: "
                                       "name it in the observer's observed()")
            return Reader(o.recorded, pos, self.read_recorded if pos >= o.live.n else None)
        lane = self._ins.get(KIND_OF[self.variables[variable].type])
        if lane is not None and variable in lane.index:
            return Reader(lane.port.values, lane.index[variable], None)
        port = self.slave.port([variable])   # an input nothing writes keeps its start value: read it
        slave = self.slave

        def refresh(t):
            slave.read(port)
        return Reader(port.values, 0, refresh)

    # ----------------------------------------------- manipulable (manipulators)
    def set_input_modifier(self, variable: str, modifier: Modifier) -> None:
        """From the next step on, give the FMU ``modifier(v)`` for the input ``variable``.

        ``v`` is the unmanipulated value: the connected output, or the start
        value of an unconnected input (which the input array then holds at
        once), as the variable's kind stores it. One modifier per variable:
        this one replaces an earlier one. The input must have been exposed
        (:meth:`expose_for_setting`).
        """
        lane, pos = self._input_position(variable)
        lane.mods[pos] = modifier
        if pos not in lane.linked:
            lane.port.values[pos] = modifier(lane.fixed[pos])
        lane.rebuild()

    def set_output_modifier(self, variable: str, modifier: Modifier) -> None:
        """From now on, the others and the observers see ``modifier(v)`` for the output ``variable``.

        For an instance stepping every base step at once; for a slower one
        from its next outputs published (they are read then). One modifier
        per variable: this one replaces an earlier one, and applies to the
        unmanipulated value.
        """
        o = self._out_kind[variable]
        pos = o.index[variable]
        if pos >= o.live.n:
            raise GimbalCosimError(f"{self.name}.{variable} is not read after every step: "
                                   "name it in the manipulator's manipulated()")
        if self.n == 1:
            vals = o.port.values
            if not o.mods:  # nothing manipulated yet: these are raw
                o.copy(o.raw, vals)
            vals[pos] = modifier(o.raw[pos])
        o.mods[pos] = modifier
        o.mod_list = tuple(o.mods.items())

    def clear_modifier(self, variable: str) -> None:
        """Remove ``variable``'s modifier; it takes its unmanipulated value again."""
        if self.variables[variable].causality == "input":
            lane, pos = self._input_position(variable)
            lane.mods.pop(pos, None)
            if pos not in lane.linked:
                lane.port.values[pos] = lane.fixed[pos]
            lane.rebuild()
        else:
            o = self._out_kind[variable]
            pos = o.index[variable]
            had = o.mods.pop(pos, None) is not None
            if self.n == 1 and had:
                o.port.values[pos] = o.raw[pos]
            o.mod_list = tuple(o.mods.items())

    def _input_position(self, variable: str) -> tuple[_Inputs, int]:
        lane = self._ins.get(KIND_OF[self.variables[variable].type])
        if lane is None or variable not in lane.index:
            raise GimbalCosimError(f"{self.name}.{variable} was not exposed for setting: "
                                   "name it in the manipulator's manipulated()")
        return lane, lane.index[variable]

    # ------------------------------------------------------------- state
    def save_state(self) -> tuple:
        """The instance's state: the FMU's (fmi2GetFMUstate) and the master's arrays and modifiers.

        Release it with :meth:`release_state`.
        """
        fmu = self.slave.save_state()
        outs = [(o.port.values[:], o.coupled[:], o.recorded[:], o.raw[:], dict(o.mods)) for o in self._outs]
        ins = [(lane.port.values[:], dict(lane.mods)) for lane in self._in_lanes]
        return fmu, outs, ins, self._pending

    def restore_state(self, state: tuple) -> None:
        """Return to a state :meth:`save_state` gave (fmi2SetFMUstate and the arrays)."""
        fmu, outs, ins, self._pending = state
        self.slave.restore_state(fmu)
        for o, (values, coupled, recorded, raw, mods) in zip(self._outs, outs):
            o.port.values[:] = values
            if o.coupled is not o.port.values:
                o.coupled[:] = coupled
                o.recorded[:] = recorded
            o.raw[:] = raw
            o.mods = dict(mods)
            o.mod_list = tuple(o.mods.items())
        for lane, (values, mods) in zip(self._in_lanes, ins):
            lane.port.values[:] = values
            lane.mods = dict(mods)
            lane.rebuild()

    def release_state(self, state: tuple) -> None:
        """Free the FMU state of a :meth:`save_state` (fmi2FreeFMUstate)."""
        self.slave.release_state(state[0])

    def __repr__(self) -> str:
        return f"<Instance {self.name} every {self.n} base steps>"


__all__ = ["Instance", "Reader", "Modifier", "KernelParts"]
