"""An exported SSP run by ``fmpy.ssp``, the independent SSP master the tests compare with.

fmpy.ssp (0.3.x) applies neither the SSD's parameter bindings nor its step
sizes nor its default experiment by itself: :func:`fmpy_parameter_set` turns
the bindings into the ``parameter_set`` it takes, and :func:`run_fmpy_ssp`
passes it the base step and the times that :mod:`.ssp` wrote.
"""
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..timebase import round_ns, seconds
from .ssp import SspError, read_ssp


def fmpy_parameter_set(path):
    """The SSP's parameter bindings as the ``parameter_set`` fmpy.ssp needs.

    ``fmpy.ssp.simulate_ssp`` reads the bindings (``read_ssd``) but never
    applies them; it applies only a ``parameter_set`` argument whose names
    carry the component path (``plant.gyro_arw``). It sets Real, Integer
    and Enumeration values; it raises on String values and sets every
    Boolean to true (it compares the text with 0.0), so those are refused
    here.

    Raises
    ------
    SspError
        Naming every String or Boolean value.
    """
    from fmpy.ssp.ssd import Parameter, ParameterSet

    desc = read_ssp(path)
    out, problems = ParameterSet(name="bindings"), []
    names = list(desc.components)
    for a in names:  # fmpy matches a parameter to a component by the prefix of its name
        for b in names:
            if a != b and b.startswith(a):
                problems.append(f"component {a!r} is a prefix of {b!r}: fmpy.ssp would apply {b}'s "
                                f"parameters to {a}")
    for comp in desc.components.values():
        for name, value in comp.parameters.items():
            if isinstance(value, (str, bool)):
                problems.append(f"{comp.name}.{name} = {value!r}: fmpy.ssp cannot set "
                                f"{'String' if isinstance(value, str) else 'Boolean'} values")
                continue
            kind = "Integer" if isinstance(value, int) else "Real"
            out.parameters.append(Parameter(name=f"{comp.name}.{name}", type=kind, value=value))
    if problems:
        raise SspError(problems, f"{Path(path).name} cannot be run by fmpy.ssp")
    return out


@dataclass
class FmpySspRun:
    """Results of :func:`run_fmpy_ssp`.

    Attributes
    ----------
    t_start : numpy.ndarray
        fmpy's ``time`` column: the *start* of the step after which the
        row's values were read (fmpy accumulates it, ``time += step_size``).
    t_end : numpy.ndarray
        The time the values belong to, the end of that step,
        ``start + (i + 1) h`` from integer nanoseconds.
    signals : dict
        ``{"component.connector": numpy.ndarray}`` for every output and input
        connector. An input's row holds the value it will be given for the
        *next* step (fmpy records after copying along the connections), so
        it belongs to ``t_end`` as the start of that step.
    """

    t_start: object
    t_end: object
    signals: dict


def run_fmpy_ssp(path, stop_time=None):
    """Run an SSP with ``fmpy.ssp.simulate_ssp``, a thin wrapper.

    fmpy.ssp (0.3.x) steps every component with one step size and reads no
    step size from the SSD, so this takes the base step from the
    ``osp:FixedStepAlgorithm`` annotation and refuses an SSP whose
    components' step size hints differ from it. The start and stop time come
    from the default experiment (fmpy.ssp does not read it either), the
    parameters from the bindings (:func:`fmpy_parameter_set`). What
    simulate_ssp does with them (fmpy/ssp/simulation.py): every connector
    starts at 0.0 and no values are exchanged during initialisation
    (``fmi2EnterInitializationMode`` is followed directly by
    ``fmi2ExitInitializationMode``); then, each step, every component takes
    its inputs from the connectors and steps from ``t`` (Jacobi), the outputs
    are copied along the connections, and a row is recorded with ``t``
    although it holds the values at ``t + h``.

    Returns
    -------
    FmpySspRun
    """
    from fmpy.ssp.simulation import simulate_ssp

    desc = read_ssp(path)
    problems = []
    if desc.base_step is None:
        problems.append("no osp:FixedStepAlgorithm baseStepSize in the default experiment")
    for comp in desc.components.values():
        if comp.step is not None and desc.base_step is not None and comp.step != desc.base_step:
            problems.append(f"{comp.name} steps every {comp.step} s, not every {desc.base_step} s: "
                            "fmpy.ssp steps all components with one step size")
    stop = stop_time if stop_time is not None else desc.stop_time
    if stop is None:
        problems.append("no stop time (none in the default experiment)")
    if problems:
        raise SspError(problems, f"{Path(path).name} cannot be run by fmpy.ssp")
    params = fmpy_parameter_set(path)
    result = simulate_ssp(str(path), start_time=desc.start_time, stop_time=stop,
                          step_size=desc.base_step, parameter_set=params)
    h_ns, t0_ns = round_ns(desc.base_step), round_ns(desc.start_time)
    t_end = np.array([seconds(t0_ns + (i + 1) * h_ns) for i in range(len(result))])
    names = [f"{c.name}.{k}" for c in desc.components.values()
             for k, (kind, _t, _u) in c.connectors.items() if kind in ("input", "output")]
    return FmpySspRun(np.asarray(result["time"]), t_end, {n: np.asarray(result[n], dtype=float) for n in names})


__all__ = ["fmpy_parameter_set", "run_fmpy_ssp", "FmpySspRun"]
