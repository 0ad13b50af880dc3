"""Open-loop plant + actuator co-simulation through fmpy (``gimbal-cosim openloop``).

The first end-to-end run of the two physical blocks, until the scenario-driven
master replaces it: the Actuators FMU takes torque commands from a fixed test
profile and the plant's angles and rates; the GimbalPlant FMU takes the
actuators' net torques and a rough-sea base motion. Both run at 1 kHz,
Gauss-Seidel, actuators first:

    tick k:  actuators.set(cmd(t_k), plant.y(t_k)); actuators.doStep(t_k, h)
             plant.set(actuators.y(t_k+1), base(t_k));  plant.doStep(t_k, h)

Time is an integer tick count, ``t_k = k h``. Writes ``openloop.csv`` and
``openloop.png`` into the output directory.
"""
import csv
import math
from pathlib import Path

from . import REPO_ROOT
from .slave import Slave

#: Rough-sea base motion within Table 2.6: (amplitude rad, angular frequency rad/s, phase rad).
#: A sin(w t) has rate A w and acceleration A w^2, both kept inside the table's bounds.
ROUGH_SEA = {
    "roll": (0.17, 1.0, 0.0),    # 9.7 deg, rate 0.17 <= pi/18, acc 0.17 <= pi/18
    "pitch": (0.05, 1.0, 0.7),   # 2.9 deg, rate 0.05 <= pi/60, acc 0.05 <= pi/60
    "yaw": (0.017, 1.0, 1.9),    # 1.0 deg, rate 0.017 <= pi/180, acc 0.017 <= pi/180
}

PLANT_OUT = ("eta", "eps", "eta_dot", "eps_dot", "gyro_outer", "gyro_inner")
ACT_OUT = ("tau_outer", "tau_inner", "motor_torque_outer", "motor_torque_inner",
           "current_outer", "current_inner", "friction_outer", "friction_inner")


def base_motion(t, sea=ROUGH_SEA):
    """Base angles, rates and accelerations (plant input order) at time ``t`` (s)."""
    ang, rate, acc = {}, {}, {}
    for axis, (a, w, ph) in sea.items():
        s, c = math.sin(w * t + ph), math.cos(w * t + ph)
        ang[axis], rate[axis], acc[axis] = a * s, a * w * c, -a * w * w * s
    axes = ("roll", "pitch", "yaw")
    return tuple(ang[x] for x in axes) + tuple(rate[x] for x in axes) + tuple(acc[x] for x in axes)


def torque_command(t):
    """Open-loop test profile (N m): outer 60 N m pulse pair, inner 8 N m at 0.5 Hz."""
    outer = 60.0 if t < 0.5 else (-60.0 if t < 1.0 else 0.0)
    inner = 8.0 * math.sin(2.0 * math.pi * 0.5 * t)
    return outer, inner


def run(fmu_dir=REPO_ROOT / "fmus", stop_time=5.0, step=1e-3, out_dir=None):
    """Run the open-loop co-simulation; returns (header, rows)."""
    n_steps = int(round(stop_time / step))
    header = ("time", "torque_cmd_outer", "torque_cmd_inner") + PLANT_OUT + ACT_OUT + ("roll", "pitch", "yaw")
    rows = []
    with Slave(Path(fmu_dir) / "Actuators.fmu", "actuators") as act, \
            Slave(Path(fmu_dir) / "GimbalPlant.fmu", "plant") as plant:
        a_in = act.port(("torque_cmd_outer", "torque_cmd_inner", "eta", "eps", "eta_dot", "eps_dot"))
        a_out = act.port(ACT_OUT)
        p_in = plant.port(("tau_outer", "tau_inner", "roll", "pitch", "yaw", "roll_rate", "pitch_rate",
                           "yaw_rate", "roll_acc", "pitch_acc", "yaw_acc"))
        p_out = plant.port(PLANT_OUT)
        act.initialize(0.0, stop_time)
        plant.initialize(0.0, stop_time)
        py = list(plant.read(p_out))
        ay = list(act.read(a_out))
        for k in range(n_steps + 1):
            t = k * step
            cmd = torque_command(t)
            base = base_motion(t)
            rows.append((t,) + cmd + tuple(py) + tuple(ay) + base[:3])
            if k == n_steps:
                break
            a_in.values[:] = cmd + tuple(py[:4])
            act.write(a_in)
            act.do_step(t, step)
            ay = list(act.read(a_out))
            p_in.values[:] = (ay[0], ay[1]) + base
            plant.write(p_in)
            plant.do_step(t, step)
            py = list(plant.read(p_out))
    if out_dir is not None:
        write_outputs(Path(out_dir), header, rows)
    return header, rows


def write_outputs(out_dir, header, rows):
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / "openloop.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = {name: [r[i] for r in rows] for i, name in enumerate(header)}
    t = cols["time"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    ax[0].plot(t, cols["eta"], label="eta (outer)")
    ax[0].plot(t, cols["eps"], label="eps (inner)")
    ax[0].set_ylabel("angle [rad]")
    ax[1].plot(t, cols["eta_dot"], label="eta_dot")
    ax[1].plot(t, cols["gyro_outer"], "--", label="gyro outer (inertial)")
    ax[1].plot(t, cols["eps_dot"], label="eps_dot")
    ax[1].plot(t, cols["gyro_inner"], "--", label="gyro inner (inertial)")
    ax[1].set_ylabel("rate [rad/s]")
    ax[2].plot(t, cols["torque_cmd_outer"], label="cmd outer")
    ax[2].plot(t, cols["tau_outer"], label="net outer")
    ax[2].plot(t, cols["friction_outer"], label="friction outer")
    ax[2].plot(t, cols["torque_cmd_inner"], label="cmd inner")
    ax[2].plot(t, cols["tau_inner"], label="net inner")
    ax[2].plot(t, cols["friction_inner"], label="friction inner")
    ax[2].set_ylabel("torque [N m]")
    for name in ("roll", "pitch", "yaw"):
        ax[3].plot(t, cols[name], label=f"base {name}")
    ax[3].set_ylabel("base [rad]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.grid(True)
        a.legend(loc="upper right", fontsize=8)
    fig.suptitle("GimbalPlant + Actuators FMUs, open loop, rough sea (fmpy, 1 kHz)")
    fig.tight_layout()
    fig.savefig(out_dir / "openloop.png", dpi=110)
    plt.close(fig)


def add_parser(subparsers):
    p = subparsers.add_parser("openloop", help="open-loop plant + actuator run through fmpy")
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument("--stop-time", type=float, default=5.0, help="simulated time in s")
    p.add_argument("--fmu-dir", default=str(REPO_ROOT / "fmus"), help="directory with the built FMUs")

    def _run(a):
        run(a.fmu_dir, a.stop_time, out_dir=a.out)
        print(f"wrote {Path(a.out) / 'openloop.csv'} and {Path(a.out) / 'openloop.png'}")
    p.set_defaults(func=_run)
