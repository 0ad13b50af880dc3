"""The figures the docs quote: each held by a generated document, a fresh measurement or a
computation (tests/doc_figures.py), and each timing figure marked with its measurement.

* Every figure of :data:`doc_figures.FIGURES` is still printed in its document as quoted.
* :class:`~doc_figures.Computed` ones equal what :data:`COMPUTED` computes;
  :class:`~doc_figures.InGenerated` ones are printed by the generated document too;
  :class:`~doc_figures.InTest` ones are in the test that measures them.
  (:class:`~doc_figures.FromCheck` ones: tests/test_docs_commands.py, on ``check``'s run.)
* A timing cannot be asserted (this VM's speed varies by a factor of two within an hour), so
  every sentence of the docs that quotes one must stand in a paragraph, list item or table
  (or the paragraph that leads into the table) that says when it was measured and at which
  machine speed: ``measured on YYYY-MM-DD, yardstick N us`` (bench/yardstick.py's plain plant
  step at the time; ``N-M us`` over several runs) or ``measured on YYYY-MM-DD, no yardstick``
  for figures older than the yardstick. A timing sentence is one that names a duration (a
  number with us, ms, s or min, ``x real time``, ``variants/min``) and a word of timing
  (wall, CPU, takes, costs, per frame, a step's us, bench, ...).
"""
import ast
import datetime
import math
import re
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from doc_figures import FIGURES, Computed, FromCheck, InGenerated, InTest, printed
from doc_text import DOCS, REPO, units


def normalised(text: str) -> str:
    return " ".join(text.split())


def document(doc: str) -> str:
    return normalised((REPO / doc).read_text())


# ------------------------------------------------------------------ computed figures
def thesis_row(table: str, step: float, prefilter: float) -> str:
    """A row of the thesis's Table 3.5 or 3.10 as README.md prints it: "OS % / Ts s"."""
    from gimbal_cosim.thesis import tables

    rows = {"3.5": tables.TABLE_3_5, "3.10": tables.TABLE_3_10}[table]
    (os_, ts), = [(o, t) for r, f, o, t in rows if (r, f) == (step, prefilter)]
    return f"{os_:.1f} % / {ts:.1f} s"


def variables(fmu_dir, name: str) -> list:
    """The FMU's ScalarVariables as its modelDescription.xml declares them (read as XML here,
    not through the project's tables): ``(name, causality, start)``."""
    with zipfile.ZipFile(fmu_dir / f"{name}.fmu") as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return [(v.get("name"), v.get("causality"), next(iter(v)).get("start")) for v in root.iter("ScalarVariable")]


def count(fmu_dir, name: str, causality: str) -> str:
    """How many variables of ``causality`` ("all": any) the FMU declares."""
    c = [c for _n, c, _s in variables(fmu_dir, name)]
    return str(len(c) if causality == "all" else c.count(causality))


def start(fmu_dir, name: str) -> dict:
    """The FMU's numeric start values, as floats."""
    found = {}
    for n, _c, s in variables(fmu_dir, name):
        try:
            found[n] = float(s)
        except (TypeError, ValueError):
            pass                      # a String, a Boolean
    return found


def stop_penetration_mrad(p, torque=30.0):
    """The bumper's rest penetration d for ``torque``: s k d = T with s = d / (d + 1 mrad)."""
    k = p["k_stop"]
    return (torque + math.sqrt(torque ** 2 + 4 * k * torque * 1e-3)) / (2 * k) * 1e3


def peak_current_speed(a, axis):
    """The speed up to which the supply drives the peak current: (V - R I_peak) / Kb."""
    i_peak = a[f"T_peak_{axis}"] / a[f"Km_{axis}"]
    return (a["V_supply"] - a[f"R_{axis}"] * i_peak) / a[f"Kb_{axis}"]


def direct_form_overshoots():
    """docs/THESIS-COMPARISON.md's direct-form overshoots of the outer 2-3 rad steps (generated)."""
    rows = [r.split("|") for r in (REPO / "docs/THESIS-COMPARISON.md").read_text().split(
        "## LQI: velocity form")[1].splitlines() if r.startswith("| ") and r[2].isdigit()]
    os_ = [float(r[7]) for r in rows if float(r[1]) >= 2]
    return f"{min(os_):.0f}-{max(os_):.0f}"


def tracker_pixel(fmu_dir):
    """The tracker's pixel (rad): its field of view over the shorter side of the frame."""
    t = start(fmu_dir, "Tracker")
    return math.radians(t["fov_deg"]) / min(t["width"], t["height"])


def scenario_extremes() -> dict:
    """The largest file of scenarios/ as docs/SCENARIOS.md ("Limits") counts it: its size
    (kB), YAML nodes and nesting as PyYAML composes it, and the deepest chain of includes."""
    import yaml

    def nodes(n):
        children = [c for kv in n.value for c in kv] if isinstance(n, yaml.MappingNode) else \
            n.value if isinstance(n, yaml.SequenceNode) else []
        return 1 + sum(nodes(c) for c in children)

    def depth(n):
        children = [v for _k, v in n.value] if isinstance(n, yaml.MappingNode) else \
            n.value if isinstance(n, yaml.SequenceNode) else None
        return 0 if children is None else 1 + max(map(depth, children), default=0)

    def includes(path):
        inc = (yaml.safe_load(path.read_text()) or {}).get("include") or []
        return max((1 + includes(path.parent / i) for i in ([inc] if isinstance(inc, str) else inc)), default=0)

    files = sorted((REPO / "scenarios").rglob("*.yaml"))
    composed = [yaml.compose(p.read_text()) for p in files]
    return {"kB": f"{max(p.stat().st_size for p in files) / 1e3:.0f}", "nodes": str(max(map(nodes, composed))),
            "levels": str(max(map(depth, composed))), "includes": str(max(map(includes, files)))}


def measured_errors(row_start: str) -> list[float]:
    """The fixed-step errors of a row of docs/ACCURACY-MEASURED.md (generated), 0.25 to 4 ms."""
    row = next(r for r in (REPO / "docs/ACCURACY-MEASURED.md").read_text().splitlines() if r.startswith(row_start))
    return [float(c) for c in row.strip("|").split("|")[2:]]


def track_uncertainty_percent() -> str:
    """The largest uncertainty of track_plane's pointing and pixel metrics, in % of the value,
    rounded up to a whole percent (docs/ACCURACY-MEASURED.md)."""
    text = (REPO / "docs/ACCURACY-MEASURED.md").read_text().split("### track_plane.yaml")[1]
    rows = [r.strip("|").split("|") for r in text.splitlines()
            if r.startswith("| `rms(derived.pointing") or r.startswith("| `peak(derived.pointing")
            or r.startswith("| `rms(tracker.pixel")]
    return f"{math.ceil(max(100 * float(r[3]) / float(r[1]) for r in rows)):.0f}"


#: NumPy's ziggurat tail start (numpy/random/src/distributions/ziggurat_constants.h, ziggurat_nor_r).
ZIGGURAT_R = 3.6541528853610088
#: The tracker's aircraft: an 11 m span (docs/TRACKER.md; tracker_src/gimbal_tracker/render.py, a Cessna 172's).
SPAN_M = 11.0

#: Computed figures: name -> function of the session's FMU directory.
def isolating(label: str) -> tuple[float, float]:
    """The jitter RMS (right, up; urad) of the isolating run ``label`` (as ``report stabilisation`` words it)
    in docs/STABILISATION-MEASURED.md."""
    unit = {"urad": 1.0, "mrad": 1e3}
    for line in (REPO / "docs/STABILISATION-MEASURED.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 3 and cells[0] == label:
            return tuple(float(c.split()[0]) * unit[c.split()[1]] for c in cells[1:])
    raise KeyError(label)


_THESIS_RUN, _DESIGN_RUN = "thesis's rate loops (mode `rate`)", "designed, on the cross-elevation gyro, feedforward `full`"
_BANDWIDTH_RUN = _DESIGN_RUN + ", the thesis's rate-loop gains (its bandwidth), no roll-off"


def _times(a: float, b: float) -> str:
    return f"{float(f'{a / b:.2g}'):.0f}"


COMPUTED = {
    **{f"isolating: thesis / thesis bandwidth, {d}": (lambda fmu_dir, k=k: _times(isolating(_THESIS_RUN)[k],
                                                                               isolating(_BANDWIDTH_RUN)[k]))
       for k, d in enumerate(("right", "up"))},
    **{f"isolating: thesis bandwidth / design, {d}": (lambda fmu_dir, k=k: _times(isolating(_BANDWIDTH_RUN)[k],
                                                                               isolating(_DESIGN_RUN)[k]))
       for k, d in enumerate(("right", "up"))},
    # thesis 2.8.3.1: 8 disturbances at -1, 0, 1 times their bounds, x 11 eta x 11 eps
    "trims": lambda fmu_dir: f"{3 ** 8 * 11 * 11:,}",
    "thesis 3.5, 0.5 rad, 1 Hz": lambda fmu_dir: thesis_row("3.5", 0.5, 1),
    "thesis 3.10, 0.5 rad, 1 Hz": lambda fmu_dir: thesis_row("3.10", 0.5, 1),
    "parameters GimbalPlant": lambda fmu_dir: count(fmu_dir, "GimbalPlant", "parameter"),
    "parameters Actuators": lambda fmu_dir: count(fmu_dir, "Actuators", "parameter"),
    **{f"{fmu}: {c}": (lambda fmu_dir, fmu=fmu, c=c: count(fmu_dir, fmu, c))
       for fmu in ("GimbalPlantC", "ActuatorsC", "EnvironmentC") for c in ("all", "parameter", "input", "output")},
    "target range km": lambda fmu_dir: f"{start(fmu_dir, 'Environment')['target_x0'] / 1e3:g}",
    "target speed": lambda fmu_dir: f"{start(fmu_dir, 'Environment')['target_vy0']:g}",
    # the target seen from the pivot: the thesis's tan reading of its elevation, the exact one
    "start elevation, thesis": lambda fmu_dir: (lambda e: f"{math.degrees(math.atan(-e['target_z0'] / e['target_x0'])):.1f}")(start(fmu_dir, "Environment")),
    "start elevation": lambda fmu_dir: (lambda e: f"{math.degrees(math.atan2(-e['target_z0'], math.hypot(e['target_x0'], e['target_y0']))):.1f}")(start(fmu_dir, "Environment")),
    "start azimuth off boresight": lambda fmu_dir: (lambda e: f"{math.degrees(math.atan(-e['target_y0'] / e['target_x0'])):.1f}")(start(fmu_dir, "Environment")),
    "g m_I r_PGIx": lambda fmu_dir: (lambda p: f"{p['g'] * p['m_inner'] * p['rx_inner']:.2f}")(start(fmu_dir, "GimbalPlant")),
    "g (m_O + m_I) |r_PGOx|": lambda fmu_dir: (lambda p: f"{p['g'] * (p['m_outer'] + p['m_inner']) * -p['rx_outer']:.1f}")(start(fmu_dir, "GimbalPlant")),
    "g m_O |r_PGOx|": lambda fmu_dir: (lambda p: f"{p['g'] * p['m_outer'] * -p['rx_outer']:.1f}")(start(fmu_dir, "GimbalPlant")),
    "inner CG above the axis mm": lambda fmu_dir: f"{-start(fmu_dir, 'GimbalPlant')['rz_inner'] * 1e3:.0f}",
    "position loop stiffness": lambda fmu_dir: (lambda c: f"{c['Kp_pos_inner'] * c['Kp_rate_inner']:.0f}")(start(fmu_dir, "Controller")),
    "gyro arw deg/sqrt(h)": lambda fmu_dir: f"{math.degrees(start(fmu_dir, 'GimbalPlant')['gyro_arw']) * 60:.3f}",
    "gyro arw rad/sqrt(s)": lambda fmu_dir: printed(start(fmu_dir, "GimbalPlant")["gyro_arw"], "3.78e-6"),
    "gyro sigma at 1 kHz": lambda fmu_dir: printed(start(fmu_dir, "GimbalPlant")["gyro_arw"] / math.sqrt(1e-3), "1.2e-4"),
    "gyro sigma over Table 2.6's bound": lambda fmu_dir: f"{round(start(fmu_dir, 'GimbalPlant')['gyro_arw'] / math.sqrt(1e-3) / 1e-6, -1):.0f}",
    # the inner stop: the bumper against the inner body's inertia about its axis, rotor included
    "stop contact frequency": lambda fmu_dir: (lambda p: f"{round(math.sqrt(p['k_stop'] / (p['Iyy_inner'] + p['I_rotor_inner'])), -1):.0f}")(start(fmu_dir, "GimbalPlant")),
    "stop damping ratio": lambda fmu_dir: (lambda p: f"{p['c_stop'] / (2 * math.sqrt(p['k_stop'] * (p['Iyy_inner'] + p['I_rotor_inner']))):.1f}")(start(fmu_dir, "GimbalPlant")),
    "stop penetration at 30 N m": lambda fmu_dir: f"{stop_penetration_mrad(start(fmu_dir, 'GimbalPlant')):.2f}",
    "peak current speed outer": lambda fmu_dir: f"{peak_current_speed(start(fmu_dir, 'Actuators'), 'outer'):.1f}",
    "peak current speed inner": lambda fmu_dir: f"{peak_current_speed(start(fmu_dir, 'Actuators'), 'inner'):.1f}",
    "pre-sliding outer": lambda fmu_dir: (lambda a: f"{a['Tc_outer'] / a['sigma0_outer']:.3f}")(start(fmu_dir, "Actuators")),
    "pre-sliding inner": lambda fmu_dir: (lambda a: f"{a['Tc_inner'] / a['sigma0_inner']:.3f}")(start(fmu_dir, "Actuators")),
    "direct form overshoots": lambda fmu_dir: direct_form_overshoots(),
    # 2^63 ns
    "longest time s": lambda fmu_dir: printed(2 ** 63 / 1e9, "9.2e9"),
    "longest time years": lambda fmu_dir: f"{2 ** 63 / 1e9 / (365.25 * 86400):.0f}",
    **{f"largest scenario: {k}": (lambda fmu_dir, k=k: scenario_extremes()[k]) for k in ("kB", "nodes", "levels", "includes")},
    "ziggurat r": lambda fmu_dir: f"{ZIGGURAT_R:.2f}",
    # a standard normal draw beyond the tail start, either sign: erfc(r / sqrt 2)
    "ziggurat odds": lambda fmu_dir: f"{round(1 / math.erfc(ZIGGURAT_R / math.sqrt(2)), -2):.0f}",
    "aircraft px": lambda fmu_dir: (lambda px: f"{math.floor(px)}-{math.ceil(px)}")(SPAN_M / 5000 / tracker_pixel(fmu_dir)),
    "R in px": lambda fmu_dir: f"{math.sqrt(start(fmu_dir, 'Tracker')['R_pos']) / 5000 / tracker_pixel(fmu_dir):.0f}",
    # docs/ACCURACY.md: the outer step's fixed-step errors at 1 and 0.5 ms, their ratio and the order it shows
    "accuracy: outer ratio": lambda fmu_dir: (lambda e: f"{e[2] / e[1]:.2f}")(measured_errors("| `pi_step_outer_0p5")),
    "accuracy: outer order": lambda fmu_dir: (lambda e: f"{math.log2(e[2] / e[1]):.1f}")(measured_errors("| `pi_step_outer_0p5")),
    "accuracy: track uncertainty %": lambda fmu_dir: track_uncertainty_percent(),
}


@pytest.mark.parametrize("figure", FIGURES, ids=lambda f: f"{f.doc}:{f.figure}")
def test_each_figure_is_printed_as_quoted(figure):
    assert normalised(figure.quote) in document(figure.doc), f"{figure.where} is no longer in the text"
    assert figure.figure in figure.quote, figure


@pytest.mark.parametrize("figure", [f for f in FIGURES if isinstance(f.held, Computed)],
                         ids=lambda f: f"{f.doc}:{f.figure}")
def test_computed_figures(figure, fmu_dir):
    assert COMPUTED[figure.held.name](fmu_dir) == figure.figure, figure.where


@pytest.mark.parametrize("figure", [f for f in FIGURES if isinstance(f.held, InGenerated)],
                         ids=lambda f: f"{f.doc}:{f.figure}")
def test_figures_a_generated_document_prints(figure):
    text = document(figure.held.doc)
    assert "Generated by" in text[:400], f"{figure.held.doc} is not generated"
    assert normalised(figure.held.text) in text, f"{figure.where}: {figure.held.doc} does not print it"
    assert figure.figure.replace(",", "") in figure.held.text.replace(",", ""), figure


def test_the_generated_sweep_reference_is_the_generators():
    """docs/SWEEPS.md's reference of the sweep format (no run needed) is the generator's text."""
    from gimbal_cosim.thesis.sweeps import FORMAT

    assert FORMAT.strip() in (REPO / "docs/SWEEPS.md").read_text()


@pytest.mark.parametrize("figure", [f for f in FIGURES if isinstance(f.held, InTest)],
                         ids=lambda f: f"{f.doc}:{f.figure}")
def test_figures_a_test_measures(figure):
    path, name = figure.held.test.split("::")
    source = (REPO / path).read_text()
    tree = ast.parse(source)
    names = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    names |= {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
    assert name in names, f"{figure.where}: {figure.held.test} does not exist"
    literal = figure.held.literal or figure.figure
    assert literal in source, f"{figure.where}: {path} does not hold {literal!r}"


#: docs/SCENARIOS.md ("Time, rates and coupling"): our Gauss-Seidel order against the
#: controller-first order on pi_step_outer_0p5.yaml at 1 ms.
CONTROLLER_FIRST = {"shift": "4.3e-8", "settling": "0.9764", "settling, controller first": "0.9754", "later": "1.0"}


def test_gauss_seidel_runs_the_controller_first_loop_one_step_late(fmu_dir):
    """The default order's trace of plant.eta is the controller-first order's one step later,
    to the gyro noise meeting another state, and settles one step (1.0 ms) later: the figures
    as printed (the runs are deterministic)."""
    from gimbal_cosim.runner import run_scenario
    from gimbal_cosim.scenario import Overrides

    orders = {"default": {}, "controller first": {"algorithm.order": ["environment", "controller", "actuators", "plant"]}}
    eta, settling = {}, {}
    for name, extra in orders.items():
        o = run_scenario(REPO / "scenarios/pi_step_outer_0p5.yaml", fmu_dir=fmu_dir, plots=False,
                         overrides=Overrides.of({"record.interval": 0.001, **extra}))
        assert o.result.ok, o.result.message
        eta[name] = o.data[:, o.names.index("plant.eta")]
        settling[name] = next(c.value for c in o.checks if c.label.startswith("settling_time(plant.eta"))
    measured = {"shift": np.abs(eta["default"][1:] - eta["controller first"][:-1]).max(),
                "settling": settling["default"], "settling, controller first": settling["controller first"],
                "later": (settling["default"] - settling["controller first"]) * 1e3}
    assert np.abs(eta["default"] - eta["controller first"]).max() > 1e3 * measured["shift"]   # not the same trace
    wrong = {k: f"{v:.3g}" for k, v in measured.items() if printed(v, CONTROLLER_FIRST[k]) != CONTROLLER_FIRST[k]}
    assert not wrong, f"docs/SCENARIOS.md prints {CONTROLLER_FIRST}, measured {wrong}"


def test_figures_from_check_name_its_scenarios():
    names = {p.name for p in (REPO / "scenarios").glob("*.yaml")}
    assert {f.held.scenario for f in FIGURES if isinstance(f.held, FromCheck)} <= names


# ------------------------------------------------------------------ timing figures
_NUM = r"\d[\d.,]*(?:\s?-\s?\d[\d.,]*)?"
DURATION = re.compile(rf"\b{_NUM} ?(?:us|µs|ms|s|min|minutes?|seconds?)\b|x real time|variants/min"
                      r"|\b(?:a|one|two|three|a few) (?:minutes?|seconds?)\b|\bmilliseconds\b|\bmicroseconds\b")
TIMING_WORD = re.compile(r"\bwall\b|\bCPU\b|real[- ]time|\bbench_\w+|make bench|\bbench(?:es|marks?)\b|\bthe bench\b"
                         r"|\btak(?:es?|ing)\s+(?:about\s+|up to\s+|only\s+)?(?:[\d.]+|a few|a fraction|one|two|three|a minute|a second)\b"
                         r"|\btook\s+[\d.]|\bspends?\b|\bcosts?\b|\bfaster\b|\bslower\b|\bper (?:frame|step|request)\b"
                         r"|\b(?:us|ms) (?:a|per) (?:frame|step|variant)\b|\ba step\b(?= against| for)"
                         r"|measured here|yardstick|usual speed|variants/min|\bin about\b"
                         r"|\bunder\s+(?:a|[\d.]+)\s*(?:seconds?|minutes?|ms|us|s)\b", re.I)
MARKER = re.compile(r"measured on (\d{4}-\d{2}-\d{2}), (?:yardstick \d+(?:\.\d+)?(?:-\d+(?:\.\d+)?)? us|no yardstick)")
#: Sentences the rule takes for timings that are not: (document, the sentence's start) -> why.
NOT_TIMINGS = {
    ("docs/SWEEPS.md", "Throughput: `bench/bench_sweep.py`"): "names the bench; quotes none of its figures",
    ("docs/SCENARIOS.md", "At a checkpoint every 20 ms of wall time"): "the pacer's settings, not a measurement",
    ("docs/SCENARIOS.md", "A checkpoint reached after its wall time"): "the pacer's definitions, not a measurement",
}


def sentences(text: str) -> list[str]:
    return [s for s in re.split(r"(?<=[.;!?])\s+(?=[A-Z(`*])|\s\|\s", text) if s.strip()]


def is_timing(sentence: str) -> bool:
    return bool(DURATION.search(sentence) and TIMING_WORD.search(sentence))


def timing_problems(doc: str) -> list[str]:
    problems, previous = [], None
    for u in units(doc):
        for s in sentences(u.text):
            if not is_timing(s) or any(doc == d and s.startswith(start) for d, start in NOT_TIMINGS):
                continue
            lead = previous.text if (u.kind == "table" and previous is not None) else ""
            marks = MARKER.findall(u.text) or MARKER.findall(lead)
            if not marks:
                problems.append(f"{u.where}: {s[:140]}")
            for date in marks:
                if not datetime.date(2026, 12, 1) <= datetime.date.fromisoformat(date) <= datetime.date.today():
                    problems.append(f"{u.where}: measured on {date}: no such day of the project")
        if u.kind != "table":
            previous = u
    return problems


def test_the_timing_rule_tells_timings_from_times():
    assert is_timing("render 0.71-0.93 ms per frame, the Kalman filter 0.024 ms per frame")
    assert is_timing("Through the master's slave 5.9-8.3 us a step against 48-79 us for GimbalPlant.fmu")
    assert is_timing("Design pipeline (bench/bench_design.py): 48 s for the thesis's full grid")
    assert is_timing("its imports of OpenCV and SciPy take 1.2 s")
    assert is_timing("it writes the gains and the report in about a minute")
    assert not is_timing("the tracker 1 s at its 20 ms frame period, the blocks 1 s at 1 ms")
    assert not is_timing("an instance whose step is 3 ms in a 10 ms run does not take the last step")
    assert not is_timing("agreement to rounding, 5.5e-14 rad over the 5 s of `bench/standard_5s.yaml`")
    text = "One run: 6.9 us a step against 55.7 us for the FMU."
    assert not MARKER.search(text)
    assert MARKER.search(text.replace("One run:", "One run (measured on 2026-12-17, yardstick 48-67 us):"))


@pytest.mark.parametrize("doc", DOCS)
def test_every_timing_figure_says_when_and_at_which_speed_it_was_measured(doc):
    problems = timing_problems(doc)
    assert not problems, ("timing figures without 'measured on YYYY-MM-DD, yardstick N us' (or "
                          "', no yardstick') in their paragraph, item or table:\n" + "\n".join(problems))
