"""The five FMI 2.0 variable types as the other tools' files spell their values.

A scenario gives a value in the form its variable's type takes
(docs/SCENARIOS.md): a number for Real, an integer for Integer, ``true`` /
``false`` for Boolean, text for String, and for an Enumeration the name of
one of its items or that item's integer value. FMI 2.0 itself passes an
Enumeration through ``fmi2SetInteger`` / ``fmi2GetInteger``, so every file
written here carries an Enumeration value as that integer
(:func:`typed_value`).
"""
import math

from gimbal_common.errors import GimbalCosimError

#: FMI 2.0's variable types, in the standard's order.
FMI2_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


class ValueTypeError(GimbalCosimError, ValueError):
    """A value does not fit its variable's type (the scenario checks should have caught it)."""


def enumeration_items(var):
    """``{item name: integer value}`` of an Enumeration variable's declared type."""
    dt = var.declaredType
    return {item.name: int(item.value) for item in (dt.items if dt is not None else ())}


def typed_value(var, value):
    """``value`` as the Python value of ``var``'s FMI type.

    Real -> float, Integer and Enumeration -> int (an Enumeration item's
    name -> its value), Boolean -> bool, String -> str.

    Raises
    ------
    ValueTypeError
        The value does not fit the type (an unknown item, a fraction for an Integer).
    """
    t = var.type
    if t == "Real":
        return float(value)
    if t == "Boolean":
        if isinstance(value, bool):
            return value
        if value in (0, 1):
            return bool(value)
        raise ValueTypeError(f"{var.name}: {value!r} is not a Boolean")
    if t == "String":
        return str(value)
    if t == "Enumeration" and isinstance(value, str):
        items = enumeration_items(var)
        if value not in items:
            raise ValueTypeError(f"{var.name}: {value!r} is not an item of {var.declaredType.name} "
                                 f"({', '.join(items)})")
        return items[value]
    if isinstance(value, bool) or not float(value).is_integer():
        raise ValueTypeError(f"{var.name}: {value!r} is not an integer")
    return int(value)


def xml_value(var_type, value):
    """The text of an XML ``value`` attribute (xs:double, xs:int, xs:boolean, xs:string).

    ``value`` is already of the type (:func:`typed_value`); an Enumeration is its integer.
    """
    if var_type == "Real":
        x = float(value)
        if math.isnan(x):
            return "NaN"
        if math.isinf(x):
            return "INF" if x > 0 else "-INF"
        return repr(x)
    if var_type in ("Integer", "Enumeration"):
        return str(int(value))
    if var_type == "Boolean":
        return "true" if value else "false"
    return str(value)


__all__ = ["FMI2_TYPES", "ValueTypeError", "enumeration_items", "typed_value", "xml_value"]
