"""Synthetic camera view: horizon geometry, levels, target placement and size,
seeded reproducibility, noise statistics (the video's annotations: test_video.py).

Geometric expectations are closed forms from the pinhole model (f = 400
(sqrt 2 + 1) px, principal point (539.5, 399.5)) and the aircraft's published
dimensions; statistical limits are argued from the sample sizes.
"""
import math

import numpy as np
import pytest

from gimbal_common.errors import ParameterError
from gimbal_plant.kinematics import inner_attitude
from gimbal_tracker.camera import Camera
from gimbal_tracker.render import SKY_STEP, horizon_line, render
from gimbal_tracker.scene import Scene

CAM = Camera()
F = 400.0 * (math.sqrt(2.0) + 1.0)
CX, CY = 539.5, 399.5
SKY, GROUND = 200.0, 100.0
# Flat sky, no clutter, no noise: every pixel value is a known mixture.
PLAIN = Scene(noise_sigma=0.0, n_clouds=0, n_buildings=0, sky_horizon=SKY, sky_top=SKY, ground=GROUND)


def attitude(yaw=0.0, pitch=0.0, roll=0.0, eta=0.0, eps=0.0):
    return np.array(inner_attitude(yaw, pitch, roll, eta, eps))


def horizon_rows(frame):
    """Per column, the horizon row implied by the ground fraction of its pixels.

    With pixel rows covering [r - 1/2, r + 1/2), a column whose top k + f
    pixels are sky has its horizon at row -1/2 + (k + f).
    """
    ground_fraction = (SKY - frame.astype(float)) / (SKY - GROUND)
    return -0.5 + (1.0 - ground_fraction).sum(axis=0)


# ----------------------------------------------------------------- horizon
@pytest.mark.parametrize("eps", [0.1, -0.05, 0.2001])
def test_horizon_row_for_a_tilted_camera(eps):
    """Camera pitched up by eps, level base: horizon at row cy + f tan(eps) in every column."""
    frame = render(PLAIN, CAM, attitude(eps=eps), None, None, 0)
    expected = CY + F * math.tan(eps)
    # each pixel is rounded to a whole grey level: 0.005 px per pixel, two mixed pixels
    assert np.max(np.abs(horizon_rows(frame) - expected)) < 0.02
    row = int(math.floor(expected))
    assert np.all(frame[:row - 1] == SKY) and np.all(frame[row + 2:] == GROUND)


def test_base_roll_tilts_the_horizon_by_the_roll_angle():
    """Roll phi, level boresight: the horizon passes the principal point with slope -tan(phi)."""
    phi = 0.2
    frame = render(PLAIN, CAM, attitude(roll=phi), None, None, 0)
    rows = horizon_rows(frame)
    u = np.arange(CAM.width)
    expected = CY - math.tan(phi) * (u - CX)
    inside = (expected > 1.0) & (expected < CAM.height - 2.0)
    assert np.max(np.abs(rows - expected)[inside]) < 0.02
    slope = np.polyfit(u[inside], rows[inside], 1)[0]
    assert math.atan(-slope) == pytest.approx(phi, abs=1e-4)


@pytest.mark.parametrize("roll", [1.2, -1.35])
def test_steep_horizon_is_placed_along_rows(roll):
    """Past 45 deg of roll the horizon is steep; each row's ground fraction places it."""
    r = attitude(roll=roll, eps=0.05)
    frame = render(PLAIN, CAM, r, None, None, 0).astype(float)
    # hand-derived line: earth z of the ray through (u, v) is R20 f + R21 (u - cx) + R22 (v - cy)
    v = np.arange(CAM.height)
    u_star = CX - (r[2, 0] * F + r[2, 2] * (v - CY)) / r[2, 1]
    ground_fraction = (SKY - frame) / (SKY - GROUND)
    if r[2, 1] > 0:   # ground to the right
        est = CAM.width - 0.5 - ground_fraction.sum(axis=1)
    else:
        est = -0.5 + ground_fraction.sum(axis=1)
    inside = (u_star > 1.0) & (u_star < CAM.width - 2.0)
    assert inside.sum() > 200
    assert np.max(np.abs(est - u_star)[inside]) < 0.02


def test_horizon_line_matches_earth_z_of_rays():
    rng = np.random.default_rng(3)
    r = attitude(0.3, 0.1, -0.2, 0.5, 0.25)
    a, b, c = horizon_line(CAM, r)
    assert math.hypot(a, b) == pytest.approx(1.0)
    u, v = rng.uniform(0, 1079, 50), rng.uniform(0, 799, 50)
    z = CAM.pixel_to_earth(r, u, v)[:, 2]
    assert np.all(np.sign(a * u + b * v + c) == np.sign(z))   # ground (z > 0) on the + side
    assert horizon_line(CAM, attitude(eps=math.pi / 2)) is None


# ------------------------------------------------------------------- levels
def test_sky_gradient_and_ground_levels_away_from_the_horizon():
    """Sky level at elevation e above the horizon: linear from sky_horizon to sky_top over
    sky_gradient_deg, drawn in bands of SKY_STEP levels; the ground is flat."""
    scene = Scene(noise_sigma=0.0, n_clouds=0, n_buildings=0, sky_horizon=215.0, sky_top=185.0,
                  sky_gradient_deg=40.0, ground=105.0)
    frame = render(scene, CAM, attitude(), None, None, 0).astype(float)   # horizon on row 399.5
    for e_deg in (5.0, 12.0, 20.0):
        row = int(round(CY - F * math.tan(math.radians(e_deg))))
        e = math.degrees(math.atan((CY - row) / F))
        expected = 215.0 + (185.0 - 215.0) * e / 40.0
        assert np.all(np.abs(frame[row, 100:1000] - expected) <= SKY_STEP / 2 + 0.5)
    assert np.all(frame[420:] == 105.0)
    # above sky_gradient_deg the sky is sky_top: point 30 deg up, top rows at 42 deg
    frame = render(scene, CAM, attitude(eps=math.radians(30.0)), None, None, 0)
    assert np.all(frame[:5] == 185)


def test_buildings_stay_below_and_clouds_above_the_horizon():
    scene = Scene(seed=4, noise_sigma=0.0, n_clouds=0, n_buildings=60, sky_horizon=SKY, sky_top=SKY,
                  ground=GROUND, clutter_azimuth_deg=(-20.0, 20.0))
    frame = render(scene, CAM, attitude(eps=0.1), None, None, 0)
    h = CY + F * math.tan(0.1)
    assert np.all(frame[:int(h) - 1] == SKY)          # nothing on the sky side
    assert np.count_nonzero(frame[int(h) + 2:] != GROUND) > 200   # the buildings are there
    scene = Scene(seed=4, noise_sigma=0.0, n_clouds=40, n_buildings=0, sky_horizon=SKY, sky_top=SKY,
                  ground=GROUND, clutter_azimuth_deg=(-20.0, 20.0), cloud_elevation_deg=(0.5, 20.0))
    frame = render(scene, CAM, attitude(eps=0.1), None, None, 0)
    assert np.all(frame[int(h) + 2:] == GROUND)       # clouds end at the horizon
    assert np.count_nonzero(frame[:int(h) - 1] > SKY) > 1000


# ------------------------------------------------------------------- target
def dark_mass(frame, background):
    """Target image as (background - frame) >= 0, and its centroid (px)."""
    w = background.astype(float) - frame.astype(float)
    rows, cols = np.indices(w.shape)
    return w, (w * cols).sum() / w.sum(), (w * rows).sum() / w.sum()


def test_target_is_drawn_where_earth_to_pixel_puts_it():
    """5 km away under base motion: the image centroid is the projected position.

    The model's reference point lies within 0.65 m of the silhouette's
    centroid in side, top and front views (render.AIRCRAFT_PARTS); at 5 km
    that is 0.65 f / 5000 = 0.13 px, so 0.15 px bounds the difference.
    """
    rng = np.random.default_rng(11)
    for _ in range(10):
        r = attitude(rng.normal(0, 0.1), rng.normal(0, 0.05), rng.normal(0, 0.1),
                     rng.uniform(-1, 1), rng.uniform(0.1, 0.4))
        u0, v0 = rng.uniform(100, 980), rng.uniform(50, 300)
        pos = 5000.0 * CAM.pixel_to_earth(r, u0, v0)
        vel = np.array([rng.normal(0, 40), rng.normal(0, 40), rng.normal(0, 3)])
        background = render(PLAIN, CAM, r, None, None, 0)
        frame = render(PLAIN, CAM, r, pos, vel, 0)
        _, u, v = dark_mass(frame, background)
        assert math.hypot(u - u0, v - v0) < 0.15


def test_target_size_is_the_published_span_and_length():
    """300 m overhead, camera looking straight up: span 11.0 m along u, length 8.3 m along v.

    Looking up with eta = 0, image right is east and image down north, so a
    northbound aircraft shows its wings across and its fuselage along the
    columns: 11.0 f / 300 = 35.4 px and 8.3 f / 300 = 26.7 px (parts lie
    within a metre of 300 m: 0.3 %). Counted as columns (rows) whose darkest
    pixel is over half covered: within 1 px (half a pixel at each end).
    """
    r = attitude(eps=math.pi / 2 - 1e-9)
    scene = Scene(noise_sigma=0.0, n_clouds=0, n_buildings=0, target_psf_px=0.0, sky_top=215.0)
    background = render(scene, CAM, r, None, None, 0)
    frame = render(scene, CAM, r, np.array([0.0, 0.0, -300.0]), np.array([50.0, 0.0, 0.0]), 0)
    w, _, _ = dark_mass(frame, background)
    covered = w / (215.0 - scene.target_intensity) > 0.5
    span_px = np.count_nonzero(covered.any(axis=0))
    length_px = np.count_nonzero(covered.any(axis=1))
    assert span_px == pytest.approx(11.0 * F / 300.0, abs=1.0)
    assert length_px == pytest.approx(8.3 * F / 300.0, abs=1.0)


def test_target_behind_the_camera_or_off_the_image_is_not_drawn():
    r = attitude(eta=0.5, eps=0.2)
    background = render(PLAIN, CAM, r, None, None, 0)
    behind = -5000.0 * r[:, 0]
    off = 5000.0 * CAM.pixel_to_earth(r, -40.0, 400.0)
    for pos in (behind, off):
        assert np.array_equal(render(PLAIN, CAM, r, pos, [0.0, 50.0, 0.0], 0), background)


# --------------------------------------------------------- reproducibility
def test_same_inputs_and_seed_give_the_same_frame():
    r = attitude(0.02, -0.01, 0.05, 0.38, 0.29)
    pos, vel = 5000.0 * attitude(eta=0.38, eps=0.29)[:, 0], np.array([0.0, 50.0, 0.0])
    a = render(Scene(seed=7), CAM, r, pos, vel, 12)
    buf = np.zeros(CAM.shape, np.uint8)
    b = render(Scene(seed=7), CAM, r, pos, vel, 12, out=buf)
    assert b is buf and np.array_equal(a, b)
    other_seed = render(Scene(seed=8), CAM, r, pos, vel, 12)
    other_frame = render(Scene(seed=7), CAM, r, pos, vel, 13)
    assert np.count_nonzero(a != other_seed) > 0.5 * a.size        # new noise (and clutter)
    assert np.count_nonzero(a != other_frame) > 0.5 * a.size       # fresh noise each frame
    quiet = Scene(seed=7, noise_sigma=0.0)
    assert np.array_equal(render(quiet, CAM, r, pos, vel, 12), render(quiet, CAM, r, pos, vel, 13))


def test_noise_statistics_on_a_flat_sky():
    """sigma within 2 % (standard error of a 700k-pixel std: 0.1 %), mean within 0.02 levels,
    no correlation between neighbours or between frames (|r| < 0.01, s.e. 0.0012)."""
    scene = Scene(seed=3, noise_sigma=3.0, n_clouds=0, n_buildings=0, sky_horizon=SKY, sky_top=SKY)
    r = attitude(eps=0.5)             # horizon 28.6 deg below the boresight, off the image: all sky
    f0 = render(scene, CAM, r, None, None, 0).astype(float) - SKY
    f1 = render(scene, CAM, r, None, None, 1).astype(float) - SKY
    assert f0.std() == pytest.approx(3.0, rel=0.02)
    assert abs(f0.mean()) < 0.02
    assert abs(np.corrcoef(f0[:, 1:].ravel(), f0[:, :-1].ravel())[0, 1]) < 0.01
    assert abs(np.corrcoef(f0[1:].ravel(), f0[:-1].ravel())[0, 1]) < 0.01
    assert abs(np.corrcoef(f0.ravel(), f1.ravel())[0, 1]) < 0.01
    # Gaussian tails: deviates drawn with sigma_d = sqrt(9 - 1/12) and rounded, so
    # |n| >= 9 when |x| >= 8.5: P = erfc(8.5 / (sigma_d sqrt 2)) = 0.44 % (s.e. 2 %)
    sigma_d = math.sqrt(9.0 - 1.0 / 12.0)
    assert np.mean(np.abs(f0) >= 9) == pytest.approx(math.erfc(8.5 / (sigma_d * math.sqrt(2))), rel=0.08)


def test_noise_statistics_when_the_scene_has_dark_levels():
    """A level below 4 sigma rules out the one-pass noise; the two-pass noise has the same law."""
    scene = Scene(seed=3, noise_sigma=3.0, n_clouds=0, n_buildings=0, sky_horizon=SKY, sky_top=SKY,
                  target_intensity=5.0)
    f0 = render(scene, CAM, attitude(eps=0.5), None, None, 0).astype(float) - SKY
    assert f0.std() == pytest.approx(3.0, rel=0.02)
    assert abs(f0.mean()) < 0.02


# --------------------------------------------------------------- validation
def test_invalid_scene_reports_every_field():
    with pytest.raises(ParameterError) as info:
        Scene(noise_sigma=-1.0, building_height_m=(5.0, 40.0), sky_top=300.0, n_clouds=-2)
    names = {name for name, _ in info.value.problems}
    assert names == {"noise_sigma", "building_height_m", "sky_top", "n_clouds"}


def test_render_rejects_a_wrong_buffer_and_frame_index():
    with pytest.raises(ParameterError, match="out"):
        render(PLAIN, CAM, np.eye(3), None, None, 0, out=np.zeros((10, 10), np.uint8))
    with pytest.raises(ParameterError, match="frame_index"):
        render(PLAIN, CAM, np.eye(3), None, None, -1)
