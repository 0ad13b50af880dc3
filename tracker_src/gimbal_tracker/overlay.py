"""The thesis's view overlays (Figure 4.10) on a colour copy of a camera frame.

A red point inside an 80 x 80 px black square marks the centre of the view
(the boresight); a 60 x 60 px green square is the track gate around the
filter's prediction. Optional lines of text (time, track state) go in the
top-left corner. Colours are OpenCV's BGR order.
"""
import cv2
import numpy as np

from gimbal_common.errors import ParameterError
from gimbal_tracker.detect import gate_window

RED, GREEN, BLACK, WHITE = (0, 0, 255), (0, 255, 0), (0, 0, 0), (255, 255, 255)


def _rectangle(img, window, colour):
    x0, y0, x1, y1 = window
    cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), colour, 1, cv2.LINE_8)


def draw_overlay(frame, gate_center=None, gate_size=60, text=(), *, square_size=80, out=None):
    """BGR copy of ``frame`` with the centre mark, the track gate and text.

    Parameters
    ----------
    frame : ndarray
        Monochrome ``uint8`` frame ``(height, width)`` (a BGR frame is copied as is).
    gate_center : (float, float) or None
        Track gate centre (px); no gate is drawn when ``None``.
    gate_size : int
        Gate side (px), the same window :func:`gimbal_tracker.detect.detect` searches.
    text : str or sequence of str
        Lines written top-left (e.g. ``"t = 1.24 s"``, ``"TRACK"``).
    square_size : int
        Side of the black square around the view centre (px).
    out : ndarray, optional
        ``uint8`` buffer ``(height, width, 3)`` to draw into (reused per frame).

    Returns
    -------
    ndarray
        The annotated BGR image (``out`` if given).
    """
    if not isinstance(frame, np.ndarray) or frame.dtype != np.uint8 or frame.ndim not in (2, 3):
        raise ParameterError([("frame", "must be a uint8 monochrome (H, W) or BGR (H, W, 3) array")],
                             where="draw_overlay")
    h, w = frame.shape[:2]
    if out is not None and (out.shape != (h, w, 3) or out.dtype != np.uint8):
        raise ParameterError([("out", f"must be a uint8 array of shape {(h, w, 3)}, got {out.dtype} {out.shape}")],
                             where="draw_overlay")
    if frame.ndim == 2:
        out = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR, dst=out)
    elif out is None:
        out = frame.copy()
    else:
        np.copyto(out, frame)
    cx, cy = 0.5 * (w - 1), 0.5 * (h - 1)
    square = gate_window((cx, cy), square_size, w, h)
    if square is not None:
        _rectangle(out, square, BLACK)
    # Red point: a 3 x 3 px disc on the centre pixel(s) (sub-pixel with 4 bits).
    cv2.circle(out, (int(round(cx * 16)), int(round(cy * 16))), 24, RED, -1, cv2.LINE_AA, 4)
    if gate_center is not None:
        gate = gate_window((float(gate_center[0]), float(gate_center[1])), gate_size, w, h)
        if gate is not None:
            _rectangle(out, gate, GREEN)
    lines = [text] if isinstance(text, str) else list(text)
    for i, line in enumerate(lines):
        org = (8, 20 + 18 * i)
        cv2.putText(out, line, org, cv2.FONT_HERSHEY_SIMPLEX, 0.5, BLACK, 1, cv2.LINE_AA)  # on the bright sky
    return out
