"""The LQI gains file: reading and checking (format ``gimbal-cosim-gains``, version 1).

Written by the design pipeline (``gimbal-cosim design``, gimbal_design) and
bundled into the Controller FMU as a resource. Per model (``global``,
``local_inner``, ``local_outer``) it holds the state, input and integrated
output names, the scale of each state for the scheduling distance, and the
subsystems: trim ``x_e``, ``u_e``, ``w_e``, gains ``K`` (inputs x states) and
``K_xi`` (inputs x integrated outputs), closed-loop poles. The control law of
a subsystem is ``u = u_e - K (x - x_e) + K_xi xi`` (thesis eq. 3.8).
"""
import json
import math

from gimbal_common.errors import GimbalCosimError

FORMAT = "gimbal-cosim-gains"
VERSION = 1

#: model -> (states, inputs, integrated outputs) the controller expects
MODELS = {
    "global": (("eta", "eps", "eta_dot", "eps_dot", "z_outer", "z_inner"), ("tau_outer", "tau_inner"),
               ("eta", "eps")),
    "local_inner": (("eps", "eps_dot", "z_inner"), ("tau_inner",), ("eps",)),
    "local_outer": (("eta", "eta_dot", "z_outer"), ("tau_outer",), ("eta",)),
}


class GainsError(GimbalCosimError, ValueError):
    """A gains file is missing, unreadable or does not match the format."""


def _matrix(m, rows, cols):
    return (isinstance(m, list) and len(m) == rows
            and all(isinstance(r, list) and len(r) == cols and all(_finite(v) for v in r) for r in m))


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _vector(v, n):
    return isinstance(v, list) and len(v) == n and all(_finite(x) for x in v)


def validate_gains(doc, models=tuple(MODELS)):
    """Problems of a gains document (empty list: valid), every one at once."""
    problems = []
    if not isinstance(doc, dict):
        return ["the document is not a JSON object"]
    if doc.get("format") != FORMAT:
        problems.append(f"format: expected {FORMAT!r}, got {doc.get('format')!r}")
    if doc.get("version") != VERSION:
        problems.append(f"version: expected {VERSION}, got {doc.get('version')!r}")
    all_models = doc.get("models")
    if not isinstance(all_models, dict):
        return problems + ["models: missing or not an object"]
    for name in models:
        where = f"models.{name}"
        m = all_models.get(name)
        if not isinstance(m, dict):
            problems.append(f"{where}: missing")
            continue
        states, inputs, integrated = MODELS[name]
        for key, expected in (("states", states), ("inputs", inputs), ("integrated", integrated)):
            if tuple(m.get(key, ())) != expected:
                problems.append(f"{where}.{key}: expected {list(expected)}, got {m.get(key)!r}")
        n, p, q = len(states), len(inputs), len(integrated)
        scale = m.get("schedule_scale")
        if not _vector(scale, n) or not all(s > 0 for s in scale):
            problems.append(f"{where}.schedule_scale: expected {n} positive numbers")
        subs = m.get("subsystems")
        if not isinstance(subs, list) or not subs:
            problems.append(f"{where}.subsystems: expected a non-empty list")
            continue
        for i, s in enumerate(subs):
            w = f"{where}.subsystems[{i}]"
            if not isinstance(s, dict):
                problems.append(f"{w}: not an object")
                continue
            if not _vector(s.get("x_e"), n):
                problems.append(f"{w}.x_e: expected {n} numbers")
            if not _vector(s.get("u_e"), p):
                problems.append(f"{w}.u_e: expected {p} numbers")
            if not _matrix(s.get("K"), p, n):
                problems.append(f"{w}.K: expected a {p} x {n} matrix")
            if not _matrix(s.get("K_xi"), p, q):
                problems.append(f"{w}.K_xi: expected a {p} x {q} matrix")
    return problems


def load_gains(path, models=tuple(MODELS)):
    """Read and check a gains file; raises :class:`GainsError` naming the file."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as exc:
        raise GainsError(f"gains file {path}: cannot read ({exc.strerror or exc})") from None
    except json.JSONDecodeError as exc:
        raise GainsError(f"gains file {path}: not JSON ({exc})") from None
    problems = validate_gains(doc, models)
    if problems:
        raise GainsError(f"gains file {path}: " + "; ".join(problems))
    return doc
