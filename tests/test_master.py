"""The master (gimbal_cosim.master.execution, observers, runner) on tiny test FMUs.

The test slaves (tests/fmus/, built once per session into a temporary
directory) make the master's behaviour visible: MtClock reports the time
arguments of its steps, MtHold the input it was given for each step, MtGain
computes ``y = k u`` (also in initialisation mode), MtFaulty fails on
purpose (NaN output, refused step, warning) without ever raising out of a
pythonfmu callback. Every expected value below is worked out from the
documented semantics (execution.py's module docstring):

* tick ``k`` is time ``start + k * base``, computed, never accumulated;
* an instance of step ``n`` base steps is due at ticks ``0, n, 2n, ...``
  and steps from ``t_k`` to ``t_k + n * base`` (never past the stop time);
  between its steps its outputs hold (zero-order hold);
* Gauss-Seidel: due instances step one after another in the order, each
  taking the newest outputs of those before it; Jacobi: all due instances
  read their inputs first, then all step;
* the recorder's row at tick ``m`` holds the values after the macro step
  ``m - 1 -> m`` (row 0: after initialisation);
* an event at ``t`` applies to the step that starts at ``t``.

Sampling timing table: which clock output (named by the time it belongs to,
``t_end``, in base steps of 1 ms) a hold is given for its step starting at
tick ``k``; clock -> hold connected, the slow one at 20 ms (also in the
report for docs/SCENARIOS.md):

==========================  ==========================  =========================
coupling, order             slow clock -> fast hold     fast clock -> slow hold
                            (every k)                   (k = 0, 20, 40, ...)
==========================  ==========================  =========================
gauss-seidel, clock first   20 * ((k + 1) // 20)        k + 1
gauss-seidel, hold first    20 * ((k + 1) // 20)        k
jacobi, either order        20 * (k // 20)              k
==========================  ==========================  =========================
"""
import gc
import json
import logging
import textwrap
from pathlib import Path

import numpy as np
import pytest

from gimbal_actuators import ActuatorModel
from gimbal_cosim.master.execution import Execution
from gimbal_cosim.master.observers import Observer
from gimbal_cosim.master.observers import Recorder
from gimbal_cosim.results.files import read_results_csv, results_array
from gimbal_cosim.runner import load, run_scenario, run_system
from gimbal_cosim.scenario import ScenarioError
from gimbal_environment import EnvironmentModel
from gimbal_plant import PlantModel

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
from conftest import TEST_FMUS  # the test slaves; the mt_dir fixture builds them


@pytest.mark.parametrize("name", list(TEST_FMUS))
def test_test_fmus_are_valid(mt_dir, name):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(mt_dir / f"{name}.fmu")) == []


def write_scenario(tmp_path, mt_dir, body, name="scenario.yaml"):
    """Write a scenario into ``tmp_path``; ``@FMUS@`` stands for the test FMU directory."""
    path = tmp_path / name
    path.write_text(textwrap.dedent(body).lstrip("\n").replace("@FMUS@", str(mt_dir)))
    return path


def run(path):
    """Load, run; ``(result, {column: values}, execution)``."""
    system = load(path)
    result, recorder, execution = run_system(system)
    names, data = results_array(recorder, execution)
    return result, {n: data[:, i] for i, n in enumerate(names)}, execution


def as_ticks(seconds, base):
    """Times in whole base steps; fails unless they are on the grid (to 1e-6 of a step)."""
    x = np.asarray(seconds) / base
    k = np.rint(x)
    assert np.all(np.abs(x - k) < 1e-6), x
    return k.astype(int)


def markers(path):
    """``{instance: [events]}`` from a marker file, after the freed instances are collected.

    The slaves' Python objects sit in reference cycles (pythonfmu's variable
    getters), so ``__del__`` runs at a collection, but only once pythonfmu
    dropped its reference in fmi2FreeInstance.
    """
    gc.collect()
    out = {}
    for line in Path(path).read_text().splitlines():
        inst, what = line.split()
        out.setdefault(inst, []).append(what)
    return out


# ---------------------------------------------------------------- 1. time
def test_base_step_is_the_gcd_and_times_are_exact_products(tmp_path, mt_dir):
    """Steps 3/512 s and 2/512 s (exact in binary): base 1/512 s, every time
    ``start + k / 512`` exactly, and each clock given exactly its own grid."""
    path = write_scenario(tmp_path, mt_dir, """
        start_time: 0.5
        stop_time: 0.6171875          # 0.5 + 60/512
        instances:
          c3: {fmu: @FMUS@/MtClock.fmu, step: 0.005859375}
          c2: {fmu: @FMUS@/MtClock.fmu, step: 0.00390625}
    """)
    result, col, ex = run(path)
    assert result.status == "completed" and ex.stop_tick == 60
    assert ex.system.base_ns == 1_953_125 and ex.base_step == 1 / 512
    k = np.arange(61)
    assert np.array_equal(col["time"], 0.5 + k / 512)
    for name, n in (("c3", 3), ("c2", 2)):
        # row m shows the newest output that belongs to t_m or earlier: that
        # of the step ending at e = n floor(m / n); before the first (e = 0)
        # the initial outputs
        e = n * (k // n)
        started = e >= n
        assert np.array_equal(col[f"{name}.t_start"][started], 0.5 + (e[started] - n) / 512)
        assert np.array_equal(col[f"{name}.t_end"][started], 0.5 + e[started] / 512)
        assert np.array_equal(col[f"{name}.count"], e // n)
        assert np.all(col[f"{name}.t_end"][~started] == 0.5)


def test_decimal_steps_gcd_and_no_step_past_the_stop_time(tmp_path, mt_dir):
    """3 ms and 2 ms: base 1 ms; stop 10 ms. The 3 ms clock is due at 0, 3,
    6, 9 ms but 9 + 3 > 10, so it steps 3 times (last 6 -> 9 ms); the 2 ms
    clock steps 5 times."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.010
        instances:
          c3: {fmu: @FMUS@/MtClock.fmu, step: 0.003}
          c2: {fmu: @FMUS@/MtClock.fmu, step: 0.002}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    assert ex.system.base_ns == 1_000_000 and ex.base_step == 0.001
    # times from integer nanoseconds, formed as libcosim forms them (ns * 1e-9)
    assert np.array_equal(col["time"], np.arange(11) * 1_000_000 * 1e-9)
    base = 0.001
    # recorded at their own time: the 3 ms clock's output of the step 0 -> 3 ms
    # appears from the 3 ms row on, and so on
    assert list(as_ticks(col["c3.t_start"][1:], base)) == [0, 0, 0, 0, 0, 3, 3, 3, 6, 6]
    assert list(col["c3.count"]) == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3]
    assert as_ticks(col["c3.t_end"][-1], base) == 9
    assert list(as_ticks(col["c2.t_start"][1:], base)) == [0, 0, 0, 2, 2, 4, 4, 6, 6, 8]
    assert col["c2.count"][-1] == 5 and as_ticks(col["c2.t_end"][-1], base) == 10


def test_no_drift_after_100000_ticks(tmp_path, mt_dir):
    """Base 1e-4 s for 10 s: the last row is at 100000 * 1e-4 and the last
    step starts at 99999 * 1e-4, products (a running sum would be 9.99989999999)."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 10.0
        instances:
          clock: {fmu: @FMUS@/MtClock.fmu, step: 0.0001}
        record: {interval: 0.5}
    """)
    result, col, ex = run(path)
    assert result.status == "completed" and result.ticks == 100_000
    summed = 0.0
    for _ in range(99_999):
        summed += 1e-4
    assert summed != 99_999 * 1e-4  # the test can tell a sum from a product
    assert col["time"][-1] == 100_000 * 1e-4 == 10.0
    assert col["clock.t_start"][-1] == 99_999 * 1e-4
    assert np.array_equal(col["time"], np.arange(21) * 5000 * 100_000 * 1e-9)  # integer ns * 1e-9
    assert col["clock.count"][-1] == 100_000


# ------------------------------------------------------- 2. multirate sampling
def _ceil(k, n):
    return -(-k // n) * n


SAMPLING = {
    # (clock step, hold step, coupling, order): what the hold sees for its step from tick k (ms)
    ("slow->fast", "gauss-seidel", "clock,hold"): lambda k: 20 * ((k + 1) // 20),
    ("slow->fast", "gauss-seidel", "hold,clock"): lambda k: 20 * ((k + 1) // 20),
    ("slow->fast", "jacobi", "clock,hold"): lambda k: 20 * (k // 20),
    ("slow->fast", "jacobi", "hold,clock"): lambda k: 20 * (k // 20),
    ("fast->slow", "gauss-seidel", "clock,hold"): lambda k: k + 1,
    ("fast->slow", "gauss-seidel", "hold,clock"): lambda k: k,
    ("fast->slow", "jacobi", "clock,hold"): lambda k: k,
    ("fast->slow", "jacobi", "hold,clock"): lambda k: k,
}


def separate(names, *which):
    """``separate_process: true`` for the instances in ``which`` (YAML flow-mapping text)."""
    return {n: (", separate_process: true" if n in which else "") for n in names}


#: Where the instances run: all here; the slow one in a worker process (a slow clock has no
#: inputs, so it runs ahead, gimbal_cosim.master.remote); both in worker processes. Same expectations.
PLACES = {"here": (), "slow apart": ("slow",), "both apart": ("clock", "hold")}


@pytest.mark.parametrize("place", list(PLACES))
@pytest.mark.parametrize("case,coupling,order", list(SAMPLING))
def test_multirate_sampling(tmp_path, mt_dir, case, coupling, order, place):
    """A clock's ``t_end`` (the time its outputs belong to) sampled by a hold.

    slow -> fast: the slow clock's output of the step 20j -> 20j + 20 reaches
    the others at its time, 20j + 20 (Jacobi), or one base step earlier, for
    the fast hold's step 20j + 19 -> 20j + 20 (Gauss-Seidel, either order):
    Jacobi 20 floor(k / 20), Gauss-Seidel 20 floor((k + 1) / 20). fast ->
    slow (hold due at k = 0, 20, 40): Gauss-Seidel clock first gives the
    output of the clock step just taken (k + 1), otherwise the one from the
    end of tick k - 1 (k). The slow hold's own outputs are recorded at their
    time: row m shows its step that ended at 20 floor(m / 20).
    """
    clock_step, hold_step = (0.020, 0.001) if case == "slow->fast" else (0.001, 0.020)
    slow = "clock" if case == "slow->fast" else "hold"
    sep = separate(("clock", "hold"), *[slow if w == "slow" else w for w in PLACES[place]])
    path = write_scenario(tmp_path, mt_dir, f"""
        stop_time: 0.060
        instances:
          clock: {{fmu: @FMUS@/MtClock.fmu, step: {clock_step}{sep["clock"]}}}
          hold: {{fmu: @FMUS@/MtHold.fmu, step: {hold_step}{sep["hold"]}}}
        connections:
          - clock.t_end -> hold.u
        algorithm: {{coupling: {coupling}, order: [{order}]}}
        record: {{signals: [hold.y, hold.t_in, hold.count]}}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    seen = SAMPLING[(case, coupling, order)]
    n = round(hold_step / 0.001)
    m = np.arange(61)
    e = n * (m // n)                           # end tick of the hold step shown in row m
    shown = e >= n
    last = e[shown] - n                        # ... and its start tick
    assert np.all(col["hold.y"][~shown] == -1.0) and np.all(col["hold.count"][~shown] == 0)
    assert list(as_ticks(col["hold.t_in"][shown], 0.001)) == list(last)
    assert list(as_ticks(col["hold.y"][shown], 0.001)) == [seen(k) for k in last]
    assert col["hold.count"][-1] == 60 // n


# ------------------------------------------------------- 3. initialisation
def test_initial_outputs_propagate_along_connections(tmp_path, mt_dir):
    """src (u = 3, k = 1) -> g1 (k = 2) -> g2 (k = 10), listed last to first so
    the topological order matters, and a clock starting at 0.25 s -> g3 (k = 4):
    the first row already shows the propagated initial outputs."""
    path = write_scenario(tmp_path, mt_dir, """
        start_time: 0.25
        stop_time: 0.253
        instances:
          g2: {fmu: @FMUS@/MtGain.fmu, step: 0.001, parameters: {k: 10.0}}
          g1: {fmu: @FMUS@/MtGain.fmu, step: 0.001, parameters: {k: 2.0}}
          src: {fmu: @FMUS@/MtGain.fmu, step: 0.001, start: {u: 3.0}}
          g3: {fmu: @FMUS@/MtGain.fmu, step: 0.001, parameters: {k: 4.0}}
          clock: {fmu: @FMUS@/MtClock.fmu, step: 0.001}
        connections:
          - g1.y -> g2.u
          - src.y -> g1.u
          - clock.t_end -> g3.u
        record: {signals: [src.y, g1.u, g1.y, g2.y, g3.y]}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    assert ex.system.order.index("src") < ex.system.order.index("g1") < ex.system.order.index("g2")
    assert ex.system.order.index("clock") < ex.system.order.index("g3")
    assert col["time"][0] == 0.25
    assert (col["src.y"][0], col["g1.u"][0], col["g1.y"][0], col["g2.y"][0]) == (3.0, 3.0, 6.0, 60.0)
    assert col["g3.y"][0] == 4 * 0.25
    assert list(col["g2.y"]) == [60.0] * 4
    assert col["g3.y"][1] == 4 * (0.25 + 0.001)  # g3 after the clock (Gauss-Seidel)


# ------------------------------------------------------------------ 4. events
def test_events_on_connected_and_unconnected_inputs(tmp_path, mt_dir):
    """h1.u connected to src.y = 3: override 10 from 5 ms, bias +1 (on the
    connected value, replacing the override) from 10 ms, reset from 15 ms.
    h2.u unconnected, start 7: override 1 from 3 ms, bias +0.5 from 6 ms,
    reset from 9 ms back to the start value."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.020
        instances:
          src: {fmu: @FMUS@/MtGain.fmu, step: 0.001, start: {u: 3.0}}
          h1: {fmu: @FMUS@/MtHold.fmu, step: 0.001}
          h2: {fmu: @FMUS@/MtHold.fmu, step: 0.001, start: {u: 7.0}}
        connections:
          - src.y -> h1.u
        events:
          - {time: 0.005, instance: h1, variable: u, action: override, value: 10.0}
          - {time: 0.010, instance: h1, variable: u, action: bias, value: 1.0}
          - {time: 0.015, instance: h1, variable: u, action: reset}
          - {time: 0.003, instance: h2, variable: u, action: override, value: 1.0}
          - {time: 0.006, instance: h2, variable: u, action: bias, value: 0.5}
          - {time: 0.009, instance: h2, variable: u, action: reset}
        record: {signals: [h1.u, h1.y, h2.u, h2.y]}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    h1 = [3.0] * 5 + [10.0] * 5 + [4.0] * 5 + [3.0] * 5     # for the steps from k = 0..19
    h2 = [7.0] * 3 + [1.0] * 3 + [7.5] * 3 + [7.0] * 11
    assert list(col["h1.y"][1:]) == h1 and list(col["h2.y"][1:]) == h2
    # the inputs as given (row m: the value pulled for step m - 1; row 0: after initialisation)
    assert list(col["h1.u"]) == [3.0] + h1
    assert list(col["h2.u"]) == [7.0] + h2


@pytest.mark.parametrize("place", ["here", "clock apart"])
@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_events_on_an_output(tmp_path, mt_dir, coupling, place):
    """clock.t_end (feeding hold.u) overridden to 0.5 from 4 ms, biased by +1
    from 8 ms, reset at 12 ms. The hold sees the manipulated value from the
    step starting at the event time in both couplings; the recorder too
    (from the row after that step); after reset the live value returns.
    Alike with the clock in a worker process, running ahead of the master
    (no inputs): the events act on the outputs here, at their ticks."""
    sep = ", separate_process: true" if place == "clock apart" else ""
    path = write_scenario(tmp_path, mt_dir, f"""
        stop_time: 0.016
        instances:
          clock: {{fmu: @FMUS@/MtClock.fmu, step: 0.001{sep}}}
          hold: {{fmu: @FMUS@/MtHold.fmu, step: 0.001}}
        connections:
          - clock.t_end -> hold.u
        algorithm: {{coupling: {coupling}}}
        events:
          - {{time: 0.004, instance: clock, variable: t_end, action: override, value: 0.5}}
          - {{time: 0.008, instance: clock, variable: t_end, action: bias, value: 1.0}}
          - {{time: 0.012, instance: clock, variable: t_end, action: reset}}
        record: {{signals: [clock.t_end, hold.y]}}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    live = (lambda k: (k + 1) * 1e-3) if coupling == "gauss-seidel" else (lambda k: k * 1e-3)

    def manipulated(k, value):
        return 0.5 if 4 <= k < 8 else value + 1.0 if 8 <= k < 12 else value

    want_hold = [manipulated(k, live(k)) for k in range(16)]
    assert col["hold.y"][1:] == pytest.approx(want_hold, abs=1e-12, rel=0)
    # row m shows the clock's output after step m - 1, manipulated as during that step
    want_clock = [0.0] + [manipulated(m - 1, m * 1e-3) for m in range(1, 17)]
    assert col["clock.t_end"] == pytest.approx(want_clock, abs=1e-12, rel=0)


@pytest.mark.parametrize("place", ["here", "clock apart"])
@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_event_on_a_slow_output_acts_from_its_next_publication(tmp_path, mt_dir, coupling, place):
    """A 20 ms clock feeding a 1 ms hold; its t_end overridden to 0.5 at 30 ms. The
    clock's step 20 -> 40 ms was taken at 20 ms, but its output reaches the hold only
    at 39 ms (Gauss-Seidel, one base step early) or 40 ms (Jacobi) and is read then:
    the override acts on it. The hold sees 0.5 from its step starting at 39 / 40 ms;
    the recorder from row 40."""
    sep = ", separate_process: true" if place == "clock apart" else ""
    path = write_scenario(tmp_path, mt_dir, f"""
        stop_time: 0.060
        instances:
          clock: {{fmu: @FMUS@/MtClock.fmu, step: 0.020{sep}}}
          hold: {{fmu: @FMUS@/MtHold.fmu, step: 0.001}}
        connections:
          - clock.t_end -> hold.u
        algorithm: {{coupling: {coupling}}}
        events:
          - {{time: 0.030, instance: clock, variable: t_end, action: override, value: 0.5}}
        record: {{signals: [clock.t_end, hold.y]}}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    lead = 1 if coupling == "gauss-seidel" else 0
    want_hold = [0.5 if k + lead >= 40 else 20 * ((k + lead) // 20) * 1e-3 for k in range(60)]
    assert col["hold.y"][1:] == pytest.approx(want_hold, abs=1e-12, rel=0)
    want_clock = [0.5 if m >= 40 else 20 * (m // 20) * 1e-3 for m in range(61)]
    assert col["clock.t_end"] == pytest.approx(want_clock, abs=1e-12, rel=0)


def test_outputs_only_recorded_are_read_when_recorded(tmp_path, mt_dir):
    """The clock's t_start feeds the hold (read every step); its t_end and count are only
    recorded, every 5 ms, and read then: the rows are as if read every step (row m
    shows the step that ended at m ms), and the hold sees t_start of every step."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.020
        instances:
          clock: {fmu: @FMUS@/MtClock.fmu, step: 0.001}
          hold: {fmu: @FMUS@/MtHold.fmu, step: 0.001}
        connections:
          - clock.t_start -> hold.u
        record: {interval: 0.005, signals: [clock.t_end, clock.count, hold.y]}
    """)
    result, col, ex = run(path)
    assert result.status == "completed"
    clock = ex.instances["clock"]
    assert clock.live.names == ("t_start",) and set(clock.rec.names) == {"t_end", "count"}
    m = np.arange(0, 21, 5)
    assert list(col["time"]) == pytest.approx(m * 1e-3, abs=1e-15)
    assert list(col["clock.t_end"]) == pytest.approx(m * 1e-3, abs=1e-15)
    assert list(col["clock.count"]) == list(m)
    # Gauss-Seidel, clock first: the hold's step from k - 1 was given t_start of the clock's step k - 1
    assert list(col["hold.y"][1:]) == pytest.approx((m[1:] - 1) * 1e-3, abs=1e-15)


@pytest.mark.parametrize("t_nan,seen", [(0.05, 0.05), (0.053, 0.06)])
def test_a_nan_in_an_output_only_recorded_fails_when_recorded(tmp_path, mt_dir, t_nan, seen):
    """An output nothing is connected to is read (and checked) when the recorder samples
    it: a NaN from 53 ms on is reported at the 60 ms row, the rows before are kept."""
    path = write_scenario(tmp_path, mt_dir, f"""
        stop_time: 0.1
        instances:
          faulty: {{fmu: @FMUS@/MtFaulty.fmu, step: 0.001, parameters: {{t_nan: {t_nan}}}}}
        record: {{interval: 0.01, signals: [faulty.y]}}
    """)
    result, col, ex = run(path)
    assert result.status == "failed"
    assert result.message == f"faulty: output y is nan at t = {seen:.6f} s (after fmi2DoStep)"
    assert len(col["time"]) == round(seen / 0.01) and np.isfinite(col["faulty.y"]).all()


# ------------------------------------------------------- 5. failure handling
FAULTY = """
    stop_time: 0.1
    instances:
      clock: {{fmu: @FMUS@/MtClock.fmu, step: 0.001, parameters: {{marker: {marker}}}}}
      faulty: {{fmu: @FMUS@/MtFaulty.fmu, step: 0.001, parameters: {{marker: {marker}, {params}}}{sep}}}
      hold: {{fmu: @FMUS@/MtHold.fmu, step: 0.001, parameters: {{marker: {marker}}}}}
    connections:
      - faulty.y -> hold.u
"""


#: faulty here, or in a worker process, where (having no inputs) it runs ahead of the master
#: and its failure travels in the stream: the master must report it alike, at its turn.
FAULTY_PLACES = {"here": "", "faulty apart": ", separate_process: true"}


def _faulty_run(tmp_path, mt_dir, params, place="here"):
    marker = tmp_path / "marker.txt"
    path = write_scenario(tmp_path, mt_dir, FAULTY.format(marker=marker, params=params,
                                                          sep=FAULTY_PLACES[place]))
    out = tmp_path / "out"
    outcome = run_scenario(path, out_dir=out, plots=False)
    return outcome, out, marker


def _released_all(marker):
    assert markers(marker) == {name: ["terminate", "free"] for name in ("clock", "faulty", "hold")}


@pytest.mark.parametrize("place", list(FAULTY_PLACES))
def test_nan_output_fails_the_run_naming_instance_variable_time(tmp_path, mt_dir, place):
    outcome, out, marker = _faulty_run(tmp_path, mt_dir, "t_nan: 0.05", place)
    res = outcome.result
    assert res.status == "failed" and not outcome.passed
    assert res.message.startswith("faulty: ") and "output y" in res.message
    assert "nan" in res.message and "t = 0.050000 s" in res.message
    names, data = read_results_csv(out / "results.csv")
    # the step from 49 ms produced the NaN (at 50 ms): rows 0 .. 49 ms
    assert names[0] == "time" and data.shape[0] == 50
    assert data[-1, 0] == pytest.approx(0.049, abs=1e-15)
    assert np.isfinite(data).all()
    assert data[-1, names.index("faulty.y")] == pytest.approx(0.049, abs=1e-15)
    assert json.loads((out / "run.json").read_text())["status"] == "failed"
    _released_all(marker)


def test_nan_initial_output_fails_naming_initialisation(tmp_path, mt_dir):
    """A NaN initial output: failed before any row, the message says it came
    from initialisation (not from a doStep that never happened)."""
    outcome, out, marker = _faulty_run(tmp_path, mt_dir, "t_nan: 0.0")
    res = outcome.result
    assert res.status == "failed" and res.ticks == 0
    assert res.message == "faulty: output y is nan at t = 0.000000 s (after fmi2ExitInitializationMode)"
    names, data = read_results_csv(out / "results.csv")
    assert names[:2] == ["time", "clock.t_start"] and data.shape[0] == 0
    _released_all(marker)


@pytest.mark.parametrize("place", list(FAULTY_PLACES))
def test_refused_step_fails_the_run_naming_fmi2DoStep(tmp_path, mt_dir, place):
    outcome, out, marker = _faulty_run(tmp_path, mt_dir, "t_discard: 0.03", place)
    res = outcome.result
    assert res.status == "failed"
    assert res.message.startswith("faulty: fmi2DoStep returned discard at t = 0.030000 s")
    assert "refused on purpose" in res.message                  # the FMU's own error message
    names, data = read_results_csv(out / "results.csv")
    # the step from 29 to 30 ms was taken, the one from 30 ms refused: rows 0 .. 30 ms
    assert data.shape[0] == 31 and data[-1, 0] == pytest.approx(0.030, abs=1e-15)
    _released_all(marker)


@pytest.mark.parametrize("place", list(FAULTY_PLACES))
def test_warning_is_logged_and_the_run_goes_on(tmp_path, mt_dir, caplog, place):
    caplog.set_level(logging.WARNING, logger="gimbal_cosim")
    outcome, out, marker = _faulty_run(tmp_path, mt_dir, "t_warn: 0.02", place)
    assert outcome.result.status == "completed" and outcome.result.ticks == 100
    warnings = [r for r in caplog.records if r.name == "gimbal_cosim" and r.levelno == logging.WARNING]
    assert len(warnings) == 1
    assert "[faulty]" in warnings[0].getMessage()
    assert "warning on purpose at t = 0.020000 s" in warnings[0].getMessage()
    _released_all(marker)


# ------------------------------------------------------------------ 6. Ctrl-C
class _CtrlC(Observer):
    def __init__(self, at):
        self.at = at

    def stepped(self, execution, tick):
        if tick == self.at:
            raise KeyboardInterrupt


def test_ctrl_c_interrupts_frees_and_keeps_rows(tmp_path, mt_dir):
    marker = tmp_path / "marker.txt"
    path = write_scenario(tmp_path, mt_dir, f"""
        stop_time: 0.1
        instances:
          clock: {{fmu: @FMUS@/MtClock.fmu, step: 0.001, parameters: {{marker: {marker}}}}}
          hold: {{fmu: @FMUS@/MtHold.fmu, step: 0.001, parameters: {{marker: {marker}}}}}
        connections:
          - clock.t_end -> hold.u
    """)
    system = load(path)
    execution = Execution(system)
    recorder = Recorder(system.recorded, 1)
    execution.add_observer(recorder)
    execution.add_observer(_CtrlC(30))
    result = execution.run()
    assert result.status == "interrupted" and "t = 0.030000 s" in result.message
    assert result.ticks == 30
    names, data = results_array(recorder, execution)
    assert data.shape[0] == 31 and data[-1, 0] == pytest.approx(0.030, abs=1e-15)
    assert data[-1, names.index("clock.count")] == 30
    assert markers(marker) == {"clock": ["terminate", "free"], "hold": ["terminate", "free"]}


# ------------------------------------------------------- 7. scenario validation
def _line(text, tag):
    """1-based line of the line tagged ``#@tag``."""
    hits = [i + 1 for i, line in enumerate(text.splitlines()) if line.rstrip().endswith(f"#@{tag}")]
    assert len(hits) == 1, tag
    return hits[0]


def _problems(path):
    with pytest.raises(ScenarioError) as err:
        load(path)
    return err.value


def _assert_reported(err, path, text, expected):
    """Each ``(tag, field, fragment)`` is one problem at the tagged line, and nothing else."""
    got = [(Path(p.where[0]).name, p.where[1], p.field, p.message) for p in err.problems]
    for tag, fld, fragment in expected:
        line = _line(text, tag)
        hit = [g for g in got if g[1] == line and g[2] == fld and fragment in g[3]]
        assert len(hit) == 1, f"{tag}: line {line} {fld!r} ~ {fragment!r} not in\n" + "\n".join(map(str, got))
        assert hit[0][0] == path.name
        assert f"{path}:{line}: {fld}: " in str(err)            # file:line: field: in the message
    assert len(got) == len(expected), "\n".join(map(str, got))


STRUCTURE_PROBLEMS = """
    description: bad on purpose
    stop_time: 0.1
    colour: blue                               #@top
    instances:
      clock:
        fmu: @FMUS@/MtClock.fmu
        step: 0.003                            #@step
        steps: 3                               #@inst
      ghost:
        fmu: NoSuch.fmu                        #@fmu
        step: 0.002
    algorithm:
      base_step: 0.002
    events:
      - time: 0.5                              #@event
        instance: clock
        variable: t_end
        value: 1.0
    expect:
      metrics:
        - metric: no_such_metric               #@metric
          signal: clock.t_end
          max: 1.0
    description: twice                         #@dup
"""

STRUCTURE_EXPECTED = [
    ("top", "colour", "unknown key"),
    ("inst", "instances.clock.steps", "unknown key"),
    ("fmu", "instances.ghost.fmu", "FMU not found"),
    ("step", "instances.clock.step", "not an integer multiple of the base step 0.002"),
    ("event", "events[0].time", "outside the run"),
    ("metric", "expect.metrics[0].metric", "unknown metric 'no_such_metric'"),
    ("dup", "description", "duplicate key"),
]

WIRING_PROBLEMS = """
    stop_time: 0.1
    instances:
      clock: {fmu: @FMUS@/MtClock.fmu, step: 0.001}
      hold: {fmu: @FMUS@/MtHold.fmu, step: 0.001}
      g:
        fmu: @FMUS@/MtGain.fmu
        step: 0.001
        start:
          k: 2.0                               #@start
      g2: {fmu: @FMUS@/MtGain.fmu, step: 0.001}
    connections:
      - clock.no_such -> g.u                   #@unknown
      - clock.t_end -> hold.y                  #@outout
      - clock.t_start -> hold.u
      - clock.t_end -> hold.u                  #@twice
      - clock.steps -> g2.u                    #@type
    events:
      - {time: 0.01, instance: hold, variable: nope, value: 1.0}   #@evvar
"""

WIRING_EXPECTED = [
    ("start", "instances.g.start.k", "is a parameter; set it under 'parameters'"),
    ("unknown", "connections[0] (clock.no_such -> g.u)", "MtClock.fmu (instance clock) has no variable 'no_such'"),
    ("outout", "connections[1] (clock.t_end -> hold.y)", "target hold.y is an output, not an input"),
    ("twice", "connections[3] (clock.t_end -> hold.u)", "input hold.u is already driven by clock.t_start"),
    ("type", "connections[4] (clock.steps -> g2.u)", "type mismatch: Integer -> Real"),
    ("evvar", "events[0].variable", "MtHold.fmu (instance hold) has no variable 'nope'"),
]


def test_validation_reports_every_structural_problem_with_file_and_line(tmp_path, mt_dir):
    path = write_scenario(tmp_path, mt_dir, STRUCTURE_PROBLEMS, "structure.yaml")
    text = path.read_text()
    _assert_reported(_problems(path), path, text, STRUCTURE_EXPECTED)


def test_validation_reports_every_wiring_problem_with_file_and_line(tmp_path, mt_dir):
    path = write_scenario(tmp_path, mt_dir, WIRING_PROBLEMS, "wiring.yaml")
    text = path.read_text()
    _assert_reported(_problems(path), path, text, WIRING_EXPECTED)


def test_validation_reports_structural_and_wiring_problems_together(tmp_path, mt_dir):
    body = WIRING_PROBLEMS + "    colour: blue                               #@top\n"
    path = write_scenario(tmp_path, mt_dir, body, "both.yaml")
    text = path.read_text()
    _assert_reported(_problems(path), path, text, WIRING_EXPECTED + [("top", "colour", "unknown key")])


def test_fmu_dir_supplies_fmus_the_scenario_path_lacks(tmp_path, mt_dir):
    """runner.load(fmu_dir=...) takes each FMU of that file name from fmu_dir:
    also when the path in the scenario does not exist (a tree without fmus/)."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.01
        instances:
          clock: {fmu: not_built/MtClock.fmu, step: 0.001}
    """)
    system = load(path, fmu_dir=mt_dir)
    assert system.instances["clock"].spec.fmu == mt_dir / "MtClock.fmu"


# ------------------------------------------------------- 8. the standard system
def test_standard_system_equals_a_hand_written_loop(tmp_path, fmu_dir):
    """scenarios/systems/standard.yaml on the freshly built project FMUs, calm
    sea (preset zero), torque commands overridden and a bias on a connected
    output: the master's every recorded value equals the plain models coupled
    by hand in the same Gauss-Seidel order (environment, actuators, plant)."""
    standard = REPO / "scenarios/systems/standard.yaml"
    # fmu: overridden with absolute paths too, so a tree without fmus/ works
    path = tmp_path / "standard_zero.yaml"
    path.write_text(textwrap.dedent(f"""
        include: {standard}
        stop_time: 0.5
        instances:
          environment: {{fmu: {fmu_dir}/Environment.fmu, parameters: {{preset: zero}}}}
          actuators: {{fmu: {fmu_dir}/Actuators.fmu}}
          plant: {{fmu: {fmu_dir}/GimbalPlant.fmu}}
        events:
          - {{time: 0.05, instance: actuators, variable: torque_cmd_outer, action: override, value: 3.0}}
          - {{time: 0.1, instance: actuators, variable: torque_cmd_inner, action: override, value: -1.5}}
          - {{time: 0.2, instance: actuators, variable: tau_inner, action: bias, value: 0.2}}
          - {{time: 0.3, instance: actuators, variable: torque_cmd_outer, action: reset}}
          - {{time: 0.4, instance: actuators, variable: tau_inner, action: reset}}
    """))
    system = load(path, fmu_dir=fmu_dir)
    assert system.order == ["environment", "actuators", "plant"]
    result, recorder, execution = run_system(system)
    assert result.status == "completed"
    names, data = results_array(recorder, execution)

    from gimbal_actuators import OUTPUT_NAMES as ACT_OUT
    from gimbal_environment import OUTPUT_NAMES as ENV_OUT
    from gimbal_plant import OUTPUT_NAMES as PLANT_OUT

    env, act, plant = EnvironmentModel({"preset": "zero"}), ActuatorModel(), PlantModel()
    ye, ya = env.observe(0.0), act.y
    yp = plant.observe(0.0, (ya[0], ya[1]) + ye)
    rows = [(0.0,) + ye + ya + yp]
    dt = 1e-3
    for k in range(500):
        t = k * dt
        cmd_o = 3.0 if 50 <= k < 300 else 0.0
        cmd_i = -1.5 if k >= 100 else 0.0
        ye = env.step(t, dt)
        ya = list(act.step(t, dt, (cmd_o, cmd_i) + yp[:4]))
        if 200 <= k < 400:
            ya[1] += 0.2                      # what the plant and the recorder see
        yp = plant.step(t, dt, (ya[0], ya[1]) + ye)
        rows.append(((k + 1) * dt,) + tuple(ye) + tuple(ya) + tuple(yp))
    want = np.array(rows)
    want_names = (["time"] + [f"environment.{n}" for n in ENV_OUT] + [f"actuators.{n}" for n in ACT_OUT]
                  + [f"plant.{n}" for n in PLANT_OUT])
    assert sorted(names) == sorted(want_names)
    got = data[:, [names.index(n) for n in want_names]]
    assert got.shape == want.shape
    err = np.abs(got - want) / (1e-12 + 1e-12 * np.abs(want))
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= 1.0, f"{want_names[worst[1]]} at row {worst[0]}: {got[worst]} vs {want[worst]}"
    assert abs(want[-1, want_names.index("plant.eta")]) > 1e-3     # the torque moved the gimbal
    assert np.any(want[:, want_names.index("actuators.tau_inner")] != 0.0)


# ------------------------------------------------------------ derived signals
def test_derived_signals_are_columns_checked_and_plotted(tmp_path, mt_dir):
    """``derived.step = clock.t_end - clock.t_start`` is the communication step (0.002 s
    by construction of MtClock), written to results.csv and judged like any signal."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.02
        instances:
          clock: {fmu: @FMUS@/MtClock.fmu, step: 0.002}
        derived:
          - {name: step_ms, function: difference, args: {a: clock.t_end, b: clock.t_start}, scale: 1000.0, unit: ms}
        expect:
          metrics:
            - {metric: peak, signal: derived.step_ms, t_from: 0.002, min: 1.999999, max: 2.000001}
        plots:
          - {title: step, signals: [derived.step_ms], file: step.png}
    """)
    outcome = run_scenario(path, out_dir=tmp_path / "out")
    assert outcome.passed, [(c.label, c.value) for c in outcome.checks]
    names, data = read_results_csv(tmp_path / "out/results.csv")
    col = names.index("derived.step_ms")
    assert np.allclose(data[1:, col], 2.0, atol=1e-9)
    assert outcome.checks[0].unit == "ms"
    assert (tmp_path / "out/step.png").is_file()


DERIVED_PROBLEMS = """
    stop_time: 0.01
    instances:
      clock: {fmu: @FMUS@/MtClock.fmu, step: 0.001}
    record:
      signals: [clock.t_end]
    derived:
      - {name: d1, function: no_such, args: {a: clock.t_end}}                  #@func
      - {name: d2, function: difference, args: {a: clock.t_end, c: clock.t_end}} #@arg
      - {name: d3, function: angle_between, args: {a: [clock.t_end, clock.t_end], b: [clock.t_end, clock.t_end, clock.t_end]}} #@vec
      - {name: d4, function: difference, args: {a: clock.t_end, b: clock.t_start}} #@unrec
      - {name: d4, function: difference, args: {a: clock.t_end, b: clock.t_end}}   #@dup
    expect:
      metrics:
        - {metric: peak, signal: derived.nope, max: 1.0}                       #@undef
"""


def test_derived_problems_are_reported_together(tmp_path, mt_dir):
    path = write_scenario(tmp_path, mt_dir, DERIVED_PROBLEMS, "derived.yaml")
    text = path.read_text()
    _assert_reported(_problems(path), path, text, [
        ("func", "derived[0].function", "unknown function 'no_such'"),
        ("arg", "derived[1].args.c", "takes no argument 'c'"),
        ("arg", "derived[1].args.b", "missing"),
        ("vec", "derived[2].args.a", "list of three"),
        ("unrec", "derived[3].args.b", "clock.t_start is not recorded"),
        ("dup", "derived[4].name", "defined twice"),
        ("undef", "expect.metrics[0].signal", "no derived signal 'nope'"),
    ])


def test_xy_plots_and_the_output_directory_placeholder(tmp_path, mt_dir):
    """A plot with ``x`` draws signals against signals; ``${out}`` in a string parameter
    becomes the run's output directory (MtClock writes its marker file there), or ""
    without one."""
    path = write_scenario(tmp_path, mt_dir, """
        stop_time: 0.01
        instances:
          clock: {fmu: @FMUS@/MtClock.fmu, step: 0.002, parameters: {marker: "${out}/marker.txt"}}
        plots:
          - {title: xy, signals: [clock.t_end], x: clock.t_start, equal_axes: true, file: xy.png}
          - {title: bad, signals: [clock.t_end, clock.count], x: [clock.t_start], file: bad.png}   #@x
    """)
    text = path.read_text()
    _assert_reported(_problems(path), path, text, [("x", "plots[1].x", "one per entry of signals")])
    path.write_text("\n".join(line for line in text.splitlines() if "#@x" not in line) + "\n")
    out = tmp_path / "out"
    outcome = run_scenario(path, out_dir=out)
    assert outcome.result.ok and (out / "xy.png").is_file()
    assert "clock" in markers(out / "marker.txt")
    system = load(path)
    from gimbal_cosim.runner import substitute_out_dir
    substitute_out_dir(system, None)
    assert system.scenario.instances["clock"].parameters["marker"][0] == ""
