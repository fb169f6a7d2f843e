"""A plant FMU from another tool in the paper's loop.

tests/foreign/ForeignArxPlant.py, an ARX plant written with pythonfmu and
sharing no code with the project, is built into an FMU at test time and
co-simulated by the fmpy master with the project's generator, two
NetworkDelay instances and compensator. The loop must give exactly the run
with the project's ArxPlant.

pythonfmu's binary does not link libpython: it uses the interpreter of the
process that loads it, here the one running fmpy and pytest.
"""

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from pythonfmu.builder import FmuBuilder

from cases import CASES
from npc_fmu.compare import first_difference
from npc_fmu.config import PlantConfig
from npc_fmu.loop import open_fmu, run_loop

MODEL = "ForeignArxPlant"
SOURCE = Path(__file__).resolve().parent / "foreign" / f"{MODEL}.py"


@pytest.fixture(scope="module")
def foreign_plant(tmp_path_factory) -> Path:
    """The FMU built from SOURCE. build_FMU imports the model's module and puts
    its folder on sys.path; both are undone so that instances run the FMU's
    packaged copy (pythonfmu imports it by name from the FMU's resources)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(sys, "path", list(sys.path))
        fmu = FmuBuilder.build_FMU(SOURCE, dest=tmp_path_factory.mktemp("foreign"))
    sys.modules.pop(MODEL, None)
    return fmu


def test_pythonfmu_model_runs_in_this_interpreter(foreign_plant, tmp_path, monkeypatch):
    description = read_model_description(str(foreign_plant))
    assert description.generationTool.startswith("PythonFMU")
    assert description.coSimulation.modelIdentifier == MODEL
    unzipdir = extract(str(foreign_plant), unzipdir=str(tmp_path / "unzipped"))
    monkeypatch.delitem(sys.modules, MODEL, raising=False)
    plant = PlantConfig(A=(1.0, -0.5), B=(2.0,), delay=1, y0=(0.3,))
    with open_fmu(foreign_plant, "plant", 1.0, plant.fmi_parameters(), unzipdir) as fmu:
        # The model's module was imported into this process from the FMU's resources.
        assert Path(sys.modules[MODEL].__file__) == Path(unzipdir) / "resources" / f"{MODEL}.py"
        assert fmu.get(["y"]) == {"y": 0.3}
        fmu.set({"u": 1.0})
        fmu.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
        y1 = 0.5 * 0.3 + 2.0 * 1.0  # y(t) = 0.5 y(t-1) + 2 u(t-1)
        assert fmu.get(["y"]) == {"y": y1}
        fmu.fmu.doStep(currentCommunicationPoint=1.0, communicationStepSize=1.0)
        assert fmu.get(["y"]) == {"y": 0.5 * y1 + 2.0 * 1.0}  # u(1) = 1: inputs hold


# In a child process: a master that called the FMU after fmi2Fatal would
# corrupt the interpreter (see open_fmu), and may crash it, not only fail.
FATAL_ERRORS = """
import gc, os, sys
from fmpy.fmi1 import FMICallException
from npc_fmu.config import PlantConfig
from npc_fmu.loop import open_fmu

fmu, parameters = sys.argv[1], PlantConfig(A=(1.0,), B=(1.0,)).fmi_parameters()
with open_fmu(fmu, "plant", 1.0, parameters):
    model = sys.modules["ForeignArxPlant"].ForeignArxPlant  # imported by the instance
gc.collect()  # the freed instance's cycles, which still refer to the class
references = sys.getrefcount(model)
for _ in range(3):
    try:
        with open_fmu(fmu, "plant", 1.0, {**parameters, "delay": 0}):
            pass
    except FMICallException as error:
        print(error.function, error.status)
    try:
        with open_fmu(fmu, "plant", 1.0, parameters) as plant:
            plant.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    except FMICallException as error:
        print(error.function, error.status)
    gc.collect()
print("references to the model class lost:", references - sys.getrefcount(model), flush=True)
# The abandoned pythonfmu instances still own C++ objects that point into the
# interpreter; tearing the interpreter down under them aborted once in CI
# ("corrupted double-linked list" after the last line above). What is tested
# ends here, so leave without finalization.
os._exit(0)
"""


def test_foreign_plant_errors_are_fatal_and_end_the_instance_cleanly(foreign_plant):
    """The plant refuses delay = 0 and a step other than Ts; pythonfmu reports
    the exception as fmi2Fatal, and the master then calls nothing more: had it
    freed the instance, pythonfmu would release the model's class a second time."""
    done = subprocess.run([sys.executable, "-c", FATAL_ERRORS, str(foreign_plant)],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, f"exit {done.returncode}: {done.stderr[-2000:]}"
    errors = ["fmi2ExitInitializationMode 4", "fmi2DoStep 4"] * 3
    assert done.stdout.splitlines() == [*errors, "references to the model class lost: 0"]


def with_noise(config):
    plant = dataclasses.replace(config.plant, noise_std=0.02, seed=-7)
    return dataclasses.replace(config, plant=plant)


LOOPS = {
    "example1-random": CASES["example1-random"],
    "noisy-mismatch-random": (with_noise(CASES["mismatch-random"][0]), *CASES["mismatch-random"][1:]),
}


@pytest.mark.parametrize("case", LOOPS)
def test_loop_with_foreign_plant_equals_loop_with_arx_plant(
    fmu_dir, foreign_plant, case, monkeypatch
):
    """Exactly equal (tol 0): both plants evaluate the same sums in the same order
    in IEEE doubles, and the noise draws are defined bit for bit."""
    config, steps, reference = LOOPS[case]
    own = run_loop(config, steps, reference, fmu_dir=fmu_dir)
    monkeypatch.delitem(sys.modules, MODEL, raising=False)
    foreign = run_loop(config, steps, reference, fmu_dir=fmu_dir, plant_fmu=foreign_plant)
    assert MODEL in sys.modules, "the loop did not instantiate the foreign plant"
    assert first_difference(foreign, own, tol=0.0) is None, first_difference(foreign, own, tol=0.0)
    # the delays were random and the plant moved: the comparison covered something
    assert len(set(own["fwd_stamp"] - own["time"].astype(int))) > 5
    assert own["y"].std() > 0.1


def test_missing_plant_fmu_is_named(fmu_dir, tmp_path):
    absent = tmp_path / "NoPlant.fmu"
    with pytest.raises(FileNotFoundError, match="NoPlant.fmu"):
        run_loop(CASES["example1-random"][0], 5, fmu_dir=fmu_dir, plant_fmu=absent)
