"""The exact expected cost against Monte Carlo, timed in one run: `harness
moments` on Example 1 random25 with plant noise (200 samples), and `harness
sweep --threads 1` of the same system, whose per-trial spread says how many
trials a 1 % half-width (95 %) takes; that sweep's time is the pilot's time
per trial times that count. Both on one core.

    cd <repo> && bash scripts/fmu-binaries.sh && cargo build --release -p harness
    ./target/release/harness pack --out out/fmus
    python/.venv/bin/python python/benchmarks/moments_vs_sweep.py [--fan docs/moments_fan.png]
"""

import argparse
import csv
import json
import math
import os
import subprocess
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
HARNESS = REPO / "target" / "release" / "harness"
SYSTEM = REPO / "tests" / "systems" / "example1_random25.ssd"
REFERENCE = REPO / "tests" / "systems" / "example1_reference.csv"


def noisy_system(folder: Path, noise_std: float) -> Path:
    """example1_random25 with the plant noise `noise_std`, its FMUs found
    from `folder`."""
    fmus = os.path.relpath(REPO / "out" / "fmus", folder)
    text = SYSTEM.read_text().replace("../../out/fmus", fmus)
    noise = f'<ssv:Parameter name="noiseStd"><ssv:Real value="{noise_std}"/></ssv:Parameter>'
    text = text.replace('<ssv:Parameter name="y0[0]">', noise + '<ssv:Parameter name="y0[0]">', 1)
    path = folder / "noisy.ssd"
    path.write_text(text)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pilot", type=int, default=2000, help="trials of the pilot sweep")
    parser.add_argument("--noise", type=float, default=0.02)
    parser.add_argument("--fan", type=Path, help="also write the fan chart (harness moments --plot)")
    args = parser.parse_args()
    common = ["--input", str(REFERENCE), "--stop-time", "199"]
    with tempfile.TemporaryDirectory() as folder:
        system = noisy_system(Path(folder), args.noise)
        started = time.perf_counter()
        out = subprocess.run([HARNESS, "moments", system, *common, "--json"],
                             check=True, capture_output=True, text=True).stdout
        exact_seconds = time.perf_counter() - started
        started = time.perf_counter()
        subprocess.run([HARNESS, "moments", system, "--stop-time", "0", "--json"],
                       check=True, capture_output=True)
        radius_seconds = time.perf_counter() - started
        if args.fan:
            subprocess.run([HARNESS, "moments", system, *common, "--plot", args.fan.resolve()],
                           check=True, capture_output=True)
            # A palette of 32 colours: the committed figure takes 44 KB, not 630.
            from PIL import Image

            Image.open(args.fan).convert("RGB").quantize(colors=32).save(args.fan, optimize=True)
        figures = json.loads(out)
        trials = Path(folder) / "trials.csv"
        started = time.perf_counter()
        subprocess.run([HARNESS, "sweep", system, *common, "--seeds", f"0..{args.pilot - 1}",
                        "--threads", "1", "--error", "plant.y:gen.r@26", "--out", trials],
                       check=True, capture_output=True)
        pilot_seconds = time.perf_counter() - started
        costs = [float(row["sse"]) for row in csv.DictReader(trials.open())]
    n = len(costs)
    mean = sum(costs) / n
    std = math.sqrt(sum((c - mean) ** 2 for c in costs) / (n - 1))
    needed = math.ceil((1.96 * std / (0.01 * mean)) ** 2)
    sweep_seconds = pilot_seconds / n * needed
    strict = math.ceil((3.29 * std / (0.001 * mean)) ** 2)
    print(f"E[sse] exact {figures['expected_sse']:.6g}; the pilot's {n} trials: "
          f"{mean:.6g} ± {1.96 * std / math.sqrt(n):.3g} (95 %), std per trial {std:.4g}")
    print(f"mean-square radius {figures['mss_radius']:.6f}, stationary variance of y "
          f"{figures['stationary_variance_y']}")
    print("| | time (one core) |")
    print("|---|---|")
    print(f"| harness moments, 200 samples (E[sse], moments, radius, stationary variance) "
          f"| {exact_seconds:.2f} s |")
    print(f"| harness sweep, {needed} trials for a 1 % half-width at 95 % "
          f"({pilot_seconds / n * 1e3:.2f} ms per trial in the pilot) | {sweep_seconds:.2f} s |")
    print(f"| sweep / moments | {sweep_seconds / exact_seconds:.3f} |")
    print(f"| harness sweep, {strict} trials for a 0.1 % half-width at 99.9 % "
          f"| {pilot_seconds / n * strict:.2f} s |")
    print(f"| that sweep / moments | {pilot_seconds / n * strict / exact_seconds:.1f} |")
    print(f"| harness moments --stop-time 0 (the radius, the settling samples) "
          f"| {radius_seconds:.2f} s |")


if __name__ == "__main__":
    main()
