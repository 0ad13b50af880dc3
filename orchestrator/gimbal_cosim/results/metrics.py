"""Scalar performance metrics of recorded signals (step response, error integrals).

Pure functions on numpy arrays, no FMU or master code, so they can be used on
a finished CSV as well as by a live observer. Every function takes the time
``t`` (s, 1-D, strictly increasing, possibly non-uniform) and one signal of the
same length; ``[y]`` below stands for the unit of that signal (rad, rad/s, ...).

Conventions shared by all functions:

* Signals are treated as the **piecewise-linear interpolant** of their
  samples. Window edges (``t_from``, ``t_to``, ``t_step``) need not be sample
  times: the signal is interpolated linearly there.
* The thesis design criteria (Ch. 3 intro) are: settling time <= 2 s,
  overshoot <= 10 %, 2 % settling band, for position step responses. The
  error integrals are eqs 3.22-3.24 (ISE, IAE, ITAE), evaluated over the
  record instead of [0, inf).

:data:`METRICS` maps a metric name to ``(function, unit, description)`` so a
scenario file can ask for metrics by name through :func:`compute`.
"""
import inspect
import math

import numpy as np

from gimbal_common.errors import GimbalCosimError

from .arrays import as_signal, as_time


class MetricError(GimbalCosimError, ValueError):
    """A metric was asked for by an unknown name or with bad arguments.

    Parameters
    ----------
    message : str
        What is wrong, naming the offending argument.
    metric : str, optional
        Metric name, when raised through :func:`compute`.
    argument : str, optional
        Name of the offending argument (``"t"``, ``"y"``, ``"band"``, ...).
    """

    def __init__(self, message, metric=None, argument=None):
        self.metric = metric
        self.argument = argument
        super().__init__(message)


# ------------------------------------------------------------------ validation
def _time(t, name="t"):
    """``t`` as a float array: 1-D, >= 2 samples, finite, strictly increasing."""
    return as_time(t, name, MetricError, min_size=2)


def _signal(y, n, name="y"):
    """``y`` as a finite 1-D float array of length ``n`` (the length of ``t``)."""
    return as_signal(y, n, name, MetricError)


def _scalar(value, name, low=None, high=None, low_open=False):
    """A finite float, optionally within [low, high] (or (low, high] if ``low_open``)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise MetricError(f"argument {name!r} must be a number, got {value!r}", argument=name) from None
    if not math.isfinite(v):
        raise MetricError(f"argument {name!r} must be finite, got {v!r}", argument=name)
    too_low = low is not None and (v <= low if low_open else v < low)
    if too_low or (high is not None and v > high):
        lo = ("(" if low_open else "[") + ("-inf" if low is None else repr(float(low)))
        hi = ("inf)" if high is None else repr(float(high)) + "]")
        raise MetricError(f"argument {name!r} = {v!r} outside {lo}, {hi}", argument=name)
    return v


def _window(t, y, t_from, t_to):
    """Samples of the interpolant on [t_from, t_to], edges interpolated and included."""
    t_from = t[0] if t_from is None else _scalar(t_from, "t_from", t[0], t[-1])
    t_to = t[-1] if t_to is None else _scalar(t_to, "t_to", t[0], t[-1])
    if not t_to > t_from:
        raise MetricError(f"window is empty: 't_from' = {float(t_from)!r} "
                          f"must be < 't_to' = {float(t_to)!r}", argument="t_to")
    inside = (t > t_from) & (t < t_to)
    tw = np.concatenate(([t_from], t[inside], [t_to]))
    yw = np.concatenate(([np.interp(t_from, t, y)], y[inside], [np.interp(t_to, t, y)]))
    return tw, yw


def _step(t, y, r, y0, t_step):
    """Validated step description: window from t_step, target r, start y0, direction."""
    t = _time(t)
    y = _signal(y, t.size)
    r = _scalar(r, "r")
    t_step = t[0] if t_step is None else _scalar(t_step, "t_step", t[0], t[-1])
    if t_step >= t[-1]:
        raise MetricError(f"argument 't_step' = {float(t_step)!r} leaves no record after the step",
                          argument="t_step")
    tw, yw = _window(t, y, t_step, None)
    y0 = yw[0] if y0 is None else _scalar(y0, "y0")
    if r == y0:
        raise MetricError(f"step size is zero: r = y0 = {r!r}", argument="r")
    return tw, yw, r, y0


# ------------------------------------------------------------ step response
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
    tw, yw, r, y0 = _step(t, y, r, y0, t_step)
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
    tw, yw, r, y0 = _step(t, y, r, y0, t_step)
    lower = _scalar(lower, "lower", 0.0, 1.0)
    upper = _scalar(upper, "upper", 0.0, 1.0)
    if not upper > lower:
        raise MetricError(f"argument 'upper' = {upper!r} must exceed 'lower' = {lower!r}",
                          argument="upper")
    p = (yw - y0) / (r - y0)
    return _first_crossing(tw, p, upper) - _first_crossing(tw, p, lower)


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
    tw, yw, r, y0 = _step(t, y, r, y0, t_step)
    tol = _scalar(band, "band", 0.0, None, low_open=True) * abs(r - y0)
    outside = np.nonzero(np.abs(yw - r) > tol)[0]
    if not outside.size:
        return 0.0
    k = int(outside[-1])
    if k == yw.size - 1:
        return math.inf
    edge = r + math.copysign(tol, yw[k] - r)
    t_exit = tw[k] + (edge - yw[k]) / (yw[k + 1] - yw[k]) * (tw[k + 1] - tw[k])
    return float(t_exit - tw[0])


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
    t = _time(t)
    y = _signal(y, t.size)
    r = _scalar(r, "r")
    if t_from is None:
        frac = _scalar(final_fraction, "final_fraction", 0.0, 1.0, low_open=True)
        t_from = t[-1] - frac * (t[-1] - t[0])
    tw, yw = _window(t, y, t_from, None)
    return float(np.trapezoid(r - yw, tw) / (tw[-1] - tw[0]))


# ------------------------------------------------------- amplitude measures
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
    t = _time(t)
    _, xw = _window(t, _signal(x, t.size, "x"), t_from, t_to)
    return float(np.max(np.abs(xw)))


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
    t = _time(t)
    tw, xw = _window(t, _signal(x, t.size, "x"), t_from, t_to)
    return float(math.sqrt(np.trapezoid(xw * xw, tw) / (tw[-1] - tw[0])))


# ------------------------------------------------------------ error integrals
def _with_zero_crossings(t, e):
    """Insert the linearly interpolated zero crossings of ``e`` as extra samples.

    On the refined grid ``|e|`` of the piecewise-linear interpolant is itself
    piecewise linear, so integrating it node to node is exact.
    """
    ea, eb = e[:-1], e[1:]
    idx = np.nonzero(np.sign(ea) * np.sign(eb) < 0)[0]
    tz = t[idx] + ea[idx] / (ea[idx] - eb[idx]) * (t[idx + 1] - t[idx])
    return np.insert(t, idx + 1, tz), np.insert(e, idx + 1, 0.0)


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
    t = _time(t)
    tw, ew = _window(t, _signal(e, t.size, "e"), t_from, t_to)
    return float(np.trapezoid(ew * ew, tw))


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
    t = _time(t)
    tw, ew = _with_zero_crossings(*_window(t, _signal(e, t.size, "e"), t_from, t_to))
    return float(np.trapezoid(np.abs(ew), tw))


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
    t = _time(t)
    tw, ew = _with_zero_crossings(*_window(t, _signal(e, t.size, "e"), t_from, t_to))
    w, g, h = tw - tw[0], np.abs(ew), np.diff(tw)
    return float(np.sum(h / 6.0 * (2.0 * w[:-1] * g[:-1] + w[:-1] * g[1:]
                                   + w[1:] * g[:-1] + 2.0 * w[1:] * g[1:])))


# ------------------------------------------------------------- stabilisation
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
    t = _time(t)
    tw, xw = _window(t, _signal(x, t.size, "x"), t_from, t_to)
    return float(_linear_fit(tw, xw)[1])


def _detrended(t, x, t_from, t_to):
    t = _time(t)
    tw, xw = _window(t, _signal(x, t.size, "x"), t_from, t_to)
    a, b = _linear_fit(tw, xw)
    return tw, xw - (a + b * (tw - tw[0]))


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


def jitter_peak(t, x, t_from=None, t_to=None):
    """Peak ``|x - drift line|`` over the window (see :func:`jitter_rms`), [x]."""
    _tw, r = _detrended(t, x, t_from, t_to)
    return float(np.max(np.abs(r)))


# ------------------------------------------------------------------ events
def first_time(t, x, level, t_from=None):
    """First time at which ``x`` reaches ``level`` (``x >= level``), s; inf if never.

    For a flag signal (0/1, or a track state 0/1/2) it is the time of the
    first lock, e.g. ``level: 1``. Sample times are returned (a flag has no
    meaningful interpolation between samples).

    Parameters
    ----------
    t : array_like
        Time, s.
    x : array_like
        Signal, [x].
    level : float
        Threshold, [x].
    t_from : float, optional
        Ignore samples before this time, s.

    Returns
    -------
    float
        Time, s, measured from the start of the record (``t[0]``).
    """
    t = _time(t)
    x = _signal(x, t.size, "x")
    level = _scalar(level, "level")
    keep = np.ones(t.size, bool) if t_from is None else t >= _scalar(t_from, "t_from", t[0], t[-1])
    hit = np.nonzero(keep & (x >= level))[0]
    return float(t[hit[0]] - t[0]) if hit.size else math.inf


def drops(t, x, level, t_from=None):
    """Number of times ``x`` falls from ``>= level`` to ``< level``.

    For a track flag it counts track losses (``level: 1``). Counted on the
    samples from ``t_from`` on (default the whole record).

    Returns
    -------
    float
        The count (a whole number), 1.
    """
    t = _time(t)
    x = _signal(x, t.size, "x")
    level = _scalar(level, "level")
    if t_from is not None:
        x = x[t >= _scalar(t_from, "t_from", t[0], t[-1])]
    above = x >= level
    return float(np.count_nonzero(above[:-1] & ~above[1:]))


# ----------------------------------------------------------------- registry
#: name -> (function, unit, short description). "[y]" is the signal's unit.
METRICS = {
    "overshoot": (overshoot, "%", "percent overshoot of a step response"),
    "rise_time": (rise_time, "s", "10-90 % rise time of a step response"),
    "settling_time": (settling_time, "s", "settling time into a 2 % band, inf if never"),
    "steady_state_error": (steady_state_error, "[y]", "mean of r - y over the final 10 % of the record"),
    "peak": (peak, "[y]", "max |y| over a window"),
    "rms": (rms, "[y]", "time-weighted RMS over a window"),
    "ise": (ise, "[y]^2 s", "integral of e^2 dt (eq. 3.22)"),
    "iae": (iae, "[y] s", "integral of |e| dt (eq. 3.23)"),
    "itae": (itae, "[y] s^2", "integral of (t - t0)|e| dt (eq. 3.24)"),
    "stab_rms": (stab_rms, "[y]", "RMS of a stabilisation error over a window"),
    "stab_peak": (stab_peak, "[y]", "peak |e| of a stabilisation error over a window"),
    "drift": (drift, "[y]/s", "slope of the least-squares line over a window"),
    "jitter_rms": (jitter_rms, "[y]", "RMS about the least-squares line over a window"),
    "jitter_peak": (jitter_peak, "[y]", "peak |y - least-squares line| over a window"),
    "first_time": (first_time, "s", "first time y >= level (inf if never), from the record start"),
    "drops": (drops, "1", "number of falls of y from >= level to < level"),
}


def _keywords(func):
    """``[(name, default or inspect.Parameter.empty)]`` of the keyword arguments after (t, y)."""
    params = list(inspect.signature(func).parameters.values())[2:]
    return [(p.name, p.default) for p in params]


def compute(name, t, y, **kwargs):
    """Evaluate the metric ``name`` of :data:`METRICS` on ``(t, y)``.

    Parameters
    ----------
    name : str
        Metric name, a key of :data:`METRICS`.
    t : array_like
        Time, s, strictly increasing.
    y : array_like
        Signal (response or error), same length as ``t``.
    **kwargs
        The metric's keyword arguments (see :func:`describe`), e.g. ``r=1.0``.

    Returns
    -------
    float
        The metric in the unit given by ``METRICS[name][1]``.

    Raises
    ------
    MetricError
        Unknown name, unknown/missing keyword, or bad data; the message names
        the metric and the offending argument (``t`` and ``y`` by these names).
    """
    if name not in METRICS:
        raise MetricError(f"unknown metric {name!r}; known: {', '.join(METRICS)}",
                          metric=name, argument="name")
    func = METRICS[name][0]
    try:
        t = _time(t, "t")
        y = _signal(y, t.size, "y")
        known = dict(_keywords(func))
        for key in kwargs:
            if key not in known:
                raise MetricError(f"unknown argument {key!r}; accepted: {', '.join(known) or 'none'}",
                                  argument=key)
        for key, default in known.items():
            if default is inspect.Parameter.empty and key not in kwargs:
                raise MetricError(f"missing required argument {key!r}", argument=key)
        return func(t, y, **kwargs)
    except MetricError as exc:
        raise MetricError(f"metric {name!r}: {exc}", metric=name, argument=exc.argument) from None


def arguments():
    """``{name: (unit, {keyword: default or inspect.Parameter.empty})}`` of every metric.

    Scenario files are checked against it (unknown keywords are errors); the
    unit string uses ``[y]`` for the signal's own unit.
    """
    return {name: (unit, dict(_keywords(func))) for name, (func, unit, _d) in METRICS.items()}


def describe():
    """A plain-text table of the metrics: name, unit, keyword arguments, description.

    Required keywords are shown bare, optional ones as ``name=default``.

    Returns
    -------
    str
        One line per metric, for the scenario documentation.
    """
    lines = []
    for name, (func, unit, text) in METRICS.items():
        kws = ", ".join(k if d is inspect.Parameter.empty else f"{k}={d!r}" for k, d in _keywords(func))
        lines.append(f"{name:<19} {unit:<9} ({kws})  {text}")
    return "\n".join(lines)
