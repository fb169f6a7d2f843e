"""Each FMU on its own in the tools users have: fmpy's validator, the
fmu-manipulation-toolbox checker, fmpy.simulate_fmu, and the errors a host sees."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.fmi1 import FMICallException
from fmpy.ssp.simulation import simulate_ssp
from fmpy.validation import validate_fmu

from conftest import MODEL_NAMES


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_fmpy_validate_finds_no_problem(fmu_dir, name):
    assert validate_fmu(str(fmu_dir / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_fmutool_check_passes(fmu_dir, name):
    fmutool = Path(sys.executable).with_name("fmutool")
    done = subprocess.run(
        [str(fmutool), "-input", str(fmu_dir / f"{name}.fmu"), "-check"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    report = done.stdout + done.stderr
    assert done.returncode == 0, report
    assert "seems to be compliant with FMI-2.0" in report, report
    assert "No semantic error" in report, report
    assert "ERROR" not in report, report


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_simulate_fmu_runs_each_fmu_with_fmpys_defaults(fmu_dir, name):
    """fmpy's simulate_fmu with nothing but the FMU: its default experiment."""
    path = str(fmu_dir / f"{name}.fmu")
    experiment = read_model_description(path).defaultExperiment
    result = simulate_fmu(path)
    steps = round(float(experiment.stopTime) / float(experiment.stepSize))
    assert len(result) == steps + 1
    np.testing.assert_allclose(result["time"][-1], float(experiment.stopTime))


def one_component_ssp(fmu, name, folder):
    """An SSP archive of `fmu` alone, every output a connector (fmpy's SSP master
    wants every input connector connected; the inputs keep their start values)."""
    description = read_model_description(str(fmu))
    connectors = "".join(
        f'<ssd:Connector name="{v.name}" kind="output"/>'
        for v in description.modelVariables if v.causality == "output")
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="{name}"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="alone">
    <ssd:Elements>
      <ssd:Component name="{name}" source="resources/{name}.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>{connectors}</ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>
"""
    archive = folder / f"{name}.ssp"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(fmu, f"resources/{name}.fmu")
    return archive


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_simulate_ssp_runs_each_fmu_with_fmpys_defaults(fmu_dir, name, tmp_path):
    """fmpy's SSP master's defaults: stop time 1 s, step 0.01 s, a hundredth of a
    sampled FMU's Ts = 1 (it samples at 0 and holds, semantics.md "Time")."""
    ssp = one_component_ssp(fmu_dir / f"{name}.fmu", name, tmp_path)
    rows = simulate_ssp(str(ssp))
    assert 100 <= len(rows) <= 101
    np.testing.assert_allclose(np.diff(rows["time"]), 0.01)
    outputs = [c for c in rows.dtype.names if c != "time"]
    assert outputs
    description = read_model_description(str(fmu_dir / f"{name}.fmu"))
    if not description.coSimulation.canHandleVariableCommunicationStepSize:
        # A row holds the outputs after the step from its time: before 1 s, sample 0's.
        before = rows[rows["time"] + 0.01 < 1.0 - 1e-9]
        for column in outputs:
            assert (before[column] == before[column][0]).all(), column


@pytest.mark.parametrize("interval", [0.25, 3.0])
def test_simulate_fmu_at_a_divisor_or_multiple_of_ts_samples_on_the_ts_grid(fmu_dir, interval):
    """ArxPlant stepped by fmpy at Ts/4 or 3 Ts under a unit step: at whole
    times the run at Ts, held in between."""
    start = {"A[0]": 1.0, "A[1]": -1.088, "A[2]": 0.2369, "B[0]": 0.009201, "B[1]": 0.005709}
    step = np.array([(0.0, 1.0), (1.0, 1.0)], dtype=[("time", float), ("u", float)])
    path = str(fmu_dir / "ArxPlant.fmu")
    at_ts = simulate_fmu(path, stop_time=30.0, input=step, start_values=start, output=["y"])
    other = simulate_fmu(path, stop_time=30.0, output_interval=interval, input=step,
                         start_values=start, output=["y"])
    assert len(other) == round(30.0 / interval) + 1
    samples = np.floor(other["time"] + 1e-9).astype(int)
    np.testing.assert_array_equal(other["y"], at_ts["y"][samples])
    assert np.ptp(at_ts["y"]) > 0.09  # the step response rose to its gain 0.1


def test_simulate_fmu_with_a_step_that_fits_no_ratio_names_ts(fmu_dir):
    messages = []

    def log(env, instance, status, category, message):
        messages.append(message.decode())

    with pytest.raises(FMICallException):
        simulate_fmu(str(fmu_dir / "NpcGenerator.fmu"), output_interval=0.3, logger=log)
    assert any("communicationStepSize = 0.3 does not fit the sample period Ts = 1" in m
               for m in messages), messages


def series(numerator, denominator, n):
    """First n coefficients of numerator / denominator as a power series in z^-1."""
    out = np.zeros(n)
    rest = np.zeros(n + len(numerator))
    rest[: len(numerator)] = numerator
    for k in range(n):
        out[k] = rest[k] / denominator[0]
        rest[k : k + len(denominator)] -= out[k] * np.asarray(denominator)
    return out


@pytest.mark.parametrize("delay", [1, 3])
def test_arx_plant_impulse_response_is_the_series_of_b_over_a(fmu_dir, delay):
    A, B = [1.0, -1.088, 0.2369], [0.009201, 0.005709]
    impulse = np.array([(0.0, 1.0), (1.0, 0.0)], dtype=[("time", float), ("u", float)])
    start = {f"A[{i}]": a for i, a in enumerate(A)} | {f"B[{i}]": b for i, b in enumerate(B)}
    result = simulate_fmu(
        str(fmu_dir / "ArxPlant.fmu"),
        stop_time=40.0,
        step_size=1.0,
        input=impulse,
        start_values=start | {"delay": delay},
        output=["y"],
    )
    expected = series(np.concatenate([np.zeros(delay), B]), A, len(result))
    np.testing.assert_allclose(result["y"], expected, rtol=0, atol=1e-15)
    assert result["y"][delay] == pytest.approx(B[0])


# simulate_fmu reads the outputs after fmi2DoStep and before it applies the next
# input: at recorded time t the FMU is at sample t with the inputs given for t - 1.
# Same-sample (direct feedthrough) paths are tested with FMU2Slave in test_fmus.py.


def signals(columns, rows):
    """A structured input array; integer columns are those whose name ends in 'stamp'."""
    dtype = [("time", float)] + [(c, np.int32 if c.endswith("stamp") else float) for c in columns]
    return np.array([tuple(r) for r in rows], dtype=dtype)


@pytest.mark.parametrize("k", [1, 4, 7])
def test_network_delay_delivers_each_packet_exactly_k_samples_later(fmu_dir, k):
    columns = ["in.stamp"] + [f"in.x[{i}]" for i in range(33)]
    rows = [(t, t, 10.0 * t, *[0.0] * 32) for t in range(30)]
    result = simulate_fmu(
        str(fmu_dir / "NetworkDelay.fmu"),
        stop_time=29.0,
        step_size=1.0,
        input=signals(columns, rows),
        start_values={"delayMin": k, "delayMax": k},
        output=["out.stamp", "out.x[0]", "out.arrived", "delivered"],
    )
    t = result["time"].astype(int)
    delivered = t >= k
    np.testing.assert_array_equal(result["out.stamp"][delivered], t[delivered] - k)
    np.testing.assert_array_equal(result["out.x[0]"][delivered], 10.0 * (t[delivered] - k))
    np.testing.assert_array_equal(result["out.stamp"][~delivered], -1)
    np.testing.assert_array_equal(result["out.arrived"], delivered)
    np.testing.assert_array_equal(result["delivered"], np.maximum(t - k + 1, 0))


def test_compensator_applies_the_packet_element_of_its_age(fmu_dir):
    # The input for time t is the packet stamped t - 2 with u(s+i|s) = 100 s + i;
    # sample t sees the one given for t - 1, stamped t - 3: age 3.
    columns = ["ctrl.stamp"] + [f"ctrl.u[{i}]" for i in range(33)] + ["y"]
    rows = []
    for t in range(20):
        s = max(t - 2, -1)
        rows.append((t, s, *[100.0 * s + i for i in range(33)], 0.0))
    result = simulate_fmu(
        str(fmu_dir / "NpcCompensator.fmu"),
        stop_time=19.0,
        step_size=1.0,
        input=signals(columns, rows),
        start_values={"N": 5},
        output=["u", "age", "starved"],
    )
    t = result["time"].astype(int)
    covered = t >= 3
    np.testing.assert_array_equal(result["u"][covered], 100.0 * (t[covered] - 3) + 3)
    np.testing.assert_array_equal(result["age"][covered], 3)
    np.testing.assert_array_equal(result["starved"], ~covered)
    np.testing.assert_array_equal(result["u"][~covered], 0.0)


class Host:
    """An FMU2Slave with a logger that keeps every message."""

    def __init__(self, fmu_dir, name):
        self.unzipdir = extract(str(fmu_dir / f"{name}.fmu"))
        description = read_model_description(self.unzipdir)
        self.vr = {v.name: v.valueReference for v in description.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(0)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(0)
        self.fmu = FMU2Slave(
            guid=description.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName="host",
        )
        self.fmu.instantiate(callbacks=self.callbacks)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()

    def close(self):
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


@pytest.mark.parametrize(
    "name, variable", [("NpcGenerator", "meas.y[3]"), ("NpcGenerator", "r"), ("NpcCompensator", "ctrl.u[0]"), ("NpcCompensator", "y"), ("ArxPlant", "u")]
)
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_inputs_are_rejected_with_a_named_error(fmu_dir, name, variable, bad):
    host = Host(fmu_dir, name)
    try:
        host.fmu.exitInitializationMode()
        with pytest.raises(Exception, match="status 3"):
            host.fmu.setReal([host.vr[variable]], [bad])
        errors = [m for s, c, m in host.messages if s == 3]
        assert len(errors) == 1 and variable in errors[0] and "finite" in errors[0], errors
        # The value was not stored: the input still reads its start value.
        assert host.fmu.getReal([host.vr[variable]]) == [0.0]
    finally:
        host.close()


def test_bad_parameter_names_the_parameter_and_the_rule(fmu_dir):
    host = Host(fmu_dir, "NetworkDelay")
    try:
        host.fmu.setInteger([host.vr["delayMin"], host.vr["delayMax"]], [5, 2])
        with pytest.raises(Exception, match="status 3"):
            host.fmu.exitInitializationMode()
        (status, category, message), = [m for m in host.messages if m[0] == 3]
        assert category == "logStatusError"
        assert "delayMin" in message and "must not exceed delayMax" in message, message
    finally:
        host.close()


def test_percent_signs_are_escaped_for_printf_style_hosts(fmu_dir):
    host = Host(fmu_dir, "NpcGenerator")
    try:
        host.fmu.setDebugLogging(True, [])
        # An unknown category is a warning (fmi2Warning, status 1): fmpy
        # raises nothing, and the categories the FMU knows stay as they were.
        host.fmu.setDebugLogging(True, ["logEvents%d"])
        (message,) = [m for s, c, m in host.messages if s == 1]
        assert "'logEvents%%d'" in message  # escaped once for printf-style hosts
    finally:
        host.close()
