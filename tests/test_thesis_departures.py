"""Where the model departs from the thesis text: each departure measured
against the thesis's own printed numbers (docs/MODEL.md, 'Departures')."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from gimbal_plant import dynamics, kinematics, params

DEG = math.pi / 180.0
P = params.validate()
C = dynamics.constants(P)


def thesis_sg_det(eps):
    """det of the thesis's S_G block (eq. 2.59/2.60 as printed)."""
    c, s = math.cos(eps), math.sin(eps)
    sg1 = 1 + 1.441 * c * c - 1.451 * s * s
    sg2 = 0.0364 * c + 0.0052 * s
    sg3 = -0.02345 * s + 0.1274 * c
    return sg1 - sg2 * sg3


def test_thesis_sg_is_singular_near_66_5_deg_and_ours_is_not():
    root = brentq(thesis_sg_det, 60 * DEG, 75 * DEG)
    assert root / DEG == pytest.approx(66.5, abs=0.5)  # what Figure 2.14 shows
    # The same block from our mass matrix, normalised like eq. 2.59 (divided
    # by Izz_O and Iyy_I): bounded well away from zero over the whole range.
    dets = []
    for eps in np.linspace(-20 * DEG, 80 * DEG, 201):
        m11, m12, m22 = dynamics.mass_matrix(C, math.cos(eps), math.sin(eps))
        dets.append((m11 * m22 - m12 * m12) / (P["Izz_outer"] * P["Iyy_inner"]))
    assert min(dets) > 2.0


def test_static_unbalance_with_each_body_at_its_own_cg():
    """Eq. 2.55 lumps m_O + m_I at the outer CG: 164.8 N m per unit sin(roll).
    With each body at its own CG (the inner CG moves with eps) the outer axis
    sees about 90 N m per unit sin(roll) at eps = 0, and it varies with eps."""
    g = P["g"]
    lumped = g * (P["m_outer"] + P["m_inner"]) * P["rx_outer"]
    assert abs(lumped) == pytest.approx(164.8, rel=2e-3)
    gb = kinematics.gravity_in_base(0.1, 0.0, g)
    per_sin = []
    for eps in (0.0, 40 * DEG, 80 * DEG):
        g_eta, _ = dynamics.static_unbalance_torques(C, 1.0, 0.0, math.cos(eps), math.sin(eps), gb)
        per_sin.append(g_eta / math.sin(0.1))
    assert per_sin[0] == pytest.approx(-90.4, abs=0.1)
    assert max(per_sin) - min(per_sin) > 1.0  # depends on eps, unlike eq. 2.55


def test_inner_joint_torque_does_not_load_the_outer_axis():
    """Eq. 2.48 puts the inner bearing friction on the outer z axis. A torque
    about the inner (y) axis has no component on the outer (z) axis: with the
    base at rest and the gimbal at rest, an inner joint torque accelerates eta
    only through the inertial coupling M12, never as a torque."""
    zero = (0.0, 0.0, 0.0)
    eps = 0.5
    ce, se = math.cos(eps), math.sin(eps)
    dde, ddp = dynamics.accelerations(C, 1.0, 0.0, ce, se, 0.0, 0.0, zero, zero, zero, 0.0, 2.7)
    m11, m12, m22 = dynamics.mass_matrix(C, ce, se)
    # M [dde, ddp] = [0, 2.7]: the eta row carries no torque
    assert m11 * dde + m12 * ddp == pytest.approx(0.0, abs=1e-12)
    assert m12 * dde + m22 * ddp == pytest.approx(2.7, rel=1e-12)


def test_gyro_noise_density_versus_table_2_6_bound():
    """Section 2.5 gives ARW 0.013 deg/sqrt(h); Table 2.6 bounds the gyro noise
    at 1e-6 rad/s. At 1 kHz the ARW gives a per-sample sigma of 1.2e-4 rad/s,
    120 times the table's bound: we follow the sensor specification."""
    sigma_1khz = P["gyro_arw"] / math.sqrt(1e-3)
    assert sigma_1khz == pytest.approx(1.196e-4, rel=1e-3)
    assert sigma_1khz / 1e-6 > 100


def test_inner_gravity_slope_sign_and_size_against_the_loop_stiffness():
    """z down puts the inner CG (r_z = -8.2 mm) above the pitch axis: dG/deps at
    eps = 0 is +m g |r_z| = +6.64 N m/rad (destabilising); the thesis's eq. 2.56
    gives -6.44 (restoring). Both are tiny against the cascade's position
    stiffness Kp_pos * Kp_rate = 8 * 750 N m/rad."""
    gb = kinematics.gravity_in_base(0.0, 0.0, P["g"])
    h = 1e-6
    g_plus = dynamics.static_unbalance_torques(C, 1.0, 0.0, math.cos(h), math.sin(h), gb)[1]
    g_minus = dynamics.static_unbalance_torques(C, 1.0, 0.0, math.cos(-h), math.sin(-h), gb)[1]
    slope = (g_plus - g_minus) / (2 * h)
    assert slope == pytest.approx(-P["m_inner"] * P["g"] * P["rz_inner"], rel=1e-6)
    assert slope == pytest.approx(6.64, abs=0.01)
    thesis_slope = -6.44  # d/d eps of eq. 2.56 at eps = theta = 0
    assert abs(slope) == pytest.approx(abs(thesis_slope), rel=0.04) and slope * thesis_slope < 0
    assert abs(slope) / (8.0 * 750.0) < 2e-3
