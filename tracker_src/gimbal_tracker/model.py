"""The Tracker model the FMU wraps: camera frame -> detection -> Kalman filter -> references.

A :class:`gimbal_common.block_model.BlockModel`, like every block's model.

One :meth:`TrackerModel.step` is one camera frame (the FMU's communication
step is the frame period, 0.02 s at 50 Hz), taken at the step's start time
``t`` with the inputs sampled there:

1. the camera attitude ``R_eI`` from the base attitude and the encoder
   angles (:func:`gimbal_plant.kinematics.inner_attitude`, the full chain
   yaw, pitch, roll, eta, eps), so base motion moves the image;
2. the frame rendered (:mod:`.render`) with the true target position and
   velocity (inputs from the Environment block; they reach the camera only
   as pixels);
3. the filter predicted to ``t`` and its prediction projected with ``R_eI``
   to the gate centre (inertial prediction, so the gimbal's own motion does
   not move the gate off the target); detection in the gate while tracking,
   in the whole frame while acquiring or after a loss (:mod:`.detect`);
4. a detection converted to an earth direction with the same ``R_eI`` and to
   the picture plane (:func:`.estimate.plane_from_direction`): the filter's
   measurement is inertial;
5. the outputs, which belong to ``t + h`` (FMI: after ``doStep(t, h)``): the
   estimate propagated to ``t + h``, and the references pointing at the
   prediction for ``t + h + ref_lead`` with the base attitude at ``t``.
   Processing one frame therefore costs one frame of latency, as on a real
   tracker.

Track states (output ``track_state``, the Enumeration :data:`TRACK_STATES`):
acquiring (0: no track yet), tracking (1: a detection within the last
``coast_frames`` frames), lost (2: searching the whole frame again). The
flags ``detected`` and ``locked`` (tracking) are Booleans and ``frame`` an
Integer count. Until the first detection the references hold the encoder
angles at initialisation; after a loss they hold the last estimate.
"""
import math
from collections.abc import Sequence

import numpy as np

from gimbal_common.enumerations import Enumeration
from gimbal_plant.kinematics import inner_attitude

from .camera import Camera
from .detect import detect
from .estimate import PlaneTracker, direction_from_plane, plane_from_direction
from .geometry import GeometryError, pointing_references
from .params import validate
from .render import render
from .scene import Scene

#: The track states: the ``track_state`` output's items (value = position).
TRACK_STATES = Enumeration("TrackState", (
    ("acquiring", "no track yet: searching the whole frame"),
    ("tracking", "a detection within the last coast_frames frames; the gate follows the prediction"),
    ("lost", "coast_frames frames without a detection: searching the whole frame again"),
), "state of the tracker's track logic")
ACQUIRING, TRACKING, LOST = (TRACK_STATES.value(n) for n in ("acquiring", "tracking", "lost"))

#: (name, unit, description) of the inputs, in :meth:`TrackerModel.step` order.
INPUTS = (
    ("roll", "rad", "base roll angle phi (from the Environment block)"),
    ("pitch", "rad", "base pitch angle theta"),
    ("yaw", "rad", "base yaw angle psi"),
    ("eta", "rad", "outer encoder angle (from the plant)"),
    ("eps", "rad", "inner encoder angle (from the plant)"),
    ("target_x", "m", "true target position, earth x (forward); used only to render the frame"),
    ("target_y", "m", "true target position, earth y (starboard); rendering only"),
    ("target_z", "m", "true target position, earth z (down); rendering only"),
    ("target_vx", "m/s", "true target velocity, earth x; orients the rendered aircraft"),
    ("target_vy", "m/s", "true target velocity, earth y; rendering only"),
    ("target_vz", "m/s", "true target velocity, earth z; rendering only"),
)

#: (name, unit, description[, kind]) of the outputs, in :attr:`TrackerModel.y` order;
#: kind (default "real"): "boolean", "integer" or an Enumeration.
OUTPUTS = (
    ("eta_ref", "rad", "outer position reference (exact yaw-then-pitch pointing at the prediction)"),
    ("eps_ref", "rad", "inner position reference"),
    ("est_x", "m", "estimated target position on the picture plane, starboard (thesis x)"),
    ("est_y", "m", "estimated target position on the picture plane, up (thesis y)"),
    ("est_vx", "m/s", "estimated target velocity on the picture plane, starboard"),
    ("est_vy", "m/s", "estimated target velocity on the picture plane, up"),
    ("est_px", "m", "the estimate as an earth point (picture plane at plane_range), x"),
    ("est_py", "m", "the estimate as an earth point, y"),
    ("est_pz", "m", "the estimate as an earth point, z (down)"),
    ("pixel_err_u", "1", "detected target centroid minus image centre, px, right (0 without detection)"),
    ("pixel_err_v", "1", "detected target centroid minus image centre, px, down (0 without detection)"),
    ("pixel_err", "1", "distance of the detected centroid from the image centre, px (0 without detection)"),
    ("detected", "1", "true when the frame gave a detection", "boolean"),
    ("track_state", "1", "state of the track logic", TRACK_STATES),
    ("locked", "1", "true while tracking", "boolean"),
    ("frame", "1", "frames processed", "integer"),
)

INPUT_NAMES = tuple(v[0] for v in INPUTS)
OUTPUT_NAMES = tuple(v[0] for v in OUTPUTS)


def _zero(row):
    """An output's value before any frame: 0.0, False, 0, or an Enumeration's first item (acquiring)."""
    kind = row[3] if len(row) > 3 else "real"
    return {"real": 0.0, "boolean": False, "integer": 0}[kind] if isinstance(kind, str) else 0


#: The outputs before anything is known: zeros, no detection, acquiring, frame 0.
_NOTHING = tuple(_zero(row) for row in OUTPUTS)


class TrackerModel:
    """Camera, detector, Kalman filter and track logic of the tracker block.

    Parameters
    ----------
    params : dict, optional
        Overrides of :data:`gimbal_tracker.params.PARAMETERS`.
    frame_sink : callable, optional
        Called as ``frame_sink(frame, info)`` after every processed frame
        (the FMU's video writer, :mod:`.recording`); ``info`` is a dict:
        ``t`` and ``h`` (frame time and period, s), ``frame`` (frames taken,
        this one included), ``angles`` (the inputs roll, pitch, yaw, eta,
        eps, rad), ``attitude`` (``R_eI``), ``gate`` (the searched gate's
        centre, px, or ``None`` for a whole-frame search), ``gate_size``,
        ``detection`` (:class:`.detect.Detection`), ``state`` (after this
        frame), ``misses`` (consecutive frames without a detection) and
        ``estimate`` (the filter's position at ``t`` as an earth direction,
        or ``None`` before the first detection). The frame buffer is reused
        for the next frame.

    Attributes
    ----------
    y : tuple
        Outputs in :data:`OUTPUT_NAMES` order: floats, then ``detected``
        (bool), ``track_state`` (int, :data:`TRACK_STATES`), ``locked``
        (bool) and ``frame`` (int).
    frame : ndarray
        The last rendered frame (uint8, height x width).
    """

    def __init__(self, params=None, frame_sink=None):
        self.p = p = validate(params)
        self.camera = Camera(p["width"], p["height"], p["fov_deg"])
        self.scene = Scene(seed=p["seed"], noise_sigma=p["noise_sigma"], n_clouds=p["n_clouds"],
                           n_buildings=p["n_buildings"], target_intensity=p["target_intensity"])
        self.frame = np.empty(self.camera.shape, dtype=np.uint8)
        self.filter = None            # PlaneTracker, made at the first step (dt = step size)
        self.state = ACQUIRING
        self.misses = 0
        self.n_frames = 0
        self.hold = None              # (eta_ref, eps_ref) before the first lock
        self.frame_sink = frame_sink
        self.y = _NOTHING

    def __getstate__(self):           # the frame sink (a video writer) is not state
        d = dict(self.__dict__)
        d["frame_sink"] = None
        return d

    # ------------------------------------------------------------------
    def _make_filter(self, dt):
        p = self.p
        return PlaneTracker(dt=dt, D=p["plane_range"], P0=(p["P0_pos"],) * 2 + (p["P0_vel"],) * 2,
                            Q=(p["Q_pos"],) * 2 + (p["Q_vel"],) * 2, R=(p["R_pos"],) * 2)

    def observe(self, t: float, u: Sequence[float]) -> tuple:
        """Outputs before the first frame: hold the encoder angles of ``u``, nothing estimated.

        ``t`` (s) does not enter: no frame is taken.
        """
        if self.hold is None:
            self.hold = (u[3], u[4])
        self.y = (self.hold[0], self.hold[1]) + _NOTHING[2:]
        return self.y

    def step(self, t: float, h: float, u: Sequence[float]) -> tuple:
        """Process the frame at ``t``; the outputs belong to ``t + h``.

        Parameters
        ----------
        t : float
            Frame time (s).
        h : float
            Frame period = communication step (s).
        u : sequence of float
            Inputs in :data:`INPUT_NAMES` order, sampled at ``t``: base angles
            and encoder angles (rad), true target position (m) and velocity (m/s).

        Returns
        -------
        tuple
            Outputs in :data:`OUTPUT_NAMES` order (also ``self.y``; types as there).
        """
        roll, pitch, yaw, eta, eps = u[0], u[1], u[2], u[3], u[4]
        if self.hold is None:
            self.hold = (eta, eps)
        r = np.array(inner_attitude(yaw, pitch, roll, eta, eps))
        cam = self.camera
        render(self.scene, cam, r, np.array(u[5:8], dtype=float), np.array(u[8:11], dtype=float),
               self.n_frames, out=self.frame)
        kf = self.filter
        if kf is not None and abs(kf.dt - h) > 1e-9 * h:
            kf.set_step(h)            # a different frame period (not rounding of the same one)
        gate = None
        if kf is not None and self.state == TRACKING:   # a lost track's filter holds still
            kf.predict()
            gu, gv, front = cam.earth_to_pixel(r, kf.predicted_direction(0.0))
            if bool(front):
                gate = (float(gu), float(gv))
        det = detect(self.frame, gate_center=gate, gate_size=self.p["gate_size"])
        z = None
        if det.found:
            d_e = cam.pixel_to_earth(r, det.u, det.v)
            try:
                z = plane_from_direction(d_e, self.p["plane_range"])
            except GeometryError:
                z = None              # a detection behind the picture plane cannot be measured
        if z is not None:
            if kf is None or self.state != TRACKING:
                kf = self._make_filter(h)
                kf.start(z)
            else:
                kf.update(z)
            self.state, self.misses = TRACKING, 0
        elif self.state == TRACKING:
            self.misses += 1
            if self.misses >= self.p["coast_frames"]:
                self.state = LOST
        self.filter = kf
        self.n_frames += 1
        if self.frame_sink is not None:
            self.frame_sink(self.frame, {
                "t": t, "h": h, "frame": self.n_frames, "angles": (roll, pitch, yaw, eta, eps), "attitude": r,
                "gate": gate, "gate_size": self.p["gate_size"], "detection": det, "state": self.state,
                "misses": self.misses, "estimate": None if kf is None else kf.predicted_direction(0.0)})
        return self._outputs(h, roll, pitch, yaw, eta, det if z is not None else None)

    def _outputs(self, h, roll, pitch, yaw, eta, det):
        kf, p = self.filter, self.p
        if kf is None:
            eta_ref, eps_ref = self.hold
            est = (0.0,) * 7
        else:
            lead = h if self.state == TRACKING else 0.0   # a lost track holds its last estimate
            x, y = kf.predicted_position(lead)              # floats
            vx, vy = float(kf.x[2]), float(kf.x[3])
            px, py, pz = p["plane_range"], x, -y
            est = (x, y, vx, vy, px, py, pz)
            ahead = kf.predicted_position(lead + (p["ref_lead"] if self.state == TRACKING else 0.0))
            eta_ref, eps_ref = pointing_references(direction_from_plane(*ahead, p["plane_range"]),
                                                   yaw, pitch, roll, eta_now=eta)
        if det is not None:
            du, dv = float(det.u) - self.camera.cx, float(det.v) - self.camera.cy
            pix = (du, dv, math.hypot(du, dv), True)
        else:
            pix = (0.0, 0.0, 0.0, False)
        self.y = (eta_ref, eps_ref) + est + pix + (self.state, self.state == TRACKING, self.n_frames)
        return self.y
