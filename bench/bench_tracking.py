"""Benchmark: the whole tracking scenario (scenarios/track_plane.yaml, 20 s simulated).

Prints the wall time and real-time factor of the master running the five FMUs
(plant, actuators, controller at 1 kHz, environment at 1 kHz, tracker at
50 Hz), set-up included (loading, initialisation, writing results.csv and
metrics.json; no plots):

* as the scenario says: the tracker and the environment in worker processes
  (scenarios/systems/tracking.yaml, ``separate_process``); the first run
  starts the workers (and the tracker's imports, SciPy through filterpy), the
  later ones reuse them; best of three;
* every instance in this process (``separate_processes=False``), best of three;
* with the native C controller (ControllerC.fmu) instead of Controller.fmu;
* in a fresh process, as a user runs it: ``gimbal-cosim run`` (its own
  imports, and the plots), with the run's own wall time from run.json;
* with the annotated camera.mp4 (the demo), once.

Target: at least 5 times faster than real time, under 4 s of wall
time for the 20 s. The VM's speed varies by up to a factor of two from one
quarter of an hour to the next, so the bench first prints a yardstick (the
plain plant model's step); the per-block split of a run is printed by
``python bench/bench_tracking.py --split``.
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from gimbal_cosim import REPO_ROOT
from gimbal_cosim.runner import run_scenario

SIM = 20.0


def scenario_file(tmp, video, controller=None):
    path = Path(tmp) / "bench.yaml"
    extra = "" if video else "\ninstances:\n  tracker: {parameters: {video_file: ''}}\n"
    if controller:
        extra += ("" if extra else "\ninstances:\n") + f"  controller: {{fmu: {REPO_ROOT / 'fmus' / controller}}}\n"
    path.write_text(f"include: {REPO_ROOT / 'scenarios/track_plane.yaml'}{extra}\n")
    return path


def run(video=False, repeats=3, controller=None, separate=True):
    """Wall times (s) of ``repeats`` runs, in order."""
    walls = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            path = scenario_file(tmp, video, controller)
            t0 = time.perf_counter()
            outcome = run_scenario(path, out_dir=Path(tmp) / "out", plots=False, separate_processes=separate)
            walls.append(time.perf_counter() - t0)
            if not outcome.result.ok:
                raise outcome.result.error
    return walls


def fresh_process():
    """``gimbal-cosim run`` in a new interpreter: (command wall, run wall from run.json)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = scenario_file(tmp, video=False)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "gimbal_cosim", "run", str(path), "--out", str(Path(tmp) / "out"),
                        "--quiet"], check=True)
        wall = time.perf_counter() - t0
        info = json.loads((Path(tmp) / "out" / "run.json").read_text())
    return wall, info["wall_time_s"]


def machine_speed():
    """Median time (us) of the plain ``PlantModel.step`` (defaults, no noise): how fast the
    machine runs Python right now. 22-24 us on this VM at its usual speed."""
    import statistics

    from gimbal_plant.model import PlantModel

    model, u = PlantModel(), (0.1, 0.2) + (0.0,) * 9
    times = []
    for _ in range(7):
        t0 = time.perf_counter()
        for k in range(2000):
            model.step(k * 0.001, 0.001, u)
        times.append((time.perf_counter() - t0) / 2000 * 1e6)
    return statistics.median(times)


def line(label, wall):
    return f"  {label}: {wall:6.2f} s wall, {SIM / wall:5.1f} x real time"


def split():
    """Time spent in each instance's FMI calls (as seen by the master) in one warm run."""
    from gimbal_cosim.master import remote, slave

    spent = defaultdict(float)
    for cls in (slave.Slave, remote.RemoteSlave):
        for name in ("write", "read", "do_step"):
            def timed(self, *args, _orig=getattr(cls, name)):
                t = time.perf_counter()
                out = _orig(self, *args)
                spent[self.name] += time.perf_counter() - t
                return out
            setattr(cls, name, timed)
    for separate in (True, False):
        run(repeats=1, separate=separate)   # warm
        spent.clear()
        wall = run(repeats=1, separate=separate)[0]
        parts = ", ".join(f"{k} {v:.2f}" for k, v in sorted(spent.items(), key=lambda kv: -kv[1]))
        print(f"  {'workers' if separate else 'one process'}: {wall:.2f} s; in FMI calls: {parts}; "
              f"the rest (master, set-up, files) {wall - sum(spent.values()):.2f} s")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--split", action="store_true", help="only the per-instance split of one run")
    args = parser.parse_args(argv)
    if args.split:
        split()
        return
    print("tracking scenario (scenarios/track_plane.yaml, 20 s simulated; set-up included, no plots):")
    print(f"  machine speed now: plain PlantModel.step {machine_speed():.1f} us (22-24 us at this VM's usual speed)")
    w = run()
    best = min(w[1:])
    print(line("tracker and environment in workers, first run (starts them)", w[0]))
    print(line("tracker and environment in workers, best of the next two", best)
          + f"  (target >= 5 x, < 4 s: {'met' if best < 4.0 else 'NOT met'})")
    print(line("every instance in one process, best of 3", min(run(separate=False))))
    print(line("in workers, the native C controller (ControllerC.fmu) instead, best of 3",
               min(run(controller="ControllerC.fmu"))))
    cmd, inner = fresh_process()
    print(f"  fresh process, `gimbal-cosim run` (imports, plots): {cmd:6.2f} s for the command, "
          f"{inner:.2f} s the run itself ({SIM / inner:.1f} x real time)")
    print(line("with camera.mp4 (1000 annotated 1080 x 800 frames), once", run(video=True, repeats=1)[0]))


if __name__ == "__main__":
    main()
