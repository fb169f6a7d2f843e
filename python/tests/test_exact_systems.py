"""`harness moments` against `harness sweep` of the same system, for the
eight loops the exact analysis must get right: Example 1 random25 with
plant noise; forward delays 0..40 against N = 25 (starved samples); 30 %
forward drops; Example 2 case c with noise; case c with measurements
delayed 0..3 against f = 1 and case c losing 10 % of its measurements (the
measurement's age a second chain); Example 1 with a 10 % model error; the
baseline `compensate=false`. Each sweep has enough trials that its 99.9 %
interval's half-width is below 1 % of its mean (the count from a pilot's
spread), and the exact E[sse] must lie inside that interval: eight
comparisons at 3.29 standard errors, a false alarm below 0.8 %
(Bonferroni). At every sample, the exact mean of the error (y, or y - r
with r the known reference: the mean of y shifted) must lie inside the
sweep's interval of that sample (`harness sweep --moments`): 5 x 200 +
3 x 41 = 1,123 comparisons, each at 5 standard errors (two-sided 5.7e-7,
Bonferroni: a false alarm below 0.07 % for all of them together). Through the release harness (the
sweep engine, one core per trial)."""

import csv
import json
import math
import os
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from scenarios import HARNESS, SYSTEMS

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
for prefix, uri in NS.items():
    ET.register_namespace(prefix, uri)

REFERENCE = SYSTEMS / "example1_reference.csv"
PILOT = 300

# name: (scenario, {component: {parameter: value}}, stop time). Example 1
# follows its reference; Example 2 starts away from rest, its cost that of y.
LOOPS = {
    "random25 with noise": ("example1_random25", {"plant": {"noiseStd": 0.02}}, 199),
    "delays 0..40 against N = 25": (
        "example1_random25", {"plant": {"noiseStd": 0.02}, "fwd": {"delayMax": 40}}, 199),
    "30 % forward drops": (
        "example1_random25", {"plant": {"noiseStd": 0.02}, "fwd": {"dropProbability": 0.3}}, 199),
    "case c with noise": ("example2_case_c", {"plant": {"noiseStd": 0.01}}, 40),
    "case c, measurements 0..3 against f = 1": (
        "example2_case_c", {"plant": {"noiseStd": 0.01}, "bwd": {"delayMax": 3}}, 40),
    "case c, 10 % of measurements lost": (
        "example2_case_c", {"plant": {"noiseStd": 0.01}, "bwd": {"dropProbability": 0.1}}, 40),
    "10 % model error": (
        "example1_random25",
        {"plant": {"noiseStd": 0.02, "B[0]": 0.009201 * 1.1, "B[1]": 0.005709 * 1.1}}, 199),
    "baseline": (
        "example1_random25", {"plant": {"noiseStd": 0.02}, "comp": {"compensate": False}}, 199),
}


def write_system(folder: Path, scenario: str, changes: dict, fmu_dir: Path) -> Path:
    """The scenario with `changes` bound, its FMUs found in `fmu_dir`."""
    tree = ET.parse(SYSTEMS / f"{scenario}.ssd")
    for component in tree.iter(f"{{{NS['ssd']}}}Component"):
        fmu = fmu_dir / Path(component.get("source")).name
        component.set("source", os.path.relpath(fmu, folder))
        values = changes.get(component.get("name"), {})
        parameters = component.find(".//ssv:Parameters", NS)
        for name, value in values.items():
            found = [p for p in parameters if p.get("name") == name]
            parameter = found[0] if found else ET.SubElement(parameters, f"{{{NS['ssv']}}}Parameter",
                                                             name=name)
            for typed in list(parameter):
                parameter.remove(typed)
            kind = {bool: "Boolean", int: "Integer", float: "Real"}[type(value)]
            text = str(value).lower() if isinstance(value, bool) else repr(value)
            ET.SubElement(parameter, f"{{{NS['ssv']}}}{kind}", value=text)
    path = folder / f"{scenario}.ssd"
    tree.write(path, xml_declaration=True, encoding="UTF-8")
    return path


def harness(*args) -> str:
    out = subprocess.run([HARNESS, *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def costs(system: Path, folder: Path, common: list, first: int, count: int) -> tuple:
    """The trials' sse, and per sample (trials, mean, Σ squared deviations)."""
    table, moments = folder / f"trials{first}.csv", folder / f"moments{first}.csv"
    harness("sweep", system, *common, "--seeds", f"{first}..{first + count - 1}", "--out", table,
            "--moments", moments)
    samples = [(int(r["trials"]), float(r["mean"]), float(r["std"]) ** 2 * (int(r["trials"]) - 1))
               for r in csv.DictReader(moments.open())]
    return [float(row["sse"]) for row in csv.DictReader(table.open())], samples


def merged(first: list, second: list) -> list:
    """Per-sample moments of two groups of trials as one (Chan et al.)."""
    out = []
    for (n1, m1, s1), (n2, m2, s2) in zip(first, second, strict=True):
        n = n1 + n2
        delta = m2 - m1
        out.append((n, m1 + delta * n2 / n, s1 + s2 + delta * delta * n1 * n2 / n))
    return out


@pytest.mark.parametrize("loop", LOOPS)
def test_the_exact_cost_lies_in_a_one_percent_interval(loop, tmp_path, fmu_dir):
    scenario, changes, stop = LOOPS[loop]
    system = write_system(tmp_path, scenario, changes, fmu_dir.resolve())
    common = ["--stop-time", stop]
    if scenario.startswith("example1"):
        common += ["--input", REFERENCE, "--error", "plant.y:gen.r@26"]
    else:
        common += ["--error", "plant.y"]
    exact = json.loads(harness("moments", system, *common, "--json"))
    exact_table = tmp_path / "exact.csv"
    harness("moments", system, *common, "--out", exact_table)
    exact_means = [float(r["error mean"]) for r in csv.DictReader(exact_table.open())]
    sse, samples = costs(system, tmp_path, common, 0, PILOT)
    # Planned for 0.9 % from the spread so far, topped up at most twice:
    # a heavy-tailed cost's spread grows with the trials that find its tail.
    for _ in range(3):
        n = len(sse)
        mean = sum(sse) / n
        std = math.sqrt(sum((c - mean) ** 2 for c in sse) / (n - 1))
        half_width = 3.29 * std / math.sqrt(n)
        needed = math.ceil((3.29 * std / (0.009 * mean)) ** 2)
        if half_width < 0.01 * mean or needed <= n:
            break
        more, more_samples = costs(system, tmp_path, common, n, needed - n)
        sse += more
        samples = merged(samples, more_samples)
    n = len(sse)
    mean = sum(sse) / n
    std = math.sqrt(sum((c - mean) ** 2 for c in sse) / (n - 1))
    half_width = 3.29 * std / math.sqrt(n)
    assert half_width < 0.01 * mean, (loop, n, mean, half_width)
    assert abs(exact["expected_sse"] - mean) <= half_width, (loop, exact["expected_sse"], mean,
                                                              half_width, n)
    assert exact["mss_radius"] < 1.0, exact
    assert len(samples) == len(exact_means) == stop + 1
    outside = []
    for k, ((trials, mean, squares), exact_mean) in enumerate(zip(samples, exact_means)):
        assert trials == n
        half_width = 5.0 * math.sqrt(squares / (n - 1) / n)
        # A sample the noise has not reached yet is deterministic: rounding only.
        if abs(exact_mean - mean) > half_width + 1e-12 * max(1.0, abs(mean)):
            outside.append((k, exact_mean, mean, half_width))
    assert not outside, (loop, n, outside[:5])
