"""Two-axis actuator model: motor + current loop + friction (a :class:`gimbal_common.block_model.BlockModel`).

Per axis, :meth:`ActuatorModel.step` does, with every input held over the step ``h``:

1. current set-point from the torque command (:func:`.motor.current_command`);
2. ``n`` periods of the digital current loop with the exact RL circuit
   (:func:`.motor.current_loop_substeps`), ``n = max(1, ceil(h * current_loop_hz))``;
3. exact update of the bearing bristle state (Dahl, LuGre or none) and of the
   motor's Dahl friction element, with the relative rate held
   (:mod:`.friction`);
4. outputs from the end-of-step states and the held inputs (FMI: outputs
   after ``doStep`` belong to the new time).  The ripple phase uses the angle
   input as given; LuGre's ``dz/dt`` uses the end-of-step ``z`` and held ``v``.

The net joint torque handed to the plant is ``tau = T_m - F`` with
``F = F_bearing + F_motor`` positive when opposing positive motion.
"""
from collections.abc import Sequence

from gimbal_common.errors import ParameterError

from .friction import dahl_update, lugre_torque, stribeck
from .motor import current_command, current_loop_substeps, current_pi_gains, motor_torque
from .motor import substeps
from .params import AXES, FRICTION_MODELS, axis_params, validate

#: Inputs, in the order of :meth:`ActuatorModel.step`'s ``u``: (name, unit, description).
INPUTS = (
    ("torque_cmd_outer", "N.m", "torque command of the outer (yaw) motor, from the controller"),
    ("torque_cmd_inner", "N.m", "torque command of the inner (pitch) motor, from the controller"),
    ("eta", "rad", "outer axis angle (torque ripple), from the plant"),
    ("eps", "rad", "inner axis angle (torque ripple), from the plant"),
    ("eta_dot", "rad/s", "outer relative rate (back-EMF, friction), from the plant"),
    ("eps_dot", "rad/s", "inner relative rate (back-EMF, friction), from the plant"),
)

#: Outputs, in the order of :attr:`ActuatorModel.y`: (name, unit, description).
OUTPUTS = (
    ("tau_outer", "N.m", "net joint torque on the outer axis: motor torque minus friction (to the plant)"),
    ("tau_inner", "N.m", "net joint torque on the inner axis: motor torque minus friction (to the plant)"),
    ("motor_torque_outer", "N.m", "outer motor electromagnetic torque with ripple, saturated at the peak torque"),
    ("motor_torque_inner", "N.m", "inner motor electromagnetic torque with ripple, saturated at the peak torque"),
    ("current_outer", "A", "outer motor armature current"),
    ("current_inner", "A", "inner motor armature current"),
    ("voltage_outer", "V", "outer motor terminal voltage applied by the current loop"),
    ("voltage_inner", "V", "inner motor terminal voltage applied by the current loop"),
    ("friction_outer", "N.m", "outer axis friction torque (bearing + motor), positive opposing positive motion"),
    ("friction_inner", "N.m", "inner axis friction torque (bearing + motor), positive opposing positive motion"),
)

OUTPUT_NAMES = tuple(row[0] for row in OUTPUTS)

_CACHE_MAX = 64

# Index of each constant in an axis tuple (kept as a tuple for speed).
_AXIS_KEYS = ("R", "Kb", "Km", "T_peak", "ripple_pct", "ripple_cycles",
              "T_fric_motor", "sigma0_motor", "Tc", "Ts", "vs", "delta",
              "sigma0", "sigma1", "sigma2")


def _axis_outputs(const, mode, i, V, zb, zm, angle, w):
    """Outputs of one axis: (tau, motor torque, current, voltage, friction).

    ``mode`` is the :data:`~.params.FRICTION_MODELS` value: 0 dahl, 1 lugre, 2 none.
    """
    (R, Kb, Km, T_peak, ripple_pct, ripple_cycles, T_fm, sigma0_m,
     Tc, Ts, vs, delta, sigma0, sigma1, sigma2) = const
    t_m = motor_torque(i, angle, Km, T_peak, ripple_pct, ripple_cycles)
    if mode == 0:
        f = sigma0 * zb
    elif mode == 1:
        f = lugre_torque(zb, w, sigma0, sigma1, sigma2, stribeck(w, Tc, Ts, vs, delta))
    else:
        f = 0.0
    f += sigma0_m * zm
    return t_m - f, t_m, i, V, f


def _axis_step(state, const, gains, n, dt, mode, torque_cmd, angle, w, V_supply):
    """Advance one axis ``state = [i, xi, V, zb, zm]`` in place; return its outputs.

    ``mode`` is the :data:`~.params.FRICTION_MODELS` value: 0 dahl, 1 lugre, 2 none.
    """
    (R, Kb, Km, T_peak, ripple_pct, ripple_cycles, T_fm, sigma0_m,
     Tc, Ts, vs, delta, sigma0, sigma1, sigma2) = const
    a, kp, ki_h = gains
    i_cmd = current_command(torque_cmd, T_peak, Km)
    i, xi, V = current_loop_substeps(state[0], state[1], i_cmd, w, n, a, kp, ki_h,
                                     R, Kb, V_supply)
    zb = state[3]
    if mode == 0:
        zb = dahl_update(zb, w, dt, sigma0, Tc)
    elif mode == 1:
        zb = dahl_update(zb, w, dt, sigma0, stribeck(w, Tc, Ts, vs, delta))
    zm = dahl_update(state[4], w, dt, sigma0_m, T_fm)
    state[0] = i
    state[1] = xi
    state[2] = V
    state[3] = zb
    state[4] = zm
    return _axis_outputs(const, mode, i, V, zb, zm, angle, w)


class ActuatorModel:
    """Motor, current loop and friction of both gimbal axes.

    Parameters
    ----------
    params : dict or None
        Parameter overrides, merged over :data:`.params.DEFAULTS` and checked
        by :func:`.params.validate` (raises
        :class:`gimbal_common.errors.ParameterError` listing every problem).

    Attributes
    ----------
    params : dict
        The validated parameters.
    y : tuple of float
        Latest outputs in :data:`OUTPUT_NAMES` order; at construction the
        outputs for zero states and zero inputs.

    Notes
    -----
    All state is plain floats in lists and a dict, so ``copy.deepcopy`` of
    a model continues bit for bit identically (FMU get/set state).  No RNG.
    """

    def __init__(self, params=None):
        self.params = validate(params)
        p = self.params
        # the FRICTION_MODELS value, which _axis_outputs and _axis_step branch on
        self._mode = FRICTION_MODELS.value(p["friction_model"])
        self._V_supply = p["V_supply"]
        self._loop_hz = p["current_loop_hz"]
        self._bw_hz = p["current_bw_hz"]
        per_axis = [axis_params(p, axis) for axis in AXES]
        self._L = tuple(ap["L"] for ap in per_axis)
        self._const = tuple(tuple(ap[k] for k in _AXIS_KEYS) for ap in per_axis)
        # state per axis: [current A, integrator V, last voltage V,
        #                  bearing bristle z rad, motor bristle z rad]
        self._state = [[0.0, 0.0, 0.0, 0.0, 0.0] for _ in AXES]
        self._cache = {}
        self.y = self._outputs((0.0, 0.0), (0.0, 0.0))

    @property
    def state(self):
        """Copy of the internal state: per axis (i, xi, V, z_bearing, z_motor)."""
        return tuple(tuple(s) for s in self._state)

    def _outputs(self, angles, rates):
        o = [_axis_outputs(self._const[k], self._mode, s[0], s[2], s[3], s[4],
                           angles[k], rates[k])
             for k, s in enumerate(self._state)]
        return (o[0][0], o[1][0], o[0][1], o[1][1], o[0][2], o[1][2],
                o[0][3], o[1][3], o[0][4], o[1][4])

    def _prepare(self, h):
        """Substep count and gains for a new step length (cached per ``h``)."""
        if not (isinstance(h, (int, float)) and 0.0 < h < float("inf")):
            raise ParameterError([("h", f"step size must be finite and > 0, got {h!r}")],
                                 where="ActuatorModel.step")
        n, h_loop = substeps(h, self._loop_hz)
        gains = tuple(current_pi_gains(c[0], L, self._bw_hz, h_loop)
                      for c, L in zip(self._const, self._L))
        entry = (n, gains[0], gains[1])
        if len(self._cache) >= _CACHE_MAX:      # variable-step masters: stay bounded
            self._cache.clear()
        self._cache[h] = entry
        return entry

    def observe(self, t: float, u: Sequence[float]) -> tuple:
        """The outputs of the current state, :attr:`y`, without advancing.

        The inputs enter at the next :meth:`step`: the initial outputs are
        those of the zero state with zero angles and rates, whatever ``u``.
        """
        return self.y

    def step(self, t: float, h: float, u: Sequence[float]) -> tuple:
        """Advance both axes from ``t`` by ``h`` with the inputs held.

        Parameters
        ----------
        t, h : float
            Start and length of the step, s: ``t`` does not enter (no time
            dependence), ``h`` > 0 of any length is split into current-loop periods.
        u : sequence of float
            :data:`INPUTS` order: the torque commands ``torque_cmd_outer``,
            ``torque_cmd_inner`` (N m), the axis angles ``eta``, ``eps`` (rad,
            ripple phase) and the relative rates ``eta_dot``, ``eps_dot``
            (rad/s, back-EMF and friction).

        Returns
        -------
        tuple of float
            End-of-step outputs in :data:`OUTPUT_NAMES` order (also ``self.y``).
        """
        torque_cmd_outer, torque_cmd_inner, eta, eps, eta_dot, eps_dot = u
        entry = self._cache.get(h)
        if entry is None:
            entry = self._prepare(h)
        n, g_o, g_i = entry
        mode = self._mode
        vs = self._V_supply
        c_o, c_i = self._const
        s_o, s_i = self._state
        o = _axis_step(s_o, c_o, g_o, n, h, mode, torque_cmd_outer, eta, eta_dot, vs)
        i = _axis_step(s_i, c_i, g_i, n, h, mode, torque_cmd_inner, eps, eps_dot, vs)
        y = (o[0], i[0], o[1], i[1], o[2], i[2], o[3], i[3], o[4], i[4])
        self.y = y
        return y
