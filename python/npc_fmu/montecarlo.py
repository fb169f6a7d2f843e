"""Monte-Carlo study of networked predictive control on the harness's sweep
engine (the native extension npc_fmu._native), through Dask.

The question: how does the tracking cost of Example 1's loop grow with the
delay bound (within and beyond the horizon N = 25), with packet loss and with
model error, and what does the compensation buy over plain networked control?
Each trial runs Example 1 (the DC motor, N = f = 25, preview 26, 200 samples,
unit step at sample 50) with plant noise, delays uniform on 0..K in both
channels, both channels losing packets with probability p, the plant's gain
(its B coefficients) m times the generator's model, and the compensator on
(NPC) or off (the newest packet's first control whatever its age: plain
networked control). Its cost is sse = Σ_t (y(t) - r(t))^2. Every trial's
seed gives the plant and both channels their own seeds (harness sweep's
derivation, docs/sweep.md), so cells differing in one parameter see the same
noise and delays: their differences are paired.

Command line (a LocalCluster of processes by default, or any scheduler):

    python -m npc_fmu.montecarlo --out out/study                # the default study
    python -m npc_fmu.montecarlo --out out/study --scheduler tcp://host:8786
    python -m npc_fmu.montecarlo --out out/small --seeds 20 --bounds 0,25,40

The results are checkpointed in the --out folder, one Parquet file per chunk
of trials; a rerun with the same arguments skips the chunks that are there.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .config import LoopConfig, example1, step_reference
from .invocations import record_invocation
from .system import SystemBundle

STEPS = 200
STEP_AT = 50
CHUNK = 1000
OK = "ok"
MANIFEST = "_study.json"


@dataclass(frozen=True)
class StudySpec:
    """The grid: delay bounds K (both channels uniform on 0..K), drop
    probabilities p (both channels), plant gains m (model error: the plant's
    B is m times the generator's), the compensator on and off, `seeds`
    trials per cell, plant noise of standard deviation `noise_std`."""

    bounds: tuple[int, ...] = (0, 1, 2, 5, 10, 15, 20, 25, 30, 35, 40)
    drops: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3)
    gains: tuple[float, ...] = (0.9, 1.0, 1.1)
    compensate: tuple[bool, ...] = (True, False)
    seeds: int = 400
    noise_std: float = 0.02
    steps: int = STEPS

    def validate(self) -> None:
        """ValueError naming the first bad field."""
        checks = [
            ("bounds", self.bounds, lambda k: isinstance(k, int) and k >= 0),
            ("drops", self.drops, lambda p: 0.0 <= p <= 1.0),
            ("gains", self.gains, lambda m: m > 0.0),
            ("compensate", self.compensate, lambda c: isinstance(c, bool)),
        ]
        for name, values, ok in checks:
            if not values:
                raise ValueError(f"{name}: no values")
            bad = [v for v in values if not ok(v)]
            if bad:
                raise ValueError(f"{name}: {bad} out of range")
        if self.seeds < 1 or self.steps < 2 or self.noise_std < 0:
            raise ValueError(f"seeds ({self.seeds}) >= 1, steps ({self.steps}) >= 2 and "
                             f"noise_std ({self.noise_std}) >= 0 are required")

    def base(self) -> LoopConfig:
        """Example 1 with the study's plant noise."""
        return example1("random").with_(plant_noise_std=self.noise_std)

    def vary(self) -> list[str]:
        """The grid as `harness sweep --vary` arguments, outermost first."""
        b0, b1 = self.base().plant.B
        gains = ",".join(f"{m * b0!r}:{m * b1!r}" for m in self.gains)
        return [
            f"plant.B[0],plant.B[1]={gains}",
            "comp.compensate=" + ",".join(str(c).lower() for c in self.compensate),
            "fwd.delayMax,bwd.delayMax=" + ",".join(map(str, self.bounds)),
            "fwd.dropProbability,bwd.dropProbability=" + ",".join(map(repr, self.drops)),
        ]

    def error(self) -> str:
        """e = y(t) - r(t): the generator's input gen.r is r(t + preview)."""
        return f"plant.y:gen.r@{self.base().generator.preview}"

    def cell_config(self, values: dict) -> LoopConfig:
        """The loop of one grid cell (`values` as `cell_values` gives them)."""
        b0, b1 = self.base().plant.B
        m, k, p = values["gain"], values["bound"], values["drop"]
        return self.base().with_(
            plant_B=(m * b0, m * b1), compensator_compensate=values["compensate"],
            forward_delay_max=k, backward_delay_max=k,
            forward_drop_probability=p, backward_drop_probability=p, model="keep")

    def cell_values(self) -> list[dict]:
        """Per grid cell (in trial order), its gain, compensate, K and p."""
        return [dict(gain=m, compensate=c, bound=k, drop=p)
                for m in self.gains for c in self.compensate for k in self.bounds for p in self.drops]


# ------------------------------------------------------------------ the engine on a worker

_STUDIES: dict[tuple, object] = {}  # (digest, arguments) -> _native.Study in this process
_FILES: dict[str, tuple[Path, Path]] = {}  # digest -> the bundle's files in this process


def _local_study(bundle: SystemBundle, seeds: str, vary: tuple[str, ...], error: str):
    """The study of `bundle` in this process: its files written and the
    system opened once per process."""
    from . import _native

    key = (bundle.digest, seeds, vary, error)
    if key not in _STUDIES:
        if bundle.digest not in _FILES:
            folder = Path(tempfile.mkdtemp(prefix="npc-study-"))
            _FILES[bundle.digest] = bundle.write(folder)
        ssp, csv = _FILES[bundle.digest]
        _STUDIES[key] = _native.Study(str(ssp), error=error, seeds=seeds,
                                             vary=list(vary), input=str(csv))
    return _STUDIES[key]


def run_chunk(bundle: SystemBundle, seeds: str, vary: tuple[str, ...], error: str,
              first: int, count: int) -> dict:
    """Trials first..first+count-1 (the unit of work sent to a worker)."""
    return _local_study(bundle, seeds, vary, error).run(first, count, threads=1)


# ------------------------------------------------------------------ the study


@dataclass
class Study:
    """A study ready to submit: the spec, the system as bytes, the sweep's
    arguments, checked by opening it here."""

    spec: StudySpec
    bundle: SystemBundle
    seeds: str
    vary: tuple[str, ...]
    error: str
    trials: int = field(init=False)
    columns: list = field(init=False)

    def __post_init__(self):
        study = _local_study(self.bundle, self.seeds, self.vary, self.error)
        self.trials = study.trials
        self.columns = study.columns

    @classmethod
    def of(cls, spec: StudySpec, fmu_dir: str | Path | None = None) -> Study:
        """Checks the spec and opens its system (ValueError or
        FileNotFoundError before anything runs)."""
        spec.validate()
        bundle = SystemBundle.of(spec.base(), spec.steps, step_reference(STEP_AT), fmu_dir)
        return cls(spec, bundle, f"0..{spec.seeds - 1}", tuple(spec.vary()), spec.error())

    def chunks(self, size: int) -> list[tuple[int, int]]:
        if size < 1:
            raise ValueError(f"chunk size {size}: at least 1")
        return [(first, min(size, self.trials - first)) for first in range(0, self.trials, size)]

    def manifest(self, chunk: int) -> dict:
        return {"spec": asdict(self.spec), "system": self.bundle.digest, "seeds": self.seeds,
                "vary": list(self.vary), "error": self.error, "trials": self.trials, "chunk": chunk}


def _chunk_path(folder: Path, first: int, count: int) -> Path:
    return folder / f"trials-{first:010d}-{first + count - 1:010d}.parquet"


def _write_parquet(path: Path, columns: dict) -> None:
    """Columns to `path`, through a new temporary file renamed when complete."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: pa.array(values) for name, values in columns.items()})
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(handle)
    try:
        pq.write_table(table, temporary)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def prepare_folder(study: Study, folder: str | Path, chunk: int) -> Path:
    """The checkpoint folder, created or checked to hold this study."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    # "_study.json": pyarrow and pandas skip names starting with "_" or
    # ".", so `pandas.read_parquet(folder)` reads the chunks alone.
    manifest = folder / MANIFEST
    wanted = json.loads(json.dumps(study.manifest(chunk)))  # tuples as JSON gives them back
    if manifest.exists():
        found = json.loads(manifest.read_text())
        if found != wanted:
            differing = sorted(k for k in wanted if found.get(k) != wanted[k])
            raise ValueError(f"{folder} holds another study (its {', '.join(differing)} "
                             "differ): give another --out, or the same arguments")
    else:
        manifest.write_text(json.dumps(wanted, indent=1) + "\n")
    return folder


@contextmanager
def _quiet_on_interrupt() -> Iterator:
    """On Ctrl-C, the cluster's shutdown logs nothing: the caller says in
    one line what was saved."""
    try:
        yield
    except KeyboardInterrupt:
        for name in ("distributed", "tornado", "asyncio"):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        raise


@contextmanager
def connect(workers: int = 2, scheduler: str | None = None) -> Iterator:
    """A dask Client: of the scheduler at `scheduler` (e.g. tcp://host:8786) if
    given, else of a LocalCluster of `workers` single-threaded processes."""
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            yield client
        return
    if workers < 1:
        raise ValueError(f"workers = {workers}: a LocalCluster needs at least 1 worker")
    # The worker processes start with Ctrl-C ignored (a disposition they
    # inherit): the terminal sends SIGINT to them too, and only this
    # process, which saves the chunks, should answer it.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, previous)
    with cluster, Client(cluster) as client:
        yield client


def pending(study: Study, folder: str | Path, chunk: int = CHUNK) -> list[tuple[int, int]]:
    """The chunks `(first, count)` of `study` not yet saved in `folder`."""
    return [(f, n) for f, n in study.chunks(chunk) if not _chunk_path(Path(folder), f, n).exists()]


def run_study(client, study: Study, folder: str | Path, chunk: int = CHUNK,
              progress: bool = True) -> dict:
    """Every chunk not yet in `folder` on the client's workers, each written
    to `folder` as it finishes (with the derived column `gain`, the plant's
    B over the model's); then all the results, in trial order."""
    folder = prepare_folder(study, folder, chunk)
    todo = pending(study, folder, chunk)
    bar = None
    if progress:
        # A bar on a terminal, a widget in a notebook, nothing in a log.
        from tqdm.auto import tqdm

        shown = sys.stderr.isatty() or "ipykernel" in sys.modules
        bar = tqdm(total=study.trials, unit="trial", initial=study.trials - sum(n for _, n in todo),
                   disable=not shown)
    if todo:
        from dask.distributed import as_completed

        bundle = client.scatter(study.bundle, broadcast=True, hash=False)
        futures = {}
        for first, count in todo:
            future = client.submit(run_chunk, bundle, study.seeds, study.vary, study.error,
                                   first, count, pure=False)
            futures[future] = (first, count)
        model_b0 = study.spec.base().plant.B[0]
        for future in as_completed(futures):
            first, count = futures[future]
            columns = future.result()
            columns["gain"] = np.round(np.asarray(columns["plant.B[0]"]) / model_b0, 12)
            _write_parquet(_chunk_path(folder, first, count), columns)
            if bar is not None:
                bar.update(count)
    if bar is not None:
        bar.close()
    return load_results(study, folder, chunk)


def load_results(study: Study, folder: str | Path, chunk: int = CHUNK) -> dict:
    """The checkpointed results of `study` in `folder`: column -> array, in trial order."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    paths = [_chunk_path(Path(folder), f, n) for f, n in study.chunks(chunk)]
    missing = [p.name for p in paths if not p.exists()]
    if missing:
        raise FileNotFoundError(f"{folder}: {len(missing)} chunk(s) not done, e.g. {missing[0]}")
    table = pa.concat_tables([pq.read_table(p) for p in paths])
    return {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}


# ------------------------------------------------------------------ what the results say


def trial_config(spec: StudySpec, results: dict, i: int) -> LoopConfig:
    """The loop of trial `i` as a LoopConfig (for the fmpy master), from the
    parameter values its row names."""
    value = lambda name: results[name][i].item()  # noqa: E731
    return spec.base().with_(
        plant_B=(value("plant.B[0]"), value("plant.B[1]")),
        plant_seed=value("plant.seed"),
        compensator_compensate=bool(value("comp.compensate")),
        forward_delay_max=value("fwd.delayMax"), backward_delay_max=value("bwd.delayMax"),
        forward_drop_probability=value("fwd.dropProbability"),
        backward_drop_probability=value("bwd.dropProbability"),
        forward_seed=value("fwd.seed"), backward_seed=value("bwd.seed"), model="keep",
    )



def failures(results: dict, limit: int = 10) -> list[str]:
    """The failed trials: their parameters and the FMU's message."""
    failed = np.flatnonzero(results["status"] != OK)
    skip = {"trial", "seed", "sse", "iae", "max_abs", "status"}
    names = [n for n in results if n not in skip and "." in n and not n.endswith(
        ("starved", "sent", "delivered", "dropped", "superseded"))]
    lines = []
    for i in failed[:limit]:
        values = ", ".join(f"{n}={results[n][i]}" for n in names)
        lines.append(f"trial {results['trial'][i]} (seed {results['seed'][i]}; {values}): "
                     f"{results['status'][i]}")
    if failed.size > limit:
        lines.append(f"... and {failed.size - limit} more")
    return lines


@dataclass(frozen=True)
class Cell:
    """Statistics of sse over one cell's trials that ran to the end
    (quantiles linear between order statistics, std of the population)."""

    gain: float
    compensate: bool
    bound: int
    drop: float
    trials: int
    failed: int
    mean: float
    std: float
    q05: float
    q50: float
    q95: float
    starved: float  # mean starved samples per trial
    exact: float = np.nan  # the exact E[sse] (npc_fmu.exact), NaN where not modelled


def summarise(spec: StudySpec, results: dict) -> list[Cell]:
    """One Cell per grid cell, in trial order."""
    cells = []
    seeds = spec.seeds
    for c, values in enumerate(spec.cell_values()):
        rows = slice(c * seeds, (c + 1) * seeds)
        ok = results["status"][rows] == OK
        sse = results["sse"][rows][ok]
        q05, q50, q95 = np.quantile(sse, [0.05, 0.5, 0.95]) if sse.size else (np.nan,) * 3
        starved = results["comp.starved"][rows][ok]
        cells.append(Cell(**values, trials=seeds, failed=int((~ok).sum()),
                          mean=float(sse.mean()) if sse.size else np.nan,
                          std=float(sse.std()) if sse.size else np.nan,
                          q05=float(q05), q50=float(q50), q95=float(q95),
                          starved=float(starved.mean()) if starved.size else np.nan))
    return cells


def exact_costs(spec: StudySpec, fmu_dir: str | Path | None = None) -> list[float | str]:
    """Per grid cell (in trial order), the exact E[sse] of its loop
    (`npc_fmu.exact.moments`, no Monte Carlo), or the reason the analysis
    refuses it (for Example 1, lost measurements or backward delays above
    f: a model too large to hold)."""
    from .exact import moments

    reference = step_reference(STEP_AT)
    costs: list[float | str] = []
    for values in spec.cell_values():
        try:
            found = moments(spec.cell_config(values), spec.steps, reference, fmu_dir,
                            error=spec.error())
            costs.append(float(found["expected_sse"]))
        except ValueError as e:
            costs.append(str(e))
    return costs


def with_exact(cells: Sequence[Cell], costs: Sequence[float | str]) -> list[Cell]:
    """The cells with their exact E[sse] (NaN where `costs` gives a reason)."""
    return [replace(c, exact=e if isinstance(e, float) else np.nan) for c, e in zip(cells, costs)]


def format_summary(cells: Sequence[Cell]) -> str:
    """A Markdown table of the cells; `exact E[sse]` is "-" where the exact
    model does not apply (or was not computed)."""
    lines = ["| gain m | NPC | K | p | trials | failed | mean sse | exact E[sse] | std | q05 | q50 "
             "| q95 | starved |",
             "|---:|:---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for c in cells:
        exact = "-" if np.isnan(c.exact) else f"{c.exact:.6f}"
        lines.append(f"| {c.gain:g} | {'on' if c.compensate else 'off'} | {c.bound} | {c.drop:g} "
                     f"| {c.trials} | {c.failed} | {c.mean:.6f} | {exact} | {c.std:.4f} "
                     f"| {c.q05:.4f} | {c.q50:.4f} | {c.q95:.4f} | {c.starved:.2f} |")
    return "\n".join(lines) + "\n"


def cell(cells: Sequence[Cell], **values) -> Cell:
    """The cell with these values."""
    (found,) = [c for c in cells if all(getattr(c, k) == v for k, v in values.items())]
    return found


def figure(spec: StudySpec, cells: Sequence[Cell], path: str | Path, N: int = 25):
    """Median sse with its 5-95 % band against K, NPC and the baseline, one
    panel per (gain, drop)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, columns = len(spec.gains), len(spec.drops)
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.6 * rows), sharex=True,
                             sharey="row", squeeze=False)
    for i, m in enumerate(spec.gains):
        for j, p in enumerate(spec.drops):
            ax = axes[i][j]
            for compensate, color, label in ((True, "C0", "NPC"), (False, "C3", "baseline")):
                if compensate not in spec.compensate:
                    continue
                line = [cell(cells, gain=m, compensate=compensate, bound=k, drop=p) for k in spec.bounds]
                ax.fill_between(spec.bounds, [c.q05 for c in line], [c.q95 for c in line],
                                color=color, alpha=0.2, linewidth=0)
                ax.plot(spec.bounds, [c.q50 for c in line], color=color, label=label)
            ax.axvline(N, color="grey", linestyle=":", linewidth=1)
            ax.set_title(f"gain {m:g}×, drops {p:g}", fontsize=9)
            if i == rows - 1:
                ax.set_xlabel("delay bound K [samples]")
            if j == 0:
                ax.set_ylabel("sse")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"Example 1, noise σ = {spec.noise_std:g}: median sse and 5-95 % band "
                 f"over {spec.seeds} seeds (dotted: N = {N})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------ command line


def _numbers(kind):
    return lambda text: tuple(kind(item) for item in text.split(",") if item)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m npc_fmu.montecarlo",
                                     description=__doc__.split("\n\n")[0])
    default = StudySpec()
    parser.add_argument("--out", type=Path, required=True,
                        help="folder for the checkpointed results (Parquet per chunk)")
    parser.add_argument("--fmu-dir", type=Path, default=None,
                        help="folder of the FMUs (default: $NPC_FMU_DIR, else those of the installed wheel, else <repo>/out/fmus)")
    parser.add_argument("--bounds", type=_numbers(int), default=default.bounds)
    parser.add_argument("--drops", type=_numbers(float), default=default.drops)
    parser.add_argument("--gains", type=_numbers(float), default=default.gains,
                        help="plant gain / model gain (model error)")
    parser.add_argument("--seeds", type=int, default=default.seeds, help="trials per cell")
    parser.add_argument("--noise", type=float, default=default.noise_std)
    parser.add_argument("--chunk-size", type=int, default=CHUNK, help="trials per task")
    parser.add_argument("--plot", type=Path, help="PNG of the study")
    parser.add_argument("--no-exact", action="store_true",
                        help="leave out the exact E[sse] column (npc_fmu.exact, about 0.6 s a cell)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    where.add_argument("--scheduler", help="address of a running dask scheduler, tcp://host:port")
    args = parser.parse_args(argv)
    record_invocation("python -m npc_fmu.montecarlo", argv)
    spec = replace(default, bounds=args.bounds, drops=args.drops, gains=args.gains,
                   seeds=args.seeds, noise_std=args.noise)
    try:
        study = Study.of(spec, args.fmu_dir)
        study.chunks(args.chunk_size)
        prepare_folder(study, args.out, args.chunk_size)
    except (ValueError, FileNotFoundError) as e:
        parser.error(str(e))
    print(f"{study.trials} trials of {spec.steps} samples in chunks of {args.chunk_size}")
    todo = pending(study, args.out, args.chunk_size)
    started = time.perf_counter()
    try:
        with connect(args.workers, args.scheduler) as client, _quiet_on_interrupt():
            results = run_study(client, study, args.out, args.chunk_size)
    except KeyboardInterrupt:
        chunks = study.chunks(args.chunk_size)
        saved = len(chunks) - len(pending(study, args.out, args.chunk_size))
        command = " ".join(["python -m npc_fmu.montecarlo", *(argv if argv is not None
                                                               else sys.argv[1:])])
        print(f"interrupted: {saved} of {len(chunks)} chunks saved in {args.out}; the same "
              f"command resumes: {command}", file=sys.stderr)
        return 130
    wall = time.perf_counter() - started
    ran = sum(n for _, n in todo)
    cells = summarise(spec, results)
    if not args.no_exact:
        started = time.perf_counter()
        cells = with_exact(cells, exact_costs(spec, args.fmu_dir))
        print(f"exact E[sse] of {sum(not np.isnan(c.exact) for c in cells)} cells in "
              f"{time.perf_counter() - started:.1f} s")
    print(format_summary(cells), end="")
    skipped = f", {study.trials - ran} saved before" if ran < study.trials else ""
    print(f"{ran} trials in {wall:.1f} s ({ran / wall:.0f} trials/s){skipped}")
    if args.plot:
        figure(spec, cells, args.plot)
    failed = failures(results)
    if failed:
        print("failed trials:\n" + "\n".join(failed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    # Call the importable module's main: the functions sent to the workers must be
    # pickled as npc_fmu.montecarlo.run_chunk, which workers can import.
    import importlib

    sys.exit(importlib.import_module("npc_fmu.montecarlo").main())
