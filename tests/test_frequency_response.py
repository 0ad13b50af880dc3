"""gimbal_cosim.frequency: the estimator, the crossing search and the loop model against closed
forms and python-control, the measurement through the co-simulation against the design
pipeline's linearisation, the command line.

Expected values are closed forms worked out below or python-control's (an independent tool):

* a sampled loop simulated here with NumPy (first-order plant held over each step, the
  controller's trapezoidal PI) has ``L(z) = C(z) P(z)`` exactly, so the estimator must
  return it at every excitation frequency once the transient has died out;
* ``L(s) = K exp(-s tau) / s``: crossover ``K`` rad/s, phase margin ``90 - K tau`` (rad to deg),
  phase crossover ``pi / (2 tau)``, gain margin ``pi / (2 tau K)``; ``L = w_b / s`` closes to
  ``T = w_b / (s + w_b)``, bandwidth ``w_b``;
* the sampled rigid rate loop ``L(z) = (Kp + Ki T/2 (z+1)/(z-1)) T / (J (z-1))`` is real at
  ``z = -1`` (the Nyquist frequency): ``L(-1) = -Kp T / (2 J)``, a gain margin of ``2 J / (Kp T)``;
* the rejection of a rate loop whose gimbal is tied to the deck only by the friction spring
  ``sigma0`` is ``sigma0 / (J s^2 + Kp s + Ki + sigma0)`` (the bristles integrate the relative
  rate), times ``cos(eps)`` for the LOS right deviation of a boresight raised by ``eps``.
"""
import json
import math

import numpy as np
import pytest

from gimbal_cosim.frequency import estimate, margins, model, plan
from gimbal_cosim.frequency.measure import GAIN_TOL_DB, PHASE_TOL_DEG, measure
from gimbal_cosim.master.manipulators import SignalInjector

from test_master import run, write_scenario

T = 1e-3


# ------------------------------------------------------------------ the estimator
def test_phasors_recover_sinusoids_under_a_trend_and_at_nyquist():
    t = np.arange(10000) * T                      # 10 s: whole cycles of every frequency below
    freqs = [0.1, 3.0, 41.7, 500.0]
    amps = [2.0, 0.5, 1e-3, 0.25]
    phases = [0.3, -2.0, 1.1, 0.0]
    y = 0.7 - 0.2 * t + 0.01 * t ** 2
    for f, a, p in zip(freqs, amps, phases):
        y = y + a * np.cos(2 * np.pi * f * t + p)
    est = estimate.phasors(t, y, freqs, T)
    expected = np.array(amps) * np.exp(1j * np.array(phases))
    assert np.allclose(est.values, expected, rtol=1e-9, atol=1e-12)
    assert est.values[-1].imag == 0.0             # at Nyquist only the cosine exists
    assert est.residual_rms < 1e-12


def test_phasor_standard_error_is_that_of_least_squares_in_white_noise():
    """For y = sin + white noise of sigma over N samples, var(a) = var(b) = 2 sigma^2 / N, so the
    standard error of |Y| is 2 sigma / sqrt(N)."""
    rng = np.random.default_rng(7)
    n, sigma = 20000, 0.05
    t = np.arange(n) * T
    y = np.sin(2 * np.pi * 2.0 * t) + rng.normal(0.0, sigma, n)
    est = estimate.phasors(t, y, [2.0], T)
    assert est.std_errors[0] == pytest.approx(2 * sigma / math.sqrt(n), rel=0.03)
    assert abs(est.values[0] - (-1j)) < 5 * est.std_errors[0]


def test_the_estimate_recovers_a_sampled_first_order_loop_exactly():
    """Plant K / (tau s + 1) held over each step: ``x[k+1] = a x[k] + K (1 - a) u[k]``,
    ``P(z) = K (1 - a) / (z - a)``; the controller's PI on ``-y``; ``u = u_c + d``."""
    K, tau, kp, ki = 2.0, 0.05, 3.0, 40.0
    a = math.exp(-T / tau)
    f, window = plan.loop_frequencies(0.5, 500.0, 25, T)
    settle = 2.5
    n = int(round((settle + window) / T)) + 1
    t = np.arange(n) * T
    rng = np.random.default_rng(3)
    d = estimate.multisine(t, f, 0.1, rng.uniform(0, 2 * np.pi, len(f)), T)
    x, q, e_prev = 0.0, 0.0, 0.0
    uc = np.zeros(n)
    for k in range(n):
        e = -x
        q += ki * T / 2 * (e + e_prev)
        e_prev = e
        uc[k] = kp * e + q
        x = a * x + K * (1 - a) * (uc[k] + d[k])
    sel = slice(int(round(settle / T)), int(round(settle / T)) + int(round(window / T)))
    L = -estimate.ratio(estimate.phasors(t[sel], uc[sel], f, T), estimate.phasors(t[sel], (uc + d)[sel], f, T))[0]
    z = np.exp(2j * np.pi * f * T)
    expected = (kp + ki * T / 2 * (z + 1) / (z - 1)) * K * (1 - a) / (z - a)
    # the closed loop's slowest pole, from 1 + C P = 0 (a quadratic in z), decays by |p|^2500 over
    # the 2.5 s of settling: below 1e-10 of the transient, so the estimate is exact to ~1e-9
    poles = np.roots(np.polyadd(np.polymul([1, -1], [1, -a]),
                                K * (1 - a) * np.array([kp + ki * T / 2, ki * T / 2 - kp])))
    assert np.max(np.abs(poles)) ** 2500 < 1e-10
    assert np.allclose(L, expected, rtol=1e-7)


# ------------------------------------------------------------------ the crossing search
def test_margins_of_a_delayed_integrator_match_the_closed_forms():
    K, tau = 10.0, 0.02
    f = np.geomspace(0.01, 100.0, 300)
    s = 2j * np.pi * f
    m = margins.margins(f, K * np.exp(-s * tau) / s)
    assert m.crossover_hz == pytest.approx(K / (2 * np.pi), rel=1e-6)
    assert m.phase_margin_deg == pytest.approx(90.0 - math.degrees(K * tau), abs=0.01)
    assert m.phase_crossover_hz == pytest.approx(1 / (4 * tau), rel=2e-4)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(math.pi / (2 * tau * K)), abs=0.01)
    assert m.lower_gain_margin_db is None


def test_margins_agree_with_python_control():
    import control

    L = control.tf([3.0], [1.0, 3.0, 2.0, 0.0])        # 3 / (s (s + 1) (s + 2))
    gm, pm, _sm, wpc, wgc, _wms = control.stability_margins(L)
    f = np.geomspace(0.01, 10.0, 400)
    m = margins.margins(f, L(2j * np.pi * f))
    assert 20 * math.log10(gm) == pytest.approx(20 * math.log10(2.0), abs=1e-9)   # |L(j sqrt 2)| = 1/2
    assert m.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=0.01)
    assert m.phase_crossover_hz == pytest.approx(wpc / (2 * np.pi), rel=1e-3)
    assert m.phase_margin_deg == pytest.approx(pm, abs=0.02)
    assert m.crossover_hz == pytest.approx(wgc / (2 * np.pi), rel=1e-3)


def test_bandwidth_of_an_integrator_loop_is_its_gain():
    wb = 2 * np.pi * 3.0
    f = np.geomspace(0.01, 1000.0, 500)
    assert margins.margins(f, wb / (2j * np.pi * f)).bandwidth_hz == pytest.approx(3.0, rel=5e-3)


def test_a_sampled_rigid_loop_has_its_gain_margin_at_nyquist():
    J, kp, ki = 2.9, 750.0, 50.0
    f, _w = plan.loop_frequencies(0.1, 500.0, 40, T)
    z = np.exp(2j * np.pi * f * T)
    L = (kp + ki * T / 2 * (z + 1) / (z - 1)) * T / (J * (z - 1))
    m = margins.margins(f, L)
    assert f[-1] == 500.0
    assert m.phase_crossover_hz == pytest.approx(500.0)
    assert m.gain_margin_db == pytest.approx(20 * math.log10(2 * J / (kp * T)), abs=1e-9)


def test_a_phase_crossover_above_unit_gain_is_a_lower_gain_margin():
    """``L = 10 (s + 1)^2 exp(-0.01 s) / s^3`` starts at -270 deg and crosses -180 at 1 rad/s, where
    |L| = 20 (a lower margin of -26 dB), and again at about 157 rad/s, where |L| < 1."""
    f = np.geomspace(0.001, 100.0, 400)
    s = 2j * np.pi * f
    m = margins.margins(f, 10.0 * (s + 1.0) ** 2 / s ** 3 * np.exp(-0.01 * s))
    assert m.lower_gain_margin_db is not None and m.lower_gain_margin_db < 0.0
    assert m.gain_margin_db is not None and m.gain_margin_db > 0.0


# ------------------------------------------------------------------ the loop model
def _rigid_loop(J=(24.5, 2.9), kp=(300.0, 750.0), ki=(150.0, 50.0), sigma0=(0.0, 0.0), a=0.0):
    """Two decoupled axes, states [eta, eps, eta_dot, eps_dot, z_o, z_i]; the zero-order hold of a
    double integrator by hand: Ad = [[1, T], [0, 1]], Bd = [T^2 / 2J, T / J]."""
    Jo, Ji = J
    A = np.zeros((6, 6))
    A[0, 2] = A[1, 3] = A[4, 2] = A[5, 3] = 1.0
    A[2, 4], A[3, 5] = -sigma0[0] / Jo, -sigma0[1] / Ji
    B = np.zeros((6, 2))
    B[2, 0], B[3, 1] = 1 / Jo, 1 / Ji
    G = np.zeros((6, 8))
    G[2, 5] = -1.0                       # the outer joint is accelerated back by the deck's yaw acceleration
    C = np.zeros((2, 6))
    C[0, 2] = C[1, 3] = 1.0
    P = np.zeros((2, 8))
    P[0, 2] = 1.0                        # the outer gyro sees the deck's yaw rate
    Ad = np.eye(4)
    Ad[0, 2] = Ad[1, 3] = T
    Bd = np.array([[T * T / (2 * Jo), 0], [0, T * T / (2 * Ji)], [T / Jo, 0], [0, T / Ji]])
    Gd = np.zeros((4, 8))
    Gd[0, 5], Gd[2, 5] = -T * T / 2, -T
    los = np.zeros((2, 5))
    los[0, 0] = los[0, 2] = 1.0          # right deviation = eta + yaw
    los[1, 1] = los[1, 3] = 1.0
    return model.Loop(T, A, B, G, C, P, Ad, Bd, Gd, np.array(sigma0), np.array(kp), np.array(ki), a, los,
                      np.zeros(2))


def test_the_sampled_and_continuous_loop_gains_of_a_rigid_axis_are_their_closed_forms():
    a = math.exp(-2 * math.pi * 1000 * T)
    loop = _rigid_loop(a=a)
    f = np.array([0.1, 2.0, 40.0, 300.0, 500.0])
    s, z = 2j * np.pi * f, np.exp(2j * np.pi * f * T)
    for k, axis in enumerate(model.AXES):
        J, kp, ki = (24.5, 2.9)[k], (300.0, 750.0)[k], (150.0, 50.0)[k]
        sampled = (kp + ki * T / 2 * (z + 1) / (z - 1)) * T / (J * (z - 1)) * (1 - a) * z / (z - a)
        assert np.allclose(model.loop_gain(loop, f, axis), sampled, rtol=1e-9)
        assert np.allclose(model.loop_gain(loop, f, axis, sampled=False), (kp * s + ki) / (J * s * s), rtol=1e-9)


def test_the_rejection_through_a_friction_spring_is_its_closed_form():
    J, kp, ki, s0 = 24.5, 300.0, 150.0, 92.0
    loop = _rigid_loop(sigma0=(s0, 0.0))
    f = np.array([0.01, 0.1, 0.3, 1.0])
    s = 2j * np.pi * f
    expected = s0 / (J * s * s + kp * s + ki + s0)
    assert np.allclose(model.rejection(loop, f, "outer", sampled=False), expected, rtol=1e-9)
    # sampled at 1 kHz, each path (the held deck motion, whose leak the loop reduces by
    # S = 1 / (1 + L); the bristles updated with the step's first rate) lags by about half a step:
    # the two differ by at most w T (|R| + |S|) of the base rate
    sampled = model.rejection(loop, f, "outer")
    S = 1.0 / (1.0 + model.loop_gain(loop, f, "outer"))
    w = 2 * np.pi * f
    assert np.all(np.abs(sampled - expected) <= w * T * (np.abs(expected) + np.abs(S)))
    assert np.all(np.abs(sampled - expected) > 1e-3 * w * T * np.abs(expected))    # but they do differ


def test_slowest_time_constant_is_that_of_the_pi_loop():
    """J s^2 + Kp s + Ki = 0: the slow root ``(-Kp + sqrt(Kp^2 - 4 J Ki)) / (2 J)``."""
    loop = _rigid_loop()
    for k, axis in enumerate(model.AXES):
        J, kp, ki = (24.5, 2.9)[k], (300.0, 750.0)[k], (150.0, 50.0)[k]
        slow = (-kp + math.sqrt(kp * kp - 4 * J * ki)) / (2 * J)
        assert model.slowest_time_constant(loop, axis) == pytest.approx(-1 / slow, rel=1e-9)


def test_the_design_model_rejects_as_its_friction_spring_at_low_frequency():
    """The linearised coupled gimbal at the stabilisation pose (eps0 = 0.2): at low frequency the outer
    axis is the closed form above with J = M11(eps0), scaled by cos(eps0) for the raised boresight."""
    from gimbal_actuators.params import DEFAULTS as act
    from gimbal_plant import dynamics, params

    loop = model.linearise({"eps0": 0.2}, {}, {}, T)
    c = dynamics.constants(params.validate({"eps0": 0.2}))
    M11 = dynamics.mass_matrix(c, math.cos(0.2), math.sin(0.2))[0]
    s0 = act["sigma0_outer"] + act["sigma0_motor_outer"]
    f = np.array([0.01, 0.03, 0.1])
    s = 2j * np.pi * f
    expected = math.cos(0.2) * s0 / (M11 * s * s + 300.0 * s + 150.0 + s0)
    assert np.allclose(model.rejection(loop, f, "outer", sampled=False), expected, rtol=5e-3)


# ------------------------------------------------------------------ the plan
def test_combs_group_frequencies_a_decade_apart():
    f = estimate.log_frequencies(0.01, 10.0, 13)
    groups = plan.combs(f)
    assert sorted(x for g in groups for x in g) == sorted(f)
    assert all(len(g) <= 3 and all(b >= 9.99 * a for a, b in zip(g, g[1:])) for g in groups)
    assert [len(g) for g in groups] == [3, 3, 3, 3, 1]
    assert plan.combs(f, per_run=1) == [[x] for x in sorted(f)]


def test_as_built_deck_motion_stays_within_table_2_6():
    from gimbal_environment.motion import table_2_6_margins

    for axis, base in model.BASE_AXIS.items():
        for f in estimate.log_frequencies(0.01, 10.0, 13):
            (amp,) = plan.rejection_amplitudes("table_2_6", axis, [f], 0.03)
            comps = {a: ((0.0, 0.0, 0.0),) for a in ("roll", "pitch", "yaw")}
            comps[base] = ((amp, f, 0.0),)
            worst = max(v for q, v in table_2_6_margins(comps).items() if q.startswith(base))
            assert worst == pytest.approx(1.0)      # the largest sinusoid the bounds allow


def test_runs_settle_and_fit_the_step_grid():
    case = plan.CASES["presliding"]
    runs = plan.rejection_runs(case, "inner", [0.01, 0.1, 1.0, 10.0], T, 0.03, (0.0, -3.9), tau_s=4.9, seed=1)
    assert [r.freqs_hz for r in runs] == [(0.01, 0.1, 1.0), (10.0,)]
    for r in runs:
        assert r.settle_s == pytest.approx(max(3.0, min(5 * 4.9, r.window_s)), abs=r.record_s)
        assert math.isclose(r.window_s / r.record_s, round(r.window_s / r.record_s))
        assert all(math.isclose(f * r.window_s, round(f * r.window_s)) for f in r.freqs_hz)
        assert sum(r.amplitudes) == pytest.approx(plan.PRESLIDING_FRACTION * 0.03)
        assert r.initial_rate == pytest.approx(-sum(a * 2 * np.pi * f for a, f in zip(r.amplitudes, r.freqs_hz)))
        assert r.overrides()["environment.pitch_freq_1"] == r.freqs_hz[0]


# ------------------------------------------------------------------ the manipulator
def test_signal_injector_adds_one_sample_per_tick(tmp_path, mt_dir):
    """h1.u connected to src.y = 3, h2.u unconnected at its start value 7: each step from tick k is
    given the value plus samples[k]; past the samples the last one holds."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.006
        instances:
          src: {fmu: @FMUS@/MtGain.fmu, step: 0.001, start: {u: 3.0}}
          h1: {fmu: @FMUS@/MtHold.fmu, step: 0.001}
          h2: {fmu: @FMUS@/MtHold.fmu, step: 0.001, start: {u: 7.0}}
        connections:
          - src.y -> h1.u
        record: {signals: [h1.y, h2.y]}
    """)
    from gimbal_cosim.results.files import results_array
    from gimbal_cosim.runner import load, run_system

    added = [0.5, -1.0, 2.0, 0.25]
    system = load(path)
    result, recorder, execution = run_system(system, manipulators=[
        SignalInjector({("h1", "u"): added, ("h2", "u"): [10.0 * a for a in added]})])
    names, data = results_array(recorder, execution)
    col = {n: data[:, i] for i, n in enumerate(names)}
    held = added + [added[-1]] * 2
    assert result.status == "completed"
    assert list(col["h1.y"][1:]) == [3.0 + a for a in held]
    assert list(col["h2.y"][1:]) == [7.0 + 10.0 * a for a in held]


def test_signal_injector_needs_samples():
    with pytest.raises(ValueError, match="no samples for a.u"):
        SignalInjector({("a", "u"): []})


# ------------------------------------------------------------------ through the co-simulation
@pytest.fixture(scope="module")
def linear_measurement(fmu_dir):
    """Both linear cases, both axes: the loop gain as the default command measures it (so its figures
    are docs/STABILISATION.md's), the rejection on one comb."""
    return measure(cases=["rigid", "presliding"], rejection_freqs=[0.1, 1.0, 10.0], seed=1, fmu_dir=fmu_dir,
                   workers=1)


#: docs/STABILISATION.md's margins table, as printed: (axis, case, from) -> crossover (Hz), phase
#: margin (deg), gain margin (dB; None: infinite), bandwidth (Hz); README.md's rigid figures.
DOCUMENTED = {
    ("outer", "rigid", "measured"): ("1.955", "87.31", "44.26", "2.040"),
    ("outer", "rigid", "model, sampled"): ("1.955", "87.32", "44.26", "2.045"),
    ("outer", "rigid", "model, continuous"): ("1.955", "87.67", None, "2.033"),
    ("outer", "presliding", "measured"): ("2.003", "87.36", "44.26", "2.088"),
    ("inner", "rigid", "measured"): ("41.37", "82.47", "17.78", "47.94"),
    ("inner", "rigid", "model, sampled"): ("41.37", "82.52", "17.78", "48.15"),
    ("inner", "rigid", "model, continuous"): ("41.25", "89.99", None, "41.26"),
    ("inner", "presliding", "measured"): ("41.40", "82.47", "17.78", "47.96"),
}
README_RIGID = {"outer": ("1.95", "87", "44", "2.0"), "inner": ("41", "82", "18", "48")}
#: docs/STABILISATION.md's sampled rigid gain margin at Nyquist and the inertia it takes, per axis.
DOCUMENTED_NYQUIST = {"outer": ("44.3", "24.44"), "inner": ("17.8", "2.90")}


def test_the_documented_margins_are_measured(linear_measurement):
    from doc_figures import printed

    def cells(m):
        return (m.crossover_hz, m.phase_margin_deg, m.gain_margin_db, m.bandwidth_hz)

    wrong = []
    for r in linear_measurement.results:
        for source, m in (("measured", r.margins), ("model, sampled", r.margins_model),
                          ("model, continuous", r.margins_continuous)):
            want = DOCUMENTED.get((r.axis, r.case, source))
            if r.case == "rigid" and source == "measured":
                want = want + README_RIGID[r.axis]
                got = cells(m) * 2
            else:
                got = cells(m)
            if want is None:
                continue
            shown = tuple(None if w is None or g is None else printed(g, w) for g, w in zip(got, want))
            if shown != want:
                wrong.append(f"{r.axis}, {r.case}, {source}: documented {want}, measured {shown}")
    assert not wrong, "\n".join(wrong)


def test_the_cross_check_tolerance_is_the_documented_one():
    assert (GAIN_TOL_DB, PHASE_TOL_DEG) == (0.1, 0.5)     # README.md, docs/STABILISATION.md


def test_linear_cases_agree_with_the_linearisation(linear_measurement):
    for r in linear_measurement.results:
        assert r.check is not None and r.check.passed, (r.case, r.axis, r.check.problems)
        assert r.check.loop_gain_db < GAIN_TOL_DB and r.check.loop_phase_deg < PHASE_TOL_DEG
    pre = [r for r in linear_measurement.results if r.case == "presliding"]
    assert all(r.rejection is not None and len(r.rejection.f_hz) == 3 for r in pre)
    # the outer axis against the roll too, checked against the model with the rest
    assert {axis: sorted(r.rejections) for axis, r in ((r.axis, r) for r in pre)} == {"outer": ["roll", "yaw"],
                                                                                       "inner": ["pitch"]}
    assert all(rej.model is not None and len(rej.curve.f_hz) == 3 for r in pre for rej in r.rejections.values())
    assert all(0.0 < r.peak_friction < 2e-3 for r in pre)      # the bristles stay in their linear range
    assert all(r.peak_friction == 0.0 for r in linear_measurement.results if r.case == "rigid")


def test_the_measured_gain_margin_is_the_sampled_loops_at_nyquist(linear_measurement):
    """Both rate loops reach -180 deg only at the Nyquist frequency, where a rigid axis's loop gain is
    ``-Kp T / (2 J)`` times the motor's ``(1 - a) / (1 + a)`` (``z = -1``): J = M11 for the outer
    axis, M22 for the inner one at eps0 = 0.2; the axes' coupling (M12) moves it by < 0.05 dB."""
    from gimbal_plant import dynamics, params

    c = dynamics.constants(params.validate({"eps0": 0.2}))
    M11, _M12, M22 = dynamics.mass_matrix(c, math.cos(0.2), math.sin(0.2))
    a = math.exp(-2 * math.pi * 1000.0 * T)
    for r in linear_measurement.results:
        J, kp = (M11, 300.0) if r.axis == "outer" else (M22, 750.0)
        closed = 20 * math.log10(2 * J * (1 + a) / (kp * T * (1 - a)))
        assert (f"{closed:.1f}", f"{J:.2f}") == DOCUMENTED_NYQUIST[r.axis]
        assert r.margins.phase_crossover_hz == pytest.approx(500.0)
        assert r.margins.gain_margin_db == pytest.approx(closed, abs=0.05)
        # the continuous design model never reaches -180 deg: no gain margin
        assert r.margins_continuous.gain_margin_db is None


def test_the_command_writes_plots_tables_and_page(tmp_path, fmu_dir):
    from gimbal_cosim.cli import main

    out = tmp_path / "fr"
    status = main(["frequency-response", "--out", str(out), "--cases", "rigid", "as_built", "--axis", "inner",
                   "--loop-freqs", "0.5:500:16", "--rejection-freqs", "0.3,3", "--fmu-dir", str(fmu_dir),
                   "--workers", "2", "--quiet", "--seed", "5"])
    assert status == 0
    for name in ("loop_inner.png", "rejection_inner.png", "frequency_response.md", "frequency_response.json",
                 "report.html"):
        assert (out / name).stat().st_size > 0, name
    md = (out / "frequency_response.md").read_text()
    assert "| inner | rigid (linear) | measured |" in md and "as built" in md
    doc = json.loads((out / "frequency_response.json").read_text())
    assert {(r["case"], r["axis"]) for r in doc["results"]} == {("rigid", "inner"), ("as_built", "inner")}
    assert doc["results"][0]["check"]["passed"] is True
    assert "PASS" in (out / "report.html").read_text()


def test_the_command_refuses_what_it_cannot_measure(tmp_path, fmu_dir, capsys):
    from gimbal_cosim.cli import main

    from gimbal_cosim import REPO_ROOT

    status = main(["frequency-response", "--out", str(tmp_path / "x"), "--fmu-dir", str(fmu_dir), "--quiet",
                   "--scenario", str(REPO_ROOT / "scenarios/pi_step_outer_0p5.yaml")])
    assert status == 2                                   # bad input: nothing ran
    assert "the controller is in mode cascade_pi" in capsys.readouterr().err


# ------------------------------------------------------------------ the designed controller
DESIGNED = "scenarios/stabilise_designed.yaml"


def test_the_designed_model_without_feedforward_is_the_designs_loop():
    """With no gravity fed forward, the measurement's model of the designed loops (broken at the motor
    command) is the design's own loop-at-a-time response (gimbal_design.stabilise.loop_gains, the one its
    margins come from); with the gravity fed forward, the two break the loop at different places (the
    feedforward in the command, or inside the plant) and differ by the unbalance's stiffness against the
    loops': at the 20 Hz crossover by less than 0.001 dB."""
    from gimbal_design import stabilise

    f = np.geomspace(0.1, 500.0, 60)
    w = 2 * np.pi * f
    for ff in ("none", "full"):
        loop = model.linearise_designed({"eps0": 0.2}, {}, {"feedforward": ff}, T)
        design = stabilise.loop_gains(loop.Ad[None], loop.Bd[None], loop.C[None], loop.gains, w, T,
                                      loop.current_bw_hz)
        if ff == "none":
            assert np.all(loop.F == 0.0)
            for k, axis in enumerate(model.AXES):
                assert np.allclose(model.loop_gain(loop, f, axis), design[k][0], rtol=1e-12, atol=0.0)
        else:
            assert abs(loop.F[1, 1]) > 1.0                   # the inner axis's unbalance stiffness, N m/rad
            p = models_design(loop)
            inside = stabilise.loop_gains(*p, loop.gains, w, T, loop.current_bw_hz)
            at_20 = np.argmin(abs(f - 20.0))
            for k, axis in enumerate(model.AXES):
                ratio = model.loop_gain(loop, f[at_20:at_20 + 1], axis)[0] / inside[k][0][at_20]
                assert abs(20 * math.log10(abs(ratio))) < 1e-3


def models_design(loop):
    """The design's sampled plant with the gravity feedforward inside it, at the loop's pose."""
    from gimbal_design import models, stabilise, trim

    p = models.design_parameters({"eps0": 0.2})
    cp, c_model = stabilise.gravity_model()
    t = trim.coupled_trim_points(p, 0.0, 0.2, np.zeros(8))
    Ad, Bd, C, *_ = stabilise.linearised(p, cp, c_model, points=(t.x, t.u - stabilise.feedforward(
        t.x, t.w, cp, c_model), t.w))
    return Ad, Bd, C


@pytest.fixture(scope="module")
def designed_measurement(fmu_dir):
    """The designed controller (mode stabilise) without friction, both axes, and its pre-sliding
    rejection on one comb."""
    from gimbal_cosim import REPO_ROOT

    return measure(REPO_ROOT / DESIGNED, cases=["rigid", "presliding"], rejection_freqs=[0.1, 1.0, 10.0], seed=1,
                   fmu_dir=fmu_dir, workers=2)


#: docs/STABILISATION.md's figures of the designed rigid inner loop, as printed: the largest deviation from
#: the model (dB, deg) and |L| at 0.1 Hz measured through the command and of the design's model (dB).
DOCUMENTED_DESIGNED = {"deviation": ("0.0011", "0.007"), "L(0.1 Hz)": ("64", "80")}


def test_the_designed_loops_measure_as_designed(designed_measurement):
    """The rigid case agrees with the design's linearisation within the tolerance, the crossover is the
    design's specification (20 Hz, gimbal_design.stabilise.SPEC) and the margins meet the issue's
    requirement (6 dB, 45 deg); the pre-sliding case is measured, not checked (the design drops the
    bristles), and rejects the deck's motion far more than the thesis's loops (below -60 dB at 0.1 Hz,
    where theirs is -10 and -13 dB)."""
    from gimbal_design.stabilise import REQUIRED, SPEC

    rigid = [r for r in designed_measurement.results if r.case == "rigid"]
    assert len(rigid) == 2
    for r in rigid:
        assert r.check is not None and r.check.passed, (r.axis, r.check.problems)
        assert r.margins.crossover_hz == pytest.approx(SPEC["crossover_hz"], rel=0.01)
        assert r.margins.gain_margin_db >= REQUIRED["gain_margin_db"]
        assert r.margins.phase_margin_deg >= REQUIRED["phase_margin_deg"]
    from doc_figures import printed
    from gimbal_design import stabilise

    inner = next(r for r in rigid if r.axis == "inner")
    assert (printed(inner.check.loop_gain_db, "0.0011"), printed(inner.check.loop_phase_deg, "0.007")) == \
        DOCUMENTED_DESIGNED["deviation"]
    assert max(r.check.loop_gain_db for r in rigid) == inner.check.loop_gain_db
    # |L(0.1 Hz)| measured through the command, and the design's loop with the feedforward in the plant
    inside = stabilise.loop_gains(*models_design(None), model.linearise_designed({"eps0": 0.2}, {}, {}, T).gains,
                                  np.array([2 * np.pi * inner.loop.f_hz[0]]), T)[1][0, 0]
    assert inner.loop.f_hz[0] == pytest.approx(0.1)
    assert (printed(20 * math.log10(abs(inner.loop.values[0])), "64"), printed(20 * math.log10(abs(inside)), "80")) \
        == DOCUMENTED_DESIGNED["L(0.1 Hz)"]
    for r in designed_measurement.results:
        if r.case == "presliding":
            assert r.check is None and r.rejection_model is None
            assert 20 * math.log10(abs(r.rejection.values[0])) < -60.0
            assert 0.0 < r.peak_friction < 2e-3


def test_the_command_measures_the_designed_controller(tmp_path, fmu_dir):
    from gimbal_cosim import REPO_ROOT
    from gimbal_cosim.cli import main

    out = tmp_path / "fr"
    status = main(["frequency-response", "--out", str(out), "--scenario", str(REPO_ROOT / DESIGNED),
                   "--cases", "rigid", "as_built", "--axis", "outer", "--loop-freqs", "1:500:12",
                   "--rejection-freqs", "0.5", "--fmu-dir", str(fmu_dir), "--workers", "2", "--quiet"])
    assert status == 0
    md = (out / "frequency_response.md").read_text()
    assert "the designed loops (mode stabilise)" in md
    assert "| outer | rigid (linear) | model, sampled |" in md and "| outer | as built | model" not in md
    doc = json.loads((out / "frequency_response.json").read_text())
    assert doc["controller_mode"] == "stabilise"
    built = [r for r in doc["results"] if r["case"] == "as_built"][0]
    assert "rejection" in built and "rejection_model" not in built
    assert (out / "rejection_outer.png").stat().st_size > 0


def test_the_command_refuses_the_point_mode(tmp_path, fmu_dir, capsys):
    from gimbal_cosim import REPO_ROOT
    from gimbal_cosim.cli import main

    scenario = tmp_path / "point.yaml"
    scenario.write_text(f"include: {REPO_ROOT / DESIGNED}\ninstances:\n  controller: {{parameters: {{mode: point}}}}\n")
    status = main(["frequency-response", "--out", str(tmp_path / "x"), "--fmu-dir", str(fmu_dir), "--quiet",
                   "--scenario", str(scenario)])
    assert status == 2
    err = capsys.readouterr().err
    assert "mode point" in err and "rate or stabilise" in err
