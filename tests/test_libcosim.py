"""Our master against libcosim (libcosimpy) on the standard system, 1 s.

The bench scenario (bench/standard_5s.yaml: rough sea, torque command steps
at 0.2 s) shortened to 1 s, run by our master and, from the same FMUs at the
same step sizes, by libcosim (gimbal_cosim.interop.osp). Skipped when libcosimpy is
not installed (it is the optional ``bench`` extra).

Tolerances, as in bench/bench_master.py:

* Our default coupling (Gauss-Seidel) against libcosim (Jacobi): tube on
  plant.eta and plant.eps with a time tolerance of one step (1 ms) and a
  value tolerance equal to the sum of both couplings' own first-order
  coupling errors, each estimated by step halving (Richardson for a first-
  order method: error(h) ~ 2 max|y_h - y_h/2|). Two co-simulations that are
  each within their coupling error of the exact coupled solution can differ
  by that much. Over this first second the estimate is about 1.0e-3 rad
  (eta) and 1.4e-3 rad (eps), and the difference itself is a delay of one
  step (the tube passes with almost no value tolerance); the estimate must
  stay below 2e-3 rad, or the tolerance would hide a real discrepancy.
* Our master with ``coupling: jacobi`` is libcosim's algorithm: the two must
  agree to rounding (measured 4e-14 rad over 5 s; the rest is how the
  doStep arguments t and h are rounded, see gimbal_cosim/interop/libcosim.py).
"""
import numpy as np
import pytest

import crossrun
from crossrun import ours
from gimbal_cosim import REPO_ROOT
from gimbal_cosim.results import tube

pytest.importorskip("libcosimpy", reason="libcosimpy is not installed (optional: pip install -e '.[bench]')")

from gimbal_cosim.interop.libcosim import run_libcosim  # noqa: E402
from gimbal_cosim.interop.osp import write_osp_config  # noqa: E402

SIGNALS = ["plant.eta", "plant.eps"]
STEP = 1_000_000  # ns
MAX_COUPLING_ERROR = 2e-3  # rad, the sanity bound of the estimated tolerance (module docstring)
JACOBI_TOL = 1e-9  # rad


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    d = tmp_path_factory.mktemp("libcosim")
    path = d / "standard_1s.yaml"
    path.write_text(
        f"include: {REPO_ROOT / 'bench' / 'standard_5s.yaml'}\n"
        "stop_time: 1.0\n"
        "events:\n"
        "  - {time: 0.2, instance: actuators, variable: torque_cmd_outer, action: override, value: 60.0}\n"
        "  - {time: 0.2, instance: actuators, variable: torque_cmd_inner, action: override, value: 8.0}\n"
        f"record: {{signals: [{', '.join(SIGNALS)}]}}\n")
    return path


def system(scenario, fmu_dir, step=STEP, coupling=None):
    return crossrun.system(scenario, fmu_dir, step, coupling)


def on_grid(t, y, t_grid):
    return y[np.searchsorted(t, t_grid - 1e-12)]


def test_osp_config_is_valid_and_complete(scenario, fmu_dir, tmp_path):
    s = system(scenario, fmu_dir)
    path = write_osp_config(s, tmp_path)  # validates against libcosim's own schema
    text = path.read_text()
    assert text.count("<VariableConnection>") == len(s.scenario.connections) == 15
    assert 'stepSize="0.001"' in text and "<BaseStepSize>0.001</BaseStepSize>" in text
    assert '<String value="rough" />' in text
    assert (fmu_dir / "GimbalPlant.fmu").resolve().as_uri() in text


def test_libcosim_matches_our_master_within_the_coupling_error(scenario, fmu_dir):
    t, gs = ours(system(scenario, fmu_dir))
    t_lc, lc = run_libcosim(system(scenario, fmu_dir), SIGNALS)
    assert np.array_equal(t, t_lc)
    t2, gs2 = ours(system(scenario, fmu_dir, STEP // 2))
    t_lc2, lc2 = run_libcosim(system(scenario, fmu_dir, STEP // 2), SIGNALS)
    _tj, jac = ours(system(scenario, fmu_dir, coupling="jacobi"))
    for sig in SIGNALS:
        assert gs[sig][0] == lc[sig][0], f"{sig}: initial values differ"
        e_ours = 2 * np.abs(gs[sig] - on_grid(t2, gs2[sig], t)).max()
        e_lc = 2 * np.abs(lc[sig] - on_grid(t_lc2, lc2[sig], t)).max()
        value_tol = e_ours + e_lc
        assert value_tol < MAX_COUPLING_ERROR, f"{sig}: coupling error estimate {value_tol:.2e} rad"
        res = tube.compare(t_lc, lc[sig], t, gs[sig], time_tol=STEP / 1e9, value_tol=value_tol)
        assert res.passed, (f"{sig}: {res.n_violations} samples outside the tube (value tolerance "
                            f"{value_tol:.2e} rad), first at t = {res.first_violation_time} s, "
                            f"max excess {res.max_excess:.2e}")
        dev = np.abs(jac[sig] - lc[sig]).max()
        assert dev < JACOBI_TOL, f"{sig}: our Jacobi differs from libcosim by {dev:.2e} rad"
