"""An exported SSP run by ``fmpy.ssp``, the independent SSP master the tests compare with.

fmpy.ssp (0.3.x) applies neither the SSD's parameter bindings nor its step
sizes nor its default experiment by itself: :func:`fmpy_parameter_set` turns
the bindings into the ``parameter_set`` it takes, and :func:`run_fmpy_ssp`
passes it the base step and the times that :mod:`.ssp` wrote.

Types (fmpy 0.3.32, ``fmpy/ssp/simulation.py``, measured): its
``get_value`` / ``set_value`` handle Real, Integer, Enumeration (through
``fmi2Get/SetInteger``) and Boolean variables and raise ``Unsupported type:
String`` on a String; it calls them for every parameter it sets and, every
step, for every input and output connector. It sets a Boolean to
``value != 0.0``: true for the text ``"false"`` that its own SSD reader
gives, right for a Python bool, which is what :func:`fmpy_parameter_set`
passes. Before its first step it sets every input connector to 0 (it starts
all connectors at 0.0), which is no value of an Enumeration whose items
exclude 0.
"""
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..timebase import round_ns, seconds
from .ssp import SspError, read_ssp


def _fmpy():
    import fmpy
    return f"fmpy.ssp (fmpy {fmpy.__version__})"


def fmpy_parameter_set(path):
    """The SSP's parameter bindings as the ``parameter_set`` fmpy.ssp needs.

    ``fmpy.ssp.simulate_ssp`` reads the bindings (``read_ssd``) but never
    applies them; it applies only a ``parameter_set`` argument whose names
    carry the component path (``plant.gyro_arw``). Real, Integer and
    Enumeration values (bound as ``ssv:Integer``) are passed as numbers,
    Booleans as Python bools (which fmpy sets right, unlike the text of its
    own reader); String values are refused, as fmpy.ssp cannot set them.

    Raises
    ------
    SspError
        Naming every String value and every component name that is a prefix of another.
    """
    from fmpy.ssp.ssd import Parameter, ParameterSet

    desc = read_ssp(path)
    out, problems = ParameterSet(name="bindings"), []
    names = list(desc.components)
    for a in names:  # fmpy matches a parameter to a component by the prefix of its name
        for b in names:
            if a != b and b.startswith(a):
                problems.append(f"component {a!r} is a prefix of {b!r}: {_fmpy()} would apply {b}'s "
                                f"parameters to {a}")
    for comp in desc.components.values():
        for name, value in comp.parameters.items():
            if isinstance(value, str):
                problems.append(f"{comp.name}.{name} = {value!r}: {_fmpy()} cannot set String variables "
                                "(its set_value raises 'Unsupported type: String')")
                continue
            kind = "Boolean" if isinstance(value, bool) else "Integer" if isinstance(value, int) else "Real"
            out.parameters.append(Parameter(name=f"{comp.name}.{name}", type=kind, value=value))
    if problems:
        raise SspError(problems, f"{Path(path).name} cannot be run by fmpy.ssp")
    return out


def connector_problems(desc):
    """What in an SSD's connectors fmpy.ssp cannot run, as messages naming each connector.

    A String connector (fmpy gets or sets it every step and raises
    ``Unsupported type: String``); an Enumeration input whose items exclude
    0 (fmpy gives every input 0 for its first step).
    """
    problems = []
    for comp in desc.components.values():
        for name, (kind, vtype, ref) in comp.connectors.items():
            if kind not in ("input", "output"):
                continue
            if vtype == "String":
                problems.append(f"{comp.name}.{name} is a String {kind} connector: {_fmpy()} gets and sets "
                                "every input and output connector each step and cannot for a String "
                                "('Unsupported type: String')")
            elif vtype == "Enumeration" and kind == "input" and 0 not in desc.enumerations.get(ref, {}).values():
                items = ", ".join(f"{k} = {v}" for k, v in desc.enumerations.get(ref, {}).items())
                problems.append(f"{comp.name}.{name} is an Enumeration input connector: {_fmpy()} sets every "
                                f"input to 0 for its first step, which is no item of {ref} ({items})")
    return problems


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
        connector (float64 for a Real, int64 for an Integer or Enumeration,
        bool for a Boolean). An input's row holds the value it will be given
        for the *next* step (fmpy records after copying along the
        connections), so it belongs to ``t_end`` as the start of that step.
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

    Raises
    ------
    SspError
        Naming everything fmpy.ssp cannot run (step sizes, String bindings and
        connectors, Enumeration inputs that 0 is no value of), before it runs.
    """
    from fmpy.ssp.simulation import simulate_ssp

    desc = read_ssp(path)
    problems = connector_problems(desc)
    if desc.base_step is None:
        problems.append("no osp:FixedStepAlgorithm baseStepSize in the default experiment")
    for comp in desc.components.values():
        if comp.step is not None and desc.base_step is not None and comp.step != desc.base_step:
            problems.append(f"{comp.name} steps every {comp.step} s, not every {desc.base_step} s: "
                            "fmpy.ssp steps all components with one step size")
    stop = stop_time if stop_time is not None else desc.stop_time
    if stop is None:
        problems.append("no stop time (none in the default experiment)")
    try:
        params = fmpy_parameter_set(path)
    except SspError as exc:
        problems += exc.problems
    if problems:
        raise SspError(problems, f"{Path(path).name} cannot be run by fmpy.ssp")
    result = simulate_ssp(str(path), start_time=desc.start_time, stop_time=stop,
                          step_size=desc.base_step, parameter_set=params)
    h_ns, t0_ns = round_ns(desc.base_step), round_ns(desc.start_time)
    t_end = np.array([seconds(t0_ns + (i + 1) * h_ns) for i in range(len(result))])
    dtypes = {"Real": np.float64, "Integer": np.int64, "Enumeration": np.int64, "Boolean": np.bool_}
    signals = {f"{c.name}.{k}": np.asarray(result[f"{c.name}.{k}"]).astype(dtypes[vtype])
               for c in desc.components.values()
               for k, (kind, vtype, _ref) in c.connectors.items() if kind in ("input", "output")}
    return FmpySspRun(np.asarray(result["time"]), t_end, signals)


__all__ = ["fmpy_parameter_set", "run_fmpy_ssp", "connector_problems", "FmpySspRun"]
