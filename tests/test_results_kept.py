"""Nothing a run computed is lost, whatever fails (gimbal_cosim.runner, results.files).

Each case checks what the user sees: a clear message, the results so far on
disk, nothing left behind. The test slaves (tests/fmus/) fail on purpose:
MtFaulty ends its process (``t_exit``), segfaults (``t_crash``) or hangs
(``t_hang``) at the step starting at the given time.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from gimbal_cosim.results.files import (OutputError, PARTIAL_CSV, prepare_out_dir, read_results_csv,
                                        strict_json, write_json)
from gimbal_cosim.runner import run_scenario

REPO = Path(__file__).resolve().parents[1]

CLOCKS = """
    stop_time: 0.05
    instances:
      clock: {{fmu: {fmus}/MtClock.fmu, step: 0.001}}
      faulty: {{fmu: {fmus}/MtFaulty.fmu, step: 0.001, parameters: {{{params}}}}}
    record: {{signals: [clock.t_end, faulty.y]}}
{expect}
"""


def scenario(tmp_path, mt_dir, params="", expect="", name="s.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(CLOCKS.format(fmus=mt_dir, params=params, expect=expect)).lstrip("\n"))
    return path


def cli(*args, cwd=None, flush_every_row=False, pid=None):
    """``gimbal-cosim ARGS`` in a fresh process: (exit status, stderr).

    ``flush_every_row``: the streamed rows are written at every row (not after
    FLUSH_SECONDS), so a test knows exactly which rows reached the disk.
    ``pid``: a list the process's pid is appended to."""
    code = ("import sys; import gimbal_cosim.results.files as f; "
            + ("f.FLUSH_SECONDS = -1.0; " if flush_every_row else "")
            + "from gimbal_cosim.cli import main; sys.exit(main(sys.argv[1:]))")
    p = subprocess.Popen([sys.executable, "-c", code, *map(str, args)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=cwd)
    if pid is not None:
        pid.append(p.pid)
    _out, err = p.communicate(timeout=300)
    return p.returncode, err


def _pid_of(extracted):
    """The pid in an extracted FMU directory's name (gimbal_fmu_<pid>_...)."""
    from gimbal_cosim.master.slave import EXTRACTION_PREFIX
    head = extracted.name[len(EXTRACTION_PREFIX):].split("_", 1)[0]
    return int(head) if head.isdigit() else None


# ------------------------------------------------------------ the output location
def test_an_output_path_that_is_a_file_is_refused_before_anything_loads(tmp_path):
    target = tmp_path / "taken"
    target.write_text("mine\n")
    # the scenario names an FMU that does not exist: the output check comes first
    bad = tmp_path / "s.yaml"
    bad.write_text("stop_time: 1\ninstances:\n  a: {fmu: nowhere.fmu, step: 0.1}\n")
    with pytest.raises(OutputError, match=f"output directory {target}: is a file, not a directory"):
        run_scenario(bad, target)
    assert target.read_text() == "mine\n"
    code, err = cli("run", bad, "--out", target)
    assert code == 2 and err.strip() == f"gimbal-cosim: error: output directory {target}: is a file, not a directory"


def test_an_output_directory_that_cannot_be_made_is_named(tmp_path):
    with pytest.raises(OutputError, match=r"output directory /proc/gimbal-out: cannot be written"):
        prepare_out_dir("/proc/gimbal-out")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only directory anyway")
def test_an_unwritable_output_directory_is_named(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="cannot be written"):
            prepare_out_dir(d)
    finally:
        d.chmod(0o700)


# ------------------------------------------------------------ judging after the run
BAD_REFERENCES = {
    "not UTF-8": b'"time","clock.t_end"\n0.0,\xff\xfe\n',
    "empty": b"",
    "ragged": b'"time","clock.t_end"\n0.0,0.0\n0.001,0.001,7\n',
    "a text cell": b'"time","clock.t_end"\n0.0,zero\n0.001,0.001\n',
}


@pytest.mark.parametrize("case", list(BAD_REFERENCES))
def test_a_bad_reference_trace_is_a_fail_row_and_the_results_are_written(tmp_path, mt_dir, case):
    ref = tmp_path / "ref.csv"
    ref.write_bytes(BAD_REFERENCES[case])
    path = scenario(tmp_path, mt_dir, expect=f"""
    expect:
      metrics:
        - {{metric: peak, signal: clock.t_end, min: 0.05, max: 0.05}}
      reference: {{file: {ref}, signals: [clock.t_end], time_tol: 0.001, value_tol: 1e-6}}
    """)
    out = run_scenario(path, tmp_path / "out", plots=False)
    assert out.result.ok
    names, data = read_results_csv(tmp_path / "out" / "results.csv")
    assert names == ["time", "clock.t_end", "faulty.y"] and len(data) == 51
    assert json.loads((tmp_path / "out" / "run.json").read_text())["status"] == "completed"
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert [m["pass"] for m in metrics] == [True, False]     # the metric still judged
    assert str(ref) in metrics[1]["detail"]
    assert not (tmp_path / "out" / PARTIAL_CSV).exists()


# ------------------------------------------------------------ strict JSON
def test_json_files_hold_no_nan_or_infinity(tmp_path):
    doc = {"value": math.inf, "list": [1.0, math.nan], "nested": {"x": -math.inf, "y": np.float64("nan")}}
    assert strict_json(doc) == {"value": None, "value_was": "Infinity", "list": [1.0, None],
                                "nested": {"x": None, "x_was": "-Infinity", "y": None, "y_was": "NaN"}}
    write_json(tmp_path / "x.json", doc)
    text = (tmp_path / "x.json").read_text()
    assert "NaN" not in text.replace('"NaN"', "") and "Infinity" not in text.replace('"Infinity"', "").replace(
        '"-Infinity"', "")
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard constant {c}"))


def test_a_never_reached_level_is_null_in_metrics_json(tmp_path, mt_dir):
    path = scenario(tmp_path, mt_dir, expect="""
    expect:
      metrics:
        - {metric: first_time, signal: clock.t_end, level: 5.0, max: 1.0}
    """)
    run_scenario(path, tmp_path / "out", plots=False)
    m = json.loads((tmp_path / "out" / "metrics.json").read_text(),
                   parse_constant=lambda c: pytest.fail(f"non-standard constant {c}"))
    assert m[0]["value"] is None and m[0]["value_was"] == "Infinity"


# ------------------------------------------------------------ a crash in the master's process
@pytest.mark.parametrize("fault", ["t_exit", "t_crash"])
def test_rows_survive_an_fmu_that_kills_the_master_process(tmp_path, mt_dir, fault):
    """MtFaulty ends (or segfaults) the master's own process at the step from 30 ms:
    results.partial.csv holds the rows streamed before, run.json says the run did not finish."""
    path = scenario(tmp_path, mt_dir, params=f"{fault}: 0.03")
    out = tmp_path / "out"
    pid = []
    code, err = cli("run", path, "--out", out, "--quiet", flush_every_row=True, pid=pid)
    assert code != 0
    assert not (out / "results.csv").exists()
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "running" and PARTIAL_CSV in info["message"]
    names, data = read_results_csv(out / PARTIAL_CSV)
    assert names == ["time", "clock.t_end", "faulty.y"]
    # rows 0 .. 30 ms were taken (row 30 after the step ending at 30 ms), then the step from 30 ms
    assert len(data) == 31
    assert np.array_equal(data[:, 0], (np.arange(31) * 1_000_000) * 1e-9)   # t_k = (k base_ns) 1e-9
    assert np.array_equal(data[:, 1], data[:, 0])
    # the dead process could not remove its extracted FMUs: its reaper does (master/reaper.py),
    # or else the next master (remove_stale_extractions)
    from gimbal_cosim.master.slave import EXTRACTION_PREFIX, remove_stale_extractions

    def left():
        return [d for d in Path(tempfile.gettempdir()).glob(f"{EXTRACTION_PREFIX}*") if _pid_of(d) == pid[0]]
    deadline = time.monotonic() + 5
    while left() and time.monotonic() < deadline:
        time.sleep(0.1)
    remove_stale_extractions()
    assert left() == []


# ------------------------------------------------------------ exit statuses (README.md)
def test_exit_statuses_follow_the_table(tmp_path, mt_dir):
    ok = scenario(tmp_path, mt_dir, expect="""
    expect:
      metrics:
        - {metric: peak, signal: clock.t_end, min: 0.05, max: 0.05}
    """, name="ok.yaml")
    unmet = scenario(tmp_path, mt_dir, expect="""
    expect:
      metrics:
        - {metric: peak, signal: clock.t_end, max: 0.01}
    """, name="unmet.yaml")
    failing = scenario(tmp_path, mt_dir, params="t_nan: 0.02", name="nan.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("stop_time: -1\n")
    assert cli("run", ok, "--out", tmp_path / "a", "--quiet")[0] == 0
    code, err = cli("run", unmet, "--out", tmp_path / "b", "--quiet")
    assert code == 1 and "1 expectation(s) not met" in err
    code, err = cli("run", failing, "--out", tmp_path / "c", "--quiet")
    assert code == 3 and "faulty: output y is nan at t = 0.020000 s" in err
    code, err = cli("run", bad, "--out", tmp_path / "d")
    assert code == 2 and "bad.yaml:1" in err
    code, err = cli("check", ok, unmet)
    assert code == 1


def test_export_ssp_makes_its_directory_and_refuses_a_directory(tmp_path):
    from gimbal_cosim.cli import main
    path = REPO / "scenarios" / "pi_step_outer_0p5.yaml"
    target = tmp_path / "new" / "deeper" / "pi.ssp"
    assert main(["export-ssp", str(path), "-o", str(target)]) == 0 and target.is_file()
    assert main(["export-ssp", str(path), "-o", str(tmp_path)]) == 2


# ------------------------------------------------------------ a worker killed while it writes
def test_a_video_cut_short_by_a_killed_worker_is_marked_incomplete(tmp_path):
    """The tracker (in its worker process) is SIGKILLed while it writes camera.mp4:
    the run fails naming it, results.csv holds the rows so far, and run.json says
    the video is incomplete."""
    import psutil
    path = tmp_path / "track.yaml"
    path.write_text(f"include: {REPO / 'scenarios' / 'track_plane.yaml'}\nstop_time: 6.0\n")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "gimbal_cosim", "run", str(path), "--out", str(out),
                             "--quiet"], stderr=subprocess.PIPE, text=True)
    try:
        victim = None
        deadline = time.monotonic() + 120
        while victim is None and time.monotonic() < deadline:   # the tracker's worker, once frames flow
            time.sleep(0.2)
            if (out / "camera.mp4").exists() and (out / "camera.mp4").stat().st_size > 0:
                for child in psutil.Process(proc.pid).children(recursive=True):
                    if any("slave_worker" in a for a in child.cmdline()) and _hosts_tracker(child):
                        victim = child
        assert victim is not None, "the tracker's worker was not found"
        victim.kill()
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3, err
    assert "tracker: its worker process" in err
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed"
    video = [f for f in info["output_files"] if f["parameter"] == "video_file"]
    assert len(video) == 1 and video[0]["complete"] is False and "cut short" in video[0]["why"]
    names, data = read_results_csv(out / "results.csv")
    assert 0 < len(data) < 601 and names[0] == "time"


def _hosts_tracker(process):
    """Whether a worker process has the Tracker FMU loaded (its extracted binary is mapped)."""
    try:
        return any("Tracker" in m.path for m in process.memory_maps())
    except Exception:
        return False


def test_design_checks_its_outputs_before_computing(tmp_path):
    from gimbal_cosim.cli import main
    t0 = time.perf_counter()
    assert main(["design", "--quick", "--out", "/proc/gimbal/g.json", "--report", str(tmp_path / "r.md")]) == 2
    assert time.perf_counter() - t0 < 10    # refused up front, not after the pipeline's minutes
    assert not (tmp_path / "r.md").exists()


def test_report_blocks_refuses_missing_fmus_and_keeps_the_old_file(tmp_path, capsys):
    from gimbal_cosim.cli import main
    doc = tmp_path / "BLOCKS.md"
    doc.write_text("the old text\n")
    assert main(["report", "blocks", "--fmu-dir", str(tmp_path / "none"), "--out", str(doc)]) == 2
    assert "no GimbalPlant.fmu" in capsys.readouterr().err and doc.read_text() == "the old text\n"


def test_stale_extractions_of_dead_processes_are_removed_and_live_ones_kept():
    from gimbal_cosim.master.slave import EXTRACTION_PREFIX, remove_stale_extractions
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    gone = Path(tempfile.mkdtemp(prefix=f"{EXTRACTION_PREFIX}{dead}_"))
    (gone / "modelDescription.xml").write_text("<x/>")
    mine = Path(tempfile.mkdtemp(prefix=f"{EXTRACTION_PREFIX}{os.getpid()}_"))
    try:
        removed = remove_stale_extractions()
        assert gone in removed and not gone.exists() and mine.exists()
    finally:
        import shutil
        shutil.rmtree(mine, ignore_errors=True)
