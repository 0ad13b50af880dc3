"""gimbal-cosim: an FMI 2.0 co-simulation master and the scenarios of a
stabilised two-axis camera gimbal.

Packages by role (docs/ARCHITECTURE.md), each importing only those before it:

* :mod:`.master`: the execution, the coupling algorithms, the FMU instances
  in this process or in workers, observers and manipulators;
* :mod:`.results`: derived signals, metrics, reference tubes, results files, plots;
* :mod:`.fmu_info`: what an FMU declares (`gimbal-cosim info`);
* :mod:`.scenario`: scenario files, their checks, the system they resolve to;
* :mod:`.runner`: one scenario run end to end, judged;
* :mod:`.interop`: SSP, libcosim (OSP) and ``fmpy.ssp``;
* :mod:`.sweeps`: sweeps and Monte Carlo runs on Dask;
* :mod:`.thesis`: the thesis studies and their reports;
* :mod:`.cli`: the command line.

The names below are the public API; they are imported when first used, so
``import gimbal_cosim`` stays light (a worker process imports only the master).
"""
from importlib import import_module
from pathlib import Path

#: Repository root (the project is installed editable from it).
REPO_ROOT = Path(__file__).resolve().parents[2]

_PUBLIC = {
    "run_scenario": "runner", "run_system": "runner", "load": "runner", "evaluate": "runner",
    "update_reference": "runner", "Outcome": "runner", "Check": "runner",
    "load_scenario": "scenario", "resolve": "scenario", "System": "scenario", "Scenario": "scenario",
    "ScenarioError": "scenario",
    "Execution": "master", "RunResult": "master", "Observer": "master", "Manipulator": "master",
    "Recorder": "master", "EventPlayer": "master", "Slave": "master", "RemoteSlave": "master",
    "COUPLINGS": "master", "ACTIONS": "master",
}

__all__ = ["REPO_ROOT", *_PUBLIC]


def __getattr__(name):
    if name in _PUBLIC:
        return getattr(import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
