"""The Rust FMUs, co-simulated by the fmpy master, against the numpy reference.

The FMUs come from the `fmu_dir` fixture (conftest.py). Missing FMUs fail.
"""

import dataclasses

import numpy as np
import pytest
from fmpy import read_model_description

from cases import CASES, RANDOM_MODEL, STEP
from conftest import MODEL_NAMES, WIDTHS
from interface import INTERFACE, OUTPUT_DEPENDENCIES
from npc_fmu.compare import first_difference
from npc_fmu.config import ChannelConfig, CompensatorConfig, PlantConfig, example1
from npc_fmu.loop import open_fmu, run_loop
from npc_fmu.reference import Channel, Compensator, Generator, Plant, simulate_loop


SPECIFIED = sorted(set(MODEL_NAMES) | set(INTERFACE) | set(OUTPUT_DEPENDENCIES))


def spec(table, name):
    """The spec of `name` in `table`; fails unless modelDescription/ and
    tests/interface.py both have the model."""
    if name not in MODEL_NAMES:
        pytest.fail(f"tests/interface.py specifies {name}, which modelDescription/ does not hold")
    if name not in table:
        pytest.fail(f"{name} (modelDescription/{name}.xml) has no spec in tests/interface.py")
    return table[name]


@pytest.mark.parametrize("name", SPECIFIED)
def test_interface(fmu_dir, name):
    """Exactly the specified variables, with their types and causalities."""
    expected = spec(INTERFACE, name)
    description = read_model_description(str(fmu_dir / f"{name}.fmu"))
    assert description.coSimulation is not None
    variables = {v.name: (v.type, v.causality) for v in description.modelVariables}
    assert sorted(set(expected) - set(variables)) == [], f"{name} lacks these"
    assert sorted(set(variables) - set(expected)) == [], f"{name} has these beyond its spec"
    for var_name, kind_and_causality in expected.items():
        assert variables[var_name] == kind_and_causality, var_name
    # A sampled model declares Ts = 1 and a constant step; a continuous one any step.
    cs = description.coSimulation
    if "Ts" in expected:
        assert float(next(v for v in description.modelVariables if v.name == "Ts").start) == 1.0
        assert float(description.defaultExperiment.stepSize) == 1.0
        assert not cs.canHandleVariableCommunicationStepSize
    else:
        assert cs.canHandleVariableCommunicationStepSize
        assert {v.variability for v in description.modelVariables if v.causality != "parameter"} == {
            "continuous"
        }


@pytest.mark.parametrize("name", SPECIFIED)
def test_declared_output_dependencies(fmu_dir, name):
    """Without feedthrough where the loop has none: the master's order relies on it."""
    allowed = spec(OUTPUT_DEPENDENCIES, name)
    description = read_model_description(str(fmu_dir / f"{name}.fmu"))
    declared = {unknown.variable.name: unknown.dependencies for unknown in description.outputs}
    outputs = [n for n, (_, causality) in spec(INTERFACE, name).items() if causality == "output"]
    for output in outputs:
        assert output in declared, f"{name}.{output} missing from ModelStructure/Outputs"
        assert declared[output] is not None, f"{name}.{output} declares no dependencies"
        prefixes = next(p for head, p in allowed.items() if output.startswith(head))
        for input_ in declared[output]:
            ok = any(input_.name == p or input_.name.startswith(p) and p.endswith(".") for p in prefixes)
            assert ok, f"{name}.{output} depends on {input_.name}"


@pytest.mark.parametrize("case", CASES)
def test_fmu_loop_matches_reference(fmu_dir, case):
    """Example 1 (random and constant delays), Example 2 a-c, model mismatch,
    noise, drops and every fallback: sample for sample to 1e-9 (relative to the
    signal's magnitude once it exceeds 1, for the unstable case b)."""
    config, steps, reference = CASES[case]
    fmu = run_loop(config, steps, reference, fmu_dir=fmu_dir)
    expected = simulate_loop(config, steps, reference)
    difference = first_difference(fmu, expected, tol=1e-9)
    assert difference is None, difference


def test_trace_file_channel(fmu_dir, tmp_path):
    trace = tmp_path / "forward.trace"
    trace.write_text("# forward delays\n3\n0\ndrop\n7  # late\n2\n\n5\n")
    config = dataclasses.replace(example1("random"), forward=ChannelConfig(trace=str(trace)))
    fmu = run_loop(config, 120, STEP, fmu_dir=fmu_dir)
    expected = simulate_loop(config, 120, STEP)
    difference = first_difference(fmu, expected, tol=1e-9)
    assert difference is None, difference
    assert expected["fwd_dropped"][-1] == 20


def test_sample_period(fmu_dir):
    config = dataclasses.replace(example1("random"), Ts=0.01)
    fmu = run_loop(config, 100, STEP, fmu_dir=fmu_dir)
    expected = simulate_loop(config, 100, STEP)
    assert first_difference(fmu, expected, tol=1e-9) is None
    np.testing.assert_allclose(fmu["time"], 0.01 * np.arange(100))


# ------------------------------------------------------------------ one FMU at a time
# Each FMU driven alone with inputs the loop never produces (NaN, stamps from the
# future, duplicates, reordering, none) against the reference component.


def drive(fmu_dir, name, parameters, inputs, outputs):
    """Set each sample's inputs, read `outputs`, step; one dict per sample."""
    with open_fmu(fmu_dir / f"{name}.fmu", name, 1.0, parameters) as fmu:
        rows = []
        for t, values in enumerate(inputs):
            fmu.set(values)
            rows.append(fmu.get(outputs))
            fmu.fmu.doStep(currentCommunicationPoint=float(t), communicationStepSize=1.0)
    return rows


def messy_stamp(rng, t, last):
    """Mostly recent stamps, sometimes none, from the future, repeated or old."""
    kind = rng.random()
    if kind < 0.1:
        return -1
    if kind < 0.15:
        return t + int(rng.integers(1, 3))
    if kind < 0.25:
        return last
    return max(t - int(rng.integers(0, 9)), 0)


def indexed(name, values):
    return {f"{name}[{i}]": float(v) for i, v in enumerate(values)}


def test_generator_fmu_alone(fmu_dir):
    cfg = RANDOM_MODEL
    rng = np.random.default_rng(21)
    reference, inputs, expected, last = Generator(cfg, WIDTHS), [], [], -1
    for t in range(80):
        stamp = messy_stamp(rng, t, last)
        last = stamp
        y = rng.normal(size=WIDTHS.measurements)
        r = float(rng.normal())
        inputs.append({"meas.stamp": stamp, **indexed("meas.y", y), "r": r})
        expected.append(reference.step(t, stamp, y, r))
    outputs = ["ctrl.stamp", *[f"ctrl.u[{i}]" for i in range(WIDTHS.controls)]]
    rows = drive(fmu_dir, "NpcGenerator", cfg.fmi_parameters(), inputs, outputs)
    for t, (row, (stamp, packet)) in enumerate(zip(rows, expected, strict=True)):
        assert row["ctrl.stamp"] == stamp
        got = np.array([row[f"ctrl.u[{i}]"] for i in range(WIDTHS.controls)])
        scale = max(1.0, np.abs(packet).max())
        assert np.abs(got - packet).max() <= 1e-9 * scale, f"sample {t}: {got} vs {packet}"


@pytest.mark.parametrize("fallback", [0, 1, 2])
def test_compensator_fmu_alone(fmu_dir, fallback):
    cfg = CompensatorConfig(N=3, u_default=-0.4, fallback=fallback)
    rng = np.random.default_rng(fallback)
    reference, inputs, expected, last = Compensator(cfg, WIDTHS), [], [], -1
    for t in range(150):
        stamp = messy_stamp(rng, t, last)
        last = stamp
        u = rng.normal(size=WIDTHS.controls)
        y = float(rng.normal())
        inputs.append({"y": y, "ctrl.stamp": stamp, **indexed("ctrl.u", u)})
        meas_stamp, meas_y = reference.measure(t, y)
        expected.append((*reference.control(t, stamp, u), meas_stamp, meas_y))
    outputs = ["u", "age", "starved", "meas.stamp", *[f"meas.y[{j}]" for j in range(WIDTHS.measurements)]]
    rows = drive(fmu_dir, "NpcCompensator", cfg.fmi_parameters(), inputs, outputs)
    for t, (row, (u, age, starved, meas_stamp, meas_y)) in enumerate(zip(rows, expected, strict=True)):
        got = (row["u"], row["age"], row["starved"], row["meas.stamp"])
        assert got == (u, age, starved, meas_stamp), f"sample {t}"
        assert [row[f"meas.y[{j}]"] for j in range(WIDTHS.measurements)] == list(meas_y), f"sample {t}"


def test_network_fmu_alone(fmu_dir):
    cfg = ChannelConfig(delay_min=2, delay_max=9, drop_probability=0.25, seed=-123456789)
    rng = np.random.default_rng(4)
    reference, inputs, expected, last = Channel(cfg), [], [], -1
    for t in range(300):
        stamp = messy_stamp(rng, t, last)
        last = stamp
        x = rng.normal(size=WIDTHS.controls)
        inputs.append({"in.stamp": stamp, **indexed("in.x", x)})
        expected.append(reference.step(t, stamp, x))
    counters = ["sent", "delivered", "dropped", "superseded"]
    outputs = ["out.stamp", "out.arrived", *counters, *[f"out.x[{i}]" for i in range(WIDTHS.controls)]]
    rows = drive(fmu_dir, "NetworkDelay", cfg.fmi_parameters(), inputs, outputs)
    for t, (row, out) in enumerate(zip(rows, expected, strict=True)):
        got = (row["out.stamp"], row["out.arrived"], *[row[c] for c in counters])
        assert got == (out.stamp, out.arrived, *out[3:]), f"sample {t}"
        assert [row[f"out.x[{i}]"] for i in range(WIDTHS.controls)] == list(out.x), f"sample {t}"
    assert expected[-1].superseded > 0 and expected[-1].dropped > 0


def test_plant_fmu_alone(fmu_dir):
    cfg = PlantConfig(
        A=(1.25, -1.4, 0.5, -0.05, 0.01, 0.0, 0.0, 0.0, 0.002),
        B=(0.3, -0.1, 0.05),
        delay=3,
        y0=tuple(0.1 * (j + 1) for j in range(9)),
        noise_std=0.05,
        seed=2**31 - 1,
    )
    rng = np.random.default_rng(8)
    u = rng.normal(size=120)
    reference, expected = Plant(cfg), []
    for t, value in enumerate(u):
        expected.append(reference.output(t))
        reference.apply(t, value)
    rows = drive(fmu_dir, "ArxPlant", cfg.fmi_parameters(), [{"u": float(v)} for v in u], ["y"])
    got = np.array([row["y"] for row in rows])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
