"""The native FMUs' win64 DLLs, as `make win64` builds them into fmus/.

`make win64` (``gimbal-cosim build --win64``) cross-compiles a DLL into each
native FMU in fmus/; `make test` builds fmus/ for this platform alone, and
the tests of the DLLs then skip, saying so. The build's own checks need no
zig and always run: without it, ``--win64`` stops before building anything
and names the package to install; every problem is reported at once. For
every native block that :func:`gimbal_build.discovery.discover` finds:

- its FMU in fmus/ is built from the current sources (its
  modelDescription.xml is what the block's ``describe`` writes now; a stale
  FMU is skipped), carries both binaries/linux64 and binaries/win64, and fmpy
  validates it;
- the DLL, read with pefile, is a PE32+ DLL for AMD64 whose export table
  names every FMI 2.0 co-simulation function undecorated (the list of the
  standard, sections 2.1 and 4.2) and no function but fmi2 ones, and whose
  import table names only DLLs that come with Windows (KERNEL32, the
  Universal C Runtime); a DLL of a compiler's runtime (libgcc_s_seh-1.dll,
  libwinpthread-1.dll, vcruntime140.dll) would keep a Windows tool from
  loading the FMU;
- the FMU Compliance Checker (linux64) passes the two-platform FMU, on its
  XML and in a run;
- where wine is installed, a small Windows host (tests/native/fmi2_host.c,
  cross-compiled by zig) loads the DLL, steps it with random inputs (and
  random step sizes, where the FMU takes them) and gets the outputs that
  fmpy gets from the linux64 library with the same calls, within 1e-9
  relative: not to the bit, as the two libraries' ``exp`` (and the other
  libm functions) are not the same code (docs/NATIVE.md).
"""
import os
import random
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pefile
import pytest
from fmpy import read_model_description, supported_platforms
from fmpy.validation import validate_fmu

from gimbal_build.discovery import REPO_ROOT, build_all, discover
from gimbal_build.native_fmu import CROSS_TARGETS, FMI2_HEADERS, NativeBuildError, NativeSpec, find_zig
from gimbal_common.errors import BuildError
from gimbal_cosim.cli import EXIT_BAD_INPUT, main

from fmi_instance import Instance

HERE = Path(__file__).resolve().parent
FMU_DIR = REPO_ROOT / "fmus"
WIN64 = CROSS_TARGETS["win64"]
NATIVE = [b for b in discover() if isinstance(b, NativeSpec)]

#: The FMI 2.0 functions a co-simulation FMU provides: those of every FMU (FMI 2.0
#: standard, section 2.1) and the co-simulation ones (section 4.2).
FMI2_COMMON = (
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging",
    "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
    "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
    "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString",
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
)
FMI2_COSIMULATION = (
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
)

#: The DLLs a win64 FMU may import: the Windows kernel and the C runtimes that come with
#: Windows (msvcrt, and the Universal C Runtime, ucrtbase and its api-ms-win-crt-* sets).
SYSTEM_DLLS = ("kernel32.dll", "msvcrt.dll", "ucrtbase.dll")
SYSTEM_DLL_PATTERN = re.compile(r"api-ms-win-crt-[a-z]+-l\d+-\d+-\d+\.dll")

#: The header fmpy ships, declaring every FMI 2.0 function as ``FMI2_Export <type> <name>;``.
HEADER_NAMES = set(re.findall(r"FMI2_Export\s+\w+TYPE\s+(fmi2\w+)\s*;",
                              (FMI2_HEADERS / "fmi2Functions.h").read_text()))


def test_the_function_list_is_the_headers():
    """The lists above name FMI 2.0 functions, each once, and none of model exchange."""
    names = FMI2_COMMON + FMI2_COSIMULATION
    assert len(set(names)) == len(names) == 34
    assert set(names) <= HEADER_NAMES
    assert "fmi2SetTime" in HEADER_NAMES - set(names)  # the header has model exchange's too


# ===================================================== the build's checks (no zig needed)
@pytest.fixture
def no_zig(monkeypatch):
    """This process as if ziglang were not installed."""
    monkeypatch.setitem(sys.modules, "ziglang", None)


def test_without_zig_the_win64_build_names_the_package_and_builds_nothing(no_zig, tmp_path, capsys):
    assert main(["build", "--win64", "--dest", str(tmp_path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "needs zig's C compiler, the Python package ziglang" in err
    assert "pip install -e '.[win64]'" in err
    assert list(tmp_path.iterdir()) == []


def test_the_win64_build_reports_every_problem_at_once(no_zig, tmp_path):
    python_block = next(b.name for b in discover() if not isinstance(b, NativeSpec))
    with pytest.raises(BuildError) as err:
        build_all(tmp_path, [python_block, "NoSuchBlock"], cross=("win32", "win64"))
    text = str(err.value)
    assert "no cross-compilation for win32 (the platforms: win64)" in text
    assert "ziglang" in text
    assert f"no native block named {', '.join(sorted([python_block, 'NoSuchBlock']))}" in text
    assert list(tmp_path.iterdir()) == []


def test_a_native_fmu_without_zig_fails_before_compiling(no_zig, tmp_path):
    block = NATIVE[0]
    with pytest.raises(NativeBuildError, match="ziglang"):
        block.build(tmp_path, cross=("win64",))
    assert list(tmp_path.iterdir()) == []


# ===================================================== the DLLs in fmus/
def _win64_fmu(block, tmp_dir):
    """fmus/<block>.fmu, or a skip saying why it has no win64 DLL to check."""
    path = FMU_DIR / f"{block.name}.fmu"
    if not path.is_file():
        pytest.skip(f"{path} is not built: `make win64` builds the native FMUs with their win64 DLLs")
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        built = z.read("modelDescription.xml").decode()
    if f"binaries/{WIN64.platform}/{block.name}{WIN64.extension}" not in names:
        pytest.skip(f"{path} has no win64 binary (`make test` builds for this platform only): "
                    "`make win64` adds them")
    work = tmp_dir / "describe"
    work.mkdir()
    if built != block.describe(work).model_description:
        pytest.skip(f"{path} was built from other sources than the current ones: rerun `make win64`")
    return path


def _dll(path, tmp_dir):
    with zipfile.ZipFile(path) as z:
        name = f"binaries/{WIN64.platform}/{Path(path).stem}{WIN64.extension}"
        out = tmp_dir / Path(name).name
        out.write_bytes(z.read(name))
    return out


@pytest.fixture(params=[b.name for b in NATIVE])
def block(request):
    return next(b for b in NATIVE if b.name == request.param)


def test_the_fmu_has_both_platforms_and_is_valid(block, tmp_path):
    path = _win64_fmu(block, tmp_path)
    assert {"linux64", "win64"} <= set(supported_platforms(str(path)))
    assert validate_fmu(str(path)) == []


def test_the_dll_is_a_pe32plus_amd64_dll_exporting_the_fmi2_functions(block, tmp_path):
    dll = _dll(_win64_fmu(block, tmp_path), tmp_path)
    pe = pefile.PE(str(dll))
    try:
        assert pe.FILE_HEADER.Machine == pefile.MACHINE_TYPE["IMAGE_FILE_MACHINE_AMD64"]
        assert pe.OPTIONAL_HEADER.Magic == pefile.OPTIONAL_HEADER_MAGIC_PE_PLUS
        assert pe.FILE_HEADER.Characteristics & pefile.IMAGE_CHARACTERISTICS["IMAGE_FILE_DLL"]
        assert hasattr(pe, "DIRECTORY_ENTRY_EXPORT"), "the DLL has no export table"
        exports = {s.name.decode() for s in pe.DIRECTORY_ENTRY_EXPORT.symbols if s.name}
        missing = sorted(set(FMI2_COMMON + FMI2_COSIMULATION) - exports)
        assert not missing, f"{dll.name} does not export {', '.join(missing)}"
        assert exports <= HEADER_NAMES, f"exports that are no FMI 2.0 function: {sorted(exports - HEADER_NAMES)}"
        imports = [entry.dll.decode().lower() for entry in getattr(pe, "DIRECTORY_ENTRY_IMPORT", [])]
        foreign = [d for d in imports if d not in SYSTEM_DLLS and not SYSTEM_DLL_PATTERN.fullmatch(d)]
        assert not foreign, f"{dll.name} needs DLLs that Windows does not ship: {foreign}"
        assert "kernel32.dll" in imports  # the table was read
    finally:
        pe.close()


def test_the_compliance_checker_passes_the_two_platform_fmu(block, tmp_path):
    from test_fmucheck import _skip_reason, assert_clean, check

    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    path = _win64_fmu(block, tmp_path)
    assert_clean(*check(path, "-k", "xml", tmp_dir=tmp_path))
    assert_clean(*check(path, "-k", "cs", "-h", 1e-3, "-s", 0.1, "-n", 0, "-o", tmp_path / "out.csv",
                        tmp_dir=tmp_path))


# ===================================================== the DLL run under wine
def _wine():
    given = os.environ.get("WINE")
    if given:
        return given
    # Debian's wine64 package installs the loader off the PATH.
    return shutil.which("wine64") or shutil.which("wine") or next(
        (p for p in ("/usr/lib/wine/wine64",) if os.access(p, os.X_OK)), None)


@pytest.fixture(scope="module")
def wine_host(tmp_path_factory):
    """(run, host.exe): a command runner under wine with its own prefix, and the compiled host."""
    wine = _wine()
    if wine is None:
        pytest.skip("wine is not installed (e.g. `apt-get install wine64`; WINE names another loader): "
                    "the DLLs are checked but not run")
    try:
        zig = find_zig()
    except NativeBuildError as exc:
        pytest.skip(f"the host program is cross-compiled by zig: {exc}")
    d = tmp_path_factory.mktemp("wine")
    exe = d / "fmi2_host.exe"
    subprocess.run([*zig, "-target", WIN64.triple, "-O2", "-std=c11", "-Wall", "-Wextra", "-I", str(FMI2_HEADERS),
                    str(HERE / "native" / "fmi2_host.c"), "-o", str(exe)],
                   check=True, cwd=d, capture_output=True, timeout=600)
    env = {**os.environ, "WINEPREFIX": str(d / "prefix"), "WINEDEBUG": "-all"}

    def run(args, stdin):
        return subprocess.run([wine, str(exe), *map(str, args)], input=stdin, capture_output=True, text=True,
                              env=env, timeout=300)

    yield run
    server = shutil.which("wineserver", path=f"{Path(wine).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    if server:
        subprocess.run([server, "-k"], env=env, capture_output=True, timeout=60)


def _steps(md, n, seed):
    """``n`` steps from time 0 with random inputs in [-0.5, 0.5]: ``(inputs, [(t, h, u)])``.

    The step is the default experiment's (1 ms without one); an FMU that handles
    variable steps gets random ones, 0.1 to 5 ms in whole microseconds, so that the
    step's functions (``exp`` of a pole) see many arguments.
    """
    h_us = round(float(md.defaultExperiment.stepSize) * 1e6) if md.defaultExperiment and \
        md.defaultExperiment.stepSize else 1000
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    rng = random.Random(seed)
    steps, t_us = [], 0
    for _ in range(n):
        step_us = rng.randint(100, 5000) if md.coSimulation.canHandleVariableCommunicationStepSize else h_us
        steps.append((t_us * 1e-6, step_us * 1e-6, [rng.uniform(-0.5, 0.5) for _ in inputs]))
        t_us += step_us
    return inputs, steps


def _fmpy_run(path, inputs, steps, outputs):
    """The linux64 library's outputs after each step, through fmpy, as the host runs the DLL."""
    rows = []
    with Instance(path, name="linux64") as fmu:
        fmu.initialize()
        for t, h, u in steps:
            fmu.step(t, h, dict(zip((v.name for v in inputs), u)))
            rows.append(fmu.get([v.name for v in outputs]))
    return rows


def test_the_dll_runs_under_wine_as_the_linux_library_runs(block, tmp_path, request):
    path = _win64_fmu(block, tmp_path)
    wine_host = request.getfixturevalue("wine_host")  # compiles the host: only once there is a DLL to run
    dll = _dll(path, tmp_path)
    md = read_model_description(str(path))
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    assert outputs
    inputs, steps = _steps(md, 500, seed=14)
    stdin = "".join(" ".join(x.hex() for x in (t, h, *u)) + "\n" for t, h, u in steps)
    proc = wine_host([dll, md.guid, ",".join(str(v.valueReference) for v in inputs),
                      ",".join(str(v.valueReference) for v in outputs)], stdin)
    assert proc.returncode == 0, proc.stderr
    got = [[float.fromhex(x) for x in line.split()] for line in proc.stdout.splitlines()]
    want = _fmpy_run(path, inputs, steps, outputs)
    assert len(got) == len(want) == len(steps)
    assert any(any(y != 0.0 for y in row) for row in want)  # the run exercises the outputs
    got, want = np.array(got), np.array(want)
    # Not to the bit: the DLL's libm (zig's compiler-rt, musl's exp) and glibc's differ in the
    # last bit for some arguments, and the block's state carries such a difference on.
    err = np.abs(got - want) / (1e-12 + 1e-9 * np.abs(want))
    worst = np.unravel_index(err.argmax(), err.shape)
    assert err.max() <= 1.0, f"largest scaled error {err.max()} at step {worst[0]}, {outputs[worst[1]].name}"
