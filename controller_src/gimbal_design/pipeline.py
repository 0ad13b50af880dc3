"""The design pipeline, stage by stage, timed: trims -> clusters -> Jacobians -> LQI -> gains.

Bryson maxima (eqs 3.9-3.10), the same for every subsystem; the reasons are
in :data:`BRYSON_WHY` (and the report):

=====================  =================  =========================================
quantity               maximum            why
=====================  =================  =========================================
angle (from trim)      0.5 rad            the thesis's smallest step (Tables 3.11-3.13):
                                          a step from a trim moves the angle that far
angle rates            20 / 12 rad/s      the speed bounds of Table 2.5 (outer / inner)
friction states        10 rad             Table 2.5's bound: effectively unweighted
integral of the error  0.1 rad s          0.5 rad decaying with a 0.2 s time constant
                                          (2 % in 0.8 s, 40 % of the 2 s criterion)
motor torques          203 / 35.3 N m     peak torques (Table 2.6), from the actuators'
                                          T_peak parameters
rho                    0.1                see BRYSON_WHY
=====================  =================  =========================================
"""
import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from tqdm import tqdm

from . import cluster as clustering
from . import lqi, linearize, models, trim
from .gains import MODELS as GAIN_MODELS
from .gains import document, subsystem_entry

#: The progress bar of a run given none: tqdm's own, switched off.
NO_BAR = partial(tqdm, disable=True)

THESIS_K = {"global": 2, "local_inner": 2, "local_outer": 3}

#: Bryson maxima (see the module docstring).
BRYSON = {"angle_rad": 0.5, "rate_rad_s": {"eta_dot": 20.0, "eps_dot": 12.0},
          "friction_state_rad": 10.0, "integral_rad_s": 0.1, "rho": 0.1}

BRYSON_WHY = {
    "angle_rad": "The state is the deviation from the trim, not the tracking error (that is "
                 "the integral state's job): a step of the thesis's smallest size (0.5 rad, "
                 "Tables 3.11-3.13) moves the angle that far from the trim.",
    "rate_rad_s": "The speed bounds of Table 2.5 (outer 20, inner 12 rad/s): the largest "
                  "speeds the thesis admits; damping is left to the optimal structure rather "
                  "than forced by a heavy rate weight.",
    "friction_state_rad": "Table 2.5's bound (10). The bristle deflection is not a performance "
                          "quantity: it cannot exceed Tc/sigma0 (0.226 rad outer, 0.030 rad inner) "
                          "and, linearised at rest, it equals the angle's deviation, so any real "
                          "weight on it would be a second angle weight (1/0.03^2 = 1111 on the "
                          "inner axis, 280 times the angle's, slowing the inner step to 7 s). "
                          "With the friction compensation (lqi.py) it carries no torque in the "
                          "closed loop. 10 rad makes its weight 0.01: negligible.",
    "integral_rad_s": "0.5 rad of error decaying with a 0.2 s time constant integrates to "
                      "0.1 rad s; 4 time constants (2 %) = 0.8 s, 40 % of the 2 s criterion, "
                      "leaving room for saturation and the reference pre-filter.",
    "torque_nm": "The motors' peak torques (Table 2.6: 203 N m outer, 35.3 N m inner; the "
                 "actuators' T_peak parameters).",
    "rho": "0.1 (< 1: 'rho is chosen very small to obtain large control inputs', Section 3.2). "
           "With rho = 1 the inner axis settles in 1.5 s on the linear model, too close to the "
           "2 s criterion once saturation and the pre-filter act; 0.1 gives about 1 s on both "
           "axes with no overshoot.",
}


def bryson_maxima(model, p, bryson=BRYSON):
    """``(z_max, u_max)`` for ``[states, integrals]`` and inputs of ``model`` (a models.Model)."""
    zm = []
    for s in model.states:
        if s in ("eta", "eps"):
            zm.append(bryson["angle_rad"])
        elif s.endswith("_dot"):
            zm.append(bryson["rate_rad_s"][s])
        else:
            zm.append(bryson["friction_state_rad"])
    zm += [bryson["integral_rad_s"]] * len(model.integrated)
    peak = {"tau_outer": p.T_peak[0], "tau_inner": p.T_peak[1]}
    return zm, [peak[u] for u in model.inputs]


def _instance(name, p, trims):
    """The design model of ``name`` with its held values."""
    if name == "global":
        return models.coupled_model(p)
    if name == "local_inner":
        return models.inner_model(p, trims.held["eta"], trims.held["eta_dot"])
    return models.outer_model(p, trims.held["eps"], trims.held["eps_dot"])


@dataclass
class Subsystem:
    """One linearised, controlled subsystem."""

    index: int            # row in the model's trim set
    size: int             # trims in its cluster
    x_e: np.ndarray
    u_e: np.ndarray
    w_e: np.ndarray
    lin: linearize.Linearization
    ctrb: dict            # linearize.controllability of (A, B)
    ctrb_aug: dict        # the same for (A_hat, B_hat)
    ctrb_reduced: dict    # the same for the part without the anchors
    lqi: lqi.LQIDesign
    steps: list           # per reference: metrics dict
    full_lqr: str = ""


@dataclass
class ModelResult:
    name: str
    n_trims: int
    residual: float
    ch: dict               # scaling -> {k: CH}
    k: int
    subsystems: list
    schedule_scale: list
    bryson: tuple          # (z_max, u_max)
    held: dict = field(default_factory=dict)


@dataclass
class DesignResult:
    params: models.DesignParameters
    grid: trim.Grid
    scaling: str
    models: dict
    timings: dict
    settings: dict
    doc: dict = None
    nonlinear: list = None   # check.nonlinear_steps records


def _steps(d, model, friction_states, t_end=6.0, dt=1e-3):
    """Step metrics of the closed linear loop, one dict per reference."""
    t, z = lqi.step_responses(d, t_end=t_end, dt=dt)
    n = d.K.shape[1]
    p = len(model.integrated)
    K_ctrl = d.K_hat.copy()
    K_ctrl[:, list(friction_states)] = 0.0  # the torque beyond the friction compensation
    out = []
    for j in range(p):
        y = z[j][:, :n] @ d.C_pos.T
        m = lqi.step_metrics(t, y[:, j])
        m["reference"] = model.states[model.integrated[j]]
        m["peak_torque_per_rad"] = np.abs(z[j] @ d.K_hat.T).max(axis=0).tolist()
        m["peak_torque_beyond_friction_per_rad"] = np.abs(z[j] @ K_ctrl.T).max(axis=0).tolist()
        others = [i for i in range(p) if i != j]
        m["cross_coupling_peak_rad_per_rad"] = (float(np.abs(y[:, others]).max()) if others else 0.0)
        out.append(m)
    return out


def _ch_sweeps(trims, scaling, random_state, n_init, sweep_sample, on_fit=None):
    """The Calinski-Harabasz sweep of every model in both feature scalings
    (``on_fit`` called after each K-means fit).

    Returns
    -------
    ch : dict
        ``{model: {scaling: sweep}}``.
    features : dict
        ``{model: scaled features}`` in the ``scaling`` the final clustering uses.
    """
    ch, features = {}, {}
    for name, ts in trims.items():
        gamma = ts.gamma
        ch[name] = {}
        for sc in clustering.SCALINGS:
            off, s = clustering.feature_scaling(gamma, sc)
            f = (gamma - off) / s
            if sc == scaling:
                features[name] = f
            ch[name][sc] = clustering.ch_sweep(f, random_state=random_state, n_init=n_init,
                                               sample=sweep_sample, on_fit=on_fit)
    return ch, features


def _design_model(name, ts, cl, p, bryson, anchor_gain, residual, ch):
    """Linearise one model at its cluster representatives and design their LQI.

    Returns
    -------
    result : ModelResult
    t_lin, t_lqi : float
        Wall time of the linearisations and of the LQI designs with their step responses, s.
    """
    t_lin = t_lqi = 0.0
    model = _instance(name, p, ts)
    fr = [i for i, s in enumerate(model.states) if s.startswith("z_")]
    z_max, u_max = bryson_maxima(model, p, bryson)
    Q, R = lqi.bryson(z_max, u_max, bryson["rho"])
    subs = []
    for ci, row in enumerate(cl.representatives):
        ta = time.perf_counter()
        lin = linearize.jacobians(model, ts.x[row], ts.u[row], ts.w[row])
        ctrb = linearize.controllability(lin.A, lin.B)
        tb = time.perf_counter()
        d = lqi.design(lin, model.integrated, fr, Q, R, anchor_gain=anchor_gain)
        ctrb_aug = linearize.controllability(d.A_hat, d.B_hat)
        ctrb_red = linearize.controllability(*d.open_loop_controllable)
        steps = _steps(d, model, fr)
        full = lqi.full_lqr_attempt(d) if ci == 0 else ""
        t_lin += tb - ta
        t_lqi += time.perf_counter() - tb
        subs.append(Subsystem(int(row), int(cl.sizes[ci]), ts.x[row], ts.u[row], ts.w[row],
                              lin, ctrb, ctrb_aug, ctrb_red, d, steps, full))
    result = ModelResult(name, len(ts), residual, ch, cl.k, subs, schedule_scale=z_max[:len(model.states)],
                         bryson=(z_max, u_max), held=dict(ts.held))
    return result, t_lin, t_lqi


def run(quick=False, scaling="standardised", plant=None, actuators=None, bryson=BRYSON,
        sweep_sample=100_000, n_init=4, random_state=0, anchor_gain="compensate",
        nonlinear=True, k=None, log=None, progress=None):
    """Run every stage; returns a :class:`DesignResult` (the gains document in ``.doc``).

    Parameters
    ----------
    quick : bool
        Coarse grid (trim.quick_grid: 6400 coupled trims) for tests.
    scaling : {"standardised", "raw"}
        Feature scaling used for the final clustering (both are swept and reported).
    sweep_sample : int
        The CH sweep uses at most this many trims per model (random, seeded);
        the final clustering uses all of them.
    k : int or None
        Use this number of clusters for every model instead of the CH choice
        (1: one LTI controller per model, which the direct eq 3.12 law cannot
        destabilise; report's nonlinear check).
    nonlinear : bool
        Also run :mod:`.check` (steps on the coupled nonlinear model with the
        scheduled laws); on the quick grid only 0.5 rad steps.
    log : callable or None
        Called with a line of progress text per stage.
    progress : callable or None
        ``progress(total=n, desc=stage)`` gives a progress bar (tqdm's
        signature: a context manager with ``update()``) for each stage that
        takes seconds: the Calinski-Harabasz sweep (one step per K-means fit)
        and the nonlinear check (one per step run). It only watches.
    """
    say = log or (lambda s: None)
    bar = progress or NO_BAR
    timings = {}
    t0 = time.perf_counter()

    def stage(name, t_start):
        timings[name] = time.perf_counter() - t_start
        say(f"{name}: {timings[name]:.2f} s")
        return time.perf_counter()

    t = time.perf_counter()
    p = models.design_parameters(plant, actuators)
    grid = trim.quick_grid() if quick else trim.thesis_grid()
    trims = trim.all_trims(p, grid)
    t = stage("trim", t)

    residuals = {name: trim.residual(_instance(name, p, ts), ts) for name, ts in trims.items()}
    t = stage("trim residual", t)

    with bar(total=len(trims) * len(clustering.SCALINGS) * len(clustering.KS), desc="CH sweep") as b:
        ch, features = _ch_sweeps(trims, scaling, random_state, n_init, sweep_sample, on_fit=b.update)
    t = stage("CH sweep", t)

    clusters = {name: clustering.cluster(features[name],
                                         k or clustering.best_k(ch[name][scaling]),
                                         random_state=random_state, n_init=n_init)
                for name in trims}
    t = stage("final clustering", t)

    results = {}
    t_lin = t_lqi = 0.0
    for name, ts in trims.items():
        results[name], dt_lin, dt_lqi = _design_model(name, ts, clusters[name], p, bryson, anchor_gain,
                                                      residuals[name], ch[name])
        t_lin += dt_lin
        t_lqi += dt_lqi
    timings["linearise"] = t_lin
    timings["LQI design + step responses"] = t_lqi
    say(f"linearise: {t_lin:.2f} s")
    say(f"LQI design + step responses: {t_lqi:.2f} s")
    t = time.perf_counter()
    settings = {"quick": quick, "sweep_sample": sweep_sample, "n_init": n_init,
                "random_state": random_state, "anchor_gain": anchor_gain, "k_override": k}
    result = DesignResult(p, grid, scaling, results, timings, settings)
    result.doc = gains_document(result, bryson)
    if nonlinear:
        from . import check
        steps = {"eta": (0.5,), "eps": (0.5,)} if quick else check.STEPS
        with bar(total=check.runs(steps), desc="nonlinear check") as b:
            result.nonlinear = check.nonlinear_steps(result.doc, p, steps=steps, on_run=b.update)
        stage("nonlinear check", t)
    timings["total"] = time.perf_counter() - t0
    return result


def gains_document(result, bryson=BRYSON):
    """The gains file contents (gains.py schema) of a :class:`DesignResult`."""
    p = result.params
    sections = {}
    for name, m in result.models.items():
        states, inputs, integrated = GAIN_MODELS[name]
        sections[name] = {
            "states": states, "inputs": inputs, "integrated": integrated,
            "schedule_scale": [float(v) for v in m.schedule_scale],
            "subsystems": [subsystem_entry(s.x_e, s.u_e, s.w_e, s.lqi.K, s.lqi.K_xi, s.lqi.poles)
                           for s in m.subsystems]}
    design = {
        "pipeline": "gimbal-cosim design (controller_src/gimbal_design)",
        "control_law": "u_i = u_e - K (x - x_e) + K_xi xi, xi_dot = r - y_pos (positions only); "
                       "u = sum_i w_i u_i, w_i = (1/d_i) / sum_j (1/d_j) (eq 3.12), "
                       "d_i = ||(x - x_e,i) / schedule_scale||",
        "schedule_scale": "the Bryson maxima of the states, so d_i^2 is the LQI state weight "
                          "of the deviation from trim i",
        "friction": {
            "model": "one Dahl element per axis, bearing + motor lumped (exact for equal "
                     "pre-sliding angles): Tc_eq = Tc + T_fric_motor, sigma0_eq = sigma0 + "
                     "sigma0_motor; the controller must estimate z with it",
            "Tc_eq_nm": list(p.Tc_eq), "sigma0_eq_nm_per_rad": list(p.sigma0_eq),
            "anchor_gain": result.settings["anchor_gain"],
            "anchor_gain_meaning": "K[:, z] = -diag(sigma0_eq): the command contains "
                                   "+sigma0_eq z (friction compensation); the linear model "
                                   "fixes only K_angle + K_z (z = angle at rest)"},
        "bryson": {"maxima": {k: v for k, v in bryson.items() if k != "rho"},
                   "torque_nm": {"tau_outer": p.T_peak[0], "tau_inner": p.T_peak[1]},
                   "rho": bryson["rho"], "why": BRYSON_WHY},
        "clustering": {
            "method": "scikit-learn KMeans (k-means++, Lloyd, squared Euclidean) + "
                      "calinski_harabasz_score, k = 2..10",
            "features": "Gamma = [x_e | u_e | w_e]", "scaling": result.scaling,
            "n_init": result.settings["n_init"], "random_state": result.settings["random_state"],
            "sweep_sample": result.settings["sweep_sample"],
            "k": {n: m.k for n, m in result.models.items()}, "thesis_k": THESIS_K,
            "k_override": result.settings["k_override"],
            "calinski_harabasz": {n: {sc: {str(k): v for k, v in tab.items()}
                                      for sc, tab in m.ch.items()}
                                  for n, m in result.models.items()}},
        "trim_grid": {"quick": result.settings["quick"], **result.grid.describe(),
                      "counts": {n: m.n_trims for n, m in result.models.items()},
                      "friction_states_at_trim": 0.0, "rates_at_trim": 0.0},
        "held": {"local_inner": {"eta": 0.0, "eta_dot": 0.0},
                 "local_outer": {"eps": "irrelevant: the inner gimbal is massless in this model"}},
        "parameters": {"plant": {k: v for k, v in p.plant.items()}, "actuators": dict(p.actuators)},
    }
    return document(design, sections)
