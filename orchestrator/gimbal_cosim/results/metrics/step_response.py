"""Step-response metrics: overshoot, rise and settling time, steady-state error.

The thesis design criteria (Ch. 3 intro) are: settling time <= 2 s,
overshoot <= 10 %, 2 % settling band, for position step responses.

See :mod:`gimbal_cosim.results.metrics` for the conventions shared by every metric.
"""
import math

import numpy as np

from .checks import MetricError, metric, scalar, signal_array, step_window, time_array, window


@metric("%", "percent overshoot of a step response")
def overshoot(t, y, r, y0=None, t_step=None):
    """Percent overshoot of a step response.

    ``100 * max(s * (y - r)) / |r - y0|`` over ``t >= t_step``, with
    ``s = sign(r - y0)`` the step direction; 0 if ``y`` never passes ``r``.
    A negative step therefore gives the same value as its mirror image.

    Parameters
    ----------
    t : array_like
        Time, s.
    y : array_like
        Response, [y].
    r : float
        Final reference value of the step, [y].
    y0 : float, optional
        Value before the step, [y]; default ``y`` interpolated at ``t_step``.
    t_step : float, optional
        Time of the step, s; default ``t[0]``.

    Returns
    -------
    float
        Overshoot, % of the step size ``|r - y0|``.
    """
    tw, yw, r, y0 = step_window(t, y, r, y0, t_step)
    s = math.copysign(1.0, r - y0)
    return 100.0 * max(float(np.max(s * (yw - r))), 0.0) / abs(r - y0)


def _first_crossing(tw, p, level):
    """First time the normalised progress ``p`` reaches ``level`` (linear interp.), inf if never."""
    hit = np.nonzero(p >= level)[0]
    if not hit.size:
        return math.inf
    i = int(hit[0])
    if i == 0:
        return float(tw[0])
    return float(tw[i - 1] + (level - p[i - 1]) / (p[i] - p[i - 1]) * (tw[i] - tw[i - 1]))


@metric("s", "10-90 % rise time of a step response")
def rise_time(t, y, r, y0=None, t_step=None, lower=0.1, upper=0.9):
    """Rise time of a step response, from ``lower`` to ``upper`` of the step (default 10-90 %).

    With the progress ``p = (y - y0) / (r - y0)`` (so negative steps work), the
    result is ``t_upper - t_lower`` where ``t_level`` is the first time after
    ``t_step`` at which ``p`` reaches ``level``, found by linear interpolation
    between the last sample below and the first sample at or above it.

    Parameters
    ----------
    t, y, r, y0, t_step
        As in :func:`overshoot` (s, [y], [y], [y], s).
    lower, upper : float
        Fractions of the step, ``0 <= lower < upper <= 1``.

    Returns
    -------
    float
        Rise time, s; ``inf`` if ``upper`` is not reached within the record.
    """
    tw, yw, r, y0 = step_window(t, y, r, y0, t_step)
    lower = scalar(lower, "lower", 0.0, 1.0)
    upper = scalar(upper, "upper", 0.0, 1.0)
    if not upper > lower:
        raise MetricError(f"argument 'upper' = {upper!r} must exceed 'lower' = {lower!r}",
                          argument="upper")
    p = (yw - y0) / (r - y0)
    return _first_crossing(tw, p, upper) - _first_crossing(tw, p, lower)


@metric("s", "settling time into a 2 % band, inf if never")
def settling_time(t, y, r, y0=None, t_step=None, band=0.02):
    """Settling time of a step response into a band of ``band * |r - y0|`` around ``r``.

    The time after ``t_step`` from which on ``|y - r| <= band * |r - y0|``
    holds to the end of the record. The last exit from the band is located by
    linear interpolation between the last sample outside and the next one.

    Parameters
    ----------
    t, y, r, y0, t_step
        As in :func:`overshoot` (s, [y], [y], [y], s).
    band : float
        Half-width of the band as a fraction of the step size (thesis: 0.02).

    Returns
    -------
    float
        Settling time measured from ``t_step``, s; 0 if the response never
        leaves the band, ``inf`` if it is outside the band at the end of the record.
    """
    tw, yw, r, y0 = step_window(t, y, r, y0, t_step)
    tol = scalar(band, "band", 0.0, None, low_open=True) * abs(r - y0)
    outside = np.nonzero(np.abs(yw - r) > tol)[0]
    if not outside.size:
        return 0.0
    k = int(outside[-1])
    if k == yw.size - 1:
        return math.inf
    edge = r + math.copysign(tol, yw[k] - r)
    t_exit = tw[k] + (edge - yw[k]) / (yw[k + 1] - yw[k]) * (tw[k + 1] - tw[k])
    return float(t_exit - tw[0])


@metric("[y]", "mean of r - y over the final 10 % of the record")
def steady_state_error(t, y, r, final_fraction=0.1, t_from=None):
    """Steady-state error: time-weighted mean of ``r - y`` over a final window.

    ``(1 / (t_end - t_a)) * integral_{t_a}^{t_end} (r - y) dt`` (trapezoid
    rule, so non-uniform sampling does not bias it), with ``t_a = t_from`` or,
    by default, the start of the last ``final_fraction`` of the record
    ``[t[0], t[-1]]``. Signed: positive when ``y`` stays below ``r``.

    Parameters
    ----------
    t : array_like
        Time, s.
    y : array_like
        Response, [y].
    r : float
        Reference, [y].
    final_fraction : float
        Length of the window as a fraction of the record, in (0, 1].
    t_from : float, optional
        Start of the window, s; overrides ``final_fraction``.

    Returns
    -------
    float
        Steady-state error, [y] (divide by the step size for the thesis's %).
    """
    t = time_array(t)
    y = signal_array(y, t.size)
    r = scalar(r, "r")
    if t_from is None:
        frac = scalar(final_fraction, "final_fraction", 0.0, 1.0, low_open=True)
        t_from = t[-1] - frac * (t[-1] - t[0])
    tw, yw = window(t, y, t_from, None)
    return float(np.trapezoid(r - yw, tw) / (tw[-1] - tw[0]))
