"""Trim (equilibrium) grid of thesis Section 2.8.3.1.

Grid. Each of the 8 disturbances at its Table 2.6 lower bound, 0 and upper
bound (3^8 = 6561 combinations); eta over 11 values in [-pi, pi]; eps over 11
values in [-20, 80] deg. The thesis's colon expressions (``-pi : pi/11 : pi``)
would give 23 values each, but its text and its counts say 11, so we use
``np.linspace(lo, hi, 11)`` (eta in steps of 36 deg, eps of 10 deg). As in the
thesis, eta = -pi and eta = +pi are the same configuration and both are kept.

Trim conditions. At a trim the relative rates are zero; the bristle states
are set to zero too: at rest ``dz/dt = 0`` for *any* z (the Dahl state is
undetermined, every ``|z| < Tc/sigma0`` is an equilibrium), and z = 0 is the
choice in which friction carries none of the static load, so the motors do.
The trim torques then make both joint accelerations zero,
``M(eps) [0, 0] = u_e + f(x_e, w_e)``, i.e. ``u_e = -f`` with ``f`` from
:func:`gimbal_plant.dynamics.equations_of_motion` evaluated on the whole grid
at once (arrays, no loop over points). With base motion (rates and
accelerations in w) this is the thesis's instantaneous equilibrium: zero
*relative* acceleration under the given base motion.

Decoupled trims are derived from the coupled ones (2.8.3.1), with the 11 x
6561 = 72,171 points the thesis counts:

* inner: the coupled trims at eta = 0. The decoupled inner model is the eps
  row of the coupled equations with dd_eta = 0, so at a coupled trim (both
  accelerations zero) the coupled inner torque *is* a trim of it, exactly.
  The model depends on the held eta (base motion is seen through eta); the
  thesis's count needs one eta per (eps, w), and its decoupled static
  unbalance (eq 2.56) depends on the base pitch only, which is our eta = 0.
* outer: the coupled trims' (eta, w). With the inner gimbal massless the
  decoupled outer model does not depend on eps at all, so the 11 eps values
  collapse to one and 793,881 trims give exactly 72,171 distinct ones. The
  torque is re-solved from the decoupled model (it lacks the inner body's
  moment about the outer axis, which the coupled torque carries; the size of
  that difference is reported).
"""
import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from . import models
from .errors import DesignError

#: Table 2.6 upper bounds of w (lower bounds are their negatives), thesis order.
W_BOUNDS = (math.pi / 20, math.pi / 8, math.pi / 180, math.pi / 60, math.pi / 18,
            math.pi / 180, math.pi / 60, math.pi / 18)
ETA_RANGE = (-math.pi, math.pi)
EPS_RANGE = (-math.pi / 9, 4 * math.pi / 9)  # -20 .. 80 deg (Table 2.5)


@dataclass(frozen=True)
class Grid:
    """Trim grid: angle values and disturbance levels (multiples of the bounds)."""

    eta: np.ndarray
    eps: np.ndarray
    levels: tuple = (-1.0, 0.0, 1.0)

    @property
    def w(self):
        """All disturbance combinations, ``(len(levels)**8, 8)``, first disturbance slowest."""
        combos = np.array(list(itertools.product(self.levels, repeat=8)), dtype=float)
        return combos * np.asarray(W_BOUNDS)

    def describe(self):
        return {"eta_rad": [float(v) for v in self.eta], "eps_rad": [float(v) for v in self.eps],
                "w_levels_times_bound": list(self.levels), "w_bounds": list(W_BOUNDS)}


def thesis_grid(n_angle=11):
    """The thesis's grid: 3^8 disturbances x ``n_angle`` eta x ``n_angle`` eps."""
    return Grid(np.linspace(*ETA_RANGE, n_angle), np.linspace(*EPS_RANGE, n_angle))


def quick_grid():
    """A coarse grid for tests: 2^8 disturbances (bounds only) x 5 x 5 angles (6400 trims)."""
    return Grid(np.linspace(*ETA_RANGE, 5), np.linspace(*EPS_RANGE, 5), levels=(-1.0, 1.0))


@dataclass
class TrimSet:
    """Trims of one model: rows of ``x`` (states), ``u`` (inputs), ``w`` (disturbances)."""

    name: str
    x: np.ndarray
    u: np.ndarray
    w: np.ndarray
    held: dict = field(default_factory=dict)  # values held in a decoupled model

    def __len__(self):
        return len(self.x)

    @property
    def gamma(self):
        """The trimmed condition ``Gamma = [x_e | u_e | w_e]`` (thesis 2.8.3.1), one row each."""
        return np.hstack([self.x, self.u, self.w])


def coupled_trim_points(p, eta, eps, w):
    """Coupled trims at given angles and disturbances (arrays broadcast together).

    ``u_e = -f`` with ``f`` the torque-free right-hand side of
    :func:`gimbal_plant.dynamics.equations_of_motion` at zero relative rates;
    the friction states are 0. Returns :class:`TrimSet` rows in C order of the
    broadcast shape.
    """
    eta, eps, w = np.asarray(eta, float), np.asarray(eps, float), np.asarray(w, float)
    _, _, _, f1, f2 = models._joint_terms(p.c, eta, eps, 0.0, 0.0, w, p.g)
    shape = np.broadcast_shapes(eta.shape, eps.shape, w.shape[:-1])
    n = int(np.prod(shape))
    x = np.zeros((n, 6))
    x[:, 0] = np.broadcast_to(eta, shape).ravel()
    x[:, 1] = np.broadcast_to(eps, shape).ravel()
    u = np.column_stack([-np.broadcast_to(f1, shape).ravel(), -np.broadcast_to(f2, shape).ravel()])
    ws = np.broadcast_to(w, shape + (8,)).reshape(n, 8)
    return TrimSet("global", x, u, np.array(ws))


def coupled_trims(p, grid):
    """All coupled trims of ``grid``, vectorised; rows ordered (w, eta, eps), eps fastest."""
    return coupled_trim_points(p, grid.eta[None, :, None], grid.eps[None, None, :],
                               grid.w[:, None, None, :])


def inner_trims(coupled):
    """Decoupled inner trims: the coupled trims at eta = 0 (72,171 on the thesis grid)."""
    sel = np.flatnonzero(np.abs(coupled.x[:, 0]) < 1e-12)
    if sel.size == 0:
        raise DesignError("the eta grid has no 0: use an odd number of eta values")
    if np.any(coupled.x[sel, 0] != 0.0):
        raise DesignError("eta = 0 is not exactly on the grid")
    return TrimSet("local_inner", coupled.x[sel][:, [1, 3, 5]], coupled.u[sel][:, [1]],
                   coupled.w[sel], held={"eta": 0.0, "eta_dot": 0.0})


def outer_trims(p, coupled):
    """Decoupled outer trims: (eta, w) of the coupled trims, torque from the decoupled model.

    Returns
    -------
    TrimSet
        With ``held["coupled_minus_decoupled_max_nm"]``: the largest difference
        between the coupled trim torque (any eps) and the decoupled one, N m
        (the inner body's moment about the outer axis).
    """
    eps0 = coupled.x[:, 1] == coupled.x[0, 1]  # one eps value: the model does not depend on it
    x = coupled.x[eps0][:, [0, 2, 4]]
    w = coupled.w[eps0]
    _, _, _, f1, _ = models._joint_terms(p.c_outer_only, x[:, 0], 0.0, 0.0, 0.0, w, p.g)
    u = -f1[:, None]
    # Same (eta, w) order in both: compare every coupled trim with its decoupled torque.
    n_eps = int(round(len(coupled) / len(x)))
    diff = coupled.u[:, 0].reshape(-1, n_eps) - u[:, 0][:, None]
    return TrimSet("local_outer", x, u, w,
                   held={"eps": 0.0, "eps_dot": 0.0,
                         "coupled_minus_decoupled_max_nm": float(np.max(np.abs(diff)))})


def residual(model, trims):
    """Largest ``|f(x_e, u_e, w_e)|`` over a trim set (should be rounding, ~1e-12)."""
    return float(np.max(np.abs(model.f(trims.x, trims.u, trims.w))))


def all_trims(p, grid):
    """``{"global": ..., "local_inner": ..., "local_outer": ...}`` trim sets."""
    c = coupled_trims(p, grid)
    return {"global": c, "local_inner": inner_trims(c), "local_outer": outer_trims(p, c)}
