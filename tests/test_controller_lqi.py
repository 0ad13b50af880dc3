"""LQI runtime of the controller: scheduling weights (eq. 3.12), the control
law (eq. 3.8), the gains file format, and the LQI modes through the model and
the FMU, with small hand-made gains files."""
import json
import math

import pytest

from gimbal_controller import ControllerModel
from gimbal_controller.gains import GainsError, load_gains, validate_gains
from gimbal_controller.lqi import scheduled_command, schedule_weights, subsystem_command
from gimbal_controller.params import MODES
from gimbal_cosim.master.slave import Slave, SlaveError


def test_defaults_owned_by_the_actuators_are_the_actuators():
    """The torque limits are the motors' peak torques and the friction estimate is the
    bearing and motor Dahl elements lumped (Tc + T_fric_motor, sigma0 + sigma0_motor). The
    outer level and stiffness are stored as decimals (gimbal_controller/params.py says why):
    the level equal to the sum to its last bit but one, the stiffness to its three decimals."""
    from gimbal_actuators.params import DEFAULTS as A
    from gimbal_controller.params import DEFAULTS as C

    for axis in ("outer", "inner"):
        assert C[f"torque_limit_{axis}"] == A[f"T_peak_{axis}"]
        level = A[f"Tc_{axis}"] + A[f"T_fric_motor_{axis}"]
        stiffness = A[f"sigma0_{axis}"] + A[f"sigma0_motor_{axis}"]
        assert C[f"Tc_friction_{axis}"] == pytest.approx(level, rel=2e-16, abs=0.0)
        assert C[f"sigma0_friction_{axis}"] == round(stiffness, 3)
    assert (C["Tc_friction_inner"], C["sigma0_friction_inner"]) == (3.24, 108.0)   # derived exactly


def test_schedule_weights_eq_3_12():
    # 1/d = 1, 1/2, 1/4 -> sum 7/4 -> weights 4/7, 2/7, 1/7
    assert schedule_weights([1.0, 2.0, 4.0]) == pytest.approx([4 / 7, 2 / 7, 1 / 7], rel=1e-15)
    assert sum(schedule_weights([0.3, 0.7, 5.0, 1e3])) == pytest.approx(1.0, rel=1e-15)
    # d_i < epsilon: that subsystem alone
    assert schedule_weights([0.5, 1e-12, 2.0]) == [0.0, 1.0, 0.0]
    assert schedule_weights([0.5, 0.2], eps=0.3) == [0.0, 1.0]


def test_subsystem_command_by_hand():
    sub = {"x_e": [1.0, 0.0], "u_e": [2.0], "K": [[3.0, 0.5]], "K_xi": [[4.0]]}
    # u = 2 - (3 (1.5 - 1) + 0.5 (2 - 0)) + 4 * 0.25 = 2 - 2.5 + 1 = 0.5
    assert subsystem_command(sub, [1.5, 2.0], [0.25]) == pytest.approx([0.5])


def _model(states, inputs, integrated, subs, scale):
    return {"states": states, "inputs": inputs, "integrated": integrated, "schedule_scale": scale,
            "subsystems": subs}


def gains_doc(k_outer=(200.0, 150.0, 0.0), k_inner=(60.0, 12.0, 0.0), kxi=(300.0, 100.0)):
    """A valid gains document: one subsystem per model, no cross-coupling."""
    z3 = [0.0] * 8
    ko, ki = list(k_outer), list(k_inner)
    glob = [{"x_e": [0.0] * 6, "u_e": [0.0, 0.0], "w_e": z3,
             "K": [[ko[0], 0, ko[1], 0, ko[2], 0], [0, ki[0], 0, ki[1], 0, ki[2]]],
             "K_xi": [[kxi[0], 0.0], [0.0, kxi[1]]], "poles": []}]
    return {"format": "gimbal-cosim-gains", "version": 1, "models": {
        "global": _model(["eta", "eps", "eta_dot", "eps_dot", "z_outer", "z_inner"], ["tau_outer", "tau_inner"],
                         ["eta", "eps"], glob, [1.0] * 6),
        "local_outer": _model(["eta", "eta_dot", "z_outer"], ["tau_outer"], ["eta"],
                              [{"x_e": [0.0] * 3, "u_e": [0.0], "w_e": z3, "K": [ko], "K_xi": [[kxi[0]]]}], [1.0] * 3),
        "local_inner": _model(["eps", "eps_dot", "z_inner"], ["tau_inner"], ["eps"],
                              [{"x_e": [0.0] * 3, "u_e": [0.0], "w_e": z3, "K": [ki], "K_xi": [[kxi[1]]]}], [1.0] * 3),
    }}


def test_gains_validation_lists_every_problem():
    assert validate_gains(gains_doc()) == []
    bad = gains_doc()
    bad["version"] = 7
    bad["models"]["global"]["subsystems"][0]["K"] = [[1.0, 2.0]]
    del bad["models"]["local_inner"]
    problems = validate_gains(bad)
    assert any("version" in p for p in problems)
    assert any("global.subsystems[0].K" in p for p in problems)
    assert any("local_inner: missing" in p for p in problems)


def test_load_gains_names_the_file(tmp_path):
    with pytest.raises(GainsError, match="nowhere.json"):
        load_gains(tmp_path / "nowhere.json")
    (tmp_path / "broken.json").write_text("{not json")
    with pytest.raises(GainsError, match="broken.json: not JSON"):
        load_gains(tmp_path / "broken.json")


@pytest.mark.parametrize("form", ["velocity", "direct"])
def test_global_and_local_lqi_first_samples_by_hand(form):
    """Reference steps of 0.5 rad from rest, 1 ms, 1 Hz pre-filters: at the first
    sample x = 0 (angles, rates and friction at rest) and xi = 0, so u = 0; the
    integral then holds h r_f and the second sample's command is
    -K (x - 0) + K_xi xi with x still 0 (the plant has not moved). With one
    subsystem the velocity form is eq. 3.8 exactly, so both forms give these."""
    h = 1e-3
    a = math.exp(-2 * math.pi * h)
    for mode in ("global_lqi", "local_lqi"):
        m = ControllerModel({"mode": mode, "lqi_form": form}, gains_doc())
        y1 = m.step(0.0, h, (0.5, 0.5, 0, 0, 0, 0, 0, 0, 0, 0))
        assert y1[:2] == (0.0, 0.0)
        rf1 = (1 - a) * 0.5
        y2 = m.step(h, h, (0.5, 0.5, 0, 0, 0, 0, 0, 0, 0, 0))
        assert y2[0] == pytest.approx(300.0 * h * rf1, rel=1e-12)
        assert y2[1] == pytest.approx(100.0 * h * rf1, rel=1e-12)
        # the plant moved by 1 mrad on the outer axis: rate 1 rad/s enters -K
        y3 = m.step(2 * h, h, (0.5, 0.5, 1e-3, 0, 0, 0, 0, 0, 0, 0))
        assert y3[2] == pytest.approx(1.0)
        rf2 = a * rf1 + (1 - a) * 0.5
        xi = h * rf1 + h * rf2
        z = m._z[0]
        assert 0 < z < 1e-3  # the Dahl estimate follows the 1 mrad displacement
        assert y3[0] == pytest.approx(-(200.0 * 1e-3 + 150.0 * 1.0) + 300.0 * xi, rel=1e-12)


def test_direct_form_blends_trim_offsets_and_does_not_clamp():
    """Two subsystems with equal gains but trims at eta = 0 and 0.2 rad: at eta = 0.1 the
    eq. 3.12 weights are 1/2 each, so the direct form's command is K applied to the
    distance from the blended trim (0.1 rad): zero proportional action at any angle
    between the trims -- the reason the controller defaults to the velocity form. The
    direct command is not held within the torque limit (the actuators saturate it)."""
    doc = gains_doc()
    sub = doc["models"]["local_outer"]["subsystems"][0]
    doc["models"]["local_outer"]["subsystems"] = [dict(sub), dict(sub, x_e=[0.2, 0.0, 0.0])]
    m = ControllerModel({"mode": "local_lqi", "lqi_form": "direct"}, doc)
    y = m.step(0.0, 1e-3, (0.0, 0.0, 0.1, 0.0, 0, 0, 0, 0, 0, 0))
    assert y[0] == pytest.approx(0.0, abs=1e-12)
    m = ControllerModel({"mode": "local_lqi", "lqi_form": "direct", "torque_limit_outer": 1.0}, doc)
    m.step(0.0, 1e-3, (0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0, 0))
    y = m.step(1e-3, 1e-3, (0.0, 0.0, -0.5, 0.0, 0, 0, 0, 0, 0, 0))
    assert abs(y[0]) > 1.0


def test_lqi_mode_without_gains_is_an_error():
    with pytest.raises(GainsError, match="gains"):
        ControllerModel({"mode": "global_lqi"})


def test_controller_fmu_lqi_with_a_gains_file(fmu_dir, tmp_path):
    gf = tmp_path / "Gains_Mixed_Case.json"  # file names keep their case
    gf.write_text(json.dumps(gains_doc()))
    model = ControllerModel({"mode": "local_lqi"}, gains_doc())
    with Slave(fmu_dir / "Controller.fmu", "ctl") as s:
        s.set_start_values({"mode": MODES.value("local_lqi"), "gains_file": str(gf)})
        names = ("eta_ref", "eps_ref", "eta", "eps", "gyro_outer", "gyro_inner", "rate_ref_outer",
                 "rate_ref_inner", "torque_in_outer", "torque_in_inner")
        pin, pout = s.port(names), s.port(("torque_cmd_outer", "torque_cmd_inner"))
        s.initialize(0.0, 1.0)
        for k in range(50):
            u = (0.5, 0.3, 1e-4 * k, -2e-4 * k, 0, 0, 0, 0, 0, 0)
            pin.values[:] = u
            s.write(pin)
            s.do_step(k * 1e-3, 1e-3)
            want = model.step(k * 1e-3, 1e-3, u)[:2]
            assert tuple(s.read(pout)) == pytest.approx(want, rel=1e-12, abs=1e-12)
    with Slave(fmu_dir / "Controller.fmu", "ctl2") as s:
        s.set_start_values({"mode": MODES.value("global_lqi"), "gains_file": str(tmp_path / "missing.json")})
        with pytest.raises(SlaveError, match="missing.json"):
            s.initialize(0.0, 1.0)
