"""Tracker parameters: the single source of defaults, units and descriptions.

Camera (thesis Chapter 4): 1080 x 800 px, 45 deg field of view on the
shorter side (VRML's default; the thesis gives none, docs/MODEL.md), 50 Hz (the FMU's communication
step is the frame period, and the Kalman filter's dt). Kalman filter: the
thesis's P0, Q and R (eqs 4.1-4.7, :mod:`.estimate`) on the picture plane at
``plane_range``. Scene: :class:`.scene.Scene`'s defaults; the counts, seed,
noise and target contrast are parameters here.

Track logic (:mod:`.model`): a detection starts the track; ``coast_frames``
consecutive misses lose it (the filter coasts on its prediction meanwhile);
a lost track is searched for in the whole frame again.

Sizes are bounded by what a machine holds (:data:`RANGES`, declared in the
FMU's model description too, so a scenario check refuses a value outside
them before anything runs). Measured peak memory of the model: about 70 bytes
a pixel (the sensor-noise bank of four frames, drawn in float64, is most of
it), so a frame is at most :data:`MAX_FRAME_PX` = 2**23 px (4K UHD, 3840 x
2160, fits: about 600 MB) and a side at most 8192 px; a gate larger than the
frame is clipped to it, so 8192 px too. A cloud is a sprite of about 16 kB at
1080 x 800 and 120 kB at 4K, rendered every frame: 1000 clouds (125 times the
default) add at most about 120 MB and 6 s of start-up. A building is eight
corners projected every frame (about 1 kB): 10000 (500 times the default)
add a few MB and a few ms a frame.
"""
from gimbal_common.errors import ParameterError
from gimbal_common.params import merge

#: (name, default, unit, description, kind)
PARAMETERS = (
    ("width", 1080, "1", "image width, px", "integer"),
    ("height", 800, "1", "image height, px", "integer"),
    ("fov_deg", 45.0, "1", "field of view on the shorter image side, deg (0 < fov < 180)", "real"),
    ("gate_size", 60, "1", "track gate side, px (thesis: 60)", "integer"),
    ("coast_frames", 10, "1",
     "consecutive frames without a detection before the track is lost (the filter predicts "
     "meanwhile); >= 1", "integer"),
    ("ref_lead", 0.01, "s",
     "the references point where the filter predicts the target this long after the output "
     "time (0.01 s: half a frame, the mean delay of references held for one frame)", "real"),
    ("plane_range", 5000.0, "m", "range D of the thesis's picture plane (filter state frame)", "real"),
    ("P0_pos", 100.0, "m2", "initial position variance (thesis P0 = diag(100, 100, 1e4, 1e4))", "real"),
    ("P0_vel", 1.0e4, "m2/s2", "initial velocity variance", "real"),
    ("Q_pos", 25.0, "m2", "process noise, position (thesis Q = diag(25, 25, 10, 10))", "real"),
    ("Q_vel", 10.0, "m2/s2", "process noise, velocity", "real"),
    ("R_pos", 25.0, "m2", "measurement noise (thesis R = diag(25, 25))", "real"),
    ("seed", 0, "1", "seeds the scene's clutter placement and the sensor noise (>= 0)", "integer"),
    ("noise_sigma", 2.0, "1", "sensor noise standard deviation, grey levels (0..255 scale)", "real"),
    ("n_clouds", 8, "1", "number of clouds", "integer"),
    ("n_buildings", 20, "1", "number of buildings", "integer"),
    ("target_intensity", 25.0, "1", "grey level of the aircraft (the sky is 195-215, the ground 105)", "real"),
    ("video_file", "", "1",
     "save the camera frames, annotated (the thesis's overlays, a zoom inset of the gate, the "
     "angles, pointing error and track state), to this .mp4 (H.264, at the camera's frame rate); "
     "'' = none; '${out}' in the value is the scenario's output directory",
     "string"),
    ("video_every", 1, "1", "write every n-th frame to the video (>= 1)", "integer"),
)

DEFAULTS = {row[0]: row[1] for row in PARAMETERS}

#: The camera's frame period at its 50 Hz (thesis Section 4.2), s: the FMU's communication step
#: (its DefaultExperiment stepSize) and the Kalman filter's default dt.
FRAME_PERIOD_S = 0.02

#: Pixels a frame may have (width x height): the model holds about 70 bytes a pixel.
MAX_FRAME_PX = 1 << 23
#: Pixels a side (and the gate) may have.
MAX_SIDE_PX = 8192

#: ``{name: (min, max)}`` of the sizes and counts; declared in the FMU's model description.
RANGES = {"width": (16, MAX_SIDE_PX), "height": (16, MAX_SIDE_PX), "gate_size": (3, MAX_SIDE_PX),
          "n_clouds": (0, 1000), "n_buildings": (0, 10000)}

_POSITIVE = ("plane_range", "P0_pos", "P0_vel", "Q_pos", "Q_vel", "R_pos")
_AT_LEAST = {"coast_frames": 1, "video_every": 1, "seed": 0}


def validate(params=None, where="Tracker"):
    """Merge ``params`` over :data:`DEFAULTS` and check every value.

    Returns
    -------
    dict
        All parameters (``video_file`` keeps its case: it is a path).

    Raises
    ------
    gimbal_common.errors.ParameterError
        Naming every problem at once.
    """
    params = {} if params is None else dict(params)
    p, problems = merge(PARAMETERS, params)
    if isinstance(params.get("video_file"), str):
        p["video_file"] = params["video_file"].strip()
    for name in _POSITIVE:
        if p[name] is not None and not p[name] > 0.0:
            problems.append((name, f"must be > 0, got {p[name]!r}"))
    for name, low in _AT_LEAST.items():
        if p[name] is not None and p[name] < low:
            problems.append((name, f"must be >= {low}, got {p[name]!r}"))
    for name, (low, high) in RANGES.items():
        if p[name] is not None and p[name] < low:
            problems.append((name, f"must be >= {low}, got {p[name]!r}"))
        elif p[name] is not None and p[name] > high:
            problems.append((name, f"must be <= {high}, got {p[name]!r}"))
    w, h = p["width"], p["height"]
    if w is not None and h is not None and 0 < w <= MAX_SIDE_PX and 0 < h <= MAX_SIDE_PX and w * h > MAX_FRAME_PX:
        problems.append(("width", f"width x height = {w} x {h} = {w * h} px is more than {MAX_FRAME_PX} px "
                                  "(2**23; the model holds about 70 bytes a pixel)"))
    if p["fov_deg"] is not None and not 0.0 < p["fov_deg"] < 180.0:
        problems.append(("fov_deg", f"must be in (0, 180) deg, got {p['fov_deg']!r}"))
    if p["ref_lead"] is not None and p["ref_lead"] < 0.0:
        problems.append(("ref_lead", f"must be >= 0 s, got {p['ref_lead']!r}"))
    if p["noise_sigma"] is not None and p["noise_sigma"] < 0.0:
        problems.append(("noise_sigma", f"must be >= 0, got {p['noise_sigma']!r}"))
    if p["target_intensity"] is not None and not 0.0 <= p["target_intensity"] <= 255.0:
        problems.append(("target_intensity", f"must be in [0, 255], got {p['target_intensity']!r}"))
    vf = p["video_file"]
    if vf and not vf.lower().endswith(".mp4"):
        problems.append(("video_file", f"must end in .mp4, got {vf!r}"))
    if problems:
        raise ParameterError(problems, where=where)
    return p
