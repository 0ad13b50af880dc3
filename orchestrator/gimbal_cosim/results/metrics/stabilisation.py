"""Stabilisation metrics: RMS and peak error under base motion, drift and jitter
about the least-squares line.

See :mod:`gimbal_cosim.results.metrics` for the conventions shared by every metric.
"""
import math

import numpy as np

from .amplitude import peak, rms
from .checks import metric, signal_array, time_array, window


@metric("[y]", "RMS of a stabilisation error over a window")
def stab_rms(t, e, t_from=None, t_to=None):
    """RMS stabilisation error: :func:`rms` of an error signal under base motion.

    A thin wrapper over :func:`rms`, named separately so a scenario can ask
    for it by name, e.g. for an inertial rate (rad/s) or a line-of-sight
    angle error (rad) over a window after the transient.

    Returns
    -------
    float
        RMS of ``e`` over the window, [e].
    """
    return rms(t, e, t_from, t_to)


@metric("[y]", "peak |e| of a stabilisation error over a window")
def stab_peak(t, e, t_from=None, t_to=None):
    """Peak stabilisation error: :func:`peak` of an error signal under base motion.

    A thin wrapper over :func:`peak` (see :func:`stab_rms`).

    Returns
    -------
    float
        ``max |e|`` over the window, [e].
    """
    return peak(t, e, t_from, t_to)


def _linear_fit(tw, xw):
    """Least-squares line ``a + b (t - tw[0])`` through the window's samples,
    each weighted by its share of the window (trapezoid weights)."""
    h = np.diff(tw)
    w = np.zeros_like(tw)
    w[:-1] += 0.5 * h
    w[1:] += 0.5 * h
    s = tw - tw[0]
    sw, sxw = np.sum(w), np.sum(w * s)
    m_s, m_x = sxw / sw, np.sum(w * xw) / sw
    var = np.sum(w * (s - m_s) ** 2)
    b = np.sum(w * (s - m_s) * (xw - m_x)) / var
    return m_x - b * m_s, b


@metric("[y]/s", "slope of the least-squares line over a window")
def drift(t, x, t_from=None, t_to=None):
    """Drift rate: slope of the weighted least-squares line through ``x`` over the window.

    For a line-of-sight angle under base motion it is the slow wander the
    stabilisation loop leaves; the oscillation about that line is
    :func:`jitter_rms`. Each sample is weighted by its share of the window
    (trapezoid weights), so non-uniform sampling does not bias the fit.

    Parameters
    ----------
    t : array_like
        Time, s.
    x : array_like
        Signal, [x].
    t_from, t_to : float, optional
        Window, s; default the whole record.

    Returns
    -------
    float
        Slope, [x]/s (signed).
    """
    t = time_array(t)
    tw, xw = window(t, signal_array(x, t.size, "x"), t_from, t_to)
    return float(_linear_fit(tw, xw)[1])


def _detrended(t, x, t_from, t_to):
    t = time_array(t)
    tw, xw = window(t, signal_array(x, t.size, "x"), t_from, t_to)
    a, b = _linear_fit(tw, xw)
    return tw, xw - (a + b * (tw - tw[0]))


@metric("[y]", "RMS about the least-squares line over a window")
def jitter_rms(t, x, t_from=None, t_to=None):
    """Jitter: time-weighted RMS of ``x`` about its :func:`drift` line over the window.

    Parameters
    ----------
    t : array_like
        Time, s.
    x : array_like
        Signal (e.g. a line-of-sight deviation angle), [x].
    t_from, t_to : float, optional
        Window, s; default the whole record.

    Returns
    -------
    float
        RMS of the residual, [x]; the offset and the linear drift are removed.
    """
    tw, r = _detrended(t, x, t_from, t_to)
    return float(math.sqrt(np.trapezoid(r * r, tw) / (tw[-1] - tw[0])))


@metric("[y]", "peak |y - least-squares line| over a window")
def jitter_peak(t, x, t_from=None, t_to=None):
    """Peak ``|x - drift line|`` over the window (see :func:`jitter_rms`), [x]."""
    _tw, r = _detrended(t, x, t_from, t_to)
    return float(np.max(np.abs(r)))
