"""The gains file (format ``gimbal-cosim-gains``, version 1): build, write, validate.

Schema (every key required but ``created``, no other keys allowed)::

    {"format": "gimbal-cosim-gains", "version": 1,
     "created": ISO 8601 time (optional; the design pipeline writes none),
     "design": {...how the gains were made: free-form object...},
     "models": {
       "global":      {"states": [6 names], "inputs": [2], "integrated": ["eta", "eps"],
                       "schedule_scale": [6 positive numbers],
                       "subsystems": [{"x_e": [6], "u_e": [2], "w_e": [8],
                                       "K": [2 x 6], "K_xi": [2 x 2],
                                       "poles": [[re, im], ...]}, ...]},
       "local_inner": {... 3 states, 1 input, ["eps"] ...},
       "local_outer": {... 3 states, 1 input, ["eta"] ...}}}

Control law of subsystem i: ``u_i = u_e - K (x - x_e) + K_xi xi`` with
``xi_dot = r - y_pos`` (thesis eq 3.8), blended by eq 3.12 over
``d_i = || (x - x_e) / schedule_scale ||``.

The pipeline writes no time: the file is a function of the design's inputs
(the same bits for the same inputs and seed), and git dates the committed one.
"""
import json
import math
from datetime import datetime

from .errors import DesignError

from gimbal_controller.gains import FORMAT, MODELS as _READER_MODELS, VERSION

#: model key -> (states, inputs, integrated), as lists: the names are defined
#: once, by the controller that reads the file (gimbal_controller.gains).
MODELS = {key: tuple(list(names) for names in value) for key, value in _READER_MODELS.items()}
#: Disturbances w, thesis order: base pitch, roll; yaw, pitch, roll rates; accelerations.
DISTURBANCES = ("theta", "phi", "dpsi", "dtheta", "dphi", "ddpsi", "ddtheta", "ddphi")
_TOP_KEYS = ("format", "version", "design", "models")
_OPTIONAL_TOP_KEYS = ("created",)
_MODEL_KEYS = ("states", "inputs", "integrated", "schedule_scale", "subsystems")
_SUB_KEYS = ("x_e", "u_e", "w_e", "K", "K_xi", "poles")


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _keys(obj, expected, where, problems, optional=()):
    """Report missing and unknown keys of ``obj``; False when it is not an object."""
    if not isinstance(obj, dict):
        problems.append(f"{where}: expected an object, got {type(obj).__name__}")
        return False
    for k in expected:
        if k not in obj:
            problems.append(f"{where}: missing key {k!r}")
    for k in obj:
        if k not in expected and k not in optional:
            problems.append(f"{where}: unknown key {k!r}")
    return True


def _vector(v, n, where, problems, positive=False):
    if not (isinstance(v, list) and len(v) == n and all(_is_number(a) for a in v)):
        problems.append(f"{where}: expected a list of {n} finite numbers")
    elif positive and not all(a > 0 for a in v):
        problems.append(f"{where}: every entry must be > 0")


def _matrix(v, rows, cols, where, problems):
    if not (isinstance(v, list) and len(v) == rows
            and all(isinstance(r, list) and len(r) == cols and all(_is_number(a) for a in r)
                    for r in v)):
        problems.append(f"{where}: expected a {rows} x {cols} matrix (list of rows) of finite numbers")


def validate_gains(doc):
    """Every problem of a gains document, as ``"path: what"`` strings (empty: valid).

    Checks the exact key sets, format and version, the ISO time if any, the
    state/input/integrated names, every vector and matrix shape, finiteness,
    positive schedule scales and that every listed pole has a negative real part.
    """
    problems = []
    if not _keys(doc, _TOP_KEYS, "document", problems, optional=_OPTIONAL_TOP_KEYS):
        return problems
    if doc.get("format") != FORMAT:
        problems.append(f"format: expected {FORMAT!r}, got {doc.get('format')!r}")
    if doc.get("version") != VERSION or isinstance(doc.get("version"), bool):
        problems.append(f"version: expected {VERSION}, got {doc.get('version')!r}")
    if "created" in doc:
        created = doc["created"]
        try:
            datetime.fromisoformat(created)
        except (TypeError, ValueError):
            problems.append(f"created: expected an ISO 8601 time, got {created!r}")
    if "design" in doc and not isinstance(doc["design"], dict):
        problems.append("design: expected an object")
    models = doc.get("models")
    if not _keys(models, tuple(MODELS), "models", problems):
        return problems
    for name, (states, inputs, integrated) in MODELS.items():
        m = models.get(name)
        where = f"models.{name}"
        if m is None or not _keys(m, _MODEL_KEYS, where, problems):
            continue
        for key, expected in (("states", states), ("inputs", inputs), ("integrated", integrated)):
            if key in m and m[key] != expected:
                problems.append(f"{where}.{key}: expected {expected}, got {m[key]!r}")
        n, nu, ni = len(states), len(inputs), len(integrated)
        if "schedule_scale" in m:
            _vector(m["schedule_scale"], n, f"{where}.schedule_scale", problems, positive=True)
        subs = m.get("subsystems")
        if "subsystems" in m and not (isinstance(subs, list) and subs):
            problems.append(f"{where}.subsystems: expected a non-empty list")
            continue
        for i, s in enumerate(subs or []):
            w = f"{where}.subsystems[{i}]"
            if not _keys(s, _SUB_KEYS, w, problems):
                continue
            for key, size in (("x_e", n), ("u_e", nu), ("w_e", len(DISTURBANCES))):
                if key in s:
                    _vector(s[key], size, f"{w}.{key}", problems)
            if "K" in s:
                _matrix(s["K"], nu, n, f"{w}.K", problems)
            if "K_xi" in s:
                _matrix(s["K_xi"], nu, ni, f"{w}.K_xi", problems)
            poles = s.get("poles")
            if "poles" not in s:
                continue
            if not (isinstance(poles, list) and poles
                    and all(isinstance(q, list) and len(q) == 2 and all(_is_number(a) for a in q)
                            for q in poles)):
                problems.append(f"{w}.poles: expected a non-empty list of [re, im] pairs")
            elif any(q[0] >= 0.0 for q in poles):
                problems.append(f"{w}.poles: a pole has a non-negative real part "
                                f"(max re {max(q[0] for q in poles)!r})")
    return problems


def subsystem_entry(x_e, u_e, w_e, K, K_xi, poles):
    """One ``subsystems`` entry from arrays (poles complex)."""
    def vec(a):
        return [float(v) for v in a]

    def mat(a):
        return [[float(v) for v in row] for row in a]

    return {"x_e": vec(x_e), "u_e": vec(u_e), "w_e": vec(w_e), "K": mat(K), "K_xi": mat(K_xi),
            "poles": [[float(p.real), float(p.imag)] for p in poles]}


def document(design, models):
    """The whole gains document; ``models`` maps the three keys to their sections."""
    return {"format": FORMAT, "version": VERSION, "design": design, "models": models}


def write(doc, path):
    """Validate and write ``doc`` as JSON; raises DesignError listing every problem."""
    problems = validate_gains(doc)
    if problems:
        raise DesignError("gains document invalid:\n  " + "\n  ".join(problems))
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
