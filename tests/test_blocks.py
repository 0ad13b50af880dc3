"""The blocks as the build finds them, their models' one step signature, and docs/BLOCKS.md
as the FMU interface of the built blocks."""
import inspect
import textwrap

import pytest
from fmpy import read_model_description

from gimbal_build import blocks_md
from gimbal_build.discovery import REPO_ROOT, build_all, discover
from gimbal_common.block_model import BlockModel
from gimbal_common.errors import BuildError

#: The FMUs the project builds, in build order: the pythonfmu ones, then the native (C) ones.
PYTHON_BLOCKS = ("GimbalPlant", "Actuators", "Environment", "Controller", "Tracker")
BLOCKS = (*PYTHON_BLOCKS, "ControllerC", "GimbalPlantC", "ActuatorsC", "EnvironmentC")


def test_blocks_md_is_up_to_date(fmu_dir):
    """Rerun `gimbal-cosim report blocks` after changing a block's variables."""
    assert (REPO_ROOT / "docs/BLOCKS.md").read_text() == blocks_md.markdown(fmu_dir)


def test_every_variable_of_every_block_is_documented(fmu_dir):
    text = blocks_md.markdown(fmu_dir)
    for block in discover():
        md = read_model_description(str(fmu_dir / f"{block.name}.fmu"))
        assert f"## {block.name} " in text and block.notes in text
        for v in md.modelVariables:
            if v.causality in ("input", "output", "parameter"):
                assert f"| `{v.name}` |" in text, (block.name, v.name)


def test_the_build_finds_every_block_in_order(fmu_dir):
    assert tuple(b.name for b in discover()) == BLOCKS
    assert sorted(p.name for p in fmu_dir.glob("*.fmu")) == sorted(f"{n}.fmu" for n in BLOCKS)
    assert all(b.notes for b in discover())


def _block(root, folder, name, order):
    """A source root with one block folder whose declaration is a stub (builds an empty file)."""
    (root / folder).mkdir(parents=True)
    (root / folder / "fmu_build.py").write_text(textwrap.dedent(f"""
        from dataclasses import dataclass
        from pathlib import Path

        @dataclass(frozen=True)
        class Stub:
            name: str
            order: int
            notes: str = "a stub"

            def build(self, dest):
                path = Path(dest) / f"{{self.name}}.fmu"
                path.write_bytes(b"")
                return path

        BUILD = Stub({name!r}, {order})
        """))


def test_a_new_block_is_its_folder_alone(tmp_path):
    """Adding a block is adding its folder with a fmu_build.py: no list to extend."""
    _block(tmp_path / "a_src", "late", "Late", 90)
    _block(tmp_path / "b_src", "early", "Early", 5)
    (tmp_path / "b_src" / "no_block").mkdir()        # a folder without a declaration is no block
    assert [b.name for b in discover([tmp_path / "a_src", tmp_path / "b_src"])] == ["Early", "Late"]


def test_bad_declarations_are_errors(tmp_path):
    _block(tmp_path / "a_src", "one", "Same", 1)
    _block(tmp_path / "b_src", "two", "Same", 2)
    with pytest.raises(BuildError, match="more than one block is named Same"):
        discover([tmp_path / "a_src", tmp_path / "b_src"])
    (tmp_path / "c_src" / "empty").mkdir(parents=True)
    (tmp_path / "c_src" / "empty" / "fmu_build.py").write_text("X = 1\n")
    with pytest.raises(BuildError, match="no BUILD"):
        discover([tmp_path / "c_src"])


def test_build_all_refuses_unknown_names_before_building(tmp_path):
    with pytest.raises(BuildError, match="no block named Nope, Other"):
        build_all(tmp_path, ["Nope", "Actuators", "Other"])
    assert list(tmp_path.iterdir()) == []


def test_a_block_declaration_is_not_bundled(fmu_dir):
    """fmu_build.py imports gimbal_build, which an FMU does not carry: it stays out; so does a
    package's C twin (its native/ folder)."""
    import zipfile

    for name in PYTHON_BLOCKS:
        names = zipfile.ZipFile(fmu_dir / f"{name}.fmu").namelist()
        assert not [n for n in names if n.endswith("fmu_build.py") or "__pycache__" in n], name
        assert not [n for n in names if "/native/" in n or n.endswith(".c")], name
        assert not [n for n in names if n.startswith("resources/gimbal_build/")], name


def _models():
    from gimbal_actuators import ActuatorModel
    from gimbal_controller import ControllerModel
    from gimbal_environment import EnvironmentModel
    from gimbal_plant import PlantModel
    from gimbal_tracker.model import TrackerModel

    return (PlantModel(), ActuatorModel(), EnvironmentModel(), ControllerModel(), TrackerModel({"width": 64,
                                                                                               "height": 48}))


def test_every_block_model_steps_through_one_signature():
    """observe(t, u) and step(t, h, u) -> outputs at t + h, for every block's model."""
    import gimbal_actuators, gimbal_controller, gimbal_environment, gimbal_plant
    from gimbal_tracker import model as tracker

    tables = (gimbal_plant, gimbal_actuators, gimbal_environment, gimbal_controller, tracker)
    for model, table in zip(_models(), tables):
        assert isinstance(model, BlockModel), type(model).__name__
        assert list(inspect.signature(model.step).parameters) == ["t", "h", "u"]
        assert list(inspect.signature(model.observe).parameters) == ["t", "u"]
        u = (0.0,) * len(table.INPUTS)
        assert len(model.observe(0.0, u)) == len(table.OUTPUTS)
        y = model.step(0.0, 0.02, u)
        assert len(y) == len(table.OUTPUTS) and tuple(y) == tuple(model.y)


# ------------------------------------------------------------ choices as Enumerations
def test_an_enumeration_names_its_items_by_position():
    from xml.etree.ElementTree import tostring

    from gimbal_common.enumerations import Enumeration, type_definitions

    e = Enumeration("Fruit", (("apple", "red"), ("pear", "")), "what to eat")
    assert list(e) == ["apple", "pear"] and len(e) == 2 and "pear" in e and 1 not in e
    assert (e.value("pear"), e.item(0)) == (1, "apple")
    # a name in any case and with blanks, or a value (an int, or a float equal to one)
    assert [e.parse(v) for v in ("apple", " PEAR ", 0, 1, 1.0)] == ["apple", "pear", "apple", "pear", "pear"]
    assert [e.parse(v) for v in ("plum", 2, -1, 0.5, True, None)] == [None] * 6
    assert e.problem(7) == "must be one of apple = 0, pear = 1, got 7"
    for bad in (lambda: e.value("plum"), lambda: e.item(2), lambda: e.item(True)):
        with pytest.raises(KeyError):
            bad()
    for items in ((), (("a", ""), ("a", "")), (("A", ""),), ((" a", ""),)):
        with pytest.raises(ValueError):
            Enumeration("Bad", items)
    xml = tostring(type_definitions([e, e]), encoding="unicode")
    assert xml == ('<TypeDefinitions><SimpleType name="Fruit" description="what to eat"><Enumeration>'
                   '<Item name="apple" value="0" description="red" /><Item name="pear" value="1" />'
                   '</Enumeration></SimpleType></TypeDefinitions>')
    assert type_definitions([]) is None
    with pytest.raises(ValueError, match="two different types are named 'Fruit'"):
        type_definitions([e, Enumeration("Fruit", (("fig", ""),))])


def test_every_model_takes_a_choice_by_name_or_by_value():
    """A scenario names the item, an FMI host sets its value: the same model either way, and a
    value of no item is a ParameterError naming the items."""
    from gimbal_actuators import ActuatorModel
    from gimbal_actuators.params import FRICTION_MODELS
    from gimbal_common.errors import ParameterError
    from gimbal_controller import ControllerModel
    from gimbal_controller.params import ANTI_WINDUP, LQI_FORMS, MODES
    from gimbal_environment import EnvironmentModel
    from gimbal_environment.motion import PRESET_NAMES

    cases = ((ActuatorModel, "friction_model", FRICTION_MODELS, "lugre"),
             (ControllerModel, "mode", MODES, "rate"), (ControllerModel, "anti_windup", ANTI_WINDUP, "clamp"),
             (ControllerModel, "lqi_form", LQI_FORMS, "direct"),
             (EnvironmentModel, "preset", PRESET_NAMES, "calm"))
    for make, name, choices, item in cases:
        params = (lambda m: m.params) if make is ActuatorModel else (lambda m: m.p)
        assert params(make({name: choices.value(item)}))[name] == params(make({name: item.upper()}))[name] == item
        with pytest.raises(ParameterError, match=f"{name}: must be one of {choices.listing()}, got {len(choices)}"):
            make({name: len(choices)})
    u = (0.1, -0.2, 0.3, 0.05, 0.2, -0.1, 0.0, 0.0, 0.0, 0.0)
    by_name, by_value = ControllerModel({"mode": "rate"}), ControllerModel({"mode": MODES.value("rate")})
    assert [by_name.step(k * 1e-3, 1e-3, u) for k in range(5)] == [by_value.step(k * 1e-3, 1e-3, u) for k in range(5)]
