"""Discrete-time building blocks of the controllers: PI and pre-filter.

Both are pure functions of numbers with their state passed in and returned,
so they port to C as they stand.

Discretisation (sample time ``h`` = the controller's communication step):

* PI, parallel form ``C(s) = Kp + Ki / s`` (the form that reproduces the
  thesis's Section 3.1 results, docs/MODEL.md): the integral by the trapezoidal rule (Tustin),
  ``x_k = x_{k-1} + Ki h (e_k + e_{k-1}) / 2``, ``u_k = Kp e_k + x_k``.
  Tustin keeps the integrator's phase at low frequency and maps the stable
  half plane onto the unit disc; at 1 kHz against loop bandwidths of a few
  hertz the choice changes responses by far less than the thesis's rounding.
* Anti-windup by clamping: when the output would exceed ``+-u_max`` it is
  clipped, and an integrator increment that drives it into the limit is
  taken only up to the point where the output reaches the limit (so the
  integrator never winds up beyond it, and still reaches it). Increments
  that ease the limit are always taken. Off by default (``u_max = inf``), as
  in the thesis.
* First-order pre-filter ``1 / (tau s + 1)``, ``tau = 1 / (2 pi f_c)``,
  discretised exactly for a held input (zero-order hold, matched pole):
  ``y_k = a y_{k-1} + (1 - a) r_k``, ``a = exp(-h / tau)``.
"""
import math


def pi_step(x, e_prev, e, kp, ki, h, u_max=math.inf):
    """One PI sample.

    Parameters
    ----------
    x : float
        Integrator state (output units).
    e_prev, e : float
        Previous and current error.
    kp, ki : float
        Proportional gain and integral gain (per second).
    h : float
        Sample time, s.
    u_max : float
        Output limit (same units as the output); ``inf`` disables clamping.

    Returns
    -------
    (u, x_new, saturated) : (float, float, bool)
    """
    x_new = x + ki * h * 0.5 * (e + e_prev)
    u = kp * e + x_new
    if -u_max <= u <= u_max:
        return u, x_new, False
    limit = math.copysign(u_max, u)
    if (x_new - x) * limit > 0.0:
        # an increment into the limit is taken only up to where the output
        # reaches it (never beyond, never backwards)
        x_cap = limit - kp * e
        x_new = max(min(x_new, x_cap), x) if limit > 0.0 else min(max(x_new, x_cap), x)
    u = kp * e + x_new
    return (u_max if u > u_max else -u_max if u < -u_max else u), x_new, True


def prefilter_coefficient(cutoff_hz, h):
    """``a = exp(-2 pi f_c h)`` of the first-order pre-filter; 0 for f_c = inf."""
    if math.isinf(cutoff_hz):
        return 0.0
    return math.exp(-2.0 * math.pi * cutoff_hz * h)


def prefilter_step(y, r, a):
    """One pre-filter sample: ``y_k = a y_{k-1} + (1 - a) r_k``."""
    return a * y + (1.0 - a) * r
