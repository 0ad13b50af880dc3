"""Every shell command the docs show, run as a user types it, in a throw-away checkout.

The commands of the ``sh`` / ``bash`` / ``shell`` / ``console`` blocks of README.md and
docs/*.md (tests/doc_text.py) run under bash in a copy of the repository whose ``.venv`` is
this environment and whose ``fmus/`` is the session's build (tests/doc_checkout.py), never in
the repository, which must be unchanged afterwards. :data:`COMMANDS` classifies every command,
keyed by the command as the docs print it, so a command added to the docs without a line
there fails, naming its file and line:

* ``run``: as shown. It must exit 0 and do what the docs say it does: the files it writes,
  the output they quote, the figures they quote from it (tests/doc_figures.py).
* ``substitute``: as shown with a placeholder replaced (``SWEEP.yaml``, ``HOST``,
  ``path/to/Other.fmu``, ``<the headers' folders>``) by the real small thing the entry names.
* ``long``: a job of minutes or more (the suite itself, the demo's build, the benches, the
  thesis sweeps): not run; the command given instead shows that its target or subcommand
  exists and parses, and the entry says what else covers it.
* ``server``: a command that stays up (the Dask scheduler and worker): started, waited for,
  used by the next command of its job, then stopped.
* ``needs``: a tool this machine may lack (``cosim``, the FMU Compliance Checker, zig):
  run where it is installed, skipped with the reason where it is not.

Commands that write beside the sources (``check --update-reference``, a sweep's default
output and cache) write into the checkout: the copy's sources come first on ``PYTHONPATH``,
so ``gimbal_cosim.REPO_ROOT`` is the copy. The commands of one ``job`` run one after another
in the table's order (the scheduler before its worker before the sweep that uses them); the
jobs run two at a time, the machine's two cores, and ``check --update-reference``, which
rewrites what ``check`` reads, in a checkout of its own.

The figures README.md quotes from the demo's and the step scenarios' runs are checked on
``check``'s own run of those scenarios (one run of ``track_plane.yaml`` for both), and
docs/SWEEPS.md's Table 3.1 (generated) on the run of the command that computes it.
"""
import csv
import importlib.metadata
import importlib.util
import json
import shutil
import subprocess
import sys
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from doc_checkout import Server, environment, free_port, make_checkout, run, snapshot
from doc_figures import FIGURES, FromCheck, printed
from doc_text import DOCS, REPO, inline_spans, shell_commands
from shared_tools import FMUCHECK, REFERENCE_FMUS


# ------------------------------------------------------------------ the classification
@dataclass(frozen=True)
class Spec:
    """How one documented command is run and what it must show."""

    how: str                                  # run, substitute, long, server, needs
    why: str = ""                             # the reason for anything but `run`
    replace: tuple = ()                       # (text, replacement) pairs; {port} is the job's port
    instead: str = ""                         # long: the command run in its place
    shows: tuple = ()                         # texts its output must contain
    check: object = None                      # check(result, ctx): what it must have done
    job: str = ""                             # commands of one job run in order; default: its own
    prelude: str = ""                         # shell lines run first (state an earlier block set)
    after: str = ""                           # shell lines run after it, to show the state it set
    needs: str = ""                           # a program on PATH, or "python:MODULE"
    cwd: str = ""                             # where it runs, relative to the checkout
    ready: tuple = ()                         # server: (text, count) its output shows once up
    status: int = 0                           # the exit status the docs give it
    quoted: tuple = ()                        # a prose example: (document, the text that shows it)
    checkout: str = ""                        # a checkout of its own, named so (default: the shared one)


def run_(check=None, **kw):
    return Spec("run", check=check, **kw)


def substitute(why, replace, check=None, **kw):
    return Spec("substitute", why=why, replace=tuple(replace.items()), check=check, **kw)


def long(why, instead, shows, **kw):
    return Spec("long", why=why, instead=instead, shows=shows, **kw)


@dataclass
class Context:
    """What the checks see: the checkout and the job's port."""

    root: Path
    port: int


# ------------------------------------------------------------------ checks of the runs
def files_in(ctx, folder, names):
    missing = [n for n in names if not (ctx.root / folder / n).is_file()]
    assert not missing, f"{folder}: {missing} not written"


def check_run_held(r, ctx):
    files_in(ctx, "results/held", ["results.csv", "metrics.json", "run.json", "report.html"])
    assert all(m["pass"] for m in json.loads((ctx.root / "results/held/metrics.json").read_text()))


def check_run_paced(r, ctx):
    """In step with the wall clock: run.json's real_time, never ahead of it (2 s simulated
    take at least 2 s from the first step to the last; timings beyond that are not asserted)."""
    files_in(ctx, "results/paced", ["results.csv", "run.json", "report.html"])
    rt = json.loads((ctx.root / "results/paced/run.json").read_text())["real_time"]
    assert rt["factor"] == 1.0 and rt["checkpoints"] >= 100 and 0 < rt["achieved"] <= 1.0 + 1e-9


def check_run_estimate(r, ctx):
    """The error estimate's files, and docs/ACCURACY.md's worked example as its generated figures
    print it: the settling time's uncertainty and plant.eta's largest estimated error."""
    files_in(ctx, "results/pi", ["results.csv", "metrics.json", "run.json", "report.html", "error_estimate.png"])
    entries = {e["name"]: e for e in json.loads((ctx.root / "results/pi/metrics.json").read_text())}
    settling = entries["settling_time(plant.eta, band=0.02, r=0.5, y0=0.0)"]
    assert printed(settling["uncertainty"], "0.00464") == "0.00464", settling
    assert printed(entries["coupling_error(plant.eta)"]["value"], "0.00016") == "0.00016"
    assert {e["bond"] for e in entries.values() if e.get("kind") == "power_bond"} == {"outer", "inner"}


def check_tables(stdout):
    """``check``'s tables: scenario -> metric label -> {min, max, value, unit, verdict}."""
    tables, current = {}, None
    for line in stdout.splitlines():
        if line.startswith("== "):
            current = tables.setdefault(line[3:].split(":")[0], {})
        elif current is not None and line.startswith("   ") and not line.split()[0] == "metric":
            cells = [c for c in line.strip().split("  ") if c]
            if len(cells) == 6:
                label, lo, hi, value, unit, verdict = (c.strip() for c in cells)
                current[label] = {"min": lo, "max": hi, "value": value, "unit": unit, "verdict": verdict}
    return tables


def check_check(r, ctx):
    scenarios = sorted(p.name for p in (ctx.root / "scenarios").glob("*.yaml"))
    tables = check_tables(r.stdout)
    assert sorted(tables) == scenarios, "check runs every scenario of scenarios/ (each has an expect: block)"
    assert r.stdout.rstrip().endswith(f"{len(scenarios)} of {len(scenarios)} scenario(s) passed")
    wrong = []
    for f in FIGURES:
        if isinstance(f.held, FromCheck):
            cell = tables[f.held.scenario][f.held.metric][f.held.column]
            want = f.held.means or f.figure
            if printed(float(cell), want) != want:
                wrong.append(f"{f.where}: {f.figure!r}, but check printed {cell} ({f.held.scenario}, "
                             f"{f.held.metric}, {f.held.column})")
    assert not wrong, "figures the docs quote from these runs:\n" + "\n".join(wrong)


def check_update_reference(r, ctx):
    """Every reference rewritten in the checkout, to the bits committed: the scenarios run
    bit for bit, and the committed traces are what the current code writes."""
    written = sorted({Path(line.split(": wrote ")[1]) for line in r.stdout.splitlines() if ": wrote " in line})
    assert written, r.stdout
    refs = ctx.root / "scenarios/references"
    assert all(p.parent == refs for p in written), written
    differ = [p.name for p in written if p.read_bytes() != (REPO / "scenarios/references" / p.name).read_bytes()]
    assert not differ, f"rewritten references differ from the committed ones: {differ}"


def check_info_json(r, ctx):
    info = json.loads(r.stdout)
    assert info["modelName"] == "Tracker" and info["fmiVersion"] == "2.0", info.get("modelName")


def check_version(r, ctx):
    for name in ("gimbal-cosim", "fmpy", "pythonfmu"):
        assert f"{name} {importlib.metadata.version(name)}" in r.stdout, (name, r.stdout)


def check_fmpy_csv(name, rows):
    def check(r, ctx):
        assert "warning" not in r.output.lower(), r.output     # every input named in the file
        with open(ctx.root / "results" / name, newline="") as f:
            assert len(list(csv.reader(f))) == rows + 1
    return check


def check_no_results(r, ctx):
    assert not (ctx.root / "results/bad.csv").exists(), "a failed initialisation wrote results"


def check_export(r, ctx):
    with zipfile.ZipFile(ctx.root / "results/pi_step.ssp") as z:
        names = z.namelist()
    assert "SystemStructure.ssd" in names and any(n.startswith("resources/") and n.endswith(".fmu") for n in names)
    files_in(ctx, "results/osp", ["OspSystemStructure.xml", "scenario.json"])


def check_cosim(r, ctx):
    assert list((ctx.root / "results/cosim").glob("*.csv")), "cosim wrote no results"


def check_fmucheck(out):
    def check(r, ctx):
        assert "0 warning(s) and error(s)" in r.stdout + r.stderr and "0 Error(s)" in r.output, r.output
        with open(ctx.root / "results" / out, newline="") as f:
            assert len(list(csv.reader(f))) > 50
    return check


def check_frequency_response(r, ctx):
    files_in(ctx, "results/fr_inner", ["loop_inner.png", "frequency_response.md", "frequency_response.json",
                                       "report.html"])
    doc = json.loads((ctx.root / "results/fr_inner/frequency_response.json").read_text())
    assert [(x["case"], x["axis"], x["check"]["passed"]) for x in doc["results"]] == [("rigid", "inner", True)]


def shows_path(r, ctx):
    last = r.stdout.strip().splitlines()[-1]
    assert (ctx.root / last).exists(), f"{last} does not exist"


def check_pythonhome(r, ctx):
    assert Path(r.stdout.strip()) == Path(sys.base_prefix), r.stdout


def check_shared_library(r, ctx):
    """Only the FMI 2.0 functions are exported (-fvisibility=hidden): the 34 of a
    co-simulation FMU (tests/test_win64.py lists them for the DLLs)."""
    if not shutil.which("nm"):
        pytest.skip("the library was built; nm (binutils) is not installed to list what it exports")
    nm = subprocess.run(["nm", "-D", "--defined-only", "ActuatorsC.so"], cwd=ctx.root / "docs-run/cc",
                        capture_output=True, text=True, check=True).stdout
    symbols = [line.split()[-1] for line in nm.splitlines() if line.strip()]
    assert symbols and all(s.startswith("fmi2") for s in symbols) and len(symbols) == 34, symbols


def check_dll(r, ctx):
    assert (ctx.root / "docs-run/cc/ActuatorsC.dll").read_bytes()[:2] == b"MZ"


def sweep_wrote(folder, where):
    """A sweep's files (docs/SWEEPS.md, "What a sweep writes") and its summary line."""
    def check(r, ctx):
        assert f"2 of 2 variants (2 computed, 0 cached; 2 pass) in" in r.stderr, r.stderr
        assert where.format(port=ctx.port) in r.stderr, r.stderr
        files_in(ctx, folder, ["results.csv", "summary.csv", "results.md", "plot.png", "sweep.json", "report.html"])
    return check


def check_table_3_1(r, ctx):
    """docs/SWEEPS.md's Table 3.1 (generated by `sweep --report`) against this fresh run:
    each of our columns as printed (a settling time "> 1.5": not settled in the record)."""
    assert "5 of 5 variants (5 computed, 0 cached; 3 pass, 2 fail)" in r.stderr, r.stderr
    with open(ctx.root / "results/sweeps/table_3_1/results.csv", newline="") as f:
        rows = {float(row["controller.Kp_rate_inner"]): row for row in csv.DictReader(f)}
    columns = {"ours OS %": "overshoot(plant.gyro_inner, r=1.0, y0=0.0)",
               "ours Ts s": "settling_time(plant.gyro_inner, band=0.02, r=1.0, y0=0.0)",
               "ours SSE %": "steady_state_error(plant.gyro_inner, r=1.0)"}
    table = markdown_table(REPO / "docs/SWEEPS.md", "### Table 3.1:")
    wrong = []
    for doc_row in table:
        row = rows[float(doc_row["Kp (N m s/rad)"])]
        for head, label in columns.items():
            value = float(row[label]) * (100 if head == "ours SSE %" else 1)
            shown = doc_row[head]
            ok = (value > float(shown[2:]) if shown.startswith("> ")
                  else printed(value, shown.lstrip("+")) == shown.lstrip("+"))
            if not ok:
                wrong.append(f"Kp {doc_row['Kp (N m s/rad)']}: {head} {shown}, this run {value:.4g}")
        if (row["status"] == "pass") != (doc_row["ours meets"] == "yes"):
            wrong.append(f"Kp {doc_row['Kp (N m s/rad)']}: meets {doc_row['ours meets']}, this run {row['status']}")
    assert not wrong, "docs/SWEEPS.md Table 3.1 against a fresh run:\n" + "\n".join(wrong)


def markdown_table(path, heading):
    """The first table after ``heading`` in ``path``, as rows of {column: cell}."""
    lines = path.read_text().split(heading, 1)[1].splitlines()
    rows = [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines if line.startswith("|")]
    first = next(i for i, line in enumerate(lines) if line.startswith("|"))
    end = next((i for i, line in enumerate(lines[first:], first) if not line.startswith("|")), len(lines))
    rows = rows[:end - first]
    return [dict(zip(rows[0], r)) for r in rows[2:]]


# ------------------------------------------------------------------ the table
PY_VERSION = f"python{sys.version_info.major}.{sys.version_info.minor}"
SWEEP_OF = {"--workers": "docs-run/workers.yaml", "--scheduler": "docs-run/scheduler.yaml",
            "--sequential": "docs-run/sequential.yaml"}
SWEEP_WHY = ("SWEEP.yaml: a sweep of two 0.5 s inner rate steps (scenarios/sweeps/base/rate_step_inner.yaml, "
             "two values of Kp_rate_inner), written into the checkout, its own values for each command "
             "so that none is served from another's cache")
HOST_WHY = "HOST:8786: this machine, 127.0.0.1, at a port free now (8786 may be taken)"
HEADERS_WHY = ("the FMU's generated C sources (ActuatorsC.fmu's sources/, unpacked with a .venv link) for "
               "<the headers' folders>, `.`; the fmpy headers of this environment's Python")
FMUCHECK_WHY = "the FMU Compliance Checker, from ../shared/tools (FMUCHECK names another)"

COMMANDS = {
    # README.md
    "make demo": long("the demo builds every FMU (about a minute) and runs the 20 s tracking scenario with its "
                      "video; its scenario runs in `check` below", "make -n demo",
                      ("gimbal_cosim build", "gimbal_cosim run scenarios/track_plane.yaml --out results/track_plane")),
    "make test": long("the suite this test is part of", "make -n test", ("gimbal_cosim build", "-m pytest")),
    ".venv/bin/gimbal-cosim run scenarios/base_motion_held_by_friction.yaml --out results/held":
        run_(check_run_held, shows=("wrote results/held/results.csv",)),
    ".venv/bin/gimbal-cosim run scenarios/open_loop_torque_steps.yaml --out results/paced --real-time":
        run_(check_run_paced, shows=("paced at x1:",)),
    ".venv/bin/gimbal-cosim run scenarios/pi_step_outer_0p5.yaml --out results/pi --error-estimate":
        run_(check_run_estimate, shows=("error estimate (steps halved, order 1): metric +- uncertainty",)),
    ".venv/bin/gimbal-cosim check": run_(check_check, job="check"),
    ".venv/bin/gimbal-cosim check --update-reference":
        run_(check_update_reference, checkout="update-reference"),
    ".venv/bin/gimbal-cosim info Environment":
        run_(shows=("Environment  (", "items of MotionPreset: zero = 0, calm = 1, rough = 2, custom = 3"),
             job="info"),
    ".venv/bin/gimbal-cosim info path/to/Other.fmu":
        substitute("an FMU of another tool: the Modelica Reference FMUs' Feedthrough.fmu (../shared), else "
                   "Controller.fmu's modelDescription.xml alone", {"path/to/Other.fmu": "{other}"},
                   shows=("{other_model}  (",), job="info"),
    ".venv/bin/gimbal-cosim info Tracker --json": run_(check_info_json, job="info"),
    ".venv/bin/gimbal-cosim --version": run_(check_version, job="info"),
    ".venv/bin/fmpy simulate fmus/GimbalPlant.fmu --stop-time 2 --output-interval 0.001 --start-values gyro_arw 0 "
    "eps0 0.2 --input-file scenarios/inputs/plant_torque_chirp.csv --output-file results/plant.csv":
        run_(check_fmpy_csv("plant.csv", 2001), job="fmpy"),
    ".venv/bin/fmpy simulate fmus/Actuators.fmu --stop-time 2 --output-interval 0.001 --start-values "
    "friction_model 1 --input-file scenarios/inputs/actuator_steps.csv --output-file results/actuators.csv":
        run_(check_fmpy_csv("actuators.csv", 2001), job="fmpy"),
    # docs/INTEROP.md
    ".venv/bin/gimbal-cosim export-ssp scenarios/interop/pi_step_outer_0p5_libcosim.yaml -o results/pi_step.ssp "
    "--osp-dir results/osp/": run_(check_export, job="ssp"),
    "cosim run results/pi_step.ssp --end-time=4 --scenario=results/osp/scenario.json --output-dir=results/cosim":
        Spec("needs", why="libcosim's cosim-cli, which docs/INTEROP.md says cannot be installed here",
             needs="cosim", check=check_cosim, job="ssp"),
    "cosim run results/osp/ --end-time=4 --scenario=results/osp/scenario.json --output-dir=results/cosim":
        Spec("needs", why="libcosim's cosim-cli, as above", needs="cosim", check=check_cosim, job="ssp"),
    "PY=.venv/bin/python": run_(after='"$PY" -c "import sys; print(sys.prefix)"', shows=(".venv",), job="fmucheck"),
    "export LD_PRELOAD=$($PY -c 'import sysconfig as s, os; print(os.path.join(s.get_config_var(\"LIBDIR\"), "
    "s.get_config_var(\"INSTSONAME\")))')":
        run_(shows_path, prelude="PY=.venv/bin/python", after="printenv LD_PRELOAD", job="fmucheck"),
    "export PYTHONPATH=$($PY -c 'import sysconfig; print(sysconfig.get_paths()[\"purelib\"])')":
        run_(shows_path, prelude="PY=.venv/bin/python", after="printenv PYTHONPATH", job="fmucheck"),
    "fmuCheck.linux64 -k cs -h 0.001 -s 1 -o results/plant_check.csv fmus/GimbalPlant.fmu":
        Spec("needs", why=FMUCHECK_WHY, needs="fmuCheck.linux64", check=check_fmucheck("plant_check.csv"),
             prelude="{fmucheck_block}", job="fmucheck"),
    "fmuCheck.linux64 -k cs -h 0.02 -s 1 -o results/tracker_check.csv fmus/Tracker.fmu":
        Spec("needs", why=FMUCHECK_WHY, needs="fmuCheck.linux64", check=check_fmucheck("tracker_check.csv"),
             prelude="{fmucheck_block}", job="fmucheck"),
    "export PYTHONHOME=$($PY -c \"import sys; print(sys.base_prefix)\")":
        run_(check_pythonhome, prelude="PY=.venv/bin/python  # the block above sets it",
             after="printenv PYTHONHOME", job="fmucheck"),
    # docs/NATIVE.md
    "cc -shared -O2 -ffp-contract=off -std=c11 -Wall -Wextra -fPIC -fvisibility=hidden -I "
    ".venv/lib/python3.11/site-packages/fmpy/c-code -I <the headers' folders> gimbal_fmi2.c gimbal_check.c "
    "actuators_model.c actuators_fmi2.c -o ActuatorsC.so -lm":
        substitute(HEADERS_WHY, {"<the headers' folders>": ".", "python3.11": PY_VERSION}, check_shared_library,
                   cwd="docs-run/cc", job="cc"),
    ".venv/bin/python -m ziglang cc -target x86_64-windows-gnu -shared -O2 -ffp-contract=off -std=c11 -Wall -Wextra "
    "-fvisibility=hidden -I .venv/lib/python3.11/site-packages/fmpy/c-code -I <the headers' folders> gimbal_fmi2.c "
    "gimbal_check.c actuators_model.c actuators_fmi2.c -o ActuatorsC.dll":
        Spec("needs", why="zig's C compiler, the win64 extra (`make win64`); " + HEADERS_WHY, needs="python:ziglang",
             replace=(("<the headers' folders>", "."), ("python3.11", PY_VERSION)), check=check_dll,
             cwd="docs-run/cc", job="cc"),
    # docs/STABILISATION.md
    ".venv/bin/gimbal-cosim report stabilisation":
        long("both controllers' runs, sweeps, frequency responses and the design (about 90 s, 100 runs) into "
             "docs/STABILISATION-MEASURED.md; tests/test_stabilisation_report.py runs it with --quick",
             ".venv/bin/gimbal-cosim report --help", ("stabilisation",)),
    ".venv/bin/gimbal-cosim frequency-response --out results/fr_designed --scenario scenarios/stabilise_designed.yaml":
        long("the designed controller's default measurement, 48 co-simulations; tests/test_frequency_response.py "
             "measures its linear cases and runs the command on fewer frequencies",
             ".venv/bin/gimbal-cosim frequency-response --help", ("--scenario", "stabilise")),
    ".venv/bin/gimbal-cosim design-stabilise":
        long("the stabilisation design over its whole grid and inertia sweep (about 45 s); "
             "tests/test_stabilise_design.py checks its gains and margins", ".venv/bin/gimbal-cosim design-stabilise --help",
             ("design-stabilise",)),
    ".venv/bin/gimbal-cosim run scenarios/stabilise_designed.yaml --out results/stabilise_designed":
        long("a 20 s run that tests/test_scenarios.py runs with its expectations (native and pythonfmu blocks)",
             ".venv/bin/gimbal-cosim run --help", ("--out",)),
    ".venv/bin/gimbal-cosim run scenarios/track_plane_designed.yaml --out results/track_plane_designed":
        long("the 20 s tracking run with its video, which tests/test_scenarios.py runs with its expectations",
             ".venv/bin/gimbal-cosim run --help", ("--out",)),
    ".venv/bin/gimbal-cosim sweep scenarios/sweeps/stabilise_causes.yaml":
        long("the isolating runs, a sweep of 20 s runs; its base scenarios run in tests/test_scenarios.py",
             ".venv/bin/gimbal-cosim sweep --help", ("--report",)),
    ".venv/bin/gimbal-cosim sweep scenarios/sweeps/stabilise_robustness.yaml":
        long("nine 20 s runs with the inertias and friction at 0.8, 1 and 1.2", ".venv/bin/gimbal-cosim sweep --help",
             ("--report",)),
    ".venv/bin/gimbal-cosim frequency-response --out results/frequency_response":
        long("the default measurement: 48 co-simulations of 1,557 s in all (half a minute and more); "
             "tests/test_frequency_response.py measures both linear cases and runs the command on fewer frequencies",
             ".venv/bin/gimbal-cosim frequency-response --help", ("--rejection-freqs", "--cases")),
    ".venv/bin/gimbal-cosim frequency-response --out results/fr_inner --axis inner --cases rigid --no-rejection "
    "--seed 7": run_(check_frequency_response, shows=("| inner | rigid (linear) | measured |",)),
    # docs/SWEEPS.md
    ".venv/bin/gimbal-cosim sweep scenarios/sweeps/table_3_1.yaml": run_(check_table_3_1),
    ".venv/bin/gimbal-cosim sweep SWEEP.yaml --workers 2 --out results/mine":
        substitute(SWEEP_WHY, {"SWEEP.yaml": SWEEP_OF["--workers"]},
                   sweep_wrote("results/mine", "on Dask LocalCluster, 2 workers")),
    ".venv/bin/gimbal-cosim sweep SWEEP.yaml --sequential":
        substitute(SWEEP_WHY, {"SWEEP.yaml": SWEEP_OF["--sequential"]},
                   sweep_wrote("results/sweeps/sequential", "on sequential (this process)")),
    ".venv/bin/gimbal-cosim sweep --report":
        long("every thesis sweep, 139 variants (minutes; the cache makes a rerun quick), then docs/SWEEPS.md; "
             "its Table 3.1 is checked above on a fresh run", ".venv/bin/gimbal-cosim sweep --help",
             ("--report",), job="info"),
    ".venv/bin/dask scheduler --port 8786":
        Spec("server", why=HOST_WHY, replace=(("8786", "{port}"),), ready=("Scheduler at:", 1), job="dask"),
    ".venv/bin/dask worker tcp://HOST:8786 --nworkers 2 --nthreads 1":
        Spec("server", why=HOST_WHY + "; up once both workers are registered",
             replace=(("HOST:8786", "127.0.0.1:{port}"),), ready=("Registered to:", 2), job="dask"),
    ".venv/bin/gimbal-cosim sweep SWEEP.yaml --scheduler tcp://HOST:8786":
        substitute(SWEEP_WHY + "; " + HOST_WHY, {"SWEEP.yaml": SWEEP_OF["--scheduler"], "HOST:8786": "127.0.0.1:{port}"},
                   sweep_wrote("results/sweeps/scheduler", "on Dask cluster tcp://127.0.0.1:{port}, 2 workers"),
                   job="dask"),
}
#: Commands the prose shows with what they print (no fence, so not in COMMANDS' check): run
#: as written there, paths from the checkout's root; each entry quotes the text it holds.
PROSE = {
    ".venv/bin/fmpy simulate fmus/GimbalPlant.fmu --start-values Ixx_inner -1 --output-file results/bad.csv":
        run_(check_no_results, status=1, job="fmpy",
             shows=("[instance GimbalPlant] GimbalPlant: invalid parameter Ixx_inner: must be > 0, got -1.0",
                    "fmpy.fmi1.FMICallException: fmi2ExitInitializationMode failed with status 3 (error)."),
             quoted=("README.md", "`fmpy simulate` exits with status 1, writing no results")),
    ".venv/bin/gimbal-cosim info NoSuchBlock":
        run_(status=2, job="info", shows=("GimbalPlant, Actuators, Environment, Controller, Tracker",),
             quoted=("README.md", "A name that is neither a file nor a block exits with 2 and lists the blocks.")),
}
#: The jobs that take longest, started first (the rest in the table's order).
FIRST = ("check", ".venv/bin/gimbal-cosim check --update-reference", "dask")


TABLE = {**COMMANDS, **PROSE}


def documented():
    """Every documented command by its key, with where the docs show it."""
    found = {}
    for c in shell_commands():
        found.setdefault(c.key, []).append(c)
    return found


def test_every_command_in_the_docs_is_classified_and_every_entry_is_in_the_docs():
    docs = documented()
    new = [f"{cs[0].where}: {key}" for key, cs in docs.items() if key not in COMMANDS]
    gone = [key for key in COMMANDS if key not in docs]
    assert not new, "commands the docs show that COMMANDS does not classify:\n" + "\n".join(new)
    assert not gone, "COMMANDS entries no document shows any more:\n" + "\n".join(gone)
    for key, spec in COMMANDS.items():
        assert spec.how in ("run", "substitute", "long", "server", "needs"), key
        assert spec.how == "run" or spec.why, f"{key}: says why it is not run as shown"
        assert not spec.quoted, f"{key}: a fenced command is quoted by its block"
        assert all(old in key for old, _ in spec.replace), f"{key}: replaces text it does not have"


def test_the_fenced_commands_reach_the_project_s_tools_through_the_venv():
    """The examples type `.venv/bin/gimbal-cosim` (and fmpy, dask, python) from the
    repository's root, and README.md says how the bare name of the prose is reached."""
    bare = [c.where for c in shell_commands() if c.key.split()[0] in ("gimbal-cosim", "fmpy", "dask", "python",
                                                                   "python3", "pip", "pythonfmu")]
    assert not bare, f"commands that need the venv's bin on PATH: {bare}"
    readme = " ".join((REPO / "README.md").read_text().split())
    assert "`.venv/bin/gimbal-cosim`" in readme and "`.venv/bin` on `PATH`" in readme


# ------------------------------------------------------------------ running them
SWEEP_TEMPLATE = """\
description: two short inner rate steps (tests/test_docs_commands.py)
scenario: ../scenarios/sweeps/base/rate_step_inner.yaml
set: {{stop_time: 0.5}}
grid: {{controller.Kp_rate_inner: [{a}, {b}]}}
"""


def prepare(root: Path, fmu_dir: Path) -> dict:
    """The substitutes the table names, made in the checkout; their names for the commands."""
    work = root / "docs-run"
    (work / "cc").mkdir(parents=True)
    for k, name in enumerate(("workers", "scheduler", "sequential")):
        (work / f"{name}.yaml").write_text(SWEEP_TEMPLATE.format(a=500 + k, b=750 + k))
    with zipfile.ZipFile(fmu_dir / "ActuatorsC.fmu") as z:
        for member in z.namelist():
            if member.startswith("sources/") and not member.endswith("/"):
                (work / "cc" / Path(member).name).write_bytes(z.read(member))
    (work / "cc" / ".venv").symlink_to(Path(sys.prefix))
    other = REFERENCE_FMUS / "Feedthrough.fmu"
    (work / "other").mkdir()
    if other.is_file():
        shutil.copy(other, work / "other")
        subs = {"other": "docs-run/other/Feedthrough.fmu", "other_model": "Feedthrough"}
    else:
        with zipfile.ZipFile(fmu_dir / "Controller.fmu") as z:
            (work / "other" / "modelDescription.xml").write_bytes(z.read("modelDescription.xml"))
        subs = {"other": "docs-run/other/modelDescription.xml", "other_model": "Controller"}
    tools = work / "tools"
    tools.mkdir()
    if FMUCHECK.is_file():
        (tools / "fmuCheck.linux64").symlink_to(FMUCHECK)
    subs["fmucheck_block"] = fmucheck_block()
    subs["tools"] = tools
    return subs


def fmucheck_block() -> str:
    """docs/INTEROP.md's checker block up to its first fmuCheck line: the state it sets."""
    lines = []
    for c in shell_commands(["docs/INTEROP.md"]):
        if c.key.startswith("fmuCheck.linux64"):
            break
        if lines or c.key.startswith("PY="):
            lines.append(c.text)
    return "\n".join(lines)


def needs_missing(spec, env) -> str:
    """Why ``spec``'s tool is not here, or ''."""
    if spec.needs.startswith("python:"):
        module = spec.needs.split(":", 1)[1]
        return "" if importlib.util.find_spec(module) else f"the Python module {module} is not installed"
    return "" if shutil.which(spec.needs, path=env["PATH"]) else f"{spec.needs} is not on PATH"


def script_of(key, spec, subs):
    text = spec.instead or (key if key in PROSE else documented()[key][0].text)
    for old, new in spec.replace:
        text = text.replace(old, new.format(**subs))
    return "\n".join(s for s in (spec.prelude.format(**subs), text, spec.after) if s)


def run_job(keys, root, subs, env):
    """One job's commands in order; servers stopped at its end. ``key -> Result | str``
    (a str: why it was skipped)."""
    ctx = Context(root, free_port())
    subs = dict(subs, port=ctx.port)
    out, servers = {}, []
    try:
        for key in keys:
            spec = TABLE[key]
            missing = spec.needs and needs_missing(spec, env)
            if missing:
                out[key] = f"{missing}: {spec.why}"
                continue
            cwd = root / spec.cwd
            script = script_of(key, spec, subs)
            if spec.how == "server":
                server = Server(script, cwd, env, root / "docs-run" / f"server-{len(servers)}.log")
                servers.append((key, server))
                text, count = spec.ready
                if not server.wait_for(text, count):
                    r = out[key] = server.stop()
                    r.returncode, r.stdout = r.returncode or -1, r.stdout + f"\n(not up: {text!r} not {count} times)"
                continue
            out[key] = run(script, cwd, env)
    finally:
        for key, server in servers:
            out.setdefault(key, server.stop())
    return out, ctx


@pytest.fixture(scope="module")
def runs(tmp_path_factory, fmu_dir):
    """Every command of :data:`TABLE` run: ``(results, contexts, root, substitutes, snapshot)``.
    The commands share one checkout but for those that rewrite what others read, each in a
    checkout of its own (``Spec.checkout``), so that all can run at once."""
    before = snapshot()
    base = tmp_path_factory.mktemp("docs_run")
    roots = {name: make_checkout(base / (name or "gimbal-cosim"), fmu_dir)
             for name in sorted({s.checkout for s in TABLE.values()})}
    root = roots[""]
    subs = prepare(root, fmu_dir)
    envs = {name: environment(r, [subs["tools"]]) for name, r in roots.items()}
    jobs = {}
    for key, spec in TABLE.items():
        jobs.setdefault(spec.job or key, []).append(key)
    order = sorted(jobs, key=lambda j: (j not in FIRST, FIRST.index(j) if j in FIRST else 0))

    def job(name):
        where = TABLE[jobs[name][0]].checkout
        return run_job(jobs[name], roots[where], subs, envs[where])

    results, contexts = {}, {}
    with ThreadPoolExecutor(max_workers=2) as pool:
        for _job, (out, ctx) in zip(order, pool.map(job, order)):
            results.update(out)
            contexts.update({key: ctx for key in out})
    return results, contexts, root, subs, before


def where(key):
    shown = documented().get(key)
    return shown[0].where if shown else f"{TABLE[key].quoted[0]}: {key}" if key in PROSE else key


@pytest.mark.parametrize("key", list(TABLE), ids=where)
def test_documented_command(runs, key):
    results, contexts, _root, subs, _before = runs
    spec, r, ctx = TABLE[key], results[key], contexts[key]
    if spec.quoted:
        doc, text = spec.quoted
        assert " ".join(text.split()) in " ".join((REPO / doc).read_text().split()), f"{doc} no longer says {text!r}"
    if isinstance(r, str):
        pytest.skip(r)
    assert r.returncode == spec.status, r.describe()
    for text in spec.shows:
        assert text.format(**subs) in r.output, f"{text!r} not in the output of\n{r.describe()}"
    if spec.ready:
        text, count = spec.ready
        assert r.output.count(text) >= count, f"{text!r} not {count} times in the output of\n{r.describe()}"
    if spec.check:
        spec.check(r, ctx)


def test_the_repository_is_unchanged(runs):
    before = runs[-1]
    after = snapshot()
    changed = sorted(p for p in set(before) | set(after) if before.get(p) != after.get(p))
    assert not changed, f"the docs' commands changed the repository: {changed[:20]}"


# ------------------------------------------------------------------ commands named in the prose
def makefile_targets(root=REPO):
    import re
    return {m[1] for m in re.finditer(r"^([A-Za-z0-9_.-]+)\s*:(?!=)", (root / "Makefile").read_text(), re.M)}


def test_every_make_target_the_docs_name_exists_and_parses(runs):
    """Each `make TARGET` of the prose (`make bench`, `make win64`, ...) names a target that
    `make -n` accepts in the checkout (a dry run: nothing is built)."""
    root = runs[2]
    named = sorted({(doc, span.split()[1]) for doc in DOCS for _l, span in inline_spans(doc)
                    if span.startswith("make ") and len(span.split()) == 2})
    assert named
    targets = makefile_targets()
    unknown = [f"{doc}: make {t}" for doc, t in named if t not in targets]
    assert not unknown, unknown
    for t in sorted({t for _d, t in named}):
        p = subprocess.run(["make", "-n", t], cwd=root, capture_output=True, text=True)
        assert p.returncode == 0, f"make -n {t}: {p.stderr}"


def test_every_subcommand_and_option_the_docs_name_exists():
    """Each `gimbal-cosim SUBCOMMAND [--option ...]` of the prose names a subcommand of the
    command line, options it has and, for `report`, a report it writes."""
    from gimbal_cosim.cli import make_parser

    parser = make_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    problems = []
    for doc in DOCS:
        for line, span in inline_spans(doc):
            words = span.split()
            if not words or words[0] not in ("gimbal-cosim", ".venv/bin/gimbal-cosim") or len(words) < 2:
                continue
            if words[1].startswith("-"):
                if words[1] not in parser._option_string_actions:
                    problems.append(f"{doc}:{line}: `{span}`: no option {words[1]}")
                continue
            p = sub.choices.get(words[1])
            if p is None:
                problems.append(f"{doc}:{line}: `{span}`: no subcommand {words[1]}")
                continue
            for w in words[2:]:
                if w.startswith("--") and w not in p._option_string_actions:
                    problems.append(f"{doc}:{line}: `{span}`: {words[1]} has no option {w}")
            choices = [a.choices for a in p._actions if not a.option_strings and a.choices]
            if choices and len(words) > 2 and not words[2].startswith("-") and words[2] not in choices[0]:
                problems.append(f"{doc}:{line}: `{span}`: {words[1]} has no {words[2]}")
    assert not problems, "\n".join(problems)


def test_the_documented_compiler_commands_use_the_builds_flags():
    """docs/NATIVE.md's cc and zig commands carry the flags gimbal_build.native_fmu compiles
    with: the common ones, the host's or the cross target's, the FMUs'."""
    from gimbal_build.native_fmu import CFLAGS, CROSS_TARGETS, FMU_CFLAGS, HOST_CFLAGS

    cc, zig = (c.key.split() for c in shell_commands(["docs/NATIVE.md"]))
    assert cc[0] == "cc" and cc[1:cc.index("-I")] == [*CFLAGS, *HOST_CFLAGS, *FMU_CFLAGS] and cc[-1] == "-lm"
    at = zig.index("-target")
    assert zig[at + 1] == CROSS_TARGETS["win64"].triple
    assert zig[at + 2:zig.index("-I")] == [*CFLAGS, *FMU_CFLAGS]
