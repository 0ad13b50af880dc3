"""The earth-fixed world the tracking camera sees: :class:`Scene`, its checks and its seeded clutter.

Randomness is seeded: the clouds and buildings are drawn from children of
``SeedSequence(seed)`` (:data:`KEY_CLOUDS`, :data:`KEY_BUILDINGS`), and the
sensor noise (:mod:`.noise`) from two more (:data:`KEY_NOISE_BANK`,
:data:`KEY_NOISE_FRAME`), so the same seed always gives the same world and frames.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from gimbal_common.errors import ParameterError

#: SeedSequence spawn keys of the independent random streams of a scene.
KEY_CLOUDS, KEY_BUILDINGS, KEY_NOISE_BANK, KEY_NOISE_FRAME = 1, 2, 3, 4


def _pair(value):
    return tuple(float(x) for x in value)


@dataclass(frozen=True)
class Scene:
    """The earth-fixed world the camera sees: parameters plus seeded clutter.

    Grey levels are 0-255; angles in degrees; distances in metres.
    Azimuths are measured from earth ``x`` (north) towards ``y`` (east),
    elevations up from the horizon. Ranges ``(lo, hi)`` are drawn uniformly.

    Parameters
    ----------
    seed : int
        Seeds the clutter and the noise (non-negative).
    sky_horizon, sky_top : float
        Sky brightness at the horizon and at ``sky_gradient_deg`` and above.
    sky_gradient_deg : float
        Elevation over which the sky darkens (deg, > 0).
    ground : float
        Ground brightness.
    target_intensity : float
        Brightness of the aircraft (dark against the bright sky by default).
    target_psf_px : float
        Standard deviation of the optics' Gaussian point-spread function
        applied to the target (px, 0 for none). Half a pixel is a sharp but
        real lens; it spreads the 2 x 0.5 px target over enough pixels that
        its sampled centroid does not lock onto pixel centres (with 0, the
        centroid of a 0.5-px-tall image is off by up to 0.3 px).
    noise_sigma : float
        Standard deviation of the sensor noise (grey levels, 0 for none).
    n_clouds, n_buildings : int
        Clutter counts.
    clutter_azimuth_deg : (float, float)
        Azimuth sector holding the clutter (where the gimbal looks).
    cloud_elevation_deg, cloud_size_deg, cloud_contrast : (float, float)
        Cloud elevations, angular widths and brightness above the sky
        (negative for grey clouds).
    camera_height_m : float
        Height of the camera above the (flat) ground.
    building_range_m, building_size_m, building_height_m : (float, float)
        Building distances, footprint sides and heights (below the camera).
    building_contrast : (float, float)
        Magnitude of a building's difference from the ground (grey levels;
        the sign is drawn per building). Buildings are drawn in one shade;
        several kilometres of haze leave them little detail.
    """

    seed: int = 0
    sky_horizon: float = 215.0
    sky_top: float = 195.0
    sky_gradient_deg: float = 40.0
    ground: float = 105.0
    target_intensity: float = 25.0
    target_psf_px: float = 0.5
    noise_sigma: float = 2.0
    n_clouds: int = 8
    n_buildings: int = 20
    clutter_azimuth_deg: tuple = (-60.0, 60.0)
    cloud_elevation_deg: tuple = (1.0, 30.0)
    cloud_size_deg: tuple = (3.0, 10.0)
    cloud_contrast: tuple = (8.0, 20.0)
    camera_height_m: float = 30.0
    building_range_m: tuple = (1000.0, 8000.0)
    building_size_m: tuple = (15.0, 60.0)
    building_height_m: tuple = (5.0, 25.0)
    building_contrast: tuple = (6.0, 18.0)

    clouds: dict = field(init=False, repr=False, compare=False)
    buildings: dict = field(init=False, repr=False, compare=False)
    darkest: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        problems = _validate_scene(self)
        if problems:
            raise ParameterError(problems, where="Scene")
        for name in ("clutter_azimuth_deg", "cloud_elevation_deg", "cloud_size_deg", "cloud_contrast",
                     "building_range_m", "building_size_m", "building_height_m", "building_contrast"):
            object.__setattr__(self, name, _pair(getattr(self, name)))
        object.__setattr__(self, "clouds", _make_clouds(self))
        object.__setattr__(self, "buildings", _make_buildings(self))
        levels = [self.sky_horizon, self.sky_top, self.ground, self.target_intensity]
        if self.n_clouds:
            levels.append(min(self.sky_horizon, self.sky_top) + min(0.0, self.cloud_contrast[0]))
        if self.n_buildings:
            levels.append(float(self.buildings["level"].min()))
        object.__setattr__(self, "darkest", max(0.0, min(levels)))


def _validate_scene(s):
    problems = []

    def check(name, ok, why):
        if not ok:
            problems.append((name, f"{why}, got {getattr(s, name)!r}"))

    def real(name):
        value = getattr(s, name)
        ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
        check(name, ok and math.isfinite(value), "must be a finite real number")
        return ok and math.isfinite(value)

    def integer(name, low=0):
        value = getattr(s, name)
        ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
        check(name, ok and value >= low, f"must be an integer >= {low}")

    def pair(name, low=-math.inf, high=math.inf):
        value = getattr(s, name)
        try:
            lo, hi = (float(x) for x in value)
            ok = math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi <= high
        except (TypeError, ValueError):
            ok = False
        check(name, ok, f"must be a pair lo <= hi within [{low}, {high}]")
        return ok

    integer("seed")
    integer("n_clouds")
    integer("n_buildings")
    for name in ("sky_horizon", "sky_top", "ground", "target_intensity"):
        if real(name):
            check(name, 0.0 <= getattr(s, name) <= 255.0, "must be a grey level in [0, 255]")
    if real("sky_gradient_deg"):
        check("sky_gradient_deg", 0.0 < s.sky_gradient_deg <= 90.0, "must lie in (0, 90] deg")
    for name in ("target_psf_px", "noise_sigma"):
        if real(name):
            check(name, 0.0 <= getattr(s, name) <= 50.0, "must lie in [0, 50]")
    if real("camera_height_m"):
        check("camera_height_m", s.camera_height_m > 0.0, "must be positive")
    pair("clutter_azimuth_deg", -360.0, 360.0)
    pair("cloud_elevation_deg", 0.0, 89.0)
    pair("cloud_size_deg", 0.01, 30.0)
    pair("cloud_contrast", -255.0, 255.0)
    pair("building_range_m", 1.0)
    pair("building_size_m", 0.01)
    pair("building_contrast", 0.0, 255.0)
    if pair("building_height_m", 0.01) and real("camera_height_m"):
        check("building_height_m", float(s.building_height_m[1]) < s.camera_height_m,
              "must stay below camera_height_m, so buildings stay below the horizon")
    return problems


def _rng(scene, key):
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(scene.seed, spawn_key=(key,))))


def _uniform(rng, bounds, n):
    return rng.uniform(bounds[0], bounds[1], n)


def _make_clouds(scene):
    """Cloud directions (unit, earth) and shape parameters (angles in rad)."""
    rng, n = _rng(scene, KEY_CLOUDS), scene.n_clouds
    az = np.radians(_uniform(rng, scene.clutter_azimuth_deg, n))
    el = np.radians(_uniform(rng, scene.cloud_elevation_deg, n))
    dirs = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), -np.sin(el)], axis=-1)
    return {
        "dirs": dirs.reshape(n, 3),
        "width_rad": np.radians(_uniform(rng, scene.cloud_size_deg, n)),
        "contrast": _uniform(rng, scene.cloud_contrast, n),
        "aspect": rng.uniform(1.5, 3.0, n),             # wider than tall
        # five puffs each: offsets (x, y) in half-widths, radius in half-widths
        "puffs": np.concatenate([rng.uniform(-0.6, 0.6, (n, 5, 1)),
                                 rng.uniform(-0.25, 0.25, (n, 5, 1)),
                                 rng.uniform(0.3, 0.5, (n, 5, 1))], axis=-1),
    }


def _make_buildings(scene):
    """Building corners (earth, m; bottom four then roof) and grey levels, far to near."""
    rng, n = _rng(scene, KEY_BUILDINGS), scene.n_buildings
    rng_m = _uniform(rng, scene.building_range_m, n)
    az = np.radians(_uniform(rng, scene.clutter_azimuth_deg, n))
    width, depth = _uniform(rng, scene.building_size_m, n), _uniform(rng, scene.building_size_m, n)
    height = _uniform(rng, scene.building_height_m, n)
    yaw = rng.uniform(0.0, np.pi, n)
    sign = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    level = scene.ground + sign * _uniform(rng, scene.building_contrast, n)
    # footprint corners in the building's own axes, counter-clockwise seen from above
    fx = np.array([-0.5, 0.5, 0.5, -0.5])[None, :] * width[:, None]
    fy = np.array([-0.5, -0.5, 0.5, 0.5])[None, :] * depth[:, None]
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    x = rng_m[:, None] * np.cos(az)[:, None] + c * fx - s * fy
    y = rng_m[:, None] * np.sin(az)[:, None] + s * fx + c * fy
    z_ground = np.full_like(x, scene.camera_height_m)
    z_roof = z_ground - height[:, None]
    corners = np.concatenate([np.stack([x, y, z_ground], -1), np.stack([x, y, z_roof], -1)], axis=1)
    order = np.argsort(-rng_m, kind="stable")
    corners = corners[order].reshape(n, 8, 3)
    return {"corners": corners, "level": np.clip(level[order], 0, 255),
            "reach": np.linalg.norm(corners, axis=-1).max(axis=1)}


__all__ = ["Scene", "KEY_CLOUDS", "KEY_BUILDINGS", "KEY_NOISE_BANK", "KEY_NOISE_FRAME"]
