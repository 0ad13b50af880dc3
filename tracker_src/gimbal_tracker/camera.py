"""Pinhole model of the tracking camera on the inner gimbal (thesis Chapter 4).

The camera frame is the inner-gimbal frame ``I``: the boresight is ``+x_I``,
image right (``+u``) is ``+y_I`` and image down (``+v``) is ``+z_I``. The
camera sits at the gimbal pivot, which is the earth origin (lever arms are
ignored), so an earth position and the direction to it only differ by a norm.

Pixel coordinates are continuous with pixel centres at integer indices: pixel
``(i, j)`` (column, row) covers ``[i - 0.5, i + 0.5) x [j - 0.5, j + 0.5)``,
and the principal point is the image centre ``((W - 1)/2, (H - 1)/2)``. The
field of view is measured across the shorter image side, edge to edge (VRML's
``Viewpoint.fieldOfView`` convention, docs/MODEL.md "Reading the thesis"), so for
the default 1080 x 800 px camera with 45 deg, ``f = 400 / tan(22.5 deg)``
``= 400 (sqrt 2 + 1) ~ 965.7 px``.

All functions are vectorised over leading axes: directions are ``(..., 3)``
arrays, pixel coordinates ``(...)`` arrays. Attitudes ``R_eI`` (inner-gimbal
components to earth components) come from
:func:`gimbal_plant.kinematics.inner_attitude`; any 3 x 3 array-like is taken.
"""
import math
from dataclasses import dataclass

import numpy as np

from gimbal_common.errors import ParameterError

from .params import DEFAULTS


@dataclass(frozen=True)
class Camera:
    """Ideal pinhole camera (no distortion), square pixels.

    Parameters
    ----------
    width, height : int
        Image size (px). Defaults (the tracker's parameters) are the thesis's 1080 x 800.
    fov_deg : float
        Field of view across the shorter image side (deg), ``0 < fov < 180``.
    """

    width: int = DEFAULTS["width"]
    height: int = DEFAULTS["height"]
    fov_deg: float = DEFAULTS["fov_deg"]

    def __post_init__(self):
        problems = []
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                problems.append((name, f"must be an integer number of pixels, got {value!r}"))
            elif value <= 0:
                problems.append((name, f"must be positive, got {value}"))
        fov = self.fov_deg
        if isinstance(fov, bool) or not isinstance(fov, (int, float, np.floating, np.integer)):
            problems.append(("fov_deg", f"must be a real number, got {fov!r}"))
        elif not (0.0 < float(fov) < 180.0):
            problems.append(("fov_deg", f"must lie in (0, 180) deg, got {fov!r}"))
        if problems:
            raise ParameterError(problems, where="Camera")

    @property
    def f(self):
        """Focal length (px): half the shorter side over ``tan(fov / 2)``."""
        return 0.5 * min(self.width, self.height) / math.tan(math.radians(self.fov_deg) / 2.0)

    @property
    def cx(self):
        """Principal point column (px), the image centre ``(W - 1) / 2``."""
        return 0.5 * (self.width - 1)

    @property
    def cy(self):
        """Principal point row (px), the image centre ``(H - 1) / 2``."""
        return 0.5 * (self.height - 1)

    @property
    def shape(self):
        """``(height, width)``: the NumPy shape of a frame."""
        return (self.height, self.width)

    def project(self, d_cam):
        """Pixel coordinates of camera-frame directions.

        Parameters
        ----------
        d_cam : array_like, shape (..., 3)
            Directions (or positions, any scale) in camera components.

        Returns
        -------
        u, v : ndarray
            Column and row (px); NaN where the direction is not in front.
        in_front : ndarray of bool
            ``x > 0`` (strictly in front of the camera's centre).
        """
        d = np.asarray(d_cam, dtype=float)
        x, y, z = d[..., 0], d[..., 1], d[..., 2]
        in_front = x > 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(in_front, self.f / np.where(in_front, x, 1.0), np.nan)
        return self.cx + scale * y, self.cy + scale * z, in_front

    def unproject(self, u, v):
        """Unit camera-frame directions through pixel coordinates ``(u, v)``.

        Returns
        -------
        ndarray, shape (..., 3)
            ``(f, u - cx, v - cy)`` normalised; always in front (``x > 0``).
        """
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        u, v = np.broadcast_arrays(u, v)
        d = np.stack([np.full(u.shape, self.f), u - self.cx, v - self.cy], axis=-1)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def earth_to_pixel(self, R_eI, p_e):
        """Pixel coordinates of earth-frame positions or directions.

        Parameters
        ----------
        R_eI : array_like, shape (3, 3)
            Camera (inner-gimbal) attitude, inner components to earth components.
        p_e : array_like, shape (..., 3)
            Positions relative to the pivot (m) or directions, earth frame.

        Returns
        -------
        u, v, in_front
            As :meth:`project`.
        """
        r = np.asarray(R_eI, dtype=float)
        # Row vectors: d_cam = R_eI^T p_e, i.e. p_e @ R_eI.
        return self.project(np.asarray(p_e, dtype=float) @ r)

    def pixel_to_earth(self, R_eI, u, v):
        """Unit earth-frame directions of the rays through pixels ``(u, v)``.

        Returns
        -------
        ndarray, shape (..., 3)
            ``R_eI @ unproject(u, v)``.
        """
        r = np.asarray(R_eI, dtype=float)
        return self.unproject(u, v) @ r.T

    def in_image(self, u, v):
        """Whether continuous pixel coordinates fall on the sensor (bool array)."""
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        return (u >= -0.5) & (u < self.width - 0.5) & (v >= -0.5) & (v < self.height - 0.5)
