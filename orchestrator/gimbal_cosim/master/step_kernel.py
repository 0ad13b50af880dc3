"""The step kernel: spans of base steps of the one-base-step instances taken in C.

Between two ticks at which the master has something to do in Python (a
slower instance is due or its outputs are published, a manipulator acts, an
observer samples), every macro step is the same: each instance that steps
every base step takes its connected inputs, steps and has its outputs read.
The kernel (``_step_kernel``, C, ``step_kernel.c``) takes such a span of
ticks in one call, with the FMUs' own functions (the addresses fmpy loaded)
and the master's own arrays, in the order and with the times the Python loop
uses (Gauss-Seidel: each instance in turn; Jacobi: all take their inputs,
then all step, then all are read). A run gives the same bits either way
(``tests/test_step_kernel.py``); only the Python loop's per-call overhead goes.

A recorder of Reals only (:meth:`Recorder.kernel_samples
<gimbal_cosim.master.observers.Recorder.kernel_samples>`) has its samples
taken in the kernel as well (:meth:`StepKernel.sample_for`): at its ticks,
the outputs read only for it are read from the FMUs and every recorded value
copied into a buffer, whose rows the recorder takes when the span ends (a
span ends before the buffer fills). A read that fails there ends the span
before that tick, and the recorder takes the sample in Python, where it
fails as it does without the kernel.

The kernel takes a span only when every one-base-step instance is in this
process (:class:`~gimbal_cosim.master.slave.Slave`), exchanges no Strings,
and has no modifier in force; otherwise the Python loop takes every tick.
A failed call stops it where it failed, and the master raises the error the
Python loop raises there (same message, same time).

``GIMBAL_COSIM_STEP_KERNEL=0`` turns it off (the Python loop takes every
tick); without a C compiler at install time the extension is missing and
the Python loop is used.
"""
from __future__ import annotations

import ctypes
import os
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from gimbal_common.errors import GimbalCosimError

from .errors import SlaveError
from .manipulators import NEVER

if TYPE_CHECKING:
    from .clock import Clock
    from .instance import Instance

try:
    from . import _step_kernel
except ImportError:  # built without a C compiler: the Python loop takes every tick
    _step_kernel = None

#: Environment variable: ``0`` turns the kernel off.
ENVIRONMENT = "GIMBAL_COSIM_STEP_KERNEL"

_GET, _STEP, _SET, _NON_FINITE = 2, 1, 0, 3


class _Mod(ctypes.Structure):
    _fields_ = [("dst", ctypes.c_void_p), ("base", ctypes.c_void_p), ("bias", ctypes.c_int64),
                ("is_real", ctypes.c_int64), ("real_value", ctypes.c_double), ("int_value", ctypes.c_int64)]


class _Port(ctypes.Structure):
    _fields_ = [("fn", ctypes.c_void_p), ("vr", ctypes.c_void_p), ("n", ctypes.c_int64),
                ("values", ctypes.c_void_p), ("check_finite", ctypes.c_int64),
                ("raw", ctypes.c_void_p), ("elem_size", ctypes.c_int64),
                ("mods", ctypes.POINTER(_Mod)), ("n_mods", ctypes.c_int64)]


class _Copy(ctypes.Structure):
    _fields_ = [("dst", ctypes.c_void_p), ("src", ctypes.c_void_p), ("size", ctypes.c_int64)]


class _Member(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("step", ctypes.c_void_p),
                ("copies", ctypes.POINTER(_Copy)), ("n_copies", ctypes.c_int64),
                ("in_mods", ctypes.POINTER(_Mod)), ("n_in_mods", ctypes.c_int64),
                ("sets", ctypes.POINTER(_Port)), ("n_sets", ctypes.c_int64),
                ("gets", ctypes.POINTER(_Port)), ("n_gets", ctypes.c_int64),
                ("fixed_h", ctypes.c_double), ("has_fixed_h", ctypes.c_int64)]


class _Sampler(ctypes.Structure):
    _fields_ = [("every", ctypes.c_int64), ("n", ctypes.c_int64),
                ("sources", ctypes.POINTER(ctypes.c_void_p)), ("values", ctypes.POINTER(ctypes.c_double)),
                ("ticks", ctypes.POINTER(ctypes.c_int64)), ("capacity", ctypes.c_int64), ("count", ctypes.c_int64),
                ("read_components", ctypes.POINTER(ctypes.c_void_p)), ("reads", ctypes.POINTER(_Port)),
                ("n_reads", ctypes.c_int64), ("stopped", ctypes.c_int64)]


class _Plan(ctypes.Structure):
    _fields_ = [("start_ns", ctypes.c_int64), ("base_ns", ctypes.c_int64),
                ("members", ctypes.POINTER(_Member)), ("n_members", ctypes.c_int64),
                ("jacobi", ctypes.c_int64),
                ("tick", ctypes.c_int64), ("member", ctypes.c_int64), ("call", ctypes.c_int64),
                ("port", ctypes.c_int64), ("status", ctypes.c_int64),
                ("sampler", ctypes.POINTER(_Sampler))]


#: Samples the kernel holds for a recorder between two returns to Python (a span ends before more).
SAMPLE_CAPACITY = 1024


def available() -> bool:
    """Whether the kernel is built and not turned off (:data:`ENVIRONMENT`)."""
    return _step_kernel is not None and os.environ.get(ENVIRONMENT, "1") != "0"


def _address(obj) -> int:
    return ctypes.cast(obj, ctypes.c_void_p).value


def _element(array, pos) -> int:
    """The address of ``array[pos]``."""
    return ctypes.addressof(array) + pos * ctypes.sizeof(array._type_)


def _mod(dst, pos, base, modifier) -> _Mod:
    """One modifier as the kernel applies it (:data:`~.manipulators.ACTIONS`: override, bias)."""
    is_real = dst._type_ is ctypes.c_double
    value = modifier.value
    return _Mod(_element(dst, pos), _element(*base), modifier.action.name == "bias", is_real,
                float(value) if is_real else 0.0, 0 if is_real else int(value))


class StepKernel:
    """The kernel's plan for the one-base-step instances of an execution.

    Use :meth:`of`, which gives ``None`` where the kernel cannot take them.

    Parameters
    ----------
    instances : sequence of Instance
        The instances that step every base step, in the algorithm's order.
    clock : Clock
    simultaneous : bool
        Jacobi (all take their inputs before any steps) rather than Gauss-Seidel.
    """

    def __init__(self, instances: Sequence[Instance], clock: Clock, simultaneous: bool):
        self.instances = list(instances)
        self._time_of = clock.time_of
        self._members = (_Member * len(self.instances))()
        self.plan = _Plan(clock.start_ns, clock.base_ns, self._members, len(self.instances), bool(simultaneous))
        self.plan.member = -1
        self._plan_address = ctypes.addressof(self.plan)
        self._keep = [None] * len(self.instances)   # per instance, the ctypes objects its member points into
        self._parts = [None] * len(self.instances)
        self._modifiers = [None] * len(self.instances)
        self._sampler = None
        self._sink = None
        self._build()

    def _build(self) -> bool:
        """(Re)make each member whose modifiers changed; False if one cannot be taken now."""
        ok = True
        for i, inst in enumerate(self.instances):
            modifiers = inst.modifiers
            cached = self._modifiers[i]
            if cached is not None and len(cached) == len(modifiers) and all(
                    a is b for a, b in zip(cached, modifiers)):
                ok = ok and self._parts[i] is not None
                continue
            self._modifiers[i] = modifiers
            parts = self._parts[i] = inst.kernel_parts()
            if parts is None:
                ok = False
                continue
            self._fill(self._members[i], inst, parts, i)
        return ok

    def _fill(self, m, inst, parts, i):
        component, step = inst.slave.kernel_handles()
        copies = (_Copy * len(parts.copies))(*[
            _Copy(_element(dst, dst_pos), _element(src, src_pos), ctypes.sizeof(dst._type_))
            for dst, dst_pos, src, src_pos in parts.copies])
        in_mods = (_Mod * len(parts.in_mods))(*[_mod(dst, pos, base, modifier)
                                                for dst, pos, base, modifier in parts.in_mods])
        sets = (_Port * len(parts.sets))(*[_Port(_address(p.set), ctypes.addressof(p.vr), p.n,
                                                 ctypes.addressof(p.values)) for p in parts.sets])
        gets = (_Port * len(parts.gets))()
        keep = [copies, in_mods, sets, gets, parts]
        for g, p, (raw, mod_list) in zip(gets, parts.gets, parts.out_mods):
            mods = (_Mod * len(mod_list))(*[_mod(p.values, pos, (raw, pos), modifier) for pos, modifier in mod_list])
            keep.append(mods)
            g.fn, g.vr, g.n, g.values = _address(p.get), ctypes.addressof(p.vr), p.n, ctypes.addressof(p.values)
            g.check_finite = p.kind == "Real"
            g.raw, g.elem_size, g.mods, g.n_mods = ctypes.addressof(raw), ctypes.sizeof(p.values._type_), mods, len(mods)
        self._keep[i] = keep
        m.component, m.step = component, step
        m.copies, m.n_copies = copies, len(copies)
        m.in_mods, m.n_in_mods = in_mods, len(in_mods)
        m.sets, m.n_sets = sets, len(sets)
        m.gets, m.n_gets = gets, len(gets)
        m.fixed_h, m.has_fixed_h = inst.fixed_h or 0.0, inst.fixed_h is not None

    @classmethod
    def of(cls, instances: Sequence[Instance], clock: Clock, simultaneous: bool) -> StepKernel | None:
        """The kernel for ``instances``, or ``None`` if it is off or cannot take one of them."""
        if not instances or not available():
            return None
        if any(inst.n != 1 or inst.slave.kernel_handles() is None for inst in instances):
            return None
        return cls(instances, clock, simultaneous)

    def sample_for(self, sources: Sequence[tuple], every: int, sink: Callable[[list, list], None],
                   refreshes: Sequence[Callable[[float], None]] = ()) -> bool:
        """Take an observer's samples within the spans, if it can; whether it does.

        At every tick that is a multiple of ``every``: the ``refreshes`` (the
        :meth:`Instance.read_recorded <gimbal_cosim.master.instance.Instance.read_recorded>`
        of instances of this kernel: their outputs only observers need, read from the FMU),
        then the values at ``sources`` (``(ctypes array of c_double, position)`` each), handed
        to ``sink(ticks, rows)`` (a list of ticks, a list of lists of floats) when the kernel
        returns, also after a failure (the samples of the steps completed). Another refresh:
        False, the observer samples in Python.
        """
        reads, components = [], []
        for refresh in refreshes:
            inst = getattr(refresh, "__self__", None)
            if inst not in self.instances or getattr(refresh, "__func__", None) is not type(inst).read_recorded:
                return False
            component = inst.slave.kernel_handles()[0]
            for port in inst.kernel_recorded_ports():
                reads.append(_Port(_address(port.get), ctypes.addressof(port.vr), port.n,
                                   ctypes.addressof(port.values), port.kind == "Real"))
                components.append(component)
        n = len(sources)
        addresses = (ctypes.c_void_p * max(n, 1))(*[_element(array, pos) for array, pos in sources])
        values = (ctypes.c_double * (SAMPLE_CAPACITY * max(n, 1)))()
        ticks = (ctypes.c_int64 * SAMPLE_CAPACITY)()
        read_ports = (_Port * max(len(reads), 1))(*reads)
        read_components = (ctypes.c_void_p * max(len(components), 1))(*components)
        self._sampler = _Sampler(every, n, addresses, values, ticks, SAMPLE_CAPACITY, 0,
                                 read_components, read_ports, len(reads), 0)
        self._sampler_keep = (addresses, values, ticks, read_ports, read_components)
        self._sink = sink
        self.plan.sampler = ctypes.pointer(self._sampler)
        return True

    def span_limit(self, tick: int) -> int:
        """The last tick a span from ``tick`` may reach before the samples would fill the buffer."""
        s = self._sampler
        if s is None:
            return NEVER
        first = (tick // s.every + 1) * s.every
        return first + (SAMPLE_CAPACITY - 1) * s.every

    def hand_over_samples(self) -> None:
        """The samples taken so far in a span that has not returned (a call in it that never
        returns: :meth:`~gimbal_cosim.master.algorithms.algorithm.Algorithm.abandoned`)."""
        if self._sampler is not None:
            self._drain()

    def _drain(self) -> None:
        s = self._sampler
        count = s.count
        if count:
            n = s.n
            flat = self._sampler_keep[1][:count * n]
            s.count = 0
            self._sink(self._sampler_keep[2][:count], [flat[i * n:(i + 1) * n] for i in range(count)])

    def ready(self) -> bool:
        """Whether the kernel can take steps now: every modifier in force is one it applies
        (its plan follows the modifiers as they change)."""
        return self._build()

    def run(self, k0: int, k1: int) -> int:
        """The macro steps from tick ``k0`` to ``k1`` (each from ``k`` to ``k + 1``); the tick reached:
        ``k1``, or earlier where a sample's read failed (the observer then takes it in Python).

        Raises
        ------
        SlaveError, NonFiniteError
            As the Python loop raises them, with ``tick`` set to the tick of
            the failed step.
        """
        done = _step_kernel.run_span(self._plan_address, k0, k1)
        stopped = False
        if self._sampler is not None:
            self._drain()
            stopped, self._sampler.stopped = bool(self._sampler.stopped), 0
        if done:   # where the Python loop leaves each slave's time: the end of its last step
            t, t1 = self._time_of(k0 + done - 1), self._time_of(k0 + done)
            for inst in self.instances:
                inst.slave.time = t + inst.step_size(t, t1)
        if done < k1 - k0 and not stopped:
            self._raise(k0 + done)
        return k0 + done

    def _raise(self, tick):
        plan = self.plan
        inst = self.instances[plan.member]
        slave = inst.slave
        time_of = self._time_of
        t, t1 = time_of(tick), time_of(tick + 1)
        stepped = plan.call in (_GET, _NON_FINITE)
        slave.time = t + inst.step_size(t, t1) if stepped else t
        if not plan.jacobi:   # the ones before it in the order took this step
            for before in self.instances[:plan.member]:
                before.slave.time = t + before.step_size(t, t1)
        try:
            parts = self._parts[plan.member]
            if plan.call == _SET:
                slave._fail(f"fmi2Set{parts.sets[plan.port].kind}", plan.status)
            elif plan.call == _STEP:
                slave._fail("fmi2DoStep", plan.status, t)
            elif plan.call == _GET:
                slave._fail(f"fmi2Get{parts.gets[plan.port].kind}", plan.status)
            inst.check_finite(t1)
            raise SlaveError(f"{inst.name}: the step kernel stopped at t = {t:.6f} s")  # no cause found
        except GimbalCosimError as exc:
            exc.tick = tick
            raise

    def describe_progress(self) -> str:
        """Which instance and call the kernel is in, for a message about a call that does not return."""
        plan = self.plan
        if not 0 <= plan.member < len(self.instances):
            return "the step kernel"
        inst = self.instances[plan.member]
        fmi = {_SET: "fmi2Set", _STEP: "fmi2DoStep", _GET: "fmi2Get"}.get(plan.call, "fmi2Get")
        return f"{inst.name}: {fmi} at t = {self._time_of(plan.tick):.6f} s"


__all__ = ["StepKernel", "available", "ENVIRONMENT", "SAMPLE_CAPACITY"]
