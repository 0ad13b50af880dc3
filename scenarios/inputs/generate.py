"""Regenerate the example input files for ``fmpy simulate`` (README examples).

    python scenarios/inputs/generate.py

plant_torque_chirp.csv   net joint torques for GimbalPlant.fmu: chirps on both
                         axes, 10 ms spacing (fmpy interpolates linearly), on a
                         level, still deck (every base-motion input 0, named so
                         that fmpy has a value for every input)
actuator_steps.csv       torque commands and a constant-rate axis motion for
                         Actuators.fmu: command steps within the peak torque
"""
import csv
import math
from pathlib import Path

from gimbal_plant.model import INPUT_NAMES

HERE = Path(__file__).resolve().parent


def chirp(t, amp, f0, rate):
    return amp * math.sin(2.0 * math.pi * (f0 + rate * t) * t)


def main():
    with open(HERE / "plant_torque_chirp.csv", "w", newline="") as f:
        w = csv.writer(f)
        base = INPUT_NAMES[2:]   # the base motion after the two torques
        w.writerow(["time", "tau_outer", "tau_inner", *base])
        for k in range(201):
            t = k * 0.01
            w.writerow([f"{t:.2f}", f"{chirp(t, 40.0, 0.2, 1.0):.6f}", f"{chirp(t, 3.0, 0.3, 0.8):.6f}",
                        *("0" for _ in base)])
    with open(HERE / "actuator_steps.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "torque_cmd_outer", "torque_cmd_inner", "eta", "eps", "eta_dot", "eps_dot"])
        for t, cmd_o, cmd_i in ((0.0, 0.0, 0.0), (0.099, 0.0, 0.0), (0.1, 100.0, 10.0),
                                (0.999, 100.0, 10.0), (1.0, -150.0, -30.0), (2.0, -150.0, -30.0)):
            w.writerow([t, cmd_o, cmd_i, 0.5 * t, -0.2 * t, 0.5, -0.2])


if __name__ == "__main__":
    main()
