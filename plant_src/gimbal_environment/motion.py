"""Ship (gimbal base) motion as sums of sinusoids: presets, realisation, bounds.

Each base Euler angle (roll phi about x, pitch theta about y, yaw psi about z;
docs/MODEL.md) is a sum of three sinusoids, and its rate and acceleration are
the exact derivatives::

    angle(t) =  sum_i A_i sin(w_i t + p_i),          w_i = 2 pi f_i
    rate(t)  =  sum_i A_i w_i cos(w_i t + p_i)
    acc(t)   = -sum_i A_i w_i^2 sin(w_i t + p_i)

evaluated in closed form at the absolute time ``t`` (no integration, no
recursion over steps), so the values at a time do not depend on how it was
reached. A component is ``(A, f, p)``: amplitude (rad, >= 0), frequency (Hz,
>= 0; 0 gives the constant offset ``A sin(p)``, a static heel or trim) and
phase (rad).

Presets
-------
Periods follow ship motion: roll near a natural period of 10 s with 7 s and
15 s neighbours, pitch shorter (4.5-8 s), yaw slow (10-30 s). Amplitudes are
set against the disturbance bounds of thesis Table 2.6 (``w_G1..8``), with the
bound on the peak of a sum of sinusoids ``sum_i |A_i| w_i^k <= bound_k``
(k = 0 angle, 1 rate, 2 acceleration; :func:`table_2_6_margins`). Yaw angle
has no bound (psi is not in ``w_G``) and is kept to a few degrees.

=====  =====  ==========================================  ==========================================
preset axis   components (A rad, period s, phase rad)     peak / Table 2.6 bound (angle, rate, acc)
=====  =====  ==========================================  ==========================================
rough  roll   0.18, 10; 0.04, 7; 0.03, 15 (0, 2.1, 4.4)   0.2500/0.3927 = 0.637 (14.3 deg),
                                                          0.1616/0.1745 = 0.926, 0.1086/0.1745 = 0.622
rough  pitch  0.027, 6; 0.006, 4.5; 0.006, 8              0.0390/0.1571 = 0.248 (2.2 deg),
              (0.9, 3.3, 5.2)                             0.0414/0.0524 = 0.790, 0.0450/0.0524 = 0.860
rough  yaw    0.035, 30; 0.015, 20; 0.004, 10             0.0540 (3.1 deg, no bound),
              (1.7, 3.8, 0.6)                             0.0146/0.0175 = 0.834, 0.0046/0.0175 = 0.263
calm   roll   0.05, 10; 0.012, 7; 0.010, 15 (0.4, 2.7,    0.0720/0.3927 = 0.183 (4.1 deg),
              5.0)                                        0.0464/0.1745 = 0.266, 0.0312/0.1745 = 0.179
calm   pitch  0.008, 6; 0.002, 4.5; 0.002, 8              0.0120/0.1571 = 0.076 (0.7 deg),
              (1.2, 3.9, 0.3)                             0.0127/0.0524 = 0.243, 0.0139/0.0524 = 0.266
calm   yaw    0.010, 30; 0.005, 20; 0.001, 10             0.0160 (0.9 deg, no bound),
              (2.2, 4.6, 1.0)                             0.0043/0.0175 = 0.246, 0.0013/0.0175 = 0.076
zero   all    amplitudes 0                                0
=====  =====  ==========================================  ==========================================

So rough uses 79-93 % and calm 24-27 % of the tightest bound of each axis
(the rate bound for roll and yaw, the acceleration bound for pitch). The
bounds are not enforced on custom components or a ``scale`` above 1; check
them with :func:`table_2_6_margins`.

Random phases
-------------
``seed > 0`` replaces every phase with ``2 pi u``, ``u = random.Random(seed)
.random()`` drawn in the order roll_1, roll_2, roll_3, pitch_1, ..., yaw_3
(all nine drawn, whatever the amplitudes), so one seed is one sea-state
realisation with the same spectrum. ``seed = 0`` keeps the given phases.
"""
import math
import random

from gimbal_common.enumerations import Enumeration

#: Base axes, in output order.
AXES = ("roll", "pitch", "yaw")

#: Sinusoids per axis.
N_COMPONENTS = 3

#: The ``preset`` parameter's choices; "custom" uses the per-component parameters.
PRESET_NAMES = Enumeration("MotionPreset", (
    ("zero", "no base motion"),
    ("calm", "calm sea: 24-27 % of the tightest Table 2.6 bound of each axis"),
    ("rough", "rough sea: 79-93 % of the tightest Table 2.6 bound of each axis"),
    ("custom", "the per-component parameters <axis>_amp_<i>, <axis>_freq_<i>, <axis>_phase_<i>"),
), "base (ship deck) motion")

#: Outputs of :func:`evaluate`, in order (the GimbalPlant's base-motion inputs).
QUANTITIES = ("roll", "pitch", "yaw", "roll_rate", "pitch_rate", "yaw_rate",
              "roll_acc", "pitch_acc", "yaw_acc")

#: Thesis Table 2.6 bounds (symmetric, +-) of the disturbances ``w_G1..8``:
#: theta, phi (rad), Euler-angle rates (rad/s) and accelerations (rad/s^2).
#: There is no bound on the yaw angle psi.
TABLE_2_6_BOUNDS = {
    "pitch": math.pi / 20.0,       # w_G1 theta
    "roll": math.pi / 8.0,         # w_G2 phi
    "yaw_rate": math.pi / 180.0,   # w_G3 dpsi/dt
    "pitch_rate": math.pi / 60.0,  # w_G4 dtheta/dt
    "roll_rate": math.pi / 18.0,   # w_G5 dphi/dt
    "yaw_acc": math.pi / 180.0,    # w_G6
    "pitch_acc": math.pi / 60.0,   # w_G7
    "roll_acc": math.pi / 18.0,    # w_G8
}


def _c(amp, period, phase):
    return (amp, 1.0 / period, phase)


#: ``{preset: {axis: ((A rad, f Hz, phase rad), ...)}}``; table in the module docstring.
PRESETS = {
    "zero": {axis: ((0.0, 0.0, 0.0),) * N_COMPONENTS for axis in AXES},
    "calm": {
        "roll": (_c(0.05, 10.0, 0.4), _c(0.012, 7.0, 2.7), _c(0.010, 15.0, 5.0)),
        "pitch": (_c(0.008, 6.0, 1.2), _c(0.002, 4.5, 3.9), _c(0.002, 8.0, 0.3)),
        "yaw": (_c(0.010, 30.0, 2.2), _c(0.005, 20.0, 4.6), _c(0.001, 10.0, 1.0)),
    },
    "rough": {
        "roll": (_c(0.18, 10.0, 0.0), _c(0.04, 7.0, 2.1), _c(0.03, 15.0, 4.4)),
        "pitch": (_c(0.027, 6.0, 0.9), _c(0.006, 4.5, 3.3), _c(0.006, 8.0, 5.2)),
        "yaw": (_c(0.035, 30.0, 1.7), _c(0.015, 20.0, 3.8), _c(0.004, 10.0, 0.6)),
    },
}


def random_phases(seed):
    """The nine phases (rad, in [0, 2 pi)) of realisation ``seed``, in draw order.

    Order roll_1, roll_2, roll_3, pitch_1, ..., yaw_3 (module docstring).
    """
    rng = random.Random(seed)
    return tuple(2.0 * math.pi * rng.random() for _ in range(len(AXES) * N_COMPONENTS))


def realise(components, scale=1.0, seed=0):
    """Components with amplitudes times ``scale`` and, for ``seed > 0``, random phases.

    Parameters
    ----------
    components : dict
        ``{axis: ((A, f, phase), ...)}`` for every axis of :data:`AXES`.
    scale : float
        Amplitude factor (>= 0).
    seed : int
        0 keeps the phases; > 0 draws them (:func:`random_phases`).

    Returns
    -------
    dict
        ``{axis: ((A, f, phase), ...)}``, a new table.
    """
    phases = iter(random_phases(seed)) if seed > 0 else None
    out = {}
    for axis in AXES:
        out[axis] = tuple((scale * a, f, next(phases) if phases else p)
                          for a, f, p in components[axis])
    return out


def angular_terms(components):
    """``((A, w, phase), ...)`` per axis in :data:`AXES` order, ``w = 2 pi f`` (rad/s)."""
    return tuple(tuple((a, 2.0 * math.pi * f, p) for a, f, p in components[axis])
                 for axis in AXES)


def evaluate(terms, t, xp=math):
    """Angles, rates and accelerations at time ``t`` (s), :data:`QUANTITIES` order.

    ``terms`` from :func:`angular_terms`. ``xp`` supplies ``sin``/``cos``
    (``math`` for floats, ``numpy`` for arrays of times).
    """
    sin, cos = xp.sin, xp.cos
    ang, rate, acc = [], [], []
    for axis_terms in terms:
        x = v = a = 0.0
        for amp, w, p in axis_terms:
            arg = w * t + p
            s = amp * sin(arg)
            x = x + s
            v = v + amp * w * cos(arg)
            a = a - w * w * s
        ang.append(x)
        rate.append(v)
        acc.append(a)
    return tuple(ang) + tuple(rate) + tuple(acc)


def peak_values(components):
    """Upper bound of ``|q(t)|`` over all t for each of :data:`QUANTITIES`.

    ``sum_i |A_i| w_i^k`` with k = 0, 1, 2 for angle, rate, acceleration; the
    least upper bound when the frequencies are incommensurate.
    """
    out = {}
    for axis in AXES:
        for k, suffix in enumerate(("", "_rate", "_acc")):
            out[axis + suffix] = sum(abs(a) * (2.0 * math.pi * f) ** k
                                     for a, f, _p in components[axis])
    return {q: out[q] for q in QUANTITIES}


def table_2_6_margins(components):
    """Peak / Table 2.6 bound for each bounded quantity (<= 1 means within the table).

    Returns
    -------
    dict
        ``{quantity: ratio}`` for the keys of :data:`TABLE_2_6_BOUNDS` (every
        quantity but the yaw angle), in :data:`QUANTITIES` order.
    """
    peaks = peak_values(components)
    return {q: peaks[q] / TABLE_2_6_BOUNDS[q] for q in QUANTITIES if q in TABLE_2_6_BOUNDS}
