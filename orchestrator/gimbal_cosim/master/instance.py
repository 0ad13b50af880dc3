"""One running FMU instance in the execution and its preallocated exchange arrays.

Per macro step no dictionaries or names are looked up: every instance has
one ctypes input array and one output array (plus, for an instance slower
than the base step, copies for what the others and the recorder see), and
connections are ``(destination index, source array, source index)`` triples.
"""
import ctypes
import math

from .errors import NonFiniteError
from .remote import RemoteSlave
from ..timebase import seconds


class Instance:
    """One running FMU instance and its preallocated exchange arrays.

    ``live`` names the outputs the others need at every step (connected ones
    and those events manipulate; ``None``: all), ``recorded`` those recorded.
    For an instance in this process stepping every base step, only the live
    ones are read after each step;
    the outputs only recorded are read by the recorder when it samples
    (:meth:`read_recorded`), and the rest never: an FMU computing outputs on
    demand (the plant's attitude) then does that work at the record rate.
    """

    def __init__(self, resolved, slave, base_ns, live=None, recorded=()):
        spec = resolved.spec
        self.name = spec.name
        self.resolved = resolved
        self.slave = slave
        self.n = spec.step_ns // base_ns
        # A slave that cannot handle variable step sizes gets the one constant step
        # n * base (the same double every time); the others get t_{k+n} - t_k from
        # integer nanoseconds, as libcosim passes it (it varies in the last bits).
        cs = slave.md.coSimulation
        self.fixed_h = (None if cs is None or cs.canHandleVariableCommunicationStepSize
                        else seconds(spec.step_ns))
        self.recorded_names = frozenset(recorded)
        names = resolved.outputs()
        split = live is not None and self.n == 1 and not isinstance(slave, RemoteSlave)
        if split:  # the live outputs first, then those recorded, then the rest (each in FMU order)
            rank = {n: 0 if n in live else 1 if n in recorded else 2 for n in names}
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
        # What the others (coupled) and the recorder see. For a one-base-step
        # instance that is the output array itself; a slower one publishes
        # copies when time reaches the step's end (module docstring).
        if self.n > 1:
            m = len(self.out_names)
            self.coupled = (ctypes.c_double * m)()
            self.recorded = (ctypes.c_double * m)()
        else:
            self.coupled = self.recorded = self.out.values
        self.coupled_at = 0      # tick at which the pending outputs reach ``coupled``
        self.recorded_at = 0     # ... and ``recorded``
        self.pending = None      # end time of a slower instance's step whose outputs are unread
        if isinstance(slave, RemoteSlave):
            slave.step_outputs = self.out   # they come back with each step's reply
        self.out_index = {n: i for i, n in enumerate(self.out_names)}
        self.in_names = []
        self.in_index = {}
        self.links = []          # (dst position, source values array, source position)
        self.linked = set()      # input positions fed by a connection
        self.fixed = {}          # unconnected input position -> its unmanipulated value
        self.in_mods = {}        # position -> (action, value)
        self.out_mods = {}
        self.raw_out = None      # outputs before manipulation (only while out_mods exist)
        self.inp = None

    def add_input(self, name):
        if name not in self.in_index:
            self.in_index[name] = len(self.in_names)
            self.in_names.append(name)
        return self.in_index[name]

    def finish_setup(self):
        self.inp = self.slave.port(self.in_names) if self.in_names else None

    # ---------------------------------------------------------- per step
    def pull(self):
        """Copy connected outputs (and manipulated values) into the input array."""
        v = self.inp.values
        for dst, arr, src in self.links:
            v[dst] = arr[src]
        if self.in_mods:
            for pos, (action, value) in self.in_mods.items():
                if action == "override":
                    v[pos] = value
                else:  # bias
                    v[pos] = (v[pos] if pos in self.linked else self.fixed[pos]) + value

    def push(self):
        self.slave.write(self.inp)

    def step_size(self, t, t1):
        """``h`` of the step from ``t`` to ``t1``: the one constant step for a slave that
        cannot handle variable steps, else ``t1 - t`` (see ``fixed_h``)."""
        return self.fixed_h or t1 - t

    def do_step(self, t, t1):
        self.slave.do_step(t, self.step_size(t, t1))

    def stepped(self, t1):
        """After the step to ``t1``: read the outputs now or, for a slower instance,
        when they are published (:meth:`publish`)."""
        if self.n > 1:
            self.pending = t1
        else:
            self.read(t1)

    def publish(self, coupled, recorded):
        """Copy the pending outputs into the coupled and/or recorded views.

        A slower instance's outputs are read here, when they are first due
        (module docstring): an instance in its own process has meanwhile
        computed them in parallel.
        """
        if self.pending is not None:
            t, self.pending = self.pending, None
            self.read(t)
        size = ctypes.sizeof(self.coupled)
        if coupled:
            ctypes.memmove(self.coupled, self.out.values, size)
        if recorded:
            ctypes.memmove(self.recorded, self.out.values, size)

    def read(self, t, after="fmi2DoStep"):
        """Read the live outputs (all, unless split), apply output events, check for NaN/Inf."""
        vals = self.slave.read(self.live)
        if self.out_mods:
            self.raw_out = list(vals)
            for pos, (action, value) in self.out_mods.items():
                vals[pos] = value if action == "override" else vals[pos] + value
        if not math.isfinite(sum(vals)):
            self._non_finite(vals, 0, t, after)

    def read_recorded(self, t):
        """Read the outputs only the recorder needs (after the live ones in ``out``)."""
        vals = self.slave.read(self.rec)
        if not math.isfinite(sum(vals)):
            self._non_finite(vals, self.live.n, t, "fmi2DoStep")

    def _non_finite(self, vals, offset, t, after):
        bad = [self.out_names[offset + i] for i, x in enumerate(vals) if not math.isfinite(x)]
        if bad:
            raise NonFiniteError(f"{self.name}: output {', '.join(bad)} is "
                                 f"{vals[self.out_index[bad[0]] - offset]} at t = {t:.6f} s (after {after})")
