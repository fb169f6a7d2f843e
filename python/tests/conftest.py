"""Shared fixtures: where the FMUs built from this repository are."""

import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))

FMU_NAMES = ("NpcGenerator", "NpcCompensator", "NetworkDelay", "ArxPlant")


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    """$NPC_FMU_DIR, by default <repo>/out/fmus (`harness pack` writes it); fails if absent."""
    path = Path(os.environ.get("NPC_FMU_DIR", REPO / "out" / "fmus"))
    missing = [name for name in FMU_NAMES if not (path / f"{name}.fmu").is_file()]
    if missing:
        pytest.fail(
            f"FMUs {', '.join(missing)} not found in {path}: build them with "
            f"`cd {REPO} && cargo run --release -p harness -- pack --out out/fmus` "
            "or point NPC_FMU_DIR at their directory"
        )
    return path
