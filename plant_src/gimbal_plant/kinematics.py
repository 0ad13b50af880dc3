"""Frames, rotations and base (ship) kinematics (thesis Sections 2.1-2.2).

Frames (all origins at the pivot, which is fixed in inertial space because the
base only rotates about it):

``e``  earth, inertial. **z points down** (x forward, y starboard, z down, the
       marine/aeronautic convention), so gravity is ``+g`` along ``z_e``.
``B``  gimbal base (ship deck), reached from ``e`` by yaw ``psi`` about z, pitch
       ``theta`` about y, roll ``phi`` about x (eqs 2.2-2.4: R_eB = Rz Ry Rx).
``O``  outer gimbal, yaw ``eta`` about ``z_B`` (eq. 2.5).
``I``  inner gimbal, pitch ``eps`` about ``y_O`` (eq. 2.6).

The rotation matrices are exactly the thesis's. The thesis writes the gravity
vector as ``-g u_z`` (z up); we read the earth frame as z down instead, because
only then does a positive ``eps`` raise the boresight (the inner gimbal's x
axis), as Chapter 4 needs (``eps_ref = +16.7 deg`` for a plane above the
horizon) and as the mechanical range -20..80 deg implies for a gimbal that
looks at aircraft. The effect is the sign of the gravity (static unbalance)
torques relative to eqs 2.55/2.56; their magnitudes are unchanged
(docs/MODEL.md).

Vectors are plain 3-tuples; rotation ``T_ab`` (thesis notation) projects
components from frame ``a`` to frame ``b``. All functions are arithmetic on
their arguments (plus ``cos``/``sin`` from the module passed as ``xp``), so they
take floats or NumPy arrays.
"""
import math


def base_angular_velocity(phi, theta, dphi, dtheta, dpsi, xp=math):
    """Angular velocity of the base relative to earth, in base coordinates.

    ``w_B = dphi u_x + dtheta T_Bn u_y + dpsi T_Bn T_nm u_z`` (as eq. 2.13 with
    eta = 0).

    Parameters
    ----------
    phi, theta : float
        Roll and pitch of the base (rad). Yaw does not enter.
    dphi, dtheta, dpsi : float
        Roll, pitch and yaw Euler-angle rates (rad/s).

    Returns
    -------
    tuple of float
        ``(wx, wy, wz)`` in rad/s.
    """
    cf, sf = xp.cos(phi), xp.sin(phi)
    ct, st = xp.cos(theta), xp.sin(theta)
    return (dphi - dpsi * st,
            dtheta * cf + dpsi * sf * ct,
            -dtheta * sf + dpsi * cf * ct)


def base_angular_acceleration(phi, theta, dphi, dtheta, dpsi, ddphi, ddtheta, ddpsi, xp=math):
    """Time derivative of :func:`base_angular_velocity` (base coordinates, rad/s^2).

    Component derivatives in the base frame equal the inertial derivative
    expressed in that frame (``w x w = 0``).
    """
    cf, sf = xp.cos(phi), xp.sin(phi)
    ct, st = xp.cos(theta), xp.sin(theta)
    return (ddphi - ddpsi * st - dpsi * dtheta * ct,
            ddtheta * cf - dtheta * dphi * sf + ddpsi * sf * ct
            + dpsi * dphi * cf * ct - dpsi * dtheta * sf * st,
            -ddtheta * sf - dtheta * dphi * cf + ddpsi * cf * ct
            - dpsi * dphi * sf * ct - dpsi * dtheta * cf * st)


def gravity_in_base(phi, theta, g, xp=math):
    """Gravity acceleration vector in base coordinates (m/s^2), ``T_eB (0, 0, g)``."""
    cf, sf = xp.cos(phi), xp.sin(phi)
    ct, st = xp.cos(theta), xp.sin(theta)
    return (-g * st, g * sf * ct, g * cf * ct)


def base_to_outer(v, ceta, seta):
    """``T_OB v``: base components to outer-gimbal components (rotation by -eta about z)."""
    return (ceta * v[0] + seta * v[1], -seta * v[0] + ceta * v[1], v[2])


def outer_to_inner(v, ceps, seps):
    """``T_IO v``: outer components to inner-gimbal components (rotation by -eps about y)."""
    return (ceps * v[0] - seps * v[2], v[1], seps * v[0] + ceps * v[2])


def inner_attitude(yaw, pitch, roll, eta, eps):
    """Rotation matrix ``R_eI`` (inner-gimbal components to earth components).

    ``R_eI = Rz(psi) Ry(theta) Rx(phi) Rz(eta) Ry(eps)`` multiplied out by hand
    (this runs every step); its first column is the boresight (the inner
    gimbal's x axis) in the earth frame. Returns a tuple of three row tuples.
    """
    cps, sps = math.cos(yaw), math.sin(yaw)
    ct, st = math.cos(pitch), math.sin(pitch)
    cf, sf = math.cos(roll), math.sin(roll)
    ce, se = math.cos(eta), math.sin(eta)
    cp, sp = math.cos(eps), math.sin(eps)
    # R_eB, the standard yaw-pitch-roll (ZYX) matrix.
    b00, b01, b02 = cps * ct, cps * st * sf - sps * cf, cps * st * cf + sps * sf
    b10, b11, b12 = sps * ct, sps * st * sf + cps * cf, sps * st * cf - cps * sf
    b20, b21, b22 = -st, ct * sf, ct * cf
    # R_eO = R_eB Rz(eta)
    o00, o01 = b00 * ce + b01 * se, -b00 * se + b01 * ce
    o10, o11 = b10 * ce + b11 * se, -b10 * se + b11 * ce
    o20, o21 = b20 * ce + b21 * se, -b20 * se + b21 * ce
    # R_eI = R_eO Ry(eps)
    return ((o00 * cp - b02 * sp, o01, o00 * sp + b02 * cp),
            (o10 * cp - b12 * sp, o11, o10 * sp + b12 * cp),
            (o20 * cp - b22 * sp, o21, o20 * sp + b22 * cp))


def quaternion_from_matrix(r):
    """Unit quaternion ``(w, x, y, z)`` with ``w >= 0`` of a rotation matrix.

    Shepperd's method: branch on the largest diagonal combination so the square
    root is never taken of a small number.
    """
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr >= max(r[0][0], r[1][1], r[2][2]):
        w = 0.5 * math.sqrt(1.0 + tr)
        q = (w, (r[2][1] - r[1][2]) / (4 * w), (r[0][2] - r[2][0]) / (4 * w), (r[1][0] - r[0][1]) / (4 * w))
    elif r[0][0] >= r[1][1] and r[0][0] >= r[2][2]:
        x = 0.5 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        q = ((r[2][1] - r[1][2]) / (4 * x), x, (r[0][1] + r[1][0]) / (4 * x), (r[0][2] + r[2][0]) / (4 * x))
    elif r[1][1] >= r[2][2]:
        y = 0.5 * math.sqrt(1.0 - r[0][0] + r[1][1] - r[2][2])
        q = ((r[0][2] - r[2][0]) / (4 * y), (r[0][1] + r[1][0]) / (4 * y), y, (r[1][2] + r[2][1]) / (4 * y))
    else:
        z = 0.5 * math.sqrt(1.0 - r[0][0] - r[1][1] + r[2][2])
        q = ((r[1][0] - r[0][1]) / (4 * z), (r[0][2] + r[2][0]) / (4 * z), (r[1][2] + r[2][1]) / (4 * z), z)
    if q[0] < 0.0:
        q = tuple(-c for c in q)
    return q
