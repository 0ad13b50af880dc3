"""What an FMU declares, as ``gimbal-cosim info`` shows it: its model, its capabilities
and every variable, as an aligned text table or as JSON.

The text groups the variables by causality (parameters, inputs, outputs, then
any others: calculated parameters, locals, the independent variable), each
with its type (an Enumeration with its items on the line below), variability,
start value, unit and range (the variable's own, else its declared type's:
:func:`gimbal_cosim.master.values.declared`) and description. Any FMU 2.0
will do, ours or another tool's; a model description that fails FMPy's schema
check is still shown, with its problems first (the master refuses it).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from gimbal_common.errors import GimbalCosimError

from .master.values import declared, from_xml, items


class FmuInfoError(GimbalCosimError, ValueError):
    """No FMU where one was named, or one whose model description cannot be read."""


#: The causalities in the order the tables show them, with their titles.
CAUSALITIES: dict[str, str] = {"parameter": "Parameters", "calculatedParameter": "Calculated parameters",
                               "input": "Inputs", "output": "Outputs", "local": "Locals",
                               "independent": "Independent variable"}

#: The FMI 2.0 co-simulation capability flags (attributes of ``<CoSimulation>``), as the standard spells them.
CO_SIMULATION_FLAGS: tuple[str, ...] = (
    "canHandleVariableCommunicationStepSize", "canInterpolateInputs", "maxOutputDerivativeOrder",
    "canRunAsynchronuously", "canBeInstantiatedOnlyOncePerProcess", "canNotUseMemoryManagementFunctions",
    "canGetAndSetFMUstate", "canSerializeFMUstate", "providesDirectionalDerivative", "needsExecutionTool")


def locate(name_or_path: str, fmu_dir: Path, blocks: list[str]) -> Path:
    """The FMU that ``name_or_path`` names: an existing path, or a block's ``fmu_dir/<block>.fmu``.

    Parameters
    ----------
    name_or_path : str
        A path (an ``.fmu``, an extracted FMU's directory or its
        modelDescription.xml), or one of ``blocks``.
    fmu_dir : Path
        Where the blocks' FMUs are built.
    blocks : list of str
        The project's block names.

    Raises
    ------
    FmuInfoError
        For a block not built yet, or a name that is neither a path nor a
        block (the message lists the blocks).
    """
    path = Path(name_or_path)
    if path.exists():
        return path
    if name_or_path in blocks:
        built = Path(fmu_dir) / f"{name_or_path}.fmu"
        if not built.is_file():
            raise FmuInfoError(f"{name_or_path}: {built} is not built (gimbal-cosim build {name_or_path})")
        return built
    if path.suffix in (".fmu", ".xml") or len(path.parts) > 1:
        raise FmuInfoError(f"{path}: no such file or directory")
    raise FmuInfoError(f"{name_or_path!r} is no FMU path and no block; the blocks (in {fmu_dir}): "
                       + ", ".join(blocks))


def describe(path: str | Path) -> dict[str, Any]:
    """The model description of the FMU at ``path`` as plain data (what ``info --json`` prints).

    Returns
    -------
    dict
        The model's ``modelName``, ``description``, ``fmiVersion``,
        ``generationTool``, ``generationDateAndTime``, ``author``,
        ``version``, ``guid``; ``coSimulation`` (its ``modelIdentifier`` and
        :data:`CO_SIMULATION_FLAGS`, None for a model-exchange-only FMU);
        ``modelExchange`` (its modelIdentifier or None);
        ``defaultExperiment`` (s, None where not given); ``variables``, one
        dict each in the file's order (see :func:`variable`); ``problems``,
        what FMPy's schema check found (empty when none).

    Raises
    ------
    FmuInfoError
        When ``path`` holds no readable modelDescription.xml.
    """
    md, problems = _read(path)
    cs = md.coSimulation
    de = md.defaultExperiment
    return {
        "path": str(path), "modelName": md.modelName, "description": md.description,
        "fmiVersion": md.fmiVersion, "generationTool": md.generationTool,
        "generationDateAndTime": md.generationDateAndTime, "author": md.author, "version": md.version,
        "guid": md.guid,
        "coSimulation": None if cs is None else {"modelIdentifier": cs.modelIdentifier,
                                                 **{f: getattr(cs, f, None) for f in CO_SIMULATION_FLAGS}},
        "modelExchange": None if md.modelExchange is None else md.modelExchange.modelIdentifier,
        "defaultExperiment": {k: _seconds(getattr(de, k, None)) for k in ("startTime", "stopTime", "tolerance",
                                                                          "stepSize")},
        "variables": [variable(v) for v in md.modelVariables],
        "problems": problems,
    }


def _read(path):
    """``(model description, schema problems)``; a description that fails the check is read without it."""
    from fmpy.model_description import ValidationError, read_model_description

    try:
        try:
            return read_model_description(str(path)), []
        except ValidationError as exc:
            return read_model_description(str(path), validate=False), [str(p) for p in exc.problems]
    except ValidationError as exc:
        raise FmuInfoError(f"{path}: " + "; ".join(str(p) for p in exc.problems)) from None
    except Exception as exc:  # a zip without modelDescription.xml, malformed XML (FMPy raises all sorts)
        raise FmuInfoError(f"{path}: no readable modelDescription.xml ({type(exc).__name__}: {exc})") from None


def variable(v: Any) -> dict[str, Any]:
    """One ``fmpy`` ModelVariable as plain data.

    ``start``, ``min`` and ``max`` are values of the variable's type (an
    Enumeration's item value), or the text of the XML where that is no finite
    number; ``unit``, ``min``, ``max`` and ``nominal`` are the variable's own,
    else its declared type's; ``items`` maps an Enumeration's item names to
    their values.
    """
    return {"name": v.name, "valueReference": v.valueReference, "causality": v.causality,
            "variability": v.variability, "initial": v.initial, "type": v.type,
            "declaredType": v.declaredType.name if v.declaredType is not None else None,
            "items": items(v) or None, "start": _value(v, v.start), "unit": declared(v, "unit"),
            "min": _value(v, declared(v, "min")), "max": _value(v, declared(v, "max")),
            "nominal": _value(v, declared(v, "nominal")), "description": v.description}


def _seconds(text):
    """A default-experiment attribute as a number (its text if it is no finite number), or None."""
    try:
        x = float(text)
    except (TypeError, ValueError):
        return text
    return x if math.isfinite(x) else text


def _value(v, text):
    if text is None:
        return None
    try:
        x = from_xml(v, text)
    except ValueError:
        return text
    return text if isinstance(x, float) and not math.isfinite(x) else x


# ------------------------------------------------------------------ text
def text(info: dict[str, Any]) -> str:
    """:func:`describe`'s data as the text ``gimbal-cosim info`` prints: the model, then a table
    per causality."""
    lines = [f"{info['modelName']}  ({info['path']})"]
    if info["description"]:
        lines.append(f"  {info['description']}")
    lines.append("")
    for p in info["problems"]:
        lines.append(f"  problem: {p}")
    generated = ", ".join(x for x in (info["generationTool"], info["generationDateAndTime"]) if x)
    head = [("FMI version", info["fmiVersion"]), ("generated by", generated), ("author", info["author"]),
            ("version", info["version"]), ("GUID", info["guid"]),
            ("co-simulation", _capabilities(info["coSimulation"])),
            ("model exchange", info["modelExchange"] and f"modelIdentifier {info['modelExchange']}"),
            ("default experiment", _experiment(info["defaultExperiment"]))]
    width = max(len(k) for k, _ in head)
    lines += [f"  {k.ljust(width)}  {v}" for k, v in head if v]
    order = list(CAUSALITIES) + sorted({v["causality"] for v in info["variables"]} - set(CAUSALITIES))
    counts = {c: sum(v["causality"] == c for v in info["variables"]) for c in order}
    lines.append(f"  {'variables'.ljust(width)}  {len(info['variables'])}: " + ", ".join(
        f"{n} {CAUSALITIES.get(c, c).lower()}" for c, n in counts.items() if n))
    for causality in order:
        group = [v for v in info["variables"] if v["causality"] == causality]
        if group:
            lines += ["", f"{CAUSALITIES.get(causality, causality)} ({len(group)})"] + _table(group)
    return "\n".join(lines) + "\n"


def _capabilities(cs):
    if cs is None:
        return "none (a model-exchange FMU only)"
    flags = [f for f in CO_SIMULATION_FLAGS if f != "maxOutputDerivativeOrder" and cs.get(f)]
    order = cs.get("maxOutputDerivativeOrder") or 0
    return (f"modelIdentifier {cs['modelIdentifier']}; " + (", ".join(flags) or "no optional capability")
            + (f"; maxOutputDerivativeOrder {order}" if order else ""))


def _experiment(de):
    given = [f"{k} {_number(v)}" + ("" if k == "tolerance" else " s") for k, v in de.items() if v is not None]
    return ", ".join(given) or "none given"


def _number(x):
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _shown(v, x):
    """A start value as the table shows it: an item's name and value, a quoted string."""
    if x is None:
        return ""
    if v["type"] == "Enumeration" and v["items"]:
        name = next((n for n, k in v["items"].items() if k == x), "?")
        return f"{name} ({x})"
    if v["type"] == "String":
        return repr(x)
    if isinstance(x, bool):
        return "true" if x else "false"
    return _number(x)


def _range(v):
    lo, hi = v["min"], v["max"]
    if lo is None and hi is None:
        return ""
    if hi is None:
        return f">= {_number(lo)}"
    if lo is None:
        return f"<= {_number(hi)}"
    return f"[{_number(lo)}, {_number(hi)}]"


def _table(group):
    """The group's aligned rows; the unit, range and description columns only where some row has one."""
    head = ("name", "type", "variability", "start", "unit", "range", "description")
    rows = [(v["name"], v["type"], v["variability"] or "", _shown(v, v["start"]), v["unit"] or "", _range(v),
             " ".join((v["description"] or "").split())) for v in group]
    keep = [i for i in range(len(head)) if i < 4 or any(r[i] for r in rows)]
    head, rows = [head[i] for i in keep], [[r[i] for i in keep] for r in rows]
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]

    def line(cells):
        return ("  " + "  ".join(c.ljust(w) for c, w in zip(cells[:-1], widths)) + "  " + cells[-1]).rstrip()

    out = [line(head)]
    for v, r in zip(group, rows):
        out.append(line(r))
        if v["items"]:
            out.append(" " * (widths[0] + 4) + "items" + (f" of {v['declaredType']}" if v["declaredType"] else "")
                       + ": " + ", ".join(f"{n} = {k}" for n, k in v["items"].items()))
    return out


__all__ = ["FmuInfoError", "CAUSALITIES", "CO_SIMULATION_FLAGS", "locate", "describe", "variable", "text"]
