"""The units of the project's FMU variables and parameters, with their SI definitions.

One table for every block: the pythonfmu wrapper (:mod:`.fmu_slave`) accepts a
variable's unit only if it is here and writes the ``<UnitDefinitions>`` from
it, and so does the native controller's description (controller_src/native).
Names are FMI unit names ("N.m", "rad/s2"); "1" is dimensionless. Plain
Python, no pythonfmu: a model package may import it.
"""

#: SI base-unit exponents of every unit the FMUs declare (FMI 2.0 BaseUnit).
UNIT_BASES = {
    "1": {},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "rad/sqrt(s)": {"rad": 1, "s": -1},  # noise density; FMI has no half powers
    "s": {"s": 1},
    "Hz": {"s": -1},
    "1/s": {"s": -1},
    "1/s2": {"s": -2},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m2": {"m": 2},
    "m2/s2": {"m": 2, "s": -2},
    "m/s2": {"m": 1, "s": -2},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "N.m/A": {"kg": 1, "m": 2, "s": -2, "A": -1},
    "V.s/rad": {"kg": 1, "m": 2, "s": -2, "A": -1, "rad": -1},
    "J": {"kg": 1, "m": 2, "s": -2},
    "A": {"A": 1},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},
    "H": {"kg": 1, "m": 2, "s": -2, "A": -2},
}
