"""Every scenario under scenarios/ with an ``expect:`` block is a test case:
it runs on the FMUs built for this session and must meet its bounds and
reference tubes (``gimbal-cosim check`` does the same from the shell).

A scenario with a reference trace also reproduces it bit for bit: the same
scenario and seeds give the same bits, so a committed reference is exactly
what ``gimbal-cosim check --update-reference`` writes in a clean clone (its
tube tolerances are for changes of the model, not for run-to-run noise)."""
import numpy as np
import pytest

from gimbal_cosim import REPO_ROOT
from gimbal_cosim.cli import print_table
from gimbal_cosim.results.files import read_results_csv
from gimbal_cosim.runner import scenarios_with_expectations
from gimbal_cosim.runner import run_scenario

SCENARIOS = scenarios_with_expectations(REPO_ROOT / "scenarios")


def test_there_are_scenarios_with_expectations():
    assert len(SCENARIOS) >= 2


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_meets_expectations(path, fmu_dir):
    outcome = _run(path, fmu_dir)
    print_table(path.name, outcome)  # shown by pytest when the case fails
    assert outcome.result.ok, outcome.result.message
    failed = [f"{c.label} = {c.value} not in [{c.min}, {c.max}] {c.detail}" for c in outcome.checks if not c.passed]
    assert not failed, "\n".join(failed)
    assert outcome.checks  # an expect block that judges nothing is a defect
    ref = outcome.system.scenario.reference
    if ref is not None:
        names, want = read_results_csv(ref.file)
        col = {n: i for i, n in enumerate(outcome.names)}
        got = outcome.data[:, [col[n] for n in names]]
        assert got.shape == want.shape, f"{ref.file.name}: {want.shape} rows x columns, the run {got.shape}"
        differ = [n for k, n in enumerate(names) if not np.array_equal(got[:, k], want[:, k])]
        assert not differ, (f"{ref.file.name} is not this run's trace bit for bit in {differ}: "
                            "rerun `gimbal-cosim check --update-reference` if the model changed on purpose")


_NATIVE_RUNS = {}


def _run(path, fmu_dir):
    """The scenario's outcome, run once per session (the expectations test and the twin test share it)."""
    if path not in _NATIVE_RUNS:
        _NATIVE_RUNS[path] = run_scenario(path, fmu_dir=fmu_dir)
    return _NATIVE_RUNS[path]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_the_pythonfmu_blocks_give_the_same_bits(path, fmu_dir, tmp_path):
    """Every scenario on the pythonfmu blocks (systems/pythonfmu.yaml included last) records the
    same bits as on the standard system's native blocks: the C twins are the Python models."""
    twin = tmp_path / f"{path.stem}_pythonfmu.yaml"
    twin.write_text(f"include: [{path}, {REPO_ROOT / 'scenarios/systems/pythonfmu.yaml'}]\n")
    python = run_scenario(twin, fmu_dir=fmu_dir)
    native = _run(path, fmu_dir)
    assert python.result.ok, python.result.message
    used = {i.name: i.fmu.name for i in python.system.scenario.instances.values()}
    assert {used[n] for n in ("environment", "actuators", "plant")} == \
        {"Environment.fmu", "Actuators.fmu", "GimbalPlant.fmu"}
    assert python.names == native.names
    differ = [n for k, n in enumerate(native.names) if not np.array_equal(python.data[:, k], native.data[:, k],
                                                                           equal_nan=True)]
    assert not differ, f"the pythonfmu blocks differ from the native ones in {differ}"
    assert [c.value for c in python.checks] == [c.value for c in native.checks]
