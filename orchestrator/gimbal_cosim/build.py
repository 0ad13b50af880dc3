"""Temporary re-export: the build is gimbal_build.discovery (remove once cli.py imports it)."""
from gimbal_build.discovery import build_all  # noqa: F401

from . import REPO_ROOT


def add_parser(subparsers):
    """``gimbal-cosim build`` for a cli.py that still asks this module for its parser."""
    p = subparsers.add_parser("build", help="build the FMUs into fmus/ from the current sources")
    p.add_argument("--dest", default=str(REPO_ROOT / "fmus"), help="output directory")
    p.add_argument("names", nargs="*", help="FMU names (default: all)")
    p.set_defaults(func=lambda a: print(*build_all(a.dest, a.names or None), sep="\n"))
