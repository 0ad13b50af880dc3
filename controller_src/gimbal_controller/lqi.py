"""Gain-scheduled LQI control law (thesis Section 3.2) as pure functions.

Per subsystem ``i`` (a linearisation at a trim) ``u_i = u_e,i - K_i (x -
x_e,i) + K_xi,i xi`` (eq. 3.8); the command is ``u = sum_i w_i u_i`` (eq.
3.11) with the inverse-distance weights of eq. 3.12 over the scaled
distances ``d_i = || (x - x_e,i) / scale ||`` (the yaw angle eta wrapped to
(-pi, pi]: it is continuous, the trims are not).

**Departure: the controller applies it in velocity form.** Blended directly,
each subsystem pulls the angle towards its own trim angle; between two trims
the inverse-distance weights make the blended trim angle follow the actual
angle, so the blended proportional action vanishes and the loop goes
unstable (found by the design pipeline's nonlinear check, every eps step
diverged, even 0.1 rad). The controller therefore starts from the blended
eq. 3.8 command and then integrates the blended increments,
``du = sum_i w_i (-K_i dx + K_xi,i (r - y) h)``: for one subsystem this is
exactly eq. 3.8 (a test checks it), for several it blends the gains, not the
trim offsets.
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


def _wrap(a):
    """An angle difference wrapped to (-pi, pi]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


def scaled_distance(x, x_e, scale, periodic=()):
    """``|| (x - x_e) / scale ||`` (Euclidean); indices in ``periodic`` wrapped."""
    total = 0.0
    for k, (a, b, s) in enumerate(zip(x, x_e, scale)):
        d = _wrap(a - b) if k in periodic else a - b
        total += (d / s) ** 2
    return math.sqrt(total)


def periodic_states(model):
    """Indices of the angles that wrap (the yaw angle eta) in a model section."""
    return tuple(k for k, name in enumerate(model["states"]) if name == "eta")


def scheduled_increment(model, x, dx, e_h, eps=1e-9):
    """Velocity-form increment ``sum_i w_i (-K_i dx + K_xi,i e_h)`` and the weights.

    ``dx`` is the state change over the sample, ``e_h`` the error of the
    integrated outputs times the sample time.
    """
    subs = model["subsystems"]
    w = schedule_weights([scaled_distance(x, s["x_e"], model["schedule_scale"], periodic_states(model))
                          for s in subs], eps)
    du = [0.0] * len(subs[0]["u_e"])
    for wi, s in zip(w, subs):
        if wi:
            for j, (krow, kxrow) in enumerate(zip(s["K"], s["K_xi"])):
                du[j] += wi * (-sum(k * v for k, v in zip(krow, dx))
                               + sum(k * v for k, v in zip(kxrow, e_h)))
    return du, w


def subsystem_command(sub, x, xi):
    """``u_e - K (x - x_e) + K_xi xi`` of one subsystem (lists of floats)."""
    dx = [a - b for a, b in zip(x, sub["x_e"])]
    return [ue - sum(k * v for k, v in zip(krow, dx)) + sum(k * v for k, v in zip(kxrow, xi))
            for ue, krow, kxrow in zip(sub["u_e"], sub["K"], sub["K_xi"])]


def scheduled_command(model, x, xi, eps=1e-9):
    """Eqs 3.11-3.12 over a gains-file model section; returns ``(u, weights)``."""
    subs = model["subsystems"]
    scale = model["schedule_scale"]
    w = schedule_weights([scaled_distance(x, s["x_e"], scale, periodic_states(model)) for s in subs], eps)
    u = [0.0] * len(subs[0]["u_e"])
    for wi, s in zip(w, subs):
        if wi:
            for j, uj in enumerate(subsystem_command(s, x, xi)):
                u[j] += wi * uj
    return u, w
