"""Benchmark: the whole tracking scenario (scenarios/track_plane.yaml, 20 s simulated).

Prints the wall time and real-time factor of the master running the five FMUs
(plant, actuators, controller at 1 kHz, environment at 1 kHz, tracker at
50 Hz), without the video (the demo writes it; its cost is printed
separately) and with it. Target (issue 5): at least 5 times faster than real
time, under 4 s of wall time for the 20 s.
"""
import tempfile
import time
from pathlib import Path

from gimbal_cosim import REPO_ROOT
from gimbal_cosim.runner import run_scenario


def run(video, repeats, controller=None):
    best = None
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "bench.yaml"
            extra = "" if video else "\ninstances:\n  tracker: {parameters: {video_file: ''}}\n"
            if controller:
                extra += f"  controller: {{fmu: {REPO_ROOT / 'fmus' / controller}}}\n"
            path.write_text(f"include: {REPO_ROOT / 'scenarios/track_plane.yaml'}{extra}\n")
            t0 = time.perf_counter()
            outcome = run_scenario(path, out_dir=Path(tmp) / "out", plots=False)
            wall = time.perf_counter() - t0
            if not outcome.result.ok:
                raise outcome.result.error
            best = wall if best is None else min(best, wall)
    return best


def main():
    sim = 20.0
    print("tracking scenario (scenarios/track_plane.yaml, 20 s simulated, best of 3; incl. set-up):")
    w = run(False, 3)
    print(f"  without video: {w:6.2f} s wall, {sim / w:5.1f} x real time "
          f"(target >= 5 x, < 4 s: {'met' if w < 4.0 else 'NOT met'})")
    wc = run(False, 3, controller="ControllerC.fmu")
    print(f"  without video, the native C controller (ControllerC.fmu) instead: {wc:6.2f} s wall, "
          f"{sim / wc:5.1f} x real time")
    wv = run(True, 1)
    print(f"  with camera.mp4 (1000 annotated 1080 x 800 frames): {wv:6.2f} s wall, {sim / wv:5.1f} x real time")


if __name__ == "__main__":
    main()
