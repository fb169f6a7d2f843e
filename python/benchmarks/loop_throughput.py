"""Throughput of the Example 1 loop with random delays (generator, two
networks, compensator, plant; N = 25): the harness against the same loop
driven from Python through fmpy's FMU2Slave (npc_fmu.loop.run_loop), in one run.

Each side runs the loop for two lengths; the difference of the lengths over
the difference of the wall times is the stepping rate, free of the setup
time. The four runs are made `--repeat` times in turn, keeping the shortest
wall time of each: the machine is shared, interruptions only add time, and
taking turns exposes both sides to the same slow and fast spells.

    cd <repo> && cargo build --release -p harness && ./target/release/harness pack
    python/.venv/bin/python python/benchmarks/loop_throughput.py
"""

import argparse
import re
import subprocess
import time
from pathlib import Path

from npc_fmu.config import example1, step_reference
from npc_fmu.loop import run_loop

REPO = Path(__file__).resolve().parents[2]
HARNESS = REPO / "target" / "release" / "harness"
SYSTEM = REPO / "tests" / "systems" / "example1_random25.ssd"
REFERENCE = REPO / "tests" / "systems" / "example1_reference.csv"
# What npc_fmu.loop.run_loop records, so both sides read and keep the same values.
RECORD = ",".join(
    ["plant.y", "comp.u", "gen.ctrl.u[0]", "comp.age", "comp.starved", "gen.r"]
    + [f"{c}.{v}" for c in ("fwd", "bwd") for v in ("out.stamp", "out.arrived", "sent", "delivered", "dropped", "superseded")]
)


def harness_seconds(samples: int) -> tuple[float, str]:
    start = time.perf_counter()
    done = subprocess.run(
        [str(HARNESS), "run", str(SYSTEM), "--input", str(REFERENCE), "--stop-time", str(samples - 1), "--record", RECORD],
        capture_output=True,
        text=True,
        check=True,
    )
    return time.perf_counter() - start, done.stdout


def fmpy_seconds(fmu_dir: Path, samples: int) -> float:
    start = time.perf_counter()
    run_loop(example1("random"), samples, step_reference(50), fmu_dir=fmu_dir)
    return time.perf_counter() - start


def best_times(runs: dict, repeat: int) -> dict:
    """The shortest wall time of each run in `runs` (name -> callable), the
    runs taking turns `repeat` times."""
    best = {name: float("inf") for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            best[name] = min(best[name], run())
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=REPO / "out" / "fmus")
    parser.add_argument("--samples", type=int, default=20_000, help="fmpy's longer run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per length, the fastest kept")
    args = parser.parse_args()
    fmpy_short, fmpy_long = args.samples // 4, args.samples
    harness_short, harness_long = 50 * fmpy_short, 50 * fmpy_long

    t = best_times({
        "fmpy short": lambda: fmpy_seconds(args.fmu_dir, fmpy_short),
        "fmpy long": lambda: fmpy_seconds(args.fmu_dir, fmpy_long),
        "harness short": lambda: harness_seconds(harness_short)[0],
        "harness long": lambda: harness_seconds(harness_long)[0],
    }, args.repeat)
    fmpy = (fmpy_long - fmpy_short) / (t["fmpy long"] - t["fmpy short"])
    harness = (harness_long - harness_short) / (t["harness long"] - t["harness short"])
    _, summary = harness_seconds(harness_long)
    share = float(re.search(r"(\d+) % inside FMI calls", summary).group(1)) / 100

    per_sample = 1e6 / harness
    print(f"fmpy FMU2Slave loop: {fmpy:12,.0f} samples/s ({1e6 / fmpy:8.2f} us/sample)")
    print(f"harness:             {harness:12,.0f} samples/s ({per_sample:8.2f} us/sample)")
    print(f"ratio:               {harness / fmpy:12.1f}")
    print(
        f"harness per sample:  {per_sample * share:.2f} us inside FMI calls (FMU work and the "
        f"calls themselves), {per_sample * (1 - share):.2f} us harness overhead"
    )


if __name__ == "__main__":
    main()
