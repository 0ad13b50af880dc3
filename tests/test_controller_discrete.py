"""The controller's discrete PI and pre-filter against hand-computed sequences
and closed forms (the cascade PI)."""
import math

import pytest

from gimbal_common.errors import ParameterError
from gimbal_controller import ControllerModel, validate
from gimbal_controller.discrete import pi_step, prefilter_coefficient, prefilter_step


def test_pi_tustin_hand_computed_sequence():
    # Kp = 2, Ki = 10 1/s, h = 0.1 s, errors 1, 1, 0.5, -1 from rest (e_-1 = 0):
    # x1 = 0 + 10*0.1*(1+0)/2 = 0.5    u1 = 2*1 + 0.5 = 2.5
    # x2 = 0.5 + 1*(1+1)/2 = 1.5       u2 = 2 + 1.5 = 3.5
    # x3 = 1.5 + 1*(0.5+1)/2 = 2.25    u3 = 1 + 2.25 = 3.25
    # x4 = 2.25 + 1*(-1+0.5)/2 = 2.0   u4 = -2 + 2.0 = 0.0
    x, e_prev, out = 0.0, 0.0, []
    for e in (1.0, 1.0, 0.5, -1.0):
        u, x, sat = pi_step(x, e_prev, e, 2.0, 10.0, 0.1)
        e_prev = e
        out.append((u, x, sat))
    assert [o[0] for o in out] == pytest.approx([2.5, 3.5, 3.25, 0.0], abs=1e-15)
    assert [o[1] for o in out] == pytest.approx([0.5, 1.5, 2.25, 2.0], abs=1e-15)
    assert not any(o[2] for o in out)


def test_pi_clamping_holds_the_integrator_at_the_limit():
    # Same gains, limit 3: step 2 would give x = 1.5, u = 3.5 -> the increment is
    # taken only up to u = 3: x = 3 - 2*1 = 1.0; step 3: x = 1.0 + 0.75 = 1.75,
    # u = 1 + 1.75 = 2.75 (inside again, integrates normally).
    x, e_prev, out = 0.0, 0.0, []
    for e in (1.0, 1.0, 0.5):
        u, x, sat = pi_step(x, e_prev, e, 2.0, 10.0, 0.1, u_max=3.0)
        e_prev = e
        out.append((u, x, sat))
    assert out[0] == pytest.approx((2.5, 0.5, False))
    assert out[1][0] == 3.0 and out[1][1] == pytest.approx(1.0) and out[1][2]
    assert out[2] == pytest.approx((2.75, 1.75, False))
    # an increment that eases the limit is kept: at the limit with a negative error
    u, x2, sat = pi_step(5.0, -0.1, -0.1, 2.0, 10.0, 0.1, u_max=3.0)
    assert sat and x2 == pytest.approx(5.0 - 0.1) and u == 3.0


def test_prefilter_step_response_equals_closed_form_at_samples():
    fc, h = 1.0, 1e-3
    a = prefilter_coefficient(fc, h)
    assert a == pytest.approx(math.exp(-2 * math.pi * fc * h))
    y = 0.0
    for k in range(1, 3001):
        y = prefilter_step(y, 1.0, a)
        if k in (1, 10, 159, 1000, 3000):
            assert y == pytest.approx(1.0 - math.exp(-2 * math.pi * fc * k * h), rel=1e-12, abs=1e-15)


def test_rate_mode_constant_error_is_kp_plus_integral():
    """Rate mode, zero reference, gyro reading a constant 0.01 rad/s: the torque
    is -(Kp + Ki t_k') 0.01 with the Tustin integral from rest."""
    m = ControllerModel({"mode": "rate"})
    h, e = 1e-3, -0.01
    for k in range(1, 501):
        y = m.step((k - 1) * h, h, (0, 0, 0, 0, 0.01, 0.01, 0, 0, 0, 0))
        integral = 50.0 * h * (e / 2 + (k - 1) * e)  # inner Ki = 50
        assert y[1] == pytest.approx(750.0 * e + integral, rel=1e-12)
        assert y[0] == pytest.approx(300.0 * e + 150.0 * h * (e / 2 + (k - 1) * e), rel=1e-12)


def test_cascade_first_sample_by_hand():
    """Outer axis, 0.5 rad reference from rest at 1 kHz with the 1 Hz pre-filter:
    r_f = (1 - a) 0.5, rate_cmd = 5 r_f + 0.05 h r_f / 2, torque = 300 rate_cmd + 150 h rate_cmd / 2."""
    m = ControllerModel()
    h = 1e-3
    a = math.exp(-2 * math.pi * h)
    rf = (1 - a) * 0.5
    rate = 5.0 * rf + 0.05 * h * rf / 2
    torque = 300.0 * rate + 150.0 * h * rate / 2
    y = m.step(0.0, h, (0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    assert y[4] == pytest.approx(rf, rel=1e-12)
    assert y[2] == pytest.approx(rate, rel=1e-12)
    assert y[0] == pytest.approx(torque, rel=1e-12)


def test_torque_mode_passes_through():
    m = ControllerModel({"mode": "torque"})
    assert m.step(0.0, 1e-3, (0.3, 0.2, 0, 0, 5, 5, 0, 0, 12.5, -3.0))[:2] == (12.5, -3.0)


def test_bad_parameters_named_together():
    with pytest.raises(ParameterError) as err:
        validate({"mode": "lqr", "Kp_rate_inner": -1.0, "anti_windup": "maybe"})
    for word in ("mode", "Kp_rate_inner", "anti_windup", "cascade_pi"):
        assert word in str(err.value)
