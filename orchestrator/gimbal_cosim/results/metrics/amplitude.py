"""Amplitude measures over a window: peak and RMS.

See :mod:`gimbal_cosim.results.metrics` for the conventions shared by every metric.
"""
import math

import numpy as np

from .checks import metric, signal_array, time_array, window


@metric("[y]", "max |y| over a window")
def peak(t, x, t_from=None, t_to=None):
    """Peak magnitude ``max |x|`` over ``[t_from, t_to]`` (default the whole record).

    Parameters
    ----------
    t : array_like
        Time, s.
    x : array_like
        Signal, [x].
    t_from, t_to : float, optional
        Window, s; edges interpolated linearly.

    Returns
    -------
    float
        Peak, [x].
    """
    t = time_array(t)
    _, xw = window(t, signal_array(x, t.size, "x"), t_from, t_to)
    return float(np.max(np.abs(xw)))


@metric("[y]", "time-weighted RMS over a window")
def rms(t, x, t_from=None, t_to=None):
    """Time-weighted RMS ``sqrt(integral x^2 dt / (t_to - t_from))``, trapezoid rule on ``x^2``.

    Parameters
    ----------
    t : array_like
        Time, s (non-uniform sampling is weighted by the sample spacing).
    x : array_like
        Signal, [x].
    t_from, t_to : float, optional
        Window, s; default the whole record; edges interpolated linearly.

    Returns
    -------
    float
        RMS, [x]. Over the same window ``rms**2 * (t_to - t_from) == ise``.
    """
    t = time_array(t)
    tw, xw = window(t, signal_array(x, t.size, "x"), t_from, t_to)
    return float(math.sqrt(np.trapezoid(xw * xw, tw) / (tw[-1] - tw[0])))
