"""What a run writes: results.csv, metrics.json and run.json (the plots: :mod:`.plots`).

results.csv follows the FMI cross-check's CSV rules: comma separated, the
first column is time, the first line holds the double-quoted variable names
(``"time","plant.eta",...``), numbers in full precision. Each column is
written after its variable's FMI type: a Real as the shortest decimal that
reads back to the same double, an Integer and an Enumeration as integers (an
Enumeration's item value), a Boolean as 0 or 1, a String double-quoted
(a ``"`` in it doubled, as RFC 4180 has it).

In memory a run's results are ``(names, data)``: ``data`` is a float array
(Integers, Enumerations and Booleans as numbers, exact up to 2**53) in which
a String column holds NaN; the strings themselves are in a separate
``{column: [str, ...]}`` (:func:`results_text`).
"""
import csv
import json
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np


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
    with open(path, "w", newline="") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for i, row in enumerate(data):
            cells = [fmt[j](x) for j, x in enumerate(row)] if not strings else [
                '"' + strings[j][i].replace('"', '""') + '"' if j in strings else fmt[j](x)
                for j, x in enumerate(row)]
            f.write(",".join(cells) + "\n")


def read_results_csv(path, with_text=False):
    """``(names, data)`` of a results or reference CSV (quoted header).

    A cell that is not a number (a String column) is NaN in ``data``;
    ``with_text=True`` also returns ``{column: [str, ...]}`` of those columns.
    """
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f)]
    names = [h.strip().strip('"') for h in rows[0]]
    body = [r for r in rows[1:] if r]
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


def run_info(system, execution, result):
    """The run.json content: scenario, versions, FMU checksums, seeds, steps, timing."""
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
        "tools": {
            "gimbal-cosim": _version("gimbal-cosim"),
            "fmpy": _version("fmpy"),
            "pythonfmu": _version("pythonfmu"),
            "numpy": _version("numpy"),
            "python": sys.version.split()[0],
            "platform": platform.platform(),
        },
    }


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=2, default=_json_default)
        f.write("\n")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    return str(o)
