"""What every metric shares: its error, the argument checks and the registry it joins.

:func:`metric` registers a function in :data:`METRICS` under its own name,
with the unit of its value (``[y]`` stands for the signal's unit) and a short
description; a new metric is one decorated function in its family's module.
"""
import math

import numpy as np

from gimbal_common.errors import GimbalCosimError

from ..arrays import as_signal, as_time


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


#: name -> (function, unit, short description), in the order the families register them.
METRICS = {}


def metric(unit, description):
    """Register the decorated function as a metric of that name, with ``unit`` and ``description``."""
    def register(func):
        METRICS[func.__name__] = (func, unit, description)
        return func
    return register


def time_array(t, name="t"):
    """``t`` as a float array: 1-D, >= 2 samples, finite, strictly increasing."""
    return as_time(t, name, MetricError, min_size=2)


def signal_array(y, n, name="y"):
    """``y`` as a finite 1-D float array of length ``n`` (the length of ``t``)."""
    return as_signal(y, n, name, MetricError)


def scalar(value, name, low=None, high=None, low_open=False):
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


def window(t, y, t_from, t_to):
    """Samples of the interpolant on [t_from, t_to], edges interpolated and included."""
    t_from = t[0] if t_from is None else scalar(t_from, "t_from", t[0], t[-1])
    t_to = t[-1] if t_to is None else scalar(t_to, "t_to", t[0], t[-1])
    if not t_to > t_from:
        raise MetricError(f"window is empty: 't_from' = {float(t_from)!r} "
                          f"must be < 't_to' = {float(t_to)!r}", argument="t_to")
    inside = (t > t_from) & (t < t_to)
    tw = np.concatenate(([t_from], t[inside], [t_to]))
    yw = np.concatenate(([np.interp(t_from, t, y)], y[inside], [np.interp(t_to, t, y)]))
    return tw, yw


def step_window(t, y, r, y0, t_step):
    """Validated step description: window from t_step, target r, start y0, direction."""
    t = time_array(t)
    y = signal_array(y, t.size)
    r = scalar(r, "r")
    t_step = t[0] if t_step is None else scalar(t_step, "t_step", t[0], t[-1])
    if t_step >= t[-1]:
        raise MetricError(f"argument 't_step' = {float(t_step)!r} leaves no record after the step",
                          argument="t_step")
    tw, yw = window(t, y, t_step, None)
    y0 = yw[0] if y0 is None else scalar(y0, "y0")
    if r == y0:
        raise MetricError(f"step size is zero: r = y0 = {r!r}", argument="r")
    return tw, yw, r, y0
