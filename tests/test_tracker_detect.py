"""Target detection on rendered frames: centroid bias and spread, sub-pixel
linearity, track gate logic, full-frame acquisition among clutter, false alarms.

Truth is the projection of the aircraft's reference point
(``Camera.earth_to_pixel``, checked in test_tracker_camera.py); limits are
argued from the target's size, its contrast and the noise in each docstring.
"""
import math

import numpy as np
import pytest

from gimbal_common.errors import ParameterError
from gimbal_plant.kinematics import inner_attitude
from gimbal_tracker.camera import Camera
from gimbal_tracker.detect import detect, gate_window, robust_sigma
from gimbal_tracker.render import render
from gimbal_tracker.scene import Scene

CAM = Camera()
BUSY = dict(n_clouds=30, n_buildings=80, clutter_azimuth_deg=(-40.0, 70.0), cloud_elevation_deg=(1.0, 25.0))


def placement(rng, el_deg=(3.0, 30.0), tilt=(-0.3, 0.3)):
    """A crossing aircraft 4.5-5.5 km away in the sky, seen from a moving base.

    Returns ``(R_eI, position, velocity, u, v)`` with ``(u, v)`` its true pixel.
    """
    while True:
        az = rng.uniform(-0.6, 0.9)
        el = math.radians(rng.uniform(*el_deg))
        r = np.array(inner_attitude(rng.normal(0, 0.05), rng.normal(0, 0.03), rng.normal(0, 0.05),
                                    az + rng.uniform(-0.4, 0.4), el + rng.uniform(*tilt)))
        d = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), -math.sin(el)])
        pos = rng.uniform(4500.0, 5500.0) * d
        u, v, front = CAM.earth_to_pixel(r, pos)
        if front and 40 < u < CAM.width - 40 and 40 < v < CAM.height - 40:
            break
    heading = az + rng.choice([-1.0, 1.0]) * math.pi / 2 + rng.uniform(-0.5, 0.5)
    vel = np.array([50.0 * math.cos(heading), 50.0 * math.sin(heading), rng.uniform(-3.0, 3.0)])
    return r, pos, vel, float(u), float(v)


def test_centroid_bias_and_spread_over_random_placements():
    """200 placements, sigma = 2 noise and the default clutter, gate 0-15 px off the truth.

    Expected spread: the 5 km image carries S = (sky - target) x area
    = 185 x 0.45 px^2 ~ 85 grey-level px; the centroid sums ~20 pixels
    (blob plus one) at ~1.2 px rms from it, so noise moves it by
    sigma sqrt(20 x 1.2^2 / 2) / S ~ 0.09 px per axis. The silhouette's own
    centroid is within 0.13 px of the reference point, its direction set by
    the heading (random sign here), and the 0.5 px optics blur removes
    pixel locking. So std ~0.1 px: the limit is 0.2 px; the mean's standard
    error is 0.1 / sqrt(200) = 0.007 px: limit 0.05 px; no error over 0.6 px.
    """
    scene = Scene(seed=21)
    rng = np.random.default_rng(2024)
    buf = np.empty(CAM.shape, np.uint8)
    errors = []
    for k in range(200):
        r, pos, vel, u, v = placement(rng)
        frame = render(scene, CAM, r, pos, vel, k, out=buf)
        det = detect(frame, (u + rng.uniform(-15, 15), v + rng.uniform(-15, 15)))
        assert det.found, (k, det)
        errors.append((det.u - u, det.v - v))
    e = np.array(errors)
    assert np.all(np.abs(e.mean(axis=0)) < 0.05), e.mean(axis=0)
    assert np.all(e.std(axis=0) < 0.2), e.std(axis=0)
    assert np.max(np.abs(e)) < 0.6


def phase_sweep(psf_px):
    """Noise-free errors of the centroid as the target moves over one pixel in 1/8 px steps."""
    scene = Scene(noise_sigma=0.0, n_clouds=0, n_buildings=0, sky_top=215.0, target_psf_px=psf_px)
    r = np.array(inner_attitude(0.0, 0.0, 0.03, 0.3, 0.25))
    vel = np.array([-15.0, 48.0, 0.0])
    errors = []
    for du in np.arange(8) / 8.0:
        for dv in np.arange(8) / 8.0:
            u, v = 600.0 + du, 350.0 + dv
            frame = render(scene, CAM, r, 5000.0 * CAM.pixel_to_earth(r, u, v), vel, 0)
            det = detect(frame, (u, v))
            errors.append((det.u - u, det.v - v))
    e = np.array(errors)
    return e - e.mean(axis=0)        # the constant part is the silhouette's own centroid offset


def test_centroid_follows_sub_pixel_motion():
    """Without noise, the error does not depend on where in its pixel the target sits.

    With the 0.5 px blur the sampled image's centroid follows the true one
    to exp(-2 pi^2 0.5^2) / pi ~ 0.2 % of a pixel. What is left is the
    rounding of each pixel to a whole grey level: +-0.5 levels (uniform) on
    ~20 pixels ~1.2 px from the centroid, against the image's 85 grey-level
    px, moves it by sqrt(20 / 12) 1.2 / 85 = 0.015 px rms, so at most
    ~0.06 px over 64 phases. Without the blur the 0.5 px tall image locks
    onto pixel rows: the error then swings by more than 0.1 px, which this
    check has to notice.
    """
    assert np.max(np.abs(phase_sweep(0.5))) < 0.06
    assert np.ptp(phase_sweep(0.0)[:, 1]) > 0.1


def test_gate_finds_the_target_inside_and_misses_it_outside():
    scene = Scene(seed=5, n_clouds=0, n_buildings=0)
    r, pos, vel, u, v = placement(np.random.default_rng(9))
    frame = render(scene, CAM, r, pos, vel, 0)
    inside = detect(frame, (u + 25.0, v - 20.0))          # 60 px gate: +-30 px
    assert inside.found and math.hypot(inside.u - u, inside.v - v) < 0.5
    x0 = math.floor(u + 25.0 - 30.0 + 0.5)
    y0 = math.floor(v - 20.0 - 30.0 + 0.5)
    assert inside.gate == (x0, y0, x0 + 60, y0 + 60)
    assert inside.n_candidates == 1 and inside.area_px >= 1
    assert 15.0 < inside.contrast < 190.0
    outside = detect(frame, (u + 45.0, v))
    assert not outside.found and outside.n_candidates == 0
    small = detect(frame, (u + 25.0, v), gate_size=40)    # +-20 px misses it too
    assert not small.found


def test_gate_is_clipped_to_the_image():
    frame = np.full(CAM.shape, 200, np.uint8)
    assert detect(frame, (10.0, 10.0)).gate == (0, 0, 40, 40)          # x0 = floor(10 - 30 + 0.5) = -20
    assert detect(frame, (1075.2, 790.0)).gate == (1045, 760, 1080, 800)
    off = detect(frame, (-100.0, -100.0))
    assert not off.found and off.gate is None
    assert gate_window((-30.5, 400.0), 60, 1080, 800) is None           # columns -60..-1


def test_full_frame_acquisition_among_clouds_and_buildings():
    """30 clouds and 80 buildings in the sector, horizon in view: the aircraft every time.

    Building corners and the horizon leave small residual blobs as strong
    as the target's; the isolation test (the ring around a blob must be a
    plane within 1.5 sigma) rejects them, and nothing else in the sky is
    dark and compact.
    """
    scene = Scene(seed=33, **BUSY)
    rng = np.random.default_rng(77)
    buf = np.empty(CAM.shape, np.uint8)
    for k in range(20):
        r, pos, vel, u, v = placement(rng, el_deg=(3.0, 15.0), tilt=(0.05, 0.2))
        frame = render(scene, CAM, r, pos, vel, k, out=buf)
        horizon_row = CAM.cy + CAM.f * r[2, 0] / math.hypot(r[2, 1], r[2, 2])
        assert horizon_row < CAM.height - 20
        assert np.count_nonzero(np.abs(frame[int(horizon_row) + 3:].astype(int) - scene.ground) > 6) > 300
        det = detect(frame)
        assert det.found and math.hypot(det.u - u, det.v - v) < 0.6, (k, det, (u, v))


def test_no_target_no_detection():
    """Noise and clutter alone: no detection over 30 full frames and 300 gates.

    A noise seed needs 7 sigma: 1.3e-12 per pixel, 3e-5 expected over
    these 26 million pixels; the clutter's blobs fail the isolation test.
    Gates go anywhere, on the horizon and the buildings too.
    """
    scene = Scene(seed=34, **BUSY)
    rng = np.random.default_rng(78)
    buf = np.empty(CAM.shape, np.uint8)
    for k in range(30):
        r, _, _, _, _ = placement(rng, el_deg=(3.0, 15.0), tilt=(0.05, 0.2))
        frame = render(scene, CAM, r, None, None, k, out=buf)
        assert not detect(frame).found, k
        for _ in range(10):
            det = detect(frame, (rng.uniform(0, CAM.width), rng.uniform(0, CAM.height)))
            assert not det.found, (k, det)


def test_bright_target_needs_bright_polarity():
    scene = Scene(seed=6, n_clouds=0, n_buildings=0, sky_horizon=60.0, sky_top=40.0, ground=20.0,
                  target_intensity=250.0)
    r, pos, vel, u, v = placement(np.random.default_rng(10))
    frame = render(scene, CAM, r, pos, vel, 0)
    bright = detect(frame, (u, v), polarity="bright")
    assert bright.found and math.hypot(bright.u - u, bright.v - v) < 0.5
    assert not detect(frame, (u, v)).found


def test_noise_estimate():
    """The median residual has 0.99 of the noise's sigma; full frame (96k samples) within 3 %,
    a 60 x 60 gate (3600 samples, standard error 2 %) within 8 %."""
    scene = Scene(seed=8, noise_sigma=3.0)
    r, pos, vel, u, v = placement(np.random.default_rng(12))
    frame = render(scene, CAM, r, pos, vel, 0)
    assert detect(frame).noise_sigma == pytest.approx(3.0, rel=0.03)
    assert detect(frame, (u, v)).noise_sigma == pytest.approx(3.0, rel=0.08)


@pytest.mark.parametrize("sigma", [2.0, 3.0, 5.0])
def test_robust_sigma_of_rounded_gaussian(sigma):
    rng = np.random.default_rng(1)
    x = np.rint(rng.normal(0.0, math.sqrt(sigma ** 2 - 1.0 / 12.0), 400_000))   # std sigma after rounding
    assert robust_sigma(np.abs(x)) == pytest.approx(sigma, rel=0.02)
    outliers = np.concatenate([np.abs(x[:380_000]), np.full(20_000, 200.0)])   # 5 % targets
    assert robust_sigma(outliers) == pytest.approx(sigma, rel=0.1)


def test_invalid_arguments_are_named():
    frame = np.zeros((80, 100), np.uint8)
    with pytest.raises(ParameterError, match="frame"):
        detect(frame.astype(float))
    with pytest.raises(ParameterError) as info:
        detect(frame, (math.nan, 3.0), polarity="grey", k_sigma=5.0, k_peak=4.0)
    assert {name for name, _ in info.value.problems} == {"gate_center", "polarity", "k_peak"}
    with pytest.raises(ParameterError, match="gate_size"):
        detect(frame, (50.0, 40.0), gate_size=0)
