"""What a run writes: results.csv, metrics.json and run.json (the plots: :mod:`.plots`).

results.csv follows the FMI cross-check's CSV rules: comma separated, the
first column is time, the first line holds the double-quoted variable names
(``"time","plant.eta",...``), numbers in full precision. Each column is
written after its variable's FMI type: a Real as the shortest decimal that
reads back to the same double, an Integer and an Enumeration as integers (an
Enumeration's item value), a Boolean as 0 or 1, a String double-quoted
(a ``"`` in it doubled, as RFC 4180 has it).

Nothing a run computed is lost: :func:`prepare_out_dir` checks the output
location before anything is loaded; :class:`RowStream` appends the
recorder's rows to ``results.partial.csv`` as the run goes (flushed at
least every :data:`FLUSH_SECONDS` of wall time, so a crash of the process
keeps them); the final files are written whole or not at all
(:func:`atomic_write`: a temporary file renamed into place), and the JSON
files are strict (:func:`strict_json`: no NaN or Infinity).

In memory a run's results are ``(names, data)``: ``data`` is a float array
(Integers, Enumerations and Booleans as numbers, exact up to 2**53) in which
a String column holds NaN; the strings themselves are in a separate
``{column: [str, ...]}`` (:func:`results_text`).
"""
import csv
import json
import math
import os
import platform
import sys
import tempfile
import time
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

import numpy as np

from gimbal_common.errors import GimbalCosimError

from ..master.observers import Observer

#: The longest wall time rows wait in memory before :class:`RowStream` writes them, s.
FLUSH_SECONDS = 0.2
#: The file :class:`RowStream` streams the rows into, in the output directory.
PARTIAL_CSV = "results.partial.csv"


class OutputError(GimbalCosimError, OSError):
    """An output location that cannot be written (a file, no permission, no space)."""


def prepare_out_dir(path: str | Path) -> Path:
    """Make the output directory ``path`` (and its parents) and check it can be written.

    Raises
    ------
    OutputError
        Naming the path and why: it is a file, it cannot be made, it is not writable.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputError(f"output directory {out}: is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test-", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"output directory {out}: cannot be written ({exc.strerror or exc})") from None
    return out


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The permissions of a written file: what ``open`` would give it (mkstemp's are 0600).
_FILE_MODE = 0o666 & ~_umask()


def atomic_write(path: str | Path, write) -> None:
    """Write a file whole or not at all: ``write(f)`` into a temporary file beside it, then renamed.

    A reader never sees half a file; a failure leaves the old file (or none).
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        os.fchmod(fd, _FILE_MODE)
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _string_columns(recorder):
    return [j for j, t in enumerate(getattr(recorder, "types", ()) or ()) if t == "String"]


def results_array(recorder, execution):
    """``(names, data)``: column names with time first and an (n, m) float array
    (a String column NaN: :func:`results_text`)."""
    strings = _string_columns(recorder)
    rows = recorder.rows
    if strings:
        rows = [list(r) for r in rows]
        for r in rows:
            for j in strings:
                r[j + 1] = np.nan
    rows = np.asarray(rows, dtype=float).reshape(-1, len(recorder.names) + 1)
    data = rows.copy()
    data[:, 0] = [execution.time_of(int(k)) for k in rows[:, 0]]
    return ["time"] + recorder.names, data


def results_text(recorder):
    """``{column: [str, ...]}`` of the recorder's String columns (decoded from UTF-8)."""
    return {recorder.names[j]: [(r[j + 1] or b"").decode("utf-8", "replace") for r in recorder.rows]
            for j in _string_columns(recorder)}


def _formatter(fmi_type):
    if fmi_type in ("Integer", "Enumeration"):
        return lambda x: str(int(x))
    if fmi_type == "Boolean":
        return lambda x: "1" if x else "0"
    return lambda x: repr(float(x))


def write_results_csv(path, names, data, types=None, text=None):
    """Write results.csv (module docstring).

    Parameters
    ----------
    path : path-like
    names : list of str
        Column names, time first.
    data : ndarray, shape (n, len(names))
    types : mapping of str to str, optional
        FMI type of a column (``Real`` where not given).
    text : mapping of str to list of str, optional
        The values of the String columns.
    """
    types, text = types or {}, text or {}
    fmt = [_formatter(types.get(n, "Real")) for n in names]
    strings = {j: text[n] for j, n in enumerate(names) if types.get(n) == "String"}

    def write(f):
        f.write(_header(names))
        for i, row in enumerate(data):
            cells = [fmt[j](x) for j, x in enumerate(row)] if not strings else [
                _quoted(strings[j][i]) if j in strings else fmt[j](x) for j, x in enumerate(row)]
            f.write(",".join(cells) + "\n")
    atomic_write(path, write)


def _header(names):
    return ",".join(f'"{n}"' for n in names) + "\n"


def _quoted(text):
    return '"' + text.replace('"', '""') + '"'


class RowStream(Observer):
    """Appends a recorder's rows to a CSV file as the run goes (results.csv's format,
    without the derived signals), so that they survive a crash of this process.

    Rows wait in memory at most :data:`FLUSH_SECONDS` of wall time (the rows
    the step kernel samples within a span included: a span is kept to half of
    it at the rate of ticks measured); the file is flushed after every write.

    Parameters
    ----------
    recorder : gimbal_cosim.master.observers.Recorder
        Its rows are streamed; it must be added to the execution before this.
    path : path-like
    """

    def __init__(self, recorder, path):
        self.recorder = recorder
        self.path = Path(path)
        self._f = None
        self._done = 0
        self._last = 0.0
        self._span = 1          # ticks a span of the step kernel may take before rows must be here
        self._clock = None      # (tick, wall time) the rate of ticks is measured from

    def started(self, execution) -> None:
        rec = self.recorder
        self._time_of = execution.time_of
        self._fmt = [_formatter(t) for t in rec.types]
        self._strings = {j for j, t in enumerate(rec.types) if t == "String"}
        self._f = open(self.path, "w", newline="", encoding="utf-8")
        self._f.write(_header(["time"] + rec.names))
        self._write()

    def _cells(self, row):
        tick, values = row[0], row[1:]
        cells = [repr(float(self._time_of(tick)))]
        for j, x in enumerate(values):
            cells.append(_quoted((x or b"").decode("utf-8", "replace")) if j in self._strings else self._fmt[j](x))
        return ",".join(cells) + "\n"

    def _write(self):
        rows = self.recorder.rows
        if len(rows) > self._done:
            self._f.write("".join(self._cells(r) for r in rows[self._done:]))
            self._f.flush()
            self._done = len(rows)
        self._last = time.perf_counter()

    def next_needed(self, tick: int) -> int:
        """The recorder's next sample, or later: the step kernel may take the recorder's samples
        itself, and they reach the rows when its span ends; a span then lasts at most about half
        :data:`FLUSH_SECONDS` of wall time (at the rate of ticks measured so far)."""
        every = self.recorder.every
        sample = -(-tick // every) * every
        return sample if FLUSH_SECONDS <= 0 else max(sample, tick + self._span)

    def stepped(self, execution, tick: int) -> None:
        if len(self.recorder.rows) <= self._done:
            return
        now = time.perf_counter()
        if self._clock is None:
            self._clock = (tick, now)
        elif now - self._clock[1] >= 0.05:   # the rate of ticks over the last 50 ms or more
            rate = (tick - self._clock[0]) / (now - self._clock[1])
            self._span = max(1, int(rate * 0.5 * FLUSH_SECONDS))
            self._clock = (tick, now)
        if now - self._last >= FLUSH_SECONDS:
            self._write()

    def finished(self, execution, result) -> None:
        if self._f is not None:
            self._write()
            self._f.close()


def read_results_csv(path, with_text=False):
    """``(names, data)`` of a results or reference CSV (quoted header).

    A cell that is not a number (a String column) is NaN in ``data``;
    ``with_text=True`` also returns ``{column: [str, ...]}`` of those columns.
    """
    with open(path, newline="", encoding="utf-8") as f:
        rows = [r for r in csv.reader(f)]
    if not rows:
        raise ValueError(f"{Path(path).name} is empty")
    names = [h.strip().strip('"') for h in rows[0]]
    body = [r for r in rows[1:] if r]
    for i, r in enumerate(rows[1:]):
        if r and len(r) != len(names):
            raise ValueError(f"{Path(path).name}:{i + 2}: {len(r)} cells, the header has {len(names)}")
    data = np.empty((len(body), len(names)))
    text = {}
    for i, r in enumerate(body):
        for j, x in enumerate(r):
            try:
                data[i, j] = float(x)
            except ValueError:
                data[i, j] = np.nan
                text.setdefault(names[j], [None] * len(body))[i] = x
    if with_text:
        return names, data, text
    return names, data


def _version(dist):
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def finished_at() -> str:
    """Now, as run.json and sweep.json give the time a run finished: ISO 8601 with the local UTC offset."""
    return datetime.now(timezone.utc).astimezone().isoformat(timespec="seconds")


def run_info(system, execution, result, command=None):
    """The run.json content: scenario, the command and its directory, when it finished, versions,
    FMU checksums, seeds, steps, timing.

    ``command``: the command line that ran it (``gimbal-cosim run ...``), None from Python.
    """
    sc = system.scenario
    instances = {}
    seeds = {}
    for name, r in system.instances.items():
        spec = r.spec
        instances[name] = {
            "fmu": str(spec.fmu),
            "sha256": r.sha256,
            "model_name": r.md.modelName,
            "generation_tool": r.md.generationTool,
            "guid": r.md.guid,
            "step": spec.step,
            "parameters": {k: v for k, (v, _w) in spec.parameters.items()},
            "start": {k: v for k, (v, _w) in spec.start.items()},
        }
        for var in r.variables.values():
            if var.causality == "parameter" and "seed" in var.name.lower():
                value = spec.parameters.get(var.name, (var.start,))[0]
                if isinstance(value, str):  # a start value from the model description
                    try:
                        value = int(value)
                    except ValueError:
                        pass
                seeds[f"{name}.{var.name}"] = value
    return {
        "scenario": str(sc.path),
        "description": sc.description,
        "command": command,
        "cwd": os.getcwd(),
        "finished": finished_at(),
        "status": result.status,
        "message": result.message,
        "start_time": sc.start_time,
        "stop_time": sc.stop_time,
        "simulated_time": result.simulated_time,
        "base_step": execution.base_step,
        "coupling": sc.coupling,
        "order": system.order,
        "record_interval": sc.record_interval,
        "instances": instances,
        "seeds": seeds,
        "events": [{"time": e.time, "instance": e.instance, "variable": e.variable,
                    "action": e.action, "value": e.value} for e in sc.events],
        "wall_time_s": result.wall_time,
        "real_time_factor": result.real_time_factor,
        "real_time": result.real_time,
        "tools": {
            "gimbal-cosim": _version("gimbal-cosim"),
            "fmpy": _version("fmpy"),
            "pythonfmu": _version("pythonfmu"),
            "numpy": _version("numpy"),
            "python": sys.version.split()[0],
            "platform": platform.platform(),
        },
    }


def strict_json(obj):
    """``obj`` with every NaN or infinite number replaced by None, and the reason beside it.

    In a mapping, ``{"value": inf}`` becomes ``{"value": null, "value_was": "Infinity"}``;
    in a list, the item becomes null. Strict JSON parsers reject NaN and Infinity.
    """
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            if _non_finite(v):
                out[k] = None
                out[f"{k}_was"] = _spelled(v)
            else:
                out[k] = strict_json(v)
        return out
    if isinstance(obj, (list, tuple)):
        return [None if _non_finite(v) else strict_json(v) for v in obj]
    return obj


def _non_finite(v):
    return isinstance(v, (float, np.floating)) and not math.isfinite(v)


def _spelled(v):
    return "NaN" if math.isnan(v) else "Infinity" if v > 0 else "-Infinity"


def write_json(path, obj):
    """Write strict JSON (:func:`strict_json`), whole or not at all."""
    text = json.dumps(strict_json(obj), indent=2, default=_json_default, allow_nan=False) + "\n"
    atomic_write(path, lambda f: f.write(text))


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    return str(o)
