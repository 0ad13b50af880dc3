"""The measurement's files: Bode plots (PNG), a Markdown table, report.html and every number as JSON.

``loop_<axis>.png``: the rate loop's gain and phase, measured (markers, one
per case) over the sampled linearisation (lines, per linear case) and the
continuous one (dotted). ``rejection_<axis>.png``: LOS rate over base rate,
the axis's own base angle (``rejection_outer_roll.png``: the outer axis's
LOS deviation against the deck's roll), measured over the same two models; a point whose standard error exceeds
:data:`NOISY` is drawn hollow (below the noise or the distortion).
frequency_response.md holds the tables; report.html the tables and the
figures (:mod:`gimbal_cosim.results.html`); frequency_response.json the
curves, margins, the cross-check and the runs.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..results.files import atomic_write, write_json
from ..results.html import FAIL, PASS, banner, el, join, number, page, png_data_uri, table
from .margins import Margins
from .measure import FREQ_TOL, GAIN_TOL_DB, PHASE_TOL_DEG, AxisResult, FrequencyResponse, dense_frequencies
from .model import BASE_AXIS, REJECTION_BASES, loop_gain, rejection
from .plan import CASES

#: Relative standard error above which a measured point is drawn hollow and marked in the tables.
NOISY = 0.3
#: Frequencies this close (relative) share a row of the rejection table.
SAME_HZ = 5e-3
COLOURS = {"rigid": "#0969da", "presliding": "#1a7f37", "as_built": "#cf222e"}
MARKERS = {"rigid": "o", "presliding": "s", "as_built": "^"}
MD_NAME, HTML_NAME, JSON_NAME = "frequency_response.md", "report.html", "frequency_response.json"


def db(x) -> np.ndarray:
    """``20 log10 |x|``."""
    return 20.0 * np.log10(np.abs(np.asarray(x)))


def deg(x) -> np.ndarray:
    """The phase of ``x`` unwrapped along the array, deg."""
    return np.degrees(np.unwrap(np.angle(np.asarray(x))))


def _fmt(x, digits=4):
    return "-" if x is None else number(float(x), digits)


def _phase_near(measured_deg: np.ndarray, reference_deg: np.ndarray) -> np.ndarray:
    """``measured_deg`` shifted by whole turns to lie nearest ``reference_deg`` (for plotting together)."""
    return measured_deg - 360.0 * np.round((measured_deg - reference_deg) / 360.0)


def near(f_hz: np.ndarray, f0: float) -> np.ndarray:
    """Indices of ``f_hz`` within :data:`SAME_HZ` of ``f0`` (a comb's and a dwell's grids differ slightly)."""
    return np.flatnonzero(np.abs(np.asarray(f_hz) / f0 - 1.0) <= SAME_HZ)


def plot_points(panels, f_hz, ok, colour, marker="o", ms=5, label=None, noisy_label=None) -> None:
    """Measured points: ``panels`` ``[(axes, values), ...]`` over ``f_hz``, filled where ``ok``, hollow
    elsewhere (a standard error above :data:`NOISY`); the labels on the first panel only."""
    for sel, face, text in ((ok, colour, label), (~ok, "none", noisy_label)):
        if np.any(sel):
            for k, (ax, y) in enumerate(panels):
                ax.semilogx(f_hz[sel], np.asarray(y)[sel], marker, ms=ms, color=colour, mfc=face,
                            label=text if k == 0 else None)


def _axes_results(fr: FrequencyResponse, axis: str) -> list[AxisResult]:
    return [r for r in fr.results if r.axis == axis]


def plot_loop(fr: FrequencyResponse, axis: str, path: Path) -> Path:
    """The Bode plot of ``axis``'s loop gain."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ag, ap) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True)
    results = _axes_results(fr, axis)
    for r in results:
        setup = fr.setups[r.case]
        colour = COLOURS.get(r.case, "k")
        if setup.checked:
            f = dense_frequencies(r.loop.f_hz[0], setup.step_s)
            Lm = loop_gain(setup.loop, f, axis)
            ag.semilogx(f, db(Lm), color=colour, lw=1.2, label=f"model, sampled ({CASES[r.case].title})")
            ap.semilogx(f, deg(Lm), color=colour, lw=1.2)
            if r.case == "rigid" or not any(fr.setups[x.case].checked and x.case == "rigid" for x in results):
                Lc = loop_gain(setup.loop, f, axis, sampled=False)
                ag.semilogx(f, db(Lc), color=colour, lw=1.0, ls=":", label=f"model, continuous ({CASES[r.case].title})")
                ap.semilogx(f, deg(Lc), color=colour, lw=1.0, ls=":")
        ph = _phase_near(np.degrees(np.angle(r.loop.values)), deg(r.loop_model))
        plot_points([(ag, db(r.loop.values)), (ap, ph)], r.loop.f_hz, r.loop.rel_err <= NOISY, colour,
                    MARKERS.get(r.case, "o"), 5, f"measured, {CASES[r.case].title}")
    main = results[0].margins   # the first case's (rigid, when measured): the loop as designed
    for a in (ag, ap):
        a.grid(True, which="both", alpha=0.3)
        if main.crossover_hz:
            a.axvline(main.crossover_hz, color="#6e7781", lw=0.8, ls="--")
    ag.axhline(0.0, color="#6e7781", lw=0.8)
    ap.axhline(-180.0, color="#6e7781", lw=0.8)
    ag.set_ylabel("|L| (dB)")
    ap.set_ylabel("phase of L (deg)")
    ap.set_xlabel("frequency (Hz)")
    ag.set_title(f"{axis} rate loop gain, broken at the motor command ({_controller_text(fr)})\n"
                 f"{CASES[results[0].case].title}: {_margins_text(main)}", fontsize=10)
    ag.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_rejection(fr: FrequencyResponse, axis: str, path: Path, base: str | None = None) -> Path | None:
    """The Bode plot of ``axis``'s disturbance rejection of the base angle ``base`` (default its own);
    None when nothing was measured."""
    base = base or BASE_AXIS[axis]
    results = [r for r in _axes_results(fr, axis) if base in r.rejections]
    if not results:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ag, ap) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True)
    drawn = set()
    for r in results:
        setup = fr.setups[r.case]
        rej = r.rejections[base]
        colour = COLOURS.get(r.case, "k")
        f = np.geomspace(rej.curve.f_hz[0], rej.curve.f_hz[-1], 400)
        if rej.model is not None and (setup.checked or not any(fr.setups[x.case].checked for x in results)):
            key = id(setup.loop)
            if key not in drawn:
                drawn.add(key)
                Rm = rejection(setup.loop, f, axis, base=base)
                Rc = rejection(setup.loop, f, axis, sampled=False, base=base)
                ag.semilogx(f, db(Rm), color=colour, lw=1.2, label="model, sampled as the co-simulation")
                ap.semilogx(f, deg(Rm), color=colour, lw=1.2)
                ag.semilogx(f, db(Rc), color=colour, lw=1.0, ls=":", label="model, continuous (the gimbal itself)")
                ap.semilogx(f, deg(Rc), color=colour, lw=1.0, ls=":")
        ph = np.degrees(np.angle(rej.curve.values))
        ph = _phase_near(ph, deg(rej.model) if rej.model is not None else deg(rej.curve.values))
        title = f"measured, {CASES[r.case].title}"
        plot_points([(ag, db(rej.curve.values)), (ap, ph)], rej.curve.f_hz, rej.curve.rel_err <= NOISY, colour,
                    MARKERS.get(r.case, "o"), 6, title, title + " (noise or distortion)")
    for a in (ag, ap):
        a.grid(True, which="both", alpha=0.3)
    ag.axhline(0.0, color="#6e7781", lw=0.8)
    ag.set_ylabel("|LOS rate / base rate| (dB)")
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel("frequency (Hz)")
    ag.set_title(f"{axis} axis ({LOS[axis]}): disturbance rejection, base {base} rate to LOS rate\n"
                 f"{_controller_text(fr)}", fontsize=10)
    ag.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


#: The LOS deviation each axis's rejection is measured in.
LOS = {"outer": "LOS right", "inner": "LOS up"}


def rejection_file(axis: str, base: str) -> str:
    """``rejection_<axis>.png`` for the axis's own base angle, ``rejection_<axis>_<base>.png`` for another."""
    return f"rejection_{axis}.png" if base == BASE_AXIS[axis] else f"rejection_{axis}_{base}.png"


#: The controller modes measured, as the plots and tables name them.
CONTROLLERS = {"rate": "the thesis's rate PIs (mode rate)", "stabilise": "the designed loops (mode stabilise)"}


def _modes(fr: FrequencyResponse) -> str:
    return ", ".join(dict.fromkeys(s.mode for s in fr.setups.values()))


def _controller_text(fr: FrequencyResponse) -> str:
    return ", ".join(CONTROLLERS.get(m, m) for m in _modes(fr).split(", "))


def _margins_text(m: Margins) -> str:
    gm = "GM inf" if m.gain_margin_db is None else f"GM {m.gain_margin_db:.1f} dB"
    pm = "-" if m.phase_margin_deg is None else f"{m.phase_margin_deg:.1f} deg"
    fc = "-" if m.crossover_hz is None else f"{m.crossover_hz:.3g} Hz"
    return f"crossover {fc}, PM {pm}, {gm}"


def _margin_cells(m: Margins) -> list[str]:
    gm = "inf" if m.gain_margin_db is None else f"{m.gain_margin_db:.2f} at {m.phase_crossover_hz:.4g} Hz"
    if m.lower_gain_margin_db is not None:
        gm += f"; lower {m.lower_gain_margin_db:.1f} at {m.lower_phase_crossover_hz:.3g} Hz"
    return [_fmt(m.crossover_hz), _fmt(m.phase_margin_deg), gm, _fmt(m.bandwidth_hz)]


def margin_rows(fr: FrequencyResponse) -> list[list[str]]:
    """Per axis and case: measured, the sampled and the continuous model's margins."""
    rows = []
    for r in fr.results:
        title = CASES[r.case].title
        setup = fr.setups[r.case]
        rows.append([r.axis, title, "measured"] + _margin_cells(r.margins))
        if setup.modelled:
            rows.append([r.axis, title, "model, sampled"] + _margin_cells(r.margins_model))
        if setup.checked:
            rows.append([r.axis, title, "model, continuous"] + _margin_cells(r.margins_continuous))
    return rows


MARGIN_HEAD = ["axis", "case", "from", "crossover (Hz)", "phase margin (deg)", "gain margin (dB)",
               "bandwidth (Hz)"]


def rejection_rows(fr: FrequencyResponse) -> tuple[list[str], list[list[str]]]:
    """The rejection table: one row per measured frequency, a column per axis, base angle and case (and
    model)."""
    cols, series = [], []
    for r in fr.results:
        for base, rej in r.rejections.items():
            what = f"{r.axis} ({base})"
            cols.append(f"{what}, {CASES[r.case].title}")
            series.append((rej.curve.f_hz, db(rej.curve.values), rej.curve.rel_err))
            if fr.setups[r.case].checked and rej.model is not None:
                cols.append(f"{what}, model sampled")
                series.append((rej.curve.f_hz, db(rej.model), np.zeros(len(rej.curve.f_hz))))
                cols.append(f"{what}, model continuous")
                series.append((rej.curve.f_hz, db(rej.continuous), np.zeros(len(rej.curve.f_hz))))
    rows = []
    table_hz = []
    for x in sorted(float(x) for f, _v, _e in series for x in f):   # a comb's and a dwell's grids differ slightly
        if not table_hz or x > table_hz[-1] * (1.0 + SAME_HZ):
            table_hz.append(x)
    for f0 in table_hz:
        cells, any_value = [number(f0, 3)], False
        for f, v, e in series:
            k = near(f, f0)
            if len(k):
                any_value = True
                cells.append(number(float(v[k[0]]), 4) + (" (noisy)" if e[k[0]] > NOISY else ""))
            else:
                cells.append("-")
        if any_value:
            rows.append(cells)
    return ["f (Hz)"] + cols, rows


def check_rows(fr: FrequencyResponse) -> list[list[str]]:
    """The cross-check of every linear case: the largest deviations and the verdict."""
    rows = []
    for r in fr.results:
        c = r.check
        if c is None:
            continue
        rows.append([r.axis, CASES[r.case].title, _fmt(c.loop_gain_db, 3), _fmt(c.loop_phase_deg, 3),
                     _fmt(c.rejection_gain_db, 3), _fmt(c.rejection_phase_deg, 3),
                     number(100.0 * r.peak_friction, 3), "pass" if c.passed else "FAIL: " + "; ".join(c.problems)])
    return rows


CHECK_HEAD = ["axis", "case", "loop gain: largest dev. (dB)", "(deg)", "rejection: largest dev. (dB)", "(deg)",
              "peak friction (% of Coulomb)", "verdict"]


def _md_table(head, rows) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def tolerance_text() -> str:
    """The cross-check's tolerance in words."""
    return (f"every measured point of a linear case within {GAIN_TOL_DB:g} dB and {PHASE_TOL_DEG:g} deg of the "
            f"linearisation sampled as the co-simulation runs it; its crossover, phase crossover and bandwidth "
            f"within {100 * FREQ_TOL:g} %, its margins within {PHASE_TOL_DEG:g} deg and {GAIN_TOL_DB:g} dB of the "
            f"model's at the same points")


def markdown(fr: FrequencyResponse) -> str:
    """frequency_response.md."""
    head, rows = rejection_rows(fr)
    parts = [f"# Frequency response: {fr.scenario.name}", "",
             f"Controller: {_controller_text(fr)}. Seed {fr.seed}; {len(fr.runs)} runs on {fr.workers} worker(s), {fr.wall_time:.1f} s. Cases: "
             + "; ".join(f"**{CASES[c].title}**: {CASES[c].what}" for c in fr.setups) + ".", "",
             "## Rate loop: margins and bandwidth", "",
             _md_table(MARGIN_HEAD, margin_rows(fr)), "",
             "## Disturbance rejection |LOS rate / base rate| (dB)", "",
             "Outer axis (LOS right) against the base yaw and roll rates, inner axis (LOS up) against the base "
             "pitch rate.", "",
             _md_table(head, rows) if rows else "(no rejection measured)", "",
             "## Cross-check against the design pipeline's linearisation", "",
             f"Tolerance: {tolerance_text()}.", "",
             _md_table(CHECK_HEAD, check_rows(fr)) if check_rows(fr) else "(no linear case measured)", ""]
    return "\n".join(parts)


def html_page(fr: FrequencyResponse, figures: list[Path]) -> str:
    """report.html: the verdict, the tables and the figures."""
    linear = [r for r in fr.results if r.check is not None]
    if not linear:
        verdict = banner(PASS if fr.results else FAIL, "measured (no linear case to cross-check)")
    elif fr.passed:
        verdict = banner(PASS, f"PASS: {len(linear)} linear case(s) agree with the linearisation",
                         tolerance_text())
    else:
        verdict = banner(FAIL, "FAIL: a linear case departs from the linearisation", tolerance_text())
    head, rows = rejection_rows(fr)
    body = join(
        el("h1", f"Frequency response: {fr.scenario.name}"),
        el("p", f"Controller: {_controller_text(fr)}. Seed {fr.seed}; {len(fr.runs)} runs on {fr.workers} worker(s) in {fr.wall_time:.1f} s.",
           class_="lead"),
        verdict,
        el("h2", "Rate loop: margins and bandwidth"),
        table(MARGIN_HEAD, margin_rows(fr), numeric=(3, 4, 6)),
        el("h2", "Disturbance rejection |LOS rate / base rate| (dB)"),
        table(head, rows, numeric=range(len(head))) if rows else el("p", "no rejection measured"),
        el("h2", "Cross-check"),
        table(CHECK_HEAD, check_rows(fr), numeric=(2, 3, 4, 5, 6)) if linear else el("p", "no linear case"),
        el("h2", "Figures"),
        [el("figure", el("img", src=png_data_uri(p), alt=p.stem), el("figcaption", p.name)) for p in figures],
        el("h2", "Cases"),
        el("ul", [el("li", el("b", CASES[c].title), f": {CASES[c].what}") for c in fr.setups]),
    )
    return page(f"frequency response: {fr.scenario.name}", body)


def as_json(fr: FrequencyResponse) -> dict:
    """Every number of the measurement."""
    def curve(f, v, e=None):
        out = {"f_hz": list(map(float, f)), "gain_db": list(map(float, db(v))),
               "phase_deg": list(map(float, np.degrees(np.angle(v))))}
        if e is not None:
            out["rel_std_error"] = list(map(float, e))
        return out

    def marg(m: Margins):
        return {k: getattr(m, k) for k in ("crossover_hz", "phase_margin_deg", "phase_crossover_hz",
                                             "gain_margin_db", "bandwidth_hz", "lower_gain_margin_db",
                                             "lower_phase_crossover_hz")}

    results = []
    for r in fr.results:
        entry = {"case": r.case, "axis": r.axis, "loop": curve(r.loop.f_hz, r.loop.values, r.loop.rel_err),
                 "loop_model": curve(r.loop.f_hz, r.loop_model),
                 "loop_continuous": curve(r.loop.f_hz, r.loop_continuous),
                 "margins": marg(r.margins), "margins_model": marg(r.margins_model),
                 "margins_continuous": marg(r.margins_continuous), "peak_friction_of_coulomb": r.peak_friction}
        for base, rej in r.rejections.items():   # the axis's own base angle as "rejection", others by name
            key = "rejection" if base == BASE_AXIS[r.axis] else f"rejection_{base}"
            entry[key] = curve(rej.curve.f_hz, rej.curve.values, rej.curve.rel_err)
            if rej.model is not None:
                entry.update({f"{key}_model": curve(rej.curve.f_hz, rej.model),
                              f"{key}_continuous": curve(rej.curve.f_hz, rej.continuous)})
        if r.check is not None:
            c = r.check
            entry["check"] = {"passed": c.passed, "loop_gain_db": c.loop_gain_db, "loop_phase_deg": c.loop_phase_deg,
                              "rejection_gain_db": c.rejection_gain_db, "rejection_phase_deg": c.rejection_phase_deg,
                              "margins": c.margins, "problems": c.problems}
        results.append(entry)
    return {"scenario": str(fr.scenario), "seed": fr.seed, "controller_mode": _modes(fr), "wall_time_s": fr.wall_time, "workers": fr.workers,
            "tolerance": {"gain_db": GAIN_TOL_DB, "phase_deg": PHASE_TOL_DEG, "frequency_rel": FREQ_TOL},
            "cases": {c: {"title": CASES[c].title, "what": CASES[c].what, "overrides": CASES[c].overrides,
                          "trim_nm": list(map(float, s.loop.trim_nm)), "tau_s": s.tau_s}
                      for c, s in fr.setups.items()},
            "results": results, "runs": fr.runs}


def write_all(fr: FrequencyResponse, out: Path) -> list[Path]:
    """Write the plots, frequency_response.md, frequency_response.json and report.html into ``out``."""
    out = Path(out)
    axes = list(dict.fromkeys(r.axis for r in fr.results))
    figures = []
    for axis in axes:
        figures.append(plot_loop(fr, axis, out / f"loop_{axis}.png"))
        for base in REJECTION_BASES[axis]:
            p = plot_rejection(fr, axis, out / rejection_file(axis, base), base)
            if p is not None:
                figures.append(p)
    text = markdown(fr)
    atomic_write(out / MD_NAME, lambda f: f.write(text))
    write_json(out / JSON_NAME, as_json(fr))
    html = html_page(fr, figures)
    atomic_write(out / HTML_NAME, lambda f: f.write(html))
    return figures + [out / MD_NAME, out / JSON_NAME, out / HTML_NAME]


__all__ = ["NOISY", "SAME_HZ", "LOS", "MD_NAME", "HTML_NAME", "JSON_NAME", "db", "deg", "near", "plot_points", "plot_loop",
           "plot_rejection", "rejection_file", "margin_rows", "MARGIN_HEAD", "rejection_rows", "check_rows", "CHECK_HEAD",
           "tolerance_text", "markdown", "html_page", "as_json", "write_all"]
