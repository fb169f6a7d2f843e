"""The fmpy master (npc_fmu.loop) on Python stand-ins for the four FMUs.

The stand-ins (tests/doubles, built with pythonfmu) wrap the reference
components behind the FMUs' interface, so any difference from
reference.simulate_loop is the master's: wiring, evaluation order, value
references, types, parameters or time.
"""

from pathlib import Path

import pytest
from pythonfmu.builder import FmuBuilder

from cases import CASES
from npc_fmu.compare import first_difference
from npc_fmu.loop import FMU_NAMES, run_loop
from npc_fmu.reference import simulate_loop

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def doubles_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("doubles")
    support = [HERE / "doubles" / "npc_double.py", HERE / "interface.py"]
    for name in FMU_NAMES:
        FmuBuilder.build_FMU(HERE / "doubles" / f"{name}.py", dest=out, project_files=support)
    return out


@pytest.mark.parametrize("case", ["example1-random", "example2-b", "rough-fallback1"])
def test_master_reproduces_the_reference_loop(doubles_dir, case):
    config, steps, reference = CASES[case]
    result = run_loop(config, steps, reference, fmu_dir=doubles_dir)
    difference = first_difference(result, simulate_loop(config, steps, reference), tol=0.0)
    assert difference is None, difference


def test_master_reports_missing_fmus(tmp_path):
    with pytest.raises(FileNotFoundError, match=f"NpcGenerator.fmu.* not found in {tmp_path} \\(fmu_dir\\)"):
        run_loop(CASES["example2-a"][0], 5, fmu_dir=tmp_path)
