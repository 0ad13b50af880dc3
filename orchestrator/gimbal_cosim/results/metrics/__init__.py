"""Scalar performance metrics of recorded signals (step response, error integrals).

Pure functions on numpy arrays, no FMU or master code, so they can be used on
a finished CSV as well as by a live observer. Every function takes the time
``t`` (s, 1-D, strictly increasing, possibly non-uniform) and one signal of the
same length; ``[y]`` below stands for the unit of that signal (rad, rad/s, ...).

Conventions shared by all functions:

* Signals are treated as the **piecewise-linear interpolant** of their
  samples. Window edges (``t_from``, ``t_to``, ``t_step``) need not be sample
  times: the signal is interpolated linearly there.

:data:`METRICS` maps a metric name to ``(function, unit, description)`` so a
scenario file can ask for metrics by name through :func:`compute`. The
metrics live in families (:mod:`.step_response`, :mod:`.amplitude`,
:mod:`.integrals`, :mod:`.stabilisation`, :mod:`.crossings`); each registers
its functions with :func:`.checks.metric`.
"""
import inspect

# The families register their metrics as they are imported, in this order (the order of METRICS).
from . import step_response, amplitude, integrals, stabilisation, crossings  # noqa: F401,I001
from .amplitude import peak, rms
from .checks import METRICS, MetricError, signal_array, time_array
from .crossings import drops, first_time
from .integrals import iae, ise, itae
from .stabilisation import drift, jitter_peak, jitter_rms, stab_peak, stab_rms
from .step_response import overshoot, rise_time, settling_time, steady_state_error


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
        t = time_array(t, "t")
        y = signal_array(y, t.size, "y")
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


__all__ = ["METRICS", "MetricError", "compute", "arguments", "describe", *METRICS]
