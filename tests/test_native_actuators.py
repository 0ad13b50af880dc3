"""ActuatorsC: the actuators as a native C FMU, cross-checked against the Python model.

The Python package (gimbal_actuators) is the reference. Its C port
(plant_src/gimbal_actuators/native/actuators_model.c) is built here as a
plain shared library (``NativeBlock.compile_model``, with
tests/native/actuators_probe.c to set and read its state) and called through
ctypes on random parameters of every friction model, random states, inputs
and step sizes: each step must equal ``ActuatorModel.step`` to 1e-12
(relative), and in fact to the last bit, the C computing the same
operations in the same order with the same libm. Its checks must name the
same parameters with the same messages as ``params.validate``. The FMU
(ActuatorsC.fmu of the ``fmu_dir`` build) must have Actuators.fmu's
interface, fail initialisation on a bad parameter in fmpy (and ``fmpy
simulate`` exit non-zero), continue bit-identically from a saved or
serialised state, reset, and run the closed loop of
scenarios/pi_step_outer_0p5.yaml to the pythonfmu actuators' trace.
"""
import ctypes
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from gimbal_actuators import INPUTS, OUTPUTS, PARAMETERS, ActuatorModel
from gimbal_actuators.params import DEFAULTS, FRICTION_MODELS, validate
from gimbal_build.discovery import find
from gimbal_common.errors import ParameterError
from gimbal_cosim import REPO_ROOT
from gimbal_cosim.results import tube
from gimbal_cosim.runner import run_scenario

from fmi_instance import Instance
from native_twins import (assert_fmpy_simulate_fails, assert_initialisation_fails, assert_same_columns,
                          assert_same_interface, assert_state_round_trip, columns)

HERE = Path(__file__).resolve().parent
BLOCK = find("ActuatorsC").block
SCENARIO = REPO_ROOT / "scenarios" / "pi_step_outer_0p5.yaml"
INPUT_NAMES = [row[0] for row in INPUTS]
OUTPUT_NAMES = [row[0] for row in OUTPUTS]
U = ctypes.c_double * len(INPUTS)
Y = ctypes.c_double * len(OUTPUTS)
S = ctypes.c_double * 10
WHY_SIZE = 8192


# ================================================================ the C module
@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    """The physics module with its test probe, as a shared library, and its ctypes signatures."""
    path = BLOCK.compile_model(tmp_path_factory.mktemp("actuators_c"), [HERE / "native" / "actuators_probe.c"])
    lib = ctypes.CDLL(str(path))
    p, m, d = ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double
    for name, args, res in (("actuators_check", (p, ctypes.c_char_p, ctypes.c_size_t), ctypes.c_int),
                            ("actuators_init", (m, p), None), ("actuators_observe", (m, d, U, Y), None),
                            ("actuators_step", (m, d, d, U, Y), None), ("probe_params_size", (), ctypes.c_size_t),
                            ("probe_model_size", (), ctypes.c_size_t), ("probe_set_state", (m, S), None),
                            ("probe_get_state", (m, S), None)):
        f = getattr(lib, name)
        f.argtypes, f.restype = args, res
    return lib


class CModel:
    """The C model through ctypes, stepped as ActuatorModel is."""

    def __init__(self, lib, params):
        self.lib = lib
        self.params = BLOCK.c_params(params)
        self.buf = ctypes.create_string_buffer(lib.probe_model_size())
        lib.actuators_init(self.buf, ctypes.byref(self.params))

    def set_state(self, state):
        self.lib.probe_set_state(self.buf, S(*state))

    def state(self):
        s = S()
        self.lib.probe_get_state(self.buf, s)
        return tuple(s)

    def observe(self, t, u):
        y = Y()
        self.lib.actuators_observe(self.buf, t, U(*u), y)
        return tuple(y)

    def step(self, t, h, u):
        y = Y()
        self.lib.actuators_step(self.buf, t, h, U(*u), y)
        return tuple(y)


def test_the_c_structs_are_the_generated_ones(lib):
    assert lib.probe_params_size() == ctypes.sizeof(BLOCK.params_ctype())


def _random_params(rng, model):
    """Valid parameters of friction model ``model``, each real drawn around its default."""
    p = {}
    for name, default, _unit, _text, kind in PARAMETERS:
        if kind == "real":
            p[name] = default * rng.uniform(0.3, 3.0) if default else rng.uniform(0.0, 2.0)
    for axis in ("outer", "inner"):
        p[f"Ts_{axis}"] = p[f"Tc_{axis}"] * rng.uniform(1.0, 1.6)
        p[f"delta_{axis}"] = rng.uniform(0.5, 3.0)
        if rng.random() < 0.2:
            p[f"ripple_pct_{axis}"] = 0.0
        if rng.random() < 0.15:
            p[f"T_fric_motor_{axis}"] = 0.0
    p["current_loop_hz"] = rng.uniform(2e3, 5e4)
    p["current_bw_hz"] = rng.uniform(50.0, 0.24 * p["current_loop_hz"])
    p["friction_model"] = model
    validate(p)
    return p


def _random_state(rng, p):
    state = []
    for axis in ("outer", "inner"):
        i_max = p[f"T_peak_{axis}"] / p[f"Km_{axis}"]
        state += [rng.uniform(-1.2, 1.2) * i_max, rng.uniform(-0.5, 0.5) * p["V_supply"],
                  rng.uniform(-1.0, 1.0) * p["V_supply"],
                  rng.uniform(-1.5, 1.5) * p[f"Tc_{axis}"] / p[f"sigma0_{axis}"],
                  rng.uniform(-1.5, 1.5) * p[f"Tc_{axis}"] / p[f"sigma0_{axis}"]]
    return state


def _rate(rng):
    """A relative rate: at rest, within the Stribeck region, or fast."""
    return float(rng.choice([0.0, rng.uniform(-3e-3, 3e-3), rng.uniform(-20.0, 20.0)]))


def _random_inputs(rng, p):
    return tuple(map(float, (rng.uniform(-1.3, 1.3) * p["T_peak_outer"], rng.uniform(-1.3, 1.3) * p["T_peak_inner"],
                             rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), _rate(rng), _rate(rng))))


def _random_step(rng, p):
    """0.1-5 ms: any length, a multiple of 0.1 ms, or of the current-loop period plus a fraction of one."""
    period = 1.0 / p["current_loop_hz"]
    return float(rng.choice([rng.uniform(1e-4, 5e-3), rng.integers(1, 51) * 1e-4,
                             min(5e-3, max(1e-4, (rng.integers(1, 20) + rng.uniform(0.05, 0.95)) * period))]))


def _scaled(got, want):
    got, want = np.asarray(got), np.asarray(want)
    return np.max(np.abs(got - want) / (1e-300 + 1e-12 * np.abs(want)), initial=0.0)


@pytest.mark.parametrize("model", list(FRICTION_MODELS))
def test_a_c_step_equals_the_python_step(lib, model):
    """200 random parameter sets, each from a random state through three steps of random
    inputs and lengths (a repeated length reuses the cached gains): outputs and states
    equal to 1e-12 relative, and bit for bit. The outputs at construction too."""
    rng = np.random.default_rng(1400 + FRICTION_MODELS.value(model))
    worst, differ, steps = 0.0, 0, 0
    for _ in range(200):
        p = _random_params(rng, model)
        py, c = ActuatorModel(p), CModel(lib, p)
        assert c.observe(0.0, (0.0,) * 6) == py.y
        state = [float(x) for x in _random_state(rng, p)]
        py._state = [state[:5], state[5:]]
        c.set_state(state)
        h = _random_step(rng, p)
        t = float(rng.uniform(0.0, 10.0))
        for k in range(3):
            if k and rng.random() < 0.5:
                h = _random_step(rng, p)
            u = _random_inputs(rng, p)
            want, got = py.step(t, h, u), c.step(t, h, u)
            want_state = sum(py.state, ())
            worst = max(worst, _scaled(got, want), _scaled(c.state(), want_state))
            differ += (got != want) + (c.state() != want_state)
            steps += 1
            t += h
            assert c.observe(t, u) == got
    assert worst <= 1.0, f"largest scaled error {worst}"
    assert differ == 0, f"{differ} of {2 * steps} comparisons not bit-identical"


def _python_problems(params):
    try:
        validate(params)
    except ParameterError as exc:
        return exc.problems
    return []


def _c_check(lib, params):
    why = ctypes.create_string_buffer(WHY_SIZE)
    n = lib.actuators_check(ctypes.byref(BLOCK.c_params(params)), why, WHY_SIZE)
    return n, why.value.decode()


def test_the_c_check_names_the_python_problems(lib):
    """Random sets of bad values (negative, zero, non-finite, beyond the range, LuGre's Ts < Tc,
    the current bandwidth against the loop rate, no such friction model): the C check finds
    the same problems, worded as params.validate words them, in its order."""
    rng = np.random.default_rng(14)
    reals = [row[0] for row in PARAMETERS if row[4] == "real"]
    bad_values = (-1.0, 0.0, -0.0, -1e-5, math.nan, math.inf, -math.inf, -123.456e10)
    seen = set()
    for _ in range(400):
        p = dict(DEFAULTS)
        p["friction_model"] = int(rng.integers(0, 3))
        for name in rng.choice(reals, size=rng.integers(1, 6), replace=False):
            p[name] = float(rng.choice(bad_values))
        if rng.random() < 0.3:
            p["current_loop_hz"] = float(rng.choice([2e6, 1e6, 1000000.0000000001, 3999.0]))
            p["current_bw_hz"] = float(rng.choice([1000.0, 999.75, 1e4]))
        if rng.random() < 0.3:
            p["friction_model"] = 1
            p["Ts_outer"] = p["Tc_outer"] * float(rng.choice([0.5, 0.999999, 1.0]))
        if rng.random() < 0.1:
            p["friction_model"] = int(rng.choice([-1, 3, 7, 2 ** 31 - 1]))
        want = _python_problems(p)
        n, why = _c_check(lib, p)
        assert (n, why) == (len(want), "; ".join(f"{name}: {text}" for name, text in want)), p
        seen.update(text for _name, text in want)
    assert _c_check(lib, DEFAULTS) == (0, "")
    kinds = ("must be > 0,", "must be >= 0,", "must be finite,", "must be <= 1000000.0,", "must be below",
             "must be >= Tc_outer", "must be one of")
    assert all(any(text.startswith(kind) for text in seen) for kind in kinds)  # every kind was compared


# ==================================================================== the FMU
def test_actuators_c_has_the_actuators_interface(fmu_dir):
    """Actuators.fmu's variables, variable by variable (native_twins.assert_same_interface);
    a Real's start is the exact default, not pythonfmu's 16 digits."""
    c = assert_same_interface(fmu_dir / "ActuatorsC.fmu", fmu_dir / "Actuators.fmu", "ActuatorsC")
    starts = {v.name: v.start for v in c.modelVariables if v.causality == "parameter"}
    assert float(starts["sigma0_motor_outer"]) == DEFAULTS["sigma0_motor_outer"]  # exact, not 16 digits


def _run(instance, rows, t0, h=1e-3):
    """Steps from ``t0`` with the input rows (INPUTS order); the outputs after each."""
    vr = {name: v.valueReference for name, v in instance.vars.items()}
    vin, vout = [vr[n] for n in INPUT_NAMES], [vr[n] for n in OUTPUT_NAMES]
    out = []
    for k, row in enumerate(rows):
        instance.fmu.setReal(vin, list(row))
        instance.fmu.doStep(t0 + k * h, h)
        out.append(instance.fmu.getReal(vout))
    return np.array(out)


def _inputs(rng, n):
    scale = np.array([250.0, 40.0, 1.0, 1.0, 0.5, 0.5])
    return rng.uniform(-1.0, 1.0, (n, 6)) * scale


def test_a_bad_parameter_fails_initialisation_naming_it(fmu_dir):
    """Through fmpy: fmi2ExitInitializationMode fails with one error message naming every
    bad parameter, and later steps are refused."""
    assert_initialisation_fails(fmu_dir / "ActuatorsC.fmu", {"R_outer": -1.0, "current_bw_hz": 3000.0},
                                "ActuatorsC: 2 invalid parameters: R_outer: must be > 0, got -1.0; current_bw_hz: "
                                "must be below current_loop_hz/4 = 2500.0 for a well-damped digital loop, got 3000.0")


def test_fmpy_simulate_exits_non_zero_on_a_bad_parameter(fmu_dir, tmp_path):
    assert_fmpy_simulate_fails(fmu_dir / "ActuatorsC.fmu", tmp_path, "friction_model", 5,
                               "ActuatorsC: invalid parameter friction_model: must be one of dahl = 0, lugre = 1, "
                               "none = 2, got 5")


def test_state_get_set_serialize_and_reset(fmu_dir):
    """A state taken after 40 steps (LuGre friction), set back, replays the next 40 steps
    exactly; serialised and read into a fresh instance it continues the same; a foreign byte
    string is refused (native_twins.assert_state_round_trip); fmi2Reset returns to the
    defaults and a run then equals the Python model's."""
    rng = np.random.default_rng(9)
    u = _inputs(rng, 80)
    path = fmu_dir / "ActuatorsC.fmu"
    with Instance(path, "a") as a, Instance(path, "b") as b:
        assert_state_round_trip(a, b, {"friction_model": "lugre", "ripple_pct_inner": 7.5},
                                lambda instance, k0, n: _run(instance, u[k0:k0 + n], k0 * 1e-3), 40,
                                {"friction_model": FRICTION_MODELS.value("lugre"), "ripple_pct_inner": 7.5})
        a.fmu.reset()
        assert a.get(["friction_model", "ripple_pct_inner", "tau_outer"]) == (
            FRICTION_MODELS.value(DEFAULTS["friction_model"]), DEFAULTS["ripple_pct_inner"], 0.0)
        a.initialize()
        model = ActuatorModel()
        want = np.array([model.step(k * 1e-3, 1e-3, tuple(row)) for k, row in enumerate(u)])
        assert np.array_equal(_run(a, u, 0.0), want)


def test_the_closed_loop_with_actuators_c_is_the_pythonfmu_one(fmu_dir, tmp_path):
    """scenarios/pi_step_outer_0p5.yaml with ActuatorsC in place of Actuators (an include
    that names the FMU and nothing else) meets the same expectations, lies in the
    scenario's reference tube, and its trace is the pythonfmu one, bit for bit."""
    native = tmp_path / "pi_step_outer_0p5_native_actuators.yaml"
    native.write_text(textwrap.dedent(f"""\
        include: {SCENARIO}
        instances:
          actuators: {{fmu: {fmu_dir / 'ActuatorsC.fmu'}}}
        """))
    c, py = run_scenario(native, fmu_dir=fmu_dir), run_scenario(SCENARIO, fmu_dir=fmu_dir)
    assert c.result.ok and py.result.ok, (c.result.message, py.result.message)
    assert c.passed, [(k.label, k.value, k.detail) for k in c.checks if not k.passed]
    cc, pc = columns(c.names, c.data), columns(py.names, py.data)
    res = tube.compare(cc["time"], cc["plant.eta"], pc["time"], pc["plant.eta"], time_tol=0.002, value_tol=1e-5)
    assert res.passed, (res.max_excess, res.first_violation_time)
    assert_same_columns(cc, pc)
    assert np.ptp(pc["plant.eta"]) > 0.4 and np.ptp(pc["actuators.motor_torque_outer"]) > 100.0
