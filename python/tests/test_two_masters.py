"""The two masters agree: the harness's CSV for every scenario in tests/systems
equals the fmpy loop (npc_fmu.loop.run_loop) run on the same parameters. A
scenario with a continuous-time plant (parameters num[i], den[i]) runs in both
at h = Ts/10 and is compared at the sample points.

The fmpy configuration is built from the SSD's own parameter bindings (over the
FMUs' start values), so the comparison cannot drift from the scenario files.
"""

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest

from npc_fmu.config import (
    POLY_LEN,
    ChannelConfig,
    CompensatorConfig,
    GeneratorConfig,
    LoopConfig,
    PlantConfig,
    step_reference,
)
from npc_fmu.loop import run_loop
from scenarios import HARNESS, SCENARIOS, SYSTEMS, bindings, reference_file

def coefficients(bound: dict[str, object], name: str, lead: float) -> tuple[float, ...]:
    start = [lead] + [0.0] * (POLY_LEN - 1)
    return tuple(float(bound.get(f"{name}[{i}]", start[i])) for i in range(POLY_LEN))


def config_of(values: dict[str, dict[str, object]]) -> LoopConfig:
    p, g, c = values["plant"], values["gen"], values["comp"]
    channel = lambda b: ChannelConfig(b.get("delayMin", 0), b.get("delayMax", 0), b.get("dropProbability", 0.0), b.get("seed", 0))
    return LoopConfig(
        Ts=g.get("Ts", 1.0),
        plant=PlantConfig(
            A=coefficients(p, "A", 1.0),
            B=coefficients(p, "B", 0.0),
            delay=p.get("delay", 1),
            y0=coefficients(p, "y0", 0.0),
            noise_std=p.get("noiseStd", 0.0),
            seed=p.get("seed", 0),
        ),
        generator=GeneratorConfig(
            A=coefficients(g, "A", 1.0),
            B=coefficients(g, "B", 0.0),
            delay=g.get("delay", 1),
            C=coefficients(g, "C", 1.0),
            D=coefficients(g, "D", 0.0),
            N=g.get("N", 25),
            feedback_delay=g.get("feedbackDelay", 0),
            preview=g.get("preview", 0),
        ),
        compensator=CompensatorConfig(N=c.get("N", 25), u_default=c.get("uDefault", 0.0), fallback=c.get("fallback", 0)),
        forward=channel(values["fwd"]),
        backward=channel(values["bwd"]),
    )


def reference_of(scenario: str, preview: int, Ts: float):
    """The reference the scenario feeds: Example 1 reads r(t + preview) from
    its own SCENARIO_reference.csv or example1_reference.csv (held from each
    row's time on, in seconds); Example 2 has none."""
    path = reference_file(scenario)
    if path is None:
        return 0.0, []
    with open(path) as f:
        rows = [(float(t), float(r)) for t, r in list(csv.reader(f))[1:]]
    ((t0, r0), (t1, r1)) = rows
    assert (t0, r0, r1) == (0.0, 0.0, 1.0), "a single step from 0 to 1 is expected"
    return step_reference(round(t1 / Ts) + preview), ["--input", str(path)]


# (harness column, fmpy field)
COLUMNS = [("plant.y", "y"), ("comp.u", "u"), ("gen.ctrl.u[0]", "u_gen"), ("comp.age", "age"), ("comp.starved", "starved")] + [
    (f"{ch}.{a}", f"{ch}_{b}")
    for ch in ("fwd", "bwd")
    for a, b in [("out.stamp", "stamp"), ("out.arrived", "arrived"), ("sent", "sent"), ("delivered", "delivered"), ("dropped", "dropped"), ("superseded", "superseded")]
]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_harness_and_fmpy_loop_agree(fmu_dir, tmp_path, scenario):
    assert HARNESS.is_file(), f"{HARNESS} is missing: cargo build --release -p harness"
    values, stop = bindings(SYSTEMS / f"{scenario}.ssd")
    config = config_of(values)
    reference, input_args = reference_of(scenario, config.generator.preview, config.Ts)
    continuous = "num[0]" in values["plant"]
    k = 10 if continuous else 1
    plant = dict(plant_fmu=fmu_dir / "ContinuousPlant.fmu", plant_parameters=values["plant"]) if continuous else {}
    step_args = ["--step", repr(config.Ts / k)] if continuous else []
    out = tmp_path / "harness.csv"
    subprocess.run([str(HARNESS), "run", str(SYSTEMS / f"{scenario}.ssd"), *input_args, *step_args, "--out", str(out)],
                   check=True, capture_output=True)
    harness = np.genfromtxt(out, delimiter=",", names=True, deletechars="")[::k]
    samples = round(stop / config.Ts) + 1
    fmpy = run_loop(config, samples, reference, fmu_dir=fmu_dir, steps_per_sample=k, **plant)
    assert len(harness) == len(fmpy) == samples
    np.testing.assert_allclose(harness["time"], fmpy["time"], rtol=0, atol=1e-12)
    for column, field in COLUMNS:
        got, expected = harness[column], fmpy[field].astype(float)
        scale = np.maximum(np.abs(expected), 1.0)
        worst = np.max(np.abs(got - expected) / scale)
        assert worst <= 1e-12, f"{scenario}: {column} differs from fmpy's {field} by {worst:.3e} (relative)"
