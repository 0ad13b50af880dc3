"""The five FMI 2.0 variable types' values as the other tools' files spell them.

A scenario's value becomes a value of its variable's type with
:func:`gimbal_cosim.master.values.to_value` (the master's one conversion: an
Enumeration's item name or value -> that value). FMI 2.0 passes an
Enumeration through ``fmi2SetInteger`` / ``fmi2GetInteger``, so every file
written here carries an Enumeration value as that integer.
"""
import math

from ..master.values import start_value, to_value

#: FMI 2.0's variable types, in the standard's order.
FMI2_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


def typed_value(var, value):
    """``value`` as a value of ``var``'s type: float, int (an Enumeration's item value), bool, str.

    Raises
    ------
    ValueError
        The value does not fit the type (the scenario's checks report it first).
    """
    try:
        return to_value(var, value)
    except ValueError as exc:
        raise ValueError(f"{var.name} {exc}") from None


#: The types whose bindings are left out of exported files when they equal the FMU's default:
#: those another tool may be unable to set (the others are bound as the scenario gives them).
DEFAULTS_LEFT_OUT = frozenset({"Enumeration", "String"})


def bound_values(inst):
    """``{variable: value}`` an exported file binds for the instance: its ``parameters``
    and ``start`` values, less the Enumerations and Strings equal to the
    variable's start value in the FMU (:data:`DEFAULTS_LEFT_OUT`).

    Such a binding changes nothing, and leaving it out lets a tool that cannot
    set the type run the file: libcosim no Enumeration (the standard system's
    ``environment.preset: rough`` is the Environment FMU's default), fmpy.ssp
    no String (the tracker's ``video_file`` is "" outside a run with an
    output directory, its default).
    """
    values = {k: v for k, (v, _w) in inst.spec.parameters.items()}
    values.update({k: v for k, (v, _w) in inst.spec.start.items()})
    out = {}
    for name, value in values.items():
        var = inst.variables.get(name)
        if var is not None and var.type in DEFAULTS_LEFT_OUT and var.start is not None:
            try:
                if to_value(var, value) == start_value(var):
                    continue
            except ValueError:
                pass   # the scenario's checks report it
        out[name] = value
    return out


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


__all__ = ["FMI2_TYPES", "typed_value", "xml_value"]
