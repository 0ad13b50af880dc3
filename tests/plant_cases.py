"""Random plant parameters, states and inputs, for the tests of the plant's native twin.

Shared by tests/test_native_plant.py (the C module through ctypes) and
tests/test_native_plant_fmu.py (GimbalPlantC.fmu through fmpy and the
master's slave): physical inertia tensors, random valid parameter sets with
the inner axis inside, near or in its end stops, random and sinusoidal
inputs, and the Python reference's problems with a parameter set.
"""
import math

import numpy as np

from gimbal_common.errors import ParameterError
from gimbal_plant import params


def bits(values):
    return np.asarray(values, dtype=np.float64).view(np.uint64)


def random_tensor(rng, scale):
    """A physical inertia tensor: principal moments from positive second moments, rotated."""
    a, b, c = rng.uniform(0.05, 1.0, 3) * scale
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return r @ np.diag([b + c, a + c, a + b]) @ r.T


def tensor_params(j, body):
    return {f"Ixx_{body}": j[0, 0], f"Iyy_{body}": j[1, 1], f"Izz_{body}": j[2, 2],
            f"Ixy_{body}": j[0, 1], f"Ixz_{body}": j[0, 2], f"Iyz_{body}": j[1, 2]}


def random_params(rng):
    """Valid parameters: random bodies, gravity, noise, stops and a state inside, near or beyond a stop."""
    p = {}
    for body, scale in (("outer", 12.0), ("inner", 8.0)):
        p.update(tensor_params(random_tensor(rng, scale), body))
        p[f"m_{body}"] = rng.uniform(10.0, 150.0)
        for axis in "xyz":
            p[f"r{axis}_{body}"] = rng.uniform(-0.4, 0.4)
    p["I_rotor_outer"], p["I_rotor_inner"] = rng.uniform(0.0, 0.3, 2)
    p["g"] = float(rng.choice([0.0, 9.81, rng.uniform(0.0, 20.0)]))
    p["gyro_arw"] = float(rng.choice([0.0, params.GYRO_ARW_DEFAULT, rng.uniform(0.0, 1e-2)]))
    p["seed"] = int(rng.integers(0, 2**31))
    p["max_step"] = float(rng.choice([1e-3, rng.uniform(2e-4, 2e-3)]))
    p["eps_min"], p["eps_max"] = rng.uniform(-1.2, -0.05), rng.uniform(0.3, 1.5)
    p["k_stop"], p["c_stop"] = 10.0 ** rng.uniform(3.5, 6.0), rng.uniform(0.0, 2000.0)
    stop, outward = (p["eps_max"], 1.0) if rng.random() < 0.5 else (p["eps_min"], -1.0)
    where = rng.integers(4)
    if where == 0:      # inside the range
        p["eps0"] = rng.uniform(p["eps_min"], p["eps_max"])
    elif where == 1:    # within the contact margin of a stop, either side
        p["eps0"] = stop + rng.uniform(-0.01, 0.01)
    else:               # in the stop, resting or in a fast impact
        p["eps0"] = stop + outward * rng.uniform(0.0, 0.05)
    p["eps_dot0"] = rng.normal(0.0, 1.0) if where < 3 else outward * rng.uniform(1.0, 20.0)
    p["eta0"], p["eta_dot0"] = rng.uniform(-10.0, 10.0), rng.normal(0.0, 2.0)
    return params.validate(p)


def random_inputs(rng):
    return [*rng.normal(0.0, 100.0, 2), *rng.uniform(-0.3, 0.3, 2), rng.uniform(-math.pi, math.pi),
            *rng.normal(0.0, 0.3, 3), *rng.normal(0.0, 1.0, 3)]


def random_step(rng, max_step):
    """0.1-5 ms, mostly not a multiple of max_step; a quarter of the steps exactly 1 ms."""
    return 1e-3 if rng.random() < 0.25 else rng.uniform(1e-4, 5e-3)


def sinusoid_inputs(k, h, torque, motion=((0.1, 0.13), (0.05, 0.21), (0.2, 0.07))):
    """Inputs at step k: torques that drive the inner axis into its stops, a rolling, pitching,
    yawing deck (``motion``: amplitude in rad, frequency in Hz per axis) with consistent rates
    and accelerations."""
    t = k * h
    base = []
    for amp, f in motion:
        w = 2 * math.pi * f
        base.append((amp * math.sin(w * t), amp * w * math.cos(w * t), -amp * w * w * math.sin(w * t)))
    (r, dr, ddr), (pt, dp, ddp), (y, dy, ddy) = base
    return [torque * math.sin(2 * math.pi * 0.9 * t), torque * math.sin(2 * math.pi * 0.6 * t + 1.0),
            r, pt, y, dr, dp, dy, ddr, ddp, ddy]


def validate_problems(overrides):
    """The ``(name, message)`` problems of ``params.validate(overrides)``, [] when valid."""
    try:
        params.validate(overrides)
    except ParameterError as exc:
        return exc.problems
    return []


def python_problems(overrides):
    """``(number of problems, their text as the C check writes it)`` of ``params.validate``."""
    problems = validate_problems(overrides)
    return len(problems), "; ".join(f"{name}: {why}" for name, why in problems)


def as_values(overrides):
    """The complete parameter dict the C receives (defaults under the overrides)."""
    return {**params.DEFAULTS, **overrides}
