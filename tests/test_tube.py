"""Tube comparison against hand-worked cases."""
import math

import numpy as np
import pytest

from gimbal_cosim.results.tube import TubeError, TubeResult, compare
from gimbal_common.errors import GimbalCosimError


def grid(t0, t1, n, seed):
    """Non-uniform strictly increasing grid (seeded)."""
    d = np.random.default_rng(seed).uniform(0.5, 1.5, n - 1)
    return t0 + (t1 - t0) * np.concatenate(([0.0], np.cumsum(d) / d.sum()))


T = np.linspace(0.0, 10.0, 10001)          # h = 1 ms


def test_identical_signals_pass_with_zero_tolerance():
    y = np.sin(T) + 0.3 * np.cos(7 * T)
    res = compare(T, y, T, y)
    assert isinstance(res, TubeResult)
    assert res.passed and res.n_violations == 0 and res.first_violation_time is None
    assert res.max_excess == 0.0
    np.testing.assert_array_equal(res.lower, y)
    np.testing.assert_array_equal(res.upper, y)


def test_time_shift_within_time_tol_passes_and_beyond_fails():
    d = 0.05
    t_ref = np.linspace(-1.0, 11.0, 12001)     # covers t - d for every result time
    y_ref, y = np.sin(t_ref), np.sin(T - d)
    # y(t) = y_ref(t - d) lies in the window; value_tol covers the reference's
    # linear-interpolation error h^2/8 = 1.25e-7 at its peaks
    assert compare(T, y, t_ref, y_ref, time_tol=0.06, value_tol=1e-6).passed
    res = compare(T, y, t_ref, y_ref, time_tol=0.02, value_tol=1e-6)
    assert not res.passed
    # where the sine is steepest (cos = 1) the gap is about sin(d) - sin(time_tol) ~ 0.03
    assert res.max_excess == pytest.approx(math.sin(d) - math.sin(0.02), rel=1e-2)


def test_delayed_step_needs_time_tolerance():
    # reference: step at 1.0 s on a 1 ms grid (ramp from 0.999 to 1.0);
    # result: step delayed to the first sample >= 1.05 s on a different grid
    t_ref = np.linspace(0.0, 2.0, 2001)
    y_ref = (t_ref >= 1.0).astype(float)
    t = np.linspace(0.0, 2.0, 777)
    y = (t >= 1.05).astype(float)
    delay = t[np.argmax(t >= 1.05)] - 1.0            # 0.0515 s
    assert compare(t, y, t_ref, y_ref, time_tol=delay + 1e-3, value_tol=1e-3).passed
    res = compare(t, y, t_ref, y_ref, time_tol=0.03, value_tol=1e-3)
    assert not res.passed
    # result is still 0 where the window [t - 0.03, t + 0.03] is all after the step:
    # first such result sample is the first t > 1.03; the excess there is 1 - value_tol
    assert res.first_violation_time == pytest.approx(t[np.argmax(t > 1.03)], abs=0)
    assert res.max_excess == pytest.approx(1.0 - 1e-3, rel=1e-12)
    expected_n = np.count_nonzero((t > 1.03) & (t < 1.05))
    assert res.n_violations == expected_n


def test_constant_offset_excess_is_offset_minus_value_tol():
    y_ref = np.full(T.size, 2.0)
    res = compare(T, y_ref + 0.3, T, y_ref, time_tol=0.1, value_tol=0.1)
    assert not res.passed
    assert res.n_violations == T.size
    assert res.first_violation_time == 0.0
    assert res.max_excess == pytest.approx(0.3 - 0.1, rel=1e-12)
    assert compare(T, y_ref + 0.3, T, y_ref, value_tol=0.31).passed


def test_offset_on_a_ramp_is_reduced_by_slope_times_time_tol():
    # y_ref = 2 t; upper(t) = 2 (t + 0.05) + 0.1 = 2 t + 0.2 inside the span's interior,
    # so an offset of 0.3 exceeds by 0.1; near t = 10 the window is clipped, excess grows to 0.2
    y_ref = 2.0 * T
    res = compare(T, y_ref + 0.3, T, y_ref, time_tol=0.05, value_tol=0.1)
    inner = (T >= 0.0) & (T <= 9.95)
    excess = (y_ref + 0.3) - res.upper
    np.testing.assert_allclose(excess[inner], 0.1, atol=1e-9)
    assert res.max_excess == pytest.approx(0.2, abs=1e-9)


def test_relative_tolerance():
    y_ref = np.full(T.size, 10.0)
    assert compare(T, np.full(T.size, 10.5), T, y_ref, rel_tol=0.06).passed
    res = compare(T, np.full(T.size, 10.5), T, y_ref, rel_tol=0.04)        # vtol = 0.4
    assert res.max_excess == pytest.approx(0.1, rel=1e-9)


def test_single_spike_is_reported_with_its_time():
    y_ref = np.zeros(T.size)
    y = np.zeros(T.size)
    k = 4321
    y[k] = -0.5
    res = compare(T, y, T, y_ref, time_tol=0.01, value_tol=0.1)
    assert not res.passed
    assert res.n_violations == 1
    assert res.first_violation_time == T[k]
    assert res.max_excess == pytest.approx(0.4, rel=1e-12)


def test_spike_in_reference_widens_tube_over_time_tol():
    # a reference spike of +1 at t = 5.0 s (ramps to 0 at 4.999 and 5.001 s): the tube is
    # the union of rectangles, so the upper bound is 1 wherever the window holds t = 5.0
    # (|t - 5| <= time_tol) and 0 once the window misses the ramps (|t - 5| >= time_tol + h)
    y_ref = np.zeros(T.size)
    y_ref[5000] = 1.0
    res = compare(T, np.zeros(T.size), T, y_ref, time_tol=0.02)
    near = np.abs(T - 5.0) <= 0.02 - 1e-9
    np.testing.assert_allclose(res.upper[near], 1.0)
    far = np.abs(T - 5.0) >= 0.021 + 1e-9
    np.testing.assert_allclose(res.upper[far], 0.0)
    assert res.passed


def test_nonuniform_and_different_grids():
    t_ref = grid(0.0, 10.0, 5000, seed=1)
    t = grid(0.0, 10.0, 3333, seed=2)
    f = lambda s: np.sin(s) + 0.5 * np.sin(3 * s)      # noqa: E731
    # linear-interpolation error of the reference <= max|f''| h_max^2 / 8 ~ 5.5 * (3e-3)^2 / 8 ~ 6e-6
    assert compare(t, f(t), t_ref, f(t_ref), value_tol=1e-5).passed
    res = compare(t, f(t) + 0.01, t_ref, f(t_ref), value_tol=1e-5)
    assert not res.passed and res.first_violation_time == t[0]
    assert res.max_excess == pytest.approx(0.01 - 1e-5, abs=1e-5)


def test_only_samples_within_reference_span_are_compared():
    t_ref = np.linspace(1.0, 2.0, 101)
    t = np.linspace(0.0, 3.0, 301)
    y = np.where((t >= 1.0) & (t <= 2.0), 0.0, 99.0)     # far off outside the span
    res = compare(t, y, t_ref, np.zeros(t_ref.size))
    assert res.passed
    assert res.n_compared == 101
    assert np.all(np.isnan(res.lower[~res.compared])) and not np.any(np.isnan(res.lower[res.compared]))


@pytest.mark.parametrize("kwargs, name", [
    (dict(t=[0.0, 2.0, 1.0]), "'t'"),
    (dict(t_ref=[0.0, 1.0, 1.0]), "'t_ref'"),
    (dict(y=[0.0, np.nan, 1.0]), "'y'"),
    (dict(y_ref=[0.0, 1.0]), "'y_ref'"),
    (dict(time_tol=-0.1), "'time_tol'"),
    (dict(value_tol=-1e-3), "'value_tol'"),
    (dict(rel_tol=float("nan")), "'rel_tol'"),
    (dict(t=[5.0, 6.0, 7.0]), "no sample of 't'"),
])
def test_bad_inputs_raise_tube_error_naming_the_argument(kwargs, name):
    args = dict(t=[0.0, 1.0, 2.0], y=[0.0, 1.0, 2.0], t_ref=[0.0, 1.0, 2.0], y_ref=[0.0, 1.0, 2.0])
    args.update(kwargs)
    with pytest.raises(TubeError, match=name):
        compare(**args)


def test_tube_error_is_project_error_and_value_error():
    assert issubclass(TubeError, GimbalCosimError) and issubclass(TubeError, ValueError)
