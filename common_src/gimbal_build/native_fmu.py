"""Native (C) FMU 2.0 co-simulation slaves: model description, compilation, packaging.

A native FMU stands in for a block exported by another tool (Simulink Coder,
a Modelica tool): a shared library compiled from C against the FMI 2.0
headers that fmpy ships, and a ``modelDescription.xml``, zipped as
``binaries/<platform>/<modelIdentifier>.so`` next to the description and the
C sources (``sources/``, listed in ``<SourceFiles>`` so that
``fmpy compile`` can rebuild it). No pythonfmu and no Python in the FMU.

The system C compiler is ``cc`` (or ``$CC``), called as

    cc -shared -O2 -ffp-contract=off -std=c11 -Wall -Wextra -fPIC -fvisibility=hidden
       -I <fmpy c-code> -I <generated headers> [-D...] SOURCES -o ID.so -lm

``-ffp-contract=off`` forbids fused multiply-adds, so every product and sum
is rounded as in Python (the native controller must equal the Python model
to the last bit, docs/NATIVE.md). A missing compiler or a failed command
raises :class:`NativeBuildError` naming the compiler, the command and its
output.

An FMU can carry binaries for further platforms (``cross``, the keys of
:data:`CROSS_TARGETS`: ``win64``), cross-compiled with zig's C compiler (the
``ziglang`` package, the ``win64`` extra) with the same flags:

    python -m ziglang cc -target x86_64-windows-gnu -shared -O2 -ffp-contract=off
       -std=c11 -Wall -Wextra -fvisibility=hidden -I ... SOURCES -o ID.dll

The FMI headers declare every function ``__declspec(dllexport)`` on Windows,
so the DLL exports exactly the fmi2 functions, undecorated; mingw-w64's C
runtime is linked in and the DLL imports only KERNEL32 and the Universal C
Runtime (``api-ms-win-crt-*``). zig keeps what it compiles (its C runtime,
the first time: about two minutes) in its global cache, ``~/.cache/zig`` or
``$ZIG_GLOBAL_CACHE_DIR``.

:func:`build_native_fmu` builds one FMU from a :class:`NativeFmu`. A native
block declares itself with a :class:`NativeSpec` (``BUILD`` in its
``fmu_build.py``), whose ``describe(work_dir)`` writes the generated files and
returns the :class:`NativeFmu`; that is how ``gimbal-cosim build`` builds
``ControllerC.fmu`` (controller_src/native/).
"""
import hashlib
import importlib.util
import logging
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, tostring

import fmpy

from gimbal_common.enumerations import Enumeration, type_definitions
from gimbal_common.errors import BuildError

log = logging.getLogger("gimbal_build")

#: The FMI 2.0 headers (fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h).
FMI2_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"

#: The flags every native FMU is compiled with, for every platform (module docstring).
CFLAGS = ("-shared", "-O2", "-ffp-contract=off", "-std=c11", "-Wall", "-Wextra")
#: The host build's further flags: position-independent code for an ELF or Mach-O library.
HOST_CFLAGS = ("-fPIC",)

#: Added for an FMU's library: only the fmi2 functions (``FMI2_Export`` in fmi2Functions.h)
#: are exported, so two native FMUs in one process never bind to each other's symbols.
FMU_CFLAGS = ("-fvisibility=hidden",)

_PLATFORMS = ("linux64", "darwin64")


class NativeBuildError(BuildError):
    """A native FMU could not be built; the message names the compiler and the command."""


@dataclass(frozen=True)
class CrossTarget:
    """A platform the native FMUs are cross-compiled for with zig's C compiler.

    Attributes
    ----------
    platform : str
        The FMI 2.0 platform, the folder under ``binaries/``.
    triple : str
        zig's ``-target``.
    extension : str
        The shared library's file extension.
    """

    platform: str
    triple: str
    extension: str


#: The platforms a native FMU can carry besides the host's, by FMI 2.0 platform name.
CROSS_TARGETS = {"win64": CrossTarget("win64", "x86_64-windows-gnu", ".dll")}


@dataclass(frozen=True)
class Variable:
    """One ScalarVariable of a model description, spelt as FMI 2.0 spells it.

    ``start`` is None for no start attribute (an Enumeration's is its item's
    value); ``unit`` None or "1" for none. ``declaredType`` is the
    :class:`~gimbal_common.enumerations.Enumeration` of an ``Enumeration``
    variable (written into ``<TypeDefinitions>``), None otherwise. ``min`` and
    ``max`` (None for none) are a Real's or an Integer's declared range.
    """

    name: str
    valueReference: int
    type: str            # Real, Integer, Boolean, String, Enumeration
    causality: str
    variability: str
    start: object = None
    unit: str = None
    description: str = ""
    initial: str = None
    declaredType: Enumeration = None
    min: float = None
    max: float = None

    def __post_init__(self):
        if (self.type == "Enumeration") != (self.declaredType is not None):
            raise ValueError(f"{self.name}: an Enumeration variable, and only one, has a declaredType")


@dataclass(frozen=True)
class NativeFmu:
    """Everything needed to build one native FMU.

    Attributes
    ----------
    model_identifier : str
        Name of the shared library and of the FMU file.
    model_description : str
        The complete ``modelDescription.xml`` text.
    sources : tuple of Path
        C files to compile.
    headers : tuple of Path
        Further files shipped in ``sources/`` (e.g. generated headers); their
        directories are on the include path.
    defines : tuple of str
        Preprocessor definitions, ``NAME`` or ``NAME=VALUE``.
    """

    model_identifier: str
    model_description: str
    sources: tuple
    headers: tuple = ()
    defines: tuple = ()


def stable_guid(*texts: str) -> str:
    """A GUID that changes exactly when one of ``texts`` changes (uuid5 of their hash)."""
    digest = hashlib.sha256("\0".join(texts).encode()).hexdigest()
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "gimbal-cosim:" + digest)) + "}"


def _text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def model_description(model_name: str, model_identifier: str, guid: str, description: str,
                      variables, unit_bases: dict, cosimulation: dict | None = None, source_files=(),
                      log_categories=(), author: str = "gimbal-cosim",
                      default_experiment: dict | None = None) -> str:
    """The ``modelDescription.xml`` text of a co-simulation FMU.

    Parameters
    ----------
    model_name, model_identifier, guid, description : str
        The ``fmiModelDescription`` attributes and the ``CoSimulation`` model identifier.
    variables : sequence of Variable
        In the order of ``<ModelVariables>``; every output is listed in
        ``<ModelStructure><Outputs>``; the Enumerations they declare are
        written as ``<TypeDefinitions>``.
    unit_bases : dict
        ``{unit: {SI base unit: exponent}}``; the units the variables use are
        written as ``<UnitDefinitions>``.
    cosimulation : dict, optional
        ``<CoSimulation>`` capability attributes (booleans or numbers).
    source_files : sequence of str
        C files listed in ``<SourceFiles>`` (shipped in ``sources/``).
    log_categories : sequence of (name, description)
    author : str
    default_experiment : dict, optional
        ``<DefaultExperiment>`` attributes (``startTime``, ``stopTime``,
        ``tolerance``, ``stepSize``; numbers), e.g. ``{"stepSize": 0.001}``.

    Returns
    -------
    str
        The XML text, UTF-8 declaration first.
    """
    root = Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model_name, "guid": guid, "description": description,
        "author": author, "generationTool": "gimbal-cosim native (C)", "variableNamingConvention": "flat"})
    cs = SubElement(root, "CoSimulation", {"modelIdentifier": model_identifier,
                                           **{k: _text(v) for k, v in (cosimulation or {}).items()}})
    if source_files:
        files = SubElement(cs, "SourceFiles")
        for name in source_files:
            SubElement(files, "File", name=name)
    units = sorted({v.unit for v in variables if v.unit and v.unit != "1"})
    if units:
        defs = SubElement(root, "UnitDefinitions")
        for unit in units:
            u = SubElement(defs, "Unit", name=unit)
            SubElement(u, "BaseUnit", {k: str(e) for k, e in unit_bases[unit].items()})
    types = type_definitions(v.declaredType for v in variables if v.declaredType is not None)
    if types is not None:
        root.append(types)
    if log_categories:
        cats = SubElement(root, "LogCategories")
        for name, text in log_categories:
            SubElement(cats, "Category", name=name, description=text)
    if default_experiment:
        SubElement(root, "DefaultExperiment", {k: _text(float(v)) for k, v in default_experiment.items()})
    mvs = SubElement(root, "ModelVariables")
    outputs = []
    for index, v in enumerate(variables, start=1):
        attrs = {"name": v.name, "valueReference": str(v.valueReference), "causality": v.causality,
                 "variability": v.variability}
        if v.description:
            attrs["description"] = v.description
        if v.initial:
            attrs["initial"] = v.initial
        sv = SubElement(mvs, "ScalarVariable", attrs)
        typed = {}
        if v.start is not None:
            typed["start"] = _text(float(v.start) if v.type == "Real" else v.start)
        if v.unit and v.unit != "1":
            typed["unit"] = v.unit
        for bound in ("min", "max"):
            value = getattr(v, bound)
            if value is not None:
                typed[bound] = repr(float(value)) if v.type == "Real" else str(int(value))
        if v.declaredType is not None:
            typed = {"declaredType": v.declaredType.name, **typed}
        SubElement(sv, v.type, typed)
        if v.causality == "output":
            outputs.append(index)
    structure = SubElement(root, "ModelStructure")
    if outputs:
        outs = SubElement(structure, "Outputs")
        for index in outputs:
            SubElement(outs, "Unknown", index=str(index))
    indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="unicode") + "\n"


def find_compiler(cc: str | None = None) -> list[str]:
    """The C compiler command as a list (``cc``, ``$CC`` or the ``cc`` on the PATH)."""
    command = shlex.split(cc or os.environ.get("CC") or "cc")
    if not command:
        raise NativeBuildError("no C compiler: $CC is empty")
    path = shutil.which(command[0])
    if path is None:
        raise NativeBuildError(
            f"C compiler {command[0]!r} not found (needed to build the native FMUs; install a C "
            "compiler, e.g. `apt-get install gcc`, or set CC)")
    return [path, *command[1:]]


def find_zig() -> list[str]:
    """zig's C compiler as a command list (``python -m ziglang cc``, the ``win64`` extra)."""
    if importlib.util.find_spec("ziglang") is None:
        raise NativeBuildError(
            "cross-compiling the native FMUs needs zig's C compiler, the Python package ziglang, "
            "which is not installed: `pip install -e '.[win64]'` (`make win64` installs it)")
    return [sys.executable, "-m", "ziglang", "cc"]


def cross_targets(platforms: Sequence[str]) -> list[CrossTarget]:
    """The :data:`CROSS_TARGETS` named in ``platforms``; all unknown names are reported at once."""
    unknown = sorted(set(platforms) - set(CROSS_TARGETS))
    if unknown:
        raise NativeBuildError(f"no cross-compilation for {', '.join(unknown)} "
                               f"(the platforms: {', '.join(CROSS_TARGETS)})")
    return [CROSS_TARGETS[p] for p in platforms]


def compile_library(sources, output: str | Path, include_dirs=(), defines=(), cc: str | None = None,
                    flags=(), target: CrossTarget | None = None) -> Path:
    """Compile ``sources`` into the shared library ``output`` (:data:`CFLAGS`, then ``flags``);
    returns its path.

    ``target`` None compiles for the host with ``cc`` (:func:`find_compiler`,
    adding :data:`HOST_CFLAGS`); a :class:`CrossTarget` cross-compiles with
    zig (:func:`find_zig`), ``cc`` unused. The command runs in ``output``'s
    directory, where zig also writes the DLL's import library and debug
    database.
    """
    if target is None:
        compiler, platform_flags, libs = find_compiler(cc), HOST_CFLAGS, ("-lm",)
    else:
        compiler, platform_flags, libs = [*find_zig(), "-target", target.triple], (), ()
    command = [*compiler, *CFLAGS, *platform_flags, *flags, "-I", str(FMI2_HEADERS),
               *(f"-I{Path(d).resolve()}" for d in include_dirs), *(f"-D{d}" for d in defines),
               *(str(Path(s).resolve()) for s in sources), "-o", str(Path(output).resolve()), *libs]
    try:
        proc = subprocess.run(command, capture_output=True, text=True, check=False,
                              cwd=Path(output).resolve().parent)
    except OSError as exc:
        raise NativeBuildError(f"cannot run the C compiler {command[0]}: {exc}\n  command: "
                               f"{shlex.join(command)}") from exc
    if proc.returncode != 0:
        raise NativeBuildError(f"the C compiler failed (exit status {proc.returncode})\n  command: "
                               f"{shlex.join(command)}\n{proc.stderr.strip()}")
    if proc.stderr.strip():
        log.warning("%s: compiler messages:\n%s", Path(output).name, proc.stderr.strip())
    return Path(output)


def build_native_fmu(fmu: NativeFmu, dest: str | Path, cc: str | None = None,
                     cross: Sequence[str] = ()) -> Path:
    """Compile and package ``fmu`` (a :class:`NativeFmu`) into directory ``dest``.

    Parameters
    ----------
    fmu : NativeFmu
    dest : str or Path
    cc : str, optional
        The host's C compiler command (default ``$CC``, else ``cc``).
    cross : sequence of str
        Further platforms whose binaries the FMU carries (:data:`CROSS_TARGETS`
        keys, e.g. ``("win64",)``), compiled from the same sources.

    Returns
    -------
    Path
        ``dest/<model_identifier>.fmu``, written only once complete.

    Raises
    ------
    NativeBuildError
        On an unknown platform or a missing zig, before anything is compiled;
        when a compiler fails.
    """
    if fmpy.platform not in _PLATFORMS:
        raise NativeBuildError(f"native FMUs are built for {', '.join(_PLATFORMS)} only, "
                               f"not {fmpy.platform}")
    targets = cross_targets(cross)
    if targets:
        find_zig()
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / f"{fmu.model_identifier}.fmu"
    include_dirs = sorted({str(Path(h).resolve().parent) for h in fmu.headers})
    with tempfile.TemporaryDirectory(prefix="gimbal_native_") as tmp:
        libs = {}
        for platform, extension, cross_target in ((fmpy.platform, fmpy.sharedLibraryExtension, None),
                                                  *((t.platform, t.extension, t) for t in targets)):
            out_dir = Path(tmp) / platform
            out_dir.mkdir()
            lib = out_dir / f"{fmu.model_identifier}{extension}"
            libs[platform] = compile_library(fmu.sources, lib, include_dirs, fmu.defines, cc, FMU_CFLAGS,
                                             cross_target)
        partial = Path(tmp) / target.name
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", fmu.model_description)
            for platform, lib in libs.items():
                z.write(lib, f"binaries/{platform}/{lib.name}")
            for path in (*fmu.sources, *fmu.headers):
                z.write(path, f"sources/{Path(path).name}")
        shutil.move(str(partial), str(target))
    return target


@dataclass(frozen=True, kw_only=True)
class NativeSpec:
    """How one native (C) block is built: the ``BUILD`` of its ``fmu_build.py``.

    Attributes
    ----------
    name : str
        FMU name, equal to the model identifier: the file is ``<name>.fmu``.
    describe : callable
        ``describe(work_dir) -> NativeFmu``; may write generated files (headers)
        into ``work_dir``, a temporary directory that lives for the build.
    order : int
        Place of the block in the build and in docs/BLOCKS.md (ascending).
    notes : str
        Markdown for docs/BLOCKS.md: the block's role, wiring and what a replacement must do.
    block : object, optional
        The :class:`gimbal_build.native_block.NativeBlock` the spec was made from (its
        tables and C names, for the tests of its physics module), None otherwise.
    """

    name: str
    describe: Callable[[Path], NativeFmu]
    order: int
    notes: str = ""
    block: object = None

    def build(self, dest: str | Path, cc: str | None = None, cross: Sequence[str] = ()) -> Path:
        """Generate, compile and package the FMU into directory ``dest``; returns its path.

        ``cc`` and ``cross`` (further platforms, e.g. ``("win64",)``) are
        :func:`build_native_fmu`'s.

        Raises
        ------
        NativeBuildError
            When the description names another model identifier, or compilation fails.
        """
        with tempfile.TemporaryDirectory(prefix="gimbal_native_gen_") as work:
            fmu = self.describe(Path(work))
            if fmu.model_identifier != self.name:
                raise NativeBuildError(f"{self.name}: describe() returned the model identifier "
                                       f"{fmu.model_identifier!r}")
            return build_native_fmu(fmu, dest, cc, cross)
