"""Gain-scheduled LQI control law (thesis Section 3.2) as pure functions.

Per subsystem ``i`` (a linearisation at a trim) ``u_i = u_e,i - K_i (x -
x_e,i) + K_xi,i xi`` (eq. 3.8); the command is ``u = sum_i w_i u_i`` (eq.
3.11) with the inverse-distance weights of eq. 3.12 over the scaled
distances ``d_i = || (x - x_e,i) / scale ||``.
"""
import math


def schedule_weights(d, eps=1e-9):
    """Eq. 3.12: ``w_i = (1/d_i) / sum_j (1/d_j)``; a subsystem closer than
    ``eps`` takes weight 1 and the others 0 (the first such, if several)."""
    for i, di in enumerate(d):
        if di < eps:
            return [1.0 if j == i else 0.0 for j in range(len(d))]
    inv = [1.0 / di for di in d]
    total = sum(inv)
    return [v / total for v in inv]


def scaled_distance(x, x_e, scale):
    """``|| (x - x_e) / scale ||`` (Euclidean)."""
    return math.sqrt(sum(((a - b) / s) ** 2 for a, b, s in zip(x, x_e, scale)))


def subsystem_command(sub, x, xi):
    """``u_e - K (x - x_e) + K_xi xi`` of one subsystem (lists of floats)."""
    dx = [a - b for a, b in zip(x, sub["x_e"])]
    return [ue - sum(k * v for k, v in zip(krow, dx)) + sum(k * v for k, v in zip(kxrow, xi))
            for ue, krow, kxrow in zip(sub["u_e"], sub["K"], sub["K_xi"])]


def scheduled_command(model, x, xi, eps=1e-9):
    """Eqs 3.11-3.12 over a gains-file model section; returns ``(u, weights)``."""
    subs = model["subsystems"]
    scale = model["schedule_scale"]
    w = schedule_weights([scaled_distance(x, s["x_e"], scale) for s in subs], eps)
    u = [0.0] * len(subs[0]["u_e"])
    for wi, s in zip(w, subs):
        if wi:
            for j, uj in enumerate(subsystem_command(s, x, xi)):
                u[j] += wi * uj
    return u, w
