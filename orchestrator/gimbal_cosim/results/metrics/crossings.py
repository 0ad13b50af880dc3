"""Level crossings: when a signal first reaches a level, how often it falls below.

See :mod:`gimbal_cosim.results.metrics` for the conventions shared by every metric.
"""
import math

import numpy as np

from .checks import metric, scalar, signal_array, time_array


@metric("s", "first time y >= level (inf if never), from the record start")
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
    t = time_array(t)
    x = signal_array(x, t.size, "x")
    level = scalar(level, "level")
    keep = np.ones(t.size, bool) if t_from is None else t >= scalar(t_from, "t_from", t[0], t[-1])
    hit = np.nonzero(keep & (x >= level))[0]
    return float(t[hit[0]] - t[0]) if hit.size else math.inf


@metric("1", "number of falls of y from >= level to < level")
def drops(t, x, level, t_from=None):
    """Number of times ``x`` falls from ``>= level`` to ``< level``.

    For a track flag it counts track losses (``level: 1``). Counted on the
    samples from ``t_from`` on (default the whole record).

    Returns
    -------
    float
        The count (a whole number), 1.
    """
    t = time_array(t)
    x = signal_array(x, t.size, "x")
    level = scalar(level, "level")
    if t_from is not None:
        x = x[t >= scalar(t_from, "t_from", t[0], t[-1])]
    above = x >= level
    return float(np.count_nonzero(above[:-1] & ~above[1:]))
