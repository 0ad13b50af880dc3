"""The designed stabilisation modes' rate loops: loop shaping on the linearised plant (docs/STABILISATION.md).

Method: classical loop shaping, one loop per line-of-sight axis, on the
sampled linearisation of the coupled plant. Each loop is a PI with a
first-order roll-off (the controller's ``stabilise`` and ``point`` modes,
gimbal_controller.model), shaped by three numbers of :data:`SPEC`: the
crossover (20 Hz), the PI's corner a quarter of it below, the roll-off ten
times above; the proportional gain is the one that puts the crossover there
on the nominal plant. Why not H-infinity or LQG: the plant seen by each loop
is a rigid body (inertia 24.5 and 2.9 kg m^2 about the two LOS axes, with
the gravity unbalance fed forward and the secant correction removing the
elevation from the cross loop's gain), so the trade the requirements name,
bandwidth against gain and phase margin, is set by the three numbers
directly, and the result is a second-order controller per axis that the C
twin repeats operation by operation. A mixed-sensitivity H-infinity design
would give a tenth-order controller per loop for the same plant and no
better margins on it; LQG would put its weight on the gyro noise, which is
not what limits this loop (the base motion's torques are, and the
feedforward and the integral action take those).

The design model (:func:`los_model`) is the coupled model of
:mod:`.models` (the plant's own equations) with the controller's gravity
feedforward (its own CG model, :func:`gimbal_controller.stabilise.gravity_feedforward`)
added to the motor torques, and the two gyros the loops read as outputs
(cross-elevation, elevation). The Dahl bristle states are dropped: at rest
their linearisation is a spring of 92 and 108 N m/rad, three decades below
the loops' angle stiffness (their integral gains), which the friction
feedforward and the integral action treat as a disturbance; the ±20 %
friction runs (scenarios/sweeps/stabilise_robustness.yaml) show it. The loop
is sampled as the standard system runs it (docs/SCENARIOS.md, Coupling): the
command from the plant at t_k drives the actuators over [t_k, t_k+1], whose
current loop (1 kHz) gives the torque ``(1 - p) z / (z - p)`` of it,
``p = exp(-2 pi current_bw_hz h)``, held by the plant over the step (zero-order
hold). The margins are the loop-at-a-time margins: each loop broken with
the other closed.
"""
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from gimbal_actuators import params as actuator_params
from gimbal_controller import params as controller_params
from gimbal_controller import stabilise as law
from gimbal_plant import dynamics

from . import models, trim

#: The controller's sample time (the standard system's step), s.
H = 1e-3

#: The loop shape: crossover (Hz), crossover / PI corner, roll-off / crossover; the pointing
#: loop's crossover (Hz) and its PI corner ratio (point mode).
SPEC = {"crossover_hz": 20.0, "integral_ratio": 4.0, "rolloff_ratio": 10.0,
        "pointing_hz": 2.0, "pointing_ratio": 4.0}

#: The requirements (issue 18): at every trim of the grid, both loops.
REQUIRED = {"gain_margin_db": 6.0, "phase_margin_deg": 45.0}

#: The axes, in the controller's order: the outer motor drives the cross-elevation loop.
AXES = ("outer", "inner")

#: Significant digits of the gains (the controller's defaults are these numbers).
DIGITS = 3

#: Inertia and friction factors of the robustness sweep.
SWEEP = (0.8, 1.0, 1.2)

_INERTIAS = tuple(f"I{a}_{b}" for b in ("outer", "inner") for a in ("xx", "yy", "zz", "xy", "xz", "yz")) + (
    "I_rotor_outer", "I_rotor_inner")


def design_grid():
    """The trims the margins are checked at: eta over 5 values in [-pi, pi], eps over 11 in
    [-20, 80] deg, the deck still or at one of the 2^8 corners of the Table 2.6 bounds."""
    return trim.Grid(np.linspace(*trim.ETA_RANGE, 5), np.linspace(*trim.EPS_RANGE, 11), levels=(-1.0, 1.0))


def quick_grid():
    """A small grid for tests: eta 0 and pi/2, eps -20, 30, 80 deg, 2^8 corners and the still deck."""
    return trim.Grid(np.array([0.0, math.pi / 2]), np.radians([-20.0, 30.0, 80.0]), levels=(-1.0, 1.0))


def gravity_model(controller=None):
    """The controller's gravity model: validated controller parameters and their constants."""
    cp = controller_params.validate(controller, where="design (controller parameters)")
    return cp, law.gravity_constants(cp)


def los_outputs(x, w, p):
    """The loops' gyros ``[gyro_cross, gyro_inner]`` (..., 2) of the coupled state ``x``."""
    eta, eps, deta, deps = (x[..., i] for i in range(4))
    wb, _, _ = models.base_motion(w, p.g)
    ce, se, cp, sp = np.cos(eta), np.sin(eta), np.cos(eps), np.sin(eps)
    _, gi = dynamics.gyro_rates(ce, se, deta, deps, wb)
    return np.stack([dynamics.cross_elevation_rate(ce, se, cp, sp, deta, wb), gi], axis=-1)


def feedforward(x, w, cp, c_model):
    """The controller's gravity feedforward at the state ``x`` on the deck ``w`` (..., 2), N m."""
    eta, eps = x[..., 0], x[..., 1]
    g_eta, g_eps = dynamics.static_unbalance_torques(
        c_model, np.cos(eta), np.sin(eta), np.cos(eps), np.sin(eps),
        models.base_motion(w, cp["g"])[2])
    return np.stack([-g_eta, -g_eps], axis=-1)


def los_model(p, cp, c_model):
    """The design model: the coupled model with the gravity feedforward, the loops' gyros as outputs."""
    def f(x, u, w):
        return models.coupled_f(x, u + feedforward(x, w, cp, c_model), w, p)

    return models.Model("los", models.COUPLED_STATES, ("tau_outer", "tau_inner"), ("gyro_cross", "gyro_inner"),
                        (), f, lambda x, w: los_outputs(x, w, p))


def jacobians(model, x_e, u_e, w_e, h=1e-20):
    """A, B, C of ``model`` at each of the trims (rows of ``x_e``, ``u_e``, ``w_e``), by complex step.

    :func:`.linearize.jacobians` for a stack of trims: arrays (T, n, n), (T, n, m), (T, q, n).
    """
    x_e, u_e, w_e = (np.asarray(v, dtype=float) for v in (x_e, u_e, w_e))
    T, n = x_e.shape
    m = u_e.shape[1]
    N = n + m
    X = np.repeat(x_e[:, None, :].astype(complex), N, axis=1)
    U = np.repeat(u_e[:, None, :].astype(complex), N, axis=1)
    W = np.repeat(w_e[:, None, :], N, axis=1)
    X[:, np.arange(n), np.arange(n)] += 1j * h
    U[:, n + np.arange(m), np.arange(m)] += 1j * h
    df = model.f(X, U, W).imag / h          # (T, N, n): row r, derivative by variable r
    dh = model.h(X, W).imag / h             # (T, N, q)
    return (np.swapaxes(df[:, :n], 1, 2), np.swapaxes(df[:, n:], 1, 2), np.swapaxes(dh[:, :n], 1, 2))


def trims(p, cp, c_model, grid):
    """The grid's trims of the design model: ``(x, u, w)`` rows (still deck first, then the grid's
    (w, eta, eps) rows) and the largest residual ``|f|``, which is rounding."""
    still = trim.coupled_trim_points(p, grid.eta[:, None], grid.eps[None, :], np.zeros(8))
    moving = trim.coupled_trims(p, grid)
    x = np.vstack([still.x, moving.x])
    w = np.vstack([still.w, moving.w])
    u = np.vstack([still.u, moving.u]) - feedforward(x, w, cp, c_model)  # the motors' share
    model = los_model(p, cp, c_model)
    return x, u, w, float(np.max(np.abs(model.f(x, u, w))))


#: The rigid-body states of the design model (the bristle states dropped, module docstring).
RIGID = (0, 1, 2, 3)


def _expm(M, terms=20):
    """``expm`` of a stack of matrices of norm below 1/2 (the sampled plants': ~0.04) by its
    Taylor series, whose remainder is then below 2^-20 / 20!, far below rounding; scipy's
    (Pade, scaling and squaring) for any other stack."""
    if np.abs(M).sum(axis=-1).max() >= 0.5:
        return scipy.linalg.expm(M)
    out = term = np.broadcast_to(np.eye(M.shape[-1]), M.shape).copy()
    for k in range(1, terms + 1):
        term = term @ M / k
        out = out + term
    return out


def sampled(A, B, h=H):
    """Zero-order-hold discretisation of each ``(A, B)`` of a stack: ``(Ad, Bd)``."""
    T, n, m = B.shape
    big = np.zeros((T, n + m, n + m))
    big[:, :n, :n], big[:, :n, n:] = A * h, B * h
    E = _expm(big)
    return E[:, :n, :n], E[:, :n, n:]


def frequencies(n=250, h=H):
    """Frequencies of the loop's responses, rad/s: 0.05 Hz to the Nyquist frequency, log-spaced."""
    return np.logspace(math.log10(2 * math.pi * 0.05), math.log10(math.pi / h), n)


def plant_response(Ad, Bd, C, omega, h=H, chunk=400):
    """``C (zI - Ad)^-1 Bd`` at ``z = exp(j omega h)`` for each plant of the stack: (T, F, q, m)."""
    z = np.exp(1j * omega * h)
    n = Ad.shape[1]
    out = np.empty((Ad.shape[0], len(omega), C.shape[1], Bd.shape[2]), complex)
    for s in range(0, Ad.shape[0], chunk):
        a, b, c = Ad[s:s + chunk], Bd[s:s + chunk], C[s:s + chunk]
        M = z[None, :, None, None] * np.eye(n) - a[:, None]
        X = np.linalg.solve(M, np.broadcast_to(b[:, None], M.shape[:2] + b.shape[1:]))
        out[s:s + chunk] = c[:, None] @ X
    return out


def actuator_response(omega, h=H, current_bw_hz=None):
    """The actuators' torque per command over a step, ``(1 - p) z / (z - p)`` (module docstring)."""
    bw = actuator_params.DEFAULTS["current_bw_hz"] if current_bw_hz is None else current_bw_hz
    p = math.exp(-2.0 * math.pi * bw * h)
    z = np.exp(1j * omega * h)
    return (1.0 - p) * z / (z - p)


def controller_response(kp, ki, rolloff_hz, omega, h=H):
    """The rate loop's PI (Tustin) with its roll-off, as gimbal_controller.discrete.rate_loop_step samples it."""
    z = np.exp(1j * omega * h)
    c = kp + ki * h / 2.0 * (z + 1.0) / (z - 1.0)
    if rolloff_hz > 0.0:
        a = math.exp(-2.0 * math.pi * rolloff_hz * h)
        c = c * (1.0 - a) * z / (z - a)
    return c


def loops(P, k_outer, k_inner):
    """Loop-at-a-time transfer functions ``(L_outer, L_inner)`` of the 2x2 responses ``P`` (..., F, 2, 2)
    (outputs: cross-elevation error per cos(eps), elevation; inputs: outer, inner torque) under the
    controllers' responses, each loop broken with the other closed."""
    p11, p12, p21, p22 = P[..., 0, 0], P[..., 0, 1], P[..., 1, 0], P[..., 1, 1]
    return (k_outer * (p11 - p12 * k_inner * p21 / (1.0 + k_inner * p22)),
            k_inner * (p22 - p21 * k_outer * p12 / (1.0 + k_outer * p11)))


def margins(L, omega):
    """Gain margin (dB), phase margin (deg) and crossover (Hz) of each loop response ``L`` (..., F).

    The gain crossovers are where ``|L|`` passes 1, the phase margin the least
    ``180 - |arg L|`` among them; the phase crossovers where ``L`` passes the
    negative real axis (its imaginary part changes sign with the real part
    negative, or vanishes there, as at the Nyquist frequency), the gain margin
    the least ``|20 log10 |L||`` among them: the smallest change of the loop
    gain, up or down, that puts ``L`` on -1 (a crossing above 1, where a loop
    with two integrators starts near -180 deg at low frequency, is one that
    a gain reduction would reach). Crossings are interpolated linearly
    between the frequencies.
    """
    L = np.asarray(L)
    mag = np.abs(L)
    lm = np.log(mag)
    k_up = (lm[..., :-1] > 0.0) & (lm[..., 1:] <= 0.0) | (lm[..., :-1] <= 0.0) & (lm[..., 1:] > 0.0)
    f = np.where(k_up, lm[..., :-1] / np.where(k_up, lm[..., :-1] - lm[..., 1:], 1.0), 0.0)
    Lc = L[..., :-1] + f * (L[..., 1:] - L[..., :-1])
    pm_all = np.where(k_up, 180.0 - np.degrees(np.abs(np.angle(Lc))), np.inf)
    pm = pm_all.min(axis=-1)
    w_c = np.where(k_up, omega[:-1] + f * (omega[1:] - omega[:-1]), np.inf)
    crossover = np.take_along_axis(w_c, pm_all.argmin(axis=-1)[..., None], -1)[..., 0] / (2 * math.pi)
    im, re = L.imag, L.real
    tiny = 1e-9 * mag
    sign_change = (im[..., :-1] * im[..., 1:] < 0.0)
    g = np.where(sign_change, im[..., :-1] / np.where(sign_change, im[..., :-1] - im[..., 1:], 1.0), 0.0)
    re_c = re[..., :-1] + g * (re[..., 1:] - re[..., :-1])
    gm_all = np.where(sign_change & (re_c < 0.0), np.abs(20.0 * np.log10(np.abs(re_c))), np.inf)
    at_end = (np.abs(im[..., -1]) <= tiny[..., -1]) & (re[..., -1] < 0.0)
    gm_end = np.where(at_end, np.abs(20.0 * np.log10(np.abs(re[..., -1]))), np.inf)
    return np.minimum(gm_all.min(axis=-1), gm_end), pm, crossover


@dataclass
class Design:
    """The designed gains with their margins over the grid and the inertia sweep.

    Attributes
    ----------
    gains : dict
        The controller parameters: ``Kp_stab_*``, ``Ki_stab_*``, ``rolloff_hz_*``,
        ``Kp_point_*``, ``Ki_point_*`` (gimbal_controller.params names).
    inertia : dict
        The inertia each loop sees at the nominal trim (level boresight, still deck):
        the inverse of its torque's direct effect on its rate, kg m^2.
    margins : dict
        ``{axis: {"gain_margin_db": (T,), "phase_margin_deg": (T,), "crossover_hz": (T,)}}``,
        one value per trim of :attr:`trims`.
    trims : dict
        ``x``, ``w`` rows of the grid's trims (still deck first) and the largest trim residual.
    closed_loop_radius : ndarray
        Per trim, the largest eigenvalue modulus of the sampled rate dynamics closed by both loops.
    sweep : list of dict
        Per inertia factor: the least margins, the crossovers' range and the largest radius over
        the grid.
    pointing : dict
        The pointing loop's margins at the nominal trim, per axis (point mode).
    """

    gains: dict
    inertia: dict
    margins: dict
    trims: dict
    closed_loop_radius: np.ndarray
    sweep: list = field(default_factory=list)
    pointing: dict = field(default_factory=dict)

    def least(self):
        """``{axis: (least gain margin dB, least phase margin deg)}`` over the grid."""
        return {a: (float(m["gain_margin_db"].min()), float(m["phase_margin_deg"].min()))
                for a, m in self.margins.items()}

    def meets(self, required=REQUIRED):
        """Whether every trim, and every inertia factor of the sweep, meets the required margins
        with a stable closed loop."""
        rows = [self.least()[a] for a in AXES] + [(s["gain_margin_db"], s["phase_margin_deg"]) for s in self.sweep]
        stable = self.closed_loop_radius.max() < 1.0 and all(s["closed_loop_radius"] < 1.0 for s in self.sweep)
        return stable and all(gm >= required["gain_margin_db"] and pm >= required["phase_margin_deg"]
                              for gm, pm in rows)


def _round(x, digits=DIGITS):
    return float(f"{x:.{digits}g}")


def _design_params(factor=1.0):
    """Design parameters with every inertia of the plant (tensors and rotors) times ``factor``."""
    plant = None if factor == 1.0 else {n: factor * v for n, v in
                                        models.plant_params.validate().items() if n in _INERTIAS}
    return models.design_parameters(plant=plant)


def linearised(p, cp, c_model, grid=None, points=None):
    """The sampled rigid design model at trims: ``(Ad, Bd, C, B, x, w, residual)``, the
    cross-elevation output divided by cos(eps) (the secant correction), ``B`` the continuous one.

    The trims are the grid's (:func:`trims`) or ``points``, ``(x, u, w)`` rows of the coupled model.
    """
    x, u, w, residual = trims(p, cp, c_model, grid) if points is None else (*points, 0.0)
    A, B, C = rigid_model(p, cp, c_model, x, u, w)
    Ad, Bd = sampled(A, B)
    return Ad, Bd, C, B, x, w, residual


def rigid_model(p, cp, c_model, x, u, w):
    """The continuous rigid design model at the trims ``(x, u, w)`` (rows): stacks ``A``, ``B``, ``C``,
    the cross-elevation output divided by cos(eps) (the secant correction)."""
    A, B, C = jacobians(los_model(p, cp, c_model), x, u, w)
    A, B, C = A[:, RIGID][:, :, RIGID], B[:, RIGID], C[:, :, RIGID]
    C = C.copy()
    C[:, 0] /= np.maximum(np.cos(x[:, 1]), law.COS_EPS_MIN)[:, None]
    return A, B, C


def nominal(p, cp, c_model):
    """The nominal trim, level boresight on a still deck (eta = eps = 0): :func:`linearised` of it."""
    t = trim.coupled_trim_points(p, 0.0, 0.0, np.zeros(8))
    u = t.u - feedforward(t.x, t.w, cp, c_model)
    return linearised(p, cp, c_model, points=(t.x, u, t.w))


def shape_gains(Ad, Bd, C, spec=SPEC, h=H):
    """The gains of ``spec`` on one sampled plant: each axis's Kp puts ``|L| = 1`` at the crossover
    on its own channel (the other loop open), python-control evaluating the plant's response;
    the pointing PI's Kp is its crossover (rad/s) on the closed rate loops, unity to it."""
    import control

    wc = 2.0 * math.pi * spec["crossover_hz"]
    wp = 2.0 * math.pi * spec["pointing_hz"]
    rolloff = spec["rolloff_ratio"] * spec["crossover_hz"]
    plant = control.ss(Ad, Bd, C, np.zeros((2, 2)), h)
    response = plant(np.exp(1j * wc * h))
    act = actuator_response(np.array([wc]), h)[0]
    gains = {}
    for k, axis in enumerate(AXES):
        shape = controller_response(1.0, wc / spec["integral_ratio"], rolloff, np.array([wc]), h)[0]
        kp = _round(1.0 / abs(shape * act * complex(response[k, k])))
        gains[f"Kp_stab_{axis}"] = kp
        gains[f"Ki_stab_{axis}"] = _round(kp * wc / spec["integral_ratio"])
        gains[f"rolloff_hz_{axis}"] = rolloff
        gains[f"Kp_point_{axis}"] = _round(wp)
        gains[f"Ki_point_{axis}"] = _round(wp * wp / spec["pointing_ratio"])
    return gains


def loop_gains(Ad, Bd, C, gains, omega, h=H, current_bw_hz=None):
    """The sampled loop-at-a-time transfer functions ``(L_outer, L_inner)`` (..., F) of the plants
    ``(Ad, Bd, C)`` (stacks) under ``gains`` at ``omega`` (rad/s): actuators, plant, gyros, the PIs
    with their roll-offs."""
    P = plant_response(Ad, Bd, C, omega, h) * actuator_response(omega, h, current_bw_hz)[None, :, None, None]
    k = [controller_response(gains[f"Kp_stab_{a}"], gains[f"Ki_stab_{a}"], gains[f"rolloff_hz_{a}"], omega, h)
         for a in AXES]
    return loops(P, k[0], k[1])


def _margin_table(Ad, Bd, C, gains, omega):
    out = {}
    for axis, L in zip(AXES, loop_gains(Ad, Bd, C, gains, omega)):
        gm, pm, fc = margins(L, omega)
        out[axis] = {"gain_margin_db": gm, "phase_margin_deg": pm, "crossover_hz": fc}
    return out


def closed_loop(Ad, Bd, C, gains, h=H, current_bw_hz=None):
    """The sampled rate dynamics ``(deta, deps)`` closed by both loops: a stack of state matrices.

    State at step k: the rates ``v_k``, the actuators' torques of the step before, per axis the
    PI's state ``s`` and the roll-off's last output ``y``; with the error ``e_k = -C v_k`` (zero
    command) a step is ``y_k = a y + (1 - a)(d e_k + s)``, ``d = kp + ki h / 2``,
    ``s+ = s + ki h e_k`` (the PI's transfer function ``d + ki h / (z - 1)``, the Tustin PI's),
    ``tau_k = p tau + (1 - p) y_k`` and ``v_k+1 = Ad v_k + Bd tau_k``. The angle states are left
    out: they reach the loops only through the base-motion terms of a trim with deck rates, and a
    rate loop does not hold them (their drift is the LOS's angle error, which the margins and the
    co-simulation measure).
    """
    bw = actuator_params.DEFAULTS["current_bw_hz"] if current_bw_hz is None else current_bw_hz
    pa = math.exp(-2.0 * math.pi * bw * h)
    r = [2, 3]
    T = Ad.shape[0]
    M = np.zeros((T, 8, 8))
    Arr, Br, Cr = Ad[:, r][:, :, r], Bd[:, r], C[:, :, r]
    for k, axis in enumerate(AXES):
        kp, ki, fr = gains[f"Kp_stab_{axis}"], gains[f"Ki_stab_{axis}"], gains[f"rolloff_hz_{axis}"]
        a = math.exp(-2.0 * math.pi * fr * h) if fr > 0.0 else 0.0
        d = kp + ki * h / 2.0
        i_t, i_s, i_y = 2 + k, 4 + 2 * k, 5 + 2 * k
        M[:, i_s, i_s] = 1.0
        M[:, i_s, 0:2] = -ki * h * Cr[:, k]
        M[:, i_y, i_y] = a
        M[:, i_y, i_s] = 1.0 - a
        M[:, i_y, 0:2] = -(1.0 - a) * d * Cr[:, k]
        M[:, i_t, i_t] = pa
        M[:, i_t, :] += (1.0 - pa) * M[:, i_y, :]
    M[:, 0:2, :] = np.einsum("tij,tjk->tik", Br, M[:, 2:4, :])
    M[:, 0:2, 0:2] += Arr
    return M


def pointing_margins(Ad, Bd, C, eps, gains, omega, h=H):
    """The pointing loops' margins at one trim (point mode), each broken with every other loop
    closed: outputs the LOS angles ``(cos(eps) eta, eps)``, inputs the LOS rate commands."""
    act = actuator_response(omega)[:, None, None]
    c = max(math.cos(eps), law.COS_EPS_MIN)
    angles = np.array([[math.cos(eps), 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
    P = plant_response(Ad[None], Bd[None], C[None], omega)[0] * act
    ang = plant_response(Ad[None], Bd[None], angles[None], omega)[0] * act
    K = np.zeros((len(omega), 2, 2), complex)
    for k, a in enumerate(AXES):
        K[:, k, k] = controller_response(gains[f"Kp_stab_{a}"], gains[f"Ki_stab_{a}"], gains[f"rolloff_hz_{a}"],
                                         omega)
    # the rate loops closed, tau = K (diag(1/c, 1) r - y): the angles per LOS rate command
    G = ang @ K @ np.linalg.inv(np.eye(2) + P @ K) @ np.diag([1.0 / c, 1.0])
    z = np.exp(1j * omega * h)
    kpt = [gains[f"Kp_point_{a}"] + gains[f"Ki_point_{a}"] * h / 2.0 * (z + 1.0) / (z - 1.0) for a in AXES]
    out = {}
    for L, a in zip(loops(G, kpt[0], kpt[1]), AXES):
        gm, pm, fc = margins(L, omega)
        out[a] = {"gain_margin_db": float(gm), "phase_margin_deg": float(pm), "crossover_hz": float(fc)}
    return out


def design(grid=None, spec=SPEC, controller=None, sweep=SWEEP):
    """The designed gains, their margins at every trim of ``grid`` and the inertia sweep.

    Parameters
    ----------
    grid : trim.Grid, optional
        Default :func:`design_grid`.
    spec : dict
        The loop shape (:data:`SPEC`).
    controller : dict, optional
        Controller parameter overrides (its gravity model).
    sweep : sequence of float
        Inertia factors of the sweep (the gains held).

    Returns
    -------
    Design
    """
    grid = design_grid() if grid is None else grid
    cp, c_model = gravity_model(controller)
    p = _design_params()
    Ad0, Bd0, C0, B0, *_ = nominal(p, cp, c_model)
    gains = shape_gains(Ad0[0], Bd0[0], C0[0], spec)
    omega = frequencies()
    Ad, Bd, C, _B, x, w, residual = linearised(p, cp, c_model, grid)
    out = Design(gains=gains, inertia={a: float(1.0 / B0[0, 2 + k, k]) for k, a in enumerate(AXES)},
                 margins=_margin_table(Ad, Bd, C, gains, omega),
                 trims={"x": x, "w": w, "residual": residual},
                 closed_loop_radius=np.abs(np.linalg.eigvals(closed_loop(Ad, Bd, C, gains))).max(axis=1),
                 pointing=pointing_margins(Ad0[0], Bd0[0], C0[0], 0.0, gains, omega))
    for factor in sweep:
        Adq, Bdq, Cq = (Ad, Bd, C) if factor == 1.0 else linearised(_design_params(factor), cp, c_model, grid)[:3]
        t = _margin_table(Adq, Bdq, Cq, gains, omega)
        radius = np.abs(np.linalg.eigvals(closed_loop(Adq, Bdq, Cq, gains))).max(axis=1)
        out.sweep.append({"inertia_factor": factor,
                          "gain_margin_db": float(min(t[a]["gain_margin_db"].min() for a in AXES)),
                          "phase_margin_deg": float(min(t[a]["phase_margin_deg"].min() for a in AXES)),
                          "crossover_hz": {a: (float(t[a]["crossover_hz"].min()), float(t[a]["crossover_hz"].max()))
                                           for a in AXES},
                          "closed_loop_radius": float(radius.max())})
    return out


def summary(d: Design) -> str:
    """``d`` as Markdown: the gains, the margins per axis over the grid, the pointing loops and the sweep."""
    n = len(d.trims["x"])
    lines = ["| parameter | value |", "|---|---|"]
    lines += [f"| `{k}` | {v:g} |" for k, v in sorted(d.gains.items())]
    lines += ["", f"Margins over the {n} trims (loop-at-a-time, the other loop closed; largest closed-loop "
              f"eigenvalue modulus {d.closed_loop_radius.max():.4f}, trim residual {d.trims['residual']:.1e}):", "",
              "| loop | seen inertia (kg m^2) | gain margin (dB) | phase margin (deg) | crossover (Hz) |",
              "|---|---|---|---|---|"]
    names = {"outer": "cross-elevation (outer motor)", "inner": "elevation (inner motor)"}
    for a in AXES:
        m = d.margins[a]
        lines.append(f"| {names[a]} | {d.inertia[a]:.3f} | {m['gain_margin_db'].min():.1f} to "
                     f"{m['gain_margin_db'].max():.1f} | {m['phase_margin_deg'].min():.1f} to "
                     f"{m['phase_margin_deg'].max():.1f} | {m['crossover_hz'].min():.2f} to "
                     f"{m['crossover_hz'].max():.2f} |")
    lines += ["", "Pointing loops (point mode) at the nominal trim:", "",
              "| loop | gain margin (dB) | phase margin (deg) | crossover (Hz) |", "|---|---|---|---|"]
    lines += [f"| {names[a]} | {p['gain_margin_db']:.1f} | {p['phase_margin_deg']:.1f} | {p['crossover_hz']:.2f} |"
              for a, p in d.pointing.items()]
    lines += ["", "Inertia sweep (the plant's inertias times the factor, the gains held; least over the grid "
              "and both loops):", "",
              "| inertia factor | gain margin (dB) | phase margin (deg) | crossovers (Hz) | closed-loop radius |",
              "|---|---|---|---|---|"]
    for s in d.sweep:
        fc = ", ".join(f"{a} {lo:.1f}-{hi:.1f}" for a, (lo, hi) in s["crossover_hz"].items())
        lines.append(f"| {s['inertia_factor']:g} | {s['gain_margin_db']:.1f} | {s['phase_margin_deg']:.1f} | "
                     f"{fc} | {s['closed_loop_radius']:.4f} |")
    verdict = "meets" if d.meets() else "does NOT meet"
    lines += ["", f"The design {verdict} the requirements ({REQUIRED['gain_margin_db']:g} dB, "
              f"{REQUIRED['phase_margin_deg']:g} deg) at every trim and inertia factor."]
    return "\n".join(lines) + "\n"
