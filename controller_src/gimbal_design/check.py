"""Nonlinear check: the scheduled LQI laws on the coupled nonlinear design model.

Not the co-simulation (no motors, sampling, encoder differentiation or
pre-filter): the coupled model ``f`` of :mod:`.models` with Dahl friction
(sliding included), the torques clipped at the peak torques, the friction
states taken from the model (a perfect estimate), level still base, unit
reference steps from rest at eta = eps = 0. It shows whether the gains,
designed on the linear model where friction is a spring, still meet the
criteria once the bristles slide.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp

from . import models
from .lqi import step_metrics


def schedule_weights(d, eps=1e-9):
    """Eq 3.12: ``w_i = (1/d_i) / sum_j 1/d_j``; weight 1 on a subsystem closer than ``eps``."""
    d = np.asarray(d, float)
    near = np.flatnonzero(d < eps)
    if near.size:
        w = np.zeros_like(d)
        w[near[0]] = 1.0
        return w
    inv = 1.0 / d
    return inv / inv.sum()


def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Scheduled:
    """A gains-file model section as stacked arrays, for fast evaluation of eqs 3.11-3.12."""

    def __init__(self, section):
        subs = section["subsystems"]
        self.x_e = np.array([s["x_e"] for s in subs])       # (k, n)
        self.u_e = np.array([s["u_e"] for s in subs])       # (k, m)
        self.K = np.array([s["K"] for s in subs])           # (k, m, n)
        self.K_xi = np.array([s["K_xi"] for s in subs])     # (k, m, p)
        self.scale = np.asarray(section["schedule_scale"], float)
        states = section["states"]
        self.i_eta = states.index("eta") if "eta" in states else None

    def weights(self, x):
        dx = np.asarray(x, float) - self.x_e
        if self.i_eta is not None:
            dx[:, self.i_eta] = _wrap(dx[:, self.i_eta])  # eta has no stop: nearest copy
        return schedule_weights(np.linalg.norm(dx / self.scale, axis=1)), dx

    def command(self, x, xi):
        """``sum_i w_i (u_e - K (x - x_e) + K_xi xi)`` (eqs 3.8, 3.11, 3.12)."""
        w, dx = self.weights(x)
        u = self.u_e - np.einsum("kmn,kn->km", self.K, dx) + self.K_xi @ xi
        return w @ u

    def bumpless_xi(self, x, u_hold):
        """The integrator state at which the command at ``x`` equals ``u_hold``."""
        w, dx = self.weights(x)
        a = w @ (self.u_e - np.einsum("kmn,kn->km", self.K, dx))
        return np.linalg.solve(np.einsum("k,kmp->mp", w, self.K_xi), np.asarray(u_hold) - a)

    def velocity_rate(self, x, x_dot, e):
        """Velocity form: ``du/dt = sum_i w_i (-K_i x_dot + K_xi,i e)``.

        The trims enter only through the weights, so the hidden coupling term
        ``sum_i (dw_i/dx) x_dot (u_e,i - K_i (x - x_e,i))`` of the direct form,
        which cancels the proportional action between trims, is absent
        (Kaminer, Pascoal, Khargonekar, Coleman, Automatica 31(1), 1995).
        """
        w, _ = self.weights(x)
        return w @ (-self.K @ x_dot + self.K_xi @ e)


def scheduled_command(section, x, xi):
    """Eqs 3.11-3.12 on a gains-file section (see :class:`Scheduled`)."""
    return Scheduled(section).command(x, xi)


def _sections(doc, mode):
    """``(Scheduled, state rows, input rows, integrator rows)`` of the coupled model per law."""
    if mode == "global":
        return [(Scheduled(doc["models"]["global"]), [0, 1, 2, 3, 4, 5], [0, 1], [0, 1])]
    return [(Scheduled(doc["models"]["local_outer"]), [0, 2, 4], [0], [0]),
            (Scheduled(doc["models"]["local_inner"]), [1, 3, 5], [1], [1])]


LAWS = ("direct", "velocity")


def step_run(doc, p, mode, axis, step, t_end=4.0, law="direct"):
    """Step of ``step`` rad on ``axis`` ("eta" or "eps"), ``mode`` "global" or "local".

    Starts at rest at eta = eps = 0 holding the trim torque there (the
    integrators set so that the first command is that torque: bumpless).
    ``law``: "direct", eqs 3.8/3.11/3.12 as written; "velocity", the same
    gains in velocity form (:meth:`Scheduled.velocity_rate`), the command clamped at the
    peak torque (which is also its anti-windup). Returns ``(t, eta, eps, u)``
    sampled every ms.
    """
    from .trim import coupled_trim_points

    model = models.coupled_model(p)
    t_peak = np.asarray(p.T_peak)
    r = np.array([step, 0.0]) if axis == "eta" else np.array([0.0, step])
    w = np.zeros(8)
    sections = _sections(doc, mode)
    x0 = np.zeros(6)
    u_hold = coupled_trim_points(p, 0.0, 0.0, w).u[0]
    if law == "direct":
        s0 = np.zeros(2)
        for sec, xs, us, xis in sections:
            s0[xis] = sec.bumpless_xi(x0[xs], u_hold[us])
    else:
        s0 = u_hold.copy()

    def torque(x, s):
        if law == "velocity":
            return np.clip(s, -t_peak, t_peak)
        u = np.zeros(2)
        for sec, xs, us, xis in sections:
            u[us] = sec.command(x[xs], s[xis])
        return np.clip(u, -t_peak, t_peak)

    def rhs(_t, state):
        x, s = state[:6], state[6:]
        x_dot = model.f(x, torque(x, s), w)
        e = r - x[:2]
        if law == "direct":
            return np.concatenate([x_dot, e])
        du = np.zeros(2)
        for sec, xs, us, xis in sections:
            du[us] = sec.velocity_rate(x[xs], x_dot[xs], e[xis])
        held = (np.abs(s) >= t_peak) & (np.sign(du) == np.sign(s))
        return np.concatenate([x_dot, np.where(held, 0.0, du)])

    t_eval = np.arange(0.0, t_end + 5e-4, 1e-3)
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([x0, s0]), t_eval=t_eval, max_step=1e-2,
                    rtol=1e-6, atol=1e-8)
    u = np.array([torque(sol.y[:6, k], sol.y[6:, k]) for k in range(sol.y.shape[1])])
    return sol.t, sol.y[0], sol.y[1], u


STEPS = {"eta": (0.1, 0.5, 1.0, 2.0), "eps": (0.1, 0.5, 1.0)}  # eps: inside -20..80 deg


def runs(steps=STEPS, modes=("global", "local"), laws=LAWS):
    """How many step runs :func:`nonlinear_steps` makes with these arguments."""
    return len(laws) * len(modes) * sum(len(steps[axis]) for axis in ("eta", "eps"))


def nonlinear_steps(doc, p, steps=STEPS, t_end=4.0, modes=("global", "local"), laws=LAWS, on_run=None):
    """Metrics of every (law, mode, axis, step) run: a list of dicts.

    ``on_run`` is called with no argument after each run (a progress bar's ``update``).
    """
    out = []
    for law in laws:
        for mode in modes:
            for axis in ("eta", "eps"):
                for a in steps[axis]:
                    t, eta, eps, u = step_run(doc, p, mode, axis, a, t_end, law)
                    y, other = (eta, eps) if axis == "eta" else (eps, eta)
                    m = step_metrics(t, y / a)
                    k = 0 if axis == "eta" else 1
                    m.update(law=law, mode=mode, axis=axis, step=a,
                             peak_torque=float(np.abs(u[:, k]).max()),
                             saturated=bool(np.any(np.abs(u[:, k]) >= p.T_peak[k] * (1 - 1e-12))),
                             cross_peak=float(np.abs(other).max()),
                             unstable=bool(not np.isfinite(m["settling_s"])
                                           or np.abs(y).max() > 5 * abs(a)))
                    out.append(m)
                    if on_run is not None:
                        on_run()
    return out
