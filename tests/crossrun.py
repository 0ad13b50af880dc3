"""Helpers shared by the cross-runs against other masters (test_libcosim, test_interop)."""
from gimbal_cosim.results.files import results_array
from gimbal_cosim.runner import load, run_system
from gimbal_cosim.timebase import NS_PER_SECOND, seconds


def system(path, fmu_dir, step, coupling=None):
    """The scenario at ``path`` resolved, with every instance at ``step`` ns and,
    optionally, another coupling (for step-halving and Jacobi comparisons)."""
    s = load(path, fmu_dir=fmu_dir)
    sc = s.scenario
    if coupling:
        sc.coupling = coupling
    if step != s.base_ns:
        for inst in s.instances.values():
            inst.spec.step_ns, inst.spec.step = step, seconds(step)
        s.base_ns, sc.base_step, sc.record_interval = step, seconds(step), seconds(step)
        for e in sc.events:
            e.tick = round((e.time - sc.start_time) * NS_PER_SECOND / step)
    return s


def ours(s):
    """Run with our master: ``(t, {signal: values})``."""
    result, recorder, execution = run_system(s)
    assert result.ok, result.message
    names, data = results_array(recorder, execution)
    return data[:, 0], {n: data[:, i] for i, n in enumerate(names) if i}
