"""A block built as a pythonfmu FMU: :class:`FmuSpec` and :func:`build_fmu`.

Each FMU bundles, as pythonfmu project files, its own model package, the
shared ``gimbal_common`` package and a ``requirements.txt`` naming the
third-party packages it imports, so it runs in any Python environment that has
those (``pythonfmu deploy`` installs them). Every FMU script has a unique module
name, because two pythonfmu FMUs whose scripts share a module name cannot be
loaded in one process. A package's build declaration (``fmu_build.py``), its
byte-code caches and its C twin (``native/``) are left out of the FMU: they are
not needed to run it.

The FMU's Linux binary is a small C library in front of pythonfmu's
(``pythonfmu_front.c``, compiled here with the native FMUs' compiler and
flags): it forwards every FMI call to pythonfmu's library, shipped beside it
as ``binaries/linux64/libpythonfmu-export.so``, and returns fmi2Error from a
call during which the slave reported an error, which pythonfmu 0.7.0 cannot
do (:mod:`gimbal_common.fmu_front`, docs/INTEROP.md). The Windows binary is
pythonfmu's own.
"""
import importlib.util
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

from gimbal_common.errors import BuildError

from . import NATIVE_DIR, SPEC_MODULE

#: The front library's source (module docstring).
FRONT_SOURCE = Path(__file__).resolve().parent / "pythonfmu_front.c"
#: pythonfmu's library in the FMU, beside the front (the name the front loads).
PYTHONFMU_LIBRARY = "libpythonfmu-export.so"


@dataclass(frozen=True, kw_only=True)
class FmuSpec:
    """How one pythonfmu FMU is built: its script, bundled packages and requirements.

    Attributes
    ----------
    name : str
        FMU name: the file is ``<name>.fmu``; ``gimbal-cosim build NAME`` builds it alone.
    script : Path
        The pythonfmu script (the slave class), with a module name unique among the FMUs.
    packages : tuple of Path
        Directories bundled into the FMU's resources (packages and data).
    requirements : tuple of str
        Third-party requirements the bundled code imports (``requirements.txt``).
    order : int
        Place of the block in the build and in docs/BLOCKS.md (ascending).
    notes : str
        Markdown for docs/BLOCKS.md: the block's role, wiring and what a replacement must do.
    """

    name: str
    script: Path
    packages: tuple
    requirements: tuple = ()
    order: int
    notes: str = ""

    def build(self, dest: str | Path) -> Path:
        """Build the FMU into directory ``dest``; returns its path (:func:`build_fmu`)."""
        return build_fmu(self, dest)


def package_dir(name: str) -> Path:
    """The directory of the top-level package ``name``, as Python finds it (not imported).

    Raises
    ------
    BuildError
        When ``name`` is not an importable package.
    """
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise BuildError(f"package {name!r} not found (is the project installed?)")
    return Path(next(iter(spec.submodule_search_locations)))


def build_fmu(spec: FmuSpec, dest: str | Path) -> Path:
    """Build the FMU ``spec`` (an :class:`FmuSpec`) into directory ``dest``.

    Returns
    -------
    Path
        ``dest/<spec.name>.fmu``.

    Raises
    ------
    BuildError
        When a bundled directory is missing or two have the same name.
    """
    from pythonfmu.builder import FmuBuilder

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    names = [Path(p).name for p in spec.packages]
    if len(set(names)) != len(names):
        raise BuildError(f"{spec.name}: two bundled directories share a name: {names}")
    with tempfile.TemporaryDirectory(prefix="gimbal_fmu_") as tmp:
        files = []
        for package in map(Path, spec.packages):
            if not package.is_dir():
                raise BuildError(f"{spec.name}: bundled directory {package} does not exist")
            staged = Path(tmp) / package.name
            shutil.copytree(package, staged, ignore=shutil.ignore_patterns("__pycache__", SPEC_MODULE, NATIVE_DIR))
            files.append(staged)
        req = Path(tmp) / "requirements.txt"
        req.write_text(requirements_text(spec.requirements))
        plain = FmuBuilder.build_FMU(
            spec.script, dest=Path(tmp) / f"{spec.name}.fmu", project_files=[*files, req],
            canGetAndSetFMUstate=True, canSerializeFMUstate=True,
            canHandleVariableCommunicationStepSize=True)
        front = compile_front(Path(tmp) / "front.so")
        target = dest / f"{spec.name}.fmu"
        partial = Path(tmp) / "with_front.fmu"
        put_front(plain, front, partial)
        shutil.move(str(partial), str(target))
        return target


def requirements_text(requirements) -> str:
    """``requirements.txt``: one requirement a line; a comment when there are none."""
    if not requirements:
        return "# none: this FMU imports only the Python standard library (pythonfmu is in resources/)\n"
    return "".join(r + "\n" for r in requirements)


def compile_front(output: str | Path, cc: str | None = None) -> Path:
    """Compile the front library (``pythonfmu_front.c``) into ``output``; returns its path.

    With the native FMUs' compiler and flags
    (:func:`gimbal_build.native_fmu.compile_library`). ``dlopen`` needs no
    ``-ldl``: it is in glibc's libc since 2.34, and any host that loads an
    FMU has it loaded before.

    Raises
    ------
    NativeBuildError
        When there is no C compiler or it fails (the command and its messages).
    """
    from .native_fmu import compile_library

    return compile_library([FRONT_SOURCE], output, cc=cc)


def put_front(fmu: str | Path, front: str | Path, output: str | Path) -> Path:
    """Write ``fmu`` to ``output`` with ``front`` as its Linux binary and pythonfmu's beside it.

    Every other entry is copied as it is (name, bytes, compression).
    """
    with zipfile.ZipFile(fmu) as src:
        md = ElementTree.fromstring(src.read("modelDescription.xml"))
        binary = f"binaries/linux64/{md.find('CoSimulation').get('modelIdentifier')}.so"
        with zipfile.ZipFile(output, "w") as out:
            for info in src.infolist():
                data = src.read(info)
                if info.filename == binary:
                    info.filename = f"binaries/linux64/{PYTHONFMU_LIBRARY}"
                out.writestr(info, data)
            out.write(front, binary)
    return Path(output)
