"""Example 1 with the DC motor as a continuous-time plant, through fmpy.

The plant is tests/systems/example1_continuous.ssd's: ContinuousPlant with the
G(s) whose zero-order-hold sampling at Ts = 0.1 s is the ARX model (36). The
NPC FMUs run at Ts = 0.1 s and every FMU steps by h = Ts/10; at the sample
instants the plant's output is then the discrete loop's (docs/semantics.md,
"Sampled and continuous FMUs together"). A plant written with pythonfmu that
integrates the same G(s) by RK4 agrees to RK4's accuracy.
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from pythonfmu.builder import FmuBuilder

from npc_fmu.config import example1, step_reference
from npc_fmu.descriptions import REPO
from npc_fmu.loop import open_fmu, run_loop

SCENARIO = REPO / "tests" / "systems" / "example1_continuous.ssd"
TS, SUBSTEPS, SAMPLES = 0.1, 10, 200
FOREIGN = "ForeignContinuousPlant"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


def scenario_plant_parameters() -> dict[str, float]:
    """The plant's parameters as the scenario binds them (num[i], den[i])."""
    root = ET.parse(SCENARIO).getroot()
    plant = next(c for c in root.iter(f"{{{NS['ssd']}}}Component") if c.get("name") == "plant")
    return {p.get("name"): float(p.find("ssv:Real", NS).get("value"))
            for p in plant.iter(f"{{{NS['ssv']}}}Parameter")}


def loop_config():
    return example1("random").with_(Ts=TS)


@pytest.fixture(scope="module")
def foreign_plant(tmp_path_factory) -> Path:
    """The pythonfmu FMU (see test_foreign_plant.py for why sys.path is restored)."""
    source = Path(__file__).resolve().parent / "foreign" / f"{FOREIGN}.py"
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(sys, "path", list(sys.path))
        fmu = FmuBuilder.build_FMU(source, dest=tmp_path_factory.mktemp("foreign"))
    sys.modules.pop(FOREIGN, None)
    return fmu


def test_the_scenarios_plant_samples_to_the_arx_model():
    """Independently of inverse_zoh: G(s) = c1/(s - l1) + c2/(s - l2) samples to
    A(z^-1) = (1 - p1 z^-1)(1 - p2 z^-1), p = e^(l Ts), with the residues
    c (p - 1) / l of the sampled plant's partial fractions."""
    p = scenario_plant_parameters()
    num, den = [p[f"num[{i}]"] for i in range(3)], [p[f"den[{i}]"] for i in range(3)]
    assert den[2] == 1.0 and num[2] == 0.0
    poles = np.roots([den[2], den[1], den[0]])
    residues = [np.polyval([num[1], num[0]], l) / np.polyval(np.polyder([den[2], den[1], den[0]]), l)
                for l in poles]
    z = np.exp(poles * TS)
    gains = [c * (q - 1.0) / l for c, q, l in zip(residues, z, poles)]
    a = np.real(np.poly(z))  # 1, a1, a2
    b = np.real([gains[0] + gains[1], -(gains[0] * z[1] + gains[1] * z[0])])
    np.testing.assert_allclose(a, [1.0, -1.088, 0.2369], rtol=0, atol=1e-13)
    np.testing.assert_allclose(b, [0.009201, 0.005709], rtol=0, atol=1e-13)


def test_example1_with_the_continuous_plant_at_ts_over_10_is_the_discrete_loop(fmu_dir):
    config, reference = loop_config(), step_reference(50)
    discrete = run_loop(config, SAMPLES, reference, fmu_dir=fmu_dir)
    continuous = run_loop(config, SAMPLES, reference, fmu_dir=fmu_dir,
                          plant_fmu=fmu_dir / "ContinuousPlant.fmu",
                          plant_parameters=scenario_plant_parameters(),
                          steps_per_sample=SUBSTEPS)
    scale = np.abs(discrete["y"]).max()
    assert scale > 0.9, "the step was tracked"
    np.testing.assert_allclose(continuous["y"], discrete["y"], rtol=0, atol=1e-8 * scale)
    np.testing.assert_array_equal(continuous["age"], discrete["age"])
    np.testing.assert_allclose(continuous["time"], TS * np.arange(SAMPLES), rtol=0, atol=1e-12)
    assert len(set(discrete["age"])) > 5, "the delays were random"


def open_loop(fmu, parameters, unzipdir=None):
    """y at the sample points of the plant alone under a held pseudo-random input,
    stepped by h = Ts/10."""
    u = np.sin(0.7 * np.arange(60)) + 0.5
    ys = []
    with open_fmu(fmu, "plant", TS, parameters, unzipdir) as plant:
        h = TS / SUBSTEPS
        for t, value in enumerate(u):
            ys.append(plant.get(["y"])["y"])
            plant.set({"u": float(value)})
            for j in range(SUBSTEPS):
                plant.fmu.doStep(currentCommunicationPoint=t * TS + j * h, communicationStepSize=h)
    return np.array(ys)


def test_rk4_converges_to_the_exact_plant_at_fourth_order(fmu_dir, foreign_plant):
    """RK4's error after a fixed time is C dt^4: halving dt divides it by 16."""
    parameters = scenario_plant_parameters()
    exact = open_loop(fmu_dir / "ContinuousPlant.fmu", parameters)
    errors = []
    for substeps in (2, 4):
        rk4 = open_loop(foreign_plant, {**parameters, "substeps": substeps})
        errors.append(np.abs(rk4 - exact).max())
    ratio = errors[0] / errors[1]
    assert 12.0 < ratio < 20.0, f"errors {errors}: ratio {ratio}"
    # With dt = h/2 = 5 ms the error is already small against y (about 1).
    assert errors[0] < 1e-7 * np.abs(exact).max(), errors


def test_example1_with_a_foreign_rk4_plant_agrees_to_rk4s_accuracy(fmu_dir, foreign_plant):
    """RK4's error is C dt^4; open loop (above) it is about 1.1e-9 at dt = 5 ms,
    so 1.1e-9 / 5^4 = 2e-12 at dt = h/10 = 1 ms, the step used here. The stable
    loop, its delays compensated, passes it on without growth: the two loops
    agree to 1e-10 (a margin of 50), and not exactly."""
    config, reference = loop_config(), step_reference(50)
    parameters = scenario_plant_parameters()
    exact = run_loop(config, SAMPLES, reference, fmu_dir=fmu_dir,
                     plant_fmu=fmu_dir / "ContinuousPlant.fmu", plant_parameters=parameters,
                     steps_per_sample=SUBSTEPS)
    foreign = run_loop(config, SAMPLES, reference, fmu_dir=fmu_dir, plant_fmu=foreign_plant,
                       plant_parameters={**parameters, "substeps": 10},
                       steps_per_sample=SUBSTEPS)
    assert FOREIGN in sys.modules, "the loop did not instantiate the foreign plant"
    scale = np.abs(exact["y"]).max()
    difference = np.abs(foreign["y"] - exact["y"]).max()
    assert 0.0 < difference < 1e-10 * scale, difference
    np.testing.assert_array_equal(foreign["age"], exact["age"])


def test_simulate_fmu_steps_the_continuous_plant_exactly(fmu_dir):
    """fmpy's defaults (the default experiment: 0.01 s steps to 10 s) on the
    default plant 1/(s + 1) under a unit step: y = 1 - e^-t at every point."""
    step = np.array([(0.0, 1.0), (10.0, 1.0)], dtype=[("time", float), ("u", float)])
    result = simulate_fmu(str(fmu_dir / "ContinuousPlant.fmu"), input=step, output=["y"])
    assert len(result) == 1001
    np.testing.assert_allclose(result["y"], 1.0 - np.exp(-result["time"]), rtol=0, atol=1e-14)
