"""`harness bundle` writes every scenario in tests/systems as a self-contained
SSP 1.0 archive in the decoupled timing (docs/semantics.md, "Timing"), and
every master that installs here runs it, unchanged and given only a stop time
and a step, to the same plant output: `harness run` in dependency order and
`--jacobi`, fmpy's `simulate_ssp`, libcosim (libcosimpy), and fmpy on the
container fmucontainer builds from it.

Row conventions (docs/ssp.md): the harness, and fmpy's `simulate_fmu` on a
container, record at every communication point from t_0; `simulate_ssp` and
libcosim's observer read after each step hold the values at t_{n+1}, the
harness's row n + 1. The step is Ts/8: at least the 6 steps per sample the
decoupled loop of eq. (27) settles in, and a whole number of nanoseconds
(libcosim counts time in them; the FMUs' step rule allows 1e-9 relative).
"""

import csv
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from npc_fmu.config import PlantConfig
from npc_fmu.figures import nominal_response
from scenarios import HARNESS, SCENARIOS, SSD, SYSTEMS, bindings, reference_file

STEPS_PER_SAMPLE = 8
EXAMPLE1 = [s for s in SCENARIOS if s.startswith("example1")]
log_output_level(CosimLogLevel.ERROR)


def sample_period(scenario: str) -> float:
    values, _ = bindings(SYSTEMS / f"{scenario}.ssd")
    return float(values["gen"].get("Ts", 1.0))


def bundle(scenario: str, folder: Path, *options: str) -> Path:
    """The bundle of `scenario`, its reference (if any) as a SignalTable."""
    assert HARNESS.is_file(), f"{HARNESS} is missing: cargo build --release -p harness"
    ssp = folder / f"{scenario}.ssp"
    reference = reference_file(scenario)
    inputs = ["--input", str(reference)] if reference else []
    subprocess.run([str(HARNESS), "bundle", str(SYSTEMS / f"{scenario}.ssd"), *inputs, *options, "--out", str(ssp)],
                   check=True, capture_output=True)
    read_ssd(str(ssp), validate=True)
    return ssp


def harness_run(ssp: Path, h: float, *options: str) -> np.ndarray:
    out = ssp.with_suffix(f".{len(options)}.csv")
    subprocess.run([str(HARNESS), "run", str(ssp), "--step", repr(h), *options, "--out", str(out)],
                   check=True, capture_output=True)
    return np.genfromtxt(out, delimiter=",", names=True, deletechars="")


def libcosim_plant_output(ssp: Path, h: float, steps: int) -> np.ndarray:
    """plant.y after each of `steps` steps of libcosim's fixed-step master."""
    execution = CosimExecution.from_ssp_file(str(ssp), step_size=round(h * 1e9))
    plant = {s.name.decode(): s.index for s in execution.slave_infos()}["plant"]
    (y,) = [v.reference for v in execution.slave_variables(plant) if v.name.decode() == "y"]
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    values = []
    for _ in range(steps):
        execution.step(1)
        values.append(observer.last_real_values(plant, [y])[0])
    return np.array(values)


def worst(got, expected) -> float:
    """The largest difference, relative where |expected| > 1."""
    return float(np.max(np.abs(got - expected) / np.maximum(np.abs(expected), 1.0)))


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_every_master_runs_the_bundle_to_the_same_plant_output(fmu_dir, tmp_path, scenario):
    ssp = bundle(scenario, tmp_path)
    with zipfile.ZipFile(ssp) as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
    assert root.find(f".//{SSD}ParameterBinding") is None, "the FMUs carry the parameters"
    assert root.find(f"./{SSD}System/{SSD}Connectors") is None, "no connector of the system"
    _, stop = bindings(SYSTEMS / f"{scenario}.ssd")
    h = sample_period(scenario) / STEPS_PER_SAMPLE
    ordered = harness_run(ssp, h)
    jacobi = harness_run(ssp, h, "--jacobi")
    steps = len(ordered) - 1
    assert steps == round(stop / h)
    for column in ordered.dtype.names:
        assert np.array_equal(ordered[column], jacobi[column]), f"{scenario}: {column} differs under --jacobi"

    # fmpy's master, unchanged: every connector it records, one step on.
    fmpy = simulate_ssp(str(ssp), stop_time=stop, step_size=h)
    n = min(len(fmpy), steps)
    later = ordered[1 : n + 1]
    compared = [c for c in fmpy.dtype.names[1:] if c in ordered.dtype.names]
    assert "plant.y" in compared and len(compared) > 40, compared
    for column in compared:
        difference = worst(later[column], fmpy[column][:n].astype(float))
        assert difference <= 1e-12, f"{scenario}: {column} differs between the harness and fmpy by {difference:.3e}"

    libcosim = libcosim_plant_output(ssp, h, steps)
    difference = worst(ordered["plant.y"][1:], libcosim)
    assert difference <= 1e-12, f"{scenario}: plant.y differs between the harness and libcosim by {difference:.3e}"
    assert np.max(np.abs(ordered["plant.y"])) > 0.01, "the loop moved"


def the_design(scenario: str) -> tuple[PlantConfig, tuple, tuple]:
    """The generator's model (exact in every Example 1 system) and controller."""
    values, _ = bindings(SYSTEMS / f"{scenario}.ssd")
    g = values["gen"]
    coefficients = lambda name: tuple(g.get(f"{name}[{i}]", 0.0) for i in range(9))
    model = PlantConfig(A=coefficients("A"), B=coefficients("B"), delay=g.get("delay", 1))
    return model, coefficients("C"), coefficients("D")


@pytest.mark.parametrize("scenario", EXAMPLE1)
def test_example1_bundles_are_the_delay_free_response(fmu_dir, tmp_path, scenario):
    """With an exact model and delays within the design the plant output is the
    delay-free loop's (numpy, npc_fmu.figures.nominal_response), a sample
    later for the continuous plant, whose compensator holds its control (the
    bundle shifts N and the preview by the sample: docs/semantics.md)."""
    ssp = bundle(scenario, tmp_path)
    values, _ = bindings(SYSTEMS / f"{scenario}.ssd")
    continuous = "num[0]" in values["plant"]
    shift = 1 if continuous else 0
    variant = lambda component: zipfile.ZipFile(zipfile.ZipFile(ssp).open(f"resources/{component}.fmu")).read(
        "resources/variant.txt").decode()
    assert f"start N = {values['gen']['N'] + shift}\n" in variant("gen")
    assert ("\nhold\n" in variant("comp")) == continuous, "the control is held for a continuous plant"
    Ts = sample_period(scenario)
    h = Ts / STEPS_PER_SAMPLE
    y = harness_run(ssp, h)["plant.y"][::STEPS_PER_SAMPLE]
    model, C, D = the_design(scenario)
    # The reference input steps at time T for the sample T/Ts + preview.
    with open(reference_file(scenario)) as f:
        (_, (step_time, _)) = [(float(t), float(r)) for t, r in list(csv.reader(f))[1:]]
    step_at = round(step_time / Ts) + values["gen"]["preview"]
    expected, _ = nominal_response(model, C, D, len(y), lambda t: 1.0 if t >= step_at else 0.0)
    np.testing.assert_allclose(y[shift:], expected[: len(y) - shift], rtol=0, atol=1e-9)
    assert np.all(y[:shift] == 0.0)
    assert abs(y[-1] - 1.0) < 1e-3, "the step was tracked"


@pytest.mark.parametrize("case,decays", [("a", True), ("b", False), ("c", True)])
def test_example2_bundles_decay_or_grow_as_the_paper_says(fmu_dir, tmp_path, case, decays):
    """Cases a and c decay, case b (the f = 1 design with a backward delay of 2)
    grows, under every master (the test above: they give one plant output)."""
    scenario = f"example2_case_{case}"
    ssp = bundle(scenario, tmp_path)
    _, stop = bindings(SYSTEMS / f"{scenario}.ssd")
    h = sample_period(scenario) / STEPS_PER_SAMPLE
    y = simulate_ssp(str(ssp), stop_time=stop, step_size=h)["plant.y"]
    third = len(y) // 3
    early, late = np.max(np.abs(y[:third])), np.max(np.abs(y[-third:]))
    assert (late < early) == decays, f"case {case}: largest |y| {early} in the first third, {late} in the last"


@pytest.mark.parametrize("scenario", ["example1_random25", "example1_continuous", "example2_case_c"])
def test_fmucontainer_builds_a_container_that_fmpy_runs_to_the_same_plant_output(fmu_dir, tmp_path, scenario):
    """fmucontainer exposes the system's output connectors only: the bundle
    names plant.y one (--output), and the container's y is its plant.y."""
    ssp = bundle(scenario, tmp_path, "--output", "plant.y")
    _, stop = bindings(SYSTEMS / f"{scenario}.ssd")
    h = sample_period(scenario) / STEPS_PER_SAMPLE
    tool = Path(sys.executable).parent / "fmucontainer"
    assert tool.is_file(), f"{tool} is missing: pip install -r python/requirements.txt"
    command = [str(tool), "-container", f"{ssp.name}:{h!r}"]
    made = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True)
    container = ssp.with_suffix(".fmu")
    assert container.is_file(), made.stdout + made.stderr
    result = simulate_fmu(str(container), stop_time=stop, step_size=h, output_interval=h, output=["y"])
    expected = harness_run(ssp, h)["plant.y"]
    assert len(result) == len(expected)
    difference = worst(result["y"], expected)
    assert difference <= 1e-12, f"{scenario}: the container's y differs by {difference:.3e}"


def test_the_readme_runs_a_bundle_in_fmpy_as_it_shows(fmu_dir, tmp_path):
    """README "Using the FMUs": the bundle command and the fmpy lines, run as
    written (the paths made this test's), give the golden plant output."""
    text = (SYSTEMS.parent.parent / "README.md").read_text()
    block = text.split("given only a stop time and a step:\n\n", 1)[1].split("\n\n", 1)[0]
    lines = [line.removeprefix("    ") for line in block.splitlines()]
    command = " ".join(line.removesuffix("\\").strip() for line in lines[:2])
    code = "\n".join(lines[2:]).removeprefix('python -c "').removesuffix('"')
    root = SYSTEMS.parent.parent
    command = command.replace("./target/release/harness", str(HARNESS)).replace("out/", f"{tmp_path}/")
    subprocess.run(command, shell=True, cwd=root, check=True, capture_output=True)
    namespace = {}
    exec(compile(code.replace("out/", f"{tmp_path}/"), "README.md", "exec"), namespace)
    golden = np.genfromtxt(root / "tests" / "golden" / "example1_random25.csv", delimiter=",", names=True,
                           deletechars="")
    y = namespace["r"]["plant.y"]
    # fmpy's row n holds the values after its step n: the sample instants are rows 7, 15, ...
    assert len(y) == 8 * (len(golden) - 1)
    np.testing.assert_array_equal(y[7::8], golden["plant.y"][1:])
