"""What the FMUs' model descriptions say about their interface.

The committed `<repo>/modelDescription/*.xml` are generated from the Rust
variable tables (the registry), and every `.fmu` carries the same file; so the
list of models and the widths of the packets are read from them, never repeated
here. An installed wheel carries them in the package (`npc_fmu/modelDescription`,
beside the FMUs in `npc_fmu/fmus`); a checkout reads the committed ones.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
REPO = PACKAGE.parents[1]  # the checkout, when the package is not an installed wheel
PACKAGED = (PACKAGE / "fmus").is_dir()  # an installed wheel, which carries the FMUs
COMMITTED_DESCRIPTIONS = PACKAGE / "modelDescription" if PACKAGED else REPO / "modelDescription"


def model_names(folder: str | Path = COMMITTED_DESCRIPTIONS) -> list[str]:
    """The models whose descriptions `folder` holds (`NAME.xml`), sorted."""
    names = sorted(path.stem for path in Path(folder).glob("*.xml"))
    if not names:
        raise FileNotFoundError(f"no model descriptions (*.xml) in {folder}")
    return names


def variable_names(description: str | Path) -> list[str]:
    """The names of the ScalarVariables of a modelDescription.xml, in file order."""
    root = ET.parse(description).getroot()
    return [variable.get("name") for variable in root.iter("ScalarVariable")]


def array_length(names: Iterable[str], array: str) -> int:
    """How many elements `array[0]`, `array[1]`, ... `names` holds; they must be
    numbered 0..n-1 without gaps."""
    pattern = re.compile(re.escape(array) + r"\[(\d+)\]")
    indices = sorted(int(m[1]) for m in map(pattern.fullmatch, names) if m)
    if indices != list(range(len(indices))):
        raise ValueError(f"{array}[i] is not numbered 0..{len(indices) - 1}: indices {indices}")
    return len(indices)


@dataclass(frozen=True)
class PacketWidths:
    """Entries of the two packets: a control packet carries u(s|s) .. u(s+controls-1|s)
    (`ctrl.u[i]`), a measurement packet y(s) .. y(s-measurements+1) (`meas.y[j]`)."""

    controls: int
    measurements: int

    @classmethod
    def of(cls, compensator_variables: Iterable[str]) -> PacketWidths:
        """The widths of NpcCompensator's `ctrl.u[i]` and `meas.y[j]`."""
        names = list(compensator_variables)
        widths = cls(array_length(names, "ctrl.u"), array_length(names, "meas.y"))
        if widths.controls == 0 or widths.measurements == 0:
            raise ValueError(f"a compensator has ctrl.u[i] and meas.y[j]; found {widths}")
        return widths


def committed_packet_widths() -> PacketWidths:
    """The packet widths of the committed NpcCompensator.xml."""
    path = COMMITTED_DESCRIPTIONS / "NpcCompensator.xml"
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} not found (a checkout has it in modelDescription/, a wheel in the package); "
            "elsewhere give the widths: PacketWidths.of(an FMU's variable names)"
        )
    return PacketWidths.of(variable_names(path))
