"""Benchmark of our master against libcosim and against plain Python (``make bench``).

The standard system (environment, actuators, plant, all at 1 ms; rough sea)
for 5 s with torque command steps (``bench/standard_5s.yaml``), recording
plant.eta and plant.eps only. Prints microseconds per 1 ms macro step:

* our master (``gimbal_cosim.master.execution``, ``coupling: gauss-seidel``): the
  stepping loop (wall time / steps) and the whole run including loading,
  initialisation and freeing; with the step kernel (the default: spans of
  steps in C, ``gimbal_cosim.master.step_kernel``, the recorder's samples
  taken in it), with the kernel but the recorder sampling in Python (its
  spans then one step: the master before the kernel took the samples), and
  with every step in the Python loop (``GIMBAL_COSIM_STEP_KERNEL=0``);
* our master's Python loop with the FMI calls stubbed out: its own work per
  step (links, schedule, NaN check, recorder, events);
* per instance, the time spent in the FMI calls (fmi2SetReal, fmi2DoStep,
  fmi2GetReal, timed around each call in an instrumented run) against the
  model work, measured by *timing the plain model classes*
  (``EnvironmentModel.step``, ``ActuatorModel.step``, ``PlantModel.step``)
  in a direct Python loop that reproduces the co-simulation bit for bit
  (same inputs, same order; the bench checks the equality), not by
  profiling; the difference is the cost of the FMI boundary (fmpy's ctypes
  call, pythonfmu's C++ -> Python dispatch, variable get/set);
* libcosim (libcosimpy, ``gimbal_cosim.interop.libcosim.run_libcosim``) on the same FMUs
  at the same step sizes, and the ratio ours / libcosim (target <= 0.7);
* the ratio of our co-simulated run to the direct loop (target <= 2).

It then compares the results: tube (gimbal_cosim.results.tube) of libcosim's
plant.eta and plant.eps around ours, time tolerance one base step, value
tolerance = the sum of both couplings' own first-order coupling errors,
estimated by step halving (Richardson: error(h) ~ 2 |y_h - y_h/2|) -- two
first-order co-simulations that are each within their coupling error of the
exact coupled solution can differ by that much and no more. It also runs our
master with ``coupling: jacobi``, which is libcosim's algorithm.

Best of several repeats (ours and libcosim interleaved), wall-clock
``time.perf_counter``; the machine's other load shows up in the figures, so
read them as indicative. Needs libcosimpy (the ``bench`` extra).
"""
import os
import sys
import time

import numpy as np

from gimbal_actuators import ActuatorModel
from gimbal_cosim import REPO_ROOT
from gimbal_cosim.master.execution import Execution
from gimbal_cosim.master.manipulators import EventPlayer
from gimbal_cosim.master.observers import Observer, Recorder
from gimbal_cosim.results import tube
from gimbal_cosim.results.files import results_array
from gimbal_cosim.runner import load
from gimbal_environment import EnvironmentModel
from gimbal_plant import PlantModel

SCENARIO = REPO_ROOT / "bench" / "standard_5s.yaml"
SIGNALS = ("plant.eta", "plant.eps")
REPEATS = 3


# ------------------------------------------------------------------ set-up
def system_at(base_ns=None, coupling=None, fmu_dir=None):
    """The bench system, optionally with every step and the base step set to ``base_ns`` ns."""
    s = load(SCENARIO, fmu_dir=fmu_dir)
    sc = s.scenario
    if coupling is not None:
        sc.coupling = coupling
    if base_ns is not None:
        for inst in s.instances.values():
            inst.spec.step_ns = base_ns
            inst.spec.step = base_ns / 1e9
        s.base_ns = base_ns
        sc.base_step = sc.record_interval = base_ns / 1e9
        for e in sc.events:
            e.tick = round((e.time - sc.start_time) * 1e9 / base_ns)
    s.recorded = [tuple(x.split(".")) for x in SIGNALS]
    return s


class LoopTimer(Observer):
    """Wall time of the stepping loop alone: from after initialisation to the last step."""

    t1 = None

    def started(self, execution):
        self.t0 = time.perf_counter()
        self.t1 = self.t0
        self._stop = execution.stop_tick

    def stepped(self, execution, tick):
        self.t1 = time.perf_counter()

    def next_needed(self, tick):
        return tick if self.t1 is None else max(tick, self._stop)


class FmiTimer(Observer):
    """Wraps every instance's setReal / doStep / getReal with a timer (per instance; the Python loop's calls)."""

    def __init__(self):
        self.times = {}

    def started(self, execution):
        clock = time.perf_counter
        for name, inst in execution.instances.items():
            acc = self.times[name] = {"setReal": 0.0, "doStep": 0.0, "getReal": 0.0}
            slave = inst.slave

            def timed(fn, key, acc=acc):
                def wrapper(*args):
                    t0 = clock()
                    r = fn(*args)
                    acc[key] += clock() - t0
                    return r
                return wrapper
            slave.write = timed(slave.write, "setReal")
            slave.do_step = timed(slave.do_step, "doStep")
            slave.read = timed(slave.read, "getReal")


class FmiStub(Observer):
    """Replaces every instance's setReal / doStep / getReal by a no-op: what is left is the master's own work."""

    def started(self, execution):
        for inst in execution.instances.values():
            slave = inst.slave
            slave.write = lambda port: None
            slave.do_step = lambda t, h: None
            slave.read = lambda port: port.values


def run_ours(system, *observers, kernel=True, kernel_samples=True):
    """Run our master (with the step kernel, or every step in the Python loop; with the kernel, the
    recorder's samples taken in it or, ``kernel_samples=False``, by the recorder in Python);
    returns ``(t, {signal: array}, loop_s, total_s, steps)``."""
    os.environ["GIMBAL_COSIM_STEP_KERNEL"] = "1" if kernel else "0"
    loop = LoopTimer()
    t0 = time.perf_counter()
    ex = Execution(system)
    rec = Recorder(system.recorded, round(system.scenario.record_interval / ex.base_step))
    if not kernel_samples:
        rec.kernel_samples = lambda: None
    ex.add_observer(rec)
    ex.add_observer(loop)
    for o in observers:
        ex.add_observer(o)
    if system.scenario.events:
        ex.add_manipulator(EventPlayer(system.scenario.events))
    result = ex.run()
    total = time.perf_counter() - t0
    if not result.ok:
        raise SystemExit(f"our master failed: {result.message}")
    names, data = results_array(rec, ex)
    return data[:, 0], {n: data[:, i] for i, n in enumerate(names) if i}, loop.t1 - loop.t0, total, result.ticks


# ------------------------------------------------------------ direct loop
def direct_loop(system, timed=False):
    """The standard system's model classes called directly, Gauss-Seidel, one Python loop.

    Reproduces our master's ``coupling: gauss-seidel`` operation for
    operation (initial outputs as the FMUs publish them, then per tick the
    events, environment, actuators with the plant's last outputs, plant with
    the new environment and actuator outputs). Returns ``(eta, eps, seconds,
    per-model seconds or None)``.
    """
    sc = system.scenario
    params = {n: {k: v for k, (v, _w) in i.spec.parameters.items()} for n, i in system.instances.items()}
    assert system.order == ["environment", "actuators", "plant"], system.order
    base = system.base_ns / 1e9
    h = system.instances["plant"].spec.step_ns // system.base_ns * base
    stop = round((sc.stop_time - sc.start_time) / base)
    cmd = {}
    for e in sc.events:
        cmd.setdefault(e.tick, []).append((e.variable, e.value if e.action != "reset" else 0.0))
    env = EnvironmentModel(params["environment"])
    act = ActuatorModel(params["actuators"])
    plant = PlantModel(params["plant"])
    y_env = env.observe(sc.start_time)
    y_act = act.y
    y_p = plant.observe(sc.start_time, (y_act[0], y_act[1]) + tuple(y_env))
    tc = {"torque_cmd_outer": 0.0, "torque_cmd_inner": 0.0}
    eta = np.empty(stop + 1)
    eps = np.empty(stop + 1)
    eta[0], eps[0] = y_p[0], y_p[1]
    clock = time.perf_counter
    spent = [0.0, 0.0, 0.0]
    t_start = clock()
    for k in range(stop):
        if k in cmd:
            for var, value in cmd[k]:
                tc[var] = float(value)
        t = sc.start_time + k * base
        if timed:
            c0 = clock()
            y_env = env.step(t, h)
            c1 = clock()
            y_act = act.step(t, h, (tc["torque_cmd_outer"], tc["torque_cmd_inner"]) + tuple(y_p[:4]))
            c2 = clock()
            y_p = plant.step(t, h, (y_act[0], y_act[1]) + tuple(y_env))
            c3 = clock()
            spent[0] += c1 - c0
            spent[1] += c2 - c1
            spent[2] += c3 - c2
        else:
            y_env = env.step(t, h)
            y_act = act.step(t, h, (tc["torque_cmd_outer"], tc["torque_cmd_inner"]) + tuple(y_p[:4]))
            y_p = plant.step(t, h, (y_act[0], y_act[1]) + tuple(y_env))
        eta[k + 1], eps[k + 1] = y_p[0], y_p[1]
    seconds = clock() - t_start
    return eta, eps, seconds, (dict(zip(("environment", "actuators", "plant"), spent)) if timed else None)


# ------------------------------------------------------------- comparison
def on_grid(t, y, t_grid):
    """Samples of ``y`` at the times ``t_grid`` (which are a subset of ``t``)."""
    idx = np.searchsorted(t, t_grid - 1e-12)
    return y[idx]


def main():
    try:
        from gimbal_cosim.interop.libcosim import LibcosimRun, run_libcosim
        import libcosimpy  # noqa: F401
    except ImportError as exc:
        raise SystemExit(f"bench_master needs libcosimpy (pip install -e '.[bench]'): {exc}")

    system = system_at()
    h = system.base_ns / 1e9
    steps = round((system.scenario.stop_time - system.scenario.start_time) / h)

    # ours and libcosim, best of REPEATS each, interleaved (the machine's load drifts)
    best_loop = best_total = best_lc_total = best_py_loop = best_py_samples = float("inf")
    best_lc = None
    for _ in range(REPEATS):
        t, ours, loop_s, total_s, _n = run_ours(system_at())
        best_loop, best_total = min(best_loop, loop_s), min(best_total, total_s)
        _t, py, py_loop_s, _tot, _n = run_ours(system_at(), kernel=False)
        best_py_loop = min(best_py_loop, py_loop_s)
        _t, pys, py_samples_s, _tot, _n = run_ours(system_at(), kernel_samples=False)
        best_py_samples = min(best_py_samples, py_samples_s)
        if any(not np.array_equal(py[s], ours[s]) or not np.array_equal(pys[s], ours[s]) for s in SIGNALS):
            raise SystemExit("the step kernel and the Python loop gave different results")
        info = LibcosimRun()
        t0 = time.perf_counter()
        t_lc, lc = run_libcosim(system_at(), SIGNALS, info=info)
        best_lc_total = min(best_lc_total, time.perf_counter() - t0)
        if best_lc is None or info.per_step_s < best_lc.per_step_s:
            best_lc = info
    ours_us, ours_total_us = best_loop / steps * 1e6, best_total / steps * 1e6
    lc_us, lc_total_us = best_lc.per_step_s * 1e6, best_lc_total / steps * 1e6

    # breakdown: FMI calls timed (one instrumented run), FMI calls stubbed
    # (master alone), model work = the model classes in the direct loop
    fmi = FmiTimer()
    _t, _y, fmi_loop_s, _tot, _n = run_ours(system_at(), fmi, kernel=False)
    stub_s = min(run_ours(system_at(), FmiStub(), kernel=False)[2] for _ in range(REPEATS))
    best_direct, per_model = float("inf"), None
    for _ in range(REPEATS):
        d_eta, d_eps, d_s, _none = direct_loop(system)
        best_direct = min(best_direct, d_s)
        _a, _b, _s, pm = direct_loop(system, timed=True)
        per_model = pm if per_model is None else {k: min(v, pm[k]) for k, v in per_model.items()}
    direct_us = best_direct / steps * 1e6
    direct_dev = max(np.abs(d_eta - ours["plant.eta"]).max(), np.abs(d_eps - ours["plant.eps"]).max())

    # results: ours (Jacobi) against libcosim; both at h/2 for the coupling errors
    _tj, jac, _l, _tt, _n = run_ours(system_at(coupling="jacobi"))
    half = system.base_ns // 2
    t2, ours2, _l, _tt, _n = run_ours(system_at(half))
    t_lc2, lc2 = run_libcosim(system_at(half), SIGNALS)

    rows = [
        ("our master, stepping loop (gauss-seidel, 2 signals recorded every step)", ours_us),
        ("our master, whole run (load, initialise, step, free)", ours_total_us),
        ("our master, stepping loop, the recorder sampling in Python (the kernel's spans one step)",
         best_py_samples / steps * 1e6),
        ("our master, stepping loop, every step in the Python loop (no step kernel)", best_py_loop / steps * 1e6),
        ("libcosim (libcosimpy 0.0.6, fixedStep), stepping loop", lc_us),
        ("libcosim, whole run (write config, load, initialise, step, free)", lc_total_us),
        ("the model classes called directly in one Python loop", direct_us),
        ("our master's Python loop with the FMI calls stubbed out (its own work)", stub_s / steps * 1e6),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"microseconds per 1 ms macro step, standard system, rough sea, torque steps, {steps} steps "
          f"({SCENARIO.relative_to(REPO_ROOT)}, best of {REPEATS})")
    for name, us in rows:
        print(f"  {name:<{width}}  {us:8.1f} us")
    print("  per instance: the Python loop's FMI calls timed in an instrumented run "
          f"({fmi_loop_s / steps * 1e6:.1f} us per step with the timers); model work = the plain model "
          "classes timed in the direct loop over the same inputs (not profiled); boundary = FMI - model")
    print(f"    {'instance':<12} {'setReal':>8} {'doStep':>8} {'getReal':>8} {'FMI':>8} {'model':>8} {'boundary':>9}")
    fmi_all = 0.0
    for name in system.order:
        c = {k: v / steps * 1e6 for k, v in fmi.times[name].items()}
        f = sum(c.values())
        fmi_all += f
        m = per_model[name] / steps * 1e6
        print(f"    {name:<12} {c['setReal']:8.1f} {c['doStep']:8.1f} {c['getReal']:8.1f} {f:8.1f} {m:8.1f} "
              f"{f - m:9.1f}  us")
    model_all = sum(per_model.values()) / steps * 1e6
    print(f"    {'all':<12} {'':8} {'':8} {'':8} {fmi_all:8.1f} {model_all:8.1f} {fmi_all - model_all:9.1f}  us")

    ratio = ours_us / lc_us
    boundary = ours_us / direct_us
    print(f"  ours / libcosim: {ratio:.2f} (target <= 0.7: {'met' if ratio <= 0.7 else 'NOT met'}); "
          f"whole runs: {ours_total_us / lc_total_us:.2f}")
    print(f"  co-simulated / direct loop (cost of the FMI boundary): {boundary:.2f} "
          f"(target <= 2: {'met' if boundary <= 2 else 'NOT met'}); "
          f"the direct loop reproduces the co-simulation: max |dev| = {direct_dev:.1e} rad")

    print(f"results, libcosim's around ours (gauss-seidel): tube with time tolerance {h * 1e3:g} ms (one step), "
          "value tolerance = coupling error of ours + of libcosim, each 2 max|y_h - y_h/2|")
    for sig in SIGNALS:
        y_gs, y_lc = ours[sig], lc[sig]
        e_ours = 2 * np.abs(y_gs - on_grid(t2, ours2[sig], t)).max()
        e_lc = 2 * np.abs(y_lc - on_grid(t_lc2, lc2[sig], t)).max()
        vtol = e_ours + e_lc
        res = tube.compare(t_lc, y_lc, t, y_gs, time_tol=h, value_tol=vtol)
        dev = np.abs(y_gs - y_lc).max()
        dev2 = np.abs(on_grid(t2, ours2[sig], t) - on_grid(t_lc2, lc2[sig], t)).max()
        verdict = "passed" if res.passed else (f"FAILED ({res.n_violations} samples, "
                                               f"max excess {res.max_excess:.1e})")
        print(f"  {sig}: max |ours - libcosim| = {dev:.2e} rad, at h/2 {dev2:.2e} (first order in h); "
              f"tolerance {vtol:.2e} rad ({e_ours:.1e} + {e_lc:.1e}): tube {verdict}")
    for sig in SIGNALS:
        print(f"  {sig}: ours with coupling: jacobi against libcosim: max |dev| = "
              f"{np.abs(jac[sig] - lc[sig]).max():.1e} rad (libcosim couples Jacobi; the rest is how "
              "doStep's t and h are rounded, gimbal_cosim/interop/libcosim.py)")


if __name__ == "__main__":
    main()
    # Leave without the C-level exit handlers: pythonfmu 0.7's library (one
    # copy per FMU our master loaded through fmpy, never unloaded) decrements
    # the use count of its static shared_ptr<PyState> in its ELF destructor
    # after the C++ static destructor has freed it -- a write to freed heap
    # at every exit, which sometimes aborts the process ("corrupted
    # double-linked list") after everything was printed.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
