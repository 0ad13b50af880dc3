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
    outcome = run_scenario(path, fmu_dir=fmu_dir)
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
