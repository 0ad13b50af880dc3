"""Error integrals, eqs 3.22-3.24 of the thesis (ISE, IAE, ITAE), evaluated over
the record (or a window) instead of [0, inf).

See :mod:`gimbal_cosim.results.metrics` for the conventions shared by every metric.
"""
import numpy as np

from .checks import metric, signal_array, time_array, window


def _with_zero_crossings(t, e):
    """Insert the linearly interpolated zero crossings of ``e`` as extra samples.

    On the refined grid ``|e|`` of the piecewise-linear interpolant is itself
    piecewise linear, so integrating it node to node is exact.
    """
    ea, eb = e[:-1], e[1:]
    idx = np.nonzero(np.sign(ea) * np.sign(eb) < 0)[0]
    tz = t[idx] + ea[idx] / (ea[idx] - eb[idx]) * (t[idx + 1] - t[idx])
    return np.insert(t, idx + 1, tz), np.insert(e, idx + 1, 0.0)


@metric("[y]^2 s", "integral of e^2 dt (eq. 3.22)")
def ise(t, e, t_from=None, t_to=None):
    """Integrated square error, eq. 3.22: ``integral e^2 dt``, trapezoid rule on ``e^2``.

    Parameters
    ----------
    t : array_like
        Time, s.
    e : array_like
        Error signal, [e].
    t_from, t_to : float, optional
        Integration window, s; default the whole record.

    Returns
    -------
    float
        ISE, [e]^2 s.
    """
    t = time_array(t)
    tw, ew = window(t, signal_array(e, t.size, "e"), t_from, t_to)
    return float(np.trapezoid(ew * ew, tw))


@metric("[y] s", "integral of |e| dt (eq. 3.23)")
def iae(t, e, t_from=None, t_to=None):
    """Integrated absolute error, eq. 3.23: ``integral |e| dt``.

    The trapezoid rule is applied to ``|e|`` after inserting the zero
    crossings of ``e`` (linear interpolation), so the result is exact for a
    piecewise-linear ``e``; without them each sign change would add an error
    of order (sample spacing) x (jump in e).

    Parameters
    ----------
    t : array_like
        Time, s.
    e : array_like
        Error signal, [e].
    t_from, t_to : float, optional
        Integration window, s; default the whole record.

    Returns
    -------
    float
        IAE, [e] s.
    """
    t = time_array(t)
    tw, ew = _with_zero_crossings(*window(t, signal_array(e, t.size, "e"), t_from, t_to))
    return float(np.trapezoid(np.abs(ew), tw))


@metric("[y] s^2", "integral of (t - t0)|e| dt (eq. 3.24)")
def itae(t, e, t_from=None, t_to=None):
    """Integrated time-weighted absolute error, eq. 3.24: ``integral (t - t0) |e| dt``.

    ``t0 = t_from`` is the start of the integration window (the thesis
    integrates from the step at t = 0, so start the window at the step). As
    in :func:`iae` the zero crossings of ``e`` are inserted first; then on
    every sub-interval both ``t - t0`` and ``|e|`` are linear and their
    product (a quadratic) is integrated exactly,
    ``h/6 (2 w_a g_a + w_a g_b + w_b g_a + 2 w_b g_b)``. The result is
    therefore exact for piecewise-linear ``e``; the plain trapezoid rule on
    ``(t - t0)|e|`` would overestimate it by ``h^2/6 * (g_b - g_a)`` per interval.

    Parameters
    ----------
    t : array_like
        Time, s.
    e : array_like
        Error signal, [e].
    t_from, t_to : float, optional
        Integration window, s; default the whole record.

    Returns
    -------
    float
        ITAE, [e] s^2.
    """
    t = time_array(t)
    tw, ew = _with_zero_crossings(*window(t, signal_array(e, t.size, "e"), t_from, t_to))
    w, g, h = tw - tw[0], np.abs(ew), np.diff(tw)
    return float(np.sum(h / 6.0 * (2.0 * w[:-1] * g[:-1] + w[:-1] * g[1:]
                                   + w[1:] * g[:-1] + 2.0 * w[1:] * g[1:])))
