"""Drawing on the encoder's own picture: the Y, U and V planes of a 4:2:0 frame.

The camera frame is monochrome and its annotations are a few small marks, so
the video's picture is made in the encoder's format directly: the frame's
grey levels become the luma plane (BT.601 limited range, Y = 16 + 219 g / 255)
and the chroma planes start neutral (128); a coloured mark is drawn with its
luma on the Y plane and its chroma on the half-resolution U and V planes.
This spares converting a whole colour copy of every frame (a BGR copy and
its conversion to 4:2:0 cost about 1 ms a frame at 1080 x 800 px).

Coordinates are luma pixels, continuous with pixel centres at integers
(as :mod:`.camera`); chroma sample ``i`` covers luma pixels ``2i`` and
``2i + 1``, so a luma coordinate ``x`` is the chroma coordinate
``(x - 0.5) / 2``.
"""
import cv2
import numpy as np

from gimbal_common.errors import ParameterError

#: Sub-pixel bits of OpenCV's drawing coordinates.
_SHIFT = 4
_ONE = 1 << _SHIFT

#: Text font (OpenCV's Hershey simplex, anti-aliased on the luma plane only).
FONT = cv2.FONT_HERSHEY_SIMPLEX


def yuv(rgb):
    """BT.601 limited-range ``(Y, U, V)`` of an 8-bit ``(R, G, B)`` colour (ints, 0..255 in)."""
    r, g, b = (c / 255.0 for c in rgb)
    y = 0.299 * r + 0.587 * g + 0.114 * b
    return (int(round(16 + 219 * y)), int(round(128 + 224 * 0.564 * (b - y))),
            int(round(128 + 224 * 0.713 * (r - y))))


def luma(grey):
    """Luma (limited range) of a grey level 0..255."""
    return int(round(16 + 219 * grey / 255.0))


class Canvas:
    """A 4:2:0 picture to draw on, as three ``uint8`` plane arrays.

    Parameters
    ----------
    y : ndarray
        Luma plane ``(H, W)``, H and W even (rows may be strided, as an
        encoder's frame buffer is).
    u, v : ndarray
        Chroma planes ``(H / 2, W / 2)``.

    Notes
    -----
    Colours are ``(R, G, B)`` tuples; each is converted once and cached.
    Lines and outlines are 1 px on the luma plane; on the chroma planes they
    cover the 2 x 2 blocks they cross, which is how 4:2:0 shows a thin
    coloured line in any case.
    """

    def __init__(self, y, u, v):
        h, w = y.shape
        if h % 2 or w % 2 or u.shape != (h // 2, w // 2) or v.shape != u.shape:
            raise ParameterError([("planes", f"need an even luma plane and two half-size chroma planes, got "
                                             f"{y.shape}, {u.shape}, {v.shape}")], where="Canvas")
        self.y, self.u, self.v = y, u, v
        self.height, self.width = h, w
        self._colours = {}

    @classmethod
    def blank(cls, width, height):
        """A canvas on its own arrays (tests and pictures; the video draws on the encoder's frame)."""
        return cls(np.zeros((height, width), np.uint8), np.full((height // 2, width // 2), 128, np.uint8),
                   np.full((height // 2, width // 2), 128, np.uint8))

    def _yuv(self, rgb):
        c = self._colours.get(rgb)
        if c is None:
            c = self._colours[rgb] = yuv(rgb)
        return c

    # ------------------------------------------------------------ the picture
    def load(self, frame):
        """Start from a monochrome ``uint8`` frame: its grey levels as luma, no colour.

        A frame one pixel narrower or shorter than the canvas (an odd camera
        size) has its last column or row repeated.
        """
        fh, fw = frame.shape
        if not (0 <= self.height - fh <= 1 and 0 <= self.width - fw <= 1):
            raise ParameterError([("frame", f"is {fw} x {fh} px, the canvas {self.width} x {self.height}")],
                                 where="Canvas.load")
        cv2.convertScaleAbs(frame, dst=self.y[:fh, :fw], alpha=219.0 / 255.0, beta=16.0)
        if fw < self.width:
            self.y[:fh, fw] = self.y[:fh, fw - 1]
        if fh < self.height:
            self.y[fh] = self.y[fh - 1]
        self.u.fill(128)
        self.v.fill(128)

    # ------------------------------------------------------------ regions
    def fill(self, x0, y0, x1, y1, rgb):
        """Fill ``[x0, x1) x [y0, y1)`` with a colour."""
        y, u, v = self._yuv(rgb)
        self.y[y0:y1, x0:x1] = y
        cx0, cy0, cx1, cy1 = x0 // 2, y0 // 2, (x1 + 1) // 2, (y1 + 1) // 2   # the blocks it touches
        self.u[cy0:cy1, cx0:cx1] = u
        self.v[cy0:cy1, cx0:cx1] = v

    # ------------------------------------------------------------ marks
    def rectangle(self, x0, y0, x1, y1, rgb):
        """1 px outline on the pixels ``x0..x1``, ``y0..y1`` (inclusive, integers)."""
        y, u, v = self._yuv(rgb)
        cv2.rectangle(self.y, (x0, y0), (x1, y1), y, 1, cv2.LINE_8)
        for plane, c in ((self.u, u), (self.v, v)):
            cv2.rectangle(plane, (x0 // 2, y0 // 2), (x1 // 2, y1 // 2), c, 1, cv2.LINE_8)

    def circle(self, cx, cy, radius, rgb, thickness=1):
        """Circle of ``radius`` px around the continuous point ``(cx, cy)``; ``thickness`` -1 fills it."""
        y, u, v = self._yuv(rgb)
        cv2.circle(self.y, _fixed(cx, cy), int(round(radius * _ONE)), y, thickness, cv2.LINE_AA, _SHIFT)
        chroma = _fixed(*_to_chroma(cx, cy))
        r2 = int(round(max(radius / 2.0, 0.5) * _ONE))
        for plane, c in ((self.u, u), (self.v, v)):
            cv2.circle(plane, chroma, r2, c, thickness, cv2.LINE_8, _SHIFT)

    def line(self, p, q, rgb, thickness=1):
        """Straight line between the continuous points ``p`` and ``q``."""
        y, u, v = self._yuv(rgb)
        cv2.line(self.y, _fixed(*p), _fixed(*q), y, thickness, cv2.LINE_AA, _SHIFT)
        p2, q2 = _fixed(*_to_chroma(*p)), _fixed(*_to_chroma(*q))
        for plane, c in ((self.u, u), (self.v, v)):
            cv2.line(plane, p2, q2, c, thickness, cv2.LINE_8, _SHIFT)

    def cross(self, cx, cy, inner, outer, rgb, thickness=1):
        """Four ticks from ``inner`` to ``outer`` px around ``(cx, cy)``: a cross that leaves its centre clear."""
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            self.line((cx + dx * inner, cy + dy * inner), (cx + dx * outer, cy + dy * outer), rgb, thickness)

    def text(self, x, y, s, *, grey=255, scale=0.45):
        """Text with its baseline's left end at ``(x, y)``, in a grey level (luma only)."""
        cv2.putText(self.y, s, (int(x), int(y)), FONT, scale, luma(grey), 1, cv2.LINE_AA)


def text_width(s, scale=0.45):
    """Width (px) of ``s`` as :meth:`Canvas.text` writes it."""
    return cv2.getTextSize(s, FONT, scale, 1)[0][0]


def _fixed(x, y):
    return int(round(x * _ONE)), int(round(y * _ONE))


def _to_chroma(x, y):
    return (x - 0.5) / 2.0, (y - 0.5) / 2.0
