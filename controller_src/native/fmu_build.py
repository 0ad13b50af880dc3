"""ControllerC.fmu: the controller's cascade-PI modes as a native C FMU (docs/NATIVE.md).

The physics is ``controller_model.c``; the interface, its generated C
header and the FMI layer come from :class:`gimbal_build.native_block.NativeBlock`
over the Python controller's own tables (``gimbal_controller``: INPUTS,
OUTPUTS, PARAMETERS), so names, value references, units, descriptions and
defaults are written once. Of the parameters only the cascade-PI ones are
implemented: the LQI ones leave their value references unused. ``mode`` has
all of Controller.fmu's items (``ControllerMode``) and says in its
description which this block implements. ``BUILD`` declares the block to
``gimbal-cosim build`` (:mod:`gimbal_build.discovery`).
"""
from pathlib import Path

from gimbal_build.native_block import NativeBlock
from gimbal_controller.model import INPUTS, OUTPUTS
from gimbal_controller.params import DEFAULTS, LQI_MODES, MODES, PARAMETERS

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
                    + ", ".join(f"{m} = {MODES.value(m)}" for m in LQI_MODES) + ")"
                    + f" [default {DEFAULTS['mode']} = {MODES.value(DEFAULTS['mode'])}]")

DESCRIPTION = ("Gimbal controller, native C FMU (a stand-in for a block from another tool): cascade PI "
               "per axis (position PI on the encoder, rate PI on the gyro) with reference pre-filters "
               "and optional clamping anti-windup, a rate (stabilisation) mode and a torque "
               "pass-through; sample time = communication step; the interface and discretisation "
               "of Controller.fmu (gimbal-cosim, docs/NATIVE.md)")

BLOCK = NativeBlock(name="ControllerC", prefix="controller", description=DESCRIPTION,
                    native_dir=Path(__file__).resolve().parent, parameters=PARAMETERS, inputs=INPUTS,
                    outputs=OUTPUTS, implemented=IMPLEMENTED, descriptions={"mode": MODE_DESCRIPTION},
                    tables="gimbal_controller's tables")

NOTES = """\
The controller's cascade_pi, rate and torque modes as a native C FMU (no Python inside;
controller_src/native, docs/NATIVE.md), with Controller.fmu's variables, value
references, units and defaults, less the LQI parameters. It stands in for a block from
another tool; its closed loop is bit-identical to Controller.fmu's."""

BUILD = BLOCK.spec(order=60, notes=NOTES)
