"""Pinhole camera: closed-form pixels, round trips under base motion, validation.

Expected values are worked out by hand from the conventions (boresight
+x_I, image right +y_I, image down +z_I; 45 deg across the 800 px side;
pixel centres at integers), not taken from the code.
"""
import math

import numpy as np
import pytest

from gimbal_common.errors import ParameterError
from gimbal_plant.kinematics import inner_attitude
from gimbal_tracker.camera import Camera

CAM = Camera()
# tan(22.5 deg) = sqrt(2) - 1, so f = 400 / (sqrt(2) - 1) = 400 (sqrt(2) + 1).
F_HAND = 400.0 * (math.sqrt(2.0) + 1.0)
CX, CY = 539.5, 399.5


def attitude(yaw=0.0, pitch=0.0, roll=0.0, eta=0.0, eps=0.0):
    return np.array(inner_attitude(yaw, pitch, roll, eta, eps))


def test_intrinsics_by_hand():
    assert CAM.f == pytest.approx(F_HAND, rel=1e-14)
    assert (CAM.cx, CAM.cy) == (CX, CY)
    assert CAM.shape == (800, 1080)
    # The shorter side sets f whichever way round the sensor is.
    assert Camera(800, 1080).f == pytest.approx(F_HAND, rel=1e-14)
    assert Camera(1000, 1000, 90.0).f == pytest.approx(500.0, rel=1e-14)


def test_boresight_lands_on_principal_point():
    u, v, front = CAM.project([1.0, 0.0, 0.0])
    assert (float(u), float(v), bool(front)) == (CX, CY, True)
    u, v, _ = CAM.project([5000.0, 0.0, 0.0])      # any range along the boresight
    assert (float(u), float(v)) == (CX, CY)


def test_half_field_of_view_reaches_the_image_edges():
    a = math.radians(22.5)
    # +-22.5 deg in the x-z plane: the top and bottom edges of the sensor, v = cy -+ 400.
    _, v_down, _ = CAM.project([math.cos(a), 0.0, math.sin(a)])
    _, v_up, _ = CAM.project([math.cos(a), 0.0, -math.sin(a)])
    assert float(v_down) == pytest.approx(799.5, abs=1e-9)
    assert float(v_up) == pytest.approx(-0.5, abs=1e-9)
    # +22.5 deg about the camera z axis (towards +y): 400 px right of centre, same row.
    u, v, _ = CAM.project([math.cos(a), math.sin(a), 0.0])
    assert (float(u), float(v)) == (pytest.approx(939.5, abs=1e-9), pytest.approx(CY, abs=1e-12))
    # The right edge u = 1079.5 is 540 px out: tan(angle) = 540 / f = 1.35 (sqrt 2 - 1).
    b = math.atan(1.35 * (math.sqrt(2.0) - 1.0))
    u, _, _ = CAM.project([math.cos(b), math.sin(b), 0.0])
    assert float(u) == pytest.approx(1079.5, abs=1e-9)
    assert math.degrees(b) == pytest.approx(29.21, abs=0.01)


def test_behind_or_beside_the_camera_is_flagged():
    u, v, front = CAM.project(np.array([[-1.0, 0.1, 0.2], [0.0, 1.0, 0.0], [1e-9, 0.0, 0.0]]))
    assert front.tolist() == [False, False, True]
    assert np.isnan(u[:2]).all() and np.isnan(v[:2]).all()
    assert not CAM.in_image(u[0], v[0])


def test_pan_and_tilt_move_the_image_by_tan_of_the_offset():
    """eta pans right, eps tilts up: a direction delta off the boresight lands f tan(delta) away."""
    eta, eps, delta = 0.7, 0.3, 0.05
    r = attitude(eta=eta)
    u, v, _ = CAM.earth_to_pixel(r, [math.cos(eta + delta), math.sin(eta + delta), 0.0])
    assert float(u) == pytest.approx(CX + F_HAND * math.tan(delta), abs=1e-9)
    assert float(v) == pytest.approx(CY, abs=1e-9)
    # Elevation e seen from a camera pitched up by eps (earth z down): v = cy - f tan(e - eps).
    r = attitude(eps=eps)
    e = eps + delta
    u, v, _ = CAM.earth_to_pixel(r, 5000.0 * np.array([math.cos(e), 0.0, -math.sin(e)]))
    assert float(u) == pytest.approx(CX, abs=1e-9)
    assert float(v) == pytest.approx(CY - F_HAND * math.tan(delta), abs=1e-9)


def test_base_roll_tilts_the_view():
    """Starboard-down roll phi: a horizon point a to the right appears f tan(a) sin(phi) higher."""
    phi, a = 0.2, 0.3
    u, v, _ = CAM.earth_to_pixel(attitude(roll=phi), [math.cos(a), math.sin(a), 0.0])
    assert float(u) == pytest.approx(CX + F_HAND * math.tan(a) * math.cos(phi), abs=1e-9)
    assert float(v) == pytest.approx(CY - F_HAND * math.tan(a) * math.sin(phi), abs=1e-9)


def random_attitudes(rng, n):
    for _ in range(n):
        yield attitude(rng.uniform(-math.pi, math.pi), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                       rng.uniform(-math.pi, math.pi), rng.uniform(-0.35, 1.4))


def test_pixel_direction_pixel_round_trip_under_base_motion():
    rng = np.random.default_rng(20240611)
    for r in random_attitudes(rng, 50):
        u = rng.uniform(-0.5, 1079.5, 200)
        v = rng.uniform(-0.5, 799.5, 200)
        d = CAM.pixel_to_earth(r, u, v)
        assert np.allclose(np.linalg.norm(d, axis=-1), 1.0, atol=1e-14)
        u2, v2, front = CAM.earth_to_pixel(r, d * rng.uniform(10.0, 1e4, (200, 1)))
        assert front.all()
        assert np.max(np.abs(u2 - u)) < 1e-9 and np.max(np.abs(v2 - v)) < 1e-9


def test_direction_pixel_direction_round_trip_under_base_motion():
    rng = np.random.default_rng(7)
    for r in random_attitudes(rng, 50):
        d = rng.normal(size=(300, 3))
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
        u, v, front = CAM.earth_to_pixel(r, d)
        # in front exactly when the boresight (first column of R_eI) makes an acute angle
        assert np.array_equal(front, d @ r[:, 0] > 0.0)
        back = CAM.pixel_to_earth(r, u[front], v[front])
        assert np.max(np.abs(back - d[front])) < 1e-12


def test_unproject_broadcasts_and_normalises():
    d = CAM.unproject(CX, CY)
    assert d.shape == (3,) and np.allclose(d, [1.0, 0.0, 0.0])
    d = CAM.unproject(np.array([[CX + F_HAND]]), CY)     # 45 deg right
    assert d.shape == (1, 1, 3)
    assert np.allclose(d[0, 0], [math.sqrt(0.5), math.sqrt(0.5), 0.0])


def test_in_image_uses_pixel_edges():
    assert CAM.in_image(-0.5, -0.5) and CAM.in_image(1079.49, 799.49)
    assert not CAM.in_image(1079.5, 10.0) and not CAM.in_image(10.0, -0.51)


@pytest.mark.parametrize("kwargs, names", [
    ({"width": 0}, {"width"}),
    ({"height": -5, "fov_deg": 180.0}, {"height", "fov_deg"}),
    ({"width": 10.5}, {"width"}),
    ({"fov_deg": 0.0}, {"fov_deg"}),
    ({"fov_deg": "45"}, {"fov_deg"}),
    ({"height": True}, {"height"}),
])
def test_invalid_camera_reports_every_field(kwargs, names):
    with pytest.raises(ParameterError) as info:
        Camera(**kwargs)
    assert {name for name, _ in info.value.problems} == names
    assert isinstance(info.value, ValueError)
    for name in names:
        assert name in str(info.value)
