"""The generic C FMI 2.0 layer (common_src/gimbal_build/c) and its generator
(gimbal_build.native_block), with a test block that has what the real blocks use.

GfProbe (tests/native/probe_model.c) has a parameter of every kind (Real,
Integer, String, Enumeration, and a String whose length its check limits),
one input, an output its step writes and two computed when read (the plant's
lazy outputs): ``y = gain u + offset (+ 1 on the ramp)``, ``n_label`` the
label's length, ``lazy_calls`` how often the lazy outputs were computed.
Built here with the layer through fmpy, it must keep the FMI 2.0 life cycle,
copy Strings on set and refuse those that do not fit (or keep a limited one
cut, too long for its check),
follow its inputs in initialisation mode, compute lazy outputs once per step
and only when read, report every bad parameter in one message, log plain text
(a '%' doubled for the host's printf), and refuse a GUID of another build.
The generated header and tables are checked against the Python tables. The
checks' wording (gimbal_check.c) is compared with Python itself: ``repr``
and ``format(x, ".<p>g")`` of random and boundary doubles, and the problem
list cut to any buffer size.
"""
import ctypes
import math
import random
import struct
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest
from fmpy import read_model_description

from gimbal_build.native_block import CHECK_SOURCES, LAYER_DIR, STRING_SIZE, NativeBlock
from gimbal_build.native_fmu import build_native_fmu, compile_library
from gimbal_common.enumerations import Enumeration

from fmi_instance import Instance

HERE = Path(__file__).resolve().parent
SHAPES = Enumeration("ProbeShape", (("flat", "no offset"), ("ramp", "one more")), "the probe's shape")
PARAMETERS = (
    ("gain", 2.0, "1", "gain of y", "real"),
    ("offset", 3, "1", "added to y", "integer"),
    ("label", "probe", "1", "a text", "string"),
    ("shape", "flat", "1", "a choice", SHAPES),
    ("tag", "ab", "1", "a short text, at most TAG_LIMIT bytes", "string"),
)
TAG_LIMIT = 8
INPUTS = (("u", "m", "the input"),)
OUTPUTS = (("y", "m", "gain u + offset"), ("n_label", "1", "the label's length"),
           ("lazy_calls", "1", "lazy computations so far"))
BLOCK = NativeBlock(name="GfProbe", prefix="probe", description="test block of the generic FMI layer",
                    native_dir=HERE / "native", parameters=PARAMETERS, inputs=INPUTS, outputs=OUTPUTS,
                    ranges={"offset": (0, 100)}, lazy_from=1, tables="tests/test_native_layer.py",
                    string_limits={"tag": TAG_LIMIT})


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
        ("shape", 3, "Enumeration", "parameter"), ("tag", 4, "String", "parameter"), ("u", 5, "Real", "input"),
        ("y", 6, "Real", "output"), ("n_label", 7, "Real", "output"), ("lazy_calls", 8, "Real", "output")]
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
                                           ("label", ctypes.c_char * STRING_SIZE), ("shape", ctypes.c_int),
                                           ("tag", ctypes.c_char * (TAG_LIMIT + 2))]
    p = BLOCK.c_params({"shape": "ramp", "label": "x", "tag": "t" * 20})
    assert (p.gain, p.offset, p.label, p.shape, p.tag) == (2.0, 3, b"x", 1, b"t" * (TAG_LIMIT + 1))
    header = BLOCK.params_header()
    assert "p->label, sizeof p->label, \"%s\", \"probe\"" in header and "PROBE_SHAPE_RAMP = 1," in header
    assert "#define PROBE_OFFSET_MAX 100.0" in header and "#define PROBE_N_EAGER_OUTPUTS 1" in header
    assert "#define PROBE_TAG_MAX_LENGTH 8" in header and "char tag[10];" in header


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


def test_a_limited_string_too_long_is_kept_cut_and_refused_by_the_check(fmu):
    """A String of ``string_limits``: its whole text up to the limit + 1 bytes, a longer one
    cut there; either way still longer than the limit, which the block's check reports at
    fmi2ExitInitializationMode (the text is never cut to a valid one)."""
    fmu.set({"tag": "x" * TAG_LIMIT})
    assert fmu.get(["tag"]) == ("x" * TAG_LIMIT,)
    for text in ("y" * (TAG_LIMIT + 1), "z" * (10 * TAG_LIMIT)):
        fmu.set({"tag": text})
        assert fmu.get(["tag"]) == (text[:TAG_LIMIT + 1],)
    assert fmu.errors == []
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        fmu.initialize()
    assert fmu.errors == [f"GfProbe: invalid parameter tag: longer than {TAG_LIMIT} bytes"]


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
    assert info == ["GfProbe: initialised at t = 0.25 s with gain = 2, offset = 3, label = '50%% of %%s', shape = 0, "
                    "tag = 'ab'"]


def test_a_guid_of_another_build_is_refused(probe, tmp_path):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU2Slave(guid="{not-this-one}", unzipDirectory=extract(str(probe), str(tmp_path / "x")),
                    modelIdentifier="GfProbe", instanceName="other")
    with pytest.raises(Exception):
        fmu.instantiate()


# ======================================================== gimbal_check.c
class GcRepr(ctypes.Structure):
    _fields_ = [("text", ctypes.c_char * 48)]


@pytest.fixture(scope="module")
def gc(tmp_path_factory):
    lib = ctypes.CDLL(str(compile_library(CHECK_SOURCES, tmp_path_factory.mktemp("gc") / "libgc.so", [LAYER_DIR])))
    lib.gc_repr.argtypes, lib.gc_repr.restype = [ctypes.c_double], GcRepr
    lib.gc_format_g.argtypes, lib.gc_format_g.restype = [ctypes.c_double, ctypes.c_int], GcRepr
    lib.gc_problem.argtypes = [ctypes.c_char_p, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p]
    lib.gc_append.argtypes = [ctypes.c_char_p, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_char_p]
    return lib


def _doubles(rng, n):
    """Boundary doubles (zeros, infinities, nan, subnormals, the largest, every power of two,
    powers of ten and their neighbours, halfway-looking decimals), then n random ones."""
    out = [0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, -5e-324, 2.2250738585072014e-308,
           1.7976931348623157e308, 0.1, 0.3, 1 / 3, 2 / 3, 1e16, 1e16 - 2, 9999999999999998.0,
           1e-4, 1e-5, 9.999999999999999e-05, 123456.5, 1234565.0, 0.000123456789, 2.5, 25.0, 999999.5]
    out += [math.ldexp(1.0, k) for k in range(-1074, 1024)]
    for k in range(-30, 31):
        base = 10.0**k
        out += [base, math.nextafter(base, 0.0), math.nextafter(base, math.inf), -base]
    for i in range(n):
        form = i % 4
        if form == 0:
            x = struct.unpack("<d", struct.pack("<Q", rng.getrandbits(64)))[0]
        elif form == 1:
            x = rng.choice((-1.0, 1.0)) * 10.0**rng.uniform(-25.0, 25.0)
        elif form == 2:
            x = round(rng.uniform(-1e4, 1e4), rng.randrange(0, 8))
        else:
            x = rng.randrange(-10**8, 10**8) / 2.0**rng.randrange(0, 30)
        out.append(x)
    return out


def test_gc_repr_and_format_g_write_numbers_as_python_does(gc):
    """repr(x) (the shortest digits that read back, the nearest of them: at a power of two the
    nearest decimal of a length can fall outside the lopsided rounding interval where another
    one is inside, e.g. 2**-24) and f"{x:.{p}g"}, character for character."""
    for i, x in enumerate(_doubles(random.Random(5), 40000)):
        assert gc.gc_repr(x).text.decode() == repr(x)
        for precision in (6, 1, 3, 17) if i % 4 == 0 else (6,):
            assert gc.gc_format_g(x, precision).text.decode() == format(x, f".{precision}g"), (x, precision)
    assert gc.gc_repr(2.0**-24).text == b"5.960464477539063e-08"


def test_gc_problems_are_listed_and_cut_to_any_size(gc):
    """"name: message; name: message", a message continued by gc_append; a smaller buffer
    holds the first bytes of the same text; a NULL buffer only counts."""
    def listing(size):
        why = ctypes.create_string_buffer(size) if size else None
        n = gc.gc_problem(why, size, b"a", b"must be %s", b"finite")
        n += gc.gc_problem(why, size, b"target_path", b"segment %s ", b"2")
        gc.gc_append(why, size, b"%s", b"'fly': unknown kind")
        return n, why.value if size else None

    full = b"a: must be finite; target_path: segment 2 'fly': unknown kind"
    assert listing(100) == (2, full)
    for size in range(1, len(full) + 2):
        assert listing(size) == (2, full[:size - 1])
    assert listing(0) == (2, None)
