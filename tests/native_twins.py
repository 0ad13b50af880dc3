"""What the tests of a native FMU compare with its pythonfmu twin: the interface and the traces.

A native block (ActuatorsC, EnvironmentC) must declare exactly the variables
of its pythonfmu twin, and a scenario with it swapped in must record what the
twin's records, column for column.
"""
import numpy as np
from fmpy import read_model_description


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
