"""The control design pipeline (controller_src/gimbal_design): trims, clustering,
linearisation, LQI, gains file. Expected values come from closed forms, the
plant's own functions called on plain floats, and independent numerics
(central differences, hand-reduced models); the whole pipeline runs on the
coarse --quick grid."""
import copy
import json
import math
import os
import subprocess
import sys

import control
import numpy as np
import pytest

from gimbal_actuators import friction
from gimbal_actuators import params as actuator_params
from gimbal_design import DesignError, cluster, gains, linearize, lqi, models, pipeline, trim
from gimbal_design import validate_gains
from gimbal_plant import dynamics, kinematics

DEG = math.pi / 180.0
P = models.design_parameters()


def scaled_error(y, y_true, atol, rtol):
    """max |y - y_true| / (atol + rtol |y_true|) (scipy's ivp test measure)."""
    y, y_true = np.asarray(y), np.asarray(y_true)  # complex allowed (poles)
    return float(np.max(np.abs(y - y_true) / (atol + rtol * np.abs(y_true))))


def random_w(rng, n):
    """Disturbances uniformly inside the Table 2.6 bounds."""
    b = np.asarray(trim.W_BOUNDS)
    return rng.uniform(-1, 1, (n, 8)) * b


@pytest.fixture(scope="module")
def quick():
    return pipeline.run(quick=True)


# ------------------------------------------------------------------ friction
def test_dahl_rate_is_the_derivative_of_the_exact_update():
    sigma0, tc = 80.0, 18.1
    for z, v in ((0.0, 0.3), (0.1, -0.7), (-0.2, 2.0), (0.05, 0.0)):
        h = 1e-7
        fd = (friction.dahl_update(z, v, h, sigma0, tc) - z) / h
        assert friction.dahl_rate(z, v, sigma0, tc) == pytest.approx(fd, rel=1e-5, abs=1e-9)
    # arrays broadcast, and the complex step of |v| gives sign(v)
    v = np.array([-0.5, 0.0, 0.5])
    d = friction.dahl_rate(0.1, v + 1e-20j, sigma0, tc).imag / 1e-20
    assert d == pytest.approx(1.0 - sigma0 * np.sign(v) * 0.1 / tc)


def test_bearing_plus_motor_is_one_dahl_element_for_the_default_parameters():
    """Equal pre-sliding angles: z_bearing = z_motor = z and F_b + F_m = sigma0_eq z, exactly."""
    ap = actuator_params.validate()
    rng = np.random.default_rng(1)
    for k, axis in enumerate(("outer", "inner")):
        s0, tc = ap[f"sigma0_{axis}"], ap[f"Tc_{axis}"]
        s0m, tm = ap[f"sigma0_motor_{axis}"], ap[f"T_fric_motor_{axis}"]
        assert P.Tc_eq[k] == tc + tm and P.sigma0_eq[k] == s0 + s0m
        zb = zm = z = 0.0
        worst = z_max = 0.0
        t = np.arange(0.0, 20.0, 1e-2)
        for v in 2.0 * np.sin(t) * rng.uniform(0.0, 1.0, t.size):  # reversals, sticking, sliding
            zb = friction.dahl_update(zb, v, 1e-2, s0, tc)
            zm = friction.dahl_update(zm, v, 1e-2, s0m, tm)
            z = friction.dahl_update(z, v, 1e-2, P.sigma0_eq[k], P.Tc_eq[k])
            worst = max(worst, abs(s0 * zb + s0m * zm - P.sigma0_eq[k] * z) / P.Tc_eq[k])
            z_max = max(z_max, abs(z))
        assert worst < 1e-12
        assert z_max > 0.9 * P.Tc_eq[k] / P.sigma0_eq[k]  # the history reached sliding


def test_design_parameters_follow_the_actuator_parameters():
    p = models.design_parameters(actuators={"friction_model": "none"})
    assert p.Tc_eq == (2.71, 0.54)  # motor friction only
    p = models.design_parameters(actuators={"T_peak_inner": 30.0}, plant={"g": 9.8})
    assert p.T_peak == (203.0, 30.0) and p.g == 9.8
    with pytest.raises(DesignError):
        models.design_parameters(actuators={"friction_model": "none", "T_fric_motor_outer": 0.0})


# --------------------------------------------------------------------- trims
def test_trim_residual_zero_with_the_plant_accelerations():
    """Random trims (off the grid); the plant's accelerations on plain floats vanish."""
    rng = np.random.default_rng(2)
    n = 25
    eta = rng.uniform(-math.pi, math.pi, n)
    eps = rng.uniform(-20 * DEG, 80 * DEG, n)
    w = random_w(rng, n)
    ts = trim.coupled_trim_points(P, eta, eps, w)
    for i in range(n):
        theta, phi, dpsi, dtheta, dphi, ddpsi, ddtheta, ddphi = (float(v) for v in ts.w[i])
        wb = kinematics.base_angular_velocity(phi, theta, dphi, dtheta, dpsi)
        ab = kinematics.base_angular_acceleration(phi, theta, dphi, dtheta, dpsi, ddphi, ddtheta, ddpsi)
        gb = kinematics.gravity_in_base(phi, theta, P.g)
        e, p_ = float(ts.x[i, 0]), float(ts.x[i, 1])
        dd = dynamics.accelerations(P.c, math.cos(e), math.sin(e), math.cos(p_), math.sin(p_),
                                    0.0, 0.0, wb, ab, gb, float(ts.u[i, 0]), float(ts.u[i, 1]))
        assert max(abs(dd[0]), abs(dd[1])) < 1e-12
    # and through the design model, friction states included
    assert trim.residual(models.coupled_model(P), ts) < 1e-12


def test_trim_on_a_level_still_base_is_minus_the_static_unbalance():
    eps = np.array([-20, -5, 0, 10, 35, 66.5, 80]) * DEG
    eta = np.linspace(-3.0, 3.0, 7)
    ts = trim.coupled_trim_points(P, eta, eps, np.zeros(8))
    for e, p_, u in zip(eta, eps, ts.u):
        g1, g2 = dynamics.static_unbalance_torques(P.c, math.cos(e), math.sin(e), math.cos(p_),
                                                   math.sin(p_), (0.0, 0.0, P.g))
        assert u == pytest.approx([-g1, -g2], abs=1e-12)
        # By hand: a level base puts gravity along the outer z axis, so only the inner CG's
        # x/z offsets give a moment about the pitch axis: u_eps = g (mrIz sin eps + mrIx cos eps).
        assert u[0] == pytest.approx(0.0, abs=1e-12)
        assert u[1] == pytest.approx(P.g * (P.c.mrIz * math.sin(p_) + P.c.mrIx * math.cos(p_)),
                                     rel=1e-12)
    assert ts.u[np.argmin(np.abs(eps)), 1] == pytest.approx(9.81 * 82.07 * -0.003269, rel=1e-9)


def test_thesis_grid_counts_and_decoupled_trims():
    g = trim.thesis_grid()
    assert len(g.eta) == len(g.eps) == 11 and len(g.w) == 3 ** 8
    assert g.eps[0] == pytest.approx(-20 * DEG) and g.eps[-1] == pytest.approx(80 * DEG)
    t = trim.all_trims(P, g)
    assert (len(t["global"]), len(t["local_inner"]), len(t["local_outer"])) == (793881, 72171, 72171)
    assert np.all(t["local_inner"].x[:, 1:] == 0.0) and np.all(t["local_outer"].x[:, 1:] == 0.0)
    assert trim.residual(models.inner_model(P, 0.0, 0.0), t["local_inner"]) < 1e-12
    assert trim.residual(models.outer_model(P), t["local_outer"]) < 1e-12
    # outer: the coupled trim torque also carries the inner body's moment
    assert t["local_outer"].held["coupled_minus_decoupled_max_nm"] > 10.0


def test_decoupled_outer_model_does_not_depend_on_eps():
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(-3, 3, 10), rng.normal(0, 1, 10), rng.normal(0, 0.1, 10)])
    u, w = rng.normal(0, 50, (10, 1)), random_w(rng, 10)
    f0 = models.outer_f(x, u, w, P, eps=0.0)
    f1 = models.outer_f(x, u, w, P, eps=1.2, eps_dot=3.0)
    assert np.array_equal(f0, f1)


# ------------------------------------------------------------ linearisation
def central_differences(model, x, u, w, rel=1e-6):
    """Jacobians by central differences (an independent method)."""
    def col(fun, v, j):
        h = rel * max(1.0, abs(v[j]))
        vp, vm = v.copy(), v.copy()
        vp[j] += h
        vm[j] -= h
        return (fun(vp) - fun(vm)) / (2 * h)

    A = np.column_stack([col(lambda v: model.f(v, u, w), x, j) for j in range(len(x))])
    B = np.column_stack([col(lambda v: model.f(x, v, w), u, j) for j in range(len(u))])
    G = np.column_stack([col(lambda v: model.f(x, u, v), w, j) for j in range(len(w))])
    C = np.column_stack([col(lambda v: model.h(v, w), x, j) for j in range(len(x))])
    Pm = np.column_stack([col(lambda v: model.h(x, v), w, j) for j in range(len(w))])
    return linearize.Linearization(A, B, G, C, Pm)


@pytest.mark.parametrize("which", ["global", "local_inner", "local_outer"])
def test_complex_step_jacobians_match_central_differences(which):
    """At random points (moving, bristles deflected, base in motion), not trims."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        eta, eps = rng.uniform(-3, 3), rng.uniform(-20 * DEG, 80 * DEG)
        rates = rng.choice([-1, 1], 2) * rng.uniform(0.2, 2.0, 2)  # away from the |v| kink
        zs = rng.uniform(-0.8, 0.8, 2) * np.array(P.Tc_eq) / np.array(P.sigma0_eq)
        w = random_w(rng, 1)[0]
        if which == "global":
            model = models.coupled_model(P)
            x, u = np.array([eta, eps, *rates, *zs]), rng.normal(0, [60, 10])
        elif which == "local_inner":
            model = models.inner_model(P, eta=eta, eta_dot=rng.normal())
            x, u = np.array([eps, rates[1], zs[1]]), rng.normal(0, [10])
        else:
            model = models.outer_model(P)
            x, u = np.array([eta, rates[0], zs[0]]), rng.normal(0, [60])
        cs = linearize.jacobians(model, x, u, w)
        fd = central_differences(model, x, u, w)
        for a, b, name in zip(cs, fd, "ABGCP"):
            scale = max(1.0, np.abs(a).max())
            assert scaled_error(a, b, 1e-6 * scale, 1e-6) < 1, name


def test_linearisation_at_rest_is_a_friction_spring():
    """Inner axis, level still base: A = [[0,1,0],[k_g/J,0,-sigma0_eq/J],[0,1,0]] by hand."""
    for eps in (-10 * DEG, 0.0, 40 * DEG):
        ts = trim.coupled_trim_points(P, 0.0, eps, np.zeros(8))
        model = models.inner_model(P)
        lin = linearize.jacobians(model, ts.x[0, [1, 3, 5]], ts.u[0, [1]], ts.w[0])
        J = P.c.Iyy
        k_g = -P.g * (P.c.mrIz * math.cos(eps) - P.c.mrIx * math.sin(eps))  # d/deps of -u_e
        A = [[0, 1, 0], [k_g / J, 0, -P.sigma0_eq[1] / J], [0, 1, 0]]
        assert scaled_error(lin.A, A, 1e-12, 1e-10) < 1
        assert scaled_error(lin.B[:, 0], [0, 1 / J, 0], 1e-12, 1e-12) < 1
        ctrb = linearize.controllability(lin.A, lin.B)
        assert ctrb["ctrb_rank"] == 2 and not ctrb["stabilisable"]
        assert len(ctrb["uncontrollable"]) == 1 and abs(ctrb["uncontrollable"][0]) < 1e-9


# ------------------------------------------------------------------------ LQR
@pytest.mark.parametrize("q1, q2, r", [(1.0, 1.0, 1.0), (400.0, 0.01, 1e-4), (2.0, 5.0, 0.3)])
def test_double_integrator_lqr_closed_form(q1, q2, r):
    A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    Q, R = np.diag([q1, q2]), np.array([[r]])
    expect = [math.sqrt(q1 / r), math.sqrt(q2 / r + 2 * math.sqrt(q1 / r))]
    K, poles = lqi.lqr(A, B, Q, R)
    assert scaled_error(K[0], expect, 1e-12, 1e-9) < 1
    Kc, _, _ = control.lqr(A, B, Q, R)
    assert scaled_error(np.asarray(Kc)[0], expect, 1e-12, 1e-9) < 1
    # through the design function (no integrator, no friction state)
    lin = linearize.Linearization(A, B, np.zeros((2, 8)), np.eye(2), np.zeros((2, 8)))
    d = lqi.design(lin, (), (), Q, R)
    assert scaled_error(d.K[0], expect, 1e-12, 1e-9) < 1 and d.n_anchor == 0
    assert np.all(d.poles.real < 0)


def _spring_axis(J=3.0, S=108.0, k_g=6.6):
    """One axis at rest: angle' = v, v' = (u - S z + k_g angle)/J, z' = v; y = angle."""
    A = np.array([[0, 1, 0], [k_g / J, 0, -S / J], [0, 1, 0]], float)
    B = np.array([[0], [1 / J], [0]])
    C = np.array([[1.0, 0, 0], [0, 1, 0]])
    return linearize.Linearization(A, B, np.zeros((3, 8)), C, np.zeros((2, 8))), J, S, k_g


@pytest.mark.parametrize("anchor_gain", ["compensate", "orthogonal"])
def test_lqi_with_a_friction_spring_matches_the_hand_reduced_model(anchor_gain):
    """Without the anchor, z = angle: the LQR on (angle, v, xi) written by hand."""
    lin, J, S, k_g = _spring_axis()
    qa, qv, qz, qxi, r = 4.0, 0.01, 0.5, 100.0, 1e-4
    Q, R = np.diag([qa, qv, qz, qxi]), np.array([[r]])
    d = lqi.design(lin, (0,), (2,), Q, R, anchor_gain=anchor_gain)
    Ar = np.array([[0, 1, 0], [(k_g - S) / J, 0, 0], [-1, 0, 0]])
    Br = np.array([[0], [1 / J], [0]])
    Kr, poles_r = lqi.lqr(Ar, Br, np.diag([qa + qz, qv, qxi]), R)
    assert scaled_error(np.sort_complex(d.poles), np.sort_complex(poles_r), 1e-9, 1e-9) < 1
    # the linear model fixes K_angle + K_z, K_v and K_xi
    assert d.K[0, 0] + d.K[0, 2] == pytest.approx(Kr[0, 0], rel=1e-9)
    assert d.K[0, 1] == pytest.approx(Kr[0, 1], rel=1e-9)
    assert -d.K_xi[0, 0] == pytest.approx(Kr[0, 2], rel=1e-9)
    if anchor_gain == "compensate":
        assert d.K[0, 2] == pytest.approx(-S, rel=1e-12)  # u contains +S z
    else:
        assert d.K[0, 0] == pytest.approx(d.K[0, 2], rel=1e-12)
    # the full closed loop: the designed poles plus the anchor, fixed at 0
    lam = np.linalg.eigvals(lqi.closed_loop(d))
    assert np.sum(np.abs(lam) < 1e-9) == 1
    assert scaled_error(np.sort_complex(lam[np.abs(lam) >= 1e-9]), np.sort_complex(poles_r),
                        1e-9, 1e-9) < 1


def test_full_lqr_attempt_finds_no_stabilising_gain_with_a_mode_at_zero():
    from types import SimpleNamespace

    double_integrator = {"A_hat": np.array([[0.0, 1.0], [0.0, 0.0]]), "B_hat": np.array([[0.0], [1.0]]),
                         "Q": np.eye(2), "R": np.eye(1)}
    assert lqi.full_lqr_attempt(SimpleNamespace(**double_integrator)).startswith("a stabilising gain")
    # a third state that nothing moves: dx3/dt = 0, not in B's reach
    anchored = {"A_hat": np.block([[double_integrator["A_hat"], np.zeros((2, 1))], [np.zeros((1, 3))]]),
                "B_hat": np.array([[0.0], [1.0], [0.0]]), "Q": np.eye(3), "R": np.eye(1)}
    assert lqi.full_lqr_attempt(SimpleNamespace(**anchored)) == "no stabilising gain"


def test_report_orders_poles_the_same_whatever_the_rounding_noise():
    from gimbal_design.report import _poles

    for sign in (1.0, -1.0):
        noise = sign * 1e-16
        lam = [noise + 5.92j, noise - 5.92j, -noise, noise + 1.94j, noise - 1.94j, noise * 0.5,
               -4.2 + 1e-17j, -1.5 + 2.5j, -1.5 - 2.5j]
        assert _poles(lam) == "-4.2, -1.5 ± 2.5j, 0, 0, 0 ± 1.94j, 0 ± 5.92j"


def test_bryson_rule():
    Q, R = lqi.bryson([0.5, 20.0, 0.1], [203.0, 35.3], 0.1)
    assert np.allclose(np.diag(Q), [4.0, 1 / 400, 100.0]) and np.allclose(Q, np.diag(np.diag(Q)))
    assert np.allclose(np.diag(R), [0.1 / 203 ** 2, 0.1 / 35.3 ** 2])


def test_step_metrics_closed_forms():
    t = np.arange(0, 20, 1e-4)
    tau = 0.5
    m = lqi.step_metrics(t, 1 - np.exp(-t / tau))
    assert m["overshoot_pct"] == 0.0
    assert m["settling_s"] == pytest.approx(tau * math.log(50), abs=2e-4)
    assert m["rise_s"] == pytest.approx(tau * math.log(9), abs=2e-4)
    zeta, wn = 0.5, 3.0
    wd = wn * math.sqrt(1 - zeta ** 2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    m = lqi.step_metrics(t, y)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)),
                                               rel=1e-4)


def test_design_raises_for_an_unstabilisable_subsystem():
    """A mode at +1 that the input cannot reach (not an anchor: it is unstable)."""
    A = np.diag([1.0, 0.0])
    A[1, 0] = 0.0
    B = np.array([[0.0], [1.0]])
    lin = linearize.Linearization(A, B, np.zeros((2, 8)), np.eye(2), np.zeros((2, 8)))
    with pytest.raises(DesignError):
        lqi.design(lin, (), (), np.eye(2), np.eye(1))


# ------------------------------------------------------------------ clustering
def test_ch_sweep_finds_three_separated_blobs():
    rng = np.random.default_rng(5)
    centres = np.array([[0.0, 0.0, 0.0], [8.0, 0.0, 1.0], [0.0, 9.0, -2.0]])
    x = np.vstack([c + rng.normal(0, 0.7, (300, 3)) for c in centres])
    table = cluster.ch_sweep(x, ks=range(2, 8), n_init=4)
    assert cluster.best_k(table) == 3
    cl = cluster.cluster(x, 3)
    assert sorted(cl.sizes) == [300, 300, 300]
    for i, row in enumerate(cl.representatives):
        members = np.flatnonzero(cl.labels == i)
        d = np.linalg.norm(x[members] - cl.centroids[i], axis=1)
        assert np.linalg.norm(x[row] - cl.centroids[i]) == pytest.approx(d.min())


def test_feature_scaling():
    g = np.column_stack([np.arange(10.0), np.zeros(10), 100 + 5 * np.arange(10.0)])
    off, s = cluster.feature_scaling(g, "standardised")
    f = (g - off) / s
    assert np.allclose(f.mean(0), 0) and np.allclose(f.std(0), [1, 0, 1])
    off, s = cluster.feature_scaling(g, "raw")
    assert np.array_equal((g - off) / s, g)
    with pytest.raises(DesignError):
        cluster.feature_scaling(g, "minmax")


# --------------------------------------------------------- the whole pipeline
def test_every_designed_subsystem_is_stable_and_meets_the_criteria(quick):
    for name, m in quick.models.items():
        assert m.residual < 1e-12
        assert 2 <= m.k <= 10 and len(m.subsystems) == m.k
        nz = sum(s.startswith("z_") for s in gains.MODELS[name][0])
        for s in m.subsystems:
            n = s.ctrb["n"]
            # not controllable: one bristle anchor per friction state, at 0
            assert s.ctrb["ctrb_rank"] == n - nz
            assert len(s.ctrb["uncontrollable"]) == nz
            assert all(abs(v) < 1e-9 for v in s.ctrb["uncontrollable"])
            # stabilisable (controllable, even) once the anchors are removed
            assert s.ctrb_reduced["ctrb_rank"] == s.ctrb_reduced["n"] == n + len(s.lqi.C_pos) - nz
            assert s.ctrb_reduced["stabilisable"]
            assert np.all(s.lqi.poles.real < 0)
            lam = np.linalg.eigvals(lqi.closed_loop(s.lqi))
            assert np.sum(np.abs(lam) < 1e-8) == nz and lam.real.max() < 1e-8
            # friction compensation along the anchors
            fr = [i for i, st in enumerate(gains.MODELS[name][0]) if st.startswith("z_")]
            Kz = s.lqi.K[:, fr]
            sig = [P.sigma0_eq[0 if st == "z_outer" else 1]
                   for st in np.array(gains.MODELS[name][0])[fr]]
            target = np.zeros_like(Kz)
            inputs = gains.MODELS[name][1]
            for j, st in enumerate(np.array(gains.MODELS[name][0])[fr]):
                target[inputs.index("tau_outer" if st == "z_outer" else "tau_inner"), j] = -sig[j]
            assert np.allclose(Kz, target, rtol=1e-9, atol=1e-9)
            for st in s.steps:
                assert st["final"] == pytest.approx(1.0, abs=1e-3)
                assert st["overshoot_pct"] <= 10.0 and st["settling_s"] <= 2.0


def test_gains_document_validates_and_the_validator_finds_problems(quick):
    doc = json.loads(json.dumps(quick.doc))  # through JSON, as the controller reads it
    assert validate_gains(doc) == []
    assert "created" not in doc and validate_gains({**doc, "created": "2026-12-13T12:12:14+00:00"}) == []
    bad = copy.deepcopy(doc)
    bad["extra"] = 1
    bad["created"] = "yesterday"
    bad["version"] = 2
    del bad["models"]["local_inner"]["schedule_scale"]
    sub = bad["models"]["global"]["subsystems"][0]
    sub["K"] = sub["K"][:1]
    sub["poles"][0] = [0.5, 0.0]
    sub["w_e"].append(0.0)
    bad["models"]["local_outer"]["states"] = ["eta", "z_outer", "eta_dot"]
    bad["models"]["local_outer"]["subsystems"][0]["K_xi"] = [[float("nan")]]
    problems = validate_gains(bad)
    text = "\n".join(problems)
    for needle in ("unknown key 'extra'", "created: expected an ISO 8601 time", "version",
                   "local_inner: missing key 'schedule_scale'",
                   "global.subsystems[0].K", "global.subsystems[0].poles", "global.subsystems[0].w_e",
                   "local_outer.states", "local_outer.subsystems[0].K_xi"):
        assert needle in text, needle
    assert len(problems) == 9
    assert validate_gains([]) and validate_gains({"format": "x"})


#: Two processes that share nothing but the inputs: hash seed, thread counts (OpenMP, which
#: scikit-learn's K-means uses, and BLAS) and time zone differ.
DESIGN_PROCESSES = ({"PYTHONHASHSEED": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                     "TZ": "UTC"},
                    {"PYTHONHASHSEED": "2", "OMP_NUM_THREADS": "4", "OPENBLAS_NUM_THREADS": "4",
                     "TZ": "Asia/Kolkata"})


def test_design_writes_the_same_bytes_in_any_process(tmp_path):
    """``gimbal-cosim design --quick`` in two fresh processes writes byte-identical gains and
    reports, both valid: no date, no wall times, K-means independent of the threads."""
    procs = []
    for i, env in enumerate(DESIGN_PROCESSES):
        out = tmp_path / f"run{i}"
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "gimbal_cosim", "design", "--quick", "--quiet",
             "--out", out / "g" / "gains.json", "--report", out / "report.md"],
            env={**os.environ, **env}, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    for proc in procs:   # both run at once: the wall time of one
        stdout, stderr = proc.communicate(timeout=600)
        assert proc.returncode == 0, stderr
    first, second = (tmp_path / f"run{i}" for i in range(2))
    for name in ("g/gains.json", "report.md"):
        assert (first / name).read_bytes() == (second / name).read_bytes(), name
    doc = json.loads((first / "g" / "gains.json").read_text())
    assert validate_gains(doc) == []
    assert doc["design"]["clustering"]["scaling"] == "standardised"
    text = (first / "report.md").read_text()
    for heading in ("## Clustering", "## Representatives", "## Linear step responses",
                    "## Departures from the thesis"):
        assert heading in text


# ------------------------------------------------------- the scheduled laws
def _two_trim_section(k_a=400.0):
    sub = {"u_e": [0.0], "w_e": [0.0] * 8, "K": [[k_a, 40.0, 0.0]], "K_xi": [[1000.0]],
           "poles": [[-1.0, 0.0]]}
    return {"states": ["eps", "eps_dot", "z_inner"], "inputs": ["tau_inner"], "integrated": ["eps"],
            "schedule_scale": [0.5, 12.0, 10.0],
            "subsystems": [dict(sub, x_e=[0.0, 0.0, 0.0]), dict(sub, x_e=[1.0, 0.0, 0.0])]}


def test_direct_blend_loses_the_proportional_action_between_trims():
    """Eq 3.12 weights make sum_i w_i x_e,i = x between two trims: -K (x - x_e) blends to 0."""
    from gimbal_design.check import Scheduled

    sec = Scheduled(_two_trim_section())
    for x in (0.1, 0.3, 0.75):
        assert sec.command(np.array([x, 0.0, 0.0]), np.zeros(1))[0] == pytest.approx(0.0, abs=1e-9)
    # outside the segment it does not vanish: at x = -0.1, d = (0.2, 2.2), centre = w_2 * 1
    w2 = (1 / 2.2) / (1 / 0.2 + 1 / 2.2)
    assert sec.command(np.array([-0.1, 0.0, 0.0]), np.zeros(1))[0] == pytest.approx(
        -400.0 * (-0.1 - w2), rel=1e-12)
    # velocity form: the blended rate law is the single law when the gains are equal
    xd = np.array([0.2, -1.0, 0.3])
    assert sec.velocity_rate(np.array([0.3, 0, 0]), xd, np.array([0.05]))[0] == pytest.approx(
        -(400 * 0.2 - 40.0) + 1000 * 0.05)


def test_velocity_form_equals_the_direct_form_with_one_subsystem(quick):
    from gimbal_design import check

    doc = copy.deepcopy(quick.doc)
    for m in doc["models"].values():
        m["subsystems"] = m["subsystems"][:1]
    for axis in ("eta", "eps"):
        t, e1, p1, u1 = check.step_run(doc, quick.params, "global", axis, 0.1, t_end=1.5, law="direct")
        _, e2, p2, u2 = check.step_run(doc, quick.params, "global", axis, 0.1, t_end=1.5, law="velocity")
        assert np.abs(e1 - e2).max() < 1e-4 and np.abs(p1 - p2).max() < 1e-4


def test_scheduled_velocity_form_meets_the_criteria_on_the_nonlinear_model(quick):
    runs = [m for m in quick.nonlinear if m["law"] == "velocity"]
    assert {(m["mode"], m["axis"]) for m in runs} == {(a, b) for a in ("global", "local")
                                                      for b in ("eta", "eps")}
    for m in runs:
        assert not m["unstable"] and m["overshoot_pct"] <= 10.0 and m["settling_s"] <= 2.0, m
