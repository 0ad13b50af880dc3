"""Pointing geometry (gimbal_tracker.geometry).

Expected values: the plant's own rotation (gimbal_plant.kinematics.inner_attitude)
must put the boresight on the target at the computed angles, and hand cases
for the pointing error.
"""
import math

import numpy as np
import pytest

from gimbal_plant.kinematics import inner_attitude
from gimbal_cosim.results.derived import angle_between as pointing_error  # the pointing-error metric
from gimbal_tracker.geometry import (GeometryError, base_components,
                                     pointing_references, unwrap_near)

TWO_PI = 2.0 * math.pi


def boresight(yaw, pitch, roll, eta, eps):
    r = inner_attitude(yaw, pitch, roll, eta, eps)
    return np.array([r[0][0], r[1][0], r[2][0]])


def test_references_point_the_boresight_at_the_target():
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(2000):
        yaw, pitch, roll = rng.uniform(-math.pi, math.pi), rng.uniform(-1.2, 1.2), rng.uniform(-math.pi, math.pi)
        p = rng.normal(size=3) * rng.choice([1.0, 5000.0])
        eta_now = rng.uniform(-20.0, 20.0)
        eta, eps = pointing_references(p, yaw, pitch, roll, eta_now)
        b = boresight(yaw, pitch, roll, eta, eps)
        u = p / np.linalg.norm(p)
        assert b @ u > 0.0                                  # along, not against
        worst = max(worst, np.linalg.norm(np.cross(b, u)))
        assert abs(eta - eta_now) <= math.pi + 1e-12       # nearest branch
        assert -math.pi / 2 <= eps <= math.pi / 2
    assert worst <= 1e-12


def test_level_base_angles_are_azimuth_and_elevation():
    # the thesis's start: 5000 m ahead, 2000 m to port, 1500 m up
    eta, eps = pointing_references((5000.0, -2000.0, -1500.0), 0.0, 0.0, 0.0)
    assert eta == pytest.approx(math.atan2(-2000.0, 5000.0), abs=1e-15)
    assert eps == pytest.approx(math.atan2(1500.0, math.hypot(5000.0, 2000.0)), abs=1e-15)
    assert math.degrees(eta) == pytest.approx(-21.80, abs=0.005)
    assert math.degrees(eps) == pytest.approx(15.56, abs=0.005)
    # positive eps raises the boresight
    assert pointing_references((1.0, 0.0, -1.0), 0.0, 0.0, 0.0) == pytest.approx((0.0, math.pi / 4))


def test_base_motion_is_compensated():
    """A yawed base: the gimbal turns back by the yaw; a rolled base with the
    target straight ahead needs no angles."""
    eta, eps = pointing_references((1.0, 0.0, 0.0), 0.3, 0.0, 0.0)
    assert (eta, eps) == pytest.approx((-0.3, 0.0), abs=1e-15)
    eta, eps = pointing_references((1.0, 0.0, 0.0), 0.0, 0.0, 0.4)
    assert (eta, eps) == pytest.approx((0.0, 0.0), abs=1e-15)
    eta, eps = pointing_references((1.0, 0.0, 0.0), 0.0, 0.2, 0.0)   # bow up: look down relative
    assert (eta, eps) == pytest.approx((0.0, -0.2), abs=1e-15)
    d = base_components((0.0, 0.0, 1.0), 0.0, 0.2, 0.0)             # earth down in base axes
    assert d == pytest.approx((-math.sin(0.2), 0.0, math.cos(0.2)), abs=1e-15)


def test_unwrapping_follows_the_continuous_eta():
    p = (-1.0, -1e-3, 0.0)          # just past the port side of straight astern
    base = math.atan2(-1e-3, -1.0)  # about -pi
    for eta_now, n in ((0.0, 0), (-3.0, 0), (3.0, 1), (TWO_PI + 3.0, 2), (-TWO_PI, -1),
                       (5 * TWO_PI - 3.0, 5), (5 * TWO_PI + 0.1, 6)):
        eta, _ = pointing_references(p, 0.0, 0.0, 0.0, eta_now)
        assert eta == pytest.approx(base + n * TWO_PI, abs=1e-12), eta_now
        assert abs(eta - eta_now) <= math.pi
    assert unwrap_near(0.1, 100.0) == pytest.approx(0.1 + 16 * TWO_PI, abs=1e-12)
    # along base z any eta works: keep the current one
    assert pointing_references((0.0, 0.0, -7.0), 0.0, 0.0, 0.0, 12.3) == (12.3, math.pi / 2)
    with pytest.raises(GeometryError):
        pointing_references((0.0, 0.0, 0.0), 0.1, 0.2, 0.3)
    with pytest.raises(GeometryError):
        pointing_references((math.nan, 0.0, 1.0), 0.0, 0.0, 0.0)


def test_pointing_error_hand_cases():
    assert pointing_error((1.0, 0.0, 0.0), (0.0, 3.0, 0.0)) == math.pi / 2
    assert pointing_error((1.0, 0.0, 0.0), (5.0, 0.0, 0.0)) == 0.0
    assert pointing_error((1.0, 0.0, 0.0), (-2.0, 0.0, 0.0)) == math.pi
    assert pointing_error((1.0, 1.0, 0.0), (1.0, 0.0, 0.0)) == pytest.approx(math.pi / 4, abs=1e-16)
    # tiny angles: acos of the normalised dot product returns 0 here
    for theta in (1e-6, 1e-9, 1e-12, 1e-15):
        b = (5000.0, 5000.0 * theta, 0.0)
        want = math.atan(theta)
        got = pointing_error((1.0, 0.0, 0.0), b)
        assert abs(got - want) <= 1e-15 * want, theta
    cos = np.dot((1.0, 0.0, 0.0), (1.0, 1e-9, 0.0)) / np.linalg.norm((1.0, 1e-9, 0.0))
    assert math.acos(min(cos, 1.0)) == 0.0                  # what the atan2 form avoids
    # near pi as well
    assert pointing_error((1.0, 0.0, 0.0), (-1.0, 1e-10, 0.0)) == pytest.approx(math.pi - 1e-10, abs=1e-16)


def test_pointing_error_is_vectorised_over_series():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(500, 3)), rng.normal(size=(500, 3)) * 1e3
    got = pointing_error(a, b)
    assert got.shape == (500,)
    one_by_one = [pointing_error(x, y) for x, y in zip(a, b)]
    np.testing.assert_array_equal(got, one_by_one)
    # against an independent formula where it is well conditioned
    cos = np.sum(a * b, axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    ok = np.abs(cos) < 0.9
    np.testing.assert_allclose(got[ok], np.arccos(cos[ok]), rtol=1e-13, atol=0)
    # broadcasting one target direction over a series of lines of sight
    assert pointing_error(a, (1.0, 0.0, 0.0)).shape == (500,)
    # small rotations of a generic vector: absolute accuracy of a few ulps
    axis = np.cross(a, rng.normal(size=(500, 3)))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    theta = 10.0 ** rng.uniform(-12, -3, size=500)
    rotated = (a * np.cos(theta)[:, None] + np.cross(axis, a) * np.sin(theta)[:, None]
               + axis * np.sum(axis * a, axis=1, keepdims=True) * (1 - np.cos(theta))[:, None])
    np.testing.assert_allclose(pointing_error(a, rotated), theta, rtol=1e-9, atol=1e-15)
