"""ControllerC.fmu: the controller's cascade-PI modes as a native C FMU (docs/NATIVE.md).

The interface is taken from the Python controller's own tables
(``gimbal_controller``: INPUTS, OUTPUTS, PARAMETERS), so names, value
references, units, descriptions and defaults are written once: this module
generates both ``modelDescription.xml`` and the C header
``controller_c_interface.h`` (X-macro lists of the variables) that
``controller_cascade_pi.c`` includes. ``BUILD`` declares the block to
``gimbal-cosim build`` (:mod:`gimbal_build.discovery`).

Value references are those of Controller.fmu (pythonfmu numbers the
variables in registration order: parameters, inputs, outputs), so the
parameters left out (the LQI ones) leave gaps. The choices (``mode``,
``anti_windup``) are Controller.fmu's Enumerations, all their items
included; the header names each item's value (``CC_ITEMS_MODE`` ...), so the
C code compares values it never spells.
"""
from pathlib import Path

from gimbal_build.native_fmu import NativeFmu, NativeSpec, Variable, model_description, stable_guid
from gimbal_common.enumerations import Enumeration
from gimbal_common.params import fmi_description
from gimbal_common.units import UNIT_BASES
from gimbal_controller.model import INPUTS, OUTPUTS
from gimbal_controller.params import LQI_MODES, MODES, PARAMETERS

HERE = Path(__file__).resolve().parent
MODEL_IDENTIFIER = "ControllerC"
SOURCES = (HERE / "controller_cascade_pi.c",)
HEADER = "controller_c_interface.h"

#: The parameters the C block implements (the cascade-PI ones), in Controller.fmu's order.
IMPLEMENTED = ("mode", "Kp_pos_outer", "Ki_pos_outer", "Kp_rate_outer", "Ki_rate_outer",
               "Kp_pos_inner", "Ki_pos_inner", "Kp_rate_inner", "Ki_rate_inner",
               "prefilter_hz_outer", "prefilter_hz_inner", "anti_windup",
               "torque_limit_outer", "torque_limit_inner")

#: The modes the C block implements; ``mode`` has all of Controller.fmu's items and says which.
C_MODES = tuple(m for m in MODES if m not in LQI_MODES)
MODE_DESCRIPTION = ("controller mode; this native block implements "
                    + ", ".join(f"{m} = {MODES.value(m)}" for m in C_MODES)
                    + ", not the LQI modes of Controller.fmu ("
                    + ", ".join(f"{m} = {MODES.value(m)}" for m in LQI_MODES) + ")")

DESCRIPTION = ("Gimbal controller, native C FMU (a stand-in for a block from another tool): cascade PI "
               "per axis (position PI on the encoder, rate PI on the gyro) with reference pre-filters "
               "and optional clamping anti-windup, a rate (stabilisation) mode and a torque "
               "pass-through; sample time = communication step; the interface and discretisation "
               "of Controller.fmu (gimbal-cosim, docs/NATIVE.md)")

COSIMULATION = {"needsExecutionTool": False, "canHandleVariableCommunicationStepSize": True,
                "canInterpolateInputs": False, "maxOutputDerivativeOrder": 0,
                "canRunAsynchronuously": False, "canBeInstantiatedOnlyOncePerProcess": False,
                "canNotUseMemoryManagementFunctions": True, "canGetAndSetFMUstate": True,
                "canSerializeFMUstate": True, "providesDirectionalDerivative": False}

LOG_CATEGORIES = (("logStatusError", "errors (bad parameters, calls out of order): always reported"),
                  ("logInfo", "what an instance was initialised with (with debug logging on)"))


def variables():
    """The ControllerC variables, as :class:`gimbal_build.native_fmu.Variable`."""
    out = []
    vr = 0
    for name, default, unit, text, kind in PARAMETERS:
        if name in IMPLEMENTED:
            description = fmi_description(text, default, kind)
            if isinstance(kind, Enumeration):
                if name == "mode":
                    description = f"{MODE_DESCRIPTION} [default {default} = {kind.value(default)}]"
                out.append(Variable(name, vr, "Enumeration", "parameter", "fixed", start=kind.value(default),
                                    description=description, initial="exact", declaredType=kind))
            elif kind == "real":
                out.append(Variable(name, vr, "Real", "parameter", "fixed", start=default, unit=unit,
                                    description=description, initial="exact"))
            else:  # pragma: no cover - the C code has no other parameter kinds
                raise ValueError(f"{name}: ControllerC implements no {kind} parameter")
        vr += 1
    for name, unit, text in INPUTS:
        out.append(Variable(name, vr, "Real", "input", "continuous", start=0.0, unit=unit, description=text))
        vr += 1
    for name, unit, text in OUTPUTS:
        out.append(Variable(name, vr, "Real", "output", "continuous", start=0.0, unit=unit, description=text,
                            initial="exact"))
        vr += 1
    return out


def interface_header(variables_, guid):
    """``controller_c_interface.h``: the GUID, X-macro lists of the variables and of each
    Enumeration's items."""
    def c_string(text):
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

    reals = [v for v in variables_ if v.type == "Real"]
    integers = [v for v in variables_ if v.type in ("Integer", "Enumeration")]
    lines = ["/* Generated by controller_src/native/fmu_build.py from gimbal_controller's tables. Do not edit. */",
             "#ifndef CONTROLLER_C_INTERFACE_H", "#define CONTROLLER_C_INTERFACE_H", "",
             f"#define CC_GUID {c_string(guid)}", f"#define CC_MODEL_IDENTIFIER {c_string(MODEL_IDENTIFIER)}", "",
             "/* X(ID, valueReference, name, start, causality) */", "#define CC_REALS(X) \\"]
    lines += [f"    X({v.name.upper()}, {v.valueReference}, {c_string(v.name)}, {float(v.start)!r}, "
              f"CC_{v.causality.upper()}) \\" for v in reals]
    lines += ["", "/* X(ID, valueReference, name, start, causality): Integer and Enumeration variables */",
              "#define CC_INTEGERS(X) \\"]
    lines += [f"    X({v.name.upper()}, {v.valueReference}, {c_string(v.name)}, {int(v.start)}, "
              f"CC_{v.causality.upper()}) \\" for v in integers]
    for v in integers:
        if v.declaredType is not None:
            lines += ["", f"/* Enumeration {v.declaredType.name} of {v.name}: X(ID, value, name) */",
                      f"#define CC_ITEMS_{v.name.upper()}(X) \\"]
            lines += [f"    X({item.upper()}, {v.declaredType.value(item)}, {c_string(item)}) \\"
                      for item in v.declaredType]
    lines += ["", "#endif", ""]
    return "\n".join(lines)


def describe(work_dir):
    """Write the generated header into ``work_dir``; the :class:`NativeFmu` to build."""
    vs = variables()
    names = [s.name for s in SOURCES]
    source_text = "".join(s.read_text() for s in SOURCES)
    draft = model_description(MODEL_IDENTIFIER, MODEL_IDENTIFIER, "", DESCRIPTION, vs, UNIT_BASES,
                              COSIMULATION, names, LOG_CATEGORIES)
    guid = stable_guid(draft, source_text)  # changes with the interface and the C source
    xml = model_description(MODEL_IDENTIFIER, MODEL_IDENTIFIER, guid, DESCRIPTION, vs, UNIT_BASES,
                            COSIMULATION, names, LOG_CATEGORIES)
    header = Path(work_dir) / HEADER
    header.write_text(interface_header(vs, guid))
    return NativeFmu(MODEL_IDENTIFIER, xml, SOURCES, (header,))


NOTES = """\
The controller's cascade_pi, rate and torque modes as a native C FMU (no Python inside;
controller_src/native, docs/NATIVE.md), with Controller.fmu's variables, value
references, units and defaults, less the LQI parameters. It stands in for a block from
another tool; its closed loop is bit-identical to Controller.fmu's."""

BUILD = NativeSpec(name=MODEL_IDENTIFIER, describe=describe, order=60, notes=NOTES)
