"""What the tests of a native FMU compare with its pythonfmu twin, and what they ask of any native FMU.

A native block (GimbalPlantC, ActuatorsC, EnvironmentC) must declare exactly
the variables of its pythonfmu twin, and a scenario with it swapped in must
record what the twin's records, column for column. Each must also fail
initialisation on bad parameters with the layer's one message (in fmpy and
in ``fmpy simulate``) and continue bit for bit from a saved or serialised
state.
"""
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description

from fmi_instance import Instance


def _declared(v):
    t = v.declaredType
    return None if t is None else (t.name, t.description, tuple((i.name, i.value, i.description) for i in t.items))


def _start(v):
    """A start value as the pythonfmu twin writes it: a Real to 16 significant digits."""
    if v.start is None:
        return None
    return float(f"{float(v.start):.16g}") if v.type == "Real" else v.start


def _bound(v, name):
    value = getattr(v, name)
    return None if value is None else float(value)


def assert_same_interface(native, python, model_identifier):
    """Variable by variable: name, valueReference, type, causality, variability, initial,
    unit, start (pythonfmu writes 16 significant digits; a native block the exact default),
    declared type with its items, range, description; the same units; a default experiment
    of 1 ms; the capabilities of a native block. Returns the native model description."""
    c, py = read_model_description(str(native)), read_model_description(str(python))
    assert [v.name for v in c.modelVariables] == [v.name for v in py.modelVariables]
    for v, w in zip(c.modelVariables, py.modelVariables):
        for attr in ("valueReference", "type", "causality", "variability", "initial", "unit", "description"):
            assert getattr(v, attr) == getattr(w, attr), (v.name, attr)
        assert _start(v) == _start(w), v.name
        assert _declared(v) == _declared(w), v.name
        assert (_bound(v, "min"), _bound(v, "max")) == (_bound(w, "min"), _bound(w, "max")), v.name
    assert {u.name for u in c.unitDefinitions} == {u.name for u in py.unitDefinitions}
    assert c.defaultExperiment.stepSize == "0.001"
    cs = c.coSimulation
    assert (cs.modelIdentifier, cs.needsExecutionTool) == (model_identifier, False)
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    return c


def columns(names, data):
    """``{name: column}`` of a recorded run (``results_array``'s names and rows)."""
    return {n: data[:, i] for i, n in enumerate(names)}


def assert_same_columns(got, want):
    """The same recorded columns, each equal bit for bit."""
    assert list(got) == list(want)
    for name in want:
        assert np.array_equal(got[name], want[name]), name


def invalid_message(block, problems):
    """The layer's one log message of ``validate``'s ``(name, message)`` problems."""
    text = "; ".join(f"{n}: {m}" for n, m in problems)
    return f"{block}: invalid parameter {text}" if len(problems) == 1 else \
        f"{block}: {len(problems)} invalid parameters: {text}"


def assert_initialisation_fails(path, values, message):
    """Set ``values`` (valid or not, nothing is refused yet); fmi2ExitInitializationMode
    returns fmi2Error with the one log message ``message``, and later steps are refused."""
    with Instance(path, "bad") as fmu:
        fmu.set(values)
        assert fmu.errors == []
        with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
            fmu.initialize()
        assert fmu.errors == [message]
        with pytest.raises(Exception, match="fmi2DoStep"):
            fmu.fmu.doStep(0.0, 1e-3)
        assert "doStep refused" in fmu.errors[-1]


def assert_fmpy_simulate_fails(path, tmp_path, name, value, message):
    """``fmpy simulate`` with ``--start-values name value`` exits non-zero, printing ``message``."""
    proc = subprocess.run([sys.executable, "-m", "fmpy.cli", "simulate", str(path), "--start-values", name, str(value),
                           "--output-file", str(tmp_path / "out.csv")], capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr


def assert_state_round_trip(a, b, values, run, n, parameters):
    """Instance ``a`` set to ``values`` and initialised runs ``n`` steps; a state taken then,
    set back, replays the next ``n`` exactly; serialised and read into the fresh instance
    ``b`` it continues the same, with ``parameters`` (``{name: value}``) read back; a
    foreign byte string is refused. ``run(instance, k0, n)`` steps ``n`` times from step
    ``k0`` and returns the outputs after each. Returns the outputs of the ``2 n`` steps."""
    a.set(values)
    a.initialize()
    head = run(a, 0, n)
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    tail = run(a, n, n)
    a.fmu.setFMUstate(state)
    assert np.array_equal(run(a, n, n), tail)
    a.fmu.freeFMUstate(state)

    state_b = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(state_b)
    b.fmu.freeFMUstate(state_b)
    b._initialized = True
    assert b.get(list(parameters)) == tuple(parameters.values())
    assert np.array_equal(run(b, n, n), tail)
    for foreign in (blob[:-1], b"x" * len(blob)):
        with pytest.raises(Exception, match="fmi2DeSerializeFMUstate"):
            b.fmu.deSerializeFMUstate(foreign)
    return np.concatenate([head, tail])
