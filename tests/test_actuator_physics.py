"""Physics tests of gimbal_actuators: friction, motor + current loop, model.

Expected values come from closed forms or from an independent integration
(scipy ``solve_ivp``, rtol 1e-10), never from the code's own output.
Errors are compared scaled, ``|y - y_true| / (atol + rtol * |y_true|) <= 1``.
"""
import copy
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gimbal_common.errors import ParameterError
from gimbal_common.units import UNIT_BASES
from gimbal_actuators import ActuatorModel
from gimbal_actuators import friction, motor
from gimbal_actuators.model import OUTPUT_NAMES
from gimbal_actuators.params import DEFAULTS, FRICTION_MODELS, PARAMETERS, validate

IDX = {name: k for k, name in enumerate(OUTPUT_NAMES)}

# Bearing data, thesis Tables 2.1 / 2.2 (typed here, not read from the code).
OUTER = dict(Tc=18.1, Ts=22.6, vs=1e-3, delta=2.0, sigma0=80.0, sigma1=8.9)
INNER = dict(Tc=2.7, Ts=3.4, vs=1e-3, delta=2.0, sigma0=90.0, sigma1=9.48)
# Motor data, Table 2.3 with the columns swapped (docs/MODEL.md).
MOTOR = {"outer": dict(R=0.83, L=0.91e-3, K=5.11, T_peak=203.0, T_fric=2.71),
         "inner": dict(R=1.2, L=4e-3, K=1.5, T_peak=35.3, T_fric=0.54)}


def assert_scaled(y, y_true, rtol, atol):
    y, y_true = np.asarray(y, float), np.asarray(y_true, float)
    err = np.abs(y - y_true) / (atol + rtol * np.abs(y_true))
    assert np.all(err <= 1.0), f"max scaled error {err.max():.3g}"


def s_closed(v, Tc, Ts, vs, delta, **_):
    """Stribeck level, eq 2.27, written out independently."""
    return Tc + (Ts - Tc) * math.exp(-((abs(v) / vs) ** delta))


def z_rhs(v, sigma0, s):
    return lambda t, z: [v - sigma0 * abs(v) * z[0] / s]


def quiet(**extra):
    """Parameters with ripple and motor friction off (bearing friction only)."""
    p = {"ripple_pct_outer": 0.0, "ripple_pct_inner": 0.0,
         "T_fric_motor_outer": 0.0, "T_fric_motor_inner": 0.0}
    p.update(extra)
    return p


def run(model, n, dt, tq=(0.0, 0.0), ang=(0.0, 0.0), rate=(0.0, 0.0)):
    return np.array([model.step(k * dt, dt, (tq[0], tq[1], ang[0], ang[1], rate[0], rate[1]))
                     for k in range(n)])


# ------------------------------------------------------------------ Dahl
@pytest.mark.parametrize("bearing", [OUTER, INNER], ids=["outer", "inner"])
@pytest.mark.parametrize("v", [1.0, -1.0, 0.02])
def test_dahl_steady_state_is_coulomb(bearing, v):
    z = 0.3 * math.copysign(1.0, -v)          # start on the "wrong" side
    for _ in range(400):
        z = friction.dahl_update(z, v, 0.05 / abs(v), bearing["sigma0"], bearing["Tc"])
    f = friction.dahl_torque(z, bearing["sigma0"])
    assert_scaled(f, math.copysign(bearing["Tc"], v), rtol=1e-12, atol=0.0)


def test_dahl_steady_state_through_model():
    m = ActuatorModel(quiet())
    y = run(m, 3000, 1e-3, rate=(2.0, -2.0))[-1]
    assert_scaled([y[IDX["friction_outer"]], y[IDX["friction_inner"]]],
                  [18.1, -2.7], rtol=1e-9, atol=0.0)
    assert_scaled([y[IDX["tau_outer"]], y[IDX["tau_inner"]]], [-18.1, 2.7],
                  rtol=1e-9, atol=0.0)


@pytest.mark.parametrize("z0, v, dt", [(0.0, 0.3, 0.5), (0.1, -0.2, 2.0),
                                       (-0.4, 1.5, 0.01), (0.3, 0.05, 3.0)])
def test_dahl_exact_update_matches_solve_ivp(z0, v, dt):
    sig, tc = OUTER["sigma0"], OUTER["Tc"]
    ref = solve_ivp(z_rhs(v, sig, tc), (0.0, dt), [z0], rtol=1e-10, atol=1e-14).y[0, -1]
    assert_scaled(friction.dahl_update(z0, v, dt, sig, tc), ref, rtol=1e-8, atol=1e-12)


def sine_sweep(update, freq, amp, cycles, dt=1e-3):
    """Angle and friction of a displacement amp*sin(2 pi f t), v = midpoint derivative."""
    n = int(round(cycles / freq / dt))
    t = np.arange(n + 1) * dt
    omega = 2.0 * math.pi * freq
    v_mid = amp * omega * np.cos(omega * (t[:-1] + 0.5 * dt))
    f = np.empty(n + 1)
    f[0] = 0.0                                  # zero initial deflection
    for k in range(n):
        f[k + 1] = update(float(v_mid[k]), dt)
    return amp * np.sin(omega * t), f


def pure_dahl(bearing):
    state = {"z": 0.0}

    def update(v, dt):
        state["z"] = friction.dahl_update(state["z"], v, dt, bearing["sigma0"], bearing["Tc"])
        return friction.dahl_torque(state["z"], bearing["sigma0"])
    return update


def model_dahl():
    """The outer axis through ActuatorModel.step (bearing + motor Dahl, no torque)."""
    m = ActuatorModel({"ripple_pct_outer": 0.0})

    def update(v, dt):
        return m.step(0.0, dt, (0.0, 0.0, 0.0, 0.0, v, 0.0))[IDX["friction_outer"]]
    return update


@pytest.mark.parametrize("case", ["inner_pure", "outer_model"])
def test_dahl_hysteresis_loop(case):
    if case == "inner_pure":
        make, amp, level = (lambda: pure_dahl(INNER)), 0.5, INNER["Tc"]
    else:
        # Pre-sliding angle Tc/sigma0 = 0.226 rad outer: a 1 rad amplitude
        # is needed to get within 1 % of the Coulomb level at the sweep ends.
        make, amp, level = model_dahl, 1.0, OUTER["Tc"] + MOTOR["outer"]["T_fric"]
    freq, dt, cycles = 0.1, 1e-3, 3
    theta, f = sine_sweep(make(), freq, amp, cycles, dt)
    per = int(round(1.0 / freq / dt))
    # ends of each full sweep: theta = -amp at 3T/4 + kT, +amp at T/4 + kT
    # (k >= 1: the first quarter cycle starts from the centre, not a sweep end)
    for k in range(cycles):
        assert abs(f[3 * per // 4 + k * per] + level) < 0.01 * level
        if k >= 1:
            assert abs(f[per // 4 + k * per] - level) < 0.01 * level
    # closed loop after the first cycle: cycles 2 and 3 coincide
    assert np.max(np.abs(f[per:2 * per + 1] - f[2 * per:3 * per + 1])) < 1e-6 * level
    # rate independence: same F(theta) at 0.05 Hz, compared at equal phases
    theta2, f2 = sine_sweep(make(), freq / 2, amp, cycles, dt)
    assert np.max(np.abs(theta2[::2] - theta)) < 1e-12
    # (v held at the step midpoint: v*dt matches the angle increment to (w dt)^2/24)
    assert np.max(np.abs(f2[::2] - f)) < 1e-7 * level
    # and a real loop: at theta = 0 F opposes the motion, +level going up
    # (t = T), -level going down (t = 1.5 T)
    up, down = f[per], f[per + per // 2]
    assert up > 0.9 * level and down < -0.9 * level


# ------------------------------------------------------------------ LuGre
@pytest.mark.parametrize("bearing", [OUTER, INNER], ids=["outer", "inner"])
@pytest.mark.parametrize("v", [1e-3, 1e-2, 1.0, -1e-3, -1e-2, -1.0])
def test_lugre_steady_state(bearing, v):
    sigma2 = 0.7
    s = friction.stribeck(v, bearing["Tc"], bearing["Ts"], bearing["vs"], bearing["delta"])
    assert_scaled(s, s_closed(v, **bearing), rtol=1e-14, atol=0.0)
    # one exact step long enough to forget the initial state (60 time constants)
    dt = 60.0 * s / (bearing["sigma0"] * abs(v))
    z = friction.lugre_update(-0.2 * math.copysign(1.0, v), v, dt, bearing["sigma0"],
                              bearing["Tc"], bearing["Ts"], bearing["vs"], bearing["delta"])
    f = friction.lugre_torque(z, v, bearing["sigma0"], bearing["sigma1"], sigma2, s)
    expected = math.copysign(s_closed(v, **bearing), v) + sigma2 * v
    assert_scaled(f, expected, rtol=1e-10, atol=1e-12)


def test_lugre_steady_state_through_model():
    m = ActuatorModel(quiet(friction_model="lugre", sigma2_outer=0.5, sigma2_inner=0.25))
    y = run(m, 6000, 1e-3, rate=(1.0, -1.0))[-1]
    exp_o = s_closed(1.0, **OUTER) + 0.5
    exp_i = -s_closed(-1.0, **INNER) - 0.25
    assert_scaled([y[IDX["friction_outer"]], y[IDX["friction_inner"]]], [exp_o, exp_i],
                  rtol=1e-7, atol=0.0)


def lugre_rhs(v_of_t, b, sigma0):
    def rhs(t, z):
        v = v_of_t(t)
        return [v - sigma0 * abs(v) * z[0] / s_closed(v, **b)]
    return rhs


def lugre_force(z, v, b, sigma2=0.0):
    s = s_closed(v, **b)
    return b["sigma0"] * z + b["sigma1"] * (v - b["sigma0"] * abs(v) * z / s) + sigma2 * v


@pytest.mark.parametrize("bearing", [OUTER, INNER], ids=["outer", "inner"])
def test_lugre_piecewise_constant_matches_solve_ivp(bearing):
    rng = np.random.default_rng(1234)
    dt = 0.01
    v_hist = rng.uniform(-0.3, 0.3, 120)
    v_hist[::7] = 0.0
    v_hist[3::11] *= 1e-2                      # a few steps near the Stribeck velocity
    sig = bearing["sigma0"]
    z_ref, z = 0.0, 0.0
    f_ref, f = [], []
    for v in v_hist:
        v = float(v)
        sol = solve_ivp(lugre_rhs(lambda t, v=v: v, bearing, sig), (0.0, dt), [z_ref],
                        rtol=1e-10, atol=1e-14)
        z_ref = sol.y[0, -1]
        z = friction.lugre_update(z, v, dt, sig, bearing["Tc"], bearing["Ts"],
                                  bearing["vs"], bearing["delta"])
        s = friction.stribeck(v, bearing["Tc"], bearing["Ts"], bearing["vs"], bearing["delta"])
        f.append(friction.lugre_torque(z, v, sig, bearing["sigma1"], 0.0, s))
        f_ref.append(lugre_force(z_ref, v, bearing))
    assert_scaled(f, f_ref, rtol=1e-8, atol=1e-9 * bearing["Tc"])


def test_lugre_smooth_sine_matches_solve_ivp():
    """Smooth v(t) = 0.2 sin(2 pi t), model fed the midpoint value of each 1 ms step.

    Holding v at the step midpoint is second-order accurate for z (about 4e-7
    Tc here; the start-of-step value would give a first-order 5e-4 Tc).  Stated
    tolerance on the bristle torque sigma0*z: 5e-6 Tc.  The total F is compared
    with the reference evaluated at the same held v (the model's output
    definition).
    """
    b = OUTER
    dt, n = 1e-3, 2000

    def v_of_t(t):
        return 0.2 * math.sin(2.0 * math.pi * t)

    t_end = np.arange(1, n + 1) * dt
    sol = solve_ivp(lugre_rhs(v_of_t, b, b["sigma0"]), (0.0, n * dt), [0.0], t_eval=t_end,
                    rtol=1e-10, atol=1e-14, max_step=dt)
    z_ref = sol.y[0]
    m = ActuatorModel(quiet(friction_model="lugre"))
    zb, f_model, f_ref = [], [], []
    for k in range(n):
        v = v_of_t((k + 0.5) * dt)
        y = m.step(k * dt, dt, (0.0, 0.0, 0.0, 0.0, v, 0.0))
        zb.append(m.state[0][3])
        f_model.append(y[IDX["friction_outer"]])
        f_ref.append(lugre_force(z_ref[k], v, b))
    assert np.max(np.abs(b["sigma0"] * (np.array(zb) - z_ref))) < 5e-6 * b["Tc"]
    assert np.max(np.abs(np.array(f_model) - f_ref)) < 5e-6 * b["Tc"]


# ------------------------------------------------------------------ no chatter
@pytest.mark.parametrize("model", ["dahl", "lugre"])
def test_zero_velocity_keeps_friction_constant(model):
    m = ActuatorModel({"friction_model": model})
    run(m, 300, 1e-3, rate=(0.4, -0.3))               # build up some deflection
    held = run(m, 2000, 1e-3)                          # then v = 0
    f = held[:, [IDX["friction_outer"], IDX["friction_inner"]]]
    assert np.all(f == f[0])
    assert abs(f[0, 0]) > 1.0 and abs(f[0, 1]) > 0.1


@pytest.mark.parametrize("model", ["dahl", "lugre"])
def test_dithering_velocity_does_not_chatter(model):
    """v = +-1e-6 rad/s alternating each step: a sign(v) model would flip +-Tc."""
    m = ActuatorModel(quiet(friction_model=model))
    y = np.array([m.step(k * 1e-3, 1e-3, (0.0, 0.0, 0.0, 0.0, (-1) ** k * 1e-6, 0.0))
                  for k in range(2000)])
    f = y[:, IDX["friction_outer"]]
    # sigma0*|v|*dt bounds the change of sigma0*z per step; sigma1*2|v| the LuGre damping term
    assert np.max(np.abs(f)) < OUTER["sigma0"] * 1e-9 * 2 + 2 * OUTER["sigma1"] * 1e-6


@pytest.mark.parametrize("model, ts", [("dahl", 22.6), ("lugre", 18.1), ("lugre", 22.6)])
def test_slow_reversal_is_monotonic_and_smooth(model, ts):
    """Dahl, and LuGre without Stribeck dip (Ts = Tc), give a monotonic F through
    a velocity reversal.  With Ts > Tc LuGre's F first rises a little as |v|
    falls below a few vs (the Stribeck effect, physical) and then falls: one
    extremum, no chatter."""
    m = ActuatorModel(quiet(friction_model=model, Ts_outer=ts))
    dt, vmax = 1e-3, 0.5
    run(m, 1000, dt, rate=(10.0, 0.0))                 # steady sliding forward, 10 rad
    run(m, 100, dt, rate=(vmax, 0.0))
    n = 4000
    v = vmax * (1.0 - 2.0 * np.arange(n) / (n - 1))    # +vmax -> -vmax linearly
    f = np.array([m.step(k * dt, dt, (0.0, 0.0, 0.0, 0.0, float(vk), 0.0))[IDX["friction_outer"]]
                  for k, vk in enumerate(v)])
    df = np.diff(f)
    if ts == OUTER["Tc"] or model == "dahl":
        assert np.all(df <= 1e-12), "friction must decrease monotonically through v = 0"
    else:
        moving = df[np.abs(df) > 1e-12]
        j = int(np.argmax(moving < 0.0))               # first falling step
        assert np.all(moving[j:] < 0.0), "more than one extremum"
        assert np.max(f) - f[0] < ts - OUTER["Tc"]
    dv = 2.0 * vmax / (n - 1)
    bound = 2.0 * OUTER["sigma0"] * vmax * dt + 4.0 * OUTER["sigma1"] * dv
    assert np.max(np.abs(df)) <= bound
    assert f[0] > 0.99 * OUTER["Tc"] and f[-1] < -0.5 * OUTER["Tc"]


# ------------------------------------------------------------------ motor
@pytest.mark.parametrize("axis, t_cmd, w", [("outer", 100.0, 5.0), ("outer", -150.0, -12.0),
                                            ("inner", 20.0, -3.0), ("inner", -30.0, 8.0)])
def test_motor_steady_state(axis, t_cmd, w):
    m = ActuatorModel(quiet())
    k = 0 if axis == "outer" else 1
    tq, rate = [0.0, 0.0], [0.0, 0.0]
    tq[k], rate[k] = t_cmd, w
    y = run(m, 1000, 1e-3, tq=tq, rate=rate)[-1]      # 1 s: friction settled too
    p = MOTOR[axis]
    i_exp = t_cmd / p["K"]
    assert_scaled(y[IDX["current_" + axis]], i_exp, rtol=1e-9, atol=0.0)
    assert_scaled(y[IDX["voltage_" + axis]], p["R"] * i_exp + p["K"] * w, rtol=1e-9, atol=1e-9)
    assert_scaled(y[IDX["motor_torque_" + axis]], t_cmd, rtol=1e-9, atol=0.0)
    tc = (OUTER if axis == "outer" else INNER)["Tc"]
    assert_scaled(y[IDX["tau_" + axis]], t_cmd - math.copysign(tc, w), rtol=1e-6, atol=0.0)


@pytest.mark.parametrize("axis, bw", [("outer", 1000.0), ("inner", 1000.0), ("outer", 400.0)])
def test_current_step_response_time_constant(axis, bw):
    m = ActuatorModel(quiet(current_bw_hz=bw))
    k = 0 if axis == "outer" else 1
    i_cmd = 5.0
    tq = [0.0, 0.0]
    tq[k] = i_cmd * MOTOR[axis]["K"]
    dt = 1e-4                                        # one controller period per step
    y = run(m, 60, dt, tq=tq, rate=(3.0, -2.0))
    i = np.concatenate([[0.0], y[:, IDX["current_" + axis]]]) / i_cmd
    t = np.arange(len(i)) * dt
    j = int(np.argmax(i >= 1.0 - math.exp(-1.0)))
    t63 = t[j - 1] + (1.0 - math.exp(-1.0) - i[j - 1]) / (i[j] - i[j - 1]) * dt
    tau = 1.0 / (2.0 * math.pi * bw)
    assert abs(t63 / tau - 1.0) < 0.2
    assert np.max(i) < 1.01 and np.all(np.diff(i) >= -1e-12)      # first-order-like
    assert abs(i[-1] - 1.0) < 1e-6


@pytest.mark.parametrize("dt", [1e-4, 1.5e-4, 2.5e-4, 1e-3])
def test_sampled_step_response_independent_of_substep(dt):
    """The current-loop design keeps the sampled response 1 - exp(-2 pi f_bw t)
    whatever the substep length dt/n the step size implies."""
    m = ActuatorModel(quiet())
    n = int(round(4e-3 / dt))
    y = run(m, n, dt, tq=(5.11 * 4.0, 1.5 * 2.0), rate=(1.0, 1.0))
    t = np.arange(1, n + 1) * dt
    expected = 1.0 - np.exp(-2.0 * math.pi * 1000.0 * t)
    assert_scaled(y[:, IDX["current_outer"]] / 4.0, expected, rtol=1e-9, atol=1e-12)
    assert_scaled(y[:, IDX["current_inner"]] / 2.0, expected, rtol=1e-9, atol=1e-12)


def test_electrical_dynamics_match_solve_ivp():
    """Feed the model's per-period voltages to an independent RL integration."""
    p = MOTOR["outer"]
    m = ActuatorModel(quiet())
    dt, w = 1e-4, 7.0
    cmds = [60.0] * 20 + [-120.0] * 30 + [10.0] * 30       # saturates the voltage on the way
    i_ref = 0.0
    for k, tq in enumerate(cmds):
        y = m.step(k * dt, dt, (tq, 0.0, 0.0, 0.0, w, 0.0))
        volt = y[IDX["voltage_outer"]]
        sol = solve_ivp(lambda t, x: [(volt - p["R"] * x[0] - p["K"] * w) / p["L"]],
                        (0.0, dt), [i_ref], rtol=1e-10, atol=1e-12)
        i_ref = sol.y[0, -1]
        assert_scaled(y[IDX["current_outer"]], i_ref, rtol=1e-8, atol=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_voltage_limit_and_anti_windup(sign):
    p = MOTOR["outer"]
    w = 28.0 * sign
    i_lim = (160.0 - p["K"] * abs(w)) / p["R"]                 # 20.39 A
    t_cmd = 150.0 * sign
    assert abs(t_cmd) / p["K"] > i_lim
    m = ActuatorModel(quiet())
    y = run(m, 1000, 1e-3, tq=(t_cmd, 0.0), rate=(w, 0.0))     # 1 s in the limit
    assert_scaled(y[-1, IDX["current_outer"]], sign * i_lim, rtol=1e-9, atol=0.0)
    assert y[-1, IDX["voltage_outer"]] == sign * 160.0
    # After the overload the loop recovers within a few electrical time
    # constants L/R = 1.1 ms (the mode the PI zero cancels, excited because the
    # integrator was frozen).  With a wound-up integrator (about 3.5 V per
    # 0.1 ms period for 1 s) it would stay saturated for seconds.
    i_new = 50.0 / p["K"]
    y2 = run(m, 10, 1e-3, tq=(50.0 * sign, 0.0), rate=(w, 0.0))
    assert abs(y2[4, IDX["voltage_outer"]]) < 160.0
    assert_scaled(y2[-1, IDX["current_outer"]], sign * i_new, rtol=1e-3, atol=0.0)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_torque_saturation(sign):
    m = ActuatorModel(quiet())
    y = run(m, 100, 1e-3, tq=(2 * 203.0 * sign, 2 * 35.3 * sign))[-1]
    assert_scaled([y[IDX["motor_torque_outer"]], y[IDX["motor_torque_inner"]]],
                  [203.0 * sign, 35.3 * sign], rtol=1e-9, atol=0.0)
    assert_scaled(y[IDX["current_outer"]], sign * 203.0 / 5.11, rtol=1e-9, atol=0.0)
    # ripple on top of peak current cannot exceed the peak torque
    assert motor.motor_torque(sign * 203.0 / 5.11, math.pi / 2 / 181, 5.11, 203.0, 4.0,
                              181.0) == sign * 203.0


# ------------------------------------------------------------------ ripple
@pytest.mark.parametrize("axis, cycles, t_cmd", [("outer", 181, 100.0), ("inner", 91, 20.0)])
def test_torque_ripple_amplitude_and_period(axis, cycles, t_cmd):
    k = 0 if axis == "outer" else 1
    m = ActuatorModel()
    dt, n_samples, n_periods = 1e-3, 4000, 8
    w = n_periods * (2.0 * math.pi / cycles) / (n_samples * dt)   # exact 8 ripple periods
    tq, rate = [0.0, 0.0], [0.0, 0.0]
    tq[k], rate[k] = t_cmd, w
    run(m, 50, dt, tq=tq, rate=rate)                                # settle the current
    torque = np.empty(n_samples)
    for j in range(n_samples):
        ang = [0.0, 0.0]
        ang[k] = 0.3 + j * w * dt
        torque[j] = m.step(j * dt, dt, (tq[0], tq[1], ang[0], ang[1], rate[0], rate[1]))[
            IDX["motor_torque_" + axis]]
    spec = np.fft.rfft(torque) / n_samples
    assert abs(spec[0].real - t_cmd) < 1e-6 * t_cmd
    peak = 1 + int(np.argmax(np.abs(spec[1:])))
    assert peak == n_periods
    period = (n_samples * w * dt) / peak                            # rad of angle per cycle
    assert abs(period - 2.0 * math.pi / cycles) < 1e-12
    assert_scaled(2.0 * abs(spec[peak]), 0.04 * t_cmd, rtol=1e-6, atol=0.0)


# ------------------------------------------------------------------ step size
@pytest.mark.parametrize("v", [0.3, -0.02, 2.0])
def test_friction_one_step_equals_ten_substeps(v):
    for b in (OUTER, INNER):
        z1 = friction.dahl_update(0.01, v, 1e-3, b["sigma0"], b["Tc"])
        z10 = 0.01
        for _ in range(10):
            z10 = friction.dahl_update(z10, v, 1e-4, b["sigma0"], b["Tc"])
        assert_scaled(z10, z1, rtol=1e-13, atol=1e-17)
        args = (b["sigma0"], b["Tc"], b["Ts"], b["vs"], b["delta"])
        z1 = friction.lugre_update(-0.02, v, 1e-3, *args)
        z10 = -0.02
        for _ in range(10):
            z10 = friction.lugre_update(z10, v, 1e-4, *args)
        assert_scaled(z10, z1, rtol=1e-13, atol=1e-17)


def test_motor_substeps_split_consistently():
    assert motor.substeps(1e-3, 1e4) == (10, 1e-4)
    assert motor.substeps(1e-4, 1e4) == (1, 1e-4)
    assert motor.substeps(3e-4, 1e4)[0] == 3
    assert motor.substeps(1.5e-4, 1e4) == (2, 7.5e-5)
    assert motor.substeps(1e-6, 1e4) == (1, 1e-6)
    a, kp, ki_h = motor.current_pi_gains(0.83, 0.91e-3, 1000.0, 1e-4)
    args = (12.0, 7.0, a, kp, ki_h, 0.83, 5.11, 160.0)
    one = motor.current_loop_substeps(0.0, 0.0, args[0], args[1], 10, *args[2:])
    state = (0.0, 0.0, 0.0)
    for _ in range(10):
        state = motor.current_loop_substeps(state[0], state[1], args[0], args[1], 1, *args[2:])
    assert one == state
    # the same through the model: 1 x 1 ms == 10 x 0.1 ms
    inputs = (150.0, -20.0, 0.4, 0.1, 3.0, -1.5)
    m1, m10 = ActuatorModel(), ActuatorModel()
    y1 = m1.step(0.0, 1e-3, inputs)
    for k in range(10):
        y10 = m10.step(k * 1e-4, 1e-4, inputs)
    for name in ("current_outer", "current_inner", "voltage_outer", "voltage_inner",
                 "motor_torque_outer", "motor_torque_inner"):
        assert y1[IDX[name]] == y10[IDX[name]], name
    assert_scaled(y10, y1, rtol=1e-12, atol=1e-12)


def test_continuous_gain_limit():
    """For h -> 0 the discrete gains tend to Kp = 2 pi f L, Ki = 2 pi f R."""
    R, L, f, h = 0.83, 0.91e-3, 1000.0, 1e-8
    _, kp, ki_h = motor.current_pi_gains(R, L, f, h)
    assert_scaled([kp, ki_h / h], [2 * math.pi * f * L, 2 * math.pi * f * R], rtol=1e-4, atol=0)


# ------------------------------------------------------------------ parameters
def test_validate_reports_all_problems_at_once():
    bad = {"R_outer": -0.5, "friction_model": "coulomb", "L_inner": float("nan")}
    with pytest.raises(ParameterError) as info:
        validate(bad)
    err = info.value
    assert isinstance(err, ValueError)
    assert sorted(name for name, _ in err.problems) == ["L_inner", "R_outer", "friction_model"]
    msg = str(err)
    for word in ("R_outer", "friction_model", "L_inner", "dahl", "lugre", "none"):
        assert word in msg
    with pytest.raises(ParameterError):
        ActuatorModel(bad)


def test_validate_other_rules():
    with pytest.raises(ParameterError) as info:
        validate({"R_inner_typo": 1.0, "Ts_outer": 10.0, "friction_model": "lugre",
                  "current_bw_hz": 3000.0, "sigma1_inner": -1.0, "Km_outer": "5"})
    names = sorted(name for name, _ in info.value.problems)
    assert names == ["Km_outer", "R_inner_typo", "Ts_outer", "current_bw_hz", "sigma1_inner"]
    # Ts < Tc only matters for LuGre
    assert validate({"Ts_outer": 10.0})["Ts_outer"] == 10.0
    out = validate({"friction_model": " LuGre ", "R_outer": 1})
    assert out["friction_model"] == "lugre" and isinstance(out["R_outer"], float)


def test_parameter_table():
    names = [row[0] for row in PARAMETERS]
    assert len(names) == len(set(names)) == 2 * 16 + 4
    for name, default, unit, text, kind in PARAMETERS:
        assert unit in UNIT_BASES and len(text) > 15 and kind in ("real", FRICTION_MODELS)
    assert DEFAULTS["friction_model"] in FRICTION_MODELS
    assert validate() == DEFAULTS
    # column swap: the 203 N m motor drives the outer axis
    assert DEFAULTS["T_peak_outer"] == 203.0 and DEFAULTS["Km_outer"] == 5.11
    assert_scaled([DEFAULTS["sigma0_motor_outer"], DEFAULTS["sigma0_motor_inner"]],
                  [80.0 * 2.71 / 18.1, 90.0 * 0.54 / 2.7], rtol=1e-15, atol=0.0)
    # 160 V gives peak current at the Table 2.5 speed bounds
    for axis, w in (("outer", 20.0), ("inner", 12.0)):
        p = MOTOR[axis]
        assert p["R"] * p["T_peak"] / p["K"] + p["K"] * w < DEFAULTS["V_supply"]


def test_bad_step_size():
    m = ActuatorModel()
    for dt in (0.0, -1e-3, float("nan"), float("inf")):
        with pytest.raises(ParameterError):
            m.step(0.0, dt, (0.0,) * 6)


# ------------------------------------------------------------------ model
def test_initial_outputs_and_names():
    assert OUTPUT_NAMES == ("tau_outer", "tau_inner", "motor_torque_outer",
                            "motor_torque_inner", "current_outer", "current_inner",
                            "voltage_outer", "voltage_inner", "friction_outer",
                            "friction_inner")
    for model in FRICTION_MODELS:
        m = ActuatorModel({"friction_model": model})
        assert m.y == (0.0,) * 10


@pytest.mark.parametrize("model", FRICTION_MODELS)
def test_deepcopy_continues_bit_for_bit(model):
    m = ActuatorModel({"friction_model": model})

    def inputs(k):
        t = k * 1e-3
        return (250.0 * math.sin(3 * t), 30.0 * math.cos(5 * t), 0.5 * math.sin(t),
                0.2 * math.cos(t), 25.0 * math.cos(3 * t), -4.0 * math.sin(2 * t))

    def h(k):
        return 1e-3 if k % 3 else 5e-4

    for k in range(300):
        m.step(k * 1e-3, h(k), inputs(k))
    twin = copy.deepcopy(m)
    assert twin.y == m.y
    a = [m.step(k * 1e-3, h(k), inputs(k)) for k in range(300, 600)]
    b = [twin.step(k * 1e-3, h(k), inputs(k)) for k in range(300, 600)]
    assert a == b
    twin.step(0.6, 1e-3, (100.0, 0.0, 0.0, 0.0, 1.0, 0.0))
    assert twin.y != m.y                                  # independent copies
