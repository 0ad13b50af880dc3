"""docs/BLOCKS.md, the FMU interface of every block (``gimbal-cosim report blocks``).

The variable tables are generated from the built FMUs' modelDescription.xml
(names, causality, type, unit, start value, description; the Enumeration
types with their items), so they cannot drift from the FMUs. The conventions every block shares are written here
once; each block's role and what a replacement must do are the ``notes`` of
its build declaration (:mod:`gimbal_build.discovery`), next to its code.
"""
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from gimbal_common.errors import BuildError

from .discovery import discover

#: Frames and signs shared by every block.
CONVENTIONS = """\
## Conventions shared by every block

- **Units**: SI (rad, rad/s, rad/s2, N.m, m, m/s, s, A, V); every Real variable
  carries its unit (FMI UnitDefinitions); pixel quantities are dimensionless.
- **Types**: a flag is a Boolean, a count an Integer, a choice or a state an
  Enumeration whose items are named in the block's TypeDefinitions (the tables
  below); an FMI host sets and reads an Enumeration as the item's value (from 0)
  with fmi2SetInteger / fmi2GetInteger. Only file names and the target's path are
  Strings.
- **Earth frame** (inertial): x forward (north), y starboard (east), **z down**;
  the gimbal pivot is the origin and does not move.
- **Base (ship deck)**: yaw psi about z, then pitch theta about y, then roll phi about
  x (R_eB = Rz(psi) Ry(theta) Rx(phi)); the Euler-angle rates and accelerations are
  separate signals.
- **Gimbal angles**: the outer gimbal yaws by eta about the base z axis; the inner
  gimbal pitches by eps about the outer y axis. **Positive eps raises the
  boresight** (the inner x axis); positive eta turns it to starboard. eta is
  continuous (never wrapped).
- **Torques** act on the gimbal about the positive axis of its angle; the
  actuators' `tau_*` outputs are the net joint torques (motor minus friction).
- **Time**: a block's outputs after `fmi2DoStep(t, h)` belong to `t + h`; every
  block computes its outputs at initialisation from its parameters and inputs
  (the master propagates them before the first step), so outputs are
  `initial="exact"`.
- **Sample times**: a block's sample time is its communication step
  (the standard system: 1 ms for all, 20 ms for the tracker); all our blocks
  accept variable step sizes.
"""

def _fmt(value):
    if value is None:
        return ""
    text = str(value)
    return text if len(text) <= 24 else text[:21] + "..."


def _type(v):
    """The type column: the FMI type, an Enumeration with its declared type."""
    return f"Enumeration `{v.declaredType.name}`" if v.type == "Enumeration" else v.type


def _start(v):
    """The start column: an Enumeration's item name and value."""
    if v.type == "Enumeration" and v.start is not None:
        items = {int(i.value): i.name for i in v.declaredType.items}
        return f"{items[int(v.start)]} ({int(v.start)})"
    return _fmt(v.start)


def _type_descriptions(fmu_path) -> dict:
    """``{SimpleType name: description}`` from the FMU's modelDescription.xml (fmpy does not read them)."""
    with zipfile.ZipFile(fmu_path) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    return {t.get("name"): t.get("description") or "" for t in root.iter("SimpleType")}


def _types_section(md, fmu_path) -> list[str]:
    """Markdown lines of the block's Enumeration types: each item with its value and description."""
    lines = []
    described = _type_descriptions(fmu_path)
    for t in md.typeDefinitions:
        if t.type != "Enumeration":
            continue
        if not lines:
            lines += ["### Enumeration types", ""]
        lines += [f"`{t.name}`: {described.get(t.name, '')}", "", "| item | value | description |",
                  "|---|---|---|"]
        lines += [f"| `{i.name}` | {int(i.value)} | {(i.description or '').replace('|', '/')} |" for i in t.items]
        lines.append("")
    return lines


def block_section(name: str, fmu_path: Path, notes: str = "") -> list[str]:
    """Markdown lines of one block: role (``notes``), capabilities and its variable tables."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    cs = md.coSimulation
    lines = [f"## {name} (`fmus/{Path(fmu_path).name}`)", "", md.description or "", "",
             notes, "",
             f"modelIdentifier `{cs.modelIdentifier}`; can get/set FMU state: "
             f"{'yes' if cs.canGetAndSetFMUstate else 'no'}; serialize: "
             f"{'yes' if cs.canSerializeFMUstate else 'no'}; variable step sizes: "
             f"{'yes' if cs.canHandleVariableCommunicationStepSize else 'no'}.", ""]
    for causality, title in (("input", "Inputs"), ("output", "Outputs"), ("parameter", "Parameters")):
        rows = [v for v in md.modelVariables if v.causality == causality]
        if not rows:
            continue
        lines += [f"### {title} ({len(rows)})", "", "| name | type | unit | start | description |",
                  "|---|---|---|---|---|"]
        for v in rows:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
            desc = (v.description or "").replace("|", "/")
            lines.append(f"| `{v.name}` | {_type(v)} | {unit} | {_start(v)} | {desc} |")
        lines.append("")
    return lines + _types_section(md, fmu_path)


def markdown(fmu_dir: str | Path) -> str:
    """The whole of docs/BLOCKS.md for the discovered blocks' FMUs in ``fmu_dir``.

    Raises
    ------
    BuildError
        Naming ``fmu_dir`` and every block whose FMU is not in it (the
        document describes them all; build them first).
    """
    lines = ["# The blocks' FMU interfaces", "",
             "Generated by `gimbal-cosim report blocks` (common_src/gimbal_build/blocks_md.py) from the",
             "built FMUs' modelDescription.xml; do not edit, rerun. Enough to build a replacement of any",
             "block: wire it as scenarios/systems/*.yaml do, and swap it in by naming its FMU in a",
             "scenario (`instances: {controller: {fmu: path/to/Other.fmu}}`).", "", CONVENTIONS]
    blocks = discover()
    missing = [b.name for b in blocks if not (Path(fmu_dir) / f"{b.name}.fmu").is_file()]
    if missing:
        raise BuildError(f"{fmu_dir}: no {', '.join(m + '.fmu' for m in missing)} "
                         "(build them first: gimbal-cosim build)")
    for block in blocks:
        lines += block_section(block.name, Path(fmu_dir) / f"{block.name}.fmu", block.notes)
    return "\n".join(lines).rstrip() + "\n"


def report(out: str | Path, fmu_dir: str | Path) -> str:
    """Write :func:`markdown` of ``fmu_dir`` to the file ``out``; returns the text."""
    text = markdown(fmu_dir)
    Path(out).write_text(text)
    return text
