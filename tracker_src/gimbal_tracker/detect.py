"""Finding the aircraft in a frame: in the track gate, or over the whole frame.

The thesis segments the plane by blob analysis inside a 60 x 60 px track
gate centred on the Kalman filter's prediction (Chapter 4). Here, for a
monochrome ``uint8`` frame:

1. **Background**: a 5 x 5 median of the searched window. A median keeps
   straight edges (horizon, cloud rims, band steps) and smooth gradients but
   removes blobs smaller than half its window, so ``background - frame`` is
   near zero everywhere except on small dark objects (``frame - background``
   for bright ones).
2. **Noise**: ``sigma = 1.4826 MAD`` of ``|frame - background|`` over the
   window (a subsample of it for the full frame), the median being
   interpolated within its whole-grey-level bin so that small sigmas are not
   quantised to multiples of 1.48. Floored at :data:`MIN_SIGMA`.
3. **Candidates**: pixels above ``k_peak sigma`` are seeds; each seed's blob
   is its 8-connected component of pixels above ``k_sigma sigma``. With the
   defaults (7 and 4), white Gaussian noise alone gives a seed with
   probability 1.3e-12 per pixel (1e-6 per 1080 x 800 frame), while the
   2 px aircraft at 5 km peaks at 10-20 sigma of the default 2-level noise.
4. **Tests**: area ``min_area..max_area`` px and bounding box at most
   ``max_extent`` px (a 2-10 px target, not a cloud bank or a building
   front); then *isolation*: a plane is fitted to a ring of pixels around
   the blob (2 px clear of it, 4 px wide), and the ring's rms deviation from
   the plane must stay below ``max_clutter`` times the noise sigma. An
   aircraft against the sky sits on a locally planar background (sky
   gradient, the flank of a cloud); a building's corner or a notch in the
   horizon, which also leave small residual blobs, do not. (Nor does an
   aircraft within ~6 px of the horizon or a building: it is not measured
   there, and the track coasts.)
5. **Centroid**: the intensity-weighted centroid of ``plane - frame`` (signed)
   over the blob grown by one pixel, in full-frame pixel coordinates. The
   fitted plane is an unbiased background under the target (the median is
   pulled towards the target when the target fills part of its window), and
   the one-pixel margin keeps the faint edges of the image, so the centroid
   has no pixel-locking bias beyond what the image itself carries.
6. **Choice**: in a gate, the candidate nearest the gate centre (the
   prediction); over the full frame (acquisition), the highest peak contrast.
"""
import math
from dataclasses import dataclass

import cv2
import numpy as np

from gimbal_common.errors import ParameterError

MIN_SIGMA = 0.5
"""Floor of the noise estimate (grey levels): rounding alone gives 0.29."""

_MAD_TO_SIGMA = 1.482602218505602   # 1 / Phi^-1(3/4)
_RING_GAP, _RING_WIDTH = 2, 4       # px between blob and ring, ring width
_MIN_RING = 12                      # ring pixels needed for the plane fit
_MAX_BLOBS = 64                     # blobs examined per call (labels fit in uint8)
_MEDIAN_MIN_WIDTH = 72              # px, see detect()
_SUBSAMPLE_ABOVE = 200_000          # windows larger than this estimate sigma on every 3rd pixel
_KERNEL_3 = np.ones((3, 3), np.uint8)
_KERNEL_5 = np.ones((5, 5), np.uint8)
_KERNEL_RING = np.ones((2 * _RING_WIDTH + 1,) * 2, np.uint8)


@dataclass(frozen=True)
class Detection:
    """Result of :func:`detect`.

    Attributes
    ----------
    found : bool
        Whether a candidate passed every test.
    u, v : float
        Sub-pixel centroid (px, full-frame column and row); NaN if not found.
    area_px : int
        Pixels of the chosen blob above ``k_sigma`` sigma.
    contrast : float
        Its peak difference from the local background plane (grey levels).
    n_candidates : int
        Blobs that passed every test.
    gate : tuple of int or None
        Window searched, ``(x0, y0, x1, y1)`` half-open pixel bounds (the
        gate clipped to the image, or the whole frame); ``None`` when the
        gate lay entirely off the image and nothing was searched.
    noise_sigma : float
        Robust noise estimate used for the thresholds (grey levels).
    """

    found: bool
    u: float
    v: float
    area_px: int
    contrast: float
    n_candidates: int
    gate: tuple
    noise_sigma: float


def gate_window(center, size, width, height):
    """Pixel bounds of a ``size`` x ``size`` window centred on ``center``, clipped to the image.

    The window holds exactly ``size`` columns and rows before clipping, the
    ones nearest ``center = (u, v)`` (continuous pixel coordinates).

    Returns
    -------
    tuple of int or None
        ``(x0, y0, x1, y1)`` half-open; ``None`` if nothing is left after clipping.
    """
    x0 = int(math.floor(center[0] - 0.5 * size + 0.5))
    y0 = int(math.floor(center[1] - 0.5 * size + 0.5))
    x0c, y0c = max(x0, 0), max(y0, 0)
    x1c, y1c = min(x0 + size, width), min(y0 + size, height)
    if x0c >= x1c or y0c >= y1c:
        return None
    return (x0c, y0c, x1c, y1c)


def robust_sigma(absdev):
    """``1.4826 * median(absdev)`` for whole-grey-level deviations, median interpolated in its bin.

    A deviation of ``k`` grey levels stands for ``[k - 0.5, k + 0.5)``
    (``[0, 0.5)`` for 0); the median is placed linearly within its bin.
    """
    counts = np.bincount(np.asarray(absdev, dtype=np.uint8).ravel(), minlength=256)
    total = counts.sum()
    if total == 0:
        return MIN_SIGMA
    cum = np.cumsum(counts)
    k = int(np.searchsorted(cum, 0.5 * total))
    below = cum[k - 1] if k > 0 else 0
    lo, width = (0.0, 0.5) if k == 0 else (k - 0.5, 1.0)
    mad = lo + width * (0.5 * total - below) / counts[k]
    return max(MIN_SIGMA, _MAD_TO_SIGMA * float(mad))


def _check(frame, gate_center, gate_size, polarity, k_sigma, k_peak, min_area, max_area,
           max_extent, max_clutter):
    problems = []
    if not isinstance(frame, np.ndarray) or frame.dtype != np.uint8 or frame.ndim != 2:
        problems.append(("frame", "must be a 2-D uint8 array (monochrome frame)"))
    if gate_center is not None:
        try:
            ok = len(gate_center) == 2 and all(math.isfinite(float(c)) for c in gate_center)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            problems.append(("gate_center", f"must be a finite (u, v) pair or None, got {gate_center!r}"))
    bad = set()
    for name, value in (("gate_size", gate_size), ("min_area", min_area), ("max_area", max_area),
                        ("max_extent", max_extent)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            problems.append((name, f"must be a positive integer, got {value!r}"))
            bad.add(name)
    if not bad & {"min_area", "max_area"} and min_area > max_area:
        problems.append(("min_area", f"must not exceed max_area ({max_area}), got {min_area}"))
    if polarity not in ("dark", "bright"):
        problems.append(("polarity", f"must be 'dark' or 'bright', got {polarity!r}"))
    numbers_ok = True
    for name, value in (("k_sigma", k_sigma), ("k_peak", k_peak), ("max_clutter", max_clutter)):
        if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value) and value > 0):
            problems.append((name, f"must be a positive number, got {value!r}"))
            numbers_ok = False
    if numbers_ok and k_peak < k_sigma:
        problems.append(("k_peak", f"must not be below k_sigma ({k_sigma}), got {k_peak}"))
    if problems:
        raise ParameterError(problems, where="detect")


def _examine(frame, comp, ox, oy, sign, sigma, max_clutter):
    """Isolation test and centroid of one blob, from image moments.

    ``comp`` is the blob's mask (uint8, non-zero inside) over the frame
    region starting at column ``ox``, row ``oy``. The ring's plane
    ``z = z0 + gx (x - mx) + gy (y - my)`` solves the least-squares normal
    equations written with the ring's central moments; the centroid of
    ``sign (plane - frame)`` over the blob grown by a pixel follows from the
    region's moments and those of the frame over it, so no per-pixel
    arithmetic is done in Python. Returns ``(u, v, contrast)`` or ``None``.
    """
    h, w = frame.shape
    ch, cw = comp.shape
    pad = _RING_GAP + _RING_WIDTH
    wx0, wy0 = max(ox - pad, 0), max(oy - pad, 0)
    wx1, wy1 = min(ox + cw + pad, w), min(oy + ch + pad, h)
    blob = np.zeros((wy1 - wy0, wx1 - wx0), np.uint8)
    blob[oy - wy0:oy - wy0 + ch, ox - wx0:ox - wx0 + cw] = comp
    near = cv2.dilate(blob, _KERNEL_5)                               # blob + 2 px
    ring = cv2.subtract(cv2.dilate(near, _KERNEL_RING), near)       # the next 4 px
    g = cv2.moments(ring, True)
    n = g["m00"]
    if n < _MIN_RING:
        return None
    patch = frame[wy0:wy1, wx0:wx1].astype(np.float32)
    zr = patch * ring
    zm = cv2.moments(zr)
    mx, my = g["m10"] / n, g["m01"] / n
    sxx, sxy, syy = g["mu20"], g["mu11"], g["mu02"]
    z0 = zm["m00"] / n
    sxz, syz = zm["m10"] - mx * zm["m00"], zm["m01"] - my * zm["m00"]
    det = sxx * syy - sxy * sxy
    if det <= 1e-9 * (sxx * syy + 1.0):
        return None
    gx, gy = (syy * sxz - sxy * syz) / det, (sxx * syz - sxy * sxz) / det
    zz = float(cv2.norm(zr, cv2.NORM_L2SQR))
    rss = zz - n * z0 * z0 - gx * sxz - gy * syz
    if math.sqrt(max(rss, 0.0) / max(n - 3.0, 1.0)) > max_clutter * sigma:
        return None
    region = cv2.dilate(blob, _KERNEL_3)                             # blob + 1 px
    rg = cv2.moments(region, True)
    im = cv2.moments(patch * region)
    sx, sy = rg["m10"], rg["m01"]
    p00 = rg["m00"] * z0 + gx * (sx - rg["m00"] * mx) + gy * (sy - rg["m00"] * my)
    p10 = z0 * sx + gx * (rg["m20"] - mx * sx) + gy * (rg["m11"] - my * sx)
    p01 = z0 * sy + gx * (rg["m11"] - mx * sy) + gy * (rg["m02"] - my * sy)
    total = sign * (p00 - im["m00"])
    if total <= 0.0:
        return None
    u = wx0 + sign * (p10 - im["m10"]) / total
    v = wy0 + sign * (p01 - im["m01"]) / total
    lo, hi, lo_at, hi_at = cv2.minMaxLoc(patch, blob)
    val, (px, py) = (lo, lo_at) if sign > 0 else (hi, hi_at)
    contrast = sign * (z0 + gx * (px - mx) + gy * (py - my) - val)
    return u, v, contrast


def detect(frame, gate_center=None, gate_size=60, *, polarity="dark", k_sigma=4.0, k_peak=7.0,
           min_area=1, max_area=150, max_extent=20, max_clutter=1.5):
    """Locate the target in a frame (module docstring gives the method).

    Parameters
    ----------
    frame : ndarray
        Monochrome ``uint8`` frame, shape ``(height, width)``.
    gate_center : (float, float) or None
        Gate centre ``(u, v)`` (px, e.g. the filter's prediction). ``None``
        searches the whole frame (acquisition).
    gate_size : int
        Gate side (px); the thesis uses 60.
    polarity : {"dark", "bright"}
        Whether the target is darker or brighter than its background.
    k_sigma, k_peak : float
        Blob and seed thresholds, in noise sigmas above the local background.
    min_area, max_area : int
        Accepted blob areas (px above ``k_sigma`` sigma).
    max_extent : int
        Largest accepted bounding-box side (px).
    max_clutter : float
        Largest accepted ratio of the surrounding ring's rms deviation from
        a plane to the noise sigma.

    Returns
    -------
    Detection
    """
    _check(frame, gate_center, gate_size, polarity, k_sigma, k_peak, min_area, max_area,
           max_extent, max_clutter)
    h, w = frame.shape
    if gate_center is None:
        window = (0, 0, w, h)
    else:
        window = gate_window((float(gate_center[0]), float(gate_center[1])), gate_size, w, h)
        if window is None:
            return Detection(False, math.nan, math.nan, 0, 0.0, 0, None, math.nan)
    x0, y0, x1, y1 = window
    # Median over the window plus the filter's reach (so the window's border
    # is not replicated into it), and at least _MEDIAN_MIN_WIDTH wide: OpenCV
    # 5's 5 x 5 median is ten times slower on narrower images.
    grow = max(2, (_MEDIAN_MIN_WIDTH - (x1 - x0) + 1) // 2)
    mx0, mx1 = max(x0 - grow, 0), min(x1 + grow, w)
    if mx1 - mx0 < _MEDIAN_MIN_WIDTH:
        mx0, mx1 = max(min(mx0, mx1 - _MEDIAN_MIN_WIDTH), 0), min(max(mx1, mx0 + _MEDIAN_MIN_WIDTH), w)
    my0, my1 = max(y0 - 2, 0), min(y1 + 2, h)
    bg = cv2.medianBlur(frame[my0:my1, mx0:mx1], 5)[y0 - my0:y1 - my0, x0 - mx0:x1 - mx0]
    img = frame[y0:y1, x0:x1]
    absdev = cv2.absdiff(bg, img)
    if absdev.size > _SUBSAMPLE_ABOVE:
        absdev = absdev[::3, ::3]
    sigma = robust_sigma(absdev)
    res = cv2.subtract(bg, img) if polarity == "dark" else cv2.subtract(img, bg)
    sign = 1.0 if polarity == "dark" else -1.0

    _, seeds_mask = cv2.threshold(res, k_peak * sigma, 1, cv2.THRESH_BINARY)
    seeds = cv2.findNonZero(seeds_mask)
    if seeds is None:
        return Detection(False, math.nan, math.nan, 0, 0.0, 0, window, sigma)
    seeds = seeds.reshape(-1, 2)
    seeds = seeds[np.argsort(-res[seeds[:, 1], seeds[:, 0]], kind="stable")].tolist()
    _, low = cv2.threshold(res, k_sigma * sigma, 1, cv2.THRESH_BINARY)
    best, n_ok, label = None, 0, 1
    gc = None if gate_center is None else (float(gate_center[0]), float(gate_center[1]))
    for sx, sy in seeds:
        if low[sy, sx] != 1:      # already part of an examined blob
            continue
        if label == _MAX_BLOBS + 1:
            break
        label += 1
        # Label the seed's 8-connected blob in place; returns its area and box.
        area, _, _, (bx, by, bw, bh) = cv2.floodFill(low, None, (sx, sy), label, 0, 0, 8)
        if not (min_area <= area <= max_area) or max(bw, bh) > max_extent:
            continue
        comp = low[by:by + bh, bx:bx + bw] == label
        found = _examine(frame, comp.view(np.uint8), x0 + bx, y0 + by, sign, sigma, max_clutter)
        if found is None:
            continue
        n_ok += 1
        u, v, contrast = found
        key = -contrast if gc is None else (u - gc[0]) ** 2 + (v - gc[1]) ** 2
        if best is None or key < best[0]:
            best = (key, u, v, area, contrast)
    if best is None:
        return Detection(False, math.nan, math.nan, 0, 0.0, n_ok, window, sigma)
    _, u, v, area, contrast = best
    return Detection(True, u, v, area, contrast, n_ok, window, sigma)
