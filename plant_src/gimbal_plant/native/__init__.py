"""The plant in C: the twin of :class:`gimbal_plant.model.PlantModel` (docs/NATIVE.md).

``plant_model.c`` ports the model operation by operation; ``np_random.c``
reproduces NumPy's PCG64 and ``standard_normal`` for the gyro noise, with
NumPy's ziggurat tables measured by :mod:`.ziggurat`; ``py_repr.c`` prints
numbers as Python's ``repr`` for the parameter messages. :mod:`.build`
generates the headers from the Python tables and compiles the library.
Nothing here is imported by the Python model.
"""
