"""Tube comparison of a result signal against a reference signal.

In the spirit of the FMI cross-check's csv-compare (modelica-tools) and
FMPy's ``validate_signal``: the tube around the reference is the union, over
the reference's piecewise-linear graph, of rectangles of half-width
``time_tol`` (s) and half-height ``vtol`` ([y]). A result passes where every
compared result sample ``(t, y)`` lies inside the tube:

    lower(t) = min  y_ref(s) - vtol(t),   upper(t) = max  y_ref(s) + vtol(t),
    vtol(t)  = value_tol + rel_tol * max |y_ref(s)|,

with min/max over ``s in [t - time_tol, t + time_tol]`` clipped to the
reference span, and ``y_ref`` linearly interpolated at the window edges. The
time tolerance is what lets a slightly delayed step pass: near the edge the
window holds both the low and the high level.

Only result samples with ``t_ref[0] <= t <= t_ref[-1]`` are compared; the
others are reported as not compared (``compared`` False, tube NaN), since the
reference says nothing there. No FMU or master code here.
"""
from dataclasses import dataclass

import numpy as np

from gimbal_common.errors import GimbalCosimError

from .arrays import as_signal, as_time


class TubeError(GimbalCosimError, ValueError):
    """Bad input to a tube comparison; the message names the argument."""

    def __init__(self, message, argument=None):
        self.argument = argument
        super().__init__(message)


@dataclass(frozen=True)
class TubeResult:
    """Outcome of :func:`compare`.

    Attributes
    ----------
    passed : bool
        True iff every compared result sample lies inside the tube.
    n_violations : int
        Number of compared result samples outside the tube.
    first_violation_time : float or None
        Time of the first sample outside the tube, s; None if there is none.
    max_excess : float
        Largest distance of a result sample outside the tube, [y]; 0 if none.
    t : numpy.ndarray
        Result times, s.
    lower, upper : numpy.ndarray
        Tube bounds at the result times, [y]; NaN where not compared.
    compared : numpy.ndarray of bool
        Result samples within the reference's time span.
    """

    passed: bool
    n_violations: int
    first_violation_time: float | None
    max_excess: float
    t: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    compared: np.ndarray

    @property
    def n_compared(self):
        """Number of result samples that were compared."""
        return int(np.count_nonzero(self.compared))


def _time(t, name):
    return as_time(t, name, TubeError, min_size=1)


def _signal(y, n, name, t_name):
    return as_signal(y, n, name, TubeError, t_name)


def _tolerance(value, name):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TubeError(f"argument {name!r} must be a number, got {value!r}") from None
    if not (np.isfinite(v) and v >= 0.0):
        raise TubeError(f"argument {name!r} must be finite and >= 0, got {v!r}")
    return v


def _range_extrema(values, lo, hi):
    """Min and max of ``values[lo[i]:hi[i]]`` for every i; (+inf, -inf) where empty.

    Vectorised with ``ufunc.reduceat`` on interleaved ``(lo, hi)`` indices: the
    even slots are the wanted ranges, the odd ones (gaps) are discarded. A
    sentinel keeps index ``len(values)`` valid.
    """
    ext = np.append(values, 0.0)
    idx = np.column_stack((lo, hi)).ravel()
    empty = hi <= lo
    vmin = np.where(empty, np.inf, np.minimum.reduceat(ext, idx)[::2])
    vmax = np.where(empty, -np.inf, np.maximum.reduceat(ext, idx)[::2])
    return vmin, vmax


def _bounds(t, t_ref, y_ref, time_tol=0.0, value_tol=0.0, rel_tol=0.0):
    """Lower and upper tube bounds at the times ``t`` (which must lie within the reference span).

    Parameters
    ----------
    t : numpy.ndarray
        Times to evaluate the tube at, s, within ``[t_ref[0], t_ref[-1]]``.
    t_ref, y_ref : numpy.ndarray
        Reference, s and [y] (validated).
    time_tol, value_tol, rel_tol : float
        As in :func:`compare`.

    Returns
    -------
    lower, upper : numpy.ndarray
        Tube bounds, [y].
    """
    a = np.clip(t - time_tol, t_ref[0], t_ref[-1])
    b = np.clip(t + time_tol, t_ref[0], t_ref[-1])
    ya, yb = np.interp(a, t_ref, y_ref), np.interp(b, t_ref, y_ref)
    # reference samples strictly inside (a, b)
    lo = np.searchsorted(t_ref, a, side="right")
    hi = np.searchsorted(t_ref, b, side="left")
    vmin, vmax = _range_extrema(y_ref, lo, hi)
    ref_min = np.minimum(np.minimum(ya, yb), vmin)
    ref_max = np.maximum(np.maximum(ya, yb), vmax)
    vtol = value_tol + rel_tol * np.maximum(np.abs(ref_min), np.abs(ref_max))
    return ref_min - vtol, ref_max + vtol


def compare(t, y, t_ref, y_ref, time_tol=0.0, value_tol=0.0, rel_tol=0.0):
    """Check that the result ``(t, y)`` lies inside the tube around ``(t_ref, y_ref)``.

    Parameters
    ----------
    t, y : array_like
        Result times (s, strictly increasing) and values ([y]).
    t_ref, y_ref : array_like
        Reference times (s, strictly increasing) and values ([y]); any grid,
        independent of the result's.
    time_tol : float
        Half-width of the tube rectangles, s.
    value_tol : float
        Absolute half-height of the tube rectangles, [y].
    rel_tol : float
        Relative part of the half-height, times ``max |y_ref|`` over the window.

    Returns
    -------
    TubeResult

    Raises
    ------
    TubeError
        Non-increasing or non-finite times, NaN in a signal, mismatched
        lengths, negative tolerances, or no result sample within the
        reference's time span; the message names the argument.
    """
    t = _time(t, "t")
    y = _signal(y, t.size, "y", "t")
    t_ref = _time(t_ref, "t_ref")
    y_ref = _signal(y_ref, t_ref.size, "y_ref", "t_ref")
    time_tol = _tolerance(time_tol, "time_tol")
    value_tol = _tolerance(value_tol, "value_tol")
    rel_tol = _tolerance(rel_tol, "rel_tol")

    compared = (t >= t_ref[0]) & (t <= t_ref[-1])
    if not compared.any():
        raise TubeError(f"no sample of 't' ([{t[0]:g}, {t[-1]:g}] s) lies within the "
                        f"span of 't_ref' ([{t_ref[0]:g}, {t_ref[-1]:g}] s)")
    lower = np.full(t.shape, np.nan)
    upper = np.full(t.shape, np.nan)
    lower[compared], upper[compared] = _bounds(t[compared], t_ref, y_ref,
                                                   time_tol, value_tol, rel_tol)
    excess = np.zeros(t.shape)
    excess[compared] = np.maximum(np.maximum(lower[compared] - y[compared],
                                             y[compared] - upper[compared]), 0.0)
    bad = np.nonzero(excess > 0.0)[0]
    return TubeResult(
        passed=not bad.size,
        n_violations=int(bad.size),
        first_violation_time=float(t[bad[0]]) if bad.size else None,
        max_excess=float(excess.max()),
        t=t, lower=lower, upper=upper, compared=compared,
    )
