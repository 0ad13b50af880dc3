"""Parameters of the two gimbal actuators: defaults, units and validation.

:data:`PARAMETERS` is the single source of defaults; the FMU wrapper registers
exactly these names.  Suffix ``_outer`` is the yaw axis (eta), ``_inner`` the
pitch axis (eps).

Motor data (thesis Table 2.3) are read with the columns swapped
(docs/MODEL.md, "Reading the thesis's tables"): the outer axis gets the 203 N m
motor (R 0.83 Ohm, L 0.91 mH, Km = Kb = 5.11, 2.71 N m Coulomb friction, 181
ripple cycles/rev) and the inner axis the 35.3 N m motor (R 1.2 Ohm, L 4 mH,
Km = Kb = 1.5, 0.54 N m, 91 cycles/rev); Table 2.6 bounds the motor torques at
+-203 / +-35.3 N m, which is what the swap restores.  Bearing friction comes
from Tables 2.1 / 2.2, with the LuGre damping sigma1 read in N m s/rad (the
table prints N m/rad).  This table owns these values: the controller's torque
limits and friction estimate, the design models and the BLOCKS.md notes take
them from here.

Supply voltage
--------------
``V_supply`` = 160 V stands for a rectified 115 VAC bus (115 * sqrt(2) = 163 V,
less diode drops).  It is enough for peak current at the speed bounds of
Table 2.5:

* outer, 20 rad/s: R * T_peak / Km + Kb * w = 0.83 * 39.73 + 5.11 * 20
  = 33.0 + 102.2 = 135.2 V < 160 V (peak current available up to 24.9 rad/s);
* inner, 12 rad/s: 1.2 * 23.53 + 1.5 * 12 = 28.2 + 18.0 = 46.2 V < 160 V
  (peak current available up to 87.8 rad/s).

Motor friction stiffness
------------------------
The motor's Coulomb friction is a second Dahl element.  Its default stiffness
is ``sigma0_motor = sigma0 * T_fric_motor / Tc`` (bearing values of the same
axis, computed from the table below), i.e. the motor element has the same
pre-sliding angle ``Tc / sigma0`` as the bearing: 0.226 rad outer, 0.030 rad
inner.  The default is that number; it is not recomputed when a run changes
``T_fric_motor``, ``sigma0`` or ``Tc``.
"""

from gimbal_common.enumerations import Enumeration
from gimbal_common.errors import ParameterError
from gimbal_common.params import merge

#: The two axes, in output order.
AXES = ("outer", "inner")

#: The bearing friction models (parameter ``friction_model``; the model branches on the value).
FRICTION_MODELS = Enumeration("FrictionModel", (
    ("dahl", "Dahl: Coulomb level Tc with bristle stiffness sigma0"),
    ("lugre", "LuGre: stiction Ts, Stribeck velocity vs and exponent delta, damping sigma1, viscous sigma2"),
    ("none", "no bearing friction (the motor's Coulomb friction stays)"),
), "bearing friction model of both axes")

# Per-axis data: name -> (outer default, inner default, unit, description);
# None: computed from the other rows (_axis_default).
_AXIS_DATA = (
    ("R", 0.83, 1.2, "Ohm", "armature resistance"),
    ("L", 0.91e-3, 4e-3, "H", "armature inductance"),
    ("Km", 5.11, 1.5, "N.m/A", "motor torque constant"),
    ("Kb", 5.11, 1.5, "V.s/rad", "back-EMF constant"),
    ("T_peak", 203.0, 35.3, "N.m",
     "peak motor torque; the torque command and the produced torque are clipped to it"),
    ("T_fric_motor", 2.71, 0.54, "N.m",
     "motor Coulomb friction level (Dahl element, always on; 0 removes it)"),
    ("sigma0_motor", None, None, "N.m/rad",
     "motor friction Dahl stiffness; default sigma0*T_fric_motor/Tc gives the "
     "bearing's pre-sliding angle"),
    ("ripple_pct", 4.0, 4.0, "1",
     "torque ripple amplitude, percent of the mean motor torque (average to peak)"),
    ("ripple_cycles", 181.0, 91.0, "1", "torque ripple cycles per revolution of the axis"),
    ("Tc", 18.1, 2.7, "N.m", "bearing Coulomb friction torque (Dahl and LuGre)"),
    ("Ts", 22.6, 3.4, "N.m", "bearing static (stiction) torque (LuGre only)"),
    ("vs", 0.001, 0.001, "rad/s", "Stribeck velocity (LuGre only)"),
    ("delta", 2.0, 2.0, "1", "Stribeck shape exponent (LuGre only)"),
    ("sigma0", 80.0, 90.0, "N.m/rad", "bearing bristle stiffness (Dahl and LuGre)"),
    ("sigma1", 8.9, 9.48, "N.m.s/rad", "bearing bristle damping (LuGre only)"),
    ("sigma2", 0.0, 0.0, "N.m.s/rad", "bearing viscous friction coefficient (LuGre only)"),
)

_AXIS_LONG = {"outer": "outer (yaw, eta) axis", "inner": "inner (pitch, eps) axis"}


def _axis_default(name, axis_index):
    """The default of ``name`` on one axis; ``sigma0_motor`` from the bearing and motor rows."""
    column = {row[0]: row[1 + axis_index] for row in _AXIS_DATA}
    if name == "sigma0_motor":     # the bearing's pre-sliding angle (module docstring)
        return column["sigma0"] * column["T_fric_motor"] / column["Tc"]
    return column[name]


def _build_parameters():
    rows = []
    for axis_index, axis in enumerate(AXES):
        for name, _outer, _inner, unit, text in _AXIS_DATA:
            default = _axis_default(name, axis_index)
            rows.append((f"{name}_{axis}", float(default), unit,
                         f"{_AXIS_LONG[axis]}: {text}", "real"))
    rows += [
        ("V_supply", 160.0, "V",
         "DC bus voltage limiting the current-controller output (rectified 115 VAC)", "real"),
        ("current_loop_hz", 10000.0, "Hz",
         "sample rate of the digital PI current controller", "real"),
        ("current_bw_hz", 1000.0, "Hz",
         "closed-loop bandwidth of the current controller (pole-zero cancellation design)",
         "real"),
        ("friction_model", "dahl", "1", "bearing friction model of both axes", FRICTION_MODELS),
    ]
    return tuple(rows)


#: ``(name, default, unit, description, kind)`` for every parameter;
#: kind is ``"real"`` or, for ``friction_model``, :data:`FRICTION_MODELS`.
PARAMETERS = _build_parameters()

#: ``{name: default}``.
DEFAULTS = {row[0]: row[1] for row in PARAMETERS}


#: ``{name: (min, max)}``, declared in the FMU's model description too. A communication
#: step h takes ceil(h * current_loop_hz) current-loop substeps: at most 1 MHz keeps that
#: to 1000 a millisecond, where a larger rate would hang the run.
RANGES = {"current_loop_hz": (None, 1e6)}

_POSITIVE = ("R", "L", "Km", "Kb", "T_peak", "Tc", "sigma0", "sigma0_motor", "vs", "delta")
_NON_NEGATIVE = ("T_fric_motor", "sigma1", "sigma2", "ripple_pct", "ripple_cycles", "Ts")
_POSITIVE_SHARED = ("V_supply", "current_loop_hz", "current_bw_hz")


def validate(params=None):
    """Merge ``params`` over :data:`DEFAULTS` and check every value.

    Parameters
    ----------
    params : dict or None
        ``{name: value}``, any subset of :data:`PARAMETERS`.

    Returns
    -------
    dict
        All parameters: reals as ``float``, ``friction_model`` as its item
        name (given as a name in any case, or as its value).

    Raises
    ------
    gimbal_common.errors.ParameterError
        Listing every problem found (unknown names, wrong types, non-finite
        numbers, out-of-range values), not only the first.
    """
    out, problems = merge(PARAMETERS, params)

    def check(name, ok, why):
        value = out[name]
        if value is not None and not ok(value):
            problems.append((name, f"{why}, got {value!r}"))

    for axis in AXES:
        for base in _POSITIVE:
            check(f"{base}_{axis}", lambda x: x > 0.0, "must be > 0")
        for base in _NON_NEGATIVE:
            check(f"{base}_{axis}", lambda x: x >= 0.0, "must be >= 0")
    for name in _POSITIVE_SHARED:
        check(name, lambda x: x > 0.0, "must be > 0")
    for name, (_low, high) in RANGES.items():
        check(name, lambda x, high=high: x <= high, f"must be <= {high!r}")

    model = out["friction_model"]  # None when merge found no item
    if model == "lugre":
        for axis in AXES:
            ts, tc = out[f"Ts_{axis}"], out[f"Tc_{axis}"]
            if ts is not None and tc is not None and ts < tc:
                problems.append((f"Ts_{axis}",
                                 f"must be >= Tc_{axis} = {tc!r} for LuGre, got {ts!r}"))

    f_loop, f_bw = out["current_loop_hz"], out["current_bw_hz"]
    if f_loop is not None and f_bw is not None and f_loop > 0.0 and f_bw > 0.0:
        if not f_bw < f_loop / 4.0:
            problems.append(("current_bw_hz",
                             f"must be below current_loop_hz/4 = {f_loop / 4.0!r} "
                             f"for a well-damped digital loop, got {f_bw!r}"))
    if problems:
        raise ParameterError(problems, where="gimbal_actuators")
    return out


def axis_params(params, axis):
    """The parameters of one axis without their ``_<axis>`` suffix.

    Parameters
    ----------
    params : dict
        Output of :func:`validate`.
    axis : {"outer", "inner"}

    Returns
    -------
    dict
        ``{"R": ..., "L": ..., ...}`` plus the shared parameters.
    """
    suffix = "_" + axis
    result = {name[:-len(suffix)]: value for name, value in params.items()
              if name.endswith(suffix)}
    for name in ("V_supply", "current_loop_hz", "current_bw_hz", "friction_model"):
        result[name] = params[name]
    return result
