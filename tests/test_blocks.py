"""docs/BLOCKS.md is the FMU interface of the blocks as built from the current sources."""
from fmpy import read_model_description

from gimbal_cosim import REPO_ROOT, blocks
from gimbal_cosim.build import FMUS, NATIVE_FMUS


def test_blocks_md_is_up_to_date(fmu_dir):
    """Rerun `gimbal-cosim report blocks` after changing a block's variables."""
    assert (REPO_ROOT / "docs/BLOCKS.md").read_text() == blocks.markdown(fmu_dir)


def test_every_variable_of_every_block_is_documented(fmu_dir):
    text = blocks.markdown(fmu_dir)
    for name in [spec.name for spec in FMUS] + list(NATIVE_FMUS):
        md = read_model_description(str(fmu_dir / f"{name}.fmu"))
        assert f"## {name} " in text and name in blocks.NOTES
        for v in md.modelVariables:
            if v.causality in ("input", "output", "parameter"):
                assert f"| `{v.name}` |" in text, (name, v.name)
