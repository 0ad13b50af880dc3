"""What is measured and how: the cases, the excitations and the runs that carry them.

Cases (:data:`CASES`), each a set of parameter overrides on the base scenario:

``rigid``
    Friction off (no bearing friction, no motor friction), no torque
    ripple, no gyro or deck-IMU noise: the loop as designed, linear.
``presliding``
    Dahl friction on, ripple and noise off, every excitation so small that the
    bristles stay within 0.1 % of their pre-sliding angle ``Tc / sigma0``:
    friction acts as its linear spring, the state the design model linearises.
``as_built``
    The system as the scenario has it (Dahl friction, ripple, seeded gyro
    noise) at operating amplitudes: measured, not linear.

Loop gain: one run per case and axis, a multisine of equal components on a
frequency grid of whole cycles in the window (:func:`loop_frequencies`), with
random phases from the seed, added to that axis's motor command; its RMS is a
fraction of the motor's peak torque (:attr:`Case.torque_fraction`).

Rejection: sinusoidal deck motion about the axis's base axis (yaw for the
outer, pitch for the inner axis) and, for the outer axis, about the roll
axis too (:data:`gimbal_cosim.frequency.model.REJECTION_BASES`) through the
environment's ``custom`` preset, three components a decade or more apart per run (the preset has three
per axis; :func:`combs` groups the frequencies) in a linear case, each a whole
number of cycles in the run's window. Amplitudes: ``presliding`` gives every component the
same angle, the three summing to 0.001 % of the pre-sliding angle (the
bristles' Dahl law is not linear in a dither: a component's rate ``v`` makes
another's bristle motion lag by about ``|v| / (w z_max)``, which stays below
0.02 deg so); ``as_built`` runs one frequency at a time (a sine dwell of whole
periods, at least :data:`MIN_DWELL_WINDOW_S`) at the largest sinusoid the
thesis's Table 2.6 bounds allow at its frequency (angle, rate, acceleration;
components sharing a run would each have that over their number). The base angle starts at 0 and the gimbal with the
relative rate that cancels the deck's (``eta_dot0``/``eps_dot0``): the run
starts stabilised and its transient is small. Against the roll, which the
outer axis does not turn about, the gimbal starts at the linear model's
steady-state rate (:func:`gimbal_cosim.frequency.model.start_rate`; for the
designed loops, which have no rejection model, at the rate that holds the
cross-elevation gyro still, ``-tan(eps0)`` of the roll rate).

Every run adds the trim torque (the motors' share of the static load at the
pose, :attr:`gimbal_cosim.frequency.model.Loop.trim_nm`) to both commands from
the start (a loop-gain run with its multisine, a deck-motion run as a ``bias``
event), so it begins at its equilibrium; it waits ``settle`` before its
window: five time constants of the slowest mode of the linear loop that
moves its axis (0.7 % of the transient left), but no longer than the window
(the first period of a periodic excitation, which a multisine measurement
discards; over a window shorter than the time constant the estimator's trend
terms take up the rest), and no less than :data:`MIN_SETTLE_S`.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import CASE_NAMES
from .estimate import component_amplitude, multisine, on_grid

#: The shortest settling time before a window, s.
MIN_SETTLE_S = 3.0
#: Settling, in time constants of the slowest mode.
SETTLE_TIME_CONSTANTS = 5.0
#: Recorded samples per period of a run's highest frequency (at least; never coarser than the step).
SAMPLES_PER_PERIOD = 20
#: The longest record interval, s: noise and distortion are averaged over many samples, not aliased
#: onto few.
MAX_RECORD_S = 0.01
#: Relative motion of the ``presliding`` case's deck motion, a fraction of the pre-sliding angle.
PRESLIDING_FRACTION = 1e-5
#: The shortest window of a one-frequency (sine dwell) run, s.
MIN_DWELL_WINDOW_S = 4.0
#: A comb's components are at least this ratio apart.
COMB_RATIO = 9.99

#: The overrides that make a case (instance.parameter: value).
_LINEAR = {"actuators.ripple_pct_outer": 0.0, "actuators.ripple_pct_inner": 0.0, "plant.gyro_arw": 0.0,
           "environment.imu_rate_noise": 0.0, "environment.imu_attitude_noise": 0.0}
_NO_FRICTION = {"actuators.friction_model": "none", "actuators.T_fric_motor_outer": 0.0,
                "actuators.T_fric_motor_inner": 0.0}


@dataclass(frozen=True)
class Case:
    """One configuration of the system under measurement.

    Attributes
    ----------
    name, title : str
    what : str
        What is on and off, for the tables.
    overrides : dict
        ``instance.parameter: value`` on top of the base scenario.
    friction : bool
        The linear model keeps the friction spring.
    linear : bool
        The case is linear: cross-checked against the model.
    torque_fraction : float
        Loop-gain multisine RMS over the motor's peak torque.
    rejection : str or None
        The rule for the deck-motion amplitudes (``presliding``, ``table_2_6``); None: no rejection runs.
    per_run : int
        Deck-motion frequencies per run: 3 (a comb, linear cases) or 1 (a sine dwell: a nonlinear
        system's harmonics and intermodulation then fall off the measured frequency).
    """

    name: str
    title: str
    what: str
    overrides: dict = field(default_factory=dict)
    friction: bool = True
    linear: bool = False
    torque_fraction: float = 0.05
    rejection: str | None = None
    per_run: int = 3


CASES = {c.name: c for c in (
    Case("rigid", "rigid (linear)", "no friction, no torque ripple, no gyro or IMU noise",
         {**_NO_FRICTION, **_LINEAR}, friction=False, linear=True, torque_fraction=0.01),
    Case("presliding", "pre-sliding friction (linear)",
         "Dahl friction within 0.1 % of its pre-sliding angle; no ripple, no gyro or IMU noise",
         dict(_LINEAR), friction=True, linear=True, torque_fraction=5e-4, rejection="presliding"),
    Case("as_built", "as built", "Dahl friction, torque ripple, gyro and IMU noise (seeded), operating amplitudes",
         {}, friction=True, linear=False, torque_fraction=0.05, rejection="table_2_6", per_run=1),
)}
assert tuple(CASES) == CASE_NAMES


@dataclass(frozen=True)
class Run:
    """One co-simulation of the measurement (picklable: a worker runs it).

    Attributes
    ----------
    kind : str
        ``loop`` (a multisine on the axis's motor command) or ``rejection`` (deck motion).
    case, axis : str
    freqs_hz : tuple of float
        The excitation frequencies, whole cycles in the window.
    amplitudes : tuple of float
        Per component: peak torque (N m) or peak base angle (rad).
    phases : tuple of float
        Per component, rad (the loop multisine's; deck motion starts at 0).
    settle_s, window_s, record_s : float
        Time before the window, the window (whole periods of the lowest frequency), record interval.
    step_s : float
    trim_nm : tuple of float
        The static torques added to both commands, N m.
    initial_rate : float
        The relative rate the gimbal starts with, rad/s.
    seed : int
        The seed of the gyro noise and the deck IMU's.
    base : str
        A deck-motion run's base angle (``yaw``, ``pitch``, ``roll``); "": the axis's own
        (:data:`gimbal_cosim.frequency.model.BASE_AXIS`).
    """

    kind: str
    case: str
    axis: str
    freqs_hz: tuple
    amplitudes: tuple
    phases: tuple
    settle_s: float
    window_s: float
    record_s: float
    step_s: float
    trim_nm: tuple
    initial_rate: float = 0.0
    seed: int = 1
    base: str = ""

    @property
    def deck(self) -> str:
        """The base angle a deck-motion run moves."""
        from .model import BASE_AXIS

        return self.base or BASE_AXIS[self.axis]

    @property
    def stop_time(self) -> float:
        """End of the run, s."""
        return self.settle_s + self.window_s

    @property
    def label(self) -> str:
        """``case/kind/axis@lowest frequency`` (a deck-motion run's base angle after the axis), for messages."""
        deck = f" ({self.deck})" if self.kind == "rejection" else ""
        return f"{self.case}/{self.kind}/{self.axis}{deck}@{self.freqs_hz[0]:g} Hz"

    def overrides(self) -> dict:
        """The run's own overrides (the case's come first)."""
        out = {"stop_time": self.stop_time, "record.interval": self.record_s, "plant.seed": self.seed,
               "environment.imu_seed": self.seed, "environment.preset": "zero"}
        if self.kind == "rejection":
            base = self.deck
            out.update({"environment.preset": "custom", "environment.scale": 1.0, "environment.seed": 0})
            for i, (f, a) in enumerate(zip(self.freqs_hz, self.amplitudes), start=1):
                out.update({f"environment.{base}_amp_{i}": a, f"environment.{base}_freq_{i}": f,
                            f"environment.{base}_phase_{i}": 0.0})
            out["plant.eta_dot0" if self.axis == "outer" else "plant.eps_dot0"] = self.initial_rate
            out["events"] = self.trim_events()
        return out

    def trim_events(self) -> list[dict]:
        """The trim as scenario events: a bias on both motor commands from t = 0 (a deck-motion run,
        whose commands need nothing per step, so the master's step kernel can take it)."""
        return [{"time": 0.0, "instance": "actuators", "variable": f"torque_cmd_{axis}", "action": "bias",
                 "value": float(trim)} for axis, trim in zip(("outer", "inner"), self.trim_nm)]

    def torques(self) -> dict:
        """The added motor commands per tick from 0, N m: ``{("actuators", input): samples}`` (a
        loop-gain run: the trim and the multisine)."""
        n = int(round(self.stop_time / self.step_s)) + 1
        out = {}
        for k, axis in enumerate(("outer", "inner")):
            values = np.full(n, self.trim_nm[k])
            if self.kind == "loop" and axis == self.axis:
                t = np.arange(n) * self.step_s
                values = values + multisine(t, self.freqs_hz, self.amplitudes[0], self.phases, self.step_s)
            out[("actuators", f"torque_cmd_{axis}")] = values
        return out


def settle_time(tau_s: float, window_s: float) -> float:
    """Settling before a window (module docstring), s."""
    return max(MIN_SETTLE_S, min(SETTLE_TIME_CONSTANTS * tau_s, window_s))


def _on_step(x: float, step: float) -> float:
    return step * max(1, round(x / step))


def loop_frequencies(lo_hz: float, hi_hz: float, n: int, step_s: float) -> tuple[np.ndarray, float]:
    """The loop multisine's frequencies and its window: ``n`` log-spaced from ``lo_hz`` to ``hi_hz``
    (at most the Nyquist frequency) on the grid of whole cycles in ``1 / lo_hz``."""
    window = _on_step(1.0 / lo_hz, step_s)
    nyquist = 0.5 / step_s
    f = on_grid(np.geomspace(lo_hz, min(hi_hz, nyquist), n), window, nyquist)
    return f, window


def combs(freqs_hz: Sequence[float], per_run: int = 3, ratio: float = COMB_RATIO) -> list[list[float]]:
    """Groups of up to ``per_run`` frequencies, each at least ``ratio`` above the one before, the lowest
    left first (every frequency in one group)."""
    left = sorted(set(float(f) for f in freqs_hz))
    groups = []
    while left:
        group = [left.pop(0)]
        for f in list(left):
            if len(group) < per_run and f >= ratio * group[-1]:
                group.append(f)
                left.remove(f)
        groups.append(group)
    return groups


def rejection_amplitudes(rule: str, axis: str, freqs_hz: Sequence[float], presliding_rad: float,
                         base: str | None = None) -> np.ndarray:
    """Peak base angles (rad) of a comb's components under ``rule`` (module docstring), the deck moving
    about ``base`` (default the axis's own)."""
    from gimbal_environment.motion import TABLE_2_6_BOUNDS

    from .model import BASE_AXIS

    w = 2.0 * np.pi * np.asarray(freqs_hz, dtype=float)
    if rule == "presliding":
        return np.full(len(w), PRESLIDING_FRACTION * presliding_rad / len(w))
    base = base or BASE_AXIS[axis]
    angle = TABLE_2_6_BOUNDS.get(base, math.inf)
    largest = np.minimum(np.minimum(angle, TABLE_2_6_BOUNDS[f"{base}_rate"] / w),
                         TABLE_2_6_BOUNDS[f"{base}_acc"] / w ** 2)
    return largest / len(w)


def _record_interval(f_max: float, step_s: float, window_s: float) -> float:
    """The coarsest multiple of the step, at most :data:`MAX_RECORD_S`, with :data:`SAMPLES_PER_PERIOD`
    per period of ``f_max``, that divides the window."""
    n = max(1, int(min(MAX_RECORD_S, 1.0 / (SAMPLES_PER_PERIOD * f_max)) / step_s + 1e-9))
    steps = int(round(window_s / step_s))
    while steps % n:
        n -= 1
    return n * step_s


def loop_run(case: Case, axis: str, freqs_hz: Sequence[float], window_s: float, step_s: float,
             peak_torque_nm: float, trim_nm: Sequence[float], tau_s: float, seed: int) -> Run:
    """The loop-gain run of ``case`` on ``axis`` (phases drawn from ``seed`` and the axis)."""
    rng = np.random.default_rng([seed, ("outer", "inner").index(axis)])
    phases = rng.uniform(0.0, 2.0 * np.pi, len(freqs_hz))
    amp = component_amplitude(case.torque_fraction * peak_torque_nm, len(freqs_hz))
    return Run("loop", case.name, axis, tuple(float(f) for f in freqs_hz), (float(amp),) * len(freqs_hz),
               tuple(float(p) for p in phases), _on_step(settle_time(tau_s, window_s), step_s), window_s,
               step_s, step_s, tuple(float(t) for t in trim_nm), seed=seed)


def rejection_runs(case: Case, axis: str, freqs_hz: Sequence[float], step_s: float, presliding_rad: float,
                   trim_nm: Sequence[float], tau_s: float, seed: int, base: str | None = None,
                   rate_factor: float = 1.0, start_rate=None) -> list[Run]:
    """The deck-motion runs of ``case`` on ``axis``: one per comb of ``freqs_hz``, the deck moving about
    ``base`` (default the axis's own). The gimbal starts at ``start_rate(f, amplitudes)`` (rad/s; the
    linear model's steady state, :func:`gimbal_cosim.frequency.model.start_rate`) or, without one, at
    ``-rate_factor`` times the base rate (the relative rate its loop holds on that motion)."""
    runs = []
    for group in combs(freqs_hz, case.per_run):
        window = 1.0 / group[0]
        if len(group) == 1:
            window = math.ceil(MIN_DWELL_WINDOW_S / window) * window   # whole periods
        window = _on_step(window, step_s)
        f = on_grid(group, window, 0.5 / step_s)
        record = _record_interval(f[-1], step_s, window)
        amps = rejection_amplitudes(case.rejection, axis, f, presliding_rad, base)
        settle = _on_step(settle_time(tau_s, window), record)
        rate0 = (float(start_rate(f, amps)) if start_rate is not None
                 else -rate_factor * float(np.sum(amps * 2.0 * np.pi * f)))
        runs.append(Run("rejection", case.name, axis, tuple(float(x) for x in f),
                        tuple(float(a) for a in amps), (0.0,) * len(f), settle, window, record, step_s,
                        tuple(float(t) for t in trim_nm), initial_rate=rate0, seed=seed, base=base or ""))
    return runs


__all__ = ["MIN_SETTLE_S", "SETTLE_TIME_CONSTANTS", "SAMPLES_PER_PERIOD", "MAX_RECORD_S", "PRESLIDING_FRACTION",
           "COMB_RATIO", "MIN_DWELL_WINDOW_S", "Case", "CASES", "Run", "settle_time", "loop_frequencies", "combs",
           "rejection_amplitudes", "loop_run", "rejection_runs"]
