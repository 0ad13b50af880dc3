"""Temporary re-export: the build is gimbal_build.discovery (remove once cli.py imports it)."""
from gimbal_build.discovery import build_all  # noqa: F401
