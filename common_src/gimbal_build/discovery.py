"""The blocks of the project, found by their build declarations, and :func:`build_all`.

A block is a folder of a source root (``<name>_src/`` at the repository's top),
or the ``native/`` folder of one, that holds a ``fmu_build.py`` whose
module-level ``BUILD`` is a
:class:`~gimbal_build.python_fmu.FmuSpec` or a
:class:`~gimbal_build.native_fmu.NativeSpec`. The declarations are loaded from
their files (not imported by package name), so a folder that is not a Python
package (controller_src/native) declares itself the same way.
"""
import importlib.util
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Protocol

from gimbal_common.errors import BuildError

from . import NATIVE_DIR, SPEC_MODULE
from .native_fmu import NativeBuildError, NativeSpec, cross_targets, find_zig

#: The repository the sources are in (the project is installed editable from it).
REPO_ROOT = Path(__file__).resolve().parents[2]


class BlockBuild(Protocol):
    """What :func:`discover` returns for each block (FmuSpec and NativeSpec are such)."""

    name: str
    order: int
    notes: str

    def build(self, dest: Path) -> Path:
        """Build the block's FMU into directory ``dest``; returns the FMU path."""


def source_roots(repo: Path = REPO_ROOT) -> list[Path]:
    """The source roots of ``repo``: its top-level ``*_src`` directories, sorted."""
    return sorted(p for p in Path(repo).glob("*_src") if p.is_dir())


def _load(path):
    """The ``BUILD`` of the declaration file ``path``."""
    name = "_gimbal_build_" + "_".join(path.parent.relative_to(path.parents[2]).parts)
    loader = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(module)
    build = getattr(module, "BUILD", None)
    if build is None or not all(hasattr(build, a) for a in ("name", "order", "notes", "build")):
        raise BuildError(f"{path}: no BUILD (an FmuSpec or NativeSpec)")
    return build


def discover(roots: list[Path] | None = None) -> list[BlockBuild]:
    """Every block declared in ``roots`` (default :func:`source_roots`), in build order.

    Returns
    -------
    list of BlockBuild
        Sorted by ``order``, then name.

    Raises
    ------
    BuildError
        When a declaration has no ``BUILD`` or two blocks share a name.
    """
    builds = [_load(path) for root in (source_roots() if roots is None else roots)
              for pattern in (f"*/{SPEC_MODULE}", f"*/{NATIVE_DIR}/{SPEC_MODULE}")
              for path in sorted(Path(root).glob(pattern))]
    names = [b.name for b in builds]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise BuildError(f"more than one block is named {', '.join(twice)}")
    return sorted(builds, key=lambda b: (b.order, b.name))


def find(name: str, roots: list[Path] | None = None) -> BlockBuild:
    """The discovered block named ``name``.

    Raises
    ------
    BuildError
        When no block has that name (the message lists the blocks).
    """
    blocks = discover(roots)
    for block in blocks:
        if block.name == name:
            return block
    raise BuildError(f"no block named {name} (the blocks: {', '.join(b.name for b in blocks)})")


def build_all(dest: str | Path, names: list[str] | None = None, cross: Sequence[str] = ()) -> list[Path]:
    """Build the discovered blocks named in ``names`` (all when None) into ``dest``.

    Parameters
    ----------
    dest : str or Path
    names : list of str, optional
    cross : sequence of str
        Platforms to cross-compile the native blocks for besides the host
        (:data:`~gimbal_build.native_fmu.CROSS_TARGETS` keys, e.g. ``("win64",)``).
        Given, only the native blocks are built: a pythonfmu FMU is built for
        the host alone, and naming one is an error.

    Returns
    -------
    list of Path
        The FMUs, in build order.

    Raises
    ------
    BuildError
        Before building anything, with every problem: each name in ``names``
        that is no block (with ``cross``, no native block), an unknown
        platform, a missing zig.
    """
    blocks = discover()
    problems = []
    if cross:
        blocks = [b for b in blocks if isinstance(b, NativeSpec)]
        for check in (partial(cross_targets, cross), find_zig):
            try:
                check()
            except NativeBuildError as exc:
                problems.append(str(exc))
    if names is not None:
        kind = "native block" if cross else "block"
        unknown = sorted(set(names) - {b.name for b in blocks})
        if unknown:
            problems.append(f"no {kind} named {', '.join(unknown)} "
                            f"(the {kind}s: {', '.join(b.name for b in blocks)})")
        blocks = [b for b in blocks if b.name in names]
    if problems:
        raise BuildError("\n".join(problems))
    return [b.build(Path(dest), cross=cross) if cross else b.build(Path(dest)) for b in blocks]
