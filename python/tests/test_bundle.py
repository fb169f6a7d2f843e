"""`harness bundle` writes every scenario in tests/systems as a self-contained
SSP 1.0 archive that fmpy opens: it validates against the SSP 1.0 schemas
(read_ssd(validate=True)), and fmpy's SSP master, handed the bundle's .ssv as
read by read_ssv, computes what `harness run --jacobi` computes on the same
bundle, sample for sample.

Row convention: both masters step Jacobi-style, but fmpy's simulate_ssp
records after each step and labels the row with the step's start, so its row
n (time t_n) holds the values at t_{n+1}, which is the harness's row n + 1
(the harness records at each communication point before stepping, from t_0).
fmpy also copies values along connections after the step, so a system input
reaches its component one step late: fmpy is handed r(t + h) for r(t).

One change is made to fmpy's master, because there it departs from FMI 2.0:
it starts every connector at 0.0 instead of at the outputs the FMUs have
after initialization, so at its first step a compensator would be handed a
packet stamped 0 (a NetworkDelay's out.stamp is -1 until a packet arrives)
and Example 2's compensator a measurement y = 0 instead of the plant's y0.
The test sets fmpy's connectors to the initial outputs (and r(t_0)) before
its first step; everything else is fmpy's own. A system input without a
reference keeps 0.0 in fmpy and the input's start value (0) in the harness.
"""

import csv
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
import fmpy.ssp.simulation as simulation
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import System, read_ssd, read_ssv

from npc_fmu.descriptions import REPO

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SYSTEMS = REPO / "tests" / "systems"
HARNESS = REPO / "target" / "release" / "harness"
SCENARIOS = sorted(p.stem for p in SYSTEMS.glob("*.ssd"))


def boundary(ssp: Path) -> tuple[str, dict[str, str], list[str], float]:
    """The bundle's parameter file, each system input's component input
    (component.variable -> system connector), the system outputs and the
    stop time (fmpy's read_ssd does not read ssd:DefaultExperiment)."""
    with zipfile.ZipFile(ssp) as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
    system = root.find(f"{SSD}System")
    (binding,) = system.findall(f"{SSD}ParameterBindings/{SSD}ParameterBinding")
    kinds = {c.get("name"): c.get("kind") for c in system.findall(f"{SSD}Connectors/{SSD}Connector")}
    fed = {}
    for c in system.findall(f"{SSD}Connections/{SSD}Connection"):
        if c.get("startElement") is None:
            assert kinds[c.get("startConnector")] == "input"
            fed[f"{c.get('endElement')}.{c.get('endConnector')}"] = c.get("startConnector")
    outputs = [name for name, kind in kinds.items() if kind == "output"]
    stop = float(root.find(f"{SSD}DefaultExperiment").get("stopTime"))
    return binding.get("source"), fed, outputs, stop


def reference(scenario: str) -> Path | None:
    """The reference file the scenario is run with (as in test_two_masters.py)."""
    for name in (f"{scenario}_reference.csv", f"{scenario.split('_')[0]}_reference.csv"):
        if (SYSTEMS / name).is_file():
            return SYSTEMS / name
    return None


def held(rows: list[tuple[float, float]]):
    """The value of the last row at or before t, as the harness reads --input."""
    times = np.array([t for t, _ in rows])
    values = [v for _, v in rows]
    return lambda t: values[max(int(np.searchsorted(times, t + 1e-9, side="right")) - 1, 0)]


def start_at_initial_outputs(monkeypatch, inputs):
    """Makes fmpy's simulate_ssp start its connectors as FMI 2.0 has it: at
    the FMUs' outputs after initialization, carried along the connections,
    and the system inputs at their values at the first step (`inputs`,
    unshifted)."""
    seen = {}
    for name in ("find_components", "get_connections"):
        original = getattr(simulation, name)
        monkeypatch.setattr(simulation, name, lambda system, _f=original, _n=name: seen.setdefault(_n, _f(system)))
    do_step = simulation.do_step

    def step(component, time, step_size):
        if not seen.get("started"):
            seen["started"] = True
            for c in seen["find_components"]:
                for connector in c.connectors:
                    if connector.kind == "output":
                        connector.value = simulation.get_value(c, connector.name)
            for start, end in seen["get_connections"]:
                outside = isinstance(start.parent, System) and start.parent.parent is None
                fed = outside and start.name in inputs
                end.value = inputs[start.name](time) if fed else start.value
        do_step(component, time, step_size)

    monkeypatch.setattr(simulation, "do_step", step)


def both_masters(scenario: str, tmp_path: Path, before_fmpy):
    """Bundles `scenario`, runs the bundle with `harness run --jacobi` and
    with fmpy's simulate_ssp (after `before_fmpy(inputs)`), and returns the
    harness's rows aligned with fmpy's (see the row convention above), fmpy's
    rows and the columns both record."""
    assert HARNESS.is_file(), f"{HARNESS} is missing: cargo build --release -p harness"
    ssp = tmp_path / f"{scenario}.ssp"
    subprocess.run([str(HARNESS), "bundle", str(SYSTEMS / f"{scenario}.ssd"), "--out", str(ssp)], check=True, capture_output=True)
    read_ssd(str(ssp), validate=True)
    parameter_file, fed, outputs, stop = boundary(ssp)
    assert parameter_file.startswith("resources/") and parameter_file.endswith(".ssv")
    assert outputs == ["y"], "the plant's output is the system's output"
    parameters = read_ssv(str(ssp), resource=parameter_file)
    values = {p.name: p.value for p in parameters.parameters}

    # The reference, renamed to the system inputs that feed its columns.
    inputs, harness_input = {}, []
    if (path := reference(scenario)) is not None:
        with open(path) as f:
            header, *rows = list(csv.reader(f))
        names = [fed[column] for column in header[1:]]
        table = [(float(row[0]), [float(x) for x in row[1:]]) for row in rows]
        for j, name in enumerate(names):
            inputs[name] = held([(t, x[j]) for t, x in table])
        renamed = tmp_path / "reference.csv"
        renamed.write_text("\n".join([",".join(["time", *names]), *(",".join(row) for row in rows)]) + "\n")
        harness_input = ["--input", str(renamed)]
    assert scenario.startswith("example2") or list(inputs) == ["r"], "Example 1 takes its reference at r"

    # A continuous plant runs at h = Ts/10, as in test_two_masters.py.
    h = float(values.get("gen.Ts", 1.0)) / (10 if "plant.num[0]" in values else 1)
    out = tmp_path / "harness.csv"
    subprocess.run(
        [str(HARNESS), "run", str(ssp), "--jacobi", "--step", repr(h), *harness_input, "--out", str(out)],
        check=True,
        capture_output=True,
    )
    harness = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    before_fmpy(inputs)
    fmpy = simulate_ssp(
        str(ssp),
        stop_time=stop,
        step_size=h,
        parameter_set=parameters,
        input={name: (lambda f: lambda t: f(t + h))(f) for name, f in inputs.items()},
    )
    samples = len(harness) - 1
    assert len(fmpy) in (samples, samples + 1), "fmpy steps while time < stop"
    n = min(len(fmpy), samples)
    fmpy, later = fmpy[:n], harness[1 : n + 1]
    np.testing.assert_allclose(later["time"] - fmpy["time"], h, rtol=0, atol=1e-9)

    compared = [c for c in fmpy.dtype.names[1:] if c in harness.dtype.names]
    assert "y" in compared and "plant.y" in compared and len(compared) > 40, compared
    return later, fmpy, compared


def worst(got, expected) -> float:
    """The largest difference, relative where |expected| > 1."""
    return float(np.max(np.abs(got - expected) / np.maximum(np.abs(expected), 1.0)))


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_fmpy_runs_the_bundle_as_the_harness_does(fmu_dir, tmp_path, monkeypatch, scenario):
    later, fmpy, compared = both_masters(scenario, tmp_path, lambda inputs: start_at_initial_outputs(monkeypatch, inputs))
    for column in compared:
        difference = worst(later[column], fmpy[column].astype(float))
        assert difference <= 1e-12, f"{scenario}: {column} differs between the harness and fmpy by {difference:.3e}"


def test_unchanged_fmpy_differs_only_by_its_connectors_starting_at_zero(fmu_dir, tmp_path):
    """Without the change above, fmpy's master hands Example 1's compensator a
    packet stamped 0 at its first step: only the compensator's age and starved
    flag differ, and only until the first real packet arrives; every other
    column agrees. This is what the change corrects, and all it corrects."""
    later, fmpy, compared = both_masters("example1_random25", tmp_path, lambda inputs: None)
    differing = {c for c in compared if worst(later[c], fmpy[c].astype(float)) > 1e-12}
    assert differing == {"comp.age", "comp.starved"}, differing
    first_packet = int(np.argmax(later["comp.starved"] == 0))
    assert first_packet > 0, "the harness's compensator starts without a packet"
    for column in differing:
        after = slice(first_packet, None)
        assert worst(later[column][after], fmpy[column][after].astype(float)) == 0.0, column
