"""Nonlinear state-space design models ``x_dot = f(x, u, w)``, ``y = h(x, w)`` (thesis 2.8).

Every equation comes from the plant's own functions
(:mod:`gimbal_plant.dynamics`, :mod:`gimbal_plant.kinematics`) and the
actuators' friction (:func:`gimbal_actuators.friction.dahl_rate`); nothing is
retyped. The functions are arithmetic on arrays whose last axis is the vector
(``x[..., i]``), so they broadcast over leading dimensions (a whole trim grid
at once) and accept complex arrays (complex-step Jacobians).

Vectors (thesis order)::

    coupled  x = [eta, eps, eta_dot, eps_dot, z_outer, z_inner]   (rad, rad/s, rad)
             u = [tau_m_outer, tau_m_inner]                       (motor torques, N m)
             y = [eta, eps, gyro_outer, gyro_inner]
    inner    x = [eps, eps_dot, z_inner],  u = [tau_m_inner],  y = [eps, gyro_inner]
    outer    x = [eta, eta_dot, z_outer],  u = [tau_m_outer],  y = [eta, gyro_outer]
    all      w = [theta, phi, dpsi, dtheta, dphi, ddpsi, ddtheta, ddphi]
               (base pitch, roll; yaw, pitch, roll rates; yaw, pitch, roll accelerations)

Friction. Each axis has two Dahl elements in the actuators, the bearing
(``Tc``, ``sigma0``) and the motor (``T_fric_motor``, ``sigma0_motor``), both
driven by the same relative rate. With the same pre-sliding angle
``Tc / sigma0`` (the default, gimbal_actuators/params.py) both bristle states
obey the same ODE, so from equal initial states they stay equal and the sum of
the two torques is exactly one Dahl element with ``Tc_eq = Tc + T_fric_motor``
and ``sigma0_eq = sigma0 + sigma0_motor`` and state ``z = z_bearing =
z_motor``. With different pre-sliding angles the lumped element is still
exact for the linearisation at rest (both states integrate the rate), not for
large motions. The joint torque is ``u - sigma0_eq z`` (friction opposes
motion, the actuators' convention). The design model always uses Dahl, as the
thesis does; ``friction_model = 'none'`` drops the bearing element,
``'lugre'`` is represented by its Dahl part (``Tc``, ``sigma0``).

Not in the design models: the inner end stops (-20 / 80 deg), the motors'
electrical dynamics, torque ripple and saturation (thesis 2.8: "none of the
system models contains the motors"), gyro noise.
"""
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from gimbal_actuators import params as actuator_params
from gimbal_actuators.friction import dahl_rate, dahl_torque
from gimbal_plant import dynamics, kinematics
from gimbal_plant import params as plant_params

from .errors import DesignError
from .gains import MODELS

COUPLED_STATES = tuple(MODELS["global"][0])
INNER_STATES = tuple(MODELS["local_inner"][0])
OUTER_STATES = tuple(MODELS["local_outer"][0])

_INNER_FIELDS = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "mrIx", "mrIy", "mrIz")


@dataclass(frozen=True)
class DesignParameters:
    """Everything the design models need, from the plant's and actuators' validators.

    Attributes
    ----------
    plant, actuators : dict
        The validated parameter dicts (all values, defaults included).
    c : gimbal_plant.dynamics.Constants
        Inertias (rotors included) and first mass moments.
    c_outer_only : Constants
        ``c`` with the inner gimbal's inertia and mass moments zeroed (decoupled
        outer model, thesis 2.8.2.2).
    g : float
        Gravity, m/s^2.
    Tc_eq, sigma0_eq : tuple of float
        Lumped Dahl level (N m) and stiffness (N m/rad), ``(outer, inner)``.
    presliding : tuple of (float, float)
        Pre-sliding angles ``Tc / sigma0`` of (bearing, motor) per axis, rad.
    T_peak : tuple of float
        Peak motor torques ``(outer, inner)``, N m.
    """

    plant: dict
    actuators: dict
    c: dynamics.Constants
    c_outer_only: dynamics.Constants
    g: float
    Tc_eq: tuple
    sigma0_eq: tuple
    presliding: tuple
    T_peak: tuple


def design_parameters(plant=None, actuators=None):
    """Validated :class:`DesignParameters` from parameter overrides (``None``: defaults)."""
    pp = plant_params.validate(plant, where="design (plant parameters)")
    ap = actuator_params.validate(actuators)
    c = dynamics.constants(pp)
    c_outer = c._replace(**{name: 0.0 for name in _INNER_FIELDS})
    tc, s0, pre = [], [], []
    for axis in actuator_params.AXES:
        bearing = ap["friction_model"] != "none"
        tcb = ap[f"Tc_{axis}"] if bearing else 0.0
        s0b = ap[f"sigma0_{axis}"] if bearing else 0.0
        tcm, s0m = ap[f"T_fric_motor_{axis}"], ap[f"sigma0_motor_{axis}"]
        if tcb + tcm <= 0.0:
            raise DesignError(f"{axis} axis has no friction element: the design models "
                              "need a Dahl state (Tc + T_fric_motor > 0)")
        tc.append(tcb + tcm)
        s0.append(s0b + s0m)
        pre.append((tcb / s0b if bearing else float("nan"), tcm / s0m if tcm > 0 else float("nan")))
    return DesignParameters(
        plant=pp, actuators=ap, c=c, c_outer_only=c_outer, g=pp["g"],
        Tc_eq=tuple(tc), sigma0_eq=tuple(s0), presliding=tuple(pre),
        T_peak=(ap["T_peak_outer"], ap["T_peak_inner"]))


def base_motion(w, g):
    """Base angular velocity, acceleration (rad/s, rad/s^2) and gravity (m/s^2) in the base frame.

    ``w[..., :]`` in the thesis order :data:`DISTURBANCES`; yaw does not enter.
    """
    theta, phi, dpsi, dtheta, dphi, ddpsi, ddtheta, ddphi = (w[..., i] for i in range(8))
    wb = kinematics.base_angular_velocity(phi, theta, dphi, dtheta, dpsi, xp=np)
    ab = kinematics.base_angular_acceleration(phi, theta, dphi, dtheta, dpsi,
                                              ddphi, ddtheta, ddpsi, xp=np)
    gb = kinematics.gravity_in_base(phi, theta, g, xp=np)
    return wb, ab, gb


def _joint_terms(c, eta, eps, deta, deps, w, g):
    """``(M11, M12, M22, f1, f2)`` of :func:`dynamics.equations_of_motion` on arrays."""
    wb, ab, gb = base_motion(w, g)
    return dynamics.equations_of_motion(c, np.cos(eta), np.sin(eta), np.cos(eps), np.sin(eps),
                                        deta, deps, wb, ab, gb)


def coupled_f(x, u, w, p):
    """Coupled 2-DOF gimbal, ``x_dot`` (..., 6); thesis eqs 2.51, 2.53-2.58 from our dynamics."""
    eta, eps, deta, deps, zo, zi = (x[..., i] for i in range(6))
    wb, ab, gb = base_motion(w, p.g)
    tau_o = u[..., 0] - dahl_torque(zo, p.sigma0_eq[0])
    tau_i = u[..., 1] - dahl_torque(zi, p.sigma0_eq[1])
    dd_eta, dd_eps = dynamics.accelerations(p.c, np.cos(eta), np.sin(eta), np.cos(eps), np.sin(eps),
                                            deta, deps, wb, ab, gb, tau_o, tau_i)
    return np.stack([deta, deps, dd_eta, dd_eps,
                     dahl_rate(zo, deta, p.sigma0_eq[0], p.Tc_eq[0]),
                     dahl_rate(zi, deps, p.sigma0_eq[1], p.Tc_eq[1])], axis=-1)


def coupled_h(x, w, p):
    """Coupled outputs ``[eta, eps, gyro_outer, gyro_inner]`` (..., 4): eq 2.61 without noise."""
    eta, eps, deta, deps = (x[..., i] for i in range(4))
    wb, _, _ = base_motion(w, p.g)
    go, gi = dynamics.gyro_rates(np.cos(eta), np.sin(eta), deta, deps, wb)
    return np.stack([eta, eps, go, gi], axis=-1)


def inner_f(x, u, w, p, eta=0.0, eta_dot=0.0):
    """Decoupled inner gimbal (thesis 2.8.2.1, first approach), ``x_dot`` (..., 3).

    The eps row of the coupled equations with the outer acceleration coupling
    removed (``dd_eta = 0``, i.e. ``M12`` ignored): ``M22 dd_eps = tau + f2``,
    with eta, eta_dot held at ``eta``, ``eta_dot`` (the trim values).
    """
    eps, deps, zi = (x[..., i] for i in range(3))
    _, _, M22, _, f2 = _joint_terms(p.c, eta, eps, eta_dot, deps, w, p.g)
    tau = u[..., 0] - dahl_torque(zi, p.sigma0_eq[1])
    return np.stack([deps, (tau + f2) / M22,
                     dahl_rate(zi, deps, p.sigma0_eq[1], p.Tc_eq[1])], axis=-1)


def inner_h(x, w, p, eta=0.0):
    """Decoupled inner outputs ``[eps, gyro_inner]`` (..., 2): eq 2.67, eta held."""
    eps, deps = x[..., 0], x[..., 1]
    wb, _, _ = base_motion(w, p.g)
    _, gi = dynamics.gyro_rates(np.cos(eta), np.sin(eta), 0.0, deps, wb)
    return np.stack([eps, gi], axis=-1)


def outer_f(x, u, w, p, eps=0.0, eps_dot=0.0):
    """Decoupled outer gimbal (thesis 2.8.2.2), ``x_dot`` (..., 3).

    The eta row with the inner gimbal's mass and inertia zeroed
    (``p.c_outer_only``), so ``M12 = M22 = 0`` and ``M11 dd_eta = tau + f1``;
    eps, eps_dot held (they then drop out).
    """
    eta, deta, zo = (x[..., i] for i in range(3))
    M11, _, _, f1, _ = _joint_terms(p.c_outer_only, eta, eps, deta, eps_dot, w, p.g)
    tau = u[..., 0] - dahl_torque(zo, p.sigma0_eq[0])
    return np.stack([deta, (tau + f1) / M11,
                     dahl_rate(zo, deta, p.sigma0_eq[0], p.Tc_eq[0])], axis=-1)


def outer_h(x, w, p):
    """Decoupled outer outputs ``[eta, gyro_outer]`` (..., 2): eq 2.73."""
    eta, deta = x[..., 0], x[..., 1]
    wb, _, _ = base_motion(w, p.g)
    go, _ = dynamics.gyro_rates(np.cos(eta), np.sin(eta), deta, 0.0, wb)
    return np.stack([eta, go], axis=-1)


#: A design model: names, the integrated (position) states, and ``f(x, u, w)``, ``h(x, w)``.
Model = namedtuple("Model", ["name", "states", "inputs", "outputs", "integrated", "f", "h"])


def coupled_model(p):
    """The coupled model as a :data:`Model` (gains file key ``global``)."""
    return Model("global", COUPLED_STATES, tuple(MODELS["global"][1]),
                 ("eta", "eps", "gyro_outer", "gyro_inner"), (0, 1),
                 lambda x, u, w: coupled_f(x, u, w, p), lambda x, w: coupled_h(x, w, p))


def inner_model(p, eta=0.0, eta_dot=0.0):
    """The decoupled inner model with eta, eta_dot held (gains file key ``local_inner``)."""
    return Model("local_inner", INNER_STATES, tuple(MODELS["local_inner"][1]),
                 ("eps", "gyro_inner"), (0,),
                 lambda x, u, w: inner_f(x, u, w, p, eta, eta_dot),
                 lambda x, w: inner_h(x, w, p, eta))


def outer_model(p, eps=0.0, eps_dot=0.0):
    """The decoupled outer model (gains file key ``local_outer``)."""
    return Model("local_outer", OUTER_STATES, tuple(MODELS["local_outer"][1]),
                 ("eta", "gyro_outer"), (0,),
                 lambda x, u, w: outer_f(x, u, w, p, eps, eps_dot),
                 lambda x, w: outer_h(x, w, p))
