"""The scenarios of tests/systems as the Python tests read them: their files,
their parameter bindings and the reference each is run with."""

import xml.etree.ElementTree as ET
from pathlib import Path

from npc_fmu.descriptions import REPO

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
SYSTEMS = REPO / "tests" / "systems"
HARNESS = REPO / "target" / "release" / "harness"
SCENARIOS = sorted(p.stem for p in SYSTEMS.glob("*.ssd"))


def bindings(path: Path) -> tuple[dict[str, dict[str, object]], float]:
    """The parameter values bound to each component, and the stop time."""
    root = ET.parse(path).getroot()
    values: dict[str, dict[str, object]] = {}
    for component in root.iter(f"{SSD}Component"):
        bound = values.setdefault(component.get("name"), {})
        for parameter in component.iter(f"{SSV}Parameter"):
            (typed,) = list(parameter)
            kind = typed.tag.removeprefix(SSV)
            text = typed.get("value")
            bound[parameter.get("name")] = {"Real": float, "Integer": int}.get(kind, str)(text)
    stop = float(root.find(f"{SSD}DefaultExperiment").get("stopTime"))
    return values, stop


def reference_file(scenario: str) -> Path | None:
    """The reference file the scenario is run with: its own
    SCENARIO_reference.csv, else its example's (example1_reference.csv), or
    none (Example 2 starts away from rest and has no reference)."""
    for name in (f"{scenario}_reference.csv", f"{scenario.split('_')[0]}_reference.csv"):
        if (SYSTEMS / name).is_file():
            return SYSTEMS / name
    return None
