"""Every FMI 2.0 type through the master, with the Modelica Reference FMUs.

The Reference FMUs are the FMI standard's own test FMUs (nobody here wrote
them). Their behaviour, from their sources (modelica/Reference-FMUs):

* Feedthrough copies each input to the output of the same type
  (``Float64_continuous_input -> Float64_continuous_output``, ``Int32``,
  ``Boolean``, ``String``, ``Enumeration``), at once, also in
  initialisation mode. Start values: 0, 0, false, ``"Set me!"``, 1; its
  Enumeration type ``Option`` has the items ``Option 1`` (1) and ``Option 2`` (2).
* Stair's Integer output ``counter`` starts at 1 and counts the seconds: it
  is ``1 + floor(t)`` after a step that ends at ``t``.
* Dahlquist: ``der(x) = -k x``, x(0) = 1, integrated by the FMU itself.

They live outside the repository (../shared/reference-fmus); where they are
absent these tests skip. The expected tables below are worked out by hand
from those behaviours and the sampling rules of docs/SCENARIOS.md (row m
holds the values after the step m-1 -> m; an event at tick k applies before
the step from k; jacobi gives an instance the outputs valid at the start of
its step, gauss-seidel those one base step later when the producer runs first).
"""
import csv
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

from gimbal_cosim.master.execution import Execution
from gimbal_cosim.master.manipulators import EventPlayer
from gimbal_cosim.master.observers import Recorder
from gimbal_cosim.results.files import read_results_csv
from gimbal_cosim.runner import load, run_scenario
from gimbal_cosim.scenario import ScenarioError

from shared_tools import REFERENCE_FMUS as REF  # noqa: E402  (outside the repository: tests/shared_tools.py)

REPO = Path(__file__).resolve().parents[1]

needs_reference_fmus = pytest.mark.skipif(
    not (REF / "Feedthrough.fmu").is_file(),
    reason=f"the Modelica Reference FMUs are not at {REF} (../shared/reference-fmus; set GIMBAL_SHARED): "
           "these tests need Feedthrough.fmu, Stair.fmu and Dahlquist.fmu")

TYPES = ("Float64_continuous", "Int32", "Boolean", "String", "Enumeration")

# Feedthrough's inputs: start values S, then as the events of CHAIN set them.
S = (0.0, 0, 0, "Set me!", 1)
A = (2.5, 7, 1, "four", 2)        # tick 4: override every input
B = (0.5, -3, 0, "six", 1)        # tick 6: bias 0.5 and -3 on the numbers (on 0), override the others
#: What ``src`` is given for its step from tick j (the events at ticks <= j):
#: S before 4, A at 4 and 5, B at 6 and 7, S again from the resets at 8.
SRC_ROWS = [S, S, S, S, S, A, A, B, B, S, S, S, S]   # src's outputs in rows 0..12 (row m: input of step m-1)
#: dst (step 4 ms) is given at k = 0, 4, 8 src's output valid at t_k (jacobi: rows 0, 4, 8 of
#: SRC_ROWS: S, S, B) or at t_{k+1} (gauss-seidel, src first: rows 1, 5, 9: S, A, S); its
#: output of the step from k shows in rows k+4 .. k+7, its initial outputs (S) in rows 0..3.
DST_ROWS = {"jacobi": [S] * 12 + [B],
            "gauss-seidel": [S] * 8 + [A] * 4 + [S]}

CHAIN = """
    stop_time: 0.012
    algorithm: {{coupling: {coupling}}}
    instances:
      src: {{fmu: {ref}/Feedthrough.fmu, step: 0.001{src_process}}}
      dst: {{fmu: {ref}/Feedthrough.fmu, step: 0.004{dst_process}}}
    connections:
{connections}
    events:
      - {{time: 0.004, instance: src, variable: Float64_continuous_input, action: override, value: 2.5}}
      - {{time: 0.004, instance: src, variable: Int32_input, action: override, value: 7}}
      - {{time: 0.004, instance: src, variable: Boolean_input, action: override, value: true}}
      - {{time: 0.004, instance: src, variable: String_input, action: override, value: four}}
      - {{time: 0.004, instance: src, variable: Enumeration_input, action: override, value: Option 2}}
      - {{time: 0.006, instance: src, variable: Float64_continuous_input, action: bias, value: 0.5}}
      - {{time: 0.006, instance: src, variable: Int32_input, action: bias, value: -3}}
      - {{time: 0.006, instance: src, variable: Boolean_input, action: override, value: false}}
      - {{time: 0.006, instance: src, variable: String_input, action: override, value: six}}
      - {{time: 0.006, instance: src, variable: Enumeration_input, action: override, value: 1}}
{resets}
    record:
      signals: [{signals}]
"""


def chain_scenario(tmp_path, coupling, separate=(), name="chain.yaml"):
    conns = "\n".join(f"      - src.{t}_output -> dst.{t}_input" for t in TYPES)
    resets = "\n".join(f"      - {{time: 0.008, instance: src, variable: {t}_input, action: reset}}" for t in TYPES)
    signals = ", ".join(f"{i}.{t}_output" for i in ("src", "dst") for t in TYPES)
    body = CHAIN.format(coupling=coupling, ref=REF, connections=conns, resets=resets, signals=signals,
                        src_process=", separate_process: true" if "src" in separate else "",
                        dst_process=", separate_process: true" if "dst" in separate else "")
    path = tmp_path / name
    path.write_text(textwrap.dedent(body).lstrip("\n"))
    return path


def csv_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def expected_cells(values):
    """How results.csv writes a row of (Real, Integer, Boolean, String, Enumeration) values."""
    real, integer, boolean, string, enum = values
    return [repr(real), str(integer), str(boolean), string, str(enum)]


@needs_reference_fmus
@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel"])
@pytest.mark.parametrize("separate", [(), ("src", "dst")], ids=["in-process", "workers"])
def test_every_type_through_connections_at_two_rates(tmp_path, coupling, separate):
    """Feedthrough (1 ms) -> Feedthrough (4 ms), every type connected, events of every
    kind on src's inputs: results.csv equals the hand-built table, in this process
    and with both instances in worker processes."""
    path = chain_scenario(tmp_path, coupling, separate)
    out = run_scenario(path, tmp_path / "out", plots=False)
    assert out.result.ok, out.result.message
    header, rows = csv_rows(tmp_path / "out" / "results.csv")
    assert header == ["time"] + [f"{i}.{t}_output" for i in ("src", "dst") for t in TYPES]
    assert len(rows) == 13
    for m, row in enumerate(rows):
        assert float(row[0]) == pytest.approx(m * 1e-3, abs=1e-15)
        assert row[1:6] == expected_cells(SRC_ROWS[m]), f"src, row {m}"
        assert row[6:] == expected_cells(DST_ROWS[coupling][m]), f"dst, row {m}"
    # in memory: numbers as numbers, the strings beside them
    col = {n: i for i, n in enumerate(out.names)}
    assert out.data[:, col["dst.Boolean_output"]].tolist() == [float(r[2]) for r in DST_ROWS[coupling]]
    assert np.isnan(out.data[:, col["dst.String_output"]]).all()
    assert out.text["dst.String_output"] == [r[3] for r in DST_ROWS[coupling]]
    assert out.types["dst.Enumeration_output"] == "Enumeration"


def test_string_cells_are_quoted_and_read_back(tmp_path):
    """A String with a quote and a comma is one double-quoted cell (RFC 4180), read back as it was."""
    from gimbal_cosim.results.files import write_results_csv
    path = tmp_path / "r.csv"
    data = np.array([[0.0, 1.0, np.nan, 1.0], [0.5, -2.0, np.nan, 0.0]])
    write_results_csv(path, ["time", "a.n", "a.s", "a.b"], data,
                      {"a.n": "Integer", "a.s": "String", "a.b": "Boolean"}, {"a.s": ['say "hi", then', ""]})
    assert path.read_text() == ('"time","a.n","a.s","a.b"\n'
                                '0.0,1,"say ""hi"", then",1\n'
                                '0.5,-2,"",0\n')
    names, back, text = read_results_csv(path, with_text=True)
    assert names == ["time", "a.n", "a.s", "a.b"]
    assert back[:, [0, 1, 3]].tolist() == [[0.0, 1.0, 1.0], [0.5, -2.0, 0.0]]
    assert text == {"a.s": ['say "hi", then', ""]}


@needs_reference_fmus
@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel"])
def test_stair_counts_into_feedthrough(tmp_path, coupling):
    """Stair (Integer counter, step 0.25 s) -> Feedthrough.Int32_input (step 0.5 s), 3 s.

    Stair's counter after its step ending at t is 1 + floor(t). The
    Feedthrough (due at 0, 0.5, 1, ...) is given the counter valid at t_k
    (jacobi) or t_k + 0.25 s (gauss-seidel, Stair first): 1 + floor(t_k) or
    1 + floor(t_k + 0.25), and shows it from t_k + 0.5 on."""
    path = tmp_path / "stair.yaml"
    path.write_text(textwrap.dedent(f"""
        stop_time: 3.0
        algorithm: {{coupling: {coupling}}}
        instances:
          stair: {{fmu: {REF}/Stair.fmu, step: 0.25}}
          ft: {{fmu: {REF}/Feedthrough.fmu, step: 0.5}}
        connections:
          - stair.counter -> ft.Int32_input
        record: {{interval: 0.25, signals: [stair.counter, ft.Int32_output]}}
    """).lstrip("\n"))
    out = run_scenario(path, tmp_path / "out", plots=False)
    assert out.result.ok, out.result.message
    header, rows = csv_rows(tmp_path / "out" / "results.csv")
    assert header == ["time", "stair.counter", "ft.Int32_output"]
    # rows every 0.25 s: t = 0, 0.25, ..., 3.0
    stair = ["1", "1", "1", "1", "2", "2", "2", "2", "3", "3", "3", "3", "4"]
    # 1 + floor(t_k) and 1 + floor(t_k + 0.25) agree at t_k = 0, 0.5, ..., 2.5
    given = {0.0: 1, 0.5: 1, 1.0: 2, 1.5: 2, 2.0: 3, 2.5: 3}
    # Feedthrough's initial output: Stair's initial counter (1), through initialisation
    ft = ["1", "1"] + [str(given[0.5 * ((m - 2) // 2)]) for m in range(2, 13)]
    assert [r[1] for r in rows] == stair
    assert [r[2] for r in rows] == ft


@needs_reference_fmus
def test_gauss_seidel_sees_the_stair_one_base_step_early(tmp_path):
    """Stair (0.25 s) -> Feedthrough (0.75 s): the Feedthrough's step from 0.75 s
    starts a base step before Stair's counter changes at 1 s. gauss-seidel gives
    it the count valid at t_k + 0.25 (the new one, 2), jacobi the one valid at t_k (1)."""
    rows = {}
    for coupling in ("jacobi", "gauss-seidel"):
        path = tmp_path / f"{coupling}.yaml"
        path.write_text(textwrap.dedent(f"""
            stop_time: 3.0
            algorithm: {{coupling: {coupling}}}
            instances:
              stair: {{fmu: {REF}/Stair.fmu, step: 0.25}}
              ft: {{fmu: {REF}/Feedthrough.fmu, step: 0.75}}
            connections:
              - stair.counter -> ft.Int32_input
            record: {{interval: 0.25, signals: [ft.Int32_output]}}
        """).lstrip("\n"))
        out = run_scenario(path, tmp_path / coupling, plots=False)
        assert out.result.ok, out.result.message
        rows[coupling] = [int(r[1]) for r in csv_rows(tmp_path / coupling / "results.csv")[1]]
    # Feedthrough due at t_k = 0, 0.75, 1.5, 2.25 (k = 0, 3, 6, 9); its output of the step
    # from t_k shows in rows k+3 .. k+5; rows 0..2: its initial output (Stair's start value 1).
    # Given: jacobi 1 + floor(t_k) = 1, 1, 2, 3; gauss-seidel 1 + floor(t_k + 0.25) = 1, 2, 2, 3.
    assert rows["jacobi"] == [1, 1, 1] + [1, 1, 1] + [1, 1, 1] + [2, 2, 2] + [3]
    assert rows["gauss-seidel"] == [1, 1, 1] + [1, 1, 1] + [2, 2, 2] + [2, 2, 2] + [3]


@needs_reference_fmus
def test_dahlquist_equals_fmpy_simulate_bit_for_bit(tmp_path):
    """Dahlquist alone, step 0.1 s to 2 s: our x equals `fmpy simulate`'s, bit for bit."""
    path = tmp_path / "dahlquist.yaml"
    path.write_text(textwrap.dedent(f"""
        stop_time: 2.0
        instances:
          d: {{fmu: {REF}/Dahlquist.fmu, step: 0.1, parameters: {{k: 2.0}}}}
        record: {{signals: [d.x]}}
    """).lstrip("\n"))
    out = run_scenario(path, tmp_path / "out", plots=False)
    assert out.result.ok, out.result.message
    ref = tmp_path / "fmpy.csv"
    subprocess.run([sys.executable, "-c", "import sys; from fmpy.cli import main; sys.argv[0] = \"fmpy\"; sys.exit(main())", "simulate", str(REF / "Dahlquist.fmu"),
                    "--interface-type", "CoSimulation", "--stop-time", "2", "--output-interval", "0.1",
                    "--start-values", "k", "2", "--output-file", str(ref)], check=True, capture_output=True)
    names, theirs = read_results_csv(ref)
    ours = read_results_csv(tmp_path / "out" / "results.csv")[1]
    assert names == ["time", "x"]
    assert len(ours) == len(theirs) == 21
    assert ours[:, 1].tobytes() == theirs[:, 1].tobytes()
    # and the FMU integrates: x decays (forward Euler of der(x) = -2 x: x_{n+1} = 0.8 x_n)
    assert np.allclose(ours[:, 1], 0.8 ** np.arange(21), rtol=1e-12)


# ------------------------------------------------------------- validation
BAD = """
    stop_time: 0.01
    instances:
      src: {{fmu: {ref}/Feedthrough.fmu, step: 0.001, start: {{Enumeration_input: Option 3, Int32_input: 2.5,
            Boolean_input: 1}}}}
      dst: {{fmu: {ref}/Feedthrough.fmu, step: 0.001}}
      stair: {{fmu: {ref}/Stair.fmu, step: 0.001}}
    connections:
      - stair.counter -> dst.Float64_continuous_input
      - src.Boolean_output -> dst.Int32_input
      - src.Enumeration_output -> dst.Enumeration_input
    events:
      - {{time: 0.002, instance: src, variable: Boolean_input, action: bias, value: 1}}
      - {{time: 0.002, instance: src, variable: String_input, action: override, value: 3}}
      - {{time: 0.002, instance: src, variable: Enumeration_input, action: override, value: Option 9}}
    record:
      signals: [src.String_output, src.Int32_output]
    expect:
      metrics:
        - {{metric: peak, signal: src.String_output, max: 1}}
"""


@needs_reference_fmus
def test_type_problems_are_reported_together_with_file_and_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent(BAD.format(ref=REF)).lstrip("\n"))
    with pytest.raises(ScenarioError) as err:
        load(path)
    text = str(err.value)
    lines = {p.split(": ", 1)[0].rsplit(":", 1)[-1] for p in text.splitlines()[1:]}
    assert "bad.yaml:" in text and lines == {"3", "4", "8", "9", "12", "13", "14", "19"}
    assert "Enumeration (Option) with the items 'Option 1' (1), 'Option 2' (2); got 'Option 3'" in text
    assert "Int32_input: is Integer, got 2.5" in text
    assert "Boolean_input: is Boolean, got 1" in text
    assert "(stair.counter -> dst.Float64_continuous_input): type mismatch: Integer -> Real" in text
    assert "(src.Boolean_output -> dst.Int32_input): type mismatch: Boolean -> Integer" in text
    assert "bias applies to Integer and Real variables; src.Boolean_input is Boolean" in text
    assert "src.String_input is String, got 3" in text
    assert "got 'Option 9'" in text
    assert "src.String_output is a String" in text
    # the Enumeration -> Enumeration connection of the same type is fine
    assert "Enumeration_output" not in text


# ------------------------------------------------------------- state
@needs_reference_fmus
@pytest.mark.parametrize("separate", [(), ("src", "dst")], ids=["in-process", "workers"])
def test_saved_state_restores_every_type(tmp_path, separate):
    """Save the execution at tick 5, run to 12, restore, run to 12 again: the second
    pass records the same rows (every type), events after tick 5 replayed."""
    system = load(chain_scenario(tmp_path, "gauss-seidel", separate))
    ex = Execution(system)
    rec = Recorder(system.recorded, 1)
    ex.add_observer(rec)
    ex.add_manipulator(EventPlayer(system.scenario.events))
    ex.start()
    try:
        ex.simulate_until(5)
        state = ex.save_state()
        ex.simulate_until(12)
        first = [r for r in rec.rows if r[0] > 5]
        ex.restore_state(state)
        assert ex.tick == 5
        ex.simulate_until(12)
        second = [r for r in rec.rows if r[0] > 5][len(first):]
        ex.release_state(state)
    finally:
        from gimbal_cosim.master.parts import RunResult
        ex.finish(RunResult())
    assert len(first) == 7 and second == first
    # and the rows are the hand-built ones (dst's Enumeration: row 8 onward is A's 2)
    assert [r[-1] for r in first] == [DST_ROWS["gauss-seidel"][m][4] for m in range(6, 13)]
    assert [r[4] for r in first] == [SRC_ROWS[m][3].encode() for m in range(6, 13)]


def test_state_needs_every_fmu_to_save_it(tmp_path, mt_dir):
    """The test slaves (pythonfmu) cannot save their state: the error names the instance."""
    from gimbal_cosim.master.errors import SlaveError
    from gimbal_cosim.master.parts import RunResult
    path = tmp_path / "s.yaml"
    path.write_text(f"stop_time: 0.01\ninstances:\n  c: {{fmu: {mt_dir}/MtClock.fmu, step: 0.001}}\n")
    ex = Execution(load(path))
    ex.start()
    try:
        with pytest.raises(SlaveError, match="the FMU of c cannot save its state"):
            ex.save_state()
    finally:
        ex.finish(RunResult())


# ------------------------------------------------------------- declared types
def declared_gain(src: Path, dest: Path, unit: str) -> Path:
    """MtGain with its variables' attributes on type definitions, the Reference FMUs'
    style: ``k`` of type ``Gain`` (min 0, max 10), ``u`` and ``y`` of type
    ``Signal`` (``unit``, min -100, max 100), nothing on the variables themselves."""
    with zipfile.ZipFile(src) as z:
        files = {n: z.read(n) for n in z.namelist()}
    xml = files["modelDescription.xml"].decode()
    types = (f'<UnitDefinitions><Unit name="{unit}"/><Unit name="1"/></UnitDefinitions>\n'
             '\t<TypeDefinitions>\n'
             '\t\t<SimpleType name="Gain"><Real unit="1" min="0" max="10"/></SimpleType>\n'
             f'\t\t<SimpleType name="Signal"><Real unit="{unit}" min="-100" max="100"/></SimpleType>\n'
             '\t</TypeDefinitions>\n\t<LogCategories>')
    xml = xml.replace("<LogCategories>", types, 1)
    for var, typ in (("k", "Gain"), ("u", "Signal"), ("y", "Signal")):
        head = f'<ScalarVariable name="{var}" '
        i = xml.index(head)
        j = xml.index("<Real ", i)
        xml = xml[:j] + f'<Real declaredType="{typ}" ' + xml[j + len("<Real "):]
    files["modelDescription.xml"] = xml.encode()
    with zipfile.ZipFile(dest, "w") as z:
        for n, data in files.items():
            z.writestr(n, data)
    return dest


@pytest.fixture(scope="module")
def declared_fmus(mt_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("declared")
    return {u: declared_gain(mt_dir / "MtGain.fmu", d / f"Gain_{u.replace('/', '_')}.fmu", u)
            for u in ("m/s", "rad")}


def test_declared_types_give_units_and_ranges(tmp_path, declared_fmus):
    """Units and ranges declared on type definitions only: a m/s output into a rad
    input, a gain outside [0, 10], a start value and an event value outside
    [-100, 100] are each refused at their line; m/s into m/s runs."""
    from gimbal_cosim.master.values import declared
    from gimbal_cosim.scenario.system import model_description
    md = model_description(declared_fmus["m/s"])
    v = {x.name: x for x in md.modelVariables}
    assert (v["y"].unit, declared(v["y"], "unit"), declared(v["k"], "max")) == (None, "m/s", "10")
    path = tmp_path / "units.yaml"
    path.write_text(textwrap.dedent(f"""
        stop_time: 0.01
        instances:
          a: {{fmu: {declared_fmus['m/s']}, step: 0.001, parameters: {{k: 12.5}}}}
          b: {{fmu: {declared_fmus['rad']}, step: 0.001, start: {{u: -150.0}}}}
          c: {{fmu: {declared_fmus['m/s']}, step: 0.001}}
        connections:
          - a.y -> b.u
          - a.y -> c.u
        events:
          - {{time: 0.002, instance: c, variable: u, action: override, value: 101}}
          - {{time: 0.003, instance: c, variable: y, action: bias, value: 1000}}
    """).lstrip("\n"))
    with pytest.raises(ScenarioError) as err:
        load(path)
    problems = str(err.value).splitlines()[1:]
    assert len(problems) == 4, problems
    text = "\n".join(problems)
    assert "units.yaml:3: instances.a.parameters.k: 12.5 is outside its declared range [0.0, 10.0] 1" in text
    assert "units.yaml:4: instances.b.start.u: -150.0 is outside its declared range [-100.0, 100.0] rad" in text
    assert "units.yaml:7: connections[0] (a.y -> b.u): unit mismatch: m/s -> rad" in text
    assert "units.yaml:10: events[0].value: c.u 101.0 is outside its declared range [-100.0, 100.0] m/s" in text
    # a bias adds to a value that may lie anywhere: only its type is checked (line 11 is fine)
    good = tmp_path / "good.yaml"
    good.write_text(textwrap.dedent(f"""
        stop_time: 0.003
        instances:
          a: {{fmu: {declared_fmus['m/s']}, step: 0.001, parameters: {{k: 2.0}}, start: {{u: 1.5}}}}
          c: {{fmu: {declared_fmus['m/s']}, step: 0.001, parameters: {{k: 10}}}}
        connections:
          - a.y -> c.u
        record: {{signals: [c.y]}}
    """).lstrip("\n"))
    out = run_scenario(good, tmp_path / "out", plots=False)
    assert out.result.ok, out.result.message
    # y = k u: a.y = 2 * 1.5 = 3 from initialisation on, c.y = 10 * 3 = 30
    assert out.data[:, 1].tolist() == [30.0] * 4


@needs_reference_fmus
def test_metrics_and_output_events_on_integers_and_booleans(tmp_path):
    """Metrics take Integers and Booleans as numbers; events override outputs of every type.

    Stair's counter is 1 + floor(t): it first reaches 3 at t = 2 s and peaks
    at 4 (t = 3 s). Feedthrough's Boolean output is overridden to true at
    1.0 s and reset at 2.0 s: recorded true from the row after 1.0 s (1.25 s)
    to the row of 2.0 s, so it first reaches 1 at 1.25 s and drops once; its
    Int32 output overridden to 42 from 1.0 s on shows 42 from 1.25 s; its
    String output (its input's start value, "Set me!") reads "overridden" from 1.25 s."""
    path = tmp_path / "metrics.yaml"
    path.write_text(textwrap.dedent(f"""
        stop_time: 3.0
        instances:
          stair: {{fmu: {REF}/Stair.fmu, step: 0.25}}
          ft: {{fmu: {REF}/Feedthrough.fmu, step: 0.25}}
        events:
          - {{time: 1.0, instance: ft, variable: Boolean_output, action: override, value: true}}
          - {{time: 2.0, instance: ft, variable: Boolean_output, action: reset}}
          - {{time: 1.0, instance: ft, variable: Int32_output, action: override, value: 42}}
          - {{time: 1.0, instance: ft, variable: String_output, action: override, value: overridden}}
        record: {{interval: 0.25, signals: [stair.counter, ft.Boolean_output, ft.Int32_output, ft.String_output]}}
        expect:
          metrics:
            - {{metric: first_time, signal: stair.counter, level: 3, min: 2.0, max: 2.0}}
            - {{metric: peak, signal: stair.counter, min: 4, max: 4}}
            - {{metric: first_time, signal: ft.Boolean_output, level: 1, min: 1.25, max: 1.25}}
            - {{metric: drops, signal: ft.Boolean_output, level: 1, min: 1, max: 1}}
    """).lstrip("\n"))
    out = run_scenario(path, tmp_path / "out", plots=False)
    assert out.result.ok, out.result.message
    assert [c.passed for c in out.checks] == [True] * 4, [(c.label, c.value) for c in out.checks]
    rows = csv_rows(tmp_path / "out" / "results.csv")[1]
    assert [r[2] for r in rows] == ["0"] * 5 + ["1"] * 4 + ["0"] * 4
    assert [r[3] for r in rows] == ["0"] * 5 + ["42"] * 8
    assert [r[4] for r in rows] == ["Set me!"] * 5 + ["overridden"] * 8   # its start value, then the override
