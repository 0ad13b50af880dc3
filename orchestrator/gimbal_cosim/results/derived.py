"""Derived signals: quantities computed after a run from recorded signals.

A scenario's ``derived:`` section names signals that no single FMU outputs
but that its expectations and plots need, for example the angle between the
plant's line of sight and the environment's target direction. Each entry is
``{name, function, args, scale, unit}``; the result is the column
``derived.<name>`` of results.csv, usable wherever ``instance.variable`` is.

The functions are pure NumPy on recorded time series. Vector arguments are
lists of three signals (earth-frame components, x forward, y starboard,
z down, as the plant's ``los_x/y/z``); they need not be unit vectors.
"""
import inspect

import numpy as np

#: The reserved instance name of derived signals in ``derived.<name>``.
PREFIX = "derived"


def _unit_rows(v):
    v = np.asarray(v, dtype=float)
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return v / np.where(n > 0.0, n, 1.0)


def angle_between(a, b):
    """Angle between two vector signals, rad, in [0, pi].

    ``atan2(|a x b|, a . b)``: unlike ``acos`` of the normalised dot
    product, accurate for tiny angles (and near pi), and independent of the
    vectors' lengths, so neither needs normalising.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Vector signals, e.g. a line of sight and a target position as
        (n, 3) recorded series; broadcast against each other.

    Returns
    -------
    float or ndarray, shape (...)
        The angle, rad; 0 where either vector is zero.
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("...i,...i->...", a, b))
    return float(angle) if angle.ndim == 0 else angle


def _deviation_frame(a0):
    """Right and up unit vectors perpendicular to the direction ``a0`` (earth z down)."""
    down = np.array([0.0, 0.0, 1.0])
    right = np.cross(down, a0)
    if np.linalg.norm(right) < 1e-12:      # looking straight up or down: any horizontal axis
        right = np.array([0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, a0)
    return right, up / np.linalg.norm(up)


def deviation_right(a):
    """Angular deviation of a direction signal from its first sample, to the right, rad.

    The component of ``a(t)`` along the horizontal axis perpendicular to
    ``a(0)`` (``z_down x a(0)``: to the right when looking along ``a(0)``),
    as the angle ``atan2(a . right, a . a(0))``. With :func:`deviation_up`
    it resolves a line-of-sight motion into the two axes an image sees.

    Parameters
    ----------
    a : ndarray, shape (n, 3)

    Returns
    -------
    ndarray, shape (n,)
        rad; 0 at the first sample.
    """
    a = _unit_rows(a)
    right, _up = _deviation_frame(a[0])
    return np.arctan2(a @ right, a @ a[0])


def deviation_up(a):
    """Angular deviation of a direction signal from its first sample, upwards, rad.

    As :func:`deviation_right` along ``up = right x a(0)`` (up in the image
    of a camera looking along ``a(0)`` with a level horizon).
    """
    a = _unit_rows(a)
    _right, up = _deviation_frame(a[0])
    return np.arctan2(a @ up, a @ a[0])


def tan_right(a):
    """``a_y / a_x``: the direction's central projection on the plane ``x = 1``, to the right.

    Scaled by a range ``D`` (``scale: 5000``) it is the thesis's picture-plane
    x (m) of a target seen along ``a`` (earth x forward, y starboard).
    Directions with ``a_x <= 0`` (behind the plane) give NaN.
    """
    a = np.asarray(a, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a[:, 0] > 0.0, a[:, 1] / a[:, 0], np.nan)


def tan_up(a):
    """``-a_z / a_x``: as :func:`tan_right`, upwards (earth z is down)."""
    a = np.asarray(a, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a[:, 0] > 0.0, -a[:, 2] / a[:, 0], np.nan)


def difference(a, b):
    """``a - b`` of two scalar signals."""
    return np.asarray(a, dtype=float) - np.asarray(b, dtype=float)


#: function name -> (function, {argument: "vector" or "scalar"}, unit of the result before ``scale``)
FUNCTIONS = {
    "angle_between": (angle_between, {"a": "vector", "b": "vector"}, "rad"),
    "deviation_right": (deviation_right, {"a": "vector"}, "rad"),
    "deviation_up": (deviation_up, {"a": "vector"}, "rad"),
    "tan_right": (tan_right, {"a": "vector"}, "1"),
    "tan_up": (tan_up, {"a": "vector"}, "1"),
    "difference": (difference, {"a": "scalar", "b": "scalar"}, None),
}


def compute(function, columns, scale=1.0):
    """Evaluate one derived signal.

    Parameters
    ----------
    function : str
        A key of :data:`FUNCTIONS`.
    columns : dict
        ``{argument: ndarray}``: shape (n,) for scalar arguments, (n, 3) for
        vector ones.
    scale : float
        Factor applied to the result (e.g. 1e6 for microradians).

    Returns
    -------
    ndarray, shape (n,)
    """
    func = FUNCTIONS[function][0]
    if len(next(iter(columns.values()))) == 0:
        return np.zeros(0)
    return scale * func(**columns)


def signature(function):
    """Argument names of a derived function, in order."""
    return list(inspect.signature(FUNCTIONS[function][0]).parameters)
