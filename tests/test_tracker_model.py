"""The tracker block: track logic, output timing and references of TrackerModel, and the
Tracker FMU (validation, equality with the model, state save/restore, bad parameters;
the video file: test_video.py)."""
import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from gimbal_common.errors import ParameterError
from gimbal_cosim.master.slave import Slave, SlaveError
from gimbal_plant.kinematics import inner_attitude
from gimbal_tracker.estimate import plane_from_direction
from gimbal_tracker.geometry import pointing_references
from gimbal_tracker.model import (ACQUIRING, INPUT_NAMES, LOST, OUTPUT_NAMES, TRACK_STATES, TRACKING,
                                  TrackerModel)

from fmi_instance import Instance

H = 0.02
START = np.array([5000.0, -2000.0, -1500.0])   # the thesis's scene (earth, m)
VEL = np.array([0.0, 55.0, -2.5])
OUT = {n: i for i, n in enumerate(OUTPUT_NAMES)}


def inputs(t, eta=0.0, eps=0.0, base=(0.0, 0.0, 0.0), pos=None):
    p = START + VEL * t if pos is None else pos
    return [base[0], base[1], base[2], eta, eps, *p, *VEL]


def test_locks_on_the_first_frame_and_estimates_the_thesis_scene():
    """The aircraft starts 21.8 deg left and 15.6 deg up, inside the half fields of view
    (29.2 and 22.5 deg): the first frame's whole-frame search finds it. After 1 s the
    estimate (picture-plane metres, propagated to the output time t + h) is within the
    filter's own predicted 3 sigma of the truth there."""
    m = TrackerModel({"seed": 3})
    y0 = m.observe(0.0, inputs(0.0))
    assert y0[OUT["track_state"]] == ACQUIRING and y0[OUT["eta_ref"]] == 0.0
    y = m.step(0.0, H, inputs(0.0))
    assert y[OUT["track_state"]] == TRACKING and y[OUT["detected"]] == 1.0
    for k in range(1, 50):
        y = m.step(k * H, H, inputs(k * H))
    t_out = 50 * H
    truth = plane_from_direction(START + VEL * t_out, 5000.0)
    sd = np.sqrt(np.diag(m.filter.P)[:2] + np.diag(m.filter.kf.Q)[:2])   # one more prediction
    assert abs(y[OUT["est_x"]] - truth[0]) < 3 * sd[0]
    assert abs(y[OUT["est_y"]] - truth[1]) < 3 * sd[1]
    assert y[OUT["locked"]] == 1.0 and y[OUT["frame"]] == 50.0


def test_references_point_at_the_prediction_for_the_output_time_plus_lead():
    """With the base rolled and pitched, the references are the exact pointing angles of
    the estimate extrapolated to t + h + ref_lead, for the base attitude at the frame."""
    base = (0.05, -0.03, 0.2)
    m = TrackerModel({"ref_lead": 0.01})
    for k in range(10):
        y = m.step(k * H, H, inputs(k * H, -0.3, 0.2, base))
    x, yy = m.filter.predicted_position(H + 0.01)
    want = pointing_references((5000.0, x, -yy), base[2], base[1], base[0], eta_now=-0.3)
    assert (y[OUT["eta_ref"]], y[OUT["eps_ref"]]) == pytest.approx(want, abs=1e-12)
    # and those angles do put the boresight on that point
    r = np.array(inner_attitude(base[2], base[1], base[0], *want))
    d = np.array([5000.0, x, -yy])
    assert np.linalg.norm(np.cross(r[:, 0], d / np.linalg.norm(d))) < 1e-12


def test_pixel_error_is_the_target_offset_from_the_image_centre():
    """Boresight 10 mrad right of the target: the target appears left of centre by
    f tan(10 mrad) = 965.7 x 0.0100003 = 9.66 px (f = 400 / tan 22.5 deg)."""
    d = START / np.linalg.norm(START)
    eta, eps = pointing_references(d, 0.0, 0.0, 0.0)
    m = TrackerModel({"noise_sigma": 1.0})
    y = m.step(0.0, H, inputs(0.0, eta + 0.010, eps, pos=START))
    f = 400.0 / math.tan(math.radians(22.5))
    # moving eta by 10 mrad turns the camera about the base z axis: the image offset is
    # f tan(10 mrad cos(eps)) to first order in the tilt
    assert y[OUT["pixel_err_u"]] == pytest.approx(-f * math.tan(0.010 * math.cos(eps)), abs=0.4)
    assert abs(y[OUT["pixel_err_v"]]) < 0.6


def test_a_target_that_leaves_the_view_is_lost_after_coast_frames_and_reacquired():
    m = TrackerModel({"coast_frames": 4})
    for k in range(5):
        y = m.step(k * H, H, inputs(k * H))
    assert y[OUT["track_state"]] == TRACKING
    behind = np.array([-5000.0, 0.0, 0.0])      # out of view: nothing to detect
    states = [m.step((5 + k) * H, H, inputs((5 + k) * H, pos=behind))[OUT["track_state"]] for k in range(6)]
    assert states == [TRACKING] * 3 + [LOST] * 3      # the 4th consecutive miss loses it
    held = m.y[OUT["eta_ref"]]
    y = m.step(11 * H, H, inputs(11 * H, pos=behind))
    assert y[OUT["eta_ref"]] == held                    # a lost track holds its references
    y = m.step(12 * H, H, inputs(12 * H))             # back in view: whole-frame search finds it
    assert y[OUT["track_state"]] == TRACKING and y[OUT["detected"]] == 1.0


def test_bad_parameters_are_reported_together():
    with pytest.raises(ParameterError) as err:
        TrackerModel({"gate_size": 1, "fov_deg": 200.0, "video_file": "x.avi", "R_pos": -1.0, "colour": 1})
    text = str(err.value)
    for name in ("gate_size", "fov_deg", "video_file", "R_pos", "colour"):
        assert name in text


def test_tracker_fmu_validates_and_equals_the_model(fmu_dir, tmp_path):
    """Through fmpy alone: every output of its FMI type (detected and locked Boolean,
    track_state an Enumeration of the model's TRACK_STATES, frame an Integer) equal to the
    model's, the track acquired on the first frame; state save/restore bit for bit."""
    path = fmu_dir / "Tracker.fmu"
    assert validate_fmu(str(path)) == []
    model = TrackerModel({"seed": 5})
    with Instance(path, "trk") as s:
        assert s.items("track_state") == {name: TRACK_STATES.value(name) for name in TRACK_STATES}
        types = {n: s.vars[n].type for n in ("detected", "locked", "track_state", "frame", "pixel_err")}
        assert types == {"detected": "Boolean", "locked": "Boolean", "track_state": "Enumeration",
                         "frame": "Integer", "pixel_err": "Real"}
        s.set({"seed": 5})
        s.set(dict(zip(INPUT_NAMES, inputs(0.0))))
        s.initialize(0.0, 1.0)
        got = s.get(OUTPUT_NAMES)
        assert got == model.observe(0.0, inputs(0.0))
        assert [type(v) for v in got] == [type(v) for v in model.y]
        seen = set()
        for k in range(15):
            u = inputs(k * H, -0.3 + 0.01 * k, 0.25)
            s.step(k * H, H, dict(zip(INPUT_NAMES, u)))
            got, want = s.get(OUTPUT_NAMES), model.step(k * H, H, u)
            assert got[:12] == pytest.approx(want[:12], rel=1e-13, abs=1e-12)
            assert got[12:] == want[12:]
            seen.add(got[OUT["track_state"]])
        assert got[12:] == (True, TRACKING, True, 15) and seen == {TRACKING}
        # save, run on, restore, rerun: bit for bit (the filter and the frame counter are state)
        state = s.fmu.getFMUstate()
        first = []
        for k in range(15, 20):
            s.step(k * H, H, dict(zip(INPUT_NAMES, inputs(k * H))))
            first.append(s.get(OUTPUT_NAMES))
        s.fmu.setFMUstate(state)
        for k, want in zip(range(15, 20), first):
            s.step(k * H, H, dict(zip(INPUT_NAMES, inputs(k * H))))
            assert s.get(OUTPUT_NAMES) == want
        s.fmu.freeFMUstate(state)
        assert s.errors == []


def test_tracker_fmu_rejects_bad_parameters_at_initialisation(fmu_dir):
    with Slave(fmu_dir / "Tracker.fmu", "bad") as s:
        s.set_start_values({"gate_size": 0, "coast_frames": 0})
        with pytest.raises(SlaveError) as err:
            s.initialize(0.0, 1.0)
    assert "gate_size" in str(err.value) and "coast_frames" in str(err.value)


def test_a_step_size_with_rounding_keeps_the_track():
    """Masters form step sizes as differences of times (0.1 - 0.08 = 0.020000000000000018):
    that is the same frame period, so the filter goes on (no restart, no whole-frame search)."""
    m = TrackerModel()
    t = 0.0
    for k in range(12):
        h = (k + 1) * 0.02 - k * 0.02
        y = m.step(t, h, inputs(t))
        t += h
    assert y[OUT["track_state"]] == TRACKING
    assert m.filter.kf.x[2, 0] > 10.0     # the velocity estimate survived (a restart zeroes it)


def test_the_default_target_starts_on_the_default_picture_plane():
    """The environment's default scene puts the target on the tracker's picture plane
    (the thesis's 5000 m, Chapter 4): one value in two blocks, held equal here."""
    from gimbal_environment import DEFAULTS as ENV
    from gimbal_environment.target import DEFAULT_POSITION
    from gimbal_tracker.params import DEFAULTS

    assert DEFAULT_POSITION[0] == ENV["target_x0"] == DEFAULTS["plane_range"]
