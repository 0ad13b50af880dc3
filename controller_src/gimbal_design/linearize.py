"""Jacobian linearisation at a trim (thesis 2.8.3.3, eqs 2.79-2.86) and controllability.

Jacobians by complex-step differentiation: ``df/dx_j = Im f(x + i h e_j) / h``
has no subtractive cancellation, so with ``h = 1e-20`` it is exact to
rounding for analytic functions. All ``n + m + k`` perturbations are
evaluated in one vectorised call of the model. The only non-analytic
function in the models, ``|v|`` in the Dahl rate, is written ``v sign(Re v)``
(:func:`gimbal_actuators.friction.dahl_rate`), whose complex step gives
``sign(v)``: 0 at rest, where the friction state is a spring (``dz/dt = v``,
``F = sigma0_eq z``).

Controllability. At rest the rows of ``eta`` (``d eta/dt = eta_dot``) and of
``z_outer`` (``dz/dt = eta_dot``) are equal, likewise ``eps`` and ``z_inner``:
``eta - z_outer`` and ``eps - z_inner`` are constants of the linear motion
(the bristles' anchor points, which move only by sliding, a nonlinear
effect). Each is a mode at exactly 0 that no input, disturbance or
reference reaches, so the linear models have ctrb rank ``n - (number of
friction states)``: they are neither controllable nor (strictly)
stabilisable, whatever the trim. :func:`controllability` reports the ranks
and the PBH test; :mod:`.lqi` designs on the controllable part.
"""
from collections import namedtuple

import numpy as np

#: ``x_dot = A dx + B du + G dw``, ``y = C dx + P dw`` about a trim.
Linearization = namedtuple("Linearization", ["A", "B", "G", "C", "P"])


def jacobians(model, x_e, u_e, w_e, h=1e-20):
    """:class:`Linearization` of ``model`` at ``(x_e, u_e, w_e)`` by complex step."""
    x_e, u_e, w_e = (np.asarray(v, dtype=float) for v in (x_e, u_e, w_e))
    n, m, k = len(x_e), len(u_e), len(w_e)
    N = n + m + k
    X = np.tile(x_e.astype(complex), (N, 1))
    U = np.tile(u_e.astype(complex), (N, 1))
    W = np.tile(w_e.astype(complex), (N, 1))
    X[np.arange(n), np.arange(n)] += 1j * h
    U[n + np.arange(m), np.arange(m)] += 1j * h
    W[n + m + np.arange(k), np.arange(k)] += 1j * h
    df = model.f(X, U, W).imag / h  # row r: derivative with respect to variable r
    dh = model.h(X, W).imag / h
    return Linearization(A=df[:n].T, B=df[n:n + m].T, G=df[n + m:].T,
                         C=dh[:n].T, P=dh[n + m:].T)


def _rank(M, rtol=1e-9):
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > rtol * max(s[0], 1.0))) if s.size else 0


def ctrb_rank(A, B):
    """Rank of ``[B, AB, ..., A^(n-1) B]``, states scaled to unit column norm of A first.

    Scaling (a diagonal similarity) leaves the rank unchanged and keeps the
    powers of A from spreading the singular values over many decades.
    """
    n = A.shape[0]
    d = np.linalg.norm(np.hstack([A, B]), axis=1)
    d = np.where(d > 0, d, 1.0)
    As, Bs = A / d[:, None] * d[None, :], B / d[:, None]
    blocks, M = [Bs], Bs
    for _ in range(n - 1):
        M = As @ M
        blocks.append(M)
    return _rank(np.hstack(blocks))


def controllability(A, B, tol=1e-9):
    """Ranks and the PBH test on the eigenvalues with non-negative real part.

    Returns
    -------
    dict
        ``n``, ``ctrb_rank``, ``eigenvalues`` (open loop), ``uncontrollable``
        (eigenvalues with ``Re >= -tol`` at which ``rank [A - lambda I, B] < n``,
        the PBH test), ``stabilisable`` (no such eigenvalue).
    """
    n = A.shape[0]
    lam = np.linalg.eigvals(A)
    scale = max(1.0, np.abs(A).max(), np.abs(B).max())
    bad = []
    for L in lam:
        if L.real >= -tol * scale:
            M = np.hstack([A - L * np.eye(n), B])
            if _rank(M, rtol=1e-9) < n:
                bad.append(complex(L))
    return {"n": n, "ctrb_rank": ctrb_rank(A, B), "eigenvalues": lam,
            "uncontrollable": bad, "stabilisable": not bad}
