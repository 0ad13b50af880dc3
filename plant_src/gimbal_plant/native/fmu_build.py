"""GimbalPlantC.fmu: the plant as a native C FMU, the twin of GimbalPlant.fmu (docs/NATIVE.md).

The physics is ``plant_model.c`` with ``np_random.c`` (NumPy's seeding and
normal sampler), cross-checked against gimbal_plant's PlantModel; the
interface and the FMI layer come from :data:`gimbal_plant.native.build.BLOCK`
over the package's tables. ``BUILD`` declares it to ``gimbal-cosim build``.
"""
from gimbal_plant.native.build import BLOCK

NOTES = """\
GimbalPlant.fmu as a native C FMU (no Python inside; plant_src/gimbal_plant/native,
docs/NATIVE.md): the same variables, value references, units, defaults and parameter
checks, and NumPy's gyro noise stream (SeedSequence, PCG64, ziggurat) reproduced in C.
Its outputs equal the Python model's bit for bit; the standard systems use it."""

BUILD = BLOCK.spec(order=62, notes=NOTES)
