"""The five FMI 2.0 variable types as the master stores, converts and checks them.

FMI 2.0 has four ways to get and set a value (``fmi2Get/SetReal``,
``...Integer``, ``...Boolean``, ``...String``) for five variable types: an
Enumeration is read and written as an Integer. The master keeps values in
ctypes arrays of the *kind* the FMI functions take (:data:`CTYPES`):

========== ============ ======================= ===============================
type       kind         stored as               a scenario gives it as
========== ============ ======================= ===============================
Real       Real         ``c_double``            a number
Integer    Integer      ``c_int``               an integer
Enumeration Integer     ``c_int`` (item value)  an item name or an item value
Boolean    Boolean      ``c_int`` (0 or 1)      ``true`` / ``false``
String     String       ``c_char_p`` (UTF-8)    a string
========== ============ ======================= ===============================

Declared attributes (unit, min, max, nominal) are the variable's own, else
those of its declared type (``<TypeDefinitions><SimpleType>``): :func:`declared`.
"""
from __future__ import annotations

import ctypes
import math
import numbers
from typing import Any

import numpy as np

#: The kind (FMI get/set function family) of every FMI 2.0 variable type.
KIND_OF: dict[str, str] = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
                           "Boolean": "Boolean", "String": "String"}
#: The kinds in the order the master sets and gets them.
KINDS: tuple[str, ...] = ("Real", "Integer", "Boolean", "String")
#: The ctypes element type of each kind (fmi2Real, fmi2Integer, fmi2Boolean, fmi2String).
CTYPES: dict[str, type] = {"Real": ctypes.c_double, "Integer": ctypes.c_int,
                           "Boolean": ctypes.c_int, "String": ctypes.c_char_p}
#: Types whose values are numbers (events may add a bias to them).
NUMERIC: frozenset[str] = frozenset({"Real", "Integer"})
#: fmi2Integer's range.
INT_MIN, INT_MAX = -2**31, 2**31 - 1


def declared(v: Any, attribute: str) -> str | None:
    """The variable's ``unit``, ``min``, ``max`` or ``nominal``: its own, else its declared type's.

    Parameters
    ----------
    v : fmpy.model_description.ModelVariable
    attribute : str

    Returns
    -------
    str or None
        As written in modelDescription.xml (None when neither declares it).
    """
    own = getattr(v, attribute, None)
    if own is not None:
        return own
    return getattr(v.declaredType, attribute, None) if v.declaredType is not None else None


def items(v: Any) -> dict[str, int]:
    """An Enumeration variable's items, ``{name: value}`` (empty for other types)."""
    if v.type != "Enumeration" or v.declaredType is None:
        return {}
    return {i.name: int(i.value) for i in v.declaredType.items}


def to_value(v: Any, x: Any, check_items: bool = True) -> bool | int | float | str:
    """A scenario's value ``x`` as a value of variable ``v``'s type: float, int (also an
    Enumeration's item value), bool or str.

    Parameters
    ----------
    v : fmpy.model_description.ModelVariable
    x : object
        A YAML number, bool or string: a number for a Real, an integer for an
        Integer, an item name or an item value for an Enumeration, true or
        false for a Boolean, a string for a String.
    check_items : bool
        Refuse an integer that is no item value of an Enumeration (an FMI
        host as such passes any integer on: the FMU judges it).

    Raises
    ------
    ValueError
        With a message saying what the variable takes ("is Integer, got 'a'").
    """
    t = v.type
    if t == "Real":
        if isinstance(x, numbers.Real) and not _is_bool(x):
            return float(x)
    elif t == "Integer":
        if isinstance(x, numbers.Integral) and not _is_bool(x):
            return int(x)
    elif t == "Enumeration":
        known = items(v)
        if isinstance(x, str) and x in known:
            return known[x]
        if isinstance(x, numbers.Integral) and not _is_bool(x) and (
                not check_items or not known or int(x) in known.values()):
            return int(x)
        names = ", ".join(f"{n!r} ({k})" for n, k in known.items())
        raise ValueError(f"is an Enumeration ({v.declaredType.name if v.declaredType else '?'}) "
                         f"with the items {names}; got {x!r}")
    elif t == "Boolean":
        if _is_bool(x):
            return bool(x)
    elif t == "String":
        if isinstance(x, str):
            return x
    raise ValueError(f"is {t}, got {x!r}")


def _is_bool(x):
    return isinstance(x, (bool, np.bool_))


def from_xml(v: Any, text: str) -> bool | int | float | str:
    """A value as modelDescription.xml writes it (a ``start`` attribute) for variable ``v``."""
    t = v.type
    if t == "Real":
        return float(text)
    if t in ("Integer", "Enumeration"):
        return int(text)
    if t == "Boolean":
        return text in ("true", "1")
    return text


def range_problem(v: Any, value: bool | int | float | str) -> str | None:
    """What is wrong with ``value`` (already :func:`to_value`) for ``v``'s declared range, or None.

    Real and Integer values must lie within the declared min and max (its
    own or its type's); an Integer also within fmi2Integer's range; a Real
    must be finite.
    """
    if v.type not in NUMERIC:
        return None
    if v.type == "Real" and not math.isfinite(value):
        return f"must be finite, got {value!r}"
    if v.type == "Integer" and not INT_MIN <= value <= INT_MAX:
        return f"is outside fmi2Integer's range [{INT_MIN}, {INT_MAX}]: {value!r}"
    lo, hi = declared(v, "min"), declared(v, "max")
    conv = float if v.type == "Real" else int
    lo = conv(lo) if lo is not None else None
    hi = conv(hi) if hi is not None else None
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        bounds = f"[{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
        unit = declared(v, "unit")
        return f"{value!r} is outside its declared range {bounds}" + (f" {unit}" if unit else "")
    return None


def stored(kind: str, value: bool | int | float | str) -> int | float | bytes:
    """A :func:`to_value` value as a ctypes array of ``kind`` holds it (Boolean 0/1, String UTF-8)."""
    if kind == "Real":
        return float(value)
    if kind == "String":
        return value.encode() if isinstance(value, str) else value
    return int(value)


def start_value(v: Any) -> bool | int | float | str:
    """The model description's start value of ``v`` (its type's zero when it has none)."""
    if v.start is None:
        return {"Real": 0.0, "Integer": 0, "Enumeration": min(items(v).values(), default=0),
                "Boolean": False, "String": ""}[v.type]
    return from_xml(v, v.start)


__all__ = ["KIND_OF", "KINDS", "CTYPES", "NUMERIC", "declared", "items", "to_value", "range_problem",
           "stored", "start_value", "from_xml", "INT_MIN", "INT_MAX"]
