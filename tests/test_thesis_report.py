"""`gimbal-cosim report thesis` on a few rows: the thesis's figures beside
ours, and the isolating run doing what the report says it shows."""
import math

from gimbal_cosim.thesis import report, runs, tables


def test_quick_report_rows_and_the_anti_windup_isolation(fmu_dir, tmp_path):
    inner = runs.rows(tables.TABLE_3_5, "inner", fmu_dir, select={0})
    outer = runs.rows(tables.TABLE_3_10, "outer", fmu_dir, select={0, 3})
    text = report.markdown(inner, outer)
    assert "| 0.5 | 1 | 4.0 | 2.10 |" in text            # thesis Table 3.5, first row
    assert "| 2 | 1 | 16.8 | 2.90 |" in text             # thesis Table 3.10, 2.0 rad at 1 Hz
    small, big = outer
    # the thesis meets the criteria at 0.5 rad outer with the 1 Hz pre-filter, so must we
    assert small["ours"][0] <= tables.MAX_OVERSHOOT and small["ours"][1] <= tables.MAX_SETTLING
    # a 2 rad step saturates the motor: without anti-windup the integrators wind up and the
    # overshoot is large (thesis 16.8 %); clamping removes most of it -- the report's claim
    assert big["ours"][0] > 10.0
    assert big["clamp"][0] < 0.5 * big["ours"][0]


def test_lqi_rows_run_with_the_designed_gains(fmu_dir):
    """Table 3.11's first row (global LQI, outer 0.5 rad, 1 Hz): the thesis meets the
    criteria there (0.0 %, 1.3 s), so must ours."""
    (row,) = runs.lqi_rows(tables.TABLE_3_11, "global_lqi", fmu_dir, select={0})
    assert row["thesis"] == (0.0, 1.3)
    os_, ts = row["ours"]
    assert os_ <= tables.MAX_OVERSHOOT and ts <= tables.MAX_SETTLING


def test_error_integrals_lie_between_the_prefilter_and_no_motion(fmu_dir):
    """Table 3.14's first rows (global LQI, 0.5 rad, rough sea). A loop that starts at rest
    can at best follow the pre-filtered reference, whose own error A exp(-t/tau) has
    ISE A^2 tau / 2 and IAE A tau (tau = 1/(2 pi fc)); a gimbal that never moved would have
    ISE A^2 T and IAE A T over the T = 3 s window. Ours must lie in between, and the rate
    error's IAE is at least the distance moved (0.5 rad, minus what the sea adds back)."""
    rs = runs.error_rows("3.14", tables.TABLE_3_14[:1] + tables.TABLE_3_14[2:3], fmu_dir=fmu_dir)
    for r in rs:
        a, tau, T = r["ref"], 1.0 / (2 * math.pi * r["cutoff"]), tables.ERROR_WINDOW
        (ise, iae, itae), (rate_ise, rate_iae, _) = r["ours"]
        assert a * a * tau / 2 < ise < a * a * T, r
        assert a * tau < iae < a * T, r
        assert 0.0 < itae < a * T * T / 2, r
        assert rate_iae > 0.8 * a, r
        # Cauchy-Schwarz: (int |w| dt)^2 <= T int w^2 dt
        assert rate_iae ** 2 <= T * rate_ise * (1 + 1e-9), r


def test_direct_form_lqi_fails_the_large_steps_the_velocity_form_meets(fmu_dir):
    """The report's claim: the thesis's instability of the large LQI steps comes from the
    direct form of eqs 3.8/3.11. At 2 rad with the 2 Hz pre-filter (thesis: 25.9 %, then
    unstable above) the velocity form meets the criteria and the direct form does not."""
    v = runs.run_step("outer", 2.0, 2, fmu_dir=fmu_dir, mode="global_lqi")
    d = runs.run_step("outer", 2.0, 2, fmu_dir=fmu_dir, mode="global_lqi", controller={"lqi_form": "direct"})
    assert tables.meets_criteria(*v)
    assert d[0] is None or d[0] > tables.MAX_OVERSHOOT


def test_motors_as_labelled_do_not_reproduce_the_outer_steps(fmu_dir):
    """The single-axis argument for the motor swap (docs/MODEL.md), on the full model: with the
    35.3 N m motor on the outer axis the 0.5 rad step overshoots beyond 10 %, against the
    thesis's 1.3 %; with our assignment it meets the criteria."""
    (row,) = [r for r in runs.motor_rows(fmu_dir) if r["ref"] == 0.5]
    assert tables.meets_criteria(*row["ours"])
    assert row["labelled"][0] > tables.MAX_OVERSHOOT


def test_the_quick_report_is_written(fmu_dir, tmp_path):
    """``report thesis --quick`` (one row per table) writes every section it has rows for."""
    out = tmp_path / "quick.md"
    text = report.report(out, fmu_dir=fmu_dir, quick=True)
    assert out.read_text() == text
    for heading in ("Table 3.5", "Table 3.10", "Table 3.11", "Table 3.14"):
        assert heading in text, heading
    assert "- Table 3.14, 'global LQI lower on every integral than local LQI': thesis outer position" in text
