"""The mean-square radius against the worst-case verdicts on every scenario
of tests/systems, through the release harness: `harness stability SYSTEM
--random K` (K the forward channel's longest delay) bounds the JSR of the
exact model from above, and no mean-square radius of the same loop may
exceed it, neither the one it prints for uniform delays on 0..=K nor
`harness moments`' of the loop as wired (its channel's own delays, which lie
in 0..=K). With constant delays the mean-square radius is the largest root
modulus of (29), which `harness stability --fwd k` finds from the
polynomial."""

import csv
import json
import re
import subprocess

import pytest

from scenarios import HARNESS, SCENARIOS, SYSTEMS, bindings

RADIUS = re.compile(r"radius (\d+\.\d+) \(the square root of the second-moment")
VERDICT = re.compile(r"verdict: STABLE .*?JSR <= (\d+\.\d+)|verdict: (.*)")


def harness(*args) -> subprocess.CompletedProcess:
    return subprocess.run([HARNESS, *map(str, args)], capture_output=True, text=True)


BOUNDS: dict[tuple, tuple[float, float]] = {}


def worst_case(system, values: dict, k: int) -> tuple[float, float]:
    """The exact model's JSR upper bound and the uniform mean-square radius
    for the generator of `system` (bindings `values`) and forward delays in
    0..=k; computed once per generator and k (Example 1's takes 20 s)."""
    key = (tuple(sorted(values["gen"].items())), k)
    if key not in BOUNDS:
        out = harness("stability", system, "--random", k)
        assert out.returncode == 0, out.stderr
        exact = out.stdout.split("exact model of the implemented loop")[1]
        verdict = VERDICT.search(exact.split("mean square,")[0])
        assert verdict.group(1), f"no upper bound for the exact model: {verdict.group(2)}"
        BOUNDS[key] = float(verdict.group(1)), float(RADIUS.search(out.stdout).group(1))
    return BOUNDS[key]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_mean_square_radius_never_exceeds_the_worst_case_bound(scenario, tmp_path):
    system = SYSTEMS / f"{scenario}.ssd"
    values, _ = bindings(system)
    k_min, k_max = values["fwd"]["delayMin"], values["fwd"]["delayMax"]
    upper, uniform = worst_case(system, values, k_max)
    # The bound is printed to six decimals: half a unit of the last.
    assert uniform <= upper + 5e-7, (uniform, upper)

    wired = harness("moments", system, "--stop-time", 0, "--json")
    if "ContinuousPlant" in system.read_text():
        # A continuous plant is not the ARX loop of the exact model.
        assert wired.returncode != 0 and "ArxPlant" in wired.stderr, wired.stderr
        return
    assert wired.returncode == 0, wired.stderr
    radius = json.loads(wired.stdout)["mss_radius"]
    if values["bwd"]["delayMax"] > values["gen"]["feedbackDelay"]:
        # Case b: the measurements' delay 2 exceeds f = 1; the bound is of
        # the loop whose measurements arrive within f, this one grows.
        assert radius > 1.0, radius
        return
    # The loop as wired is the loop the bound covers.
    assert radius <= upper + 5e-7, (radius, upper)
    if k_min == k_max:
        grid = tmp_path / "grid.csv"
        out = harness("stability", system, "--fwd", k_min, "--out", grid)
        assert out.returncode == 0, out.stderr
        (row,) = csv.DictReader(grid.open())
        modulus = float(row["max_pole_modulus"])
        assert abs(radius - modulus) <= 1e-6 * modulus, (radius, modulus)
