"""The target's flight path (gimbal_environment.target) and its Environment outputs.

Expected values are closed forms typed here (straight lines, circular arcs,
arrival times), finite differences, or the thesis's scene figures; FMU tests
run the built Environment FMU through the project's fmpy-based Slave.
"""
import copy
import math
import pickle

import numpy as np
import pytest

from gimbal_common.errors import ParameterError
from gimbal_cosim.master.slave import Slave, SlaveError
from gimbal_environment import (EnvironmentModel, OUTPUT_NAMES, TARGET_NAMES, make_path,
                                target_acceleration, target_state, validate)
from gimbal_environment.target import DEFAULT_POSITION, DEFAULT_VELOCITY, parse_path
from gimbal_environment.motion import PRESET_NAMES

P0 = (5000.0, -2000.0, -1500.0)
V0 = (0.0, 55.0, -2.5)


def assert_scaled(y, y_true, rtol, atol):
    y, y_true = np.asarray(y, float), np.asarray(y_true, float)
    err = np.abs(y - y_true) / (atol + rtol * np.abs(y_true))
    assert err.max() <= 1.0, f"scaled error {err.max():.3g}"


def states(path, times):
    return np.array([target_state(path, t) for t in times])


# ------------------------------------------------------------ thesis scene
def test_default_is_the_thesis_scene():
    # VRML (x right, y up, z to the viewer) = (-2000, 1500, 0), camera at z = 5000:
    # earth (x fwd, y stbd, z down) = (5000 - z_v, x_v, -y_v)
    xv, yv, zv = -2000.0, 1500.0, 0.0
    assert DEFAULT_POSITION == (5000.0 - zv, xv, -yv)
    assert DEFAULT_VELOCITY == V0
    speed = math.hypot(*V0)
    assert 50.0 <= speed <= 65.0      # light-aircraft cruise (C172S: ~100-124 KTAS)
    assert 0.0 < -V0[2] < 3.7         # climbing, below the C172S's 730 ft/min at sea level
    m = EnvironmentModel({"preset": "zero"})
    y = dict(zip(OUTPUT_NAMES, m.observe(0.0)))
    assert tuple(y[n] for n in TARGET_NAMES) == P0 + V0


def test_thesis_initial_gimbal_angles():
    """eta = atan2(-2000, 5000) = -21.80 deg; eps = atan2(1500, hypot(5000, 2000)) = 15.56 deg.

    The thesis's 16.7 deg is atan(1500 / 5000), which ignores the 2000 m
    lateral offset in the horizontal range."""
    x, y, z = target_state(make_path(), 0.0)[:3]
    eta = math.degrees(math.atan2(y, x))
    eps = math.degrees(math.atan2(-z, math.hypot(x, y)))
    assert eta == pytest.approx(-21.80, abs=0.005)
    assert eps == pytest.approx(15.56, abs=0.005)
    assert math.degrees(math.atan(1500.0 / 5000.0)) == pytest.approx(16.70, abs=0.005)


# ---------------------------------------------------------------- straight
def test_straight_line_closed_form():
    p0, v0 = (100.0, -30.0, -800.0), (12.5, -40.0, 3.0)
    for text in ("", "straight 7.5", "straight 2; straight 0; straight 3", " ; straight 1 ;"):
        path = make_path(p0, v0, text)
        for t in (-3.0, 0.0, 0.02, 1.0, 7.5, 10.0, 1234.5):
            want = tuple(p + v * t for p, v in zip(p0, v0)) + v0
            assert_scaled(target_state(path, t), want, rtol=1e-15, atol=1e-12)
            assert target_acceleration(path, t) == (0.0, 0.0, 0.0)
    assert len(make_path(p0, v0, "straight 2; straight 3").pieces) == 1


# -------------------------------------------------------------------- turn
@pytest.mark.parametrize("rate_deg", [3.0, -7.5, 0.01])
def test_turn_is_an_exact_circular_arc(rate_deg):
    p0, v0, t1, T = (4000.0, 200.0, -1000.0), (30.0, 40.0, -2.0), 2.0, 20.0
    path = make_path(p0, v0, f"straight {t1}; turn {T} {rate_deg}")
    w = math.radians(rate_deg)
    vh = 50.0
    r = vh / abs(w)
    # start of the turn and the circle's centre: to starboard of the velocity for w > 0
    ps = np.array(p0) + t1 * np.array(v0)
    right = np.array([-v0[1], v0[0]]) / vh           # heading rotated +90 deg about down
    centre = ps[:2] + math.copysign(r, w) * right
    times = t1 + np.linspace(0.0, T, 41)
    s = states(path, times)
    radius = np.hypot(s[:, 0] - centre[0], s[:, 1] - centre[1])
    assert_scaled(radius, np.full_like(radius, r), rtol=1e-12, atol=1e-9)
    assert_scaled(np.hypot(s[:, 3], s[:, 4]), np.full(len(times), vh), rtol=1e-14, atol=0)
    assert np.all(s[:, 5] == v0[2])                                          # vertical speed kept
    assert_scaled(s[:, 2], p0[2] + v0[2] * times, rtol=1e-15, atol=1e-12)
    heading = np.unwrap(np.arctan2(s[:, 4], s[:, 3]))
    assert_scaled(heading - heading[0], w * (times - t1), rtol=1e-12, atol=1e-12)
    # the velocity is tangent to the circle (perpendicular to the radius)
    dot = (s[:, 0] - centre[0]) * s[:, 3] + (s[:, 1] - centre[1]) * s[:, 4]
    assert np.abs(dot).max() <= 1e-9 * r * vh
    # acceleration: centripetal, magnitude omega v_h, towards the centre (at the
    # end time the straight piece after the turn applies: zero)
    assert target_acceleration(path, times[-1]) == (0.0, 0.0, 0.0)
    for t, row in zip(times[:-1], s[:-1]):
        a = np.array(target_acceleration(path, t))
        assert a[2] == 0.0
        assert_scaled(np.hypot(a[0], a[1]), abs(w) * vh, rtol=1e-14, atol=0)
        to_centre = centre - row[:2]
        assert a[:2] @ to_centre > 0.0
    # afterwards straight on with the heading turned by omega T
    after = target_state(path, t1 + T + 5.0)
    end = target_state(path, t1 + T)
    assert_scaled(after[:3], np.array(end[:3]) + 5.0 * np.array(end[3:]), rtol=1e-15, atol=1e-9)
    assert after[3:] == end[3:]
    assert math.atan2(end[4], end[3]) == pytest.approx(math.atan2(v0[1], v0[0]) + w * T, abs=1e-13)


def test_positive_turn_is_to_starboard():
    """Flying north (+x), a positive rate turns to the east (+y, starboard)."""
    path = make_path((0.0, 0.0, 0.0), (50.0, 0.0, 0.0), "turn 10 9")
    x, y, _z, vx, vy, _vz = target_state(path, 10.0)
    assert y > 0.0 and vy > 0.0
    assert (vx, vy) == pytest.approx((50.0 * math.cos(math.radians(90)), 50.0), abs=1e-12)
    r = 50.0 / math.radians(9.0)
    assert (x, y) == pytest.approx((r, r), rel=1e-13)  # quarter circle


# ---------------------------------------------------------------- waypoint
def test_waypoint_reached_exactly_at_the_arrival_time():
    p0, v0 = (5000.0, -2000.0, -1500.0), (0.0, 55.0, -2.5)
    w1, w2 = (5000.0, 1000.0, -1600.0), (4800.0, 1500.0, -1700.0)
    path = make_path(p0, v0, f"straight 5; to {w1[0]} {w1[1]} {w1[2]}; "
                             f"to {w2[0]} {w2[1]} {w2[2]}; straight 4")
    speed = math.sqrt(sum(v * v for v in v0))
    start = np.array(p0) + 5.0 * np.array(v0)
    t_w1 = 5.0 + np.linalg.norm(np.array(w1) - start) / speed
    t_w2 = t_w1 + np.linalg.norm(np.array(w2) - np.array(w1)) / speed
    assert path.starts[-2] == pytest.approx(t_w1, rel=1e-15)
    assert path.starts[-1] == pytest.approx(t_w2, rel=1e-15)
    assert target_state(path, path.starts[-2])[:3] == w1     # exactly the point
    assert target_state(path, path.starts[-1])[:3] == w2
    # on the legs: straight at the speed |v| towards the point
    for a, b, ta, tb in ((start, np.array(w1), 5.0, t_w1), (np.array(w1), np.array(w2), t_w1, t_w2)):
        u = (b - a) / np.linalg.norm(b - a)
        for f in (0.0, 0.3, 0.99):
            t = ta + f * (tb - ta)
            s = np.array(target_state(path, t))
            assert_scaled(s[:3], a + f * (b - a), rtol=1e-14, atol=1e-9)
            assert_scaled(s[3:], speed * u, rtol=1e-14, atol=1e-12)
    # after the last point: straight on along the last leg
    u2 = (np.array(w2) - np.array(w1)) / np.linalg.norm(np.array(w2) - np.array(w1))
    s = np.array(target_state(path, t_w2 + 100.0))
    assert_scaled(s[:3], np.array(w2) + 100.0 * speed * u2, rtol=1e-14, atol=1e-9)


def test_waypoint_after_a_turn_keeps_the_3d_speed():
    path = make_path((0.0, 0.0, -500.0), (40.0, 0.0, -3.0), "turn 5 6; to 500 300 -600")
    before = target_state(path, 4.999)
    during = target_state(path, 6.0)
    assert math.hypot(*during[3:]) == pytest.approx(math.hypot(*before[3:]), rel=1e-14)


# --------------------------------------------------- continuity everywhere
def test_position_continuous_and_velocity_is_its_derivative():
    text = "straight 5; turn 10 3.0; straight 2; turn 4 -12; to 5000 1000 -1600; straight 4; turn 3 5"
    path = make_path(P0, V0, text)
    joins = path.starts[1:]
    jump = {tj: np.abs(np.subtract(target_state(path, tj - 1e-9)[3:], target_state(path, tj)[3:])).max()
            for tj in joins}
    corners = [tj for tj in joins if jump[tj] > 1e-3]
    assert len(corners) == 1          # the "to" corner, where the velocity jumps by design
    wmax = max(abs(p.omega) for p in path.pieces)
    amax = wmax * 56.0                # omega |v_h| bound (m/s^2); |v| = 55.06 m/s
    # position continuous at every join, corners included
    for tj in joins:
        a, b = np.array(target_state(path, tj - 1e-9)), np.array(target_state(path, tj))
        assert np.abs(a[:3] - b[:3]).max() <= 1e-9 * 60.0 + 1e-9
        if tj not in corners:
            assert np.abs(a[3:] - b[3:]).max() <= 1e-9 * amax + 1e-12
    # velocity = central difference of position, on a dense grid through the joins
    h = 1e-3
    t = np.concatenate([np.linspace(-2.0, path.starts[-1] + 10.0, 2001), np.array(joins)])
    keep = [tk for tk in t if all(abs(tk - c) > 2 * h for c in corners)]
    for tk in keep:
        d = (np.array(target_state(path, tk + h)[:3]) - np.array(target_state(path, tk - h)[:3])) / (2 * h)
        v = np.array(target_state(path, tk)[3:])
        near_join = any(abs(tk - tj) < h for tj in joins)
        # across a join the acceleration jumps: error <= h |a| / 2; elsewhere
        # h^2 |jerk| / 6 = h^2 omega^2 v_h / 6 (4e-7 at 12 deg/s) plus rounding (~1e-9)
        bound = 0.5 * h * amax if near_join else h * h * amax * wmax / 6.0 + 1e-9
        assert np.abs(d - v).max() <= bound, tk
    # the acceleration is the derivative of the velocity inside the turns
    for k, piece in enumerate(path.pieces[:-1]):
        if piece.omega:
            tm = 0.5 * (piece.t0 + path.starts[k + 1])
            dv = (np.array(target_state(path, tm + h)[3:]) - np.array(target_state(path, tm - h)[3:])) / (2 * h)
            assert_scaled(dv, target_acceleration(path, tm), rtol=1e-6, atol=1e-8)


def test_path_evaluation_is_independent_of_the_query_order_and_copyable():
    path = make_path(P0, V0, "turn 10 3; to 5000 1000 -1600")
    times = np.linspace(0.0, 80.0, 97)
    forward = states(path, times)
    backward = states(path, times[::-1])[::-1]
    np.testing.assert_array_equal(forward, backward)
    twin = pickle.loads(pickle.dumps(copy.deepcopy(path)))
    np.testing.assert_array_equal(states(twin, times), forward)


# -------------------------------------------------------------- validation
def test_validation_reports_every_problem_at_once():
    text = ("straight 5; fly 3; turn 10; straight -2; to 1 2 x; turn 5 nan; "
            "to 5400 -2000 -1520; to 5400 -2000 -1520")
    with pytest.raises(ParameterError) as err:
        validate({"target_path": text, "target_x0": 5000.0, "target_vx0": 55.0, "target_vy0": 0.0,
                  "target_vz0": -2.5})
    problems = err.value.problems
    assert {name for name, _ in problems} == {"target_path"}
    whys = [why for _, why in problems]
    assert len(whys) == 6, whys
    expect = [("segment 2 'fly 3'", "unknown kind"), ("segment 3 'turn 10'", "2 number"),
              ("segment 4 'straight -2'", ">= 0"), ("segment 5 'to 1 2 x'", "Z = 'x'"),
              ("segment 6 'turn 5 nan'", "RATE = 'nan'"),
              ("segment 8 'to 5400 -2000 -1520'", "current position")]
    for (where, what), why in zip(expect, whys):
        assert why.startswith(where) and what in why, why
    assert "target_path" in str(err.value) and "6 invalid parameters" in str(err.value)


def test_waypoint_with_zero_speed_and_other_parameters_reported_together():
    with pytest.raises(ParameterError) as err:
        validate({"target_vy0": 0.0, "target_vz0": 0.0, "target_path": "straight 3; to 0 0 -100",
                  "scale": -1.0})
    names = [name for name, _ in err.value.problems]
    assert sorted(names) == ["scale", "target_path"]
    assert "speed is 0" in str(err.value) and "segment 2 'to 0 0 -100'" in str(err.value)
    # a bad start state is reported and the path's syntax is still checked
    with pytest.raises(ParameterError) as err:
        validate({"target_x0": "far", "target_path": "hover 3"})
    assert [n for n, _ in err.value.problems] == ["target_x0", "target_path"]
    with pytest.raises(ParameterError) as err:
        make_path(P0, V0, "turn 1 2 3")
    assert err.value.problems[0][0] == "target_path"


def test_parse_accepts_case_spaces_and_blank_segments():
    segs, problems = parse_path("  STRAIGHT 1.5 ;; Turn 2 -3e0 ; to 1 2 3 ;")
    assert problems == []
    assert [(s.index, s.kind, s.args) for s in segs] == [
        (1, "straight", (1.5,)), (3, "turn", (2.0, -3.0)), (4, "to", (1.0, 2.0, 3.0))]
    assert validate({"target_path": " Turn 10 3 "})["target_path"] == "turn 10 3"


# --------------------------------------------------------------------- FMU
PATH = "straight 2; turn 6 4.5; to 5000 200 -1600; straight 1"


def test_fmu_target_outputs_equal_the_model(fmu_dir):
    start = {"preset": PRESET_NAMES.value("calm"), "target_path": PATH, "target_vy0": 60.0}  # as FMI sets it
    model = EnvironmentModel(start)
    dt = 0.02
    with Slave(fmu_dir / "Environment.fmu", "target") as s:
        s.set_start_values(start)
        out = s.port(OUTPUT_NAMES)
        s.initialize(0.0, 60.0)
        assert tuple(s.read(out)) == model.observe(0.0)
        for k in range(3000):
            s.do_step(k * dt, dt)
            assert tuple(s.read(out)) == model.step(k * dt, dt)
    y = dict(zip(OUTPUT_NAMES, model.y))
    assert y["target_y"] > 200.0      # past the waypoint, flying on


def test_fmu_bad_target_path_fails_initialisation_naming_it(fmu_dir):
    with Slave(fmu_dir / "Environment.fmu", "badpath") as s:
        s.set_start_values({"target_path": "loop 3; straight -1", "target_vz0": math.inf})
        with pytest.raises(SlaveError) as err:
            s.initialize(0.0, 1.0)
    msg = str(err.value)
    for word in ("target_path", "segment 1 'loop 3'", "segment 2 'straight -1'", "target_vz0"):
        assert word in msg
