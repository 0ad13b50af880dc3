"""``gimbal-cosim report stabilisation``: the thesis's controller and the designed one side by side.

Writes a Markdown document (by default docs/STABILISATION-MEASURED.md) with
the tables of :func:`markdown`, and beside it, in ``img/``, the plots of
:data:`FIGURES`: the rough sea's line of sight, the tracking demo's pointing
error, the isolating runs, the rate loops' gain and the disturbance rejection
of both controllers.
"""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..frequency.report import LOS, NOISY, near, plot_points
from ..results.files import atomic_write, prepare_out_dir
from .runs import CAUSES, ROBUSTNESS, SEA, TRACK, Comparison, compare, robustness_factors

#: The plots, file names in ``img/`` beside the document.
FIGURES = {"los": "stabilisation_los.png", "tracking": "stabilisation_tracking.png",
           "causes": "stabilisation_causes.png", "loop": "stabilisation_loop.png",
           "rejection": "stabilisation_rejection.png"}
WHO = {"thesis": "thesis's rate loops", "designed": "designed"}
COLOURS = {"thesis": "#cf222e", "designed": "#0969da"}


def _rel(path: Path) -> str:
    from .. import REPO_ROOT

    try:
        return str(Path(path).resolve().relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def angle(x_urad: float, per_s: bool = False) -> str:
    """An angle (or an angular rate) given in urad, to 3 significant digits in urad or mrad."""
    unit = "rad/s" if per_s else "rad"
    if abs(x_urad) >= 1000.0:
        return f"{x_urad / 1000.0:.3g} m{unit}"
    return f"{x_urad:.3g} u{unit}"


def ratio(a: float, b: float) -> str:
    """``a / b`` to 2 significant digits, as an integer when it is one."""
    r = float(f"{a / b:.2g}")
    return f"{r:.0f}" if r >= 10 else f"{r:g}"


def _row(rows, group, label=None):
    for r in rows[group]:
        if label is None or r["label"] == label:
            return r
    raise KeyError(f"{group}: no run {label}")


def _m(row, metric, direction):
    return row["metrics"][(metric, f"derived.los_{direction}")]


#: The designed loops' gains and roll-offs, keyed by the thesis's rate-loop gains they take (0: no roll-off).
_THESIS_GAINS = {"controller.Kp_stab_outer": "Kp_rate_outer", "controller.Ki_stab_outer": "Ki_rate_outer",
                 "controller.Kp_stab_inner": "Kp_rate_inner", "controller.Ki_stab_inner": "Ki_rate_inner",
                 "controller.rolloff_hz_outer": None, "controller.rolloff_hz_inner": None}


def _thesis_gains(values: dict) -> bool:
    """The variant sets the designed loops to the thesis's rate-loop gains, without roll-off."""
    from gimbal_controller.params import DEFAULTS

    return all(k in values and values[k] == (0.0 if name is None else DEFAULTS[name])
               for k, name in _THESIS_GAINS.items())


def cause_label(values: dict) -> str:
    """What an isolating variant changes, in words (the keys it sets that these words do not cover,
    as ``key: value``)."""
    left = dict(values)
    if left.pop("controller.mode", None) == "rate":
        parts = ["thesis's rate loops (mode `rate`)"]
        if left.pop("plant.g", None) == 0.0:
            parts.append("no gravity (`plant.g: 0`)")
        if "plant.eps0" in left:
            parts.append(f"the boresight at `plant.eps0: {left.pop('plant.eps0'):g}`")
    else:
        sensor = "outer gyro" if left.pop("controller.los_sensor", "cross_gyro") == "outer_gyro" else \
            "cross-elevation gyro"
        parts = [f"designed, on the {sensor}, feedforward `{left.pop('controller.feedforward', 'full')}`"]
        if _thesis_gains(left):
            for k in _THESIS_GAINS:
                left.pop(k)
            parts.append("the thesis's rate-loop gains (its bandwidth), no roll-off")
    parts += [f"`{k}: {v}`" for k, v in left.items()]
    return ", ".join(parts)


def sea_rows(c: Comparison) -> list[list[str]]:
    """The rough sea's table: jitter RMS and peak, the ratio, the drift, per LOS axis."""
    th, de = _row(c.runs, "sea", "thesis"), _row(c.runs, "sea", "designed")
    rows = []
    for who, r in (("thesis", th), ("designed", de)):
        rows.append([f"{WHO[who]}: jitter RMS, peak"] + [f"{angle(_m(r, 'jitter_rms', d))}, "
                                                          f"{angle(_m(r, 'jitter_peak', d))}" for d in ("right", "up")])
    rows.append(["ratio of the RMS"] + [ratio(_m(th, "jitter_rms", d), _m(de, "jitter_rms", d)) for d in ("right", "up")])
    for who, r in (("thesis", th), ("designed", de)):
        rows.append([f"{WHO[who]}: drift"] + [angle(_m(r, "drift", d), per_s=True) for d in ("right", "up")])
    return rows


def cause_rows(c: Comparison) -> list[list[str]]:
    return [[cause_label(r["values"]), angle(_m(r, "jitter_rms", "right")), angle(_m(r, "jitter_rms", "up"))]
            for r in c.runs["causes"]]


def robustness_table(c: Comparison) -> tuple[list[str], list[list[str]]]:
    """Inertia factor down, friction factor across: jitter RMS right / up."""
    cells = {}
    for r in c.runs["robustness"]:
        cells[robustness_factors(r["values"])] = (f"{angle(_m(r, 'jitter_rms', 'right'))} / "
                                                  f"{angle(_m(r, 'jitter_rms', 'up'))}")
    inertia = sorted({k[0] for k in cells})
    friction = sorted({k[1] for k in cells})
    head = ["inertia \\ friction"] + [f"x {f:g}" for f in friction]
    rows = [[f"x {i:g}"] + [cells.get((i, f), "-") for f in friction] for i in inertia]
    return head, rows


def track_rows(c: Comparison) -> list[list[str]]:
    th, de = _row(c.runs, "track", "thesis"), _row(c.runs, "track", "designed")

    def cells(key, fmt):
        return [fmt(th["metrics"][key]), fmt(de["metrics"][key])]

    return [["pointing error RMS, from 4 s"] + cells(("rms", "derived.pointing_error"), lambda x: f"{x:.3g} mrad"),
            ["pointing error peak"] + cells(("peak", "derived.pointing_error"), lambda x: f"{x:.3g} mrad"),
            ["target's distance from the image centre, RMS"] + cells(("rms", "tracker.pixel_err"),
                                                                     lambda x: f"{x:.3g} px"),
            ["the tracker's estimate error, RMS"] + cells(("rms", "derived.estimate_error"),
                                                        lambda x: f"{x:.2g} mrad")]


def _margin_text(m) -> list[str]:
    gm = "inf" if m.gain_margin_db is None else f"{m.gain_margin_db:.1f} dB"
    if m.lower_gain_margin_db is not None:   # a phase crossing where |L| > 1 (frequency/margins.py)
        gm += f"; lower {m.lower_gain_margin_db:.1f} dB at {m.lower_phase_crossover_hz:.2g} Hz"
    return ["-" if m.crossover_hz is None else f"{m.crossover_hz:.3g} Hz",
            "-" if m.phase_margin_deg is None else f"{m.phase_margin_deg:.1f} deg", gm,
            "-" if m.bandwidth_hz is None else f"{m.bandwidth_hz:.3g} Hz"]


def loop_rows(c: Comparison) -> list[list[str]]:
    from ..frequency.plan import CASES

    rows = []
    for who in ("thesis", "designed"):
        for r in c.frequency[who].results:
            rows.append([WHO[who], r.axis, CASES[r.case].title] + _margin_text(r.margins))
    return rows


def _rejection(c: Comparison, who: str, axis: str, case: str = "as_built", base: str | None = None):
    from ..frequency.model import BASE_AXIS

    r = next((r for r in c.frequency[who].results if r.axis == axis and r.case == case), None)
    rej = None if r is None else r.rejections.get(base or BASE_AXIS[axis])
    return None if rej is None else rej.curve


#: The rejection paths, (axis, base angle): the LOS right against the deck's yaw and roll, up against pitch.
PATHS = (("outer", "yaw"), ("outer", "roll"), ("inner", "pitch"))
#: A rejection table's columns: (controller, case).
REJECTION_COLUMNS = (("thesis", "as_built"), ("designed", "as_built"), ("designed", "presliding"))


def _at(curve, f0):
    """``(value, rel_err)`` of ``curve`` at ``f0`` (a comb's and a dwell's grids differ slightly), or None."""
    if curve is None:
        return None
    k = near(curve.f_hz, f0)
    return None if not len(k) else (curve.values[k[0]], curve.rel_err[k[0]])


REJECTION_HEAD = ["f (Hz)", "thesis, as built", "designed, as built", "designed, linear", "gain (dB)"]


def rejection_rows(c: Comparison, axis: str, base: str) -> list[list[str]]:
    """Per frequency of the thesis's as-built curve: each column of :data:`REJECTION_COLUMNS` (dB), and how
    many dB more the designed controller rejects as built."""
    def cell(v):
        if v is None:
            return "-"
        return f"{20.0 * np.log10(abs(v[0])):.1f}" + (" (noisy)" if v[1] > NOISY else "")

    rows = []
    for f in _rejection(c, "thesis", axis, base=base).f_hz:
        got = [_at(_rejection(c, who, axis, case, base), f) for who, case in REJECTION_COLUMNS]
        th, de = got[0], got[1]
        gain = "-" if th is None or de is None else f"{20.0 * np.log10(abs(th[0]) / abs(de[0])):.0f}"
        rows.append([f"{f:.3g}"] + [cell(v) for v in got] + [gain])
    return rows


def _rejection_tables(c: Comparison) -> list[str]:
    lines = []
    for axis, base in PATHS:
        lines += [f"### {LOS[axis]} against the deck's {base}", "", *_table(REJECTION_HEAD,
                                                                               rejection_rows(c, axis, base)), ""]
    return lines


def _table(head, rows) -> list[str]:
    return (["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
            + ["| " + " | ".join(str(x) for x in row) + " |" for row in rows])


def markdown(c: Comparison, img: str = "img") -> str:
    """The document: every table, each with what it measured, and the figures."""
    from gimbal_design import stabilise

    from ..frequency.report import tolerance_text

    stop = "the quick runs' (--quick: 4 s, tracking 5 s)" if c.quick else "the scenarios' own (20 s)"
    head, rob = robustness_table(c)
    designed_rigid = [r for r in c.frequency["designed"].results if r.check is not None]
    verdict = "all pass" if all(r.check.passed for r in designed_rigid) else "FAIL"
    lines = [
        "# Stabilisation: the thesis's controller and the designed one, measured",
        "",
        "Generated by `gimbal-cosim report stabilisation` (do not edit: rerun it). Every figure below is measured "
        "afresh by that command, on the same scenarios and seeds for both controllers; docs/STABILISATION.md "
        "explains them. Run lengths: " + stop + ".",
        "",
        "## Rough sea: line-of-sight jitter",
        "",
        f"`{_rel(SEA['thesis'])}` (the thesis's rate loops, mode `rate`) and `{_rel(SEA['designed'])}` (mode "
        "`stabilise`): jitter about the least-squares line from 2 s, in the image's two axes.",
        "",
        *_table(["", "across the LOS (right)", "up"], sea_rows(c)),
        "",
        f"![LOS deviation on the rough sea, both controllers]({img}/{FIGURES['los']})",
        "",
        "## Isolating runs",
        "",
        f"`{_rel(CAUSES)}`: the designed controller's parts taken away in turn, and the thesis's loops with the "
        "causes removed.",
        "",
        *_table(["run", "right, RMS", "up, RMS"], cause_rows(c)),
        "",
        f"![jitter of the isolating runs]({img}/{FIGURES['causes']})",
        "",
        "## Robustness",
        "",
        f"`{_rel(ROBUSTNESS)}`: the plant's inertias and the actuators' friction constants times the factor, the "
        "controller unchanged; jitter RMS right / up.",
        "",
        *_table(head, rob),
        "",
        "## Tracking",
        "",
        f"`{_rel(TRACK['thesis'])}` (cascade PI) and `{_rel(TRACK['designed'])}` (mode `point`).",
        "",
        *_table(["", "cascade PI", "designed (`point`)"], track_rows(c)),
        "",
        f"![pointing error of the tracking demo, both controllers]({img}/{FIGURES['tracking']})",
        "",
        "## Rate loops, measured through the co-simulation",
        "",
        "`gimbal-cosim frequency-response` on both rough-sea scenarios (seed 1): the loop broken at the motor "
        "command, the other axis's loop closed. The designed loops without friction are checked against their "
        f"design model ({tolerance_text()}): {verdict}.",
        "",
        *_table(["controller", "axis", "case", "crossover", "phase margin", "gain margin", "bandwidth"],
                loop_rows(c)),
        "",
        f"![rate loop gain of both controllers]({img}/{FIGURES['loop']})",
        "",
        "## Disturbance rejection |LOS rate / base rate|",
        "",
        "The outer axis's LOS deviation (right) against the deck's yaw and roll, the inner axis's (up) against "
        "its pitch (dB). As built: sine dwells at the largest sinusoid the thesis's Table 2.6 allows at each "
        "frequency, friction sliding, gyro and IMU noise on; linear: the designed loops with friction in its "
        "pre-sliding range and no noise (combs of three frequencies at micro-radian amplitudes). Gain: how many "
        "dB more the designed controller rejects than the thesis's, as built.",
        "",
        *_rejection_tables(c),
        f"![disturbance rejection of both controllers]({img}/{FIGURES['rejection']})",
        "",
        "## The design's margins",
        "",
        "`gimbal-cosim design-stabilise`" + (" on its small grid (--quick)" if c.quick else "") + ":",
        "",
        stabilise.summary(c.design).rstrip(),
        "",
    ]
    return "\n".join(lines)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_los(c: Comparison, path: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for j, who in enumerate(("thesis", "designed")):
        r = _row(c.runs, "sea", who)
        t = r["series"]["time"]
        for i, d in enumerate(("right", "up")):
            y = r["series"][f"derived.los_{d}"]
            scale, unit = (1e-3, "mrad") if who == "thesis" else (1.0, "urad")
            ax = axes[i, j]
            ax.axvspan(t[0], 2.0, color="#eaeef2")   # before the metrics' window
            ax.plot(t, y * scale, color=COLOURS[who], lw=0.9)
            ax.set_ylabel(f"LOS {d} ({unit})")
            ax.grid(True, alpha=0.3)
            ax.set_title(f"{WHO[who]}: {d}, jitter RMS {angle(_m(r, 'jitter_rms', d))}", fontsize=9)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle("LOS deviation from its initial direction on the rough sea, same seeds (note the units; "
                 "the jitter is scored from 2 s, unshaded)", fontsize=10)
    return _save(fig, path)


def plot_tracking(c: Comparison, path: Path) -> Path:
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for who in ("thesis", "designed"):
        r = _row(c.runs, "track", who)
        t, y = r["series"]["time"], r["series"]["derived.pointing_error"]
        rms = r["metrics"][("rms", "derived.pointing_error")]
        label = f"{'cascade PI' if who == 'thesis' else 'designed (point)'}: {rms:.3g} mrad RMS from 4 s"
        a1.plot(t, y, color=COLOURS[who], lw=0.9, label=label)
        if who == "designed":
            a2.plot(t, y, color=COLOURS[who], lw=0.9, label=label)
    for a, who in ((a1, "thesis"), (a2, "designed")):   # the first second's slew to the target off the scale
        r = _row(c.runs, "track", who)
        after = r["series"]["derived.pointing_error"][r["series"]["time"] >= 2.0]
        a.set_ylim(0.0, 1.2 * float(np.max(after, initial=1e-3)))
    for a in (a1, a2):
        a.axvline(4.0, color="#6e7781", lw=0.8, ls="--")
        a.grid(True, alpha=0.3)
        a.set_ylabel("pointing error (mrad)")
        a.legend(fontsize=8, loc="upper right")
    first = _row(c.runs, "track", "thesis")["series"]["derived.pointing_error"].max()
    a1.set_title("tracking demo: pointing error, LOS to the true target (both controllers, same scene and seeds;\n"
                 f"the slew onto the target at the start, up to {first:.0f} mrad, is off the scale)", fontsize=10)
    a2.set_title("the designed controller alone (zoomed)", fontsize=9)
    a2.set_xlabel("time (s)")
    return _save(fig, path)


def plot_causes(c: Comparison, path: Path) -> Path:
    plt = _plt()
    rows = c.runs["causes"]
    labels = [cause_label(r["values"]).replace("`", "") for r in rows]
    y = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(10, 0.45 * len(rows) + 1.6))
    h = 0.38
    ax.barh(y - h / 2, [_m(r, "jitter_rms", "right") for r in rows], h, color="#0969da", label="right (across)")
    ax.barh(y + h / 2, [_m(r, "jitter_rms", "up") for r in rows], h, color="#1a7f37", label="up")
    ax.set_xscale("log")
    ax.set_yticks(y, labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("LOS jitter RMS on the rough sea (urad, log scale)")
    ax.grid(True, axis="x", which="both", alpha=0.3)
    ax.legend(fontsize=8)
    values = [_m(r, "jitter_rms", d) for r in rows for d in ("right", "up")]
    ax.set_xlim(min(values) / 2.0, max(values) * 2.0)
    fig.suptitle("isolating runs on the rough sea: what each part of the designed controller takes off", fontsize=10)
    return _save(fig, path)


def plot_loop(c: Comparison, path: Path) -> Path:
    from ..frequency.model import loop_gain
    from ..frequency.measure import dense_frequencies

    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.4), sharex=True)
    for j, axis in enumerate(("outer", "inner")):
        ag, ap = axes[0, j], axes[1, j]
        for who in ("thesis", "designed"):
            fr = c.frequency[who]
            for r in fr.results:
                if r.axis != axis or r.case == "presliding":   # as built beside the design model
                    continue
                if r.case == "rigid":
                    setup = fr.setups[r.case]
                    f = dense_frequencies(r.loop.f_hz[0], setup.step_s)
                    L = loop_gain(setup.loop, f, axis)
                    ag.semilogx(f, 20 * np.log10(abs(L)), color=COLOURS[who], lw=1.0,
                                label=f"{WHO[who]}: design model, sampled")
                    ap.semilogx(f, np.degrees(np.unwrap(np.angle(L))), color=COLOURS[who], lw=1.0)
                    continue
                ph = np.degrees(np.angle(r.loop.values))
                ph = np.where(ph > 0.0, ph - 360.0, ph)
                plot_points([(ag, 20 * np.log10(abs(r.loop.values))), (ap, ph)], r.loop.f_hz,
                            r.loop.rel_err <= NOISY, COLOURS[who], "o", 4, f"{WHO[who]}: measured, as built")
                if r.margins.crossover_hz:
                    for a in (ag, ap):
                        a.axvline(r.margins.crossover_hz, color=COLOURS[who], lw=0.7, ls="--")
        ag.axhline(0.0, color="#6e7781", lw=0.8)
        ap.axhline(-180.0, color="#6e7781", lw=0.8)
        ag.set_title(f"{axis} motor's rate loop (designed: {'cross-elevation' if axis == 'outer' else 'elevation'})",
                     fontsize=10)
        ag.set_ylabel("|L| (dB)")
        ap.set_ylabel("phase of L (deg)")
        ap.set_xlabel("frequency (Hz)")
        for a in (ag, ap):
            a.grid(True, which="both", alpha=0.3)
        ag.legend(fontsize=7)
    fig.suptitle("rate loop gain broken at the motor command, the other loop closed (dashed: crossovers)",
                 fontsize=10)
    return _save(fig, path)


def plot_rejection(c: Comparison, path: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.6), sharey=True)
    for ax, (axis, base) in zip(axes, PATHS):
        linear = _rejection(c, "designed", axis, "presliding", base)
        if linear is not None:
            ax.semilogx(linear.f_hz, 20 * np.log10(np.abs(linear.values)), "s--", ms=4, lw=0.8,
                        color=COLOURS["designed"], mfc="white", label="designed, linear (pre-sliding, no noise)")
        for who in ("thesis", "designed"):
            rej = _rejection(c, who, axis, base=base)
            db = 20 * np.log10(np.abs(rej.values))
            ax.semilogx(rej.f_hz, db, color=COLOURS[who], lw=0.8, alpha=0.6)
            plot_points([(ax, db)], rej.f_hz, rej.rel_err <= NOISY, COLOURS[who], "o", 6, f"{WHO[who]}, as built",
                        f"{WHO[who]} (noise or distortion)")
        ax.axhline(0.0, color="#6e7781", lw=0.8)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel("frequency (Hz)")
        ax.set_title(f"{LOS[axis]} against the deck's {base}", fontsize=10)
        ax.legend(fontsize=7, loc="lower right")
    axes[0].set_ylabel("|LOS rate / base rate| (dB)")
    fig.suptitle("disturbance rejection measured through the co-simulation (as built: Table 2.6 amplitudes)",
                 fontsize=10)
    return _save(fig, path)


PLOTS = {"los": plot_los, "tracking": plot_tracking, "causes": plot_causes, "loop": plot_loop,
         "rejection": plot_rejection}


def write(c: Comparison, out: Path) -> list[Path]:
    """The document at ``out`` and its plots in ``out.parent / "img"``."""
    out = Path(out)
    img = prepare_out_dir(out.parent / "img")
    paths = [PLOTS[k](c, img / name) for k, name in FIGURES.items()]
    text = markdown(c)
    atomic_write(out, lambda f: f.write(text))
    return paths + [out]


def report(out: str | Path, quick: bool = False, workers: int | None = None,
           progress: Callable | None = None, fmu_dir: str | Path | None = None) -> list[Path]:
    """Run everything (:func:`gimbal_cosim.stabilisation.runs.compare`) and write it (:func:`write`)."""
    out = Path(out)
    if out.is_dir():
        from gimbal_common.errors import GimbalCosimError

        raise GimbalCosimError(f"{out} is a directory; give the Markdown file to write")
    prepare_out_dir(out.parent)   # before the minutes of running, not after
    return write(compare(quick, workers, progress, fmu_dir), out)


__all__ = ["FIGURES", "angle", "ratio", "cause_label", "sea_rows", "cause_rows", "robustness_table", "track_rows",
           "loop_rows", "PATHS", "REJECTION_COLUMNS", "REJECTION_HEAD", "rejection_rows", "markdown", "plot_los", "plot_tracking", "plot_causes", "plot_loop",
           "plot_rejection", "write", "report"]
