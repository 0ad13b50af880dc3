"""A sweep's report.html: how many variants met the expectations, the statistics, the plot, every variant, provenance.

Made from the sweep's rows and its checked spec when the sweep's other files
are written (:func:`gimbal_cosim.sweeps.run.run_sweep`, after
:func:`gimbal_cosim.sweeps.output.write_all`); self-contained as
a run's report is (:mod:`gimbal_cosim.results.html`): the plot is a
``data:`` URI, and the page links to results.csv, summary.csv, results.md
and sweep.json beside it.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..results.files import atomic_write
from ..results.html import FAIL, INFO, PASS, WARN, banner, definitions, el, join, number, page, png_data_uri, table
from ..results.report import REPORT, bounds_text
from .output import PERCENTILES, SweepResult, metric_bounds, short_labels, summary
from .spec import Sweep

#: At most this many variants are listed one by one (results.csv holds them all).
MAX_ROWS = 2000
#: The sweep's other files the report links to, in this order.
SIBLINGS = ("results.csv", "summary.csv", "results.md", "sweep.json", "plot.png")


def within(value: float | None, lo: float | None, hi: float | None) -> bool | None:
    """Whether a metric value meets its bounds (None: no value)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    return (lo is None or value >= lo) and (hi is None or value <= hi) and not math.isinf(value)


def verdict(sweep: Sweep, result: SweepResult) -> tuple[str, str, list[str]]:
    """``(kind, headline, lines)`` of the banner.

    PASS: every variant ran and met every expectation. WARN: interrupted, or
    some variants missed an expectation (in a tuning sweep a result, not a
    failure). FAIL: a variant's run failed (``error``) or was ``lost``.
    INFO: no expectations to judge.
    """
    total, done = len(sweep.variants), len(result.rows)
    passed, failed = result.count("pass"), result.count("fail")
    broken = result.count("error", "lost")
    lines = []
    if broken:
        kind, head = FAIL, f"{broken} of {total} variants did not run to the end"
    elif result.interrupted:
        kind, head = WARN, f"INTERRUPTED: {done} of {total} variants finished"
    elif not sweep.labels:
        kind, head = INFO, f"all {total} variants ran; no expectations to judge"
    elif failed:
        kind, head = WARN, f"{passed} of {total} variants met every expectation; {failed} missed one"
    else:
        kind, head = PASS, f"PASS: all {total} variants met every expectation"
    counts = ", ".join(f"{n} {s}" for s, n in result.statuses.items() if n)
    lines.append(f"{counts}; {result.computed} computed, {result.cached} from the cache; "
                 f"{result.executor}, {number(result.wall_time, 3)} s")
    return kind, head, lines


def _summary_table(sweep: Sweep, result: SweepResult, bounds: dict) -> list:
    if not sweep.labels:
        return [el("p", "The base scenario has no expect: block.", class_="note")]
    ran = [r for r in result.rows.values() if r["status"] in ("pass", "fail")]
    rows = []
    for s, short in zip(summary(sweep, result.rows), short_labels(sweep.labels)):
        unit, lo, hi = bounds.get(s["metric"], ("", None, None))
        verdicts = [within((r.get("metrics") or {}).get(s["metric"]), lo, hi) for r in ran]
        met = sum(v is True for v in verdicts)
        judged = sum(v is not None for v in verdicts)
        rows.append(([el("code", short, title=s["metric"]), "" if unit == "1" else unit, bounds_text(lo, hi, unit),
                      f"{met} of {judged}", str(s["n_inf"]) if s["n_inf"] else ""]
                     + [number(s[k]) for k in ("mean", "std", "min", "p5", "p50", "p95", "max")],
                     None if met == judged else WARN))
    head = ["metric", "unit", "bound", "met", "inf", "mean", "std", "min", "p5", "median", "p95", "max"]
    return [table(head, rows, class_="wide", numeric=range(3, len(head))),
            el("p", f"Over the {len(ran)} variants that ran; percentiles {', '.join(map(str, PERCENTILES))} "
                    "and the count of each column in summary.csv.", class_="note")]


def _variants_table(sweep: Sweep, result: SweepResult, bounds: dict) -> list:
    short = short_labels(sweep.labels)
    rows = []
    for v in sweep.variants[:MAX_ROWS]:
        r = result.rows.get(v.index)
        cells = [str(v.index)] + [number(v.values.get(k)) for k in sweep.varied]
        if r is None:
            rows.append((cells + [el("span", "not run", class_=f"verdict {INFO}")] + ["-"] * (len(short) + 1), None))
            continue
        status = r["status"]
        kind = {"pass": PASS, "fail": WARN}.get(status, FAIL)
        metric_cells = []
        for lab in sweep.labels:
            value = (r.get("metrics") or {}).get(lab)
            _unit, lo, hi = bounds.get(lab, ("", None, None))
            ok = within(value, lo, hi)
            metric_cells.append(el("span", number(value), class_="fail-value" if ok is False else None))
        rows.append((cells + [el("span", status + (" (cached)" if r.get("cached") else ""), class_=f"verdict {kind}")]
                     + metric_cells + [number(r.get("wall_time"), 3)], None if status == "pass" else kind))
        if status in ("error", "lost") and r.get("message"):
            rows.append(el("tr", el("td", ""), el("td", r["message"], colspan=len(sweep.varied) + len(short) + 2,
                                                  class_="detail"), class_=FAIL))
    head = ["#"] + sweep.varied + ["status"] + short + ["wall [s]"]
    numeric = [0] + list(range(1 + len(sweep.varied), len(head)))
    numeric.remove(1 + len(sweep.varied))   # the status column
    parts = [table(head, rows, class_="wide variants", numeric=numeric)]
    if len(sweep.variants) > MAX_ROWS:
        parts.append(el("p", f"The first {MAX_ROWS} of {len(sweep.variants)} variants; results.csv has them all.",
                        class_="note"))
    return parts


def _provenance(sweep: Sweep, info: dict, out: Path) -> list:
    v0 = sweep.variants[0].values if sweep.variants else {}
    items = definitions([
        ("sweep file", el("code", str(sweep.path))),
        ("base scenario", el("code", str(sweep.scenario))),
        ("description", sweep.description or None),
        ("command", el("code", info["command"]) if info.get("command") else "not recorded (run from Python)"),
        ("working directory", el("code", info["cwd"]) if info.get("cwd") else None),
        ("finished", info.get("finished")),
        ("variants", f"{len(sweep.variants)}: " + ", ".join(
            f"{n} {o}" for o, n in _origins(sweep).items())),
        ("varied", ", ".join(sweep.varied) or "-"),
        ("every variant", ", ".join(f"{k} = {number(v0.get(k))}" for k in sweep.fixed) or None),
        ("ran on", f"{info.get('executor', '?')}, {number(info.get('wall_time_s'), 3)} s"),
    ])
    fmus = [[el("strong", name), el("code", str(r.spec.fmu)), el("code", r.sha256)]
            for name, r in sweep.system.instances.items()]
    files = [el("a", name, href=name) for name in SIBLINGS if (out / name).is_file()]
    return [items, el("h3", "FMUs"), table(["instance", "file", "SHA-256"], fmus, class_="wide fmus"),
            el("h3", "Files"), el("p", join(*[join(f, "  ") for f in files]) if files else "-")]


def _origins(sweep: Sweep) -> dict:
    out = {}
    for v in sweep.variants:
        out[v.origin] = out.get(v.origin, 0) + 1
    return out


def sweep_report(out: str | Path, sweep: Sweep, result: SweepResult, info: dict | None = None) -> str:
    """The sweep's report as an HTML5 document.

    Parameters
    ----------
    out : path-like
        The sweep's output directory (its plot.png is inlined when there).
    sweep : Sweep
    result : SweepResult
    info : dict, optional
        sweep.json's content (command, cluster, times).
    """
    out = Path(out)
    info = info or {}
    bounds = metric_bounds(sweep)
    kind, headline, lines = verdict(sweep, result)
    plot = out / "plot.png"
    sections = [("summary", "Metrics over the variants", _summary_table(sweep, result, bounds))]
    if plot.is_file():
        sections.append(("plot", "Plot", [el("figure", el("img", src=png_data_uri(plot), alt="the sweep's metrics"),
                                             el("figcaption", el("a", "plot.png", href="plot.png")))]))
    sections += [("variants", "Variants", _variants_table(sweep, result, bounds)),
                 ("provenance", "Provenance", _provenance(sweep, info, out))]
    name = sweep.path.name
    body = [el("header", el("h1", f"Sweep {name}"),
               el("p", sweep.description or "", " (base scenario ", el("code", sweep.scenario.name), ")",
                  class_="lead"),
               banner(kind, headline, *lines),
               el("nav", [el("a", title, href=f"#{key}") for key, title, _ in sections]))]
    body += [el("section", el("h2", title), content, id=key) for key, title, content in sections]
    return page(f"Sweep {name}: {headline}", body)


def write_sweep_report(out: str | Path, sweep: Sweep, result: SweepResult, info: dict | None = None) -> Path:
    """Write ``out/report.html`` (:func:`sweep_report`), whole or not at all; returns its path."""
    path = Path(out) / REPORT
    text = sweep_report(out, sweep, result, info)
    atomic_write(path, lambda f: f.write(text))
    return path


__all__ = ["sweep_report", "write_sweep_report", "verdict", "within", "MAX_ROWS"]
