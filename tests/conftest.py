"""Shared fixtures: the project's FMUs, built once per test session into a
temporary directory from the current sources (no test writes into the tree)."""
import pytest

from gimbal_cosim.build import build_all


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmus")
    build_all(d)
    return d
