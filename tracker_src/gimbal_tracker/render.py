"""Synthetic view of the tracking camera (thesis Chapter 4 virtual world).

The scene is earth-fixed and re-projected every frame with the camera's
current attitude ``R_eI``, so base (ship) motion moves and rolls the picture,
which the thesis's VRML view left out (thesis Chapter 4, docs/MODEL.md). A
frame is painted in this order:

1. **Sky**: rays with earth ``z < 0``. Its brightness falls from
   ``sky_horizon`` at the horizon to ``sky_top`` at ``sky_gradient_deg``
   above it, drawn as bands of :data:`SKY_STEP` grey levels parallel to the
   horizon (the elevation of a pixel is taken as ``atan(-d / f)`` with ``d``
   its distance from the horizon line in px: exact through the principal
   point, cosmetic elsewhere). Bands are filled polygons, so the gradient
   costs a polygon fill per band rather than a per-pixel evaluation.
2. **Clouds**: soft, low-contrast blobs (sums of Gaussian puffs, brighter than
   the sky by default) at fixed earth directions; each is a precomputed
   sprite added at its projected centre (whole pixels; the sprite is not
   rotated with roll, clouds being shapeless enough not to show it).
3. **Ground**: the half-plane below the horizon, which for a pinhole camera
   is exactly a straight line, from the third row of ``R_eI``
   (:func:`horizon_line`). The pixels the horizon crosses get their exact
   ground fraction, so the horizon is placed to a small fraction of a pixel.
4. **Buildings**: boxes standing on flat ground ``camera_height_m`` below the
   camera, 1-8 km away, so always below the horizon; each is the convex hull
   of its eight projected corners, in one shade, far to near.
5. **Target**: a Cessna-172-like silhouette (:data:`AIRCRAFT_PARTS`) oriented
   by its velocity, placed at the true position and projected. At 5 km it is
   about 2 x 0.5 px, so it is drawn by area coverage
   (:func:`target_coverage`): the convex parts are sampled at 16 x 16
   points per pixel (point-in-polygon tests, not OpenCV's fill rule),
   blurred by a Gaussian optics point-spread function on a 4x grid, averaged
   over each pixel and blended over the background. The image's centroid is
   then the silhouette's area centroid, without the pixel-locking a
   sub-pixel shape sampled by whole pixels would have.
6. **Sensor noise**: additive Gaussian, see :func:`.noise.noise_bank`; when every
   level of the scene is at least ``4 sigma``, steps 1-5 paint it that much
   darker so the noise goes on in one pass.

Frames are single-channel ``uint8``: a monochrome tracking camera, as most
gimbal trackers use; it also keeps a 1080 x 800 frame near a millisecond
(bench/bench_tracker.py).
The scene and its seeded clutter are :mod:`.scene`, the sensor noise
:mod:`.noise`: the same inputs and seed always give the same frame.
"""
import math
from functools import lru_cache

import cv2
import numpy as np

from gimbal_common.errors import ParameterError

from .noise import frame_noise_offset, noise_bank, noise_shift

SKY_STEP = 3
"""Grey levels between the sky's gradient bands (hidden by the noise)."""

_SHIFT = 4              # fractional bits of cv2 polygon vertices (1/16 px)
_ONE = 1 << _SHIFT
_SKY_OVERLAP = 1.0      # px the sky is painted past the horizon (then mixed with ground)
_GROUND_OVERLAP = 0.25  # px the ground polygon reaches above the horizon
_SUPERSAMPLE = 16       # target coverage sub-pixels per pixel and axis (power of 2)
_MAX_PATCH = 1024       # largest supersampled target patch side (sub-pixels)
_JOINT_TEST_CELLS = 100_000  # sub-pixels x parts tested in one go
_PSF_GRID = 4           # sub-pixels per pixel on which the optics blur is applied
_THREE = np.array([-1.0, 0.0, 1.0])   # the pixels around a horizon crossing
_PREV8 = np.roll(np.arange(8), 1)



def _frustum(xa, ya, za, xb, yb, zb):
    """Eight corners of a tapered box between two rectangular cross-sections at ``x = xa, xb``."""
    return ([(xa, y, z) for y in ya for z in za] + [(xb, y, z) for y in yb for z in zb])


def _prism(outline, axis, lo, hi):
    """Eight corners: a quadrilateral in the plane normal to body ``axis`` (1 = y, 2 = z), extruded."""
    return [(a, t, b) if axis == 1 else (a, b, t) for t in (lo, hi) for a, b in outline]


def _aircraft_parts():
    """Convex solids of the light aircraft, body frame (m): x nose, y right wing, z down.

    Cessna-172-like, from its published overall figures: length 8.3 m, span
    11.0 m, wing area 16.2 m^2 (drawn rectangular, mean chord 1.47 m, 0.15 m
    thick, on top of the cabin), tail cone rising to a swept fin (height about
    2.6 m without the gear), horizontal tail 3.4 m x 0.95 m. Five
    eight-cornered solids, each projecting to one convex polygon. The origin
    (reference point) is put between the silhouette's area centroids seen
    from the side and from above (x), and from the side and the front (z):
    each of those views' centroids is then within 0.65 m of it (0.13 px at
    5 km), so what a 2-px image shows as its centre is the aircraft's
    position.
    """
    x0 = 2.95  # x of the spinner in the drawing's axes; the tail is at x0 - 8.3
    parts = [
        _frustum(x0, (-0.35, 0.35), (-0.30, 0.35), x0 - 3.2, (-0.55, 0.55), (-0.90, 0.60)),
        _frustum(x0 - 3.2, (-0.55, 0.55), (-0.90, 0.60), x0 - 8.3, (-0.12, 0.12), (-0.50, -0.20)),
        _prism([(x0 - 1.30, -5.5), (x0 - 1.30, 5.5), (x0 - 2.77, 5.5), (x0 - 2.77, -5.5)], 2, -1.05, -0.90),
        _prism([(x0 - 7.30, -1.7), (x0 - 7.30, 1.7), (x0 - 8.25, 1.7), (x0 - 8.25, -1.7)], 2, -0.42, -0.34),
        _prism([(x0 - 6.6, -0.50), (x0 - 8.3, -0.50), (x0 - 8.3, -2.05), (x0 - 7.7, -2.05)], 1, -0.06, 0.06),
    ]
    # drawing axes: area centroids side (x, z) = (-1.42, -0.35), top x = -0.20, front z = -0.59
    reference = np.array([-0.825, 0.0, -0.475])
    return tuple(np.array(p, dtype=float) - reference for p in parts)


AIRCRAFT_PARTS = _aircraft_parts()
"""Tuple of ``(k, 3)`` vertex arrays (m, body frame), one convex solid each."""

_AIRCRAFT_POINTS = np.concatenate(AIRCRAFT_PARTS)
_AIRCRAFT_SLICES = tuple(zip(np.cumsum([0] + [len(p) for p in AIRCRAFT_PARTS[:-1]]).tolist(),
                             np.cumsum([len(p) for p in AIRCRAFT_PARTS]).tolist()))




@lru_cache(maxsize=8)
def _cloud_sprites(scene, f_px):
    """Per cloud: ``(uint8 sprite, +1 brighter / -1 darker)`` for focal length ``f_px``."""
    sprites = []
    c = scene.clouds
    for width, contrast, aspect, puffs in zip(c["width_rad"], c["contrast"], c["aspect"], c["puffs"]):
        half_w = 0.5 * f_px * width
        half_h = half_w / aspect
        rx, ry = int(math.ceil(1.6 * half_w)) + 1, int(math.ceil(1.6 * half_h)) + 1
        xx = np.arange(-rx, rx + 1, dtype=float)[None, :] / half_w
        yy = np.arange(-ry, ry + 1, dtype=float)[:, None] / half_h
        profile = np.zeros((2 * ry + 1, 2 * rx + 1))
        for dx, dy, r in puffs:
            profile += np.exp(-0.5 * (((xx - dx) ** 2 + (yy - dy) ** 2) / r ** 2))
        profile /= profile.max()
        sprites.append((np.rint(abs(contrast) * profile).astype(np.uint8), 1 if contrast >= 0 else -1))
    return tuple(sprites)




# ----------------------------------------------------------------- polygons
def horizon_line(camera, R_eI):
    """The horizon in the image, as a signed distance ``d(u, v) = a u + b v + c`` (px).

    A ray through pixel ``(u, v)`` has earth ``z`` proportional to
    ``f R20 + R21 (u - cx) + R22 (v - cy)`` (third row of ``R_eI`` applied to
    ``(f, u - cx, v - cy)``), which is linear in ``(u, v)``: the horizon of a
    pinhole camera is a straight line. ``(a, b)`` is its unit normal pointing
    to the ground side, so ``d < 0`` is sky and ``|d|`` the distance in pixels.

    Returns
    -------
    (float, float, float) or None
        ``(a, b, c)``; ``None`` when the boresight is vertical (no horizon
        in the image: all sky if ``R20 < 0``, else all ground).
    """
    r = np.asarray(R_eI, dtype=float)
    a, b = float(r[2, 1]), float(r[2, 2])
    norm = math.hypot(a, b)
    if norm < 1e-12:
        return None
    c = (camera.f * r[2, 0] - a * camera.cx - b * camera.cy) / norm
    return a / norm, b / norm, c


def _strip(camera, line, d0, d1):
    """Fixed-point corners of the strip ``d0 <= d <= d1`` across the image.

    The strip is cut at one pixel outside the image's left and right sides
    (top and bottom for a steep horizon), so it spans no more scanlines
    than it must.
    """
    a, b, c = line
    if abs(b) >= abs(a):
        x0, x1 = -1.0, camera.width + 0.0
        pts = [(x0, (d0 - c - a * x0) / b), (x1, (d0 - c - a * x1) / b),
               (x1, (d1 - c - a * x1) / b), (x0, (d1 - c - a * x0) / b)]
    else:
        y0, y1 = -1.0, camera.height + 0.0
        pts = [((d0 - c - b * y0) / a, y0), ((d0 - c - b * y1) / a, y1),
               ((d1 - c - b * y1) / a, y1), ((d1 - c - b * y0) / a, y0)]
    return np.array([(round(x * _ONE), round(y * _ONE)) for x, y in pts], dtype=np.int32)


def _sky_and_ground(img, scene, camera, r, dark=0):
    """Paint the sky bands; return the ground strip (fixed-point corners) or ``None``.

    Each band is one quadrilateral across the image between two lines
    parallel to the horizon, so the gradient costs one polygon fill per band
    (seven with the defaults; their corners are plain Python arithmetic).
    """
    line = horizon_line(camera, r)
    if line is None:
        img.fill(int(round((scene.sky_top if r[2, 0] < 0.0 else scene.ground) - dark)))
        return None
    a, b, c = line
    h, w = img.shape
    d_corner = [a * x + b * y + c for x in (-0.5, w - 0.5) for y in (-0.5, h - 0.5)]
    d_lo, d_hi = min(d_corner) - 2.0, max(d_corner) + 2.0
    if d_lo < 0.0:
        f = camera.f
        span = scene.sky_top - scene.sky_horizon
        n = max(1, int(math.ceil(abs(span) / SKY_STEP)))
        step = math.radians(scene.sky_gradient_deg) / n
        # Band k covers elevations [k, k + 1) * step, band n everything above;
        # band 0 reaches _SKY_OVERLAP px under the horizon (the ground is mixed over it).
        lower = _SKY_OVERLAP
        for k in range(n + 1):
            upper = -f * math.tan(min((k + 1) * step, 1.5)) if k < n else -math.inf
            if lower > d_lo and upper < d_hi:
                level = (scene.sky_horizon + span * (k + 0.5) / n if k < n else scene.sky_top) - dark
                quad = _strip(camera, line, max(upper, d_lo), min(lower, d_hi))
                cv2.fillConvexPoly(img, quad, float(level), cv2.LINE_8, _SHIFT)
            if upper <= d_lo:
                break
            lower = upper
    if d_hi <= -_SKY_OVERLAP:
        return None
    return _strip(camera, line, max(d_lo, -_GROUND_OVERLAP), d_hi)


def _ground(img, level, line, strip):
    """Fill the ground, with the horizon's pixels mixed by their ground fraction.

    OpenCV's anti-aliased fill places an edge about a pixel off. Instead,
    for a horizon nearer level than 45 deg, each column's crossing row
    ``v* = -(a u + c) / b`` is computed, the pixel rows ``round(v*) - 1 ..
    round(v*) + 1`` keep their sky value (the sky was painted
    :data:`_SKY_OVERLAP` px past the horizon), the ground is filled from
    :data:`_GROUND_OVERLAP` px above the horizon, and those pixels get
    ``sky (1 - F) + ground F`` with ``F = clip(1/2 + s (v - v*), 0, 1)``, the
    fraction of the pixel's height below the horizon at its centre column
    (``s`` the side the ground is on). Each column's sum of ``F`` is exactly
    the horizon's position there; a single pixel differs from its exact area
    fraction by at most an eighth of the slope. Steep horizons swap rows and
    columns.
    """
    a, b, c = line
    h, w = img.shape
    flat = img.reshape(-1)
    by_column = abs(b) >= abs(a)
    n_along, n_across = (w, h) if by_column else (h, w)
    p, q = (a, b) if by_column else (b, a)    # d = p * along + q * across + c
    along = np.arange(n_along)
    cross = along * (-p / q) - c / q               # across-coordinate of the horizon
    near = np.rint(cross)
    across = near[:, None] + _THREE                # float rows (or columns) around it
    cov = np.clip(0.5 + math.copysign(1.0, q) * (across - cross[:, None]), 0.0, 1.0).astype(np.float32)
    np.clip(across, 0, n_across - 1, out=across)  # clipped duplicates read and get the same value
    idx = across.astype(np.int64)
    idx = idx * w + along[:, None] if by_column else along[:, None] * w + idx
    sky = flat[idx].astype(np.float32)
    cv2.fillConvexPoly(img, strip, float(level), cv2.LINE_8, _SHIFT)
    flat[idx] = np.rint(sky + cov * (np.float32(level) - sky)).astype(np.uint8)


def _clouds(img, scene, camera, r):
    if scene.n_clouds == 0:
        return
    h, w = img.shape
    f, cx, cy = camera.f, camera.cx, camera.cy
    for (x, y, z), (sprite, sign) in zip((scene.clouds["dirs"] @ r).tolist(), _cloud_sprites(scene, f)):
        if x < 0.1:            # more than 84 deg off the boresight: not in view
            continue
        sh, sw = sprite.shape
        xs, ys = round(cx + f * y / x) - sw // 2, round(cy + f * z / x) - sh // 2
        xa, ya, xb, yb = max(xs, 0), max(ys, 0), min(xs + sw, w), min(ys + sh, h)
        if xa < xb and ya < yb:
            roi = img[ya:yb, xa:xb]
            (cv2.add if sign > 0 else cv2.subtract)(roi, sprite[ya - ys:yb - ys, xa - xs:xb - xs], dst=roi)


def _buildings(img, scene, camera, r, dark=0):
    if scene.n_buildings == 0:
        return
    bld = scene.buildings
    cam = bld["corners"] @ r                          # (n, 8, 3) camera components
    x = cam[..., 0]
    # every corner within 84 deg of the boresight (so the projection is tame)
    ok = x.min(axis=1) > 0.1 * bld["reach"]
    if not ok.any():
        return
    cam, x = cam[ok], x[ok]
    scale = camera.f / x
    u = cam[..., 1] * scale + camera.cx
    v = cam[..., 2] * scale + camera.cy
    h, w = img.shape
    show = (u.max(axis=1) > -1) & (u.min(axis=1) < w) & (v.max(axis=1) > -1) & (v.min(axis=1) < h)
    if not show.any():
        return
    fixed = np.rint(np.stack([u[show], v[show]], axis=-1) * _ONE).astype(np.int32)  # (m, 8, 2)
    for quad, level in zip(fixed, bld["level"][ok][show].tolist()):
        cv2.fillConvexPoly(img, cv2.convexHull(quad), level - dark, cv2.LINE_8, _SHIFT)


# ------------------------------------------------------------------- target
def body_to_earth(vel_e):
    """Rotation ``R_eb`` of an aircraft flying along ``vel_e`` (no bank).

    Heading ``chi = atan2(vy, vx)``, flight-path angle
    ``gamma = atan2(-vz, hypot(vx, vy))`` (climb positive, earth z down);
    ``R_eb = Rz(chi) Ry(gamma)``. A zero velocity means level, heading north.
    """
    vx, vy, vz = (0.0, 0.0, 0.0) if vel_e is None else (float(x) for x in vel_e)
    chi = math.atan2(vy, vx) if (vx or vy) else 0.0
    gamma = math.atan2(-vz, math.hypot(vx, vy)) if (vx or vy or vz) else 0.0
    cc, sc, cg, sg = math.cos(chi), math.sin(chi), math.cos(gamma), math.sin(gamma)
    return np.array([[cc * cg, -sc, cc * sg],
                     [sc * cg, cc, sc * sg],
                     [-sg, 0.0, cg]])


def _fill_centres(mask, hulls, x0, y0, x1, y1):
    """Set the cells of ``mask`` whose centres (integer coordinates) lie inside any of ``hulls``.

    ``hulls`` is an ``(n, 8, 2)`` array of convex polygons (either
    orientation), shorter ones padded by repeating their last vertex (a
    zero-length edge constrains nothing); ``x0..x1, y0..y1`` bound the cells
    to test. One vectorised test: a cell is inside a polygon when it lies on
    the inner side of all its edges.
    """
    prev = hulls[:, _PREV8]
    area2 = np.sum(prev[..., 0] * hulls[..., 1] - hulls[..., 0] * prev[..., 1], axis=1)
    sign = np.sign(area2)[:, None]                 # flat outlines (0) would pass everything
    if not np.all(area2):
        hulls, prev, sign = hulls[area2 != 0.0], prev[area2 != 0.0], sign[area2 != 0.0]
    edge = (hulls - prev) * sign[..., None]
    ex, ey = edge[..., 0, None, None], edge[..., 1, None, None]
    const = ey * hulls[..., 0, None, None] - ex * hulls[..., 1, None, None]
    gx = np.arange(x0, x1 + 1, dtype=np.float64)
    gy = np.arange(y0, y1 + 1, dtype=np.float64)[:, None]
    inside = np.all(ex * gy + const >= ey * gx, axis=1)          # (n, rows, cols)
    mask[y0:y1 + 1, x0:x1 + 1] |= np.any(inside, axis=0)


def target_coverage(camera, R_eI, target_pos_e, target_vel_e, psf_px=0.0):
    """Fraction of each pixel covered by the aircraft's image.

    Parameters
    ----------
    camera : Camera
    R_eI : array_like, shape (3, 3)
        Camera attitude.
    target_pos_e, target_vel_e : array_like, shape (3,)
        Aircraft reference point (m) and velocity (m/s), earth frame.
    psf_px : float
        Gaussian point-spread function sigma (px); 0 for none.

    Returns
    -------
    (ndarray, int, int) or None
        ``(coverage, column0, row0)``: float32 coverage in [0, 1] of the patch
        whose top-left pixel is ``(column0, row0)`` (it may overhang the
        image); ``None`` when any of the aircraft is less than 1 m in front of
        the camera, or it is off the image.
    """
    r = np.asarray(R_eI, dtype=float)
    # camera components of every vertex: R_eI^T (p + R_eb b)
    cam = _AIRCRAFT_POINTS @ (body_to_earth(target_vel_e).T @ r) + np.asarray(target_pos_e, dtype=float) @ r
    depth = cam[:, :1]
    if depth.min() < 1.0:
        return None
    uv = cam[:, 1:] * (camera.f / depth) + (camera.cx, camera.cy)
    (u_lo, v_lo), (u_hi, v_hi) = uv.min(axis=0).tolist(), uv.max(axis=0).tolist()
    blur = int(math.ceil(3.0 * psf_px))          # px the optics spread the image
    i0 = math.floor(u_lo + 0.5) - 1
    j0 = math.floor(v_lo + 0.5) - 1
    nx = math.floor(u_hi + 0.5) + 2 - i0
    ny = math.floor(v_hi + 0.5) + 2 - j0
    if (i0 + nx + blur <= 0 or j0 + ny + blur <= 0 or i0 - blur >= camera.width
            or j0 - blur >= camera.height):
        return None
    if max(nx, ny) > 4 * max(camera.width, camera.height):
        return None  # absurdly close: not a tracking case
    s = _SUPERSAMPLE
    while s > 1 and s * max(nx, ny) > _MAX_PATCH:
        s //= 2
    # Sub-pixel grid: centres at integers, sub-pixel k of pixel i0 centred at
    # u = i0 - 0.5 + (k + 0.5) / s. A sub-pixel is set when its centre lies
    # inside one of the parts' convex outlines (OpenCV's polygon fill sets the
    # sub-pixels an edge touches, by a rule that depends on the edge's slope,
    # which would bias the covered area by up to a third).
    xy = ((uv - (i0 - 0.5, j0 - 0.5)) * s - 0.5).astype(np.float32)
    hi = np.zeros((ny * s, nx * s), dtype=bool)
    hulls = np.empty((len(_AIRCRAFT_SLICES), 8, 2))
    for k, (a, b) in enumerate(_AIRCRAFT_SLICES):
        hull = cv2.convexHull(xy[a:b])[:, 0, :]
        hulls[k, :len(hull)] = hull
        hulls[k, len(hull):] = hull[-1]
    # cells to test: centres within the outline's box (never outside the patch)
    x0, y0 = (math.ceil(s * (u_lo - i0 + 0.5) - 0.5), math.ceil(s * (v_lo - j0 + 0.5) - 0.5))
    x1, y1 = (math.floor(s * (u_hi - i0 + 0.5) - 0.5), math.floor(s * (v_hi - j0 + 0.5) - 0.5))
    if x0 > x1 or y0 > y1:
        return None
    if (x1 - x0 + 1) * (y1 - y0 + 1) * hulls.shape[0] <= _JOINT_TEST_CELLS:
        _fill_centres(hi, hulls, x0, y0, x1, y1)
    else:  # a near target: test each part over its own box
        for k in range(hulls.shape[0]):
            lo, up = hulls[k].min(axis=0), hulls[k].max(axis=0)
            bx0, by0 = max(math.ceil(lo[0]), 0), max(math.ceil(lo[1]), 0)
            bx1, by1 = min(math.floor(up[0]), hi.shape[1] - 1), min(math.floor(up[1]), hi.shape[0] - 1)
            if bx0 <= bx1 and by0 <= by1:
                _fill_centres(hi, hulls[k:k + 1], bx0, by0, bx1, by1)
    hi = hi.astype(np.float32)
    # Integer-factor INTER_AREA is the exact block mean (the covered fraction).
    # The optics blur acts before the pixels integrate, so it is applied on a
    # 4x grid (padded by the blur's reach): blurring the 1x coverage would
    # keep its pixel-locked centroid (a symmetric kernel preserves a sampled
    # image's centroid).
    if psf_px > 0.0:
        mid = min(s, _PSF_GRID)
        if mid < s:
            hi = cv2.resize(hi, (nx * mid, ny * mid), interpolation=cv2.INTER_AREA)
        pad = blur * mid
        hi = cv2.copyMakeBorder(hi, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=0.0)
        hi = cv2.GaussianBlur(hi, (0, 0), psf_px * mid, borderType=cv2.BORDER_CONSTANT)
        s, i0, j0, nx, ny = mid, i0 - blur, j0 - blur, nx + 2 * blur, ny + 2 * blur
    cov = cv2.resize(hi, (nx, ny), interpolation=cv2.INTER_AREA) if s > 1 else hi
    return cov, i0, j0


def _blend(img, cov, i0, j0, level):
    h, w = img.shape
    ny, nx = cov.shape
    xa, ya, xb, yb = max(i0, 0), max(j0, 0), min(i0 + nx, w), min(j0 + ny, h)
    if xa >= xb or ya >= yb:
        return
    roi = img[ya:yb, xa:xb]
    a = cov[ya - j0:yb - j0, xa - i0:xb - i0]
    bg = roi.astype(np.float32)
    roi[...] = np.rint(bg + a * (np.float32(level) - bg)).astype(np.uint8)


# ------------------------------------------------------------------- frame
def render(scene, camera, R_eI, target_pos_e, target_vel_e, frame_index, out=None):
    """One camera frame.

    Parameters
    ----------
    scene : Scene
    camera : Camera
    R_eI : array_like, shape (3, 3)
        Camera (inner-gimbal) attitude, from
        :func:`gimbal_plant.kinematics.inner_attitude`.
    target_pos_e : array_like, shape (3,), or None
        True aircraft position relative to the pivot (m, earth frame, z down);
        ``None`` for an empty sky.
    target_vel_e : array_like, shape (3,), or None
        Aircraft velocity (m/s, earth frame), which orients it.
    frame_index : int
        Frame number (>= 0); selects the frame's noise.
    out : ndarray, optional
        ``uint8`` C-contiguous buffer of shape ``(height, width)`` to draw into.

    Returns
    -------
    ndarray
        The frame, ``uint8``, shape ``(height, width)`` (``out`` if given).
    """
    shape = camera.shape
    if out is None:
        out = np.empty(shape, dtype=np.uint8)
    elif out.shape != shape or out.dtype != np.uint8 or not out.flags.c_contiguous:
        raise ParameterError([("out", f"must be a C-contiguous uint8 array of shape {shape}, "
                                      f"got {out.dtype} {out.shape}")], where="render")
    if isinstance(frame_index, bool) or not isinstance(frame_index, (int, np.integer)) or frame_index < 0:
        raise ParameterError([("frame_index", f"must be an integer >= 0, got {frame_index!r}")],
                             where="render")
    r = np.asarray(R_eI, dtype=float)
    sigma = float(scene.noise_sigma)
    # One-pass noise when the whole scene can be painted `dark` levels darker.
    dark = noise_shift(sigma) if sigma > 0.0 and scene.darkest >= noise_shift(sigma) else 0
    ground = _sky_and_ground(out, scene, camera, r, dark)
    _clouds(out, scene, camera, r)
    if ground is not None:
        _ground(out, scene.ground - dark, horizon_line(camera, r), ground)
    _buildings(out, scene, camera, r, dark)
    if target_pos_e is not None:
        patch = target_coverage(camera, r, target_pos_e, target_vel_e, scene.target_psf_px)
        if patch is not None:
            _blend(out, *patch, scene.target_intensity - dark)
    if sigma > 0.0:
        n = out.size
        k = frame_noise_offset(scene.seed, int(frame_index), n)
        parts = noise_bank(scene.seed, sigma, n, dark)
        cv2.add(out, parts[0][k:k + n].reshape(shape), dst=out)
        if not dark:
            cv2.subtract(out, parts[1][k:k + n].reshape(shape), dst=out)
    return out
