"""The figures the docs quote, and how each is held (tests/test_docs_figures.py checks the
table; tests/test_docs_commands.py checks the figures of a command's output on its run).

A figure is held in one of these ways; every one must still be printed in its document as
the table quotes it, so a figure changed in the text without its measurement fails:

* :class:`FromCheck`: a metric, or a bound, of ``gimbal-cosim check``'s table, which
  tests/test_docs_commands.py runs as README.md shows it: the figure is the value rounded to
  the digits printed (the metrics are deterministic: the FMUs step bit for bit).
* :class:`InGenerated`: the figure as a generated document prints it (docs/SWEEPS.md by
  ``sweep --report``, docs/DESIGN-REPORT.md by ``design``, docs/THESIS-COMPARISON.md by
  ``report thesis``, docs/BLOCKS.md by ``report blocks``).
* :class:`InTest`: a test measures it afresh and asserts it; the figure (or the value it
  stands for) is in that test's module, with the tolerance it asserts.
* :class:`Computed`: a closed form, the thesis's table as transcribed, or what the FMUs
  declare; computed by tests/test_docs_figures.py (:data:`test_docs_figures.COMPUTED`).

Timing figures are not listed: they cannot be asserted, and each carries the date and the
machine-speed yardstick of its measurement in the text (test_docs_figures.py's timing rule).
"""
import re
from dataclasses import dataclass


@dataclass(frozen=True)
class FromCheck:
    scenario: str            # the scenario file's name in check's table
    metric: str              # the metric's label as the table prints it
    column: str = "value"    # "value", "min" or "max"
    means: str = ""          # for words ("the first frame"): the value they mean, as printed


@dataclass(frozen=True)
class InGenerated:
    doc: str
    text: str                # the generated document's text that gives the figure


@dataclass(frozen=True)
class InTest:
    test: str                # "tests/test_x.py::test_name"
    tolerance: str           # how it asserts the figure
    literal: str = ""        # what its module's source holds of it (default: the figure itself)


@dataclass(frozen=True)
class Computed:
    name: str                # the key of its function in test_docs_figures.COMPUTED


@dataclass(frozen=True)
class Figure:
    doc: str
    quote: str               # the document's text around the figure (blanks normalised)
    figure: str              # the figure as printed, within ``quote``
    held: object

    @property
    def where(self) -> str:
        return f"{self.doc}: '{self.quote}'"


INNER, OUTER, TRACK = "pi_step_inner_0p5.yaml", "pi_step_outer_0p5.yaml", "track_plane.yaml"
OS_EPS, TS_EPS = "overshoot(plant.eps, r=0.5, y0=0.0)", "settling_time(plant.eps, band=0.02, r=0.5, y0=0.0)"
OS_ETA, TS_ETA = "overshoot(plant.eta, r=0.5, y0=0.0)", "settling_time(plant.eta, band=0.02, r=0.5, y0=0.0)"
CONTROLLER_FIRST = InTest("tests/test_docs_figures.py::test_gauss_seidel_runs_the_controller_first_loop_one_step_late",
                          "to the printed digits")
INTEROP = InTest("tests/test_interop.py::DOCUMENTED", "to the printed digits, by the test that measures each "
                 "(test_libcosim_runs_the_ssp_as_our_jacobi_master, ..., test_fmpy_ssp_starts_every_connector_at_zero)")
AGREEMENT = InTest("tests/test_libcosim.py::test_our_jacobi_is_libcosim_to_the_documented_rounding",
                   "the largest difference of plant.eta and plant.eps, printed to two digits")

FREQUENCY = InTest("tests/test_frequency_response.py::DOCUMENTED", "to the printed digits, measured afresh by "
                   "test_the_documented_margins_are_measured (the default loop band, seed 1)")
#: docs/STABILISATION.md's margin rows: the row as printed, its four figures (an infinite gain margin: none).
_STABILISATION_ROWS = (
    ("| outer | rigid | measured | 1.955 | 87.31 | 44.26 at 500 Hz | 2.040 |", ("1.955", "87.31", "44.26", "2.040")),
    ("| outer | rigid | model, sampled | 1.955 | 87.32 | 44.26 at 500 Hz | 2.045 |",
     ("1.955", "87.32", "44.26", "2.045")),
    ("| outer | rigid | model, continuous | 1.955 | 87.67 | inf | 2.033 |", ("1.955", "87.67", "2.033")),
    ("| outer | pre-sliding | measured | 2.003 | 87.36 | 44.26 at 500 Hz | 2.088 |",
     ("2.003", "87.36", "44.26", "2.088")),
    ("| inner | rigid | measured | 41.37 | 82.47 | 17.78 at 500 Hz | 47.94 |", ("41.37", "82.47", "17.78", "47.94")),
    ("| inner | rigid | model, sampled | 41.37 | 82.52 | 17.78 at 500 Hz | 48.15 |",
     ("41.37", "82.52", "17.78", "48.15")),
    ("| inner | rigid | model, continuous | 41.25 | 89.99 | inf | 41.26 |", ("41.25", "89.99", "41.26")),
    ("| inner | pre-sliding | measured | 41.40 | 82.47 | 17.78 at 500 Hz | 47.96 |",
     ("41.40", "82.47", "17.78", "47.96")),
)
_README_RIGID = ("(outer 1.95 Hz, 87 deg, 44 dB, 2.0 Hz; inner 41 Hz, 82 deg, 18 dB, 48 Hz)",
                 ("1.95", "87", "44", "2.0", "41", "82", "18", "48"))

STAB, TRACK_DESIGNED = "stabilise_designed.yaml", "track_plane_designed.yaml"
JIT_RIGHT, JIT_UP = "jitter_rms(derived.los_right, t_from=2.0)", "jitter_rms(derived.los_up, t_from=2.0)"
POINTING = "rms(derived.pointing_error, t_from=4.0)"

FIGURES = (
    # README.md
    Figure("README.md", "the thesis's trim grid (793,881 coupled trims)", "793,881", Computed("trims")),
    Figure("README.md", "the thesis's trim grid (793,881 coupled trims)", "793,881",
           InGenerated("docs/DESIGN-REPORT.md", "| coupled (global LQI) | 793881 |")),
    Figure("README.md", "(overshoot <= 10 %, 2 % settling <= 2 s;", "10", FromCheck(INNER, OS_EPS, "max")),
    Figure("README.md", "(overshoot <= 10 %, 2 % settling <= 2 s;", "2", FromCheck(INNER, TS_EPS, "max")),
    Figure("README.md", "ours 0.25 % / 0.81 s inner", "0.25", FromCheck(INNER, OS_EPS)),
    Figure("README.md", "ours 0.25 % / 0.81 s inner", "0.81", FromCheck(INNER, TS_EPS)),
    Figure("README.md", "and 0 % / 0.98 s outer", "0", FromCheck(OUTER, OS_ETA)),
    Figure("README.md", "and 0 % / 0.98 s outer", "0.98", FromCheck(OUTER, TS_ETA)),
    Figure("README.md", "against the thesis's 4.0 % / 2.1 s", "4.0 % / 2.1 s", Computed("thesis 3.5, 0.5 rad, 1 Hz")),
    Figure("README.md", "and 1.3 % / 1.6 s)", "1.3 % / 1.6 s", Computed("thesis 3.10, 0.5 rad, 1 Hz")),
    Figure("README.md", "3.3e-16 rad over its first second", "3.3e-16", AGREEMENT),
    Figure("README.md", "over its first second, 5.5e-14 rad over 5 s", "5.5e-14", AGREEMENT),
    Figure("README.md", "(pointing error 12.2 +- 0.4 mrad RMS; all 60 within the scenario's bounds)",
           "12.2 +- 0.4", InGenerated("docs/SWEEPS.md", "The pointing error (RMS from 4 s) is 12.2 +- 0.4 mrad")),
    Figure("README.md", "all 60 within the scenario's bounds", "60",
           InGenerated("docs/SWEEPS.md", "60 of 60 realisations ran; 60 met every bound.")),
    Figure("README.md", "It locks at the first frame", "the first frame",
           FromCheck(TRACK, "first_time(tracker.locked, level=1)", means="0.02")),
    Figure("README.md", "never loses the track", "never", FromCheck(TRACK, "drops(tracker.locked, level=1)", means="0")),
    Figure("README.md", "points with 14.4 mrad RMS error", "14.4", FromCheck(TRACK, "rms(derived.pointing_error, t_from=4.0)")),
    Figure("README.md", "within 0.14 mrad RMS of the truth", "0.14", FromCheck(TRACK, "rms(derived.estimate_error, t_from=1.0)")),
    Figure("README.md", "`lugre` = 1", "1", InGenerated("docs/BLOCKS.md", "dahl = 0, lugre = 1, none = 2")),
    Figure("README.md", "Parameters (34 plant, 36 actuator)", "34", Computed("parameters GimbalPlant")),
    Figure("README.md", "Parameters (34 plant, 36 actuator)", "36", Computed("parameters Actuators")),
    Figure("README.md", "1 s at 1 ms, the tracker 1 s at its 20 ms frame period", "1 s at 1 ms",
           InTest("tests/test_fmu_hosts.py::test_every_python_fmu_declares_its_default_experiment",
                  "to 1e-12 relative", literal='"GimbalPlant": (0.0, 1.0, 1e-3)')),
    Figure("README.md", "1 s at 1 ms, the tracker 1 s at its 20 ms frame period", "1 s at its 20 ms frame period",
           InTest("tests/test_fmu_hosts.py::test_every_python_fmu_declares_its_default_experiment",
                  "to 1e-12 relative", literal='"Tracker": (0.0, 1.0, 1 / 50)')),
    Figure("README.md", "(agreement to rounding, 5.5e-14 rad over 5 s)", "5.5e-14", AGREEMENT),
    Figure("README.md", "(7e-3 rad in eta over 5 s, halving with the step)", "7e-3",
           InTest("tests/test_libcosim.py::test_our_jacobi_is_libcosim_to_the_documented_rounding",
                  "printed to two digits; at half the step within 5 % of half of it")),
    *(Figure("README.md", _README_RIGID[0], f, FREQUENCY) for f in _README_RIGID[1]),
    Figure("README.md", "within 0.1 dB and 0.5 deg", "0.1",
           InTest("tests/test_frequency_response.py::test_the_cross_check_tolerance_is_the_documented_one", "exactly")),
    Figure("README.md", "within 0.1 dB and 0.5 deg", "0.5",
           InTest("tests/test_frequency_response.py::test_the_cross_check_tolerance_is_the_documented_one", "exactly")),
    # docs/STABILISATION.md
    *(Figure("docs/STABILISATION.md", row, f, FREQUENCY) for row, figures in _STABILISATION_ROWS for f in figures),
    *(Figure("docs/STABILISATION.md", "44.3 dB outer (J = M11 = 24.44 kg m^2 at `eps0`)", f,
             InTest("tests/test_frequency_response.py::DOCUMENTED_NYQUIST", "to the printed digits, the closed form "
                    "from the plant's inertia")) for f in ("44.3", "24.44")),
    *(Figure("docs/STABILISATION.md", "17.8 dB inner (J = M22 = 2.90 kg m^2)", f,
             InTest("tests/test_frequency_response.py::DOCUMENTED_NYQUIST", "to the printed digits, the closed form "
                    "from the plant's inertia")) for f in ("17.8", "2.90")),
    *(Figure("docs/STABILISATION.md", "**0.1 dB and 0.5 deg** of the sampled model", f,
             InTest("tests/test_frequency_response.py::test_the_cross_check_tolerance_is_the_documented_one",
                    "exactly")) for f in ("0.1", "0.5")),
    # docs/SCENARIOS.md
    Figure("docs/SCENARIOS.md", "5.5e-14 rad over the 5 s of `bench/standard_5s.yaml`", "5.5e-14", AGREEMENT),
    Figure("docs/SCENARIOS.md", "3.3e-16 rad over its first second", "3.3e-16", AGREEMENT),
    Figure("docs/SCENARIOS.md", "(0.9764 s against 0.9754 s)", "0.9764", FromCheck(OUTER, TS_ETA)),
    *(Figure("docs/SCENARIOS.md", quote, figure, CONTROLLER_FIRST) for quote, figure in (
        ("delayed by exactly one step, to 4.3e-8 rad", "4.3e-8"),
        ("the settling time is 1.0 ms longer (0.9764 s against 0.9754 s)", "1.0"),
        ("(0.9764 s against 0.9754 s)", "0.9764"), ("(0.9764 s against 0.9754 s)", "0.9754"))),
    # docs/INTEROP.md: the cross-run table and the coupling paragraph
    *(Figure("docs/INTEROP.md", quote, figure, INTEROP) for quote, figure in (
        ("| our master, `coupling: jacobi` | 1.7e-16 | 3.3e-13 |", "1.7e-16"),
        ("| our master, `coupling: jacobi` | 1.7e-16 | 3.3e-13 |", "3.3e-13"),
        ("| libcosim, OspSystemStructure.xml | 0 | 0 |", "0"),
        ("| our Jacobi, same rates | 1.7e-16 | 2.8e-13 |", "1.7e-16"),
        ("| our Jacobi, same rates | 1.7e-16 | 2.8e-13 |", "2.8e-13"),
        ("| our default Gauss-Seidel | 1.6e-3 | 3.2 |", "3.2"),
        ("rows at `t_end` | our Jacobi | 1.7e-16 | 3.4e-13 |", "1.7e-16"),
        ("rows at `t_end` | our Jacobi | 1.7e-16 | 3.4e-13 |", "3.4e-13"),
        ("| our Jacobi | 1.2e-3 | 4.7 |", "1.2e-3"), ("| our Jacobi | 1.2e-3 | 4.7 |", "4.7"),
        ("| 0.053 (eps) | 1.2e3 (inner) |", "0.053"), ("| 0.053 (eps) | 1.2e3 (inner) |", "1.2e3"),
        ("for its first step | 1.1e-16 | 2.6e-13 |", "1.1e-16"), ("for its first step | 1.1e-16 | 2.6e-13 |", "2.6e-13"),
        ("1.62e-3 rad in eta at 1 ms, 8.0e-4 rad at 0.5 ms", "1.62e-3"),
        ("1.62e-3 rad in eta at 1 ms, 8.0e-4 rad at 0.5 ms", "8.0e-4"),
        ("(ratio 2.01; 2.24 for eps)", "2.01"), ("(ratio 2.01; 2.24 for eps)", "2.24"),
        ("within 1.6e-4 rad of the exactly coupled solution", "1.6e-4"),
        ("libcosim's Jacobi run within 1.8e-3 rad", "1.8e-3"), ("the tube with that sum (1.9e-3 rad)", "1.9e-3"))),
    Figure("docs/INTEROP.md", "| our default Gauss-Seidel | 1.6e-3 | 3.2 |", "1.6e-3",
           InTest("tests/test_interop.py::DOCUMENTED", "the 1.62e-3 below, printed to two digits",
                  literal='"gauss-seidel: eta": "1.62e-3"')),
    Figure("docs/INTEROP.md", "reproduces fmpy.ssp to 1e-16 rad", "1e-16",
           InTest("tests/test_interop.py::test_fmpy_ssp_starts_every_connector_at_zero", "printed to two digits, 1.1e-16",
                  literal='"zero first: eta": "1.1e-16"')),
    Figure("README.md", "a light aircraft 5 km away crossing at 55 m/s", "5", Computed("target range km")),
    Figure("README.md", "a light aircraft 5 km away crossing at 55 m/s", "55", Computed("target speed")),
    # docs/MODEL.md
    *(Figure("docs/MODEL.md", quote, figure, Computed(name)) for quote, figure, name in (
        ("g m_I r_PGIx = -2.63 N m", "-2.63", "g m_I r_PGIx"),
        ("g (m_O + m_I) r_PGOx = 164.8", "164.8", "g (m_O + m_I) |r_PGOx|"),
        ("g m_O r_PGOx = 87.8 N m", "87.8", "g m_O |r_PGOx|"),
        ("the inner CG sits 8 mm above the pitch axis", "8", "inner CG above the axis mm"),
        ("Kp_pos Kp_rate = 8 x 750 = 6000 N m/rad", "6000", "position loop stiffness"),
        ("angular random walk 0.013 deg/sqrt(h)", "0.013", "gyro arw deg/sqrt(h)"),
        ("3.78e-6 rad/sqrt(s)", "3.78e-6", "gyro arw rad/sqrt(s)"),
        ("sigma 1.2e-4 rad/s per 1 kHz sample", "1.2e-4", "gyro sigma at 1 kHz"),
        ("120 times the table's bound", "120", "gyro sigma over Table 2.6's bound"),
        ("(damping ratio about 0.5 with the inner inertia", "0.5", "stop damping ratio"),
        ("about 190 rad/s contact frequency", "190", "stop contact frequency"),
        ("(0.72 mrad beyond the stop for T = 30 N m)", "0.72", "stop penetration at 30 N m"),
        ("peak current is available up to 24.9 rad/s outer", "24.9", "peak current speed outer"),
        ("and 87.8 rad/s inner", "87.8", "peak current speed inner"),
        ("0.226 rad on the outer axis", "0.226", "pre-sliding outer"),
        ("and 0.030 rad on the inner one", "0.030", "pre-sliding inner"),
        ("the direct form overshoots 115-269 %", "115-269", "direct form overshoots"),
        ("the thesis's reading gives 16.7 deg for the start elevation", "16.7", "start elevation, thesis"),
        ("the exact one 15.6 deg", "15.6", "start elevation"),
        ("the plane starts 21.8 / 16.7 deg off the initial boresight", "21.8", "start azimuth off boresight"),
        ("the plane starts 21.8 / 16.7 deg off the initial boresight", "16.7", "start elevation, thesis"))),
    *(Figure("docs/MODEL.md", quote, figure, InGenerated("docs/THESIS-COMPARISON.md", row)) for quote, figure, row in (
        ("overshoot 16.4 / 38.8 % as labelled", "16.4", "| 0.5 | 1.3 | 1.60 | 0.0 | 0.98 | 16.4 | 4.57 |"),
        ("overshoot 16.4 / 38.8 % as labelled", "38.8", "| 1 | 1.8 | 1.10 | 0.4 | 0.75 | 38.8 | > 5 |"),
        ("against 0.0 / 0.4 % swapped (thesis 1.3 / 1.8 %)", "0.4", "| 1 | 1.8 | 1.10 | 0.4 | 0.75 | 38.8 | > 5 |"),
        ("against 0.0 / 0.4 % swapped (thesis 1.3 / 1.8 %)", "1.8", "| 1 | 1.8 | 1.10 | 0.4 | 0.75 | 38.8 | > 5 |"))),
    Figure("docs/MODEL.md", "checks ours against the thesis's 2.66 and 6.44 N m", "2.66",
           InTest("tests/test_plant_physics.py::test_static_unbalance_inner_closed_form_with_base_pitch", "2 %")),
    Figure("docs/MODEL.md", "(dG/deps = +6.64 N m/rad at eps = 0", "6.64",
           InTest("tests/test_thesis_departures.py::test_inner_gravity_slope_sign_and_size_against_the_loop_stiffness",
                  "0.01 N m/rad")),
    Figure("docs/MODEL.md", "-90.4 N m here against 164.8 N m in eq. 2.55", "-90.4",
           InTest("tests/test_thesis_departures.py::test_static_unbalance_with_each_body_at_its_own_cg", "0.1 N m")),
    Figure("docs/MODEL.md", "ours (same normalisation) stays above 2.0 over the whole range", "2.0",
           InTest("tests/test_thesis_departures.py::test_thesis_sg_is_singular_near_66_5_deg_and_ours_is_not",
                  "a bound: the smallest determinant over the range > 2.0")),
    Figure("docs/MODEL.md", "(smallest eigenvalue > 2.5 kg m^2)", "2.5",
           InTest("tests/test_plant_physics.py::test_mass_matrix_symmetric_positive_definite_over_range", "a bound")),
    *(Figure("docs/MODEL.md", quote, figure,
             InTest("tests/test_plant_physics.py::DOCUMENTED_HALVING", "to the printed digit")) for quote, figure in (
        ("by 9e-15 rad (requirement 1e-6)", "9e-15"), ("through repeated end-stop impacts by 8e-6 rad", "8e-6"),
        ("(and 3e-6 for the next halving)", "3e-6"))),
    # docs/STABILISATION.md and README.md: the designed controller's runs, as check prints them
    Figure("docs/STABILISATION.md", "9.41 urad, 20.9 urad", "9.41", FromCheck(STAB, JIT_RIGHT)),
    Figure("docs/STABILISATION.md", "10.8 urad, 24.9 urad", "10.8", FromCheck(STAB, JIT_UP)),
    Figure("docs/STABILISATION.md", "14.4 mrad | 1.23 mrad", "1.23", FromCheck(TRACK_DESIGNED, POINTING)),
    Figure("README.md", "gains and margins): 9 and 11 urad RMS", "9", FromCheck(STAB, JIT_RIGHT)),
    Figure("README.md", "gains and margins): 9 and 11 urad RMS", "11", FromCheck(STAB, JIT_UP)),
    Figure("README.md", "1.2 mrad RMS pointing error where the", "1.2", FromCheck(TRACK_DESIGNED, POINTING)),
    # docs/NATIVE.md
    *(Figure("docs/NATIVE.md", quote, figure, Computed(name)) for quote, figure, name in (
        ("all 61 (34 parameters,", "61", "GimbalPlantC: all"), ("all 61 (34 parameters,", "34", "GimbalPlantC: parameter"),
        ("an Integer; 11 inputs; 16 outputs)", "11", "GimbalPlantC: input"),
        ("an Integer; 11 inputs; 16 outputs)", "16", "GimbalPlantC: output"),
        ("Actuators.fmu's, all 52 (36 parameters", "52", "ActuatorsC: all"),
        ("Actuators.fmu's, all 52 (36 parameters", "36", "ActuatorsC: parameter"),
        ("declared maximum, 6 inputs, 10 outputs)", "6", "ActuatorsC: input"),
        ("declared maximum, 6 inputs, 10 outputs)", "10", "ActuatorsC: output"),
        ("Environment.fmu's, all 61 (41 parameters", "61", "EnvironmentC: all"),
        ("Environment.fmu's, all 61 (41 parameters", "41", "EnvironmentC: parameter"),
        ("a String; 20 outputs; no inputs)", "20", "EnvironmentC: output"),
        ("a tail draw (|x| > 3.65, about 1 in 3900)", "3.65", "ziggurat r"),
        ("a tail draw (|x| > 3.65, about 1 in 3900)", "3900", "ziggurat odds"))),
    Figure("docs/NATIVE.md", "Each DLL exports the 34 FMI 2.0 co-simulation functions", "34",
           InTest("tests/test_docs_commands.py::check_shared_library", "exactly, for the documented cc command's "
                  "library (tests/test_win64.py: the DLLs, where zig is installed)")),
    # docs/SCENARIOS.md
    *(Figure("docs/SCENARIOS.md", "(its largest file 6 kB, 282 nodes, 5 levels; includes 4 deep,", figure,
             Computed(f"largest scenario: {name}")) for figure, name in (("6", "kB"), ("282", "nodes"), ("5", "levels"),
                                                                          ("4", "includes"))),
    Figure("docs/SCENARIOS.md", "every time and step is at most 9.2e9 s (292 years)", "9.2e9", Computed("longest time s")),
    Figure("docs/SCENARIOS.md", "every time and step is at most 9.2e9 s (292 years)", "292", Computed("longest time years")),
    # docs/TRACKER.md
    Figure("docs/TRACKER.md", "At 5000 m the aircraft is 2-3 px across", "2-3", Computed("aircraft px")),
    Figure("docs/TRACKER.md", "about 1 px at 5000 m)", "1", Computed("R in px")),
    # docs/SWEEPS.md (generated) against README.md's demo run
    Figure("docs/SWEEPS.md", "(14.4 mrad, the README's figure)", "14.4",
           FromCheck(TRACK, "rms(derived.pointing_error, t_from=4.0)")),
)


MEASURED = "docs/ACCURACY-MEASURED.md"
_OUTER_ROWS = {
    "settling": "| `settling_time(plant.eta, band=0.02, r=0.5, y0=0.0)` | 0.976418 | 0.974098 | 0.00464 | s |",
    "peak": "| `peak(actuators.motor_torque_outer)` | 175.856 | 175.53 | 0.652 | N.m |",
    "eta": "| `plant.eta` | 0.00016 | 4.78e-05 | rad |",
    "filtered": "| `controller.eta_ref_filtered` | 1e-08 | 1.42e-09 | rad |",
    "torque": "| `controller.torque_cmd_outer` | 1.02 | 0.194 | N.m |",
    "fixed": "| `pi_step_outer_0p5.yaml` (4 s) | fixed Gauss-Seidel | 1.22e-05 | 4.05e-05 | 0.00012 | 0.000294 | 0.000651 |",
    "outer bond": "| outer | 32.4 | 2.63e-08 | 0.186 | 0.00575 | 0.000853 |",
    "inner bond": "| inner | 0.0023 | 1.36e-07 | 0.000163 | 0.0705 | 6.75e-07 |",
}
_TRACK_ROWS = {
    "pointing": "| `rms(derived.pointing_error, t_from=4.0)` | 14.3812 | 14.4202 | 0.0779 | mrad |",
    "pointing peak": "| `peak(derived.pointing_error, t_from=4.0)` | 30.2581 | 30.3307 | 0.145 | mrad |",
    "pixel": "| `rms(tracker.pixel_err, t_from=4.0)` | 13.8915 | 13.9295 | 0.076 | 1 |",
    "estimate": "| `rms(derived.estimate_error, t_from=1.0)` | 0.140292 | 0.141541 | 0.0025 | mrad |",
    "estimate peak": "| `peak(derived.estimate_error, t_from=1.0)` | 0.384278 | 0.409367 | 0.0502 | mrad |",
    "eta": "| `plant.eta` | 0.000975 | 0.000136 | rad |",
    "eps": "| `plant.eps` | 0.000647 | 9.17e-05 | rad |",
    "est_x": "| `tracker.est_x` | 2.34 | 0.315 | m |",
    "fixed": "| `track_plane.yaml` (6 s) | fixed Gauss-Seidel | 0.00023 | 0.000468 | 0.000953 | 0.00191 | 0.00383 |",
    "held": "| | ecco held at the step | 2.27e-05 | 4.3e-05 | 0.000101 | 0.00025 | 0.000554 |",
    "outer bond": "| outer | 23.4 | 8.89e-07 | 0.128 | 0.00545 | 0.000556 |",
    "inner bond": "| inner | 3.67 | 4.35e-06 | 0.0449 | 0.0122 | 0.000185 |",
}
_ECCO = {   # a cell of the ecco table: "fixed steps (ratio x)"
    "1.58": "2423 (1.58 x)", "3.32": "12091 (3.32 x)", "4.23": "12236 (4.23 x)", "15.21": "11848 (15.21 x)",
    "0.94": "2792 (0.94 x)", "1.06": "3866 (1.06 x)", "6.78": "7089 (6.78 x)", "11.71": "18032 (11.71 x)",
    "1.62": "2496 (1.62 x)", "2.79": "10401 (2.79 x)",
}


def _measured(quote, figure, row, doc="docs/ACCURACY.md"):
    return Figure(doc, quote, figure, InGenerated(MEASURED, row))


ACCURACY_FIGURES = (
    *(_measured(q, f, _OUTER_ROWS[r]) for q, f, r in (
        ("The settling time (2 %) is 0.976418 s", "0.976418", "settling"),
        ("with an estimated error of 0.00464 s", "0.00464", "settling"),
        ("the peak motor torque 175.856 N m, with 0.652 N m", "175.856", "peak"),
        ("the peak motor torque 175.856 N m, with 0.652 N m", "0.652", "peak"),
        ("`plant.eta`'s largest estimated error is 0.00016 rad", "0.00016", "eta"),
        ("its RMS over the run 4.78e-05 rad", "4.78e-05", "eta"),
        ("p = 1 overestimates the error (0.00016 against 0.00012 rad)", "0.00016", "eta"),
        ("`controller.eta_ref_filtered`, has 1e-08 rad", "1e-08", "filtered"),
        ("RMS estimate, 0.194 N m", "0.194", "torque"),
        ("the true error of `plant.eta` at 1 ms is 0.00012 rad", "0.00012", "fixed"),
        ("and at 0.5 ms 4.05e-05 rad", "4.05e-05", "fixed"),
        ("outer bond exchanges 32.4 J", "32.4", "outer bond"),
        ("sum to 0.186 J in magnitude (a relative 0.00575)", "0.186", "outer bond"),
        ("sum to 0.186 J in magnitude (a relative 0.00575)", "0.00575", "outer bond"),
        ("the largest 0.000853 J in one step", "0.000853", "outer bond"),
        ("the net is 2.63e-08 J", "2.63e-08", "outer bond"),
        ("The idle inner axis exchanges 0.0023 J with a relative residual of 0.0705", "0.0023", "inner bond"),
        ("The idle inner axis exchanges 0.0023 J with a relative residual of 0.0705", "0.0705", "inner bond"))),
    *(_measured(q, f, _TRACK_ROWS[r]) for q, f, r in (
        ("The RMS pointing error after 4 s is 14.3812 mrad", "14.3812", "pointing"),
        ("of 0.0779 mrad; its peak 30.2581 mrad with 0.145 mrad", "0.0779", "pointing"),
        ("of 0.0779 mrad; its peak 30.2581 mrad with 0.145 mrad", "30.2581", "pointing peak"),
        ("of 0.0779 mrad; its peak 30.2581 mrad with 0.145 mrad", "0.145", "pointing peak"),
        ("13.8915 px with 0.076 px", "13.8915", "pixel"), ("13.8915 px with 0.076 px", "0.076", "pixel"),
        ("0.140292 mrad with 0.0025 mrad", "0.140292", "estimate"), ("0.140292 mrad with 0.0025 mrad", "0.0025", "estimate"),
        ("(its peak by 0.0502 of 0.384278 mrad)", "0.0502", "estimate peak"),
        ("(its peak by 0.0502 of 0.384278 mrad)", "0.384278", "estimate peak"),
        ("0.000975 rad (`plant.eta`) and 0.000647 rad (`plant.eps`)", "0.000975", "eta"),
        ("0.000975 rad (`plant.eta`) and 0.000647 rad (`plant.eps`)", "0.000647", "eps"),
        ("(0.000136 rad for `plant.eta`)", "0.000136", "eta"),
        ("moves by up to 2.34 m", "2.34", "est_x"),
        ("the true error of the angles at 1 ms is 0.000953 rad", "0.000953", "fixed"),
        ("ecco's error is 0.000101 rad against the fixed step's 0.000953", "0.000101", "held"),
        ("ecco's error is 0.000101 rad against the fixed step's 0.000953", "0.000953", "fixed"),
        ("coupling error at 1 ms where 0.000101 rad would do", "0.000101", "held"),
        ("have 0.000953 rad of coupling error", "0.000953", "fixed"),
        ("23.4 J through the outer joint with a relative 0.00545", "23.4", "outer bond"),
        ("23.4 J through the outer joint with a relative 0.00545", "0.00545", "outer bond"),
        ("3.67 J through the inner with 0.0122", "3.67", "inner bond"),
        ("3.67 J through the inner with 0.0122", "0.0122", "inner bond"))),
    *(_measured(q, f, _ECCO[f]) for q, f in (
        ("1.58 to 3.32 times fewer steps", "1.58"), ("1.58 to 3.32 times fewer steps", "3.32"),
        ("on the inner axis 4.23 to 15.21 times", "4.23"), ("on the inner axis 4.23 to 15.21 times", "15.21"),
        ("(0.94 to 1.06 times)", "0.94"), ("(0.94 to 1.06 times)", "1.06"),
        ("`track_plane`'s 6.78 to 11.71 times", "6.78"), ("`track_plane`'s 6.78 to 11.71 times", "11.71"),
        ("the adaptive step gains 1.62 to 2.79 times", "1.62"), ("the adaptive step gains 1.62 to 2.79 times", "2.79"))),
    Figure("docs/ACCURACY.md", "their ratio is 2.96, an observed order of 1.6", "2.96", Computed("accuracy: outer ratio")),
    Figure("docs/ACCURACY.md", "their ratio is 2.96, an observed order of 1.6", "1.6", Computed("accuracy: outer order")),
    Figure("docs/ACCURACY.md", "`order: 1.6` would give the true figure", "1.6", Computed("accuracy: outer order")),
    Figure("docs/ACCURACY.md", "(below: 1.6 on `pi_step_outer_0p5`", "1.6", Computed("accuracy: outer order")),
    Figure("docs/ACCURACY.md", "uncertainties are under 1 % of their values", "1", Computed("accuracy: track uncertainty %")),
    Figure("docs/ACCURACY.md", "(the RMS pointing error's is 19.2 mrad)", "19.2",
           FromCheck(TRACK, "rms(derived.pointing_error, t_from=4.0)", "max")),
    # README.md
    _measured("an RMS pointing error of 14.3812 mrad with an estimated error of 0.0779 mrad", "14.3812",
              _TRACK_ROWS["pointing"], "README.md"),
    _measured("an RMS pointing error of 14.3812 mrad with an estimated error of 0.0779 mrad", "0.0779",
              _TRACK_ROWS["pointing"], "README.md"),
    _measured("the angles' largest, 0.000975 rad", "0.000975", _TRACK_ROWS["eta"], "README.md"),
    _measured("1.58 to 15.21 times fewer steps", "1.58", _ECCO["1.58"], "README.md"),
    _measured("1.58 to 15.21 times fewer steps", "15.21", _ECCO["15.21"], "README.md"),
)

FIGURES += ACCURACY_FIGURES


# docs/STABILISATION.md's results against docs/STABILISATION-MEASURED.md (``report stabilisation``),
# whose own headline figures check's run holds.
STAB_MEASURED = "docs/STABILISATION-MEASURED.md"
_NUMBER = re.compile(r"(?<![\w.])-?\d[\d,]*(?:\.\d+)?(?:e[-+]?\d+)?")
#: (the row as docs/STABILISATION.md prints it, the generated row that gives its figures).
_STAB_ROWS = tuple((a, a) for a in (
    "| thesis's rate loops: jitter RMS, peak | 34.1 mrad, 75.9 mrad | 6.79 mrad, 16.3 mrad |",
    "| designed: jitter RMS, peak | 9.41 urad, 20.9 urad | 10.8 urad, 24.9 urad |",
    "| ratio of the RMS | 3600 | 630 |",
    "| thesis's rate loops: drift | 1.26 mrad/s | 4.67 mrad/s |",
    "| designed: drift | -0.814 urad/s | 0.412 urad/s |",
    "| x 0.8 | 11.9 urad / 24.1 urad | 9.18 urad / 10.8 urad | 16.3 urad / 37.5 urad |",
    "| x 1 | 12.8 urad / 24.1 urad | 9.41 urad / 10.8 urad | 15.9 urad / 37.5 urad |",
    "| x 1.2 | 13.8 urad / 24.1 urad | 9.75 urad / 10.8 urad | 15.5 urad / 37.5 urad |",
    "| pointing error peak | 30.3 mrad | 2.24 mrad |",
    "| target's distance from the image centre, RMS | 13.9 px | 1.19 px |",
    "| the tracker's estimate error, RMS | 0.14 mrad | 0.14 mrad |",
    "| thesis's rate loops | outer | as built | 1.99 Hz | 87.4 deg | 44.4 dB | 2.07 Hz |",
    "| thesis's rate loops | inner | as built | 40.6 Hz | 82.8 deg | 17.9 dB | 47 Hz |",
    "| designed | outer | rigid (linear) | 20 Hz | 69.5 deg | 29.4 dB | 27.1 Hz |",
    "| designed | inner | rigid (linear) | 20 Hz | 69.5 deg | 29.4 dB | 27 Hz |",
    "| designed | outer | as built | 20 Hz | 69.3 deg | 29.7 dB; lower -50.9 dB at 0.62 Hz | 27 Hz |",
    "| designed | inner | as built | 19.6 Hz | 69.4 deg | 29.5 dB | 26.4 Hz |",
    "| 0.01 | -9.6 | -82.7 | -138.4 | 73 |",
    "| 0.1 | -10.5 | -72.5 | -118.1 | 62 |",
    "| 1 | -27.1 | -54.7 | -87.1 | 28 |",
    "| 4.64 | -37.2 | -37.2 | -51.3 | 0 |",
    "| 10 | -30.9 (noisy) | -31.7 (noisy) | -35.6 | 1 |",
    "| 0.01 | -6.9 | -83.2 | -127.4 | 76 |",
    "| 0.1 | -16.0 | -92.6 | -88.0 | 77 |",
    "| 1 | -11.1 | -48.0 | -48.1 | 37 |",
    "| 4.64 | -8.6 | -22.9 | -22.9 | 14 |",
    "| 10 | -8.3 | -13.7 | -13.7 | 5 |",
    "| 0.01 | -9.7 | -70.9 | -117.6 | 61 |",
    "| 0.1 | -20.2 | -70.9 | -97.7 | 51 |",
    "| 1 | -32.0 | -60.0 | -75.9 | 28 |",
    "| 4.64 | -44.4 | -49.3 | -49.8 | 5 |",
    "| 10 | -37.8 (noisy) | -34.5 (noisy) | -35.1 | -3 |",
)) + (
    ("| pointing error RMS, from 4 s | 14.4 mrad | 1.23 mrad |",) * 2,
    ("| the same without gravity (`plant.g: 0`) | 26.6 mrad | 2.6 mrad |",
     "| thesis's rate loops (mode `rate`), no gravity (`plant.g: 0`) | 26.6 mrad | 2.6 mrad |"),
    ("| the same with the boresight level too (`plant.eps0: 0`) | 3.13 mrad | 2.22 mrad |",
     "| thesis's rate loops (mode `rate`), no gravity (`plant.g: 0`), the boresight at `plant.eps0: 0` | 3.13 mrad "
     "| 2.22 mrad |"),
    ("| on the outer gyro, no feedforward | 27.4 mrad | 1.37 mrad |",
     "| designed, on the outer gyro, feedforward `none` | 27.4 mrad | 1.37 mrad |"),
    ("| on the cross-elevation gyro, no feedforward | 93.3 urad | 160 urad |",
     "| designed, on the cross-elevation gyro, feedforward `none` | 93.3 urad | 160 urad |"),
    ("| ... with the gravity fed forward | 57 urad | 154 urad |",
     "| designed, on the cross-elevation gyro, feedforward `gravity` | 57 urad | 154 urad |"),
    ("| ... with the base motion's friction fed forward | 131 urad | 20.3 urad |",
     "| designed, on the cross-elevation gyro, feedforward `base_motion` | 131 urad | 20.3 urad |"),
    ("| ... with both (the design) | 9.41 urad | 10.8 urad |",
     "| designed, on the cross-elevation gyro, feedforward `full` | 9.41 urad | 10.8 urad |"),
    ("| both, but on the outer gyro | 27.5 mrad | 1.44 mrad |",
     "| designed, on the outer gyro, feedforward `full` | 27.5 mrad | 1.44 mrad |"),
    ("| both, at the thesis's bandwidth (its rate-loop gains, no roll-off) | 1.55 mrad | 236 urad |",
     "| designed, on the cross-elevation gyro, feedforward `full`, the thesis's rate-loop gains (its bandwidth), "
     "no roll-off | 1.55 mrad | 236 urad |"),
)
#: docs/STABILISATION.md's prose figures (and README.md's): (quote, figure, the generated row that gives it[,
#: the document when not STABILISATION.md]).
_STAB_PROSE = (
    ("reject the deck's yaw 51 to 78 dB more", '51', '| 0.215 | -14.1 | -65.3 | -110.7 | 51 |'),
    ("reject the deck's yaw 51 to 78 dB more", '78', '| 0.0215 | -8.9 | -86.8 | -131.7 | 78 |'),
    ('its pitch 51 to 71 dB', '51', '| 0.1 | -20.2 | -70.9 | -97.7 | 51 |'),
    ('its pitch 51 to 71 dB', '71', '| 0.0215 | -13.3 | -84.0 | -111.1 | 71 |'),
    ('its roll 60 to 82 dB', '60', '| 0.215 | -13.3 | -73.4 | -74.7 | 60 |'),
    ('its roll 60 to 82 dB', '82', '| 0.0215 | -9.3 | -91.6 | -114.5 | 82 |'),
    ('and still 28 to 37 dB at 1 Hz', '28', '| 1 | -27.1 | -54.7 | -87.1 | 28 |'),
    ('and still 28 to 37 dB at 1 Hz', '37', '| 1 | -11.1 | -48.0 | -48.1 | 37 |'),
    ('leaves it at -6.9 to -16.0 dB there', '-6.9', '| 0.01 | -6.9 | -83.2 | -127.4 | 76 |'),
    ('leaves it at -6.9 to -16.0 dB there', '-16.0', '| 0.1 | -16.0 | -92.6 | -88.0 | 77 |'),
    ('takes it to -73.4 to -92.6 dB', '-73.4', '| 0.215 | -13.3 | -73.4 | -74.7 | 60 |'),
    ('takes it to -73.4 to -92.6 dB', '-92.6', '| 0.1 | -16.0 | -92.6 | -88.0 | 77 |'),
    ('to -13.7 dB at 10 Hz', '-13.7', '| 10 | -8.3 | -13.7 | -13.7 | 5 |'),
    ('(as built -6.9 to -16.0 dB below 0.2 Hz', '-6.9', '| 0.01 | -6.9 | -83.2 | -127.4 | 76 |'),
    ('(as built -6.9 to -16.0 dB below 0.2 Hz', '-16.0', '| 0.1 | -16.0 | -92.6 | -88.0 | 77 |'),
    ("passes -180 deg at 0.62 Hz, where `|L|` is 50.9 dB", "0.62",
     "| designed | outer | as built | 20 Hz | 69.3 deg | 29.7 dB; lower -50.9 dB at 0.62 Hz | 27 Hz |"),
    ("passes -180 deg at 0.62 Hz, where `|L|` is 50.9 dB", "50.9",
     "| designed | outer | as built | 20 Hz | 69.3 deg | 29.7 dB; lower -50.9 dB at 0.62 Hz | 27 Hz |"),
    ('-82.7 dB is 20 urad of LOS', '-82.7', '| 0.01 | -9.6 | -82.7 | -138.4 | 73 |'),
    ('the same loops reach -138.4 dB', '-138.4', '| 0.01 | -9.6 | -82.7 | -138.4 | 73 |'),
    ("loops stay at 27.4 and 27.5 mrad, the thesis's size", "27.4",
     "| designed, on the outer gyro, feedforward `none` | 27.4 mrad | 1.37 mrad |"),
    ("loops stay at 27.4 and 27.5 mrad, the thesis's size", "27.5",
     "| designed, on the outer gyro, feedforward `full` | 27.5 mrad | 1.44 mrad |"),
    ("reject the deck's yaw, pitch and roll 51 to 82 dB", '51', '| 0.215 | -14.1 | -65.3 | -110.7 | 51 |', 'README.md'),
    ("reject the deck's yaw, pitch and roll 51 to 82 dB", '82', '| 0.0215 | -9.3 | -91.6 | -114.5 | 82 |', 'README.md'),
)


_DESIGNED_FREQUENCY = InTest("tests/test_frequency_response.py::DOCUMENTED_DESIGNED", "to the printed digits, "
                             "measured afresh by test_the_designed_loops_measure_as_designed")


#: docs/STABILISATION.md's design figures: (quote, its figures, the generated row of the design's summary).
_STAB_DESIGN = (
    ("| `Kp_stab` | 2990 N m s/rad | 354 N m s/rad |", (("2990", "| `Kp_stab_outer` | 2990 |"),
                                                       ("354", "| `Kp_stab_inner` | 354 |"))),
    ("| `Ki_stab` | 93,900 N m/rad | 11,100 N m/rad |", (("93,900", "| `Ki_stab_outer` | 93900 |"),
                                                         ("11,100", "| `Ki_stab_inner` | 11100 |"))),
    ("| `rolloff_hz` | 200 Hz | 200 Hz |", (("200", "| `rolloff_hz_outer` | 200 |"),
                                           ("200", "| `rolloff_hz_inner` | 200 |"))),
    ("| `Kp_point`, `Ki_point` | 12.6 1/s, 39.5 1/s^2 | 12.6 1/s, 39.5 1/s^2 |",
     (("12.6", "| `Kp_point_outer` | 12.6 |"), ("39.5", "| `Ki_point_outer` | 39.5 |"),
      ("12.6", "| `Kp_point_inner` | 12.6 |"), ("39.5", "| `Ki_point_inner` | 39.5 |"))),
    ("**Margins at every trim of the grid**: 14,135 trims", (("14,135", "Margins over the 14135 trims"),)),
    ("| cross-elevation (outer motor) | 29.4 dB | 69.0 to 70.0 deg | 19.92 to 20.01 Hz |",
     tuple((f, "| cross-elevation (outer motor) | 24.415 | 29.4 to 29.4 | 69.0 to 70.0 | 19.92 to 20.01 |")
           for f in ("29.4", "69.0", "70.0", "19.92", "20.01"))),
    ("| elevation (inner motor) | 29.4 dB | 69.5 to 69.6 deg | 19.96 to 19.98 Hz |",
     tuple((f, "| elevation (inner motor) | 2.893 | 29.4 to 29.4 | 69.5 to 69.6 | 19.96 to 19.98 |")
           for f in ("29.4", "69.5", "69.6", "19.96", "19.98"))),
    ("| pointing loops (nominal trim) | 35.9 dB | 75.9 deg | 2.15 Hz |",
     tuple((f, "| cross-elevation (outer motor) | 35.9 | 75.9 | 2.15 |") for f in ("35.9", "75.9", "2.15"))),
    ("(largest eigenvalue modulus 0.9509)", (("0.9509", "largest closed-loop eigenvalue modulus 0.9509"),)),
    ("body (24.4 kg m^2 about z_I, 2.89 kg m^2 about y_I", (
        ("24.4", "| cross-elevation (outer motor) | 24.415 |"), ("2.89", "| elevation (inner motor) | 2.893 |"))),
    ("| x 0.8 | 27.4 dB | 70.2 deg | 24.6 to 24.7 Hz |",
     tuple((f, "| 0.8 | 27.4 | 70.2 | outer 24.6-24.7, inner 24.7-24.7 | 0.9588 |")
           for f in ("0.8", "27.4", "70.2", "24.6", "24.7"))),
    ("| x 1 | 29.4 dB | 69.0 deg | 19.9 to 20.0 Hz |",
     tuple((f, "| 1 | 29.4 | 69.0 | outer 19.9-20.0, inner 20.0-20.0 | 0.9509 |") for f in ("29.4", "69.0", "19.9", "20.0"))),
    ("| x 1.2 | 31.0 dB | 67.5 deg | 16.8 to 16.9 Hz |",
     tuple((f, "| 1.2 | 31.0 | 67.5 | outer 16.8-16.9, inner 16.9-16.9 | 0.9493 |")
           for f in ("1.2", "31.0", "67.5", "16.8", "16.9"))),
)


_BANDWIDTH = "1.55 mrad and 236 urad, 22 and 29 times less than the thesis's loops and 160 and 22 times more"


def _stab_figures():
    out = [Figure("docs/STABILISATION.md", "(0.0011 dB and 0.007 deg at most on the loop gain)", f, _DESIGNED_FREQUENCY)
           for f in ("0.0011", "0.007")]
    out += [Figure("docs/STABILISATION.md", "is 64 dB against the design's 80 dB", f, _DESIGNED_FREQUENCY)
            for f in ("64", "80")]
    for quote, row in _STAB_ROWS:
        for figure in _NUMBER.findall(quote):
            out.append(Figure("docs/STABILISATION.md", quote, figure, InGenerated(STAB_MEASURED, row)))
    out += [Figure("docs/STABILISATION.md", _BANDWIDTH, f, InGenerated(STAB_MEASURED, _STAB_ROWS[-1][1]))
            for f in ("1.55", "236")]
    out += [Figure("docs/STABILISATION.md", _BANDWIDTH, f, Computed(name)) for f, name in (
        ("22", "isolating: thesis / thesis bandwidth, right"), ("29", "isolating: thesis / thesis bandwidth, up"),
        ("160", "isolating: thesis bandwidth / design, right"), ("22", "isolating: thesis bandwidth / design, up"))]
    for quote, figures in _STAB_DESIGN:
        out += [Figure("docs/STABILISATION.md", quote, f, InGenerated(STAB_MEASURED, row)) for f, row in figures]
    for quote, figure, row, *doc in _STAB_PROSE:
        out.append(Figure(doc[0] if doc else "docs/STABILISATION.md", quote, figure, InGenerated(STAB_MEASURED, row)))
    return tuple(out)


#: The generated document's own figures that check's run prints (the same runs, the same metrics).
_STAB_CHECKED = (
    ("| designed: jitter RMS, peak | 9.41 urad, 20.9 urad | 10.8 urad, 24.9 urad |",
     (("9.41", STAB, JIT_RIGHT), ("20.9", STAB, "jitter_peak(derived.los_right, t_from=2.0)"),
      ("10.8", STAB, JIT_UP), ("24.9", STAB, "jitter_peak(derived.los_up, t_from=2.0)"))),
    ("| designed: drift | -0.814 urad/s | 0.412 urad/s |",
     (("-0.814", STAB, "drift(derived.los_right, t_from=2.0)"), ("0.412", STAB, "drift(derived.los_up, t_from=2.0)"))),
    ("| pointing error RMS, from 4 s | 14.4 mrad | 1.23 mrad |",
     (("14.4", TRACK, POINTING), ("1.23", TRACK_DESIGNED, POINTING))),
    ("| pointing error peak | 30.3 mrad | 2.24 mrad |",
     (("30.3", TRACK, "peak(derived.pointing_error, t_from=4.0)"),
      ("2.24", TRACK_DESIGNED, "peak(derived.pointing_error, t_from=4.0)"))),
    ("| target's distance from the image centre, RMS | 13.9 px | 1.19 px |",
     (("13.9", TRACK, "rms(tracker.pixel_err, t_from=4.0)"), ("1.19", TRACK_DESIGNED, "rms(tracker.pixel_err, t_from=4.0)"))),
)

FIGURES += _stab_figures() + tuple(
    Figure(STAB_MEASURED, row, figure, FromCheck(scenario, metric))
    for row, figures in _STAB_CHECKED for figure, scenario, metric in figures)


def printed(value: float, figure: str) -> str:
    """``value`` printed as ``figure`` prints its number: as many decimals, or the same
    mantissa digits for ``1.2e-3``; thousands separators kept."""
    m = re.fullmatch(r"[-+]?(\d[\d,]*)(?:\.(\d+))?(e[-+]?\d+)?", figure.strip())
    if not m:
        raise ValueError(f"not a number: {figure!r}")
    if m[3]:
        digits = len(m[2] or "")
        mantissa, exponent = f"{value:.{digits}e}".split("e")
        return f"{mantissa}e{int(exponent)}"
    text = f"{value:,.{len(m[2] or '')}f}"
    return text if "," in m[1] else text.replace(",", "")
