"""What a run writes: results.csv, metrics.json and run.json (the plots: :mod:`.plots`).

results.csv follows the FMI cross-check's CSV rules: comma separated, the
first column is time, the first line holds the double-quoted variable names
(``"time","plant.eta",...``), numbers in full precision.
"""
import csv
import json
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np


def results_array(recorder, execution):
    """``(names, data)``: column names with time first and an (n, m) float array."""
    rows = np.asarray(recorder.rows, dtype=float).reshape(-1, len(recorder.names) + 1)
    data = rows.copy()
    data[:, 0] = [execution.time_of(int(k)) for k in rows[:, 0]]
    return ["time"] + recorder.names, data


def write_results_csv(path, names, data):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, quoting=csv.QUOTE_NONE, escapechar="\\")
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in data:
            w.writerow([repr(float(x)) for x in row])


def read_results_csv(path):
    """``(names, data)`` of a results or reference CSV (quoted header)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = [h.strip().strip('"') for h in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float).reshape(-1, len(names))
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
