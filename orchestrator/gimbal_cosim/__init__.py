"""gimbal-cosim: the master side (FMU build, simulation runs, command line)."""
from pathlib import Path

#: Repository root (the project is installed editable from it).
REPO_ROOT = Path(__file__).resolve().parents[2]
