"""Temporary re-export: docs/BLOCKS.md is gimbal_build.blocks_md (remove once cli.py imports it)."""
from gimbal_build.blocks_md import markdown, report  # noqa: F401
