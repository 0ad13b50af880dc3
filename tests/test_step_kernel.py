"""The step kernel (gimbal_cosim.master.step_kernel): spans of base steps taken in C
give the run the Python loop gives, bit for bit, and stop where a call fails with
the Python loop's error.

Each case runs twice, with the kernel and with ``GIMBAL_COSIM_STEP_KERNEL=0``
(every tick in Python), and compares everything a run leaves: every recorded
value's bits, the status and the message. The cases cover what a span must
leave out or stop at: both sweeps (Gauss-Seidel, Jacobi), a slower instance
(its due ticks and its publications), events (the manipulator's ticks), record
ticks off the slower instance's period, Real and Integer connections, and
failures inside a span (NaN output, refused step). That the kernel did take
the spans is counted, so that the comparison is not of the Python loop with itself.
"""
import textwrap

import numpy as np
import pytest

from gimbal_cosim import REPO_ROOT
from gimbal_cosim.master import step_kernel
from gimbal_cosim.master.execution import Execution
from gimbal_cosim.master.manipulators import EventPlayer
from gimbal_cosim.master.observers import Observer, Recorder
from gimbal_cosim.runner import load

pytestmark = pytest.mark.skipif(not step_kernel.available(), reason="the step kernel is not built (no C compiler "
                                "when the project was installed): the Python loop takes every tick")

#: clock (1 ms) -> hold (1 ms) -> gain (5 ms), Real and Integer connections, events (bias,
#: override, reset) on Real and Integer inputs and outputs of the 1 ms instances and on the
#: slower one, rows every 3 ms.
MULTIRATE = """
    stop_time: 0.2
    instances:
      clock: {fmu: @FMUS@/MtClock.fmu, step: 0.001}
      hold: {fmu: @FMUS@/MtHold.fmu, step: 0.001}
      gain: {fmu: @FMUS@/MtGain.fmu, step: 0.005, parameters: {k: 3.0}}
    connections:
      - clock.t_end -> hold.u
      - clock.steps -> hold.n_in
      - hold.y -> gain.u
    algorithm: {coupling: @COUPLING@}
    events:
      - {time: 0.031, instance: hold, variable: u, action: bias, value: 0.5}
      - {time: 0.047, instance: hold, variable: u, action: reset}
      - {time: 0.080, instance: clock, variable: t_end, action: override, value: -1.0}
      - {time: 0.093, instance: clock, variable: t_end, action: reset}
      - {time: 0.121, instance: gain, variable: u, action: bias, value: 2.0}
      - {time: 0.150, instance: hold, variable: n_in, action: bias, value: 100}
      - {time: 0.170, instance: hold, variable: n_in, action: reset}
      - {time: 0.180, instance: clock, variable: steps, action: override, value: 7}
    record: {interval: 0.003, signals: [clock.t_end, clock.steps, hold.y, hold.t_in, hold.n, gain.y]}
"""

#: clock, faulty -> hold, all 1 ms, in this process (faulty.y is read after every step, as
#: it is connected); the fault inside a span (rows every 10 ms).
FAULTY = """
    stop_time: 0.1
    instances:
      clock: {fmu: @FMUS@/MtClock.fmu, step: 0.001}
      faulty: {fmu: @FMUS@/MtFaulty.fmu, step: 0.001, parameters: {@FAULT@: @AT@}}
      hold: {fmu: @FMUS@/MtHold.fmu, step: 0.001}
    connections:
      - faulty.y -> hold.u
    algorithm: {coupling: @COUPLING@}
    record: {interval: 0.01, signals: [clock.t_end, faulty.y]}
"""


def write(tmp_path, body, **subst):
    text = textwrap.dedent(body).lstrip("\n")
    for key, value in subst.items():
        text = text.replace(f"@{key}@", str(value))
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    return path


class Spans:
    """Counts the ticks the kernel took (a wrapper around StepKernel.run)."""

    def __init__(self, monkeypatch):
        self.ticks = 0
        self.spans = []
        run = step_kernel.StepKernel.run

        def counted(kernel, k0, k1):
            self.spans.append((k0, k1))
            self.ticks += k1 - k0
            return run(kernel, k0, k1)
        monkeypatch.setattr(step_kernel.StepKernel, "run", counted)


def execute_recorder(path, monkeypatch, kernel, *observers, every=None):
    """``(result, recorder, execution)`` of a run with the scenario's recorder (every ``every`` steps, or at
    its interval), events and ``observers``."""
    monkeypatch.setenv(step_kernel.ENVIRONMENT, "1" if kernel else "0")
    system = load(path)
    ex = Execution(system)
    rec = Recorder(system.recorded, every or round(system.scenario.record_interval / ex.base_step))
    ex.add_observer(rec)
    for obs in observers:
        ex.add_observer(obs)
    ex.add_manipulator(EventPlayer(system.scenario.events))
    return ex.run(), rec, ex


def execute(path, monkeypatch, kernel, *observers, every=None):
    """``(result, rows, execution)``: :func:`execute_recorder`, the recorder's rows."""
    result, rec, ex = execute_recorder(path, monkeypatch, kernel, *observers, every=every)
    return result, rec.rows, ex


def same_bits(rows_a, rows_b):
    a, b = np.array(rows_a, dtype=float), np.array(rows_b, dtype=float)
    return a.shape == b.shape and a.view(np.int64).tolist() == b.view(np.int64).tolist()


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_a_multirate_run_with_events_is_the_same_with_the_kernel(tmp_path, mt_dir, monkeypatch, coupling):
    path = write(tmp_path, MULTIRATE, FMUS=mt_dir, COUPLING=coupling)
    spans = Spans(monkeypatch)
    plain, plain_rows, _ = execute(path, monkeypatch, False)
    assert plain.ok, plain.message
    assert spans.ticks == 0
    fast, fast_rows, ex = execute(path, monkeypatch, True)
    assert fast.ok, fast.message
    assert same_bits(plain_rows, fast_rows)
    # the kernel took ticks 1-3 of every 5 (the gain is due at 0 and publishes from 4 with
    # Gauss-Seidel, at 5 with Jacobi), also while the bias (ticks 31-46) and the override
    # (80-92) are in force: it applies them itself
    assert spans.ticks >= 0.55 * ex.stop_tick
    assert any(31 <= k0 < 46 for k0, _ in spans.spans) and any(80 <= k0 < 92 for k0, _ in spans.spans)
    # the Integer connection went through it too: hold.n is clock.steps of the step before
    # (Jacobi) or of the same tick (Gauss-Seidel, clock first)
    ticks, n = np.array(fast_rows)[:, 0], np.array(fast_rows)[:, 5]
    given = ticks - (coupling == "jacobi")          # clock.steps when hold took it
    given = np.where((ticks > 150) & (ticks <= 170), given + 100, given)   # the bias on n_in
    given = np.where(ticks > 180 + (coupling == "jacobi"), 7, given)         # the override of steps
    assert n[0] == -1 and n[1:].tolist() == given[1:].tolist()


def test_every_tick_an_observer_needs_is_one_it_sees(tmp_path, mt_dir, monkeypatch):
    """An observer that does not say which ticks it needs sees every one (the kernel then
    takes one tick at a time); one that names its ticks sees those, and the run is the same."""

    class Every(Observer):
        def __init__(self):
            self.ticks = []

        def stepped(self, execution, tick):
            self.ticks.append(tick)

    class Some(Every):
        def next_needed(self, tick):
            return -(-tick // 7) * 7

    path = write(tmp_path, MULTIRATE, FMUS=mt_dir, COUPLING="gauss-seidel")
    every, some = Every(), Some()
    _, rows_a, ex = execute(path, monkeypatch, True, every)
    assert every.ticks == list(range(1, ex.stop_tick + 1))
    _, rows_b, _ = execute(path, monkeypatch, True, some)
    assert set(range(7, ex.stop_tick + 1, 7)) <= set(some.ticks)
    assert same_bits(rows_a, rows_b)


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("fault, at, message", [
    ("t_nan", 0.0437, "faulty: output y is nan at t = 0.044000 s (after fmi2DoStep)"),
    ("t_discard", 0.043, "faulty: fmi2DoStep returned discard at t = 0.043000 s: step from t = 0.043000 s "
                         "refused on purpose"),
])
def test_a_failure_inside_a_span_is_the_python_loops(tmp_path, mt_dir, monkeypatch, coupling, fault, at, message):
    """MtFaulty's NaN output from the step ending at 43.7 ms on (the step from 43 ms ends at 44),
    or its step from 43 ms refused: the same message, status, tick and rows either way."""
    path = write(tmp_path, FAULTY, FMUS=mt_dir, COUPLING=coupling, FAULT=fault, AT=at)
    spans = Spans(monkeypatch)
    plain, plain_rows, plain_ex = execute(path, monkeypatch, False)
    fast, fast_rows, fast_ex = execute(path, monkeypatch, True)
    assert spans.ticks > 0 and any(k0 <= 43 < k1 for k0, k1 in spans.spans)   # it failed in a span
    assert (fast.status, fast.message) == (plain.status, plain.message) == ("failed", message)
    assert fast_ex.tick == plain_ex.tick == 43 and fast.ticks == plain.ticks
    assert same_bits(plain_rows, fast_rows)


def test_the_standard_closed_loop_is_the_same_with_the_kernel(tmp_path, monkeypatch):
    """The native standard system (environment, actuators, plant, controller at 1 kHz): 0.5 s
    of the PI step scenario, every recorded value's bits."""
    path = tmp_path / "short.yaml"
    path.write_text(f"include: [{REPO_ROOT / 'scenarios/pi_step_outer_0p5.yaml'}]\nstop_time: 0.5\n")
    spans = Spans(monkeypatch)
    plain, plain_rows, _ = execute(path, monkeypatch, False, every=1)
    fast, fast_rows, ex = execute(path, monkeypatch, True, every=1)
    assert plain.ok and fast.ok, (plain.message, fast.message)
    assert spans.ticks > 0
    assert same_bits(plain_rows, fast_rows)


# ------------------------------------------------------------------ the recorder's samples in the kernel
def _kernel_sampled(rec):
    """The kernel took samples for ``rec``."""
    return rec._kernel_last > 0


@pytest.mark.parametrize("every", [1, 2, 7])
def test_the_kernel_samples_the_recorder_as_the_python_loop_does(tmp_path, monkeypatch, every):
    """The standard closed loop recording Reals only (outputs read after each step and outputs read only
    for the recorder): the kernel takes the samples within its spans, every row the same bits, and the
    spans are then longer than a record interval."""
    path = tmp_path / "short.yaml"
    path.write_text(f"include: [{REPO_ROOT / 'scenarios/stabilise_rough_sea.yaml'}]\nstop_time: 2.0\n")
    spans = Spans(monkeypatch)
    plain, plain_rec, _ = execute_recorder(path, monkeypatch, False, every=every)
    fast, fast_rec, ex = execute_recorder(path, monkeypatch, True, every=every)
    assert plain.ok and fast.ok, (plain.message, fast.message)
    assert not _kernel_sampled(plain_rec) and _kernel_sampled(fast_rec)
    assert len(fast_rec.rows) == ex.stop_tick // every + 1
    assert same_bits(plain_rec.rows, fast_rec.rows)
    assert max(k1 - k0 for k0, k1 in spans.spans) > 100 * every
    assert max(k1 - k0 for k0, k1 in spans.spans) <= step_kernel.SAMPLE_CAPACITY * every


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_the_kernel_samples_beside_a_slower_instance_and_events(tmp_path, mt_dir, monkeypatch, coupling):
    """MULTIRATE's run recording its Reals the kernel can sample (the 1 ms instances' outputs and the
    slower one's input): the same rows, sampled in the spans."""
    body = MULTIRATE.replace("signals: [clock.t_end, clock.steps, hold.y, hold.t_in, hold.n, gain.y]",
                             "signals: [clock.t_end, hold.y, hold.t_in, gain.u]")
    path = write(tmp_path, body, FMUS=mt_dir, COUPLING=coupling)
    plain, plain_rec, _ = execute_recorder(path, monkeypatch, False, every=3)
    fast, fast_rec, _ = execute_recorder(path, monkeypatch, True, every=3)
    assert plain.ok and fast.ok, (plain.message, fast.message)
    assert _kernel_sampled(fast_rec)
    assert same_bits(plain_rec.rows, fast_rec.rows)


def test_a_recorder_of_a_slower_instances_output_samples_in_python(tmp_path, mt_dir, monkeypatch):
    """An output read only for the recorder from a slower instance (not in the kernel) or an Integer:
    the recorder samples in Python, the rows the same."""
    path = write(tmp_path, MULTIRATE, FMUS=mt_dir, COUPLING="gauss-seidel")
    plain, plain_rec, _ = execute_recorder(path, monkeypatch, False, every=3)
    fast, fast_rec, _ = execute_recorder(path, monkeypatch, True, every=3)
    assert not _kernel_sampled(fast_rec)
    assert same_bits(plain_rec.rows, fast_rec.rows)


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_a_sample_whose_read_fails_fails_as_in_the_python_loop(tmp_path, mt_dir, monkeypatch, coupling):
    """MtFaulty's y, NaN from 43.7 ms, recorded but connected to nothing: read only when sampled (every
    10 ms), so the run fails at the sample of 50 ms, as the Python loop's recorder finds it; the kernel
    stops its span there and leaves the sample to Python: the same message, tick and rows."""
    body = FAULTY.replace("      - faulty.y -> hold.u\n", "      - clock.t_end -> hold.u\n").replace(
        "signals: [clock.t_end, faulty.y]", "signals: [hold.u, faulty.y]")
    path = write(tmp_path, body, FMUS=mt_dir, COUPLING=coupling, FAULT="t_nan", AT=0.0437)
    plain, plain_rec, plain_ex = execute_recorder(path, monkeypatch, False, every=10)
    fast, fast_rec, fast_ex = execute_recorder(path, monkeypatch, True, every=10)
    assert _kernel_sampled(fast_rec)
    message = "faulty: output y is nan at t = 0.050000 s (after fmi2DoStep)"
    assert (fast.status, fast.message) == (plain.status, plain.message) == ("failed", message)
    assert fast_ex.tick == plain_ex.tick and fast.ticks == plain.ticks
    assert same_bits(plain_rec.rows, fast_rec.rows) and len(fast_rec.rows) == 5


def test_a_failed_step_inside_a_span_keeps_the_samples_before_it(tmp_path, mt_dir, monkeypatch):
    """A refused step at 43 ms inside a span the kernel samples in: the rows of 0-40 ms are kept."""
    path = write(tmp_path, FAULTY.replace("signals: [clock.t_end, faulty.y]", "signals: [hold.u, faulty.y]"),
                 FMUS=mt_dir, COUPLING="gauss-seidel", FAULT="t_discard", AT=0.043)
    plain, plain_rec, _ = execute_recorder(path, monkeypatch, False, every=10)
    fast, fast_rec, _ = execute_recorder(path, monkeypatch, True, every=10)
    assert _kernel_sampled(fast_rec) and fast.status == plain.status == "failed"
    assert [r[0] for r in fast_rec.rows] == [0, 10, 20, 30, 40]
    assert same_bits(plain_rec.rows, fast_rec.rows)
