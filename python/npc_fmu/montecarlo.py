"""Monte-Carlo study of Example 1's tracking cost over random network delays,
each task one closed loop through the FMUs, on dask.distributed.

The cost of one run of `steps` samples with the unit step r at sample 50 is

    J = Σ_{t=0}^{steps-1} (r(t) - y(t))^2.

A task fixes the delay bound K (both channels uniform on 0..K samples), the
drop probability p (both channels), a model-error factor m (the plant's
coefficients but a0 are m times the generator's model; 1 is Example 1 itself)
and a seed (forward channel seed 2·seed, backward 2·seed + 1). The generator is
Example 1's design for delays up to N = f = 25.

Command line (LocalCluster of processes by default, or any scheduler):

    python -m npc_fmu.montecarlo --workers 2
    python -m npc_fmu.montecarlo --scheduler tcp://host:8786
    python -m npc_fmu.montecarlo --compare-workers 1,2   # same tasks: wall times, speed-up

From a notebook:

    from npc_fmu.montecarlo import connect, make_tasks, run_study, summarise, format_summary
    tasks = make_tasks(bounds=(0, 25, 40), drops=(0.0, 0.2), mismatches=(1.0,), seeds=range(20))
    with connect(workers=2) as client:
        results = run_study(client, "out/fmus", tasks)
    print(format_summary(summarise(tasks, results)))

The FMUs travel to the workers as bytes (scattered once), so workers on other
machines need no shared file system, only this package and fmpy installed.
"""

from __future__ import annotations

import argparse
import atexit
import hashlib
import importlib
import itertools
import os
import shutil
import tempfile
import time
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .config import ChannelConfig, LoopConfig, example1, mismatched, step_reference
from .loop import FMU_NAMES, run_loop

MODULE = "npc_fmu.montecarlo"
DEFAULT_FMU_DIR = Path(__file__).resolve().parents[2] / "out" / "fmus"
STEPS = 200
REFERENCE = step_reference(50)


@dataclass(frozen=True)
class Task:
    """One closed loop: delays uniform on 0..delay_bound and losses with
    drop_probability in both channels, model-error factor `mismatch`, `seed`."""

    delay_bound: int
    drop_probability: float
    mismatch: float
    seed: int


class TaskResult(NamedTuple):
    cost: float  # J = Σ (r - y)^2
    starved: int  # samples at which the compensator had no prediction (fallback)


def make_tasks(
    bounds: Iterable[int], drops: Iterable[float], mismatches: Iterable[float], seeds: Iterable[int]
) -> list[Task]:
    """Every combination, seeds innermost."""
    combinations = itertools.product(bounds, drops, mismatches, seeds)
    return [Task(*combination) for combination in combinations]


def task_config(task: Task) -> LoopConfig:
    """Example 1's loop (N = f = 25, preview 26) with the task's channels and plant."""
    def channel(seed: int) -> ChannelConfig:
        return ChannelConfig(0, task.delay_bound, task.drop_probability, seed)

    forward, backward = channel(2 * task.seed), channel(2 * task.seed + 1)
    config = replace(example1("random"), forward=forward, backward=backward)
    return mismatched(config, task.mismatch)


def evaluate(result: np.ndarray) -> TaskResult:
    """J and the starved samples of one run (RESULT_DTYPE rows)."""
    return TaskResult(float(np.sum((result["r"] - result["y"]) ** 2)), int(result["starved"].sum()))


# ------------------------------------------------------------------ FMUs on the workers

_LOCAL_COPIES: dict[str, Path] = {}  # FmuBundle.digest -> where this process wrote it


@dataclass(frozen=True)
class FmuBundle:
    """The four FMU files' contents, identified by their SHA-256."""

    digest: str
    files: dict[str, bytes]

    @classmethod
    def read(cls, fmu_dir: str | Path) -> FmuBundle:
        paths = {name: Path(fmu_dir) / f"{name}.fmu" for name in FMU_NAMES}
        missing = [str(path) for path in paths.values() if not path.is_file()]
        if missing:
            raise FileNotFoundError(f"missing FMUs: {', '.join(missing)}")
        files = {name: path.read_bytes() for name, path in paths.items()}
        digest = hashlib.sha256()
        for name in FMU_NAMES:
            digest.update(name.encode() + b"\0" + files[name])
        return cls(digest.hexdigest(), files)

    def local_dir(self) -> Path:
        """A directory with the FMUs in this process, written on first use and
        removed when the process exits."""
        directory = _LOCAL_COPIES.get(self.digest)
        if directory is None:
            directory = Path(tempfile.mkdtemp(prefix="npc-fmus-"))
            atexit.register(shutil.rmtree, directory, ignore_errors=True)
            for name, data in self.files.items():
                (directory / f"{name}.fmu").write_bytes(data)
            _LOCAL_COPIES[self.digest] = directory
        return directory


def run_task(bundle: FmuBundle, task: Task, steps: int = STEPS) -> TaskResult:
    """One closed loop through the FMUs (the unit of work sent to a worker)."""
    return evaluate(run_loop(bundle.local_dir(), task_config(task), steps, REFERENCE))


# ------------------------------------------------------------------ dask


@contextmanager
def connect(workers: int = 2, scheduler: str | None = None) -> Iterator:
    """A dask Client: of the scheduler at `scheduler` (e.g. tcp://host:8786) if
    given, else of a LocalCluster of `workers` single-threaded processes (each
    loop holds the GIL, so processes, not threads, run loops in parallel)."""
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            yield client
        return
    if workers < 1:
        raise ValueError(f"workers = {workers}: a LocalCluster needs at least 1 worker")
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with cluster, Client(cluster) as client:
        yield client


def run_study(
    client, fmu_dir: str | Path, tasks: Sequence[Task], steps: int = STEPS
) -> list[TaskResult]:
    """Every task on the client's workers; results in task order."""
    bundle = client.scatter(FmuBundle.read(fmu_dir), broadcast=True, hash=False)
    futures = [client.submit(run_task, bundle, task, steps, pure=False) for task in tasks]
    return client.gather(futures)


# ------------------------------------------------------------------ summary


@dataclass(frozen=True)
class Group:
    """Statistics of J over the seeds of one (mismatch, delay bound, drop) cell."""

    mismatch: float
    delay_bound: int
    drop_probability: float
    tasks: int
    mean: float
    std: float  # population standard deviation over the seeds
    min: float
    max: float
    starved: float  # mean starved samples per run


def summarise(tasks: Sequence[Task], results: Sequence[TaskResult]) -> list[Group]:
    """One Group per (mismatch, delay bound, drop), sorted by them."""
    if len(tasks) != len(results):
        raise ValueError(f"{len(tasks)} tasks but {len(results)} results")
    cells: dict[tuple, list[TaskResult]] = {}
    for task, result in zip(tasks, results, strict=True):
        cell = (task.mismatch, task.delay_bound, task.drop_probability)
        cells.setdefault(cell, []).append(result)
    groups = []
    for (mismatch, bound, drop), members in sorted(cells.items()):
        cost = np.array([member.cost for member in members])
        starved = np.array([member.starved for member in members])
        groups.append(Group(mismatch, bound, drop, cost.size, float(cost.mean()), float(cost.std()),
                            float(cost.min()), float(cost.max()), float(starved.mean())))
    return groups


def format_summary(groups: Sequence[Group]) -> str:
    """A Markdown table of the groups."""
    lines = [
        "| model error m | delay bound K | drop p | runs "
        "| mean J | std J | min J | max J | starved samples |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for g in groups:
        lines.append(
            f"| {g.mismatch:g} | {g.delay_bound} | {g.drop_probability:g} | {g.tasks} "
            f"| {g.mean:.6f} | {g.std:.2e} | {g.min:.6f} | {g.max:.6f} | {g.starved:.1f} |"
        )
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ speed-up


class Timing(NamedTuple):
    workers: int | None  # None: in this process, without dask
    start: float | None  # seconds to start the cluster and import this module on every worker
    study: float  # wall seconds from reading the FMUs to the last result
    cpu: float  # CPU seconds the running processes (this one, or the workers) spent meanwhile


def _cpu_seconds(client) -> float:
    """Total CPU time of the client's worker processes so far."""
    return sum(client.run(time.process_time).values())


def compare_workers(
    fmu_dir: str | Path, tasks: Sequence[Task], counts: Sequence[int], steps: int = STEPS
) -> tuple[list[TaskResult], list[Timing]]:
    """The same tasks in this process without dask, then on a LocalCluster of
    each worker count; every run must give the same results bit for bit."""
    begin, cpu = time.perf_counter(), time.process_time()
    bundle = FmuBundle.read(fmu_dir)
    serial = [run_task(bundle, task, steps) for task in tasks]
    timings = [Timing(None, None, time.perf_counter() - begin, time.process_time() - cpu)]
    for count in counts:
        begin = time.perf_counter()
        with connect(workers=count) as client:
            client.run(importlib.import_module, MODULE)
            started, cpu = time.perf_counter(), _cpu_seconds(client)
            results = run_study(client, fmu_dir, tasks, steps)
            finished, cpu = time.perf_counter(), _cpu_seconds(client) - cpu
        if results != serial:
            raise RuntimeError(
                f"LocalCluster of {count} worker(s): results differ from the serial run's"
            )
        timings.append(Timing(count, started - begin, finished - started, cpu))
    return serial, timings


def format_timings(timings: Sequence[Timing], tasks: int) -> str:
    """A Markdown table: start-up, study wall time, per task, speed-up over 1
    worker, and the cores the run got (its CPU time over its wall time): below
    the worker count when other processes compete for the cores."""
    one = next((t.study for t in timings if t.workers == 1), None)
    lines = [
        "| run | start-up [s] | study wall time [s] | per task [ms] | speed-up vs 1 worker "
        "| CPU time [s] | cores used |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for t in timings:
        label = f"LocalCluster, {t.workers} worker(s)" if t.workers else "this process, no dask"
        start = "-" if t.start is None else f"{t.start:.2f}"
        speedup = "-" if one is None else f"{one / t.study:.2f}"
        per_task = 1000 * t.study / tasks
        lines.append(f"| {label} | {start} | {t.study:.2f} | {per_task:.0f} | {speedup} "
                     f"| {t.cpu:.2f} | {t.cpu / t.study:.2f} |")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ command line


def _numbers(kind):
    return lambda text: [kind(item) for item in text.split(",") if item]


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m npc_fmu.montecarlo", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--fmu-dir", type=Path, default=Path(os.environ.get("NPC_FMU_DIR", DEFAULT_FMU_DIR)),
        help="directory of the four FMUs (default: $NPC_FMU_DIR, else <repo>/out/fmus)",
    )
    parser.add_argument("--bounds", type=_numbers(int), default=[0, 10, 25, 40],
                        help="delay bounds K, comma-separated (default 0,10,25,40)")
    parser.add_argument("--drops", type=_numbers(float), default=[0.0, 0.3],
                        help="drop probabilities, comma-separated (default 0,0.3)")
    parser.add_argument("--mismatch", type=_numbers(float), default=[1.0],
                        help="model-error factors m, comma-separated (default 1: Example 1)")
    parser.add_argument("--seeds", type=int, default=10,
                        help="seeds 0..SEEDS-1 per cell (default 10)")
    parser.add_argument("--steps", type=int, default=STEPS,
                        help=f"samples per run (default {STEPS})")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=2,
                       help="LocalCluster worker processes (default 2)")
    where.add_argument("--scheduler",
                       help="address of a running dask scheduler, e.g. tcp://host:8786")
    where.add_argument("--compare-workers", type=_numbers(int), metavar="COUNTS",
                       help="run the tasks serially and on LocalClusters of these sizes "
                            "(e.g. 1,2); print wall times and speed-up")
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.steps < 1:
        parser.error(f"--seeds ({args.seeds}) and --steps ({args.steps}) must be at least 1")
    tasks = make_tasks(args.bounds, args.drops, args.mismatch, range(args.seeds))
    print(f"{len(tasks)} tasks of {args.steps} samples: K in {args.bounds}, p in {args.drops}, "
          f"m in {args.mismatch}, seeds 0..{args.seeds - 1}")
    if args.compare_workers:
        results, timings = compare_workers(args.fmu_dir, tasks, args.compare_workers, args.steps)
        print(format_timings(timings, len(tasks)))
    else:
        with connect(args.workers, args.scheduler) as client:
            results = run_study(client, args.fmu_dir, tasks, args.steps)
    print(format_summary(summarise(tasks, results)), end="")


if __name__ == "__main__":
    # Call the importable module's main: the functions sent to the workers must be
    # pickled as npc_fmu.montecarlo.run_task, which workers can import, not __main__'s.
    importlib.import_module(MODULE).main()
