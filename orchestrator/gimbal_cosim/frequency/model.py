"""The rate loops as the design pipeline linearises them, continuous and sampled as the co-simulation runs them.

The plant is :func:`gimbal_design.models.coupled_model` (the plant's own
equations) linearised by the design pipeline's complex-step Jacobians
(:func:`gimbal_design.linearize.jacobians`) at the run's pose, trimmed
(:func:`gimbal_design.trim.coupled_trim_points`: the motors hold the static
load, the friction states are 0). Both rate PIs (gains from the controller's
parameters) close both loops; the loop gain of one axis is taken with the
other axis's loop closed (one loop at a time).

Two forms of the same loop:

* **continuous**: the design model as it stands, ``dx/dt = A x + B tau + G w``,
  friction as its linear pre-sliding spring (the Dahl state ``z`` integrates
  the relative rate, torque ``-sigma0 z``), ``C(s) = Kp + Ki / s``, no motors
  (thesis 2.8: no design model contains them).
* **sampled** (what a co-simulation step does, Gauss-Seidel order
  environment, actuators, plant, controller, one sample time ``T``):
  the rigid part of the plant (friction spring removed) discretised by
  python-control's ``c2d`` (zero-order hold: every input is held over the
  step); per step ``k``

  - the controller's command ``u_c[k] = -C(z) gyro[k]``, ``C(z) = Kp + Ki T/2
    (z + 1)/(z - 1)`` (the trapezoidal PI, gimbal_controller.discrete);
  - the actuators, given ``u[k] = u_c[k] + d[k]`` and the relative rate at
    ``t_k``, end the step with the motor torque ``m[k+1] = a m[k] + (1 - a)
    u[k]`` (the current loop's pole-zero-cancelled design:
    ``a = exp(-2 pi f_bw T)``) and the bristle ``z[k+1] = z[k] + T v[k]``
    (the Dahl update linearised at rest), and hand the plant
    ``tau[k] = m[k+1] - sigma0 z[k+1]`` for its step;
  - the plant steps with that torque and with the environment's base motion
    at ``t_{k+1}`` (the environment steps first), both held.

The line of sight is measured as the plant's boresight deviation from its
initial direction (:func:`gimbal_cosim.results.derived.deviation_right`,
``deviation_up``), so the model's is the same function linearised
(:func:`los_jacobian`) of the joint angles and the base angles; a ratio of
sinusoidal rates is the ratio of their angles.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

#: The gimbal axes, in the models' order.
AXES = ("outer", "inner")
#: The base rate each axis stabilises against: the outer (eta) axis turns about the deck's z
#: axis (yaw), the inner (eps) about the outer gimbal's y axis, the deck's y at eta = 0 (pitch).
BASE_AXIS = {"outer": "yaw", "inner": "pitch"}
#: The base angles whose rejection is measured per axis: its own, and for the outer axis (the LOS's
#: right deviation) the deck's roll too, which turns a raised line of sight across itself by
#: sin(eps) of it (the path the thesis's outer gyro, about the deck normal, does not see).
REJECTION_BASES = {"outer": ("yaw", "roll"), "inner": ("pitch",)}
#: The base angles of :func:`los_jacobian`'s last columns, in order.
BASE_ANGLES = ("yaw", "pitch", "roll")
#: Actuator parameters that switch friction off (the model's spring is then 0).
FRICTION_KEYS = ("friction_model", "T_fric_motor_outer", "T_fric_motor_inner")


@dataclass(frozen=True)
class Loop:
    """Both rate loops linearised at a pose.

    Attributes
    ----------
    step_s : float
        Sample time ``T`` of the sampled form, s.
    A, B, G, C, P : ndarray
        Continuous design model: 6 states ``[eta, eps, eta_dot, eps_dot, z_outer, z_inner]``,
        inputs the motor torques (N m), disturbances in :data:`gimbal_design.gains.DISTURBANCES`
        order, outputs the two gyros (rad/s).
    Ad, Bd, Gd : ndarray
        The rigid part (first 4 states, friction spring removed) discretised with a zero-order hold.
    sigma0 : ndarray
        Friction spring per axis, N m/rad (0 where friction is off).
    kp, ki : ndarray
        Rate PI gains per axis (N m s/rad, N m/rad).
    current_pole : float
        ``a``: the motor torque's pole per sample.
    los : ndarray
        (2, 5): LOS deviation (right, up) per rad of ``[eta, eps, yaw, pitch, roll]``.
    trim_nm : ndarray
        The motor torques that hold the pose, N m.
    """

    step_s: float
    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray
    P: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    Gd: np.ndarray
    sigma0: np.ndarray
    kp: np.ndarray
    ki: np.ndarray
    current_pole: float
    los: np.ndarray
    trim_nm: np.ndarray


def linearise(plant: Mapping, actuators: Mapping, controller: Mapping, step_s: float,
              friction: bool = True) -> Loop:
    """The rate loops of a closed-loop system at its initial pose (the plant's ``eta0``, ``eps0``),
    level deck.

    Parameters
    ----------
    plant, actuators, controller : mapping
        The blocks' parameters as the run sets them (defaults for the rest).
    step_s : float
        The common communication step, s.
    friction : bool
        Keep the friction spring (False: the run has friction off).
    """
    import control

    from gimbal_actuators.params import validate as actuator_params
    from gimbal_controller.params import validate as controller_params
    from gimbal_design import linearize, models, trim

    act = {k: v for k, v in actuators.items() if friction or k not in FRICTION_KEYS}
    p = models.design_parameters(dict(plant), act)
    pose = trim.coupled_trim_points(p, p.plant["eta0"], p.plant["eps0"], np.zeros(8))
    x_e, u_e, w_e = pose.x[0], pose.u[0], pose.w[0]
    if not friction:
        p = dataclasses.replace(p, sigma0_eq=(0.0, 0.0))
    full = linearize.jacobians(models.coupled_model(p), x_e, u_e, w_e)
    rigid = linearize.jacobians(models.coupled_model(dataclasses.replace(p, sigma0_eq=(0.0, 0.0))),
                                x_e, u_e, w_e)
    r = slice(0, 4)
    gyro = slice(2, 4)
    sampled = control.c2d(control.ss(rigid.A[r, r], np.hstack([rigid.B[r], rigid.G[r]]), rigid.C[gyro, r], 0.0),
                          step_s, "zoh")
    c = controller_params(dict(controller))
    a = actuator_params(dict(actuators))
    return Loop(step_s=step_s, A=full.A, B=full.B, G=full.G, C=full.C[gyro], P=full.P[gyro],
                Ad=np.asarray(sampled.A), Bd=np.asarray(sampled.B)[:, :2], Gd=np.asarray(sampled.B)[:, 2:],
                sigma0=np.array(p.sigma0_eq, dtype=float),
                kp=np.array([c["Kp_rate_outer"], c["Kp_rate_inner"]]),
                ki=np.array([c["Ki_rate_outer"], c["Ki_rate_inner"]]),
                current_pole=float(np.exp(-2.0 * np.pi * a["current_bw_hz"] * step_s)),
                los=los_jacobian(p.plant["eta0"], p.plant["eps0"]), trim_nm=np.array(u_e, dtype=float))


@dataclass(frozen=True)
class DesignedLoop:
    """The designed controller's rate loops (mode ``stabilise``) as its design linearises them
    (:mod:`gimbal_design.stabilise`), at a pose, broken at the motor command.

    The plant is the design's: the coupled rigid gimbal (the Dahl bristles
    dropped), the loops' gyros (cross-elevation per cos(eps), elevation) as
    outputs, sampled with a zero-order hold and the actuators' current loop
    as the co-simulation step runs it. The controller is the two PIs with
    their roll-offs on the gyros and the gravity feedforward, linearised in
    the encoder angles (``F``): the measurement breaks the loop at the motor
    command, where the feedforward is part of the command, while the design's
    margins close it inside the plant (the two differ by the unbalance's
    stiffness against the loops', a few N m/rad against 10^4). With the
    other axis closed, ``L_k = M_kk - M_kj M_jk / (1 + M_jj)`` of ``M = K P_gyro
    - F P_angle``. It describes the loop gain without friction (the ``rigid``
    case), and no rejection: the base motion reaches the loops through the
    deck IMU (2 ms late) and the controller's friction estimate too, which
    the design model does not contain.

    Attributes
    ----------
    step_s : float
    A, B, C : ndarray
        The continuous rigid gimbal, no feedforward (4 states ``[eta, eps, eta_dot, eps_dot]``),
        its gyro outputs.
    Ad, Bd : ndarray
        Its zero-order-hold sampling.
    F : ndarray
        (2, 2): the gravity feedforward's torques per rad of ``[eta, eps]`` (0: none fed forward).
    gains : dict
        ``Kp_stab_*``, ``Ki_stab_*``, ``rolloff_hz_*`` of the controller.
    current_bw_hz : float
    closed_loop_radius : float
        The largest eigenvalue modulus of the sampled rate dynamics closed by both loops (the
        design's :func:`gimbal_design.stabilise.closed_loop`).
    trim_nm : ndarray
        The motors' share of the static load beyond the gravity fed forward, N m.
    """

    step_s: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    F: np.ndarray
    gains: dict
    current_bw_hz: float
    closed_loop_radius: float
    trim_nm: np.ndarray


def linearise_designed(plant: Mapping, actuators: Mapping, controller: Mapping, step_s: float) -> DesignedLoop:
    """The designed rate loops of a closed-loop system in mode ``stabilise`` at its initial pose
    (the plant's ``eta0``, ``eps0``), level deck, with the controller's gains and gravity model
    (none when its ``feedforward`` is ``none`` or ``base_motion``)."""
    from gimbal_controller.params import validate as controller_params
    from gimbal_design import models, stabilise, trim

    act = {k: v for k, v in actuators.items() if k not in FRICTION_KEYS}   # the design drops the bristles
    p = models.design_parameters(dict(plant), act)
    c = controller_params(dict(controller))
    fed = dict(controller) if str(c["feedforward"]) in ("full", "gravity") else {**controller, "m_outer": 0.0,
                                                                                   "m_inner": 0.0}
    cp, c_model = stabilise.gravity_model(fed)
    _, no_model = stabilise.gravity_model({**controller, "m_outer": 0.0, "m_inner": 0.0})
    t = trim.coupled_trim_points(p, p.plant["eta0"], p.plant["eps0"], np.zeros(8))
    ff = stabilise.feedforward(t.x, t.w, cp, c_model)
    A, B, C = stabilise.rigid_model(p, cp, no_model, t.x, t.u, t.w)
    Ad, Bd = stabilise.sampled(A, B, step_s)
    h = 1e-20
    F = np.zeros((2, 2))
    for j in range(2):   # complex step in eta, eps
        x = t.x.astype(complex)
        x[:, j] += 1j * h
        F[:, j] = stabilise.feedforward(x, t.w, cp, c_model)[0].imag / h
    gains = {k: float(c[k]) for a in AXES for k in (f"Kp_stab_{a}", f"Ki_stab_{a}", f"rolloff_hz_{a}")}
    bw = float(p.actuators["current_bw_hz"])
    Adf, Bdf, Cf, *_ = stabilise.linearised(p, cp, c_model, points=(t.x, t.u - ff, t.w))
    M = stabilise.closed_loop(Adf, Bdf, Cf, gains, step_s, bw)
    return DesignedLoop(step_s=step_s, A=A[0], B=B[0], C=C[0], Ad=Ad[0], Bd=Bd[0], F=F, gains=gains,
                        current_bw_hz=bw, closed_loop_radius=float(np.abs(np.linalg.eigvals(M[0])).max()),
                        trim_nm=np.array((t.u - ff)[0], dtype=float))


def _designed_loop_gain(loop: DesignedLoop, f_hz, sampled: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(L_outer, L_inner)`` of :class:`DesignedLoop` (its docstring)."""
    from gimbal_design import stabilise

    w = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    angles = np.hstack([np.eye(2), np.zeros((2, 2))])
    K = np.zeros((len(w), 2, 2), dtype=complex)
    if sampled:
        act = stabilise.actuator_response(w, loop.step_s, loop.current_bw_hz)[:, None, None]
        Pg = stabilise.plant_response(loop.Ad[None], loop.Bd[None], loop.C[None], w, loop.step_s)[0] * act
        Pa = stabilise.plant_response(loop.Ad[None], loop.Bd[None], angles[None], w, loop.step_s)[0] * act
        for k, a in enumerate(AXES):
            K[:, k, k] = stabilise.controller_response(loop.gains[f"Kp_stab_{a}"], loop.gains[f"Ki_stab_{a}"],
                                                       loop.gains[f"rolloff_hz_{a}"], w, loop.step_s)
    else:
        s = 1j * w
        X = np.linalg.solve(s[:, None, None] * np.eye(4) - loop.A, np.broadcast_to(loop.B, (len(w), 4, 2)))
        Pg, Pa = loop.C @ X, angles @ X
        for k, a in enumerate(AXES):
            c = loop.gains[f"Kp_stab_{a}"] + loop.gains[f"Ki_stab_{a}"] / s
            wr = 2.0 * np.pi * loop.gains[f"rolloff_hz_{a}"]
            K[:, k, k] = c * wr / (s + wr) if wr > 0.0 else c
    M = K @ Pg - loop.F @ Pa
    m11, m12, m21, m22 = M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1]
    return m11 - m12 * m21 / (1.0 + m22), m22 - m21 * m12 / (1.0 + m11)


def los_jacobian(eta: float, eps: float, h: float = 1e-6) -> np.ndarray:
    """(2, 5): the LOS deviation right and up (rad) per rad of ``[eta, eps, yaw, pitch, roll]`` at the
    pose ``eta``, ``eps`` on a level deck, by central differences of the measured quantity itself."""
    from gimbal_plant.kinematics import inner_attitude

    from ..results.derived import deviation_right, deviation_up

    q0 = np.array([eta, eps, 0.0, 0.0, 0.0])

    def boresight(q):
        r = inner_attitude(q[2], q[3], q[4], q[0], q[1])
        return np.array([r[0][0], r[1][0], r[2][0]])

    a0 = boresight(q0)
    J = np.zeros((2, 5))
    for j in range(5):
        e = np.zeros(5)
        e[j] = h
        plus, minus = np.array([a0, boresight(q0 + e)]), np.array([a0, boresight(q0 - e)])
        J[0, j] = (deviation_right(plus)[1] - deviation_right(minus)[1]) / (2.0 * h)
        J[1, j] = (deviation_up(plus)[1] - deviation_up(minus)[1]) / (2.0 * h)
    return J


def base_motion(axis: str, w_rad_s: float, base: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Phasors of the design model's disturbances and of the base angles (:data:`BASE_ANGLES`) for a
    unit sinusoid of the base angle ``base`` (default the one ``axis`` stabilises against), at ``w_rad_s``."""
    from gimbal_design.gains import DISTURBANCES

    base = base or BASE_AXIS[axis]
    s = 1j * w_rad_s
    names = {"yaw": (None, "dpsi", "ddpsi"), "pitch": ("theta", "dtheta", "ddtheta"),
             "roll": ("phi", "dphi", "ddphi")}[base]
    W = np.zeros(len(DISTURBANCES), dtype=complex)
    for name, value in zip(names, (1.0, s, s * s)):
        if name is not None:
            W[DISTURBANCES.index(name)] = value
    angles = np.array([1.0 if b == base else 0.0 for b in BASE_ANGLES], dtype=complex)
    return W, angles


def _respond(loop: Loop, f_hz: float, sampled: bool, torque: np.ndarray, W: np.ndarray):
    """``(angles, u_c)``: the phasors of ``[eta, eps]`` and of both commands for an added torque
    ``torque`` and disturbances ``W`` at ``f_hz``."""
    w = 2.0 * np.pi * f_hz
    if sampled:
        T = loop.step_s
        z = np.exp(1j * w * T)
        a = loop.current_pole
        S = (1.0 - a) * z / (z - a)
        K = np.diag(loop.kp + loop.ki * T / 2.0 * (z + 1.0) / (z - 1.0))
        Cg = loop.C[:, :4]
        E = np.zeros((2, 4))
        E[0, 2] = E[1, 3] = 1.0   # the relative rates the bristles integrate
        M = (z * np.eye(4) - loop.Ad + loop.Bd @ np.diag(loop.sigma0) @ E * (z * T / (z - 1.0))
             + loop.Bd @ (S * K) @ Cg)
        x = np.linalg.solve(M, loop.Bd @ (S * (torque - K @ loop.P @ W)) + loop.Gd @ W * z)
        y = Cg @ x + loop.P @ W
    else:
        s = 1j * w
        K = np.diag(loop.kp + loop.ki / s)
        M = s * np.eye(len(loop.A)) - loop.A + loop.B @ K @ loop.C
        x = np.linalg.solve(M, loop.B @ (torque - K @ loop.P @ W) + loop.G @ W)
        y = loop.C @ x + loop.P @ W
    return x[:2], -K @ y


def loop_gain(loop: Loop, f_hz: Sequence[float], axis: str, sampled: bool = True) -> np.ndarray:
    """``L = -U_c / U`` of ``axis``'s rate loop broken at the motor command, the other loop closed."""
    k = AXES.index(axis)
    if isinstance(loop, DesignedLoop):
        return _designed_loop_gain(loop, f_hz, sampled)[k]
    d = np.zeros(2)
    d[k] = 1.0
    out = []
    for f in f_hz:
        _x, uc = _respond(loop, f, sampled, d, np.zeros(loop.G.shape[1]))
        out.append(-uc[k] / (1.0 + uc[k]))
    return np.array(out)


def rejection(loop: Loop, f_hz: Sequence[float], axis: str, sampled: bool = True,
              base: str | None = None) -> np.ndarray:
    """LOS rate over base rate, ``axis``'s LOS deviation against the base angle ``base`` (default its
    own, :data:`BASE_AXIS`); None for a loop whose model does not describe it (:class:`DesignedLoop`)."""
    if not describes_rejection(loop):
        return None
    k = AXES.index(axis)
    out = []
    for f in f_hz:
        W, angles = base_motion(axis, 2.0 * np.pi * f, base)
        x, _uc = _respond(loop, f, sampled, np.zeros(2), W)
        out.append(loop.los[k, :2] @ x + loop.los[k, 2:] @ angles)   # per unit base angle
    return np.array(out)


def start_rate(loop: Loop, axis: str, base: str, f_hz: Sequence[float], amplitudes: Sequence[float]) -> float:
    """The relative rate of ``axis`` (rad/s) at t = 0 in the sampled model's periodic response to the base
    angle ``base`` moving as ``sum a_i sin(2 pi f_i t)``: ``sum a_i w_i Re X(w_i)``, ``X`` the joint angle's
    phasor per unit base angle. A deck-motion run that starts there starts in its steady state."""
    k = AXES.index(axis)
    total = 0.0
    for f, a in zip(f_hz, amplitudes):
        w = 2.0 * np.pi * f
        W, _angles = base_motion(axis, w, base)
        x, _uc = _respond(loop, f, True, np.zeros(2), W)
        total += a * w * float(np.real(x[k]))
    return total


def describes_rejection(loop) -> bool:
    """Whether ``loop``'s model gives the rejection (:func:`rejection`)."""
    return not isinstance(loop, DesignedLoop)


def describes_friction(loop) -> bool:
    """Whether ``loop``'s model keeps the friction's pre-sliding spring (a case with friction on is then
    checked against it)."""
    return not isinstance(loop, DesignedLoop)


def slowest_time_constant(loop: Loop, axis: str | None = None) -> float:
    """The time constant (s) of the slowest decaying mode of the continuous closed loop (of those that
    move ``axis`` most, given one).

    Modes at 0 are left out: the angles in rate mode and the bristles' anchors
    (gimbal_design.linearize) move no rate. A mode belongs to the axis whose
    states (angle, rate, bristle, PI integrator) carry most of its eigenvector.
    """
    if isinstance(loop, DesignedLoop):   # the sampled closed loop's slowest pole, both axes
        if loop.closed_loop_radius >= 1.0:
            raise ValueError("the linearised rate loops are not stable")
        return float(-loop.step_s / np.log(loop.closed_loop_radius))
    A, B, C = loop.A, loop.B, loop.C
    acl = np.block([[A - B @ np.diag(loop.kp) @ C, B @ np.diag(loop.ki)], [-C, np.zeros((2, 2))]])
    lam, vec = np.linalg.eig(acl)
    scale = max(1.0, float(np.abs(lam).max()))
    keep = np.abs(lam) > 1e-9 * scale
    if axis is not None:
        k = AXES.index(axis)
        mine = np.sum(np.abs(vec[k::2]) ** 2, axis=0) >= np.sum(np.abs(vec[1 - k::2]) ** 2, axis=0)
        keep &= mine
    moving = lam[keep]
    if not len(moving) or np.max(moving.real) >= 0.0:
        raise ValueError("the linearised rate loops are not stable")
    return float(-1.0 / np.max(moving.real))


__all__ = ["AXES", "BASE_AXIS", "REJECTION_BASES", "BASE_ANGLES", "FRICTION_KEYS", "Loop", "linearise", "DesignedLoop",
           "linearise_designed", "los_jacobian", "base_motion", "loop_gain", "rejection", "start_rate", "describes_rejection",
           "describes_friction", "slowest_time_constant"]
