"""Derived-signal functions (gimbal_cosim.results.derived) against hand-worked cases."""
import math

import numpy as np

from gimbal_cosim.results import derived


def _dir(az, el):
    """Earth direction (x forward, y starboard, z down) at azimuth az, elevation el (rad)."""
    return np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), -math.sin(el)])


def test_angle_between_orthogonal_parallel_and_tiny():
    a = np.array([[1.0, 0, 0], [0, 2.0, 0], [1.0, 1.0, 0]])
    b = np.array([[0, 0, 3.0], [0, 5.0, 0], [-1.0, -1.0, 0]])
    assert np.allclose(derived.angle_between(a, b), [math.pi / 2, 0.0, math.pi], atol=1e-15)
    # 1e-9 rad apart: acos(dot) would return 0 or ~1.5e-8; atan2 keeps full precision
    tiny = derived.angle_between(_dir(0.3, 0.2)[None], _dir(0.3, 0.2 + 1e-9)[None])[0]
    assert abs(tiny - 1e-9) < 1e-16


def test_deviations_resolve_small_turns_into_right_and_up():
    """From a LOS at azimuth 0.4 rad, elevation 0.3 rad: a pure elevation change of d is
    d upwards and 0 to the right; a pure azimuth change of d is d*cos(el) to the right
    (to first order), since azimuth circles shrink with cos(elevation)."""
    d = 1e-4
    a = np.array([_dir(0.4, 0.3), _dir(0.4, 0.3 + d), _dir(0.4 + d, 0.3)])
    up, right = derived.deviation_up(a), derived.deviation_right(a)
    assert abs(up[0]) < 1e-16 and abs(right[0]) < 1e-16
    assert abs(up[1] - d) < 1e-15 and abs(right[1]) < 1e-15
    assert abs(right[2] - d * math.cos(0.3)) < 1e-8 * d and abs(up[2]) < 1e-4 * d


def test_difference_and_scale():
    out = derived.compute("difference", {"a": np.array([3.0, 5.0]), "b": np.array([1.0, 1.5])}, 1e3)
    assert np.array_equal(out, [2000.0, 3500.0])


def test_tan_right_and_up_are_the_picture_plane_projection():
    """The thesis's start point, earth (5000, -2000, -1500) m, lies on the picture plane at
    5000 m: scaled by 5000 the projections are its plane coordinates (-2000 right, 1500 up),
    whatever the length of the direction vector; behind the plane there is none."""
    a = np.array([[5000.0, -2000.0, -1500.0], [1.0, -0.4, -0.3], [-1.0, 0.0, 0.0]])
    right = derived.compute("tan_right", {"a": a}, 5000.0)
    up = derived.compute("tan_up", {"a": a}, 5000.0)
    assert np.allclose(right[:2], -2000.0, rtol=1e-15) and np.allclose(up[:2], 1500.0, rtol=1e-15)
    assert np.isnan(right[2]) and np.isnan(up[2])
