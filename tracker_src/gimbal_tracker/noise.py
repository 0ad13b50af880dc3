"""Sensor noise of the tracking camera: additive Gaussian from a bank drawn once per seed.

Drawing a fresh Gaussian deviate per pixel per frame costs more than the
frame budget, so :func:`noise_bank` draws a bank of several frames' worth
once per seed and :func:`frame_noise_offset` picks a seeded offset into it
per frame index (:mod:`.scene` names the random streams).
"""
import math
from functools import lru_cache

import numpy as np

from .scene import KEY_NOISE_BANK, KEY_NOISE_FRAME

_BANK_FRAMES = 4        # noise bank length in frames


def noise_shift(sigma):
    """Grey levels the one-pass noise is shifted by: ``ceil(4 sigma)``."""
    return int(math.ceil(4.0 * sigma))


@lru_cache(maxsize=4)
def noise_bank(seed, sigma, n_pixels, shift=0):
    """Seeded bank of sensor noise, as ``uint8`` arrays a frame adds a window of.

    Drawing 864k normal deviates costs about 10 ms, several times the whole
    frame budget. Instead, ``_BANK_FRAMES * n_pixels`` independent deviates
    ``n`` are drawn once per ``(seed, sigma)`` and rounded to whole grey
    levels; a frame takes the contiguous window starting at a per-frame
    offset (:func:`frame_noise_offset`) and adds it with saturating ``uint8``
    arithmetic on views (about 0.1 ms a pass):

    * ``shift > 0``: one array ``clip(n + shift, 0, 255)``, added in one pass
      to a frame painted ``shift`` grey levels darker (:func:`render` does so
      when every level of the scene is at least ``shift``, with
      ``shift = ceil(4 sigma)``); deviates below ``-shift`` (probability
      3e-5) are clipped there.
    * ``shift == 0``: ``(max(n, 0), max(-n, 0))``, added and subtracted in
      two passes; since one of them is zero at each pixel, the result is
      exactly ``clip(frame + n, 0, 255)``.

    Statistics: within a frame every pixel gets a distinct deviate, so the
    noise is white and Gaussian. Between frames the same pixel reads bank
    entries ``offset`` apart, which are independent unless two frames draw
    the same offset (2.6 million choices for 1080 x 800); a frame's noise is
    a shifted copy of another frame's, which nothing downstream can exploit
    (a detector only ever sees one frame). The deviates are drawn with
    variance ``sigma**2 - 1/12`` (Sheppard's correction, for sigma >= 0.5)
    so that after rounding the frame's noise has standard deviation
    ``sigma``.

    Returns
    -------
    tuple of ndarray
        ``(shifted,)`` or ``(positive, negative)`` parts, read-only ``uint8``
        of length ``_BANK_FRAMES * n_pixels``.
    """
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(KEY_NOISE_BANK,))))
    draw = math.sqrt(sigma * sigma - 1.0 / 12.0) if sigma >= 0.5 else sigma
    n = np.rint(rng.normal(0.0, draw, _BANK_FRAMES * n_pixels))
    if shift > 0:
        n += shift
        parts = (np.clip(n, 0, 255).astype(np.uint8),)
    else:
        np.clip(n, -255, 255, out=n)
        parts = (np.maximum(n, 0).astype(np.uint8), np.maximum(-n, 0).astype(np.uint8))
    for part in parts:
        part.flags.writeable = False
    return parts


@lru_cache(maxsize=4)
def _offset_tables(seed, n_pixels):
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(KEY_NOISE_FRAME,))))
    span = (_BANK_FRAMES - 1) * n_pixels + 1
    return rng.integers(0, span, 1 << 16).tolist(), rng.integers(0, span, 1 << 16).tolist(), span


def frame_noise_offset(seed, frame_index, n_pixels):
    """Start of frame ``frame_index``'s window in the noise bank.

    ``(A[k mod 2^16] + B[k div 2^16 mod 2^16]) mod span`` with two tables of
    uniform offsets drawn once from the seed (PCG64): uniform and
    independent from frame to frame, repeating only after 2^32 frames
    (2.7 years at 50 Hz), and two list look-ups instead of seeding a
    generator per frame (15-25 us).
    """
    low, high, span = _offset_tables(seed, n_pixels)
    k = int(frame_index)
    return (low[k & 0xFFFF] + high[(k >> 16) & 0xFFFF]) % span


__all__ = ["noise_shift", "noise_bank", "frame_noise_offset"]
