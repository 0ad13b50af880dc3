"""One running FMU instance in the execution, its preallocated exchange
arrays, and the interfaces the execution's other parts use.

* The algorithm steps it: :meth:`Instance.pull` (connected outputs and
  input modifiers into the input array), :meth:`~Instance.push`,
  :meth:`~Instance.do_step`, :meth:`~Instance.stepped`,
  :meth:`~Instance.publish`, and the initialisation calls.
* Observers read it as libcosim's ``observable``: :meth:`Instance.reader`
  gives where a variable's value is, once, before the run.
* Manipulators act on it as libcosim's ``manipulable``:
  :meth:`Instance.set_input_modifier`, :meth:`~Instance.set_output_modifier`,
  :meth:`~Instance.clear_modifier`.

Per macro step no dictionaries or names are looked up: every instance has
one ctypes input array and one output array (plus, for an instance slower
than the base step, copies for what the others and the recorder see), and
connections are ``(destination index, source array, source index)`` triples.
"""
from __future__ import annotations

import ctypes
import math
from collections.abc import Callable, Collection, Sequence
from typing import Any, NamedTuple

from gimbal_common.errors import GimbalCosimError

from .errors import NonFiniteError, SlaveError
from .slave import AbstractSlave
from ..timebase import Nanoseconds, seconds

#: A modifier: the manipulated value from the unmanipulated one (the variable's unit).
Modifier = Callable[[float], float]


class Reader(NamedTuple):
    """Where an observer finds a variable's value: ``values[index]``.

    Attributes
    ----------
    values : ctypes array of double
        The array that holds the value (shared with the instance; read, never written).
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
        The outputs read after every step (the first ones of :attr:`out`).
    rec : Port or None
        The outputs read only when observed (after :attr:`live` in :attr:`out`).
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
        names = resolved.outputs()
        split = live is not None and self.n == 1 and not slave.step_returns_outputs
        if split:  # the live outputs first, then those observed, then the rest (each in FMU order)
            rank = {n: 0 if n in live else 1 if n in observed else 2 for n in names}
            names = sorted(names, key=rank.__getitem__)
        self.out_names = names
        self.out = slave.port(self.out_names)
        if split:
            n_live = sum(1 for n in names if rank[n] == 0)
            n_rec = sum(1 for n in names if rank[n] == 1)
            self.live = self.out.part(0, n_live)
            self.rec = self.out.part(n_live, n_live + n_rec) if n_rec else None
        else:
            self.live, self.rec = self.out, None
        self._read_out = self.live.n + (self.rec.n if self.rec is not None else 0)
        # What the others (coupled) and the recorder see. For a one-base-step
        # instance that is the output array itself; a slower one publishes
        # copies when time reaches the step's end (gimbal_cosim.master.algorithms.fixed_step).
        m = len(self.out_names)
        if self.n > 1:
            self._coupled = (ctypes.c_double * m)()
            self._recorded = (ctypes.c_double * m)()
        else:
            self._coupled = self._recorded = self.out.values
        self._pending = None     # end time of a slower instance's step whose outputs are unread
        slave.set_step_outputs(self.out)
        self.out_index = {n: i for i, n in enumerate(self.out_names)}
        self._in_names = []
        self._in_index = {}
        self._links = []          # (dst position, source values array, source position)
        self._linked = set()      # input positions fed by a connection
        self._fixed = {}          # unconnected input position -> its unmanipulated value
        self._in_mods = {}        # input position -> modifier
        self._in_mod_list = ()    # (position, unmanipulated value or None if connected, modifier)
        self._out_mods = {}       # output position -> modifier
        self._out_mod_list = ()   # (position, modifier)
        self._raw = (ctypes.c_double * m)()   # outputs before manipulation, while output modifiers exist
        self._inp = None
        self.has_inputs = False

    # -------------------------------------------------------- wiring (execution)
    def _add_input(self, name: str) -> int:
        if name not in self._in_index:
            self._in_index[name] = len(self._in_names)
            self._in_names.append(name)
        return self._in_index[name]

    def source(self, output: str) -> tuple[ctypes.Array, int]:
        """``(values, index)`` where the others read ``output`` (what is coupled to them)."""
        return self._coupled, self.out_index[output]

    def connect(self, input: str, source: tuple[ctypes.Array, int]) -> None:
        """Feed ``input`` from ``source`` (another instance's :meth:`source`) before every step."""
        pos = self._add_input(input)
        self._linked.add(pos)
        self._links.append((pos, source[0], source[1]))

    def expose_for_setting(self, variable: str) -> None:
        """Prepare ``variable`` for modifiers (libcosim's ``expose_for_setting``).

        An input gets its place in the input array, holding its start value
        when nothing is connected to it (call after :meth:`connect`). An
        output needs no preparation here: it was named ``live``.
        """
        var = self.variables[variable]
        if var.causality == "input":
            pos = self._add_input(variable)
            if pos not in self._linked:
                start = self._spec.start.get(variable, (None,))[0]
                self._fixed[pos] = float(start if start is not None else (var.start or 0.0))

    def finish_setup(self) -> None:
        """Make the input array, once every input is connected or exposed."""
        self._inp = self.slave.port(self._in_names) if self._in_names else None
        self.has_inputs = self._inp is not None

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
        """Put the unconnected inputs' unmanipulated values into the input array."""
        values = self._inp.values
        for pos, val in self._fixed.items():
            values[pos] = val

    def read_all(self) -> None:
        """Read every output (in initialisation mode; no modifiers, no NaN check)."""
        self.slave.read(self.out)

    @property
    def can_run_ahead(self) -> bool:
        """Whether the instance may be handed its whole step schedule (:meth:`plan`):
        its slave can run ahead, nothing writes its inputs, and no observer
        reads one (that would be read from the FMU)."""
        reads_inputs = any(self.variables[v].causality == "input" for v in self._observed)
        return self.slave.can_run_ahead and not self.has_inputs and not reads_inputs

    def plan(self, steps: Sequence[tuple[float, float]]) -> None:
        """Hand the slave every step to come, ``(t, h)`` in s (:attr:`can_run_ahead`)."""
        self.slave.plan(steps)

    # ---------------------------------------------------------- per step
    def pull(self) -> None:
        """Copy connected outputs, then the input modifiers' values, into the input array."""
        v = self._inp.values
        for dst, arr, src in self._links:
            v[dst] = arr[src]
        if self._in_mod_list:
            for pos, fixed, modify in self._in_mod_list:
                v[pos] = modify(v[pos] if fixed is None else fixed)

    def push(self) -> None:
        """fmi2SetReal of the input array."""
        self.slave.write(self._inp)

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
        size = ctypes.sizeof(self._coupled)
        if coupled:
            ctypes.memmove(self._coupled, self.out.values, size)
        if recorded:
            ctypes.memmove(self._recorded, self.out.values, size)

    def read(self, t: float, after: str = "fmi2DoStep") -> None:
        """Read the live outputs, apply the output modifiers, check for NaN/Inf.

        ``t`` (s) and ``after`` (the FMI function) name the failure.
        """
        vals = self.slave.read(self.live)
        if self._out_mod_list:
            ctypes.memmove(self._raw, vals, ctypes.sizeof(vals))
            for pos, modify in self._out_mod_list:
                vals[pos] = modify(vals[pos])
        if not math.isfinite(sum(vals)):
            self._non_finite(vals, 0, t, after)

    def read_recorded(self, t: float) -> None:
        """Read the outputs only observers need (after the live ones in ``out``)."""
        vals = self.slave.read(self.rec)
        if not math.isfinite(sum(vals)):
            self._non_finite(vals, self.live.n, t, "fmi2DoStep")

    def _non_finite(self, vals, offset, t, after):
        bad = [self.out_names[offset + i] for i, x in enumerate(vals) if not math.isfinite(x)]
        if bad:
            raise NonFiniteError(f"{self.name}: output {', '.join(bad)} is "
                                 f"{vals[self.out_index[bad[0]] - offset]} at t = {t:.6f} s (after {after})")

    # ------------------------------------------------- observable (observers)
    def reader(self, variable: str) -> Reader:
        """Where ``variable``'s value is, for an observer (libcosim's ``get_real``).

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
        if variable in self.out_index:
            pos = self.out_index[variable]
            if pos >= self._read_out:
                raise GimbalCosimError(f"{self.name}.{variable} is not read from the FMU: "
                                       "name it in the observer's observed()")
            return Reader(self._recorded, pos, self.read_recorded if pos >= self.live.n else None)
        if variable in self._in_index:
            return Reader(self._inp.values, self._in_index[variable], None)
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
        once). One modifier per variable: this one replaces an earlier one.
        The input must have been exposed (:meth:`expose_for_setting`).
        """
        pos = self._input_position(variable)
        self._in_mods[pos] = modifier
        if pos not in self._linked:
            self._inp.values[pos] = modifier(self._fixed[pos])
        self._rebuild_in_mods()

    def set_output_modifier(self, variable: str, modifier: Modifier) -> None:
        """From now on, the others and the observers see ``modifier(v)`` for the output ``variable``.

        For an instance stepping every base step at once; for a slower one
        from its next outputs published (they are read then). One modifier
        per variable: this one replaces an earlier one, and applies to the
        unmanipulated value.
        """
        pos = self.out_index[variable]
        if pos >= self.live.n:
            raise GimbalCosimError(f"{self.name}.{variable} is not read after every step: "
                                   "name it in the manipulator's manipulated()")
        if self.n == 1:
            vals = self.out.values
            if not self._out_mods:  # nothing manipulated yet: these are raw
                ctypes.memmove(self._raw, vals, ctypes.sizeof(vals))
            vals[pos] = modifier(self._raw[pos])
        self._out_mods[pos] = modifier
        self._out_mod_list = tuple(self._out_mods.items())

    def clear_modifier(self, variable: str) -> None:
        """Remove ``variable``'s modifier; it takes its unmanipulated value again."""
        if self.variables[variable].causality == "input":
            pos = self._input_position(variable)
            self._in_mods.pop(pos, None)
            if pos not in self._linked:
                self._inp.values[pos] = self._fixed[pos]
            self._rebuild_in_mods()
        else:
            pos = self.out_index[variable]
            had = self._out_mods.pop(pos, None) is not None
            if self.n == 1 and had:
                self.out.values[pos] = self._raw[pos]
            self._out_mod_list = tuple(self._out_mods.items())

    def _input_position(self, variable: str) -> int:
        if variable not in self._in_index:
            raise GimbalCosimError(f"{self.name}.{variable} was not exposed for setting: "
                                   "name it in the manipulator's manipulated()")
        return self._in_index[variable]

    def _rebuild_in_mods(self) -> None:
        self._in_mod_list = tuple((pos, None if pos in self._linked else self._fixed[pos], modify)
                                  for pos, modify in self._in_mods.items())

    def __repr__(self) -> str:
        return f"<Instance {self.name} every {self.n} base steps>"


__all__ = ["Instance", "Reader", "Modifier"]
