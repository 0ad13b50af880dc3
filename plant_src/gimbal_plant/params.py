"""Plant parameters: the single source of defaults, units and descriptions.

Defaults follow thesis Table 2.4, which is misaligned in the text and read as
docs/MODEL.md ("Reading the thesis") says. The outer products of inertia
missing from the table are taken from eqs 2.55/2.71 (Ixz_O = -4.764 kg m^2)
and as zero (Ixy_O). Inertia tensors are about the
pivot point, expressed in the gimbal's own frame, with the products entered as
tensor elements (eq. 2.35: ``J = [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], ...]``).

The motor rotors are direct drive and rigidly attached to the gimbal they
drive, so each rotor inertia is added to that body's inertia about its own
joint axis (``Izz`` of the outer, ``Iyy`` of the inner gimbal); the defaults are
the Table 2.3 values with its columns swapped (docs/MODEL.md: outer = the
203 N m motor, rotor 0.149 kg m^2). The plant owns the rotor inertias; the
actuators model the motors' electrical side and friction only.
"""
import math

from gimbal_common.errors import ParameterError

_DEG = math.pi / 180.0

#: Angular random walk 0.013 deg/sqrt(h) (Section 2.5) in rad/sqrt(s).
GYRO_ARW_DEFAULT = 0.013 * _DEG / 60.0

#: (name, default, unit, description, kind)
PARAMETERS = (
    ("Ixx_outer", 18.667, "kg.m2", "outer gimbal inertia Ixx about the pivot (Table 2.4)", "real"),
    ("Iyy_outer", 25.025, "kg.m2", "outer gimbal inertia Iyy about the pivot (Table 2.4)", "real"),
    ("Izz_outer", 9.9024, "kg.m2", "outer gimbal inertia Izz about the pivot (Table 2.4)", "real"),
    ("Ixy_outer", 0.0, "kg.m2", "outer gimbal product of inertia Ixy (not in Table 2.4; approx. 0)", "real"),
    ("Ixz_outer", -4.764, "kg.m2", "outer gimbal product of inertia Ixz (from eqs 2.55/2.71)", "real"),
    ("Iyz_outer", 0.0006029, "kg.m2", "outer gimbal product of inertia Iyz (Table 2.4)", "real"),
    ("m_outer", 93.48, "kg", "outer gimbal mass (Table 2.4)", "real"),
    ("rx_outer", -0.0957, "m", "outer gimbal CG offset from the pivot, x (outer frame)", "real"),
    ("ry_outer", -0.0000245, "m", "outer gimbal CG offset from the pivot, y (outer frame)", "real"),
    ("rz_outer", -0.3318, "m", "outer gimbal CG offset from the pivot, z (outer frame)", "real"),
    ("Ixx_inner", 14.508, "kg.m2", "inner gimbal inertia Ixx about the pivot (Table 2.4)", "real"),
    ("Iyy_inner", 2.8813, "kg.m2", "inner gimbal inertia Iyy about the pivot (Table 2.4)", "real"),
    ("Izz_inner", 14.409, "kg.m2", "inner gimbal inertia Izz about the pivot (Table 2.4)", "real"),
    ("Ixy_inner", 0.067255, "kg.m2", "inner gimbal product of inertia Ixy (Table 2.4)", "real"),
    ("Ixz_inner", 0.051688, "kg.m2", "inner gimbal product of inertia Ixz (Table 2.4)", "real"),
    ("Iyz_inner", 0.3639, "kg.m2", "inner gimbal product of inertia Iyz (Table 2.4)", "real"),
    ("m_inner", 82.07, "kg", "inner gimbal mass (Table 2.4)", "real"),
    ("rx_inner", -0.003269, "m", "inner gimbal CG offset from the pivot, x (inner frame)", "real"),
    ("ry_inner", 0.3477, "m", "inner gimbal CG offset from the pivot, y (inner frame)", "real"),
    ("rz_inner", -0.008242, "m", "inner gimbal CG offset from the pivot, z (inner frame)", "real"),
    ("I_rotor_outer", 0.149, "kg.m2", "outer motor rotor inertia, added to Izz_outer (Table 2.3, swapped columns)", "real"),
    ("I_rotor_inner", 0.0168, "kg.m2", "inner motor rotor inertia, added to Iyy_inner (Table 2.3, swapped columns)", "real"),
    ("g", 9.81, "m/s2", "gravitational acceleration (0 switches gravity off)", "real"),
    ("gyro_arw", GYRO_ARW_DEFAULT, "rad/sqrt(s)",
     "gyro angular random walk (white rate noise density); 0.013 deg/sqrt(h) = 3.78e-6 rad/sqrt(s); 0 = exact rates", "real"),
    ("seed", 0, "1", "seed of the gyro noise generator (numpy PCG64)", "integer"),
    ("max_step", 1e-3, "s", "largest internal RK4 step; a communication step is split into equal substeps no longer than this", "real"),
    ("eps_min", -20.0 * _DEG, "rad", "lower end stop of the inner axis (-20 deg)", "real"),
    ("eps_max", 80.0 * _DEG, "rad", "upper end stop of the inner axis (80 deg)", "real"),
    ("k_stop", 1.0e5, "N.m/rad", "end stop stiffness", "real"),
    ("c_stop", 540.0, "N.m.s/rad", "end stop damping (damping ratio about 0.5 with the inner inertia)", "real"),
    ("eta0", 0.0, "rad", "initial outer (yaw) angle", "real"),
    ("eps0", 0.0, "rad", "initial inner (pitch) angle", "real"),
    ("eta_dot0", 0.0, "rad/s", "initial outer relative rate", "real"),
    ("eps_dot0", 0.0, "rad/s", "initial inner relative rate", "real"),
)

DEFAULTS = {name: default for name, default, *_ in PARAMETERS}

#: ``{name: (min, max)}``, declared in the FMU's model description too. A communication
#: step h takes ceil(h / max_step) RK4 substeps: at least 1 us keeps that to 1000 a
#: millisecond (a 1 ms step in about 20 ms), where a smaller one would hang the run.
RANGES = {"max_step": (1e-6, None)}

#: The triangle inequality of principal moments holds within this relative slack.
TRIANGLE_SLACK = 1e-12
#: Decimals of the principal moments in the tensor messages.
MOMENT_DECIMALS = 6

_POSITIVE = ("Ixx_outer", "Iyy_outer", "Izz_outer", "Ixx_inner", "Iyy_inner", "Izz_inner",
             "m_outer", "m_inner", "max_step", "k_stop")
_NON_NEGATIVE = ("I_rotor_outer", "I_rotor_inner", "g", "gyro_arw", "c_stop")


def _tensor_problem(p, body):
    """Why the inertia tensor of ``body`` is not physical, or None."""
    import numpy as np  # only at validation, never in the stepping path

    J = np.array([[p[f"Ixx_{body}"], p[f"Ixy_{body}"], p[f"Ixz_{body}"]],
                  [p[f"Ixy_{body}"], p[f"Iyy_{body}"], p[f"Iyz_{body}"]],
                  [p[f"Ixz_{body}"], p[f"Iyz_{body}"], p[f"Izz_{body}"]]])
    lam = np.linalg.eigvalsh(J)
    if lam[0] <= 0.0:
        return f"inertia tensor is not positive definite (principal moments {lam.round(MOMENT_DECIMALS).tolist()} kg m^2)"
    if lam[0] + lam[1] < lam[2] * (1.0 - TRIANGLE_SLACK):
        return ("principal moments violate the triangle inequality "
                f"{lam.round(MOMENT_DECIMALS).tolist()} kg m^2 (no rigid body has them)")
    return None


def validate(params=None, where="GimbalPlant"):
    """Merge ``params`` over the defaults and check them.

    Returns
    -------
    dict
        Complete, checked parameter set (floats, ``seed`` as int).

    Raises
    ------
    ParameterError
        Naming every bad parameter at once.
    """
    params = dict(params or {})
    problems = []
    for name in params:
        if name not in DEFAULTS:
            problems.append((name, "unknown parameter"))
    p = {}
    for name, default, _unit, _desc, kind in PARAMETERS:
        value = params.get(name, default)
        try:
            if kind == "integer":
                if isinstance(value, float) and not value.is_integer():
                    raise ValueError
                value = int(value)
            else:
                value = float(value)
        except (TypeError, ValueError):
            problems.append((name, f"must be a number, got {value!r}"))
            continue
        if kind == "real" and not math.isfinite(value):
            problems.append((name, f"must be finite, got {value!r}"))
            continue
        p[name] = value
    for name in _POSITIVE:
        if name in p and not p[name] > 0.0:
            problems.append((name, f"must be > 0, got {p[name]!r}"))
    for name in _NON_NEGATIVE:
        if name in p and p[name] < 0.0:
            problems.append((name, f"must be >= 0, got {p[name]!r}"))
    for name, (low, _high) in RANGES.items():
        if name in p and p[name] > 0.0 and p[name] < low:
            problems.append((name, f"must be >= {low!r}, got {p[name]!r}"))
    if "seed" in p and p["seed"] < 0:
        problems.append(("seed", f"must be >= 0, got {p['seed']!r}"))
    if "eps_min" in p and "eps_max" in p and not p["eps_min"] < p["eps_max"]:
        problems.append(("eps_min", f"must be below eps_max ({p['eps_min']!r} >= {p['eps_max']!r})"))
    for body in ("outer", "inner"):
        keys = [f"I{a}_{body}" for a in ("xx", "yy", "zz", "xy", "xz", "yz")]
        if all(k in p for k in keys) and all(p[k] > 0 for k in keys[:3]):
            why = _tensor_problem(p, body)
            if why:
                problems.append((f"I*_{body}", why))
    if problems:
        raise ParameterError(problems, where=where)
    return p
