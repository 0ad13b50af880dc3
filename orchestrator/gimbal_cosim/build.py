"""Build every FMU of the project into ``fmus/`` from the current sources.

Each FMU bundles, as pythonfmu project files, its own model package, the
shared ``gimbal_common`` package and a ``requirements.txt`` naming the
third-party packages it imports, so it runs in any Python environment that has
those (``pythonfmu deploy`` installs them). Every FMU script has a unique module
name, because two pythonfmu FMUs whose scripts share a module name cannot be
loaded in one process.
"""
import argparse
import tempfile
from dataclasses import dataclass
from pathlib import Path

from . import REPO_ROOT


@dataclass(frozen=True)
class FmuSpec:
    """How one FMU is built: its script, bundled packages and requirements."""

    name: str
    script: Path
    packages: tuple
    requirements: tuple


FMUS = (
    FmuSpec("GimbalPlant", REPO_ROOT / "plant_src/fmu_scripts/gimbal_plant_fmu.py",
            (REPO_ROOT / "plant_src/gimbal_plant", REPO_ROOT / "common_src/gimbal_common"),
            ("numpy>=1.26",)),
    FmuSpec("Actuators", REPO_ROOT / "plant_src/fmu_scripts/gimbal_actuators_fmu.py",
            (REPO_ROOT / "plant_src/gimbal_actuators", REPO_ROOT / "common_src/gimbal_common"),
            ()),
    FmuSpec("Environment", REPO_ROOT / "plant_src/fmu_scripts/gimbal_environment_fmu.py",
            (REPO_ROOT / "plant_src/gimbal_environment", REPO_ROOT / "common_src/gimbal_common"),
            ()),
    FmuSpec("Controller", REPO_ROOT / "controller_src/fmu_scripts/gimbal_controller_fmu.py",
            (REPO_ROOT / "controller_src/gimbal_controller", REPO_ROOT / "plant_src/gimbal_actuators",
             REPO_ROOT / "common_src/gimbal_common", REPO_ROOT / "controller_src/gains"),
            ()),
    FmuSpec("Tracker", REPO_ROOT / "tracker_src/fmu_scripts/gimbal_tracker_fmu.py",
            (REPO_ROOT / "tracker_src/gimbal_tracker", REPO_ROOT / "plant_src/gimbal_plant",
             REPO_ROOT / "common_src/gimbal_common"),
            ("numpy>=1.26", "opencv-python-headless>=4.8", "filterpy>=1.4.5", "Pillow>=9")),
)


def build_fmu(spec, dest):
    """Build one FMU into directory ``dest``; returns the FMU path."""
    from pythonfmu.builder import FmuBuilder

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="gimbal_req_") as tmp:
        req = Path(tmp) / "requirements.txt"
        req.write_text("".join(r + "\n" for r in spec.requirements))
        return FmuBuilder.build_FMU(
            spec.script, dest=dest / f"{spec.name}.fmu",
            project_files=[*(p for p in spec.packages if p.exists()), req],
            canGetAndSetFMUstate=True, canSerializeFMUstate=True,
            canHandleVariableCommunicationStepSize=True)


#: Native (C) FMUs: name -> source directory with its ``fmu_spec.py`` (gimbal_cosim.native).
NATIVE_FMUS = {"ControllerC": REPO_ROOT / "controller_src/native"}


def build_all(dest=REPO_ROOT / "fmus", names=None):
    """Build the FMUs named in ``names`` (all when None); returns their paths."""
    paths = [build_fmu(s, dest) for s in FMUS if names is None or s.name in names]
    wanted = [src for name, src in NATIVE_FMUS.items() if names is None or name in names]
    if wanted:
        from .native import build_from_directory

        paths += [build_from_directory(src, dest) for src in wanted]
    return paths


def add_parser(subparsers):
    p = subparsers.add_parser("build", help="build the FMUs into fmus/ from the current sources")
    p.add_argument("--dest", default=str(REPO_ROOT / "fmus"), help="output directory")
    p.add_argument("names", nargs="*", help="FMU names (default: all)")

    def _run(a):
        for f in build_all(a.dest, a.names or None):
            print(f)
    p.set_defaults(func=_run)
