"""How long a run's report.html takes to write (``make bench``): it is written on every run, the demo's too.

Runs the demo scenario (scenarios/track_plane.yaml, with camera.mp4 and its
six plots) for ``--stop`` simulated seconds into a temporary directory, then
times :func:`gimbal_cosim.results.report.write_run_report` on it, best of
``--repeats``: reading run.json and metrics.json, base64-encoding the PNGs,
writing the page. The report does not grow with the simulated time (the
video is linked, not inlined; the plots are the same six figures), so a short
run measures the demo's cost. Target: well under 0.5 s.

    python bench/bench_report.py [--stop S] [--repeats R]
"""
import argparse
import tempfile
import time
from pathlib import Path

from gimbal_cosim import REPO_ROOT
from gimbal_cosim.results.report import write_run_report
from gimbal_cosim.runner import run_scenario

TARGET = 0.5


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--stop", type=float, default=2.0, help="simulated time of the run, s")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "demo.yaml"
        path.write_text(f"include: {REPO_ROOT / 'scenarios/track_plane.yaml'}\nstop_time: {args.stop}\n")
        out = Path(tmp) / "out"
        run_scenario(path, out_dir=out)
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            report = write_run_report(out)
            times.append(time.perf_counter() - t0)
        pngs = sum(p.stat().st_size for p in out.glob("*.png"))
        print(f"report.html of the demo scenario ({len(list(out.glob('*.png')))} plots, {pngs / 1e3:.0f} kB of PNG; "
              f"the video linked): {report.stat().st_size / 1e3:.0f} kB written in {1e3 * min(times):.1f} ms, "
              f"best of {args.repeats} (target < {TARGET} s: {'met' if min(times) < TARGET else 'NOT met'})")


if __name__ == "__main__":
    main()
