"""Dynamic friction: Dahl (thesis eqs 2.23-2.24) and LuGre (eqs 2.25-2.27).

Both models share one bristle state ``z`` (rad) obeying

    dz/dt = v - sigma0 * |v| * z / s,

with ``s = Tc`` for Dahl and ``s = s(v)`` (Stribeck curve) for LuGre.  With the
relative velocity ``v`` held over a step this ODE is linear in ``z`` with
constant coefficients, so :func:`dahl_update` integrates it exactly:

    z_ss = sign(v) * s / sigma0,
    z   <- z_ss + (z - z_ss) * exp(-sigma0 * |v| * dt / s).

Any step length is exact, ``v == 0`` leaves ``z`` untouched, and ``|z|`` never
exceeds ``max(|z|, s / sigma0)``: there is no chatter at zero velocity by
construction.  Torques are positive when they oppose positive motion.

Functions take and return plain floats and use :mod:`math` only, so they port
one-to-one to C.
"""
import math


def stribeck(v, Tc, Ts, vs, delta):
    """Stribeck level ``s(v) = Tc + (Ts - Tc) * exp(-(|v|/vs)**delta)``.

    Parameters
    ----------
    v : float
        Relative velocity, rad/s.
    Tc, Ts : float
        Coulomb and static friction torque, N m.
    vs : float
        Stribeck velocity, rad/s (> 0).
    delta : float
        Shape exponent (> 0).

    Returns
    -------
    float
        Friction level, N m (always > 0 for valid parameters).  Equals
        ``sigma0 * g(v)`` of eq 2.27; the sign of eq 2.22 is left out.
    """
    return Tc + (Ts - Tc) * math.exp(-(abs(v) / vs) ** delta)


def dahl_update(z, v, dt, sigma0, s):
    """Exact bristle update over ``dt`` with ``v`` held.

    Parameters
    ----------
    z : float
        Bristle deflection at the start of the step, rad.
    v : float
        Relative velocity, rad/s, constant over the step.
    dt : float
        Step length, s (>= 0).
    sigma0 : float
        Bristle stiffness, N m/rad (> 0).
    s : float
        Sliding friction level, N m: ``Tc`` for Dahl, ``stribeck(v, ...)``
        for LuGre.  ``s <= 0`` means no friction element and returns 0.

    Returns
    -------
    float
        Deflection at the end of the step, rad.
    """
    if v == 0.0:
        return z
    if s <= 0.0:
        return 0.0
    z_ss = s / sigma0 if v > 0.0 else -s / sigma0
    return z_ss + (z - z_ss) * math.exp(-sigma0 * abs(v) * dt / s)


def dahl_rate(z, v, sigma0, s):
    """Bristle rate ``dz/dt = v - sigma0 * |v| * z / s`` (eqs 2.24, 2.25), rad/s.

    The right-hand side that :func:`dahl_update` integrates exactly, for the
    design tools: plain arithmetic, so it broadcasts over NumPy arrays, and
    ``|v|`` is written ``v * sign(Re v)`` so that complex-step
    differentiation gives the derivative ``sign(v)`` (0 at rest: there the
    bristle is a spring, ``dz/dt = v``).

    Parameters
    ----------
    z : float or array
        Bristle deflection, rad.
    v : float or array
        Relative velocity, rad/s.
    sigma0 : float or array
        Bristle stiffness, N m/rad (> 0).
    s : float or array
        Sliding friction level, N m (> 0): ``Tc`` for Dahl.
    """
    sign = (v.real > 0.0) * 1.0 - (v.real < 0.0) * 1.0
    return v - sigma0 * (v * sign) * z / s


def dahl_torque(z, sigma0):
    """Dahl friction torque ``F = sigma0 * z`` (eq 2.23), N m."""
    return sigma0 * z


def lugre_update(z, v, dt, sigma0, Tc, Ts, vs, delta):
    """Exact LuGre bristle update over ``dt`` with ``v`` held (eq 2.25).

    Parameters are those of :func:`dahl_update` and :func:`stribeck`.

    Returns
    -------
    float
        Deflection at the end of the step, rad.
    """
    return dahl_update(z, v, dt, sigma0, stribeck(v, Tc, Ts, vs, delta))


def lugre_torque(z, v, sigma0, sigma1, sigma2, s):
    """LuGre friction torque (eq 2.26), N m.

    ``F = sigma0 * z + sigma1 * dz/dt + sigma2 * v`` with ``dz/dt`` evaluated
    from ``z`` and ``v`` (eq 2.25).

    Parameters
    ----------
    z : float
        Bristle deflection, rad.
    v : float
        Relative velocity, rad/s.
    sigma0 : float
        Bristle stiffness, N m/rad.
    sigma1 : float
        Bristle damping, N m s/rad.
    sigma2 : float
        Viscous coefficient, N m s/rad.
    s : float
        ``stribeck(v, ...)``, N m (> 0).
    """
    z_dot = v - sigma0 * abs(v) * z / s
    return sigma0 * z + sigma1 * z_dot + sigma2 * v
