"""Metrics against closed forms and hand-computed values (never the code's own output).

Tolerances are stated next to each check with where they come from: the
sampling error of a max (|y''| h^2 / 8), of a linearly interpolated crossing
time, or of the trapezoid rule (h^2/12 * integral |f''|).
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from gimbal_cosim.results import metrics as m
from gimbal_cosim.results.metrics import MetricError
from gimbal_common.errors import GimbalCosimError

ZETA, WN = 0.3, 2.0           # underdamped second order, rad/s
WD = WN * math.sqrt(1.0 - ZETA ** 2)


def second_order(t):
    """Unit step response of wn^2 / (s^2 + 2 zeta wn s + wn^2)."""
    t = np.asarray(t, float)
    c = ZETA / math.sqrt(1.0 - ZETA ** 2)
    return 1.0 - np.exp(-ZETA * WN * t) * (np.cos(WD * t) + c * np.sin(WD * t))


T2 = np.linspace(0.0, 15.0, 15001)    # h = 1 ms
Y2 = second_order(T2)


def nonuniform_grid(t0, t1, n, seed):
    """Strictly increasing grid from t0 to t1 with spacings uniform in [0.5, 1.5] x mean."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.5, 1.5, n - 1)
    return t0 + (t1 - t0) * np.concatenate(([0.0], np.cumsum(d) / d.sum()))


# ------------------------------------------------------------- second order
def test_second_order_overshoot_closed_form():
    expected = 100.0 * math.exp(-math.pi * ZETA / math.sqrt(1.0 - ZETA ** 2))   # 37.23 %
    # sampled max misses the true peak by <= |y''(tp)| h^2 / 8 ~ 4.3 * 1.25e-7 = 5e-7 -> 5e-5 %
    assert m.overshoot(T2, Y2, r=1.0) == pytest.approx(expected, abs=1e-4)


def test_second_order_settling_time_against_brute_force():
    # brute force on a 100x finer grid: last fine sample outside the band; the
    # exit lies between it and the next fine sample (1e-5 s apart)
    tf = np.linspace(0.0, 15.0, 1_500_001)
    outside = np.nonzero(np.abs(second_order(tf) - 1.0) > 0.02)[0]
    t_ref = 0.5 * (tf[outside[-1]] + tf[outside[-1] + 1])
    assert 5.0 < t_ref < 8.0   # sanity: about 4 / (zeta wn) = 6.7 s
    # reference good to 5e-6 s; the 1 ms grid's interpolated exit is off by
    # |y''| h^2 / (8 |y'|) ~ a few 1e-6 s (y is smooth at the exit): allow 2e-5 s
    assert m.settling_time(T2, Y2, r=1.0) == pytest.approx(t_ref, abs=2e-5)


def test_second_order_rise_time_against_brentq():
    tp = math.pi / WD                       # first peak; y increases monotonically on (0, tp)
    t10 = brentq(lambda s: second_order(s) - 0.1, 1e-9, tp)
    t90 = brentq(lambda s: second_order(s) - 0.9, 1e-9, tp)
    # crossing-time error of linear interpolation ~ |y''| h^2 / (8 |y'|) < 1e-6 s
    assert m.rise_time(T2, Y2, r=1.0) == pytest.approx(t90 - t10, abs=2e-6)


def test_second_order_metrics_after_a_delayed_step():
    """Step at t_step = 2 s: same metrics, settling measured from the step."""
    t = np.linspace(0.0, 17.0, 17001)
    y = np.where(t < 2.0, 0.0, second_order(t - 2.0))
    assert m.overshoot(t, y, r=1.0, t_step=2.0) == pytest.approx(m.overshoot(T2, Y2, r=1.0), abs=1e-9)
    assert m.settling_time(t, y, r=1.0, t_step=2.0) == pytest.approx(
        m.settling_time(T2, Y2, r=1.0), abs=1e-9)


# --------------------------------------------------------------- first order
TAU = 0.5
T1 = np.linspace(0.0, 5.0, 5001)
Y1 = 1.0 - np.exp(-T1 / TAU)


def test_first_order_rise_time_is_tau_ln9():
    # interpolation error of each crossing ~ h^2 / (8 tau) = 2.5e-7 s
    assert m.rise_time(T1, Y1, r=1.0) == pytest.approx(TAU * math.log(9.0), abs=1e-6)


def test_first_order_has_no_overshoot():
    assert m.overshoot(T1, Y1, r=1.0) == 0.0


def test_first_order_settling_time_is_tau_ln50():
    # |y - 1| = exp(-t/tau) = 0.02  ->  t = tau ln 50
    assert m.settling_time(T1, Y1, r=1.0) == pytest.approx(TAU * math.log(50.0), abs=1e-6)


def test_never_settling_is_inf_and_never_rising_is_inf():
    y = 0.5 * Y1                             # goes to 0.5 of a unit step
    assert m.settling_time(T1, y, r=1.0) == math.inf
    assert m.rise_time(T1, y, r=1.0) == math.inf


def test_band_argument_changes_settling_time():
    # 5 % band: exp(-t/tau) = 0.05 -> tau ln 20
    assert m.settling_time(T1, Y1, r=1.0, band=0.05) == pytest.approx(TAU * math.log(20.0), abs=1e-6)


# ---------------------------------------------------------- negative steps
@pytest.mark.parametrize("y0, r", [(0.0, -1.0), (5.0, 3.0), (-1.0, -4.0)])
def test_negative_step_equals_mirrored_positive_step(y0, r):
    y = y0 + (r - y0) * Y2                   # same shape, step of r - y0 < 0
    assert m.overshoot(T2, y, r=r, y0=y0) == pytest.approx(m.overshoot(T2, Y2, r=1.0), rel=1e-9)
    assert m.rise_time(T2, y, r=r, y0=y0) == pytest.approx(m.rise_time(T2, Y2, r=1.0), rel=1e-9)
    assert m.settling_time(T2, y, r=r, y0=y0) == pytest.approx(m.settling_time(T2, Y2, r=1.0), rel=1e-9)
    # and the closed form, not only self-consistency
    expected = 100.0 * math.exp(-math.pi * ZETA / math.sqrt(1.0 - ZETA ** 2))
    assert m.overshoot(T2, y, r=r, y0=y0) == pytest.approx(expected, abs=1e-4)


def test_undershoot_of_a_negative_step_is_not_overshoot():
    # a negative step that stops short of r never passes r in the step direction
    y = -0.9 * Y1
    assert m.overshoot(T1, y, r=-1.0, y0=0.0) == 0.0


# ------------------------------------------------------- steady-state error
def test_steady_state_error_of_offset_response():
    t = np.linspace(0.0, 50.0, 5001)
    r = 2.0
    y = (r - 0.1) * (1.0 - np.exp(-t / TAU))      # exp(-90) ~ 1e-39 in the last 10 %
    assert m.steady_state_error(t, y, r=r) == pytest.approx(0.1, abs=1e-12)


def test_steady_state_error_is_time_weighted_on_nonuniform_grid():
    # final window [45, 50]; r - y = 0.1 + 0.01 (t - 45) -> mean 0.1 + 0.01 * 2.5 = 0.125
    # (exact for the trapezoid rule; a plain sample mean would be biased by the grid)
    t = nonuniform_grid(0.0, 50.0, 400, seed=7)
    r = 1.0
    y = r - (0.1 + 0.01 * (t - 45.0))
    assert m.steady_state_error(t, y, r=r) == pytest.approx(0.125, abs=1e-12)
    # explicit window start: [40, 50] -> mean 0.1 + 0.01 * 0 = 0.1
    assert m.steady_state_error(t, y, r=r, t_from=40.0) == pytest.approx(0.1, abs=1e-12)


# ----------------------------------------------------------- error integrals
A = 2.0
TE = np.linspace(0.0, 20.0, 20001)       # exp(-40) negligible
EE = np.exp(-A * TE)


def test_ise_of_exponential():
    # trapezoid error ~ h^2/12 * integral |f''| = h^2/12 * 2a -> relative ~ h^2 a^2 / 3 ~ 1.3e-6
    assert m.ise(TE, EE) == pytest.approx(1.0 / (2.0 * A), rel=3e-6)


def test_iae_of_exponential():
    assert m.iae(TE, EE) == pytest.approx(1.0 / A, rel=1e-6)


def test_itae_of_exponential():
    assert m.itae(TE, EE) == pytest.approx(1.0 / A ** 2, rel=1e-6)


def test_iae_itae_exact_for_piecewise_linear_error_with_sign_change():
    # e goes linearly from 1 to -2 on [0, 3] with only two samples; zero at t = 1.
    # IAE  = 1/2 + 2 = 2.5
    # ITAE = int_0^1 t (1 - t) dt + int_1^3 t (t - 1) dt = 1/6 + 14/3 = 29/6
    assert m.iae([0.0, 3.0], [1.0, -2.0]) == pytest.approx(2.5, rel=1e-14)
    assert m.itae([0.0, 3.0], [1.0, -2.0]) == pytest.approx(29.0 / 6.0, rel=1e-14)


def test_itae_exact_for_ramp_on_coarse_grid():
    # e = t on [0, 4] sampled at 3 points: int t * t dt = 64/3 (trapezoid would give 24)
    assert m.itae([0.0, 1.0, 4.0], [0.0, 1.0, 4.0]) == pytest.approx(64.0 / 3.0, rel=1e-14)


def test_iae_triangle_wave_is_exact():
    # piecewise-linear e with peaks +-4/pi at pi/2, 3pi/2 and zeros at 0, pi, 2pi,
    # sampled at peaks only plus ends (zero crossing at pi lies between samples): IAE = 4
    h = 4.0 / math.pi
    t = [0.0, math.pi / 2, 3 * math.pi / 2, 2 * math.pi]
    e = [0.0, h, -h, 0.0]
    assert m.iae(t, e) == pytest.approx(4.0, rel=1e-14)


def test_iae_of_sine_over_full_period():
    # grid containing the zero crossings 0, pi, 2 pi: per hump the trapezoid rule gives
    # 2 + h^2/12 (f'(pi) - f'(0)) + O(h^4) = 2 - h^2/6 (Euler-Maclaurin), so 4 - h^2/3
    n = 1000
    h = math.pi / n
    t = np.linspace(0.0, 2 * math.pi, 2 * n + 1)
    assert m.iae(t, np.sin(t)) == pytest.approx(4.0 - h * h / 3.0, abs=1e-11)
    # grid not containing pi: crossings interpolated, error still O(h^2) with
    # h <= 1.5 * pi/1000: |error| <= h_max^2 / 3 ~ 7.4e-6
    t = nonuniform_grid(0.0, 2 * math.pi, 1999, seed=3)
    assert not np.any(np.isclose(t, math.pi, atol=1e-9, rtol=0))
    assert m.iae(t, np.sin(t)) == pytest.approx(4.0, abs=1e-5)


def test_itae_of_constant_is_c_T2_over_2():
    c, T = 0.7, 3.0
    t = nonuniform_grid(0.0, T, 50, seed=11)
    assert m.itae(t, np.full(t.size, c)) == pytest.approx(c * T ** 2 / 2.0, rel=1e-13)
    # weight starts at the window start: over [1, 3], c (3 - 1)^2 / 2
    assert m.itae(t, np.full(t.size, c), t_from=1.0) == pytest.approx(c * 2.0 ** 2 / 2.0, rel=1e-13)


# ------------------------------------------------------------- RMS and peak
def test_rms_of_sine_over_whole_periods():
    amp = 3.0
    t = np.linspace(0.0, 4 * math.pi, 1001)          # trapezoid is exact for periodic trig
    assert m.rms(t, amp * np.sin(t)) == pytest.approx(amp / math.sqrt(2.0), rel=1e-12)


def test_rms_nonuniform_grid_matches_uniform():
    amp = 3.0
    tu = np.linspace(0.0, 4 * math.pi, 4001)
    tn = nonuniform_grid(0.0, 4 * math.pi, 4001, seed=5)
    ru, rn = m.rms(tu, amp * np.sin(tu)), m.rms(tn, amp * np.sin(tn))
    # trapezoid error of sin^2 with h <= 1.5 * pi/1000: < 1e-5 relative
    assert rn == pytest.approx(amp / math.sqrt(2.0), rel=1e-5)
    assert rn == pytest.approx(ru, rel=1e-5)
    # an unweighted sample RMS would be off by ~1e-4 here and by 7 % on this grid
    # (dense near t = 0); the time-weighted one is not:
    tw = 4 * math.pi * np.linspace(0, 1, 4001) ** 2
    assert m.rms(tw, amp * np.sin(tw)) == pytest.approx(amp / math.sqrt(2.0), rel=1e-4)


def test_rms_and_peak_over_window():
    # x = 5 on [0, 1), 1 on [1, 3] with a linear ramp between samples 0.999 and 1.0
    t = np.linspace(0.0, 3.0, 3001)
    x = np.where(t < 1.0, 5.0, 1.0)
    assert m.rms(t, x, t_from=1.5, t_to=3.0) == pytest.approx(1.0, rel=1e-14)
    assert m.peak(t, x, t_from=1.5) == 1.0
    assert m.peak(t, -x) == 5.0
    # window edge between samples: interpolated value, x(0.9995) = 3
    assert m.peak(t, x, t_from=0.9995, t_to=2.0) == pytest.approx(3.0, rel=1e-9)


def test_ise_equals_rms_squared_times_length():
    t = nonuniform_grid(0.0, 2.0, 300, seed=2)
    e = np.cos(3 * t) + 0.2
    assert m.ise(t, e, 0.5, 1.5) == pytest.approx(m.rms(t, e, 0.5, 1.5) ** 2 * 1.0, rel=1e-12)


def test_stabilisation_wrappers():
    t = np.linspace(0.0, 2 * math.pi, 2001)
    e = 1e-3 * np.sin(t)                       # e.g. inertial rate error, rad/s
    assert m.stab_rms(t, e) == pytest.approx(1e-3 / math.sqrt(2.0), rel=1e-12)
    assert m.stab_peak(t, e) == pytest.approx(1e-3, rel=1e-6)   # sample at pi/2 is on the grid


# -------------------------------------------------------- registry, compute
def test_registry_names_and_units():
    expected = {"overshoot": "%", "rise_time": "s", "settling_time": "s", "steady_state_error": "[y]",
                "peak": "[y]", "rms": "[y]", "ise": "[y]^2 s", "iae": "[y] s", "itae": "[y] s^2",
                "stab_rms": "[y]", "stab_peak": "[y]", "drift": "[y]/s", "jitter_rms": "[y]",
                "jitter_peak": "[y]", "first_time": "s", "drops": "1"}
    assert {k: v[1] for k, v in m.METRICS.items()} == expected


def test_compute_dispatches_by_name():
    assert m.compute("rise_time", T1, Y1, r=1.0) == pytest.approx(TAU * math.log(9.0), abs=1e-6)
    assert m.compute("iae", TE, EE) == pytest.approx(1.0 / A, rel=1e-6)


def test_describe_lists_every_metric_with_unit_and_keywords():
    text = m.describe()
    lines = text.splitlines()
    assert len(lines) == len(m.METRICS)
    for line, (name, (_, unit, _)) in zip(lines, m.METRICS.items()):
        assert line.startswith(name) and unit in line
    assert "band=0.02" in text and "t_from=None" in text


# ----------------------------------------------------------- error handling
def test_unknown_metric():
    with pytest.raises(MetricError, match="unknown metric 'overshot'"):
        m.compute("overshot", T1, Y1, r=1.0)


def test_mismatched_lengths_name_the_argument():
    with pytest.raises(MetricError, match=r"metric 'rms': argument 'y' has 3 samples but 't' has 4"):
        m.compute("rms", [0, 1, 2, 3], [1, 2, 3])


def test_decreasing_time_names_the_argument():
    with pytest.raises(MetricError, match=r"argument 't' must be strictly increasing: t\[2\]"):
        m.compute("iae", [0.0, 1.0, 0.5], [1.0, 2.0, 3.0])


@pytest.mark.parametrize("which", ["t", "y"])
def test_nan_names_the_argument(which):
    t, y = np.array([0.0, 1.0, 2.0]), np.array([1.0, 2.0, 3.0])
    (t if which == "t" else y)[1] = np.nan
    with pytest.raises(MetricError, match=rf"argument '{which}' contains NaN at index 1"):
        m.compute("peak", t, y)


def test_unknown_and_missing_keywords():
    with pytest.raises(MetricError, match=r"metric 'overshoot': unknown argument 'bnad'"):
        m.compute("overshoot", T1, Y1, r=1.0, bnad=0.05)
    with pytest.raises(MetricError, match=r"metric 'settling_time': missing required argument 'r'"):
        m.compute("settling_time", T1, Y1)


def test_bad_scalar_arguments():
    with pytest.raises(MetricError, match="'band'"):
        m.compute("settling_time", T1, Y1, r=1.0, band=-0.02)
    with pytest.raises(MetricError, match="step size is zero"):
        m.overshoot(T1, Y1, r=0.0)                 # y0 = y(0) = 0
    with pytest.raises(MetricError, match="'t_to'"):
        m.rms(T1, Y1, t_from=2.0, t_to=1.0)
    with pytest.raises(MetricError, match="'t_from'"):
        m.rms(T1, Y1, t_from=-1.0)


def test_metric_error_is_project_error_and_value_error():
    with pytest.raises(GimbalCosimError):
        m.compute("nope", T1, Y1)
    with pytest.raises(ValueError):
        m.compute("nope", T1, Y1)


# ------------------------------------------------------------ drift and jitter
def test_drift_and_jitter_of_a_ramp_plus_sine_by_hand():
    """x = 3 + 0.5 t + A sin(w t) on [0, T] with whole periods. The least-squares line of
    the sine alone has slope c = 12/T^3 int (t - T/2) sin(w t) dt = -12/(w T^2) and passes
    through 0 at T/2 (the sine has zero mean), so the drift is 0.5 + A c and the residual
    power is A^2/2 - c^2 T^2/12 (the line takes c^2 T^2/12 of it)."""
    A, w, T = 0.2, 2 * math.pi * 2.0, 10.0
    t = np.linspace(0.0, T, 100001)
    x = 3.0 + 0.5 * t + A * np.sin(w * t)
    c = -12.0 / (w * T * T) * A
    assert abs(m.drift(t, x) - (0.5 + c)) < 1e-8
    assert abs(m.jitter_rms(t, x) - math.sqrt(A * A / 2 - c * c * T * T / 12)) < 1e-7
    # the peak of the residual: the sine's peak A shifted by at most |c| T / 2 from the line
    assert A - 1e-6 < m.jitter_peak(t, x) < A + abs(c) * T / 2 + 1e-6


def test_drift_of_a_pure_line_on_a_non_uniform_grid_is_exact():
    t = np.array([0.0, 0.1, 0.15, 0.7, 1.0, 2.5])
    assert abs(m.drift(t, 4.0 - 2.0 * t) + 2.0) < 1e-13
    assert m.jitter_rms(t, 4.0 - 2.0 * t) < 1e-13
    # over a window the edges are interpolated: still the same line
    assert abs(m.drift(t, 4.0 - 2.0 * t, t_from=0.12, t_to=2.0) + 2.0) < 1e-13


def test_first_time_and_drops_on_a_flag():
    t = np.arange(10) * 0.02
    flag = np.array([0, 0, 0, 1, 1, 0, 1, 1, 0, 1], float)
    assert m.first_time(t, flag, level=1) == pytest.approx(0.06)
    assert m.first_time(t, flag, level=1, t_from=0.09) == pytest.approx(0.12)
    assert m.first_time(t, flag, level=2) == math.inf
    assert m.drops(t, flag, level=1) == 2.0
    assert m.drops(t, flag, level=1, t_from=0.1) == 1.0   # samples from 0.1 s: 0 1 1 0 1
