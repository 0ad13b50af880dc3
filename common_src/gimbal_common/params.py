"""Merging parameter overrides over a model's table of defaults, with type checks.

A model package declares ``PARAMETERS`` as ``(name, default, unit,
description, kind)`` rows (kind ``real``, ``integer``, ``string`` or an
:class:`~gimbal_common.enumerations.Enumeration`, whose default is an item
name);
:func:`merge` applies overrides and collects every type problem, so the
package's own ``validate`` only adds its range checks and raises one
:class:`gimbal_common.errors.ParameterError` with all problems.
"""
import math

from .enumerations import Enumeration


def merge(parameters, params):
    """Overrides ``params`` merged over the defaults of ``parameters``.

    Returns
    -------
    (dict, list)
        The values (``None`` where an override was unusable; reals as float,
        strings stripped and lower-cased, an enumeration's item name or FMI
        value as its item name) and the ``(name, why)`` problems: unknown
        names, wrong types, non-finite reals, no such item.
    """
    kinds = {row[0]: row[4] for row in parameters}
    out = {row[0]: row[1] for row in parameters}
    problems = []
    for name, value in ({} if params is None else dict(params)).items():
        kind = kinds.get(name)
        if kind is None:
            problems.append((name, "unknown parameter"))
            continue
        out[name] = None
        if isinstance(kind, Enumeration):
            out[name] = kind.parse(value)
            if out[name] is None:
                problems.append((name, kind.problem(value)))
        elif kind == "string":
            if isinstance(value, str):
                out[name] = value.strip().lower()
            else:
                problems.append((name, f"must be a string, got {type(value).__name__}"))
        elif kind == "integer":
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, int) and not isinstance(value, bool):
                out[name] = value
            else:
                problems.append((name, f"must be an integer, got {value!r}"))
        else:
            try:
                if isinstance(value, (bool, str)):
                    raise TypeError
                number = float(value)
            except (TypeError, ValueError):
                problems.append((name, f"must be a real number, got {value!r}"))
                continue
            if math.isfinite(number):
                out[name] = number
            else:
                problems.append((name, f"must be finite, got {number!r}"))
    return out, problems


def fmi_description(description, default, kind, bounds=None):
    """A parameter's description in an FMU: the table's text, an Enumeration's items, the
    default, and its declared range (``bounds = (min, max)``, either None).

    The pythonfmu slave and the native FMU writer both call this, so a block
    and its native stand-in describe a shared parameter alike.
    """
    if isinstance(kind, Enumeration):
        return f"{description}: {kind.listing()} [default {default} = {kind.value(default)}]"
    lo, hi = bounds or (None, None)
    span = ("" if lo is None and hi is None else f"; {lo} to {hi}" if lo is not None and hi is not None
            else f"; >= {lo}" if lo is not None else f"; <= {hi}")
    return f"{description} [default {default!r}{span}]"
