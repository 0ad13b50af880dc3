"""Helpers shared by the cross-runs against other masters (test_libcosim, test_interop)."""
from pathlib import Path

import numpy as np
import pytest

from gimbal_cosim.results.files import results_array, results_text
from gimbal_cosim.runner import load, run_system
from gimbal_cosim.timebase import NS_PER_SECOND, seconds

HERE = Path(__file__).resolve().parent
from shared_tools import REFERENCE_FMUS  # noqa: E402  (outside the repository: tests/shared_tools.py)
#: The typed scenarios (tests/typed/), run with the Reference FMUs.
TYPED = HERE / "typed"

needs_reference_fmus = pytest.mark.skipif(
    not all((REFERENCE_FMUS / f).is_file() for f in ("Feedthrough.fmu", "Stair.fmu", "Dahlquist.fmu")),
    reason=f"the Modelica Reference FMUs are not at {REFERENCE_FMUS} (../shared/reference-fmus; set "
           "GIMBAL_SHARED or GIMBAL_REFERENCE_FMUS): "
           "the typed cross-runs need Feedthrough.fmu, Stair.fmu and Dahlquist.fmu")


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


def typed_system(name):
    """A scenario of tests/typed/ resolved with the Reference FMUs."""
    return load(TYPED / name, fmu_dir=REFERENCE_FMUS)


def ours(s):
    """Run with our master: ``(t, {signal: values})`` (a String column is NaN: :func:`ours_typed`)."""
    result, recorder, execution = run_system(s)
    assert result.ok, result.message
    names, data = results_array(recorder, execution)
    return data[:, 0], {n: data[:, i] for i, n in enumerate(names) if i}


#: numpy types of the recorded values of each FMI type, as the other masters' runs return them.
DTYPES = {"Real": np.float64, "Integer": np.int64, "Enumeration": np.int64, "Boolean": np.bool_, "String": object}


def ours_typed(s):
    """Run with our master: ``(t, {signal: values})``, each column of its FMI type
    (float64, int64 for Integers and Enumerations, bool, str objects)."""
    result, recorder, execution = run_system(s)
    assert result.ok, result.message
    names, data = results_array(recorder, execution)
    text = results_text(recorder)
    out = {}
    for i, (name, fmi_type) in enumerate(zip(recorder.names, recorder.types), start=1):
        out[name] = (np.array(text[name], dtype=object) if fmi_type == "String"
                     else data[:, i].astype(DTYPES[fmi_type]))
    return data[:, 0], out


# ------------------------------------------------ tests/typed/every_type.yaml by hand
def _from_row(rows, first, value, before):
    """``before`` up to row ``first - 1``, ``value`` from row ``first`` on."""
    return [before[m] if m < first else value for m in range(rows)]


def _one_step_later(col):
    """What the next instance of a Jacobi chain sees: row m holds the row m - 1 of ``col``
    (row 0: the initial values, which initialisation propagates)."""
    return [col[0]] + list(col[:-1])


def every_type_table():
    """``{signal: numpy.ndarray}`` that tests/typed/every_type.yaml must record, worked out by hand.

    From the FMUs' documented behaviour (modelica/Reference-FMUs, commit
    1258711: ``Stair/model.c``, ``Dahlquist/model.c``, ``Feedthrough/model.c``,
    ``src/cosimulation.c``):

    * Stair's ``counter`` starts at 1 and goes up by one at each whole second
      (a time event at t = 1, 2, ...; the FMU steps internally by 0.2 s, so
      the event falls on a step end): ``1 + floor(t)`` after a step ending at ``t``.
    * Dahlquist integrates ``der(x) = -k x`` from x = 1 by forward Euler with
      its own step of 0.1 s, one per 0.1 s communication step:
      ``x <- x + 0.1 * (-k * x)``, k = 0.5 here (its double arithmetic,
      done here in the same order).
    * Feedthrough's every output is its input of the same type, computed when
      it is read (so in initialisation too).

    And the master's sampling (docs/SCENARIOS.md; libcosim's is the same):
    row m (t = m * 0.1 s) holds the outputs after the step m-1 -> m and the
    inputs used in that step; row 0 the values after initialisation, which
    propagates outputs to inputs. With Jacobi coupling an input gets in its
    step from m-1 the output of row m-1, so each link of a chain is one row
    later. An event at t = m h applies before the step from m: it shows
    from row m + 1 on; a reset returns to the start value.
    """
    rows = 31                                                  # 0 ... 3 s in 0.1 s
    counter = [1 + m // 10 for m in range(rows)]
    x = [1.0]
    for _ in range(rows - 1):
        x.append(x[-1] + 0.1 * (-0.5 * x[-1]))
    a_bool = [True] * rows
    a_bool = _from_row(rows, 6, False, a_bool)                 # override at 0.5 s (row 5) ...
    a_bool = _from_row(rows, 16, True, a_bool)                 # ... reset at 1.5 s (row 15)
    a_string = _from_row(rows, 11, "second, with a comma", ["FMI is awesome!"] * rows)   # 1.0 s
    a_discrete = _from_row(rows, 21, 4.5, [0.125] * rows)      # 2.0 s
    b_int = _from_row(rows, 26, 11, [-7] * rows)               # 2.5 s
    a = {"Float64_continuous": _one_step_later(x), "Float64_discrete": a_discrete,
         "Int32": _one_step_later(counter), "Boolean": a_bool, "String": a_string}
    b = {"Float64_continuous": _one_step_later(a["Float64_continuous"]),
         "Float64_discrete": _one_step_later(a_discrete), "Int32": b_int,
         "Boolean": _one_step_later(a_bool), "String": _one_step_later(a_string)}
    kinds = {"Float64_continuous": np.float64, "Float64_discrete": np.float64, "Int32": np.int64,
             "Boolean": np.bool_, "String": object}
    table = {"stair.counter": np.array(counter, dtype=np.int64), "decay.x": np.array(x)}
    for inst, cols in (("a", a), ("b", b)):
        for var, col in cols.items():
            for end in ("input", "output"):
                table[f"{inst}.{var}_{end}"] = np.array(col, dtype=kinds[var])
    return table
