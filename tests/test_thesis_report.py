"""`gimbal-cosim report thesis` on a few rows: the thesis's figures beside
ours, and the isolating run doing what the report says it shows."""
from gimbal_cosim import thesis


def test_quick_report_rows_and_the_anti_windup_isolation(fmu_dir, tmp_path):
    inner = thesis.rows(thesis.TABLE_3_5, "inner", fmu_dir, select={0})
    outer = thesis.rows(thesis.TABLE_3_10, "outer", fmu_dir, select={0, 3})
    text = thesis.markdown(inner, outer)
    assert "| 0.5 | 1 | 4.0 | 2.10 |" in text            # thesis Table 3.5, first row
    assert "| 2 | 1 | 16.8 | 2.90 |" in text             # thesis Table 3.10, 2.0 rad at 1 Hz
    small, big = outer
    # the thesis meets the criteria at 0.5 rad outer with the 1 Hz pre-filter, so must we
    assert small["ours"][0] <= thesis.MAX_OVERSHOOT and small["ours"][1] <= thesis.MAX_SETTLING
    # a 2 rad step saturates the motor: without anti-windup the integrators wind up and the
    # overshoot is large (thesis 16.8 %); clamping removes most of it -- the report's claim
    assert big["ours"][0] > 10.0
    assert big["clamp"][0] < 0.5 * big["ours"][0]


def test_lqi_rows_run_with_the_designed_gains(fmu_dir):
    """Table 3.11's first row (global LQI, outer 0.5 rad, 1 Hz): the thesis meets the
    criteria there (0.0 %, 1.3 s), so must ours."""
    (row,) = thesis.lqi_rows(thesis.TABLE_3_11, "global_lqi", fmu_dir, select={0})
    assert row["thesis"] == (0.0, 1.3)
    os_, ts = row["ours"]
    assert os_ <= thesis.MAX_OVERSHOOT and ts <= thesis.MAX_SETTLING
