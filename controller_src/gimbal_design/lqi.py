"""LQI design: integral augmentation, Bryson's rule, LQR (thesis 3.2, eqs 3.6-3.10).

Augmentation (eq 3.6), positions only: ``xi_dot = r - y_pos`` with
``y_pos = C_pos x`` the axis angles (both for the coupled model, the axis
angle for a decoupled one). The thesis integrates all outputs, gyro rates
included; the integral of a rate error is a second copy of the angle
(``xi_rate + angle`` constant without base motion), one more uncontrollable
mode at 0, so it is left out::

    z = [dx; xi],  A_hat = [[A, 0], [-C_pos, 0]],  B_hat = [[B], [0]],
    E_r = [[0], [I]] (reference),  V_hat = [[G], [-P_pos]] (disturbance).

Control law (eq 3.8): ``u = u_e - K (x - x_e) + K_xi xi``, ``K_hat = [K, -K_xi]``.

Bryson's rule (eqs 3.9-3.10): ``Q = diag(1 / z_max^2)``, ``R = rho diag(1 / u_max^2)``.

The bristle anchors. Linearised at rest the friction state is a spring
(``dz/dt = v``, torque ``-sigma0_eq z``), and ``angle - z`` is a constant of
the linear motion (:mod:`.linearize`): a mode at exactly 0 that neither u,
nor r, nor w reaches. ``control.lqr`` on the whole ``(A_hat, B_hat)`` has no
stabilising solution to find (its Hamiltonian has eigenvalues at 0), so
:func:`design` finds these modes as the left null space ``N`` of
``[A_hat, B_hat]`` (``N A_hat = 0``, ``N B_hat = 0``: exactly the PBH test at
0), runs ``control.lqr`` on the invariant complement ``{z : N z = 0}``
(orthonormal basis ``V``: ``A_c = V' A_hat V``, ``B_c = V' B_hat``,
``Q_c = V' Q V``), and maps back, ``K_hat = K_c V' + F N``. The linear
model fixes ``K_hat`` on ``{N z = 0}`` only (there ``z = angle``, so it fixes
the sums ``K_angle + K_z``); the part ``F`` along the anchors is free and
only matters once the bristles slide. We choose ``anchor_gain =
"compensate"``: ``K_z = B^+ df/dz = -diag(sigma0_eq)``, i.e. the command
contains ``+sigma0_eq z``, the model's friction torque. With the
controller's Dahl estimate of z this cancels friction while sticking and
while sliding alike, so the loop the LQR designed (stiffness ``K_angle``)
is the same for small and large motions. ``"orthogonal"`` (``F = 0``) is the
minimum-norm alternative, kept for comparison. The closed-loop poles are
those of ``A_c - B_c K_c``; ``eig(A_hat - B_hat K_hat)`` has in addition one
0 per friction state (the anchors), which no feedback moves.
"""
from collections import namedtuple

import numpy as np
import scipy.linalg

from .errors import DesignError

ANCHOR_GAINS = ("compensate", "orthogonal")

#: Result of :func:`design`; ``poles``: closed-loop poles of the controllable part.
LQIDesign = namedtuple("LQIDesign", [
    "K", "K_xi", "K_hat", "poles", "n_anchor", "A_hat", "B_hat", "E_r", "C_pos", "Q", "R",
    "open_loop_controllable"])


def augment(lin, integrated):
    """``(A_hat, B_hat, V_hat, E_r, C_pos)`` of eq 3.6 with the positions ``integrated`` (output rows)."""
    idx = list(integrated)
    A, B, G, C, P = lin
    n, m, p = A.shape[0], B.shape[1], len(idx)
    Cp, Pp = C[idx], P[idx]
    A_hat = np.block([[A, np.zeros((n, p))], [-Cp, np.zeros((p, p))]])
    B_hat = np.vstack([B, np.zeros((p, m))])
    V_hat = np.vstack([G, -Pp])
    E_r = np.vstack([np.zeros((n, p)), np.eye(p)])
    return A_hat, B_hat, V_hat, E_r, Cp


def bryson(z_max, u_max, rho):
    """Bryson's rule: ``Q = diag(1/z_max^2)``, ``R = rho diag(1/u_max^2)`` (eqs 3.9, 3.10)."""
    z_max, u_max = np.asarray(z_max, float), np.asarray(u_max, float)
    return np.diag(1.0 / z_max ** 2), rho * np.diag(1.0 / u_max ** 2)


def lqr(A, B, Q, R):
    """``(K, poles)`` of the LQR for ``x_dot = A x + B u`` (python-control, ``u = -K x``)."""
    import control

    K, _S, poles = control.lqr(A, B, Q, R)
    return np.asarray(K), np.asarray(poles)


def anchor_modes(A_hat, B_hat, rtol=1e-10):
    """Orthonormal rows ``N`` with ``N A_hat = 0`` and ``N B_hat = 0`` (uncontrollable modes at 0)."""
    M = np.hstack([A_hat, B_hat])
    return scipy.linalg.null_space(M.T, rcond=rtol).T


def _stabilisable(A, B):
    from .linearize import controllability
    return controllability(A, B)["stabilisable"]


def design(lin, integrated, friction_states, Q, R, anchor_gain="compensate"):
    """LQI gains for one linearised subsystem.

    Parameters
    ----------
    lin : linearize.Linearization
    integrated : sequence of int
        Output rows integrated (the positions).
    friction_states : sequence of int
        State indices of the friction (bristle) states.
    Q, R : arrays
        Weights on ``[dx; xi]`` and on ``du``.
    anchor_gain : {"compensate", "orthogonal"}
        The gain along the bristle anchors (module docstring).

    Returns
    -------
    LQIDesign

    Raises
    ------
    DesignError
        If the subsystem is not stabilisable once the anchors are removed.
    """
    if anchor_gain not in ANCHOR_GAINS:
        raise DesignError(f"anchor_gain must be one of {ANCHOR_GAINS}, got {anchor_gain!r}")
    A_hat, B_hat, _V, E_r, Cp = augment(lin, integrated)
    n = lin.A.shape[0]
    N = anchor_modes(A_hat, B_hat)
    q = N.shape[0]
    if q == 0:
        if not _stabilisable(A_hat, B_hat):
            raise DesignError("augmented subsystem is not stabilisable")
        K_hat, poles = lqr(A_hat, B_hat, Q, R)
        controllable = (A_hat, B_hat)
    else:
        V = scipy.linalg.null_space(N)
        A_c, B_c, Q_c = V.T @ A_hat @ V, V.T @ B_hat, V.T @ Q @ V
        if not _stabilisable(A_c, B_c):
            raise DesignError("subsystem is not stabilisable even without the bristle anchors")
        K_c, poles = lqr(A_c, B_c, Q_c, R)
        K_hat = K_c @ V.T
        if anchor_gain == "compensate":
            zc = list(friction_states)
            if q != len(zc):
                raise DesignError(f"{q} uncontrollable modes at 0 but {len(zc)} friction states")
            target = np.linalg.pinv(lin.B) @ lin.A[:, zc]  # = -diag(sigma0_eq)
            F = (target - K_hat[:, zc]) @ np.linalg.inv(N[:, zc])
            K_hat = K_hat + F @ N
        controllable = (A_c, B_c)
    K_hat = np.where(np.abs(K_hat) < 1e-12 * np.abs(K_hat).max(), 0.0, K_hat)  # rounding
    K, K_xi = K_hat[:, :n], -K_hat[:, n:]
    return LQIDesign(K, K_xi, K_hat, np.sort_complex(poles), q, A_hat, B_hat, E_r, Cp, Q, R,
                     controllable)


def full_lqr_attempt(d, rtol=1e-9):
    """Whether plain ``control.lqr(A_hat, B_hat, Q, R)`` on the whole augmented model gives a
    stabilising gain: a short text for the report.

    It cannot: the anchors are uncontrollable modes at 0, so the Riccati
    equation has no stabilising solution. scipy's Schur solver then either
    raises or returns a gain that leaves the anchors at 0 (closed-loop
    ``max Re`` zero to rounding); which of the two depends on the last bits
    of its arithmetic, i.e. on the machine's BLAS kernels, so the text
    names only the outcome that does not: stabilising or not.
    """
    try:
        K, _ = lqr(d.A_hat, d.B_hat, d.Q, d.R)
    except (np.linalg.LinAlgError, ValueError, ArithmeticError):  # reported, not handled
        return "no stabilising gain"
    lam = np.linalg.eigvals(d.A_hat - d.B_hat @ K)
    if lam.real.max() < -rtol * max(1.0, float(np.abs(lam).max())):
        return "a stabilising gain (not expected with anchors at 0)"
    return "no stabilising gain"


def closed_loop(d):
    """``A_hat - B_hat K_hat``."""
    return d.A_hat - d.B_hat @ d.K_hat


def step_responses(d, t_end=10.0, dt=1e-3):
    """Unit steps on each reference of the closed linear loop, from the trim.

    Returns
    -------
    t : (n_t,) array
    z : (p, n_t, n + p) array
        ``z[j]``: augmented state ``[dx; xi]`` after a unit step on reference ``j``
        (positions ``z[j] @ C_pos_hat.T``, torques ``-z[j] @ K_hat.T``).
    """
    Acl = closed_loop(d)
    N, p = Acl.shape[0], d.E_r.shape[1]
    n_t = int(round(t_end / dt)) + 1
    # Exact discretisation of the constant (step) reference.
    big = np.zeros((N + p, N + p))
    big[:N, :N], big[:N, N:] = Acl * dt, d.E_r * dt
    E = scipy.linalg.expm(big)
    Phi, Gam = E[:N, :N], E[:N, N:]
    z = np.zeros((p, n_t, N))
    for k in range(1, n_t):
        z[:, k] = z[:, k - 1] @ Phi.T + Gam.T
    return np.arange(n_t) * dt, z


def step_metrics(t, y, band=0.02):
    """Overshoot (%), 2 % settling time and 10-90 % rise time (s) of a unit step response ``y``."""
    final = 1.0
    over = max(0.0, (float(np.max(y)) - final) / final * 100.0)
    outside = np.flatnonzero(np.abs(y - final) > band * abs(final))
    settle = 0.0 if outside.size == 0 else (float(t[outside[-1] + 1])
                                            if outside[-1] + 1 < len(t) else float("inf"))
    i10 = np.argmax(y >= 0.1 * final)
    i90 = np.argmax(y >= 0.9 * final)
    rise = float(t[i90] - t[i10]) if y[i90] >= 0.9 * final else float("inf")
    return {"overshoot_pct": over, "settling_s": settle, "rise_s": rise,
            "final": float(y[-1])}
