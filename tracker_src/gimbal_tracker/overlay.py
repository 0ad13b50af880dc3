"""What the inspection video shows on each camera frame, and where.

On the frame itself, the thesis's overlays (Figure 4.10) and the tracker's
results:

* a red point in an 80 x 80 px black square: the view centre (boresight);
* a green 60 x 60 px square: the track gate, the window the detector
  searched around the filter's prediction (none in a whole-frame search);
* a magenta cross open in the middle: the detection (the blob's centroid),
  which leaves the 2-3 px aircraft visible;
* a blue circle: the Kalman filter's estimate at the frame time.

In the corners: the zoom inset (top right: the gate's pixels magnified 4 x,
nearest-neighbour, their contrast about the window's median raised 3 x, so
a faint sub-pixel aircraft shows; with the same marks), the readout (bottom left: time and
frame, the gimbal's encoder angles, the ship's attitude, the pointing error,
the track state) and the legend of the marks (bottom right).

The pointing error shown is the angle between the line of sight (the
camera's boresight, from the attitude the tracker formed from its inputs)
and the direction of the filter's estimate at the frame time: what the
tracker knows of its error. The scenario's ``pointing_error`` compares the
LOS with the true target instead. The readout also gives the detection's
distance from the image centre (px), the tracker's ``pixel_err`` output.

The corners are placed for the 1080 x 800 camera; a smaller camera gets the
parts that fit. The legend is the same on every frame and is drawn once.
"""
import math

import cv2
import numpy as np

from .canvas import Canvas, text_width
from .detect import gate_window

RED, GREEN, BLACK, WHITE = (255, 0, 0), (0, 255, 0), (0, 0, 0), (255, 255, 255)
MAGENTA, BLUE, SKY, PANEL = (255, 0, 255), (0, 120, 255), (205, 205, 205), (40, 40, 40)

#: Side of the black square around the view centre (px, the thesis's 80).
SQUARE = 80
#: Gap between the corners' parts and the frame's edges (px, even: chroma-aligned).
MARGIN = 8
#: Text scale, line pitch and padding (px) of the panels.
SCALE, PITCH, PAD = 0.45, 17, 6
#: Magnification of the zoom inset, and its largest side (px): a larger gate is magnified less.
ZOOM, INSET_SIDE = 4, 240
#: Contrast gain of the inset about its window's median grey level.
INSET_CONTRAST = 3

STATE_NAMES = ("ACQUIRING", "TRACKING", "LOST")

#: The legend: (mark, text).
LEGEND = (
    ("centre", "view centre (boresight), 80 px square"),
    ("gate", "track gate: where the detector looked"),
    ("detection", "detection: centroid of the blob"),
    ("estimate", "Kalman estimate at the frame time"),
)

#: Lines as wide as the readout's widest, which fix its panel's width.
_WIDEST = ("gimbal encoders  eta +888.88 deg   eps +888.88 deg",
           "ship  roll +888.88   pitch +888.88   yaw +888.88 deg",
           "LOS to estimate 8888.88 mrad    detection off centre 8888.8 px",
           "TRACKING: no detection for 88 frame(s), predicting")


def state_line(info):
    """The readout's track-state line: the state and what this frame's search gave."""
    state, det = info["state"], info["detection"]
    name = STATE_NAMES[state]
    if state == 1:
        if not det.found:
            return f"{name}: no detection for {info['misses']} frame(s), predicting"
        return f"{name}: detected in the gate" if info["gate"] is not None else \
            f"{name}: found in the whole frame, filter (re)started"
    return f"{name}: searching the whole frame"


def pointing_error_mrad(attitude, direction):
    """Angle (mrad) between the boresight (camera +x: ``attitude[:, 0]`` in earth axes) and ``direction``."""
    bx, by, bz = (float(attitude[i][0]) for i in range(3))
    dx, dy, dz = (float(c) for c in direction)
    cross = math.sqrt((by * dz - bz * dy) ** 2 + (bz * dx - bx * dz) ** 2 + (bx * dy - by * dx) ** 2)
    return 1e3 * math.atan2(cross, bx * dx + by * dy + bz * dz)


def readout_lines(info, camera):
    """The readout's lines (time, angles, pointing error, state) of one frame."""
    roll, pitch, yaw, eta, eps = (_deg(a) for a in info["angles"])
    det = info["detection"]
    if info["estimate"] is not None:
        err = f"LOS to estimate {pointing_error_mrad(info['attitude'], info['estimate']):.2f} mrad"
    else:
        err = "LOS to estimate: no estimate yet"
    if det.found:
        err += f"    detection off centre {math.hypot(det.u - camera.cx, det.v - camera.cy):.1f} px"
    return (f"t = {info['t']:.2f} s    frame {info['frame']}",
            f"gimbal encoders  eta {eta} deg   eps {eps} deg",
            f"ship  roll {roll}   pitch {pitch}   yaw {yaw} deg",
            err,
            state_line(info))


def _deg(angle_rad):
    """Signed degrees with two decimals, never "-0.00"."""
    s = f"{math.degrees(angle_rad):+.2f}"
    return "+0.00" if s == "-0.00" else s


def _even(n):
    return n + n % 2


class Annotator:
    """Draws a camera frame with its marks, zoom inset, readout and legend on a :class:`.canvas.Canvas`.

    Parameters
    ----------
    camera : Camera
        The tracker's camera (frame size, and the pixel of the estimate's direction).
    gate_size : int
        The track gate's side (px).

    Attributes
    ----------
    inset : tuple of int or None
        ``(x0, y0, side)`` of the inset's picture (px, top right), ``None`` if it does not fit.
    readout, legend : tuple of int or None
        ``(x0, y0, x1, y1)`` of the two panels (bottom left, bottom right), ``None`` if one does not fit.
    """

    def __init__(self, camera, gate_size):
        self.camera, self.gate_size = camera, gate_size
        w, h = self.width, self.height = camera.width, camera.height
        self.zoom = max(1, min(ZOOM, INSET_SIDE // gate_size))
        side = gate_size * self.zoom
        fits = gate_size <= min(w, h) and side + 2 * MARGIN + 22 <= h and side + 2 * MARGIN <= w
        self.inset = (w - MARGIN - side, MARGIN, side) if fits else None
        rw = _even(2 * PAD + max(text_width(s, SCALE) for s in _WIDEST))
        rh = _even(2 * PAD + PITCH * 5)
        lw = _even(2 * PAD + 34 + max(text_width(s, SCALE) for _, s in LEGEND))
        lh = _even(2 * PAD + PITCH * len(LEGEND))
        ry, ly = (h - MARGIN - rh) // 2 * 2, (h - MARGIN - lh) // 2 * 2     # bottoms aligned, even
        self.readout = (MARGIN, ry, MARGIN + rw, ry + rh) if MARGIN + rw <= w and ry >= 0 else None
        self.legend = (w - MARGIN - lw - w % 2, ly, w - MARGIN - w % 2, ly + lh)
        if self.legend[0] < (self.readout[2] + MARGIN if self.readout else 0) or ly < 0:
            self.legend = None
        self._legend_planes = self._draw_legend(lw, lh) if self.legend else None
        self._widths = {}

    # ------------------------------------------------------------ once
    @staticmethod
    def _draw_legend(w, h):
        c = Canvas.blank(w, h)
        c.fill(0, 0, w, h, PANEL)
        for i, (kind, text) in enumerate(LEGEND):
            base = PAD + PITCH * i + 12
            _symbol(c, kind, PAD, base - 11)
            c.text(PAD + 34, base, text, scale=SCALE)
        return c.y, c.u, c.v

    def _text_width(self, s):
        w = self._widths.get(s)
        if w is None:
            w = self._widths[s] = text_width(s, SCALE)
        return w

    # ------------------------------------------------------------ each frame
    def draw(self, canvas, frame, info):
        """Draw ``frame`` and what the tracker made of it (``info``, the model's ``frame_sink`` record)."""
        canvas.load(frame)
        cam = self.camera
        h, w = frame.shape
        det, gate, size = info["detection"], info["gate"], info["gate_size"]
        est = None
        if info["estimate"] is not None:
            u, v, front = cam.earth_to_pixel(info["attitude"], info["estimate"])
            est = (float(u), float(v)) if bool(front) else None
        # The inset's pixels, taken before anything is drawn over them: the gate,
        # else the detection (a whole-frame search), else a lost track's estimate.
        focus, label = None, "no gate: searching the whole frame"
        if gate is not None:
            focus, label = gate, "track gate"
        elif det.found:
            focus, label = (det.u, det.v), "around the detection"
        elif est is not None and 0 <= est[0] < w and 0 <= est[1] < h:
            focus, label = est, "around the estimate"
        source = None
        if self.inset is not None and focus is not None:
            sx = min(max(int(math.floor(focus[0] - 0.5 * size + 0.5)), 0), w - size)
            sy = min(max(int(math.floor(focus[1] - 0.5 * size + 0.5)), 0), h - size)
            source = (sx, sy, canvas.y[sy:sy + size, sx:sx + size].copy())

        # The thesis's overlays, then the tracker's marks.
        square = gate_window((cam.cx, cam.cy), SQUARE, w, h)
        if square is not None:
            canvas.rectangle(square[0], square[1], square[2] - 1, square[3] - 1, BLACK)
        canvas.circle(cam.cx, cam.cy, 1.5, RED, -1)
        if gate is not None:
            window = gate_window(gate, size, w, h)
            if window is not None:
                canvas.rectangle(window[0], window[1], window[2] - 1, window[3] - 1, GREEN)
        if det.found:
            canvas.cross(det.u, det.v, 8, 14, MAGENTA)
        if est is not None:
            canvas.circle(est[0], est[1], 6, BLUE)

        if self.inset is not None:
            self._inset(canvas, source, label, gate is not None, det, est)
        if self.readout is not None:
            x0, y0, x1, y1 = self.readout
            canvas.fill(x0, y0, x1, y1, PANEL)
            for i, line in enumerate(readout_lines(info, cam)):
                canvas.text(x0 + PAD, y0 + PAD + PITCH * i + 12, line, scale=SCALE)
        if self.legend is not None:
            x0, y0, x1, y1 = self.legend
            ly, lu, lv = self._legend_planes
            canvas.y[y0:y1, x0:x1] = ly
            canvas.u[y0 // 2:y1 // 2, x0 // 2:x1 // 2] = lu
            canvas.v[y0 // 2:y1 // 2, x0 // 2:x1 // 2] = lv

    def _inset(self, canvas, source, label, is_gate, det, est):
        x0, y0, side = self.inset
        z, cam = self.zoom, self.camera
        canvas.rectangle(x0 - 1, y0 - 1, x0 + side, y0 + side, GREEN if is_gate else WHITE)
        if source is None:
            canvas.fill(x0, y0, x0 + side, y0 + side, PANEL)
        else:
            sx, sy, pixels = source
            pixels = pixels.astype(np.int16)
            median = int(np.median(pixels))
            pixels = np.clip(median + INSET_CONTRAST * (pixels - median), 16, 235).astype(np.uint8)
            cv2.resize(pixels, (side, side), dst=canvas.y[y0:y0 + side, x0:x0 + side],
                       interpolation=cv2.INTER_NEAREST)
            canvas.u[y0 // 2:(y0 + side + 1) // 2, x0 // 2:(x0 + side + 1) // 2] = 128
            canvas.v[y0 // 2:(y0 + side + 1) // 2, x0 // 2:(x0 + side + 1) // 2] = 128
            n = self.gate_size

            def at(p):
                """The inset point of a frame point, or None outside the inset's pixels."""
                if p is None or not (sx - 0.5 <= p[0] < sx + n - 0.5 and sy - 0.5 <= p[1] < sy + n - 0.5):
                    return None
                return x0 + (p[0] - sx + 0.5) * z - 0.5, y0 + (p[1] - sy + 0.5) * z - 0.5

            centre = at((cam.cx, cam.cy))
            if centre is not None:
                canvas.circle(*centre, 0.75 * z + 1, RED, -1)
            mark = at((det.u, det.v)) if det.found else None
            if mark is not None:
                canvas.cross(*mark, 6 * z, 9 * z, MAGENTA, 2)
            mark = at(est)
            if mark is not None:
                canvas.circle(*mark, 4.5 * z, BLUE, 2)
        text = f"{label}, {z}x, contrast {INSET_CONTRAST}x" if source is not None else label
        lx = max(0, x0 + side + 1 - self._text_width(text) - 2 * PAD)
        ly = y0 + side + 2
        canvas.fill(lx, ly, x0 + side + 1, ly + 20, PANEL)
        canvas.text(lx + PAD, ly + 14, text, scale=SCALE)


def _symbol(canvas, kind, x, y):
    """The legend's mark ``kind`` on a sky-grey 26 x 14 px tile whose top-left corner is ``(x, y)``."""
    canvas.fill(x, y, x + 26, y + 14, SKY)
    cx, cy = x + 12.5, y + 6.5
    if kind == "centre":
        canvas.rectangle(x + 6, y + 1, x + 19, y + 12, BLACK)
        canvas.circle(cx, cy, 1.5, RED, -1)
    elif kind == "gate":
        canvas.rectangle(x + 6, y + 1, x + 19, y + 12, GREEN)
    elif kind == "detection":
        canvas.cross(cx, cy, 2.5, 6.5, MAGENTA)
    else:
        canvas.circle(cx, cy, 5.0, BLUE)
