"""The plant in C: the twin of :class:`gimbal_plant.model.PlantModel` (docs/NATIVE.md).

``plant_model.c`` ports the model operation by operation, its checks worded
by the layer's ``gimbal_check.c``; ``np_random.c`` reproduces NumPy's
SeedSequence, PCG64 and ``standard_normal`` for the gyro noise, with NumPy's
ziggurat tables measured by :mod:`.ziggurat`. :mod:`.build` generates the
headers from the Python tables and compiles the module for the tests.
Nothing here is imported by the Python model.
"""
