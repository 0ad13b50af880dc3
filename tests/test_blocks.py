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

#: The FMUs the project builds, in build order.
BLOCKS = ("GimbalPlant", "Actuators", "Environment", "Controller", "Tracker", "ControllerC")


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
    """fmu_build.py imports gimbal_build, which an FMU does not carry: it stays out."""
    import zipfile

    for name in BLOCKS[:-1]:
        names = zipfile.ZipFile(fmu_dir / f"{name}.fmu").namelist()
        assert not [n for n in names if n.endswith("fmu_build.py") or "__pycache__" in n], name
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
