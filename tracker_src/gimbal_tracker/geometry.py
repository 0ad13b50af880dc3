"""Pointing geometry: gimbal angles that aim the boresight, and pointing errors.

Frames as in :mod:`gimbal_plant.kinematics`: earth x forward, y starboard,
z down, origin at the pivot; base ``R_eB = Rz(yaw) Ry(pitch) Rx(roll)``;
the outer gimbal yaws by ``eta`` about base z, the inner pitches by ``eps``
about outer y, so the boresight in base coordinates is
``(cos eps cos eta, cos eps sin eta, -sin eps)`` and a positive ``eps``
raises it. The rotations come from :func:`gimbal_plant.kinematics.inner_attitude`
(``eta = eps = 0`` gives ``R_eB``); nothing here re-derives them.

The thesis (Section 4.3) writes ``eta_ref = tan(x / 5000)``,
``eps_ref = tan(y / 5000)``: the inverse tangent is meant, and for a
yaw-then-pitch gimbal the exact angles are those of
:func:`pointing_references` (``atan2(lateral, range)`` and the elevation over
the horizontal range), which also remove the base motion.
"""
import math

import numpy as np

from gimbal_common.errors import GimbalCosimError
from gimbal_plant.kinematics import inner_attitude


class GeometryError(GimbalCosimError, ValueError):
    """A direction has no answer: the zero vector, or one that misses the picture plane."""


def base_components(p_e, yaw, pitch, roll):
    """``R_eB^T p_e``: an earth-frame vector in base components.

    Parameters
    ----------
    p_e : sequence of 3 float
        Earth-frame vector (any unit).
    yaw, pitch, roll : float
        Base attitude (rad), ``R_eB = Rz(yaw) Ry(pitch) Rx(roll)``.

    Returns
    -------
    tuple of float
    """
    r = inner_attitude(yaw, pitch, roll, 0.0, 0.0)  # R_eI at eta = eps = 0 is R_eB
    px, py, pz = p_e
    return tuple(r[0][j] * px + r[1][j] * py + r[2][j] * pz for j in range(3))


def unwrap_near(angle, reference):
    """``angle + 2 pi n`` with the integer ``n`` that brings it nearest ``reference`` (rad)."""
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


def pointing_references(p_e, yaw, pitch, roll, eta_now=0.0):
    """Gimbal angles that point the boresight exactly along ``p_e``.

    Parameters
    ----------
    p_e : sequence of 3 float
        Target point or direction from the pivot, earth frame (any length > 0).
    yaw, pitch, roll : float
        Base attitude (rad).
    eta_now : float
        The outer gimbal's current angle (rad); the plant's ``eta`` is
        continuous (not wrapped), so the reference is taken on the
        ``2 pi`` branch nearest it.

    Returns
    -------
    (float, float)
        ``(eta_ref, eps_ref)`` in rad: with ``d_B = R_eB^T p_e``,
        ``eta = atan2(d_By, d_Bx)`` (unwrapped near ``eta_now``),
        ``eps = atan2(-d_Bz, hypot(d_Bx, d_By))`` in ``[-pi/2, pi/2]``.
        Straight along base z (``d_Bx = d_By = 0``) any ``eta`` points the
        boresight there; ``eta_now`` is returned.

    Raises
    ------
    GeometryError
        ``p_e`` is the zero vector or not finite.
    """
    dx, dy, dz = base_components(p_e, yaw, pitch, roll)
    if not all(math.isfinite(c) for c in (dx, dy, dz)):
        raise GeometryError(f"target direction {tuple(p_e)!r} is not finite")
    horizontal = math.hypot(dx, dy)
    if horizontal == 0.0 and dz == 0.0:
        raise GeometryError("target direction is the zero vector")
    eps = math.atan2(-dz, horizontal)
    if horizontal == 0.0:
        return float(eta_now), eps
    return unwrap_near(math.atan2(dy, dx), eta_now), eps
