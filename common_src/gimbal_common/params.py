"""Merging parameter overrides over a model's table of defaults, with type checks.

A model package declares ``PARAMETERS`` as ``(name, default, unit,
description, kind)`` rows (kind ``real``, ``integer`` or ``string``);
:func:`merge` applies overrides and collects every type problem, so the
package's own ``validate`` only adds its range checks and raises one
:class:`gimbal_common.errors.ParameterError` with all problems.
"""
import math


def merge(parameters, params):
    """Overrides ``params`` merged over the defaults of ``parameters``.

    Returns
    -------
    (dict, list)
        The values (``None`` where an override was unusable; reals as float,
        strings stripped and lower-cased) and the ``(name, why)`` problems:
        unknown names, wrong types, non-finite reals.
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
        if kind == "string":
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
