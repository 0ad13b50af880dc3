"""Benchmarks of the plant and actuator blocks (``make bench``).

Prints microseconds per 1 ms communication step:

* the plain model functions (``PlantModel.step``, ``ActuatorModel.step``);
* each FMU alone through fmpy, with the raw ctypes calls the master uses
  (one setReal, doStep, one getReal per step) and with fmpy's FMU2Slave API;
* the open-loop torque-step scenario run by the master (three FMUs).

Best of several repeats, wall-clock ``time.perf_counter``; the machine's other
load shows up in the figures, so read them as indicative.
"""
import math
import time
from pathlib import Path

from gimbal_actuators import ActuatorModel
from gimbal_cosim import REPO_ROOT
from gimbal_cosim.runner import load, run_system
from gimbal_environment import EnvironmentModel
from gimbal_cosim.master.slave import Slave
from gimbal_plant import PlantModel

N = 5000
REPEATS = 3
DT = 1e-3


def best_us(fn, n=N, repeats=REPEATS):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(n)
        best = min(best, time.perf_counter() - t0)
    return best / n * 1e6


ROUGH_SEA = EnvironmentModel({"preset": "rough"})


def base_motion(t):
    return ROUGH_SEA.base_motion(t)


def plant_inputs(k):
    """Torques that keep the inner axis inside its range, rough-sea base."""
    t = k * DT
    return (30.0 * math.sin(2.0 * t), 2.0 * math.sin(3.0 * t)) + base_motion(t)


#: Within the mechanical range the plant runs one RK4 substep per 1 ms; a
#: substep that may touch an end stop is split 16-fold (PlantModel.CONTACT_SPLIT),
#: so the plant is benchmarked in both conditions. Without gravity the free
#: inner gimbal stays in range; with it, it falls onto the upper stop.
IN_RANGE = {"g": 0.0}
ON_STOP = {}


def act_inputs(k):
    t = k * DT
    return (80.0 * math.sin(2.0 * t), 10.0 * math.sin(3.0 * t), 0.1 * t, 0.0, 0.5 * math.cos(t), 0.2)


def bench_plain(plant_params):
    pm = PlantModel(plant_params)
    ins = [plant_inputs(k) for k in range(N)]

    def plant(n):
        for k in range(n):
            pm.step(k * DT, DT, ins[k])
    am = ActuatorModel()
    ains = [act_inputs(k) for k in range(N)]

    def act(n):
        for k in range(n):
            am.step(k * DT, DT, ains[k])
    return best_us(plant), best_us(act)


def bench_fmu(fmu, in_names, out_names, inputs, raw=True, params=None):
    with Slave(fmu, "bench") as s:
        s.set_start_values(params or {})
        pin, pout = s.port(in_names), s.port(out_names)
        s.initialize(0.0)
        values = [inputs(k) for k in range(N)]
        state = {"k": 0}
        f = s._fmu
        vr_in = [s.vars[n].valueReference for n in in_names]
        vr_out = [s.vars[n].valueReference for n in out_names]

        def loop_raw(n):
            k0 = state["k"]
            for k in range(k0, k0 + n):
                pin.values[:] = values[k - k0]
                s.write(pin)
                s.do_step(k * DT, DT)
                s.read(pout)
            state["k"] = k0 + n

        def loop_api(n):
            k0 = state["k"]
            for k in range(k0, k0 + n):
                f.setReal(vr_in, list(values[k - k0]))
                f.doStep(k * DT, DT)
                f.getReal(vr_out)
            state["k"] = k0 + n
        return best_us(loop_raw if raw else loop_api)


def main():
    fmus = REPO_ROOT / "fmus"
    plant_fmu, act_fmu = fmus / "GimbalPlant.fmu", fmus / "Actuators.fmu"
    p_in = ("tau_outer", "tau_inner", "roll", "pitch", "yaw", "roll_rate", "pitch_rate", "yaw_rate",
            "roll_acc", "pitch_acc", "yaw_acc")
    p_out = ("eta", "eps", "eta_dot", "eps_dot", "gyro_outer", "gyro_inner", "los_x", "los_y", "los_z")
    a_in = ("torque_cmd_outer", "torque_cmd_inner", "eta", "eps", "eta_dot", "eps_dot")
    a_out = ("tau_outer", "tau_inner", "motor_torque_outer", "motor_torque_inner",
             "current_outer", "current_inner", "friction_outer", "friction_inner")
    plain_p, plain_a = bench_plain(IN_RANGE)
    plain_stop, _ = bench_plain(ON_STOP)
    fmu_p = bench_fmu(plant_fmu, p_in, p_out, plant_inputs, params=IN_RANGE)
    fmu_a = bench_fmu(act_fmu, a_in, a_out, act_inputs)
    rows = [
        ("PlantModel.step, plain Python, in range", plain_p),
        ("PlantModel.step, plain Python, resting on the end stop", plain_stop),
        ("ActuatorModel.step, plain Python", plain_a),
        ("GimbalPlant.fmu, fmpy raw ctypes (11 in, 9 out), in range", fmu_p),
        ("GimbalPlant.fmu, fmpy raw ctypes, on the end stop",
         bench_fmu(plant_fmu, p_in, p_out, plant_inputs, params=ON_STOP)),
        ("Actuators.fmu, fmpy raw ctypes (6 in, 8 out)", fmu_a),
        ("GimbalPlant.fmu, fmpy FMU2Slave API, in range",
         bench_fmu(plant_fmu, p_in, p_out, plant_inputs, raw=False, params=IN_RANGE)),
        ("Actuators.fmu, fmpy FMU2Slave API", bench_fmu(act_fmu, a_in, a_out, act_inputs, raw=False)),
    ]
    system = load(REPO_ROOT / "scenarios/open_loop_torque_steps.yaml", fmu_dir=fmus)
    best = float("inf")
    for _ in range(REPEATS):
        result, _rec, execution = run_system(system)
        best = min(best, result.wall_time / execution.stop_tick)
    rows.append(("master: open-loop scenario, 3 FMUs, 12 signals recorded, incl. set-up", best * 1e6))
    width = max(len(r[0]) for r in rows)
    print(f"microseconds per 1 ms communication step (best of {REPEATS} x {N} steps)")
    for name, us in rows:
        print(f"  {name:<{width}}  {us:8.1f} us")
    total = fmu_p + fmu_a
    print(f"  plant + actuators FMUs, in range: {total:.1f} us per 1 ms step "
          f"(target <= 100 us: {'met' if total <= 100 else 'NOT met'})")


if __name__ == "__main__":
    main()
