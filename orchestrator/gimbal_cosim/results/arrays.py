"""Checks of the time and signal arrays that metrics and tube comparisons take.

One implementation for both; each caller passes its own exception class (a
:class:`gimbal_common.errors.GimbalCosimError` subclass taking
``(message, argument=name)``) and gets messages that name the argument and
the first bad sample.
"""
import numpy as np


def _raise(error, message, name):
    raise error(message, argument=name)


def as_array(x, name, error):
    """``x`` as a float ndarray, or ``error`` naming ``name``."""
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        _raise(error, f"argument {name!r} is not numeric: {exc}", name)


def check_finite(a, name, error):
    """Raise ``error`` at the first NaN or infinite sample of ``a``."""
    bad = np.nonzero(~np.isfinite(a))[0]
    if bad.size:
        i = int(bad[0])
        what = "NaN" if np.isnan(a[i]) else "a non-finite value"
        _raise(error, f"argument {name!r} contains {what} at index {i} ({bad.size} non-finite sample(s))", name)


def as_time(t, name, error, min_size=1):
    """A 1-D, finite, strictly increasing time array with at least ``min_size`` samples."""
    a = as_array(t, name, error)
    if a.ndim != 1 or a.size < min_size:
        _raise(error, f"argument {name!r} must be 1-D with at least {min_size} sample(s), "
                      f"got shape {a.shape}", name)
    check_finite(a, name, error)
    bad = np.nonzero(np.diff(a) <= 0.0)[0]
    if bad.size:
        i = int(bad[0])
        _raise(error, f"argument {name!r} must be strictly increasing: {name}[{i + 1}] = "
                      f"{float(a[i + 1])!r} <= {name}[{i}] = {float(a[i])!r}", name)
    return a


def as_signal(y, n, name, error, t_name="t"):
    """A finite 1-D array of ``n`` samples (the length of the time array ``t_name``)."""
    a = as_array(y, name, error)
    if a.ndim != 1:
        _raise(error, f"argument {name!r} must be 1-D, got shape {a.shape}", name)
    if a.size != n:
        _raise(error, f"argument {name!r} has {a.size} samples but {t_name!r} has {n}", name)
    check_finite(a, name, error)
    return a
