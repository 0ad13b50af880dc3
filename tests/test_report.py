"""The HTML reports (gimbal_cosim.results.report, gimbal_cosim.sweeps.report): a run's and a
sweep's report.html, parsed strictly as HTML5 (html5lib), and rendered in a real browser
(Debian's chromium, headless) where it is installed.

The expectations' values come from the test slaves' closed forms: MtClock's ``t_end`` is the
end of its last step, so its peak over a run is the stop time.
"""
import base64
import io
import json
import logging
import shutil
import subprocess
import textwrap
from pathlib import Path

import html5lib
import numpy as np
import pytest

from gimbal_cosim.cli import main
from gimbal_cosim.results.html import FAIL, INFO, PASS, WARN, Markup, el
from gimbal_cosim.results.report import REPORT, bound_use, bounds_text, run_report, verdict, write_run_report
from gimbal_cosim.runner import run_scenario

REPO = Path(__file__).resolve().parents[1]
#: A description that is wrong as HTML in every way it can be: it must come out as this text.
NASTY = """<script>alert("x")</script> & 'quoted' <b>bold</b> \u00fc"""


def parse(path):
    """The document, parsed strictly (html5lib raises on any parse error), without namespaces."""
    return html5lib.HTMLParser(strict=True, namespaceHTMLElements=False).parse(Path(path).read_text(encoding="utf-8"))


def text(node):
    return "".join(node.itertext()).strip()


def no_network(doc):
    """Every address in the page is a data: URI, an anchor or a file beside it (no scheme, no host)."""
    from urllib.parse import urlsplit

    for node in doc.iter():
        for attr in ("src", "href"):
            url = node.get(attr)
            if url is not None:
                parts = urlsplit(url)
                assert parts.scheme in ("", "data") and not parts.netloc and not url.startswith("/"), url


def clock_scenario(tmp_path, mt_dir, stop=0.05, extra=""):
    """MtClock for ``stop`` s in steps of 1 ms, with a met and an unmet bound on the peak of t_end (= stop)."""
    path = tmp_path / "clock.yaml"
    path.write_text(textwrap.dedent(f"""\
        description: {json.dumps(NASTY)}
        stop_time: {stop}
        instances:
          clock: {{fmu: {mt_dir}/MtClock.fmu, step: 0.001}}
        record: {{signals: [clock.t_end, clock.steps]}}
        expect:
          metrics:
            - {{metric: peak, signal: clock.t_end, max: {stop}}}
            - {{metric: peak, signal: clock.t_end, min: 0.5, max: 1.0}}
        plots:
          - {{title: "the clock's <end> & steps", signals: [clock.t_end], file: "t&end.png"}}
        {extra}"""))
    return path


# ------------------------------------------------------------ building markup
def test_text_and_attributes_are_escaped_and_markup_is_not():
    page = el("p", "a < b & c", el("b", "x"), None, ["y", 1.5], title='say "hi" <now>', data_row=3, hidden=True,
              class_=None)
    assert page == '<p title="say &quot;hi&quot; &lt;now&gt;" data-row="3" hidden>a &lt; b &amp; c<b>x</b>y1.5</p>'
    assert isinstance(page, Markup) and el("img", src="a b.png") == '<img src="a b.png">'
    with pytest.raises(ValueError, match="void"):
        el("br", "text")


def test_verdict_of_a_run():
    done = {"status": "completed"}
    assert verdict(done, [{"name": "a", "pass": True}])[:2] == (PASS, "PASS: all 1 expectations met")
    kind, head, lines = verdict(done, [{"name": "a", "pass": True}, {"name": "b", "pass": False}])
    assert (kind, head, lines) == (FAIL, "FAIL: 1 of 2 expectations not met", ["not met: b"])
    assert verdict(done, [])[0] == INFO
    assert verdict({"status": "failed", "message": "plant: NaN"}, None) == (FAIL, "RUN FAILED: nothing judged",
                                                                          ["plant: NaN"])
    assert verdict({"status": "interrupted", "message": "Ctrl-C"}, [])[0] == WARN


def test_bounds_and_their_use():
    assert bounds_text(None, 19.2, "mrad") == "\u2264 19.2 mrad"
    assert bounds_text(0.5, None, "1") == "\u2265 0.5"
    assert bounds_text(-0.01, 0.01, "rad") == "-0.01 \u2026 0.01 rad"
    assert bounds_text(None, None) == "-"
    assert bound_use(14.4, None, 19.2) == pytest.approx(0.75)     # 14.4 / 19.2
    assert bound_use(2.0, 0.5, None) == pytest.approx(0.25)       # a lower bound: 0.5 / 2
    assert bound_use(0.0, None, 0.0) is None and bound_use(float("nan"), None, 1.0) is None


# ------------------------------------------------------------ a run's report
def test_a_run_writes_a_strict_html5_report_with_its_verdicts_plots_and_provenance(tmp_path, mt_dir):
    out = tmp_path / "out <&>"
    code = main(["run", str(clock_scenario(tmp_path, mt_dir)), "--out", str(out), "--quiet"])
    assert code == 1                                   # the second bound is not met
    doc = parse(out / REPORT)
    assert not doc.findall(".//script")                # the description's <script> is text
    assert text(doc.find(".//header/p")) == NASTY
    assert doc.find(".//section[@id='verdict']").get("data-verdict") == FAIL
    assert text(doc.find(".//section[@id='verdict']/p")) == "FAIL: 1 of 2 expectations not met"
    rows = doc.findall(".//table[@class='expectations']/tbody/tr")
    cells = [[text(td) for td in r.findall("td")] for r in rows]
    # t_end has no unit: the metric's is "1", shown as none
    assert cells[0] == ["peak(clock.t_end)", "0.05", "", "\u2264 0.05", "100 %", "pass"]
    assert cells[1] == ["peak(clock.t_end)", "0.05", "", "0.5 \u2026 1", "-", "FAIL"]
    assert rows[1].get("class") == FAIL
    # the plot, inline: the same bytes as the PNG the run wrote
    (img,) = doc.findall(".//section[@id='plots']//img")
    assert img.get("alt") == "the clock's <end> & steps"
    head, data = img.get("src").split(",", 1)
    assert head == "data:image/png;base64" and base64.b64decode(data) == (out / "t&end.png").read_bytes()
    # provenance from run.json, the command that ran it among it
    info = json.loads((out / "run.json").read_text())
    assert info["command"].startswith("gimbal-cosim run ") and info["cwd"] and info["finished"]
    prov = text(doc.find(".//section[@id='provenance']"))
    for fact in (info["command"], info["instances"]["clock"]["guid"], info["instances"]["clock"]["sha256"],
                 "gauss-seidel"):
        assert fact in prov
    assert [a.get("href") for a in doc.findall(".//section[@id='provenance']//a")] == \
        ["results.csv", "metrics.json", "run.json"]
    assert not doc.findall(".//video")                 # no instance wrote a video
    no_network(doc)
    assert not list(out.glob(".report.html.*"))        # no temporary file left


def test_a_failed_run_s_report_says_so_with_the_message(tmp_path, mt_dir):
    path = tmp_path / "faulty.yaml"
    path.write_text(f"stop_time: 0.05\ninstances:\n  faulty: {{fmu: {mt_dir}/MtFaulty.fmu, step: 0.001, "
                    "parameters: {t_discard: 0.03}}\n")
    outcome = run_scenario(path, tmp_path / "out")
    assert outcome.result.status == "failed"
    doc = parse(tmp_path / "out" / REPORT)
    banner = doc.find(".//section[@id='verdict']")
    assert banner.get("data-verdict") == FAIL
    assert text(banner).startswith("RUN FAILED: nothing judged") and outcome.result.message in text(banner)


def test_a_report_that_cannot_be_written_costs_nothing_else(tmp_path, mt_dir, monkeypatch, caplog):
    import gimbal_cosim.runner as runner

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(runner, "write_run_report", broken)
    with caplog.at_level(logging.ERROR, logger="gimbal_cosim"):
        outcome = run_scenario(clock_scenario(tmp_path, mt_dir), tmp_path / "out")
    assert outcome.result.ok and len(outcome.checks) == 2
    for name in ("results.csv", "metrics.json", "run.json", "t&end.png"):
        assert (tmp_path / "out" / name).is_file()
    assert not (tmp_path / "out" / REPORT).exists()
    assert "report of clock.yaml could not be written: [Errno 28] No space left on device" in caplog.text


def test_a_report_is_written_whole_or_the_old_one_stays(tmp_path, mt_dir, monkeypatch):
    import gimbal_cosim.results.report as report

    out = tmp_path / "out"
    run_scenario(clock_scenario(tmp_path, mt_dir), out)
    before = (out / REPORT).read_text()

    def broken(path):
        raise MemoryError("while encoding a plot")

    monkeypatch.setattr(report, "png_data_uri", broken)
    with pytest.raises(MemoryError):
        write_run_report(out)
    assert (out / REPORT).read_text() == before and not list(out.glob(".report.html.*"))


def test_check_writes_a_report_per_scenario(tmp_path, mt_dir, capsys):
    path = clock_scenario(tmp_path, mt_dir)
    assert main(["check", str(path), "--out", str(tmp_path / "checked"), "--quiet"]) == 1
    doc = parse(tmp_path / "checked" / "clock" / REPORT)
    assert len(doc.findall(".//table[@class='expectations']/tbody/tr")) == 2
    info = json.loads((tmp_path / "checked" / "clock" / "run.json").read_text())
    assert info["command"].startswith("gimbal-cosim check ")


# ------------------------------------------------------------ a sweep's report
def clock_sweep(tmp_path, mt_dir):
    """Three stop times against ``peak(t_end) <= 0.05``: 0.03 and 0.05 meet it, 0.08 does not."""
    (tmp_path / "base.yaml").write_text(textwrap.dedent(f"""\
        description: a clock
        stop_time: 0.05
        instances:
          clock: {{fmu: {mt_dir}/MtClock.fmu, step: 0.001}}
        record: {{signals: [clock.t_end]}}
        expect:
          metrics:
            - {{metric: peak, signal: clock.t_end, max: 0.05}}
        """))
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("description: stop times <and> more\nscenario: base.yaml\n"
                     "grid:\n  stop_time: [0.03, 0.05, 0.08]\n")
    return ["sweep", str(sweep), "--sequential", "--quiet", "--no-cache", "--out", str(tmp_path / "out")]


def test_a_sweep_writes_a_strict_html5_report(tmp_path, mt_dir):
    assert main(clock_sweep(tmp_path, mt_dir)) == 0
    doc = parse(tmp_path / "out" / REPORT)
    banner = doc.find(".//section[@id='verdict']")
    assert banner.get("data-verdict") == WARN
    assert text(banner.find("p")) == "2 of 3 variants met every expectation; 1 missed one"
    assert text(doc.find(".//header/p")).startswith("stop times <and> more")
    (summary,) = doc.findall(".//section[@id='summary']//tbody/tr")
    cells = [text(td) for td in summary.findall("td")]
    # met 2 of 3; mean (0.03 + 0.05 + 0.08) / 3, min 0.03, max 0.08
    assert cells[:4] == ["peak(clock.t_end)", "", "\u2264 0.05", "2 of 3"]
    assert cells[5] == "0.05333" and cells[7] == "0.03" and cells[-1] == "0.08"
    variants = doc.findall(".//section[@id='variants']//tbody/tr")
    assert [[text(td) for td in r.findall("td")][:4] for r in variants] == [
        ["0", "0.03", "pass", "0.03"], ["1", "0.05", "pass", "0.05"], ["2", "0.08", "fail", "0.08"]]
    assert variants[2].find(".//span[@class='fail-value']") is not None
    head, data = doc.find(".//section[@id='plot']//img").get("src").split(",", 1)
    assert base64.b64decode(data) == (tmp_path / "out" / "plot.png").read_bytes()
    no_network(doc)
    assert "gimbal-cosim sweep " in text(doc.find(".//section[@id='provenance']"))


def test_a_sweep_report_that_cannot_be_written_costs_nothing_else(tmp_path, mt_dir, monkeypatch, caplog):
    import gimbal_cosim.sweeps.run as sweep_run

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(sweep_run, "write_sweep_report", broken)
    with caplog.at_level(logging.ERROR, logger="gimbal_cosim"):
        assert main(clock_sweep(tmp_path, mt_dir)) == 0
    for name in ("results.csv", "summary.csv", "results.md", "sweep.json", "plot.png"):
        assert (tmp_path / "out" / name).is_file()
    assert not (tmp_path / "out" / REPORT).exists()
    assert "report of sweep sweep.yaml could not be written: [Errno 28] No space left on device" in caplog.text


# ------------------------------------------------------------ in a browser
def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


CHROMIUM = _chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium to render the report in: `apt-get install chromium` (Debian; "
                             "`make test` installs it when run as root)")

#: Put into a copy of the report beside it: what the browser made of the page, as JSON on <html>.
PROBE = """<script>
(async () => {
  const box = e => { const b = e.getBoundingClientRect();
                     return [b.left + scrollX, b.top + scrollY, b.width, b.height].map(Math.round); };
  const out = {height: document.documentElement.scrollHeight};
  const v = document.querySelector("video");
  if (v) {
    await new Promise(done => { if (v.readyState >= 2) done();
      v.addEventListener("loadeddata", done); v.addEventListener("error", done); setTimeout(done, 8000); });
    out.video = {ready: v.readyState, width: v.videoWidth, height: v.videoHeight, duration: v.duration,
                 error: v.error && v.error.code, src: v.currentSrc};
  }
  const inner = i => { const b = i.getBoundingClientRect();   // inside the border
                       return [b.left + scrollX + i.clientLeft, b.top + scrollY + i.clientTop, i.clientWidth,
                               i.clientHeight].map(Math.round); };
  out.images = [...document.images].map(i => ({done: i.complete, w: i.naturalWidth, h: i.naturalHeight,
                                              box: inner(i)}));
  out.table = box(document.querySelector("table.expectations"));
  out.banner = box(document.getElementById("verdict"));
  document.documentElement.setAttribute("data-probe", JSON.stringify(out));
})();
</script>"""


def browse(page, tmp_path, *args):
    """Run headless chromium on ``page`` (a file) with ``args``; its stdout."""
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--mute-audio",
           "--force-device-scale-factor=1", f"--user-data-dir={tmp_path / 'chromium-profile'}",
           "--virtual-time-budget=10000", *args, page.resolve().as_uri()]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


@pytest.fixture(scope="module")
def tracking_run(tmp_path_factory, fmu_dir):
    """0.3 s of the tracking scenario (15 camera frames, camera.mp4) with a met and an unmet bound."""
    from gimbal_cosim import REPO_ROOT

    d = tmp_path_factory.mktemp("tracking")
    fmus = {"environment": "Environment", "actuators": "Actuators", "plant": "GimbalPlant",
            "controller": "Controller", "tracker": "Tracker"}
    path = d / "scenario.yaml"
    path.write_text(json.dumps({
        "include": str(REPO_ROOT / "scenarios/track_plane.yaml"), "stop_time": 0.3,
        "instances": {i: {"fmu": str(fmu_dir / f"{n}.fmu")} for i, n in fmus.items()},
        # the first frame locks (0.02 s); the start-up pointing error (hundreds of mrad) is far above 1e-6
        "expect": {"reference": None, "metrics": [
            {"metric": "first_time", "signal": "tracker.locked", "level": 1, "max": 0.04},
            {"metric": "peak", "signal": "derived.pointing_error", "max": 1e-6}]}}))
    out = d / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 1
    return out


@needs_chromium
def test_the_run_report_renders_in_chromium_with_its_table_plots_and_video(tracking_run, tmp_path):
    from PIL import Image

    out = tracking_run
    report = (out / REPORT).read_text(encoding="utf-8")
    probe = out / "probe.html"                        # beside the report: the video's relative URL holds
    probe.write_text(report.replace("</body>", PROBE + "</body>"), encoding="utf-8")
    dom = browse(probe, tmp_path, "--window-size=1200,900", "--dump-dom")
    doc = html5lib.parse(dom, namespaceHTMLElements=False)
    seen = json.loads(doc.get("data-probe"))
    rows = doc.findall(".//table[@class='expectations']/tbody/tr")
    assert [text(r.findall("td")[-1]) for r in rows] == ["pass", "FAIL"]
    parse(out / REPORT)                                # strict HTML5 with a video in it too
    no_network(doc)
    # every plot decoded at the PNG's own size
    pngs = [Image.open(io.BytesIO(base64.b64decode(i.get("src").split(",", 1)[1])))
            for i in doc.findall(".//section[@id='plots']//img")]
    assert len(pngs) == len(list(out.glob("*.png"))) == 6
    assert [(i["done"], i["w"], i["h"]) for i in seen["images"]] == [(True, *p.size) for p in pngs]
    # the video, from the file beside the report: H.264 decoded (a frame is there), 15 frames at 50 fps
    assert seen["video"]["error"] is None and seen["video"]["ready"] >= 2, seen["video"]
    assert (seen["video"]["width"], seen["video"]["height"]) == (1080, 800)
    assert seen["video"]["duration"] == pytest.approx(0.3, abs=0.021)
    assert seen["video"]["src"] == (out / "camera.mp4").as_uri()

    # the screenshot of the whole page: the verdict, the table with its text, the plots as drawn
    shot = tmp_path / "report.png"
    browse(probe, tmp_path, f"--window-size=1200,{seen['height']}", f"--screenshot={shot}")
    rgb = np.asarray(Image.open(shot).convert("RGB"))
    assert rgb.shape == (seen["height"], 1200, 3)
    coarse = (rgb.astype(np.int32) // 8) @ np.array([1024, 32, 1])       # colours to 5 bits a channel
    assert len(np.unique(coarse)) > 200                                   # a page, not a blank
    pixels = rgb.astype(float)

    def region(b):
        x, y, w, h = b
        return pixels[y:y + h, x:x + w]

    banner = region(seen["banner"])
    assert np.allclose(np.median(banner.reshape(-1, 3), axis=0), (0xcf, 0x22, 0x2e), atol=3)  # FAIL's red
    table = region(seen["table"])
    ink = (table.mean(axis=2) < 128).mean()
    assert 0.01 < ink < 0.4                                               # text in it
    assert (np.abs(table - (0xff, 0xeb, 0xe9)).max(axis=2) < 3).mean() > 0.05   # the unmet row, tinted
    for seen_img, png in zip(seen["images"], pngs):
        drawn = region(seen_img["box"])
        assert drawn.shape[:2] == (png.size[1], png.size[0])
        assert np.abs(drawn - np.asarray(png.convert("RGB"), float)).mean() < 4.0   # the plot itself
