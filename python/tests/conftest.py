"""Shared fixtures: the models the repository builds and where their FMUs are."""

import sys
from pathlib import Path

import pytest

from npc_fmu.descriptions import committed_packet_widths, model_names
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

