"""Shared fixtures: the models the repository builds and where their FMUs are."""

import os
import sys
from pathlib import Path

import pytest

from npc_fmu.descriptions import REPO, committed_packet_widths, model_names
from npc_fmu.loop import find_fmus

sys.path.insert(0, str(Path(__file__).resolve().parent))

# Every model the registry writes a description for (modelDescription/*.xml),
# so a new model is in the generic tests without edits here.
MODEL_NAMES = model_names()
WIDTHS = committed_packet_widths()


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    """$NPC_FMU_DIR, by default <repo>/out/fmus (`harness pack` writes it), holding
    an FMU of every model; fails if one is absent."""
    try:
        paths = find_fmus(names=MODEL_NAMES)
    except FileNotFoundError as missing:
        pytest.fail(str(missing))
    return next(iter(paths.values())).parent



@pytest.fixture(scope="session")
def fmu3_dir() -> Path:
    """$NPC_FMU3_DIR, by default <repo>/out/fmus3 (`harness pack --fmi 3`
    writes it), holding the FMI 3.0 FMU of every model; fails if one is absent."""
    folder = Path(os.environ.get("NPC_FMU3_DIR") or REPO / "out" / "fmus3")
    missing = [name for name in MODEL_NAMES if not (folder / f"{name}.fmu").is_file()]
    if missing:
        pytest.fail(f"{', '.join(missing)} not in {folder}: run "
                    f"`cargo run --release -p harness -- pack --fmi 3 --out out/fmus3` in {REPO}")
    return folder
