"""The generic C FMI 2.0 layer (common_src/gimbal_build/c) and its generator
(gimbal_build.native_block), with a test block that has what the real blocks use.

GfProbe (tests/native/probe_model.c) has a parameter of every kind (Real,
Integer, String, Enumeration), one input, an output its step writes and two
computed when read (the plant's lazy outputs): ``y = gain u + offset (+ 1 on
the ramp)``, ``n_label`` the label's length, ``lazy_calls`` how often the lazy
outputs were computed. Built here with the layer through fmpy, it must keep
the FMI 2.0 life cycle, copy Strings on set and refuse those that do not fit,
follow its inputs in initialisation mode, compute lazy outputs once per step
and only when read, report every bad parameter in one message, log plain text
(a '%' doubled for the host's printf), and refuse a GUID of another build.
The generated header and tables are checked against the Python tables.
"""
import ctypes
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest
from fmpy import read_model_description

from gimbal_build.native_block import STRING_SIZE, NativeBlock
from gimbal_build.native_fmu import build_native_fmu
from gimbal_common.enumerations import Enumeration

from fmi_instance import Instance

HERE = Path(__file__).resolve().parent
SHAPES = Enumeration("ProbeShape", (("flat", "no offset"), ("ramp", "one more")), "the probe's shape")
PARAMETERS = (
    ("gain", 2.0, "1", "gain of y", "real"),
    ("offset", 3, "1", "added to y", "integer"),
    ("label", "probe", "1", "a text", "string"),
    ("shape", "flat", "1", "a choice", SHAPES),
)
INPUTS = (("u", "m", "the input"),)
OUTPUTS = (("y", "m", "gain u + offset"), ("n_label", "1", "the label's length"),
           ("lazy_calls", "1", "lazy computations so far"))
BLOCK = NativeBlock(name="GfProbe", prefix="probe", description="test block of the generic FMI layer",
                    native_dir=HERE / "native", parameters=PARAMETERS, inputs=INPUTS, outputs=OUTPUTS,
                    ranges={"offset": (0, 100)}, lazy_from=1, tables="tests/test_native_layer.py")


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    d = tmp_path_factory.mktemp("probe")
    return build_native_fmu(BLOCK.describe(d / "gen"), d)


@pytest.fixture
def fmu(probe):
    with Instance(probe, "p") as instance:
        yield instance


def test_the_description_follows_the_tables(probe):
    md = read_model_description(str(probe))
    v = {x.name: x for x in md.modelVariables}
    assert [(x.name, x.valueReference, x.type, x.causality) for x in md.modelVariables] == [
        ("gain", 0, "Real", "parameter"), ("offset", 1, "Integer", "parameter"), ("label", 2, "String", "parameter"),
        ("shape", 3, "Enumeration", "parameter"), ("u", 4, "Real", "input"), ("y", 5, "Real", "output"),
        ("n_label", 6, "Real", "output"), ("lazy_calls", 7, "Real", "output")]
    assert (v["offset"].start, v["offset"].min, v["offset"].max) == ("3", "0", "100")
    assert (v["label"].start, v["shape"].start, v["shape"].declaredType.name) == ("probe", "0", "ProbeShape")
    assert v["label"].description == "a text [default 'probe']"
    assert (md.defaultExperiment.startTime, md.defaultExperiment.stepSize) == ("0.0", "0.001")
    root = ElementTree.fromstring(zipfile.ZipFile(probe).read("modelDescription.xml"))
    sources = [f.get("name") for f in root.iter("File")]
    assert sources == ["gimbal_fmi2.c", "gimbal_check.c", "probe_model.c", "probe_fmi2.c"]
    assert set(zipfile.ZipFile(probe).namelist()) >= {f"sources/{name}" for name in sources}


def test_the_params_struct_follows_the_tables():
    fields = BLOCK.params_ctype()._fields_
    assert [(n, t) for n, t in fields] == [("gain", ctypes.c_double), ("offset", ctypes.c_int),
                                           ("label", ctypes.c_char * STRING_SIZE), ("shape", ctypes.c_int)]
    p = BLOCK.c_params({"shape": "ramp", "label": "x"})
    assert (p.gain, p.offset, p.label, p.shape) == (2.0, 3, b"x", 1)
    header = BLOCK.params_header()
    assert "p->label, sizeof p->label, \"%s\", \"probe\"" in header and "PROBE_SHAPE_RAMP = 1," in header
    assert "#define PROBE_OFFSET_MAX 100.0" in header and "#define PROBE_N_EAGER_OUTPUTS 1" in header


def test_values_of_every_kind_and_strings_copied(fmu):
    """Every kind set and read back; a String is the FMU's copy (the host's buffer is gone
    after the call); one that does not fit is refused, naming the variable."""
    assert fmu.get(["gain", "offset", "label", "shape"]) == (2.0, 3, "probe", 0)
    fmu.set({"gain": 0.5, "offset": 7, "label": "a" * (STRING_SIZE - 1), "shape": "ramp"})
    assert fmu.get(["gain", "offset", "shape"]) == (0.5, 7, 1)
    assert fmu.get(["label"]) == ("a" * (STRING_SIZE - 1),)
    with pytest.raises(Exception, match="fmi2SetString"):
        fmu.set({"label": "b" * STRING_SIZE})
    assert fmu.errors[-1] == f"GfProbe: fmi2SetString: label: {STRING_SIZE} characters, at most {STRING_SIZE - 1} fit"
    assert fmu.get(["label"]) == ("a" * (STRING_SIZE - 1),)


def test_the_life_cycle_is_kept(fmu):
    """Calls out of order fail with a message naming the call and the phase; parameters are
    fixed once initialised, outputs never settable, inputs settable in step mode."""
    with pytest.raises(Exception):
        fmu.fmu.doStep(0.0, 1e-3)
    assert fmu.errors[-1] == "GfProbe: fmi2DoStep is not allowed when the instance is instantiated"
    with pytest.raises(Exception):
        fmu.fmu.exitInitializationMode()
    assert fmu.errors[-1] == "GfProbe: fmi2ExitInitializationMode is not allowed when the instance is instantiated"
    with pytest.raises(Exception):
        fmu.set({"y": 1.0})
    assert fmu.errors[-1] == "GfProbe: fmi2SetReal: y is an output"
    fmu.initialize()
    with pytest.raises(Exception):
        fmu.set({"offset": 1})
    assert fmu.errors[-1] == "GfProbe: fmi2SetInteger: parameter offset is fixed after initialisation"
    with pytest.raises(Exception):
        fmu.set({"label": "x"})
    assert fmu.errors[-1] == "GfProbe: fmi2SetString: parameter label is fixed after initialisation"
    with pytest.raises(Exception):
        fmu.fmu.getReal([99])
    assert fmu.errors[-1] == "GfProbe: fmi2GetReal: no Real variable has valueReference 99"
    with pytest.raises(Exception):
        fmu.fmu.getInteger([0])
    assert fmu.errors[-1] == "GfProbe: fmi2GetInteger: no Integer or Enumeration variable has valueReference 0"
    fmu.step(0.0, 1e-3, {"u": 2.0})
    assert fmu.get(["y"]) == (2.0 * 2.0 + 3,)
    with pytest.raises(Exception):
        fmu.fmu.doStep(1e-3, 0.0)
    assert "the step size must be > 0 and finite, got 0" in fmu.errors[-1]


def test_outputs_follow_the_inputs_in_initialisation_mode(fmu):
    fmu.set({"shape": "ramp"})
    fmu.fmu.setupExperiment(startTime=0.0)
    fmu.fmu.enterInitializationMode()
    fmu.set({"u": 4.0})
    assert fmu.get(["y", "n_label"]) == (2.0 * 4.0 + 3 + 1, 5.0)
    fmu.set({"u": -1.0, "gain": 10.0})
    assert fmu.get(["y"]) == (-10.0 + 3 + 1,)
    fmu.fmu.exitInitializationMode()
    fmu._initialized = True
    assert fmu.get(["y", "lazy_calls"]) == (-6.0, 0.0)


def test_lazy_outputs_are_computed_once_a_step_and_only_when_read(fmu):
    fmu.initialize()
    fmu.step(0.0, 1e-3, {"u": 1.0})
    fmu.step(1e-3, 1e-3, {"u": 2.0})
    assert fmu.get(["y"]) == (7.0,)                        # the eager output alone: nothing computed
    assert fmu.get(["lazy_calls", "n_label", "lazy_calls"]) == (1.0, 5.0, 1.0)
    state = fmu.fmu.getFMUstate()
    fmu.step(2e-3, 1e-3, {"u": 3.0})
    assert fmu.get(["n_label", "lazy_calls", "y"]) == (5.0, 2.0, 9.0)
    fmu.fmu.setFMUstate(state)                             # the saved state had them computed
    assert fmu.get(["y", "lazy_calls"]) == (7.0, 1.0)
    fmu.fmu.freeFMUstate(state)


def test_bad_parameters_are_one_message_and_the_run_stops(fmu):
    fmu.set({"gain": float("nan"), "offset": -2, "label": "bad", "shape": 5})
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        fmu.initialize()
    assert fmu.errors == ["GfProbe: 4 invalid parameters: gain: must be finite, got nan; offset: must be >= 0, got -2; "
                          "label: must not be 'bad'; shape: must be one of flat = 0, ramp = 1, got 5"]
    with pytest.raises(Exception):
        fmu.fmu.doStep(0.0, 1e-3)
    assert fmu.errors[-1] == "GfProbe: doStep refused at t = 0 s: the initialisation failed"
    fmu.fmu.terminate()
    fmu.fmu.reset()                                        # back to the defaults: it runs
    assert fmu.get(["gain", "offset", "label", "shape"]) == (2.0, 3, "probe", 0)
    fmu.initialize()


def test_log_messages_are_plain_text_with_percent_doubled(fmu):
    """The host's logger takes a printf format: the layer formats in C and doubles '%'."""
    fmu.set({"label": "50% of %s"})
    fmu.initialize(start=0.25)
    info = [text for status, text in fmu.messages if status == 0]
    assert info == ["GfProbe: initialised at t = 0.25 s with gain = 2, offset = 3, label = '50%% of %%s', shape = 0"]


def test_a_guid_of_another_build_is_refused(probe, tmp_path):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU2Slave(guid="{not-this-one}", unzipDirectory=extract(str(probe), str(tmp_path / "x")),
                    modelIdentifier="GfProbe", instanceName="other")
    with pytest.raises(Exception):
        fmu.instantiate()
