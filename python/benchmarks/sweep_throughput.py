"""Studies at scale, timed in one run: the default study's trials (Example 1,
200 samples, delays 0..25 both ways, plant noise on) through `harness sweep
--threads 2`, through npc_fmu.montecarlo on a LocalCluster of 2 Dask
workers, and a sample of the same trials through the fmpy master
(npc_fmu.loop.run_loop); then `harness run` writing 1,000,000 samples of the
default recording. Wall time and peak resident memory of each process (GNU time).

    cd <repo> && bash scripts/fmu-binaries.sh && cargo build --release -p harness
    ./target/release/harness pack --out out/fmus
    PATH=$PWD/python/.venv/bin:$PATH python/.venv/bin/pip install --no-build-isolation -e python  # the native extension
    python/.venv/bin/python python/benchmarks/sweep_throughput.py
"""

import argparse
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from npc_fmu.config import step_reference
from npc_fmu.loop import run_loop
from npc_fmu.montecarlo import STEP_AT, Study, StudySpec, connect, run_study, trial_config

REPO = Path(__file__).resolve().parents[2]
HARNESS = REPO / "target" / "release" / "harness"
SYSTEM = REPO / "tests" / "systems" / "example1_random25.ssd"
REFERENCE = REPO / "tests" / "systems" / "example1_reference.csv"


def timed(command: list[str]) -> tuple[float, float, float]:
    """Wall seconds, peak resident MB and CPU seconds of `command`, as
    GNU time measures them (the child's own peak: this process's rusage
    would count the memory of the Python process it was forked from)."""
    with tempfile.NamedTemporaryFile("r") as measured:
        process = subprocess.run(["/usr/bin/time", "-f", "%e %M %U %S", "-o", measured.name, *command],
                                 stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        if process.returncode != 0:
            sys.exit(f"{' '.join(command)} failed")
        wall, kilobytes, user, system = map(float, measured.read().split())
    return wall, kilobytes / 1024, user + system


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=100_000)
    parser.add_argument("--fmpy-trials", type=int, default=200)
    parser.add_argument("--samples", type=int, default=1_000_000, help="of the harness run")
    parser.add_argument("--fmu-dir", type=Path, default=REPO / "out" / "fmus")
    args = parser.parse_args()
    # K = 25 both ways, noise on, the compensator on: seeds for the trials asked.
    spec = replace(StudySpec(), bounds=(25,), drops=(0.0,), gains=(1.0,), compensate=(True,),
                   seeds=args.trials)
    study = Study.of(spec, args.fmu_dir)
    with tempfile.TemporaryDirectory() as tmp:
        ssp, csv = study.bundle.write(tmp)
        command = [str(HARNESS), "sweep", str(ssp), "--input", str(csv), "--seeds",
                   study.seeds, "--error", study.error, "--threads", "2",
                   "--out", f"{tmp}/sweep.parquet"]
        for vary in study.vary:
            command += ["--vary", vary]
        sweep_wall, sweep_rss, sweep_cpu = timed(command)

        start = time.perf_counter()
        with connect(workers=2) as client:
            client.run(lambda: __import__("npc_fmu._native"))
            cluster_up = time.perf_counter()
            results = run_study(client, study, Path(tmp) / "dask", progress=False)
        dask_end = time.perf_counter()
        dask_wall, dask_study = dask_end - start, dask_end - cluster_up

        sample = np.linspace(0, study.trials - 1, args.fmpy_trials).astype(int)
        start = time.perf_counter()
        for i in sample:
            loop = run_loop(trial_config(spec, results, int(i)), spec.steps, step_reference(STEP_AT),
                            fmu_dir=args.fmu_dir)
            sse = float(np.sum((loop["y"] - loop["r"]) ** 2))
            assert abs(sse - results["sse"][i]) <= 1e-12 * sse
        fmpy_rate = len(sample) / (time.perf_counter() - start)

        out = Path(tmp) / "run.csv"
        stop = str(args.samples - 1)
        run = [str(HARNESS), "run", str(SYSTEM), "--input", str(REFERENCE), "--stop-time", stop]
        bare_wall, bare_rss, _ = timed(run)
        csv_wall, csv_rss, _ = timed(run + ["--out", str(out)])
        size = out.stat().st_size / 1e6

    sweep_rate, dask_rate = study.trials / sweep_wall, study.trials / dask_wall
    print(f"{study.trials} trials of {spec.steps} samples")
    print(f"harness sweep --threads 2: {sweep_wall:7.2f} s, {sweep_rate:7.0f} trials/s, "
          f"{sweep_rss:.0f} MB resident, {sweep_cpu:.2f} s CPU ({sweep_cpu / sweep_wall:.2f} cores; "
          f"{sweep_cpu / 2:.1f} s on 2 free cores)")
    print(f"Dask LocalCluster(2):      {dask_wall:7.2f} s ({dask_study:.2f} s after the cluster is up), "
          f"{dask_rate:7.0f} trials/s")
    print(f"fmpy run_loop:             {fmpy_rate:7.1f} trials/s ({len(sample)} trials, checked to 1e-12)")
    print(f"ratios: sweep / fmpy {sweep_rate / fmpy_rate:.0f}, Dask / fmpy {dask_rate / fmpy_rate:.0f}, "
          f"sweep / Dask {sweep_rate / dask_rate:.2f}")
    print(f"harness run, {args.samples} samples: without --out {bare_wall:.2f} s, {bare_rss:.0f} MB; "
          f"with --out {csv_wall:.2f} s, {csv_rss:.0f} MB, {size:.0f} MB of CSV: "
          f"{size / csv_wall:.0f} MB/s overall, {size / max(csv_wall - bare_wall, 1e-9):.0f} MB/s "
          "for the writing alone")


if __name__ == "__main__":
    main()
