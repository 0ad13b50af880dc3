"""Our pythonfmu FMUs as any FMI host sees them: statuses, default experiment, requirements, exit.

* A failure the slave reports makes the FMI call return fmi2Error through
  the FMU's front library (gimbal_build.python_fmu, gimbal_common.fmu_front);
  the same FMU with pythonfmu's own library as its binary answers fmi2OK and
  fmi2Discard, as pythonfmu 0.7.0 does.
* Every pythonfmu FMU declares a ``<DefaultExperiment>``, and ``fmpy
  simulate`` with no options steps at its step size.
* Each FMU's ``resources/requirements.txt`` names every third-party
  distribution its code imports (directly, or through one that it names).
* Consecutive ``fmpy simulate`` processes of each FMU all exit with status
  0 (the FMU Compliance Checker's runs are in tests/test_fmucheck.py).

``fmpy simulate`` with a bad parameter is in tests/test_fmus.py.
"""
import csv
import importlib.metadata
import json
import subprocess
import sys
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import fmi2True
from packaging.requirements import Requirement

from fmi_instance import Instance
from gimbal_cosim.master.slave import Slave, SlaveError

FMPY = str(Path(sys.executable).with_name("fmpy"))  # the venv's command line
PYTHON_FMUS = ("GimbalPlant", "Actuators", "Environment", "Controller", "Tracker")

#: (start time, stop time, step size) in s: the 1 kHz blocks at 1 ms, the tracker at its
#: camera's 50 Hz (one frame a step), each over 1 s.
EXPERIMENTS = {"GimbalPlant": (0.0, 1.0, 1e-3), "Actuators": (0.0, 1.0, 1e-3), "Environment": (0.0, 1.0, 1e-3),
               "Controller": (0.0, 1.0, 1e-3), "Tracker": (0.0, 1.0, 1 / 50)}

OK, DISCARD, ERROR = 0, 2, 3


def _raw_status(inst, function, *args):
    """The status an FMI function returns (fmpy's wrapper raises above fmi2Warning)."""
    return inst.fmu._functions[function](inst.fmu.component, *args)


def _initialise(inst):
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    return _raw_status(inst, "fmi2ExitInitializationMode")


def _without_front(fmu, dest):
    """``fmu`` with pythonfmu's library back as its Linux binary, written to ``dest``."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w") as out:
        ident = read_model_description(str(fmu)).coSimulation.modelIdentifier
        for info in src.infolist():
            if info.filename == f"binaries/linux64/{ident}.so":
                continue
            data = src.read(info)
            if info.filename == "binaries/linux64/libpythonfmu-export.so":
                info.filename = f"binaries/linux64/{ident}.so"
            out.writestr(info, data)
    return dest


def test_a_reported_failure_is_fmi2Error_and_reset_recovers(fmu_dir):
    """A bad parameter: exitInitializationMode returns fmi2Error with the parameter named in
    the log; every doStep after it returns fmi2Error too; fmi2Reset (allowed after an error)
    and good parameters give a working instance."""
    with Instance(fmu_dir / "Actuators.fmu", "bad") as inst:
        inst.set({"R_outer": -0.5})
        assert _initialise(inst) == ERROR
        assert any("invalid parameter R_outer" in m for m in inst.errors), inst.messages
        assert _raw_status(inst, "fmi2DoStep", 0.0, 1e-3, fmi2True) == ERROR
        assert any(m.startswith("doStep refused") for m in inst.errors)
        assert _raw_status(inst, "fmi2Reset") == OK
        inst.messages.clear()
        assert _initialise(inst) == OK and inst.errors == []
        assert _raw_status(inst, "fmi2DoStep", 0.0, 1e-3, fmi2True) == OK
        inst._initialized = True


def test_without_the_front_pythonfmu_answers_ok_and_discard(fmu_dir, tmp_path):
    """The same FMU with pythonfmu's own library as its binary: the failure is only a log
    message (exitInitializationMode fmi2OK) and a refused step is fmi2Discard: what the
    front library changes. Our master fails the initialisation on the message alone, with
    the same words as on the status."""
    plain = _without_front(fmu_dir / "Actuators.fmu", tmp_path / "Actuators.fmu")
    with Instance(plain, "plain") as inst:
        inst.set({"R_outer": -0.5})
        assert _initialise(inst) == OK
        assert any("invalid parameter R_outer" in m for m in inst.errors)
        assert _raw_status(inst, "fmi2DoStep", 0.0, 1e-3, fmi2True) == DISCARD
        inst._initialized = True
    for fmu in (plain, fmu_dir / "Actuators.fmu"):
        with Slave(fmu, "act") as s:
            s.set_start_values({"R_outer": -0.5})
            with pytest.raises(SlaveError, match=r"^act: fmi2ExitInitializationMode reported an error at "
                                                 r"t = 0\.000000 s: .*invalid parameter R_outer"):
                s.initialize(0.0, 1.0)


@pytest.mark.parametrize("name", PYTHON_FMUS)
def test_every_python_fmu_declares_its_default_experiment(fmu_dir, name):
    ex = read_model_description(str(fmu_dir / f"{name}.fmu")).defaultExperiment
    assert ex is not None
    got = tuple(float(x) for x in (ex.startTime, ex.stopTime, ex.stepSize))
    assert got == pytest.approx(EXPERIMENTS[name], rel=1e-12, abs=0.0)


def _fmpy_times(fmu, out):
    subprocess.run([FMPY, "simulate", str(fmu), "--output-file", str(out)], check=True, capture_output=True,
                   timeout=300)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    return np.array([float(r[0]) for r in rows[1:]])


@pytest.mark.parametrize("name", ["Tracker", "Environment"])
def test_fmpy_simulate_steps_at_the_default_experiment(fmu_dir, tmp_path, name):
    """No options: the tracker one frame (20 ms) a step, a 1 kHz block 1 ms, from start to stop."""
    start, stop, h = EXPERIMENTS[name]
    times = _fmpy_times(fmu_dir / f"{name}.fmu", tmp_path / "out.csv")
    n = round((stop - start) / h)
    np.testing.assert_allclose(times, start + np.arange(n + 1) * h, rtol=0, atol=1e-12)


# ------------------------------------------------------------- requirements
#: Run in a fresh interpreter: the FMU's slave class from its unpacked resources, through one
#: initialisation and a few steps (the tracker writing a video, the only use of PyAV), then the
#: top-level names in site-packages of the modules it imported, and the bundled packages' files.
_IMPORTS = r"""
import importlib, json, sys, sysconfig
from pathlib import Path
resources, params, h = sys.argv[1], json.loads(sys.argv[2]), float(sys.argv[3])
before = set(sys.modules)
sys.path.insert(0, resources)
name = open(resources + "/slavemodule.txt").read().strip()
module = importlib.import_module(name)
cls = next(c for c in vars(module).values() if isinstance(c, type) and c.__module__ == name)
slave = cls(instance_name="imports", resources=resources)
for key, value in params.items():
    setattr(slave, key, value)
slave.setup_experiment(0.0)
slave.enter_initialization_mode()
slave.exit_initialization_mode()
assert slave.failure is None, slave.failure
for k in range(3):
    assert slave.do_step(k * h, h), slave.failure
slave.terminate()
sites = {Path(sysconfig.get_paths()[k]) for k in ("purelib", "platlib")}
found, bundled = set(), {}
for m in set(sys.modules) - before:
    file = getattr(sys.modules[m], "__file__", None)
    if file is None:
        continue
    file = Path(file)
    if file.is_relative_to(resources):
        bundled[m.split(".")[0]] = str(file)
    for site in sites:
        if file.is_relative_to(site):
            found.add(file.relative_to(site).parts[0].split(".")[0])
print(json.dumps({"site": sorted(found), "bundled": bundled}))
"""


def _distribution(name):
    return name.lower().replace("_", "-")


def _closure(requirements):
    """The distributions ``requirements`` install: themselves and their dependencies (no extras)."""
    seen, todo = set(), [Requirement(r) for r in requirements]
    while todo:
        req = todo.pop()
        dist = _distribution(req.name)
        if dist in seen or (req.marker is not None and not req.marker.evaluate({"extra": ""})):
            continue
        seen.add(dist)
        todo += [Requirement(r) for r in importlib.metadata.requires(dist) or ()]
    return seen


@pytest.mark.parametrize("name", PYTHON_FMUS)
def test_requirements_name_what_the_fmu_imports(fmu_dir, tmp_path, name):
    """Every third-party module the FMU's code imports comes from a distribution that its
    requirements.txt names or that one of those depends on; every named one is imported; the
    bundled packages (gimbal_*, pythonfmu) come from the FMU's resources."""
    with zipfile.ZipFile(fmu_dir / f"{name}.fmu") as z:
        z.extractall(tmp_path / "fmu")
        text = z.read("resources/requirements.txt").decode()
    requirements = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    params = {"video_file": str(tmp_path / "v.mp4"), "width": 64, "height": 48} if name == "Tracker" else {}
    proc = subprocess.run([sys.executable, "-I", "-c", _IMPORTS, str(tmp_path / "fmu" / "resources"),
                           json.dumps(params), str(EXPERIMENTS[name][2])],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    seen = json.loads(proc.stdout)
    imported, bundled = seen["site"], seen["bundled"]
    owners = importlib.metadata.packages_distributions()
    assert all(m in owners for m in imported), imported
    distributions = {_distribution(owners[m][0]) for m in imported}
    assert distributions <= _closure(requirements), (imported, requirements)
    assert {_distribution(Requirement(r).name) for r in requirements} <= distributions, (imported, requirements)
    assert "pythonfmu" in bundled and "gimbal_common" in bundled, bundled


# ------------------------------------------------------------ exit statuses
#: Runs of each FMU per test: the abort at exit this guards against (issue 14) came in 2 to 4
#: of 10 runs of GimbalPlant; tests/test_fmucheck.py runs the checker as often.
EXIT_RUNS = 3


def test_consecutive_fmpy_simulate_processes_all_exit_0(fmu_dir, tmp_path):
    """``fmpy simulate`` of each pythonfmu FMU, EXIT_RUNS processes each, two at a time: every
    one exits with status 0 (no abort in the interpreter's or the libraries' exit)."""
    def run(job):
        name, k = job
        out = tmp_path / f"{name}_{k}.csv"
        proc = subprocess.run([FMPY, "simulate", str(fmu_dir / f"{name}.fmu"), "--stop-time", "0.1",
                               "--output-file", str(out)], capture_output=True, text=True, timeout=300)
        return name, k, proc.returncode, proc.stderr[-2000:], out.is_file()

    jobs = [(name, k) for name in PYTHON_FMUS for k in range(EXIT_RUNS)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(run, jobs))
    failed = [(name, k, status, err) for name, k, status, err, _ in results if status != 0]
    assert failed == []
    assert all(written for *_, written in results)
