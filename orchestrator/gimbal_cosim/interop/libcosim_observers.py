"""Signals of every type read out of libcosim, on the base-step grid as our Recorder records them.

libcosim's C API (libcosimc 0.11.2, in libcosimpy 0.0.6) keeps time series
of Real and Integer variables only (``cosim_observer_slave_get_real_samples``,
``..._integer_samples``; ``start_time_series`` refuses a Boolean or String).
Its last-value observer reads Booleans and Strings, but only after a step:
libcosim initialises inside the first ``cosim_execution_step``, so the values
after initialisation cannot be read that way. Its file observer writes them
all, from the sample after initialisation on, one CSV file per simulator
and the variables a LogConfig names; that is what is read here for Boolean
and String signals:

* a Boolean is written as ``1`` or ``0``;
* a String is written as it is, unquoted, so a String holding a comma would
  run into the next column: each file observer here logs at most one String
  per simulator, in the last column, which takes the rest of the line
  (strings holding a line break cannot be read back and are refused);
* rows are matched by their ``StepCount`` (integer base steps), not their
  ``Time`` (six significant digits).

Samples come at a simulator's own step ends (and after initialisation,
step 0); a slower simulator's values are filled in between as our Recorder
does: an output holds its value until the next sample, an input sample
stands for the step it ends.
"""
import ctypes
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..scenario.fields import parse_signal
from .osp import LIBCOSIM_ENUMERATIONS, LibcosimError

#: libcosim's types (CosimVariableType) of the FMI 2.0 types it handles.
_TYPES = ("Real", "Integer", "Boolean", "String")
_DTYPES = {"Real": np.float64, "Integer": np.int64, "Boolean": np.bool_, "String": object}


@dataclass
class Signal:
    """One recorded ``instance.variable`` as libcosim knows it."""

    name: str                 # "instance.variable"
    instance: str
    variable: str
    slave: int                # libcosim's slave index
    ref: int                  # value reference
    type: str                 # FMI 2.0 type
    is_input: bool


def record_plan(system, record, index, vr):
    """``[Signal]`` for the ``record`` names; every problem at once.

    Raises
    ------
    LibcosimError
        A name that is not ``instance.variable`` of the system, a variable
        that is neither an input nor an output, or an Enumeration (which
        libcosim ignores).
    """
    plan, problems = [], []
    for sig in record:
        p = parse_signal(sig)
        if p is None or p[0] not in index:
            problems.append(f"{sig!r}: not 'instance.variable' of this system")
            continue
        var = system.instances[p[0]].variables.get(p[1]) if p[0] in system.instances else None
        if var is None or var.causality not in ("input", "output"):
            problems.append(f"{sig!r}: {p[0]} has no input or output {p[1]!r}")
            continue
        if var.type not in _TYPES:
            problems.append(f"{sig!r} is an {var.type}: {LIBCOSIM_ENUMERATIONS}")
            continue
        plan.append(Signal(sig, p[0], p[1], index[p[0]], vr(*p), var.type, var.causality == "input"))
    if problems:
        raise LibcosimError("cannot record: " + "; ".join(problems))
    return plan


def _on_grid(steps, values, stop_tick, is_input, name):
    """A simulator's samples at ``steps`` on every base tick 0 ... ``stop_tick``."""
    steps = np.asarray(steps, dtype=np.int64)
    if len(steps) == 0 or steps[0] != 0:
        raise LibcosimError(f"{name}: no sample after initialisation (step 0)")
    ticks = np.arange(stop_tick + 1)
    if is_input:
        pos = np.minimum(np.searchsorted(steps, ticks, side="left"), len(steps) - 1)
    else:
        pos = np.searchsorted(steps, ticks, side="right") - 1
    return values[pos]


def _samples_function(name, c_type):
    """``cosim_observer_slave_get_<name>_samples`` called directly.

    libcosimpy's ``time_series_real_samples`` trims its result by counting
    step numbers equal to 0, which drops a sample whenever the series
    starts at step 0 (the sample after initialisation).
    """
    from libcosimpy._internal import libcosimc
    f = getattr(libcosimc(), f"cosim_observer_slave_get_{name}_samples")
    f.restype = ctypes.c_int64
    f.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint32, ctypes.c_int64, ctypes.c_size_t,
                  ctypes.POINTER(c_type), ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_int64)]
    return f


class _FileObserver:
    """libcosim's file observer made from a LogConfig (``cosim_file_observer_create_from_cfg``,
    which libcosimpy 0.0.6 does not wrap); ``ptr()`` is what ``CosimExecution.add_observer`` takes."""

    def __init__(self, log_dir, config):
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy._internal import get_last_error_message, libcosimc

        lib = libcosimc()
        self._create = lib.cosim_file_observer_create_from_cfg
        self._create.restype = ctypes.POINTER(CosimObserver)
        self._create.argtypes = [ctypes.c_char_p, ctypes.c_char_p]
        self._destroy = lib.cosim_observer_destroy
        self._destroy.argtypes = [ctypes.POINTER(CosimObserver)]
        self._ptr = self._create(str(log_dir).encode(), str(config).encode())
        if not self._ptr:
            raise LibcosimError(f"cannot create libcosim's file observer: {get_last_error_message()}")

    def ptr(self):
        """The C observer."""
        return self._ptr

    def close(self):
        """Destroy the C observer (with the execution gone, its files are closed then)."""
        if self._ptr:
            self._destroy(self._ptr)
            self._ptr = None


class Observation:
    """The observers of a libcosim run for a plan of signals, read back after the run.

    Build it before the first step (:meth:`attach`), run, delete the
    execution (libcosim closes the file observer's files only when nothing
    holds it), then :meth:`signals`.
    """

    def __init__(self, plan, stop_tick, log_dir):
        self.plan, self.stop_tick, self.log_dir = plan, stop_tick, Path(log_dir)
        self._series = None
        self._files = []          # [(file observer, its folder, {slave name: [Signal]})]

    def attach(self, execution):
        """Add the observers to ``execution``: a time series for Reals and Integers, file
        observers for Booleans and Strings (one String per simulator each)."""
        from libcosimpy.CosimEnums import CosimVariableType
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy._internal import get_last_error_message

        series = [s for s in self.plan if s.type in ("Real", "Integer")]
        if series:
            self._series = CosimObserver.create_time_series(buffer_size=self.stop_tick + 1)
            execution.add_observer(self._series)
            for s in series:
                if not self._series.start_time_series(s.slave, s.ref, CosimVariableType[s.type.upper()]):
                    raise LibcosimError(f"cannot observe {s.name}: {get_last_error_message()}")
        by_instance = {}
        for s in self.plan:
            if s.type in ("Boolean", "String"):
                by_instance.setdefault(s.instance, []).append(s)
        rounds = []  # round j: every instance's Booleans (j = 0) and its j-th String
        for inst, sigs in by_instance.items():
            strings = [s for s in sigs if s.type == "String"]
            booleans = [s for s in sigs if s.type == "Boolean"]
            for j in range(max(1, len(strings))):
                while len(rounds) <= j:
                    rounds.append({})
                rounds[j][inst] = (booleans if j == 0 else []) + strings[j:j + 1]
        for j, chosen in enumerate(rounds):
            folder = self.log_dir / f"files_{j}"
            folder.mkdir(parents=True, exist_ok=True)
            config = folder / "LogConfig.xml"
            config.write_text("<simulators>\n" + "".join(
                f'  <simulator name="{_xml_attr(inst)}">\n'
                + "".join(f'    <variable name="{_xml_attr(s.variable)}"/>\n' for s in sigs)
                + "  </simulator>\n" for inst, sigs in chosen.items()) + "</simulators>\n", encoding="utf-8")
            obs = _FileObserver(folder, config)
            if not execution.add_observer(obs):
                raise LibcosimError(f"cannot add libcosim's file observer: {get_last_error_message()}")
            self._files.append((obs, folder, chosen))

    def close(self):
        """Destroy the file observers (call after deleting the execution)."""
        for obs, _folder, _chosen in self._files:
            obs.close()

    def signals(self):
        """``{name: numpy.ndarray}`` on the base-step grid, typed (float64, int64, bool, str objects)."""
        from libcosimpy._internal import get_last_error_message

        self.close()
        out = {}
        n_max = self.stop_tick + 1
        for s in self.plan:
            if s.type not in ("Real", "Integer"):
                continue
            c_type = ctypes.c_double if s.type == "Real" else ctypes.c_int
            get = _samples_function(s.type.lower(), c_type)
            values, steps, times = (c_type * n_max)(), (ctypes.c_int64 * n_max)(), (ctypes.c_int64 * n_max)()
            got = get(self._series.ptr(), s.slave, s.ref, 0, n_max, values, steps, times)
            if got < 0:
                raise LibcosimError(f"cannot read the samples of {s.name}: {get_last_error_message()}")
            st = np.frombuffer(steps, dtype=np.int64, count=got).copy()
            va = np.array(values[:got], dtype=_DTYPES[s.type])
            out[s.name] = _on_grid(st, va, self.stop_tick, s.is_input, s.name)
        for _obs, folder, chosen in self._files:
            for inst, sigs in chosen.items():
                steps, columns = _read_file(folder, inst, sigs)
                for s, col in zip(sigs, columns):
                    va = np.array([c == "1" for c in col] if s.type == "Boolean" else col, dtype=_DTYPES[s.type])
                    out[s.name] = _on_grid(steps, va, self.stop_tick, s.is_input, s.name)
        return {s.name: out[s.name] for s in self.plan}


def _xml_attr(text):
    return (text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;").replace(">", "&gt;"))


def _read_file(folder, instance, sigs):
    """``(step numbers, [column of text per signal])`` of a file observer's CSV for ``instance``."""
    pattern = re.compile(re.escape(instance) + r"_\d{8}_\d{6}_\d{6}\.csv")
    files = [f for f in folder.iterdir() if pattern.fullmatch(f.name)]
    if len(files) != 1:
        raise LibcosimError(f"libcosim's file observer wrote {len(files)} files for {instance} in {folder}")
    lines = files[0].read_text(encoding="utf-8").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    header, rows = lines[0].split(","), lines[1:]
    if header[:2] != ["Time", "StepCount"] or header[2:] != [s.variable for s in sigs]:
        raise LibcosimError(f"{files[0].name}: unexpected columns {header}")
    n_fixed = 2 + len(sigs) - (1 if sigs and sigs[-1].type == "String" else 0)
    steps, columns = [], [[] for _ in sigs]
    for i, row in enumerate(rows):
        fields = row.split(",")
        if len(fields) < 2 + len(sigs) or not fields[1].isdigit():
            names = ", ".join(s.name for s in sigs if s.type == "String")
            raise LibcosimError(f"{files[0].name}, line {i + 2}: cannot be read back (a String of {names} "
                                "holding a line break? libcosim's file observer writes strings unquoted)")
        steps.append(int(fields[1]))
        values = fields[2:n_fixed] + ([",".join(fields[n_fixed:])] if n_fixed < 2 + len(sigs) else [])
        for col, v in zip(columns, values):
            col.append(v)
    return steps, columns


__all__ = ["Signal", "Observation", "record_plan"]
