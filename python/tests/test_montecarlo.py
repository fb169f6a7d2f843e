"""npc_fmu.montecarlo on the native sweep engine: against the fmpy master,
across worker counts and chunk sizes, on a real dask scheduler, with bad
arguments and failing trials, and what the default study must show."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from npc_fmu import _native

from npc_fmu.config import step_reference  # noqa: E402
from npc_fmu.loop import run_loop  # noqa: E402
from npc_fmu.montecarlo import (  # noqa: E402
    STEP_AT,
    Study,
    StudySpec,
    cell,
    connect,
    exact_costs,
    failures,
    format_summary,
    run_study,
    summarise,
    trial_config,
    with_exact,
)

SMALL = StudySpec(bounds=(0, 10, 40), drops=(0.0, 0.3), gains=(0.9, 1.0), seeds=3, steps=120)


@pytest.fixture(scope="module")
def small(fmu_dir):
    return Study.of(SMALL, fmu_dir)


def native(study: Study, threads: int = 1) -> dict:
    from npc_fmu.montecarlo import _local_study

    return _local_study(study.bundle, study.seeds, study.vary, study.error).run(threads=threads)


def same(a: dict, b: dict):
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_array_equal(np.asarray(a[name]), np.asarray(b[name]), err_msg=name)


def test_native_trials_match_the_fmpy_master(small, fmu_dir):
    results = native(small)
    assert small.trials == 3 * 2 * 2 * 3 * 2
    # One trial of every (gain, compensate) pair, at varied K and p.
    for i in (0, 17, 23, 30, 41, 58, 64, 71):
        config = trial_config(SMALL, results, i)
        loop = run_loop(config, SMALL.steps, step_reference(STEP_AT), fmu_dir=fmu_dir)
        sse = float(np.sum((loop["y"] - loop["r"]) ** 2))
        assert results["status"][i] == "ok"
        assert abs(results["sse"][i] - sse) <= 1e-12 * max(1.0, sse), i
        assert abs(results["max_abs"][i] - np.abs(loop["y"] - loop["r"]).max()) <= 1e-12, i
        assert results["comp.starved"][i] == loop["starved"].sum(), i
        for prefix, channel in (("fwd", "fwd"), ("bwd", "bwd")):
            assert results[f"{prefix}.dropped"][i] == loop[f"{channel}_dropped"][-1], i
    assert len(set(np.round(results["sse"], 9))) > 20, "the trials differ"


def test_seeds_are_derived_as_documented(small):
    def mix(x):
        mask = (1 << 64) - 1
        z = (x + 0x9E3779B97F4A7C15) & mask
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        return z ^ (z >> 31)

    def fnv1a(name):
        h = 0xCBF29CE484222325
        for byte in name.encode():
            h = ((h ^ byte) * 0x100000001B3) & ((1 << 64) - 1)
        return h

    results = native(small)
    for i in range(0, small.trials, 7):
        for component in ("plant", "fwd", "bwd"):
            seed = int(results["seed"][i]) & ((1 << 64) - 1)
            assert results[f"{component}.seed"][i] == mix(mix(seed) ^ fnv1a(component)) >> 33


def test_results_do_not_depend_on_threads_workers_or_chunks(small, tmp_path):
    one_thread = native(small, threads=1)
    same(native(small, threads=2), one_thread)
    with connect(workers=1) as client:
        by_one = run_study(client, small, tmp_path / "one", chunk=7, progress=False)
    with connect(workers=2) as client:
        by_two = run_study(client, small, tmp_path / "two", chunk=25, progress=False)
        # A rerun finds every chunk done and submits nothing.
        files = sorted((tmp_path / "two").glob("*.parquet"))
        stamps = [f.stat().st_mtime_ns for f in files]
        again = run_study(client, small, tmp_path / "two", chunk=25, progress=False)
        assert [f.stat().st_mtime_ns for f in files] == stamps
    model_b0 = SMALL.base().plant.B[0]
    for results in (by_one, by_two, again):
        # The saved chunks add the gain, the plant's B over the model's.
        gain = results.pop("gain")
        np.testing.assert_allclose(gain, np.asarray(one_thread["plant.B[0]"]) / model_b0, rtol=1e-12)
        assert set(np.round(gain, 12)) == set(SMALL.gains)
        assert results.keys() == one_thread.keys()
        for name in results:
            np.testing.assert_array_equal(results[name], np.asarray(one_thread[name]), err_msg=name)
    assert len(files) == 3


def test_a_rerun_finishes_an_interrupted_study(small, tmp_path):
    folder = tmp_path / "study"
    with connect(workers=1) as client:
        full = run_study(client, small, folder, chunk=20, progress=False)
        chunks = sorted(folder.glob("*.parquet"))
        chunks[1].unlink()  # as if the study had stopped before this chunk
        again = run_study(client, small, folder, chunk=20, progress=False)
    for name in full:
        np.testing.assert_array_equal(again[name], full[name], err_msg=name)
    with pytest.raises(ValueError, match="holds another study"):
        prepare = Study.of(replace(SMALL, seeds=4), None)
        with connect(workers=1) as client:
            run_study(client, prepare, folder, chunk=20, progress=False)


def test_a_real_scheduler_and_two_workers_on_localhost(small, tmp_path):
    bin_dir = Path(sys.executable).parent
    scheduler_file = tmp_path / "scheduler.json"
    started = []
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}

    def start(*args):
        process = subprocess.Popen([str(bin_dir / "dask"), *args], cwd=tmp_path, env=env,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   start_new_session=True)
        started.append(process)

    try:
        start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
              "--scheduler-file", str(scheduler_file))
        for _ in range(300):
            if scheduler_file.exists() and scheduler_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            start("worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard")
        with connect(scheduler=address) as client:
            client.wait_for_workers(2, timeout=60)
            results = run_study(client, small, tmp_path / "out", chunk=10, progress=False)
            workers = client.scheduler_info()["workers"]
        assert len(workers) == 2
        results.pop("gain")
        same(results, {k: np.asarray(v) for k, v in native(small).items()})
    finally:
        for process in started:
            os.killpg(process.pid, signal.SIGTERM)
        for process in started:
            process.wait(timeout=30)


def test_bad_arguments_are_refused_before_anything_runs(fmu_dir, small):
    with pytest.raises(ValueError, match=r"drops: \[1.5\] out of range"):
        Study.of(replace(SMALL, drops=(0.0, 1.5)), fmu_dir)
    with pytest.raises(ValueError, match="bounds: no values"):
        Study.of(replace(SMALL, bounds=()), fmu_dir)
    ssp, csv = small.bundle.write(Path(os.environ.get("TMPDIR", "/tmp")))
    cases = [
        (dict(vary=["fwd.dropProbability=0,1.5"]), r"--vary fwd.dropProbability=0,1.5: "
         r"fwd.dropProbability = 1.5 is outside its range \[0, 1\]"),
        (dict(vary=["fdw.seed=1"]), "names no component of the system"),
        (dict(vary=["fwd.delay=1"]), "component 'fwd' \\(NetworkDelay\\) has no parameter 'delay'"),
        (dict(vary=["fwd.seed=1,2"]), "is a seed: its values come from --seeds"),
        (dict(seeds="5..2"), "--seeds: 5..2 is empty"),
        (dict(vary=["comp.N="]), "no values"),
        (dict(error="plant.x"), "--error plant.x"),
    ]
    for arguments, message in cases:
        kwargs = dict(error="plant.y", seeds="0..1", vary=[], input=str(csv)) | arguments
        with pytest.raises(ValueError, match=message):
            _native.Study(str(ssp), **kwargs)
    ssp.unlink()
    csv.unlink()


def test_counts_beyond_their_limits_raise_value_errors_not_panics(small):
    ssp, csv = small.bundle.write(Path(os.environ.get("TMPDIR", "/tmp")))
    common = dict(error="plant.y", input=str(csv))
    full = f"{-2**63}..{2**63 - 1}"
    with pytest.raises(ValueError, match="more than 16777216 seeds per cell"):
        _native.Study(str(ssp), seeds=full, **common)
    study = _native.Study(str(ssp), seeds=f"0..{2**24 - 1}", vary=["comp.compensate=true,false"],
                                 **common)
    assert study.trials == 2**25
    with pytest.raises(ValueError, match="threads = 1000000: the threads are 1..=256"):
        study.run(count=1, threads=10**6)
    with pytest.raises(ValueError, match="a call returns at most 16777216 trials"):
        study.run(count=2**24 + 1)
    with pytest.raises(ValueError, match="beyond the study"):
        study.run(first=2**25, count=1)
    # The last trial of the full seed range runs: its seed is exact.
    last = _native.Study(str(ssp), seeds=f"{2**63 - 3}..{2**63 - 1}", **common)
    assert list(last.run(first=2, count=1)["seed"]) == [2**63 - 1]
    ssp.unlink()
    csv.unlink()


def test_a_failing_trial_is_reported_with_its_parameters_and_the_fmus_message(small):
    ssp, csv = small.bundle.write(Path(os.environ.get("TMPDIR", "/tmp")))
    study = _native.Study(str(ssp), error="plant.y", seeds="0..1", input=str(csv),
                                 vary=["fwd.delayMin=0,30"])
    results = {k: np.asarray(v) for k, v in study.run(threads=2).items()}
    ssp.unlink()
    csv.unlink()
    assert list(results["status"][:2]) == ["ok", "ok"]
    assert np.isnan(results["sse"][2:]).all() and (results["fwd.sent"][2:] == -1).all()
    message = results["status"][2]
    assert "fmi2ExitInitializationMode" in message and "delayMin" in message, message
    report = failures(results)
    assert len(report) == 2
    assert "trial 2 (seed 0;" in report[0] and "fwd.delayMin=30" in report[0], report[0]
    assert "delayMin" in report[0] and "delayMax" in report[0], report[0]


def test_the_study_shows_what_the_papers_claims_imply(fmu_dir):
    """Exact model: NPC below the baseline for every K >= 1 and flat up to
    N = 25 while the baseline grows; past N and with drops the baseline
    grows further and NPC falls back more often (its starved samples), its
    cost still within 1e-5 of the delay-free loop's: with delays uniform on
    0..K the newest packet is almost always younger than N (README)."""
    spec = replace(StudySpec(), gains=(1.0,), seeds=40)
    study = Study.of(spec, fmu_dir)
    results = {k: np.asarray(v) for k, v in native(study, threads=2).items()}
    assert (results["status"] == "ok").all()
    cells = summarise(spec, results)

    def mean(compensate, k, p):
        return cell(cells, gain=1.0, compensate=compensate, bound=k, drop=p).mean

    def starved(k, p):
        return cell(cells, gain=1.0, compensate=True, bound=k, drop=p).starved

    N = 25
    delay_free = mean(True, 0, 0.0)
    within = [k for k in spec.bounds if k <= N]
    for p in spec.drops:
        for k in spec.bounds:
            if k >= 1:
                assert mean(True, k, p) < mean(False, k, p), (k, p)
            assert abs(mean(True, k, p) - delay_free) < 1e-5 * delay_free, (k, p)
        for a, b in zip(within, within[1:]):
            assert mean(False, b, p) > mean(False, a, p), (a, b, p)
        assert mean(False, N, p) > 1.3 * mean(False, 0, p), p
        assert mean(False, 40, p) > mean(False, N, p), p
    for k in spec.bounds:
        assert mean(False, k, 0.3) > mean(False, k, 0.0), k
        assert starved(k, 0.3) > starved(k, 0.0) or k == 0 and starved(0, 0.0) == 0, k
    assert starved(40, 0.3) > starved(N, 0.3) > starved(N, 0.0) > starved(0, 0.0) == 0


def test_past_the_horizon_a_constant_delay_starves_npc(tmp_path, fmu_dir):
    """Where every control packet is older than N (a constant forward delay
    of N + 1), NPC's cost grows past the baseline's; at N it is the
    delay-free loop's (README, the study's last paragraph)."""
    spec = replace(StudySpec(), seeds=10)
    study = Study.of(spec, fmu_dir)
    ssp, csv = study.bundle.write(tmp_path)
    sweep = _native.Study(
        str(ssp), error=study.error, seeds="0..9", input=str(csv),
        vary=["comp.compensate=true,false",
              "fwd.delayMin,fwd.delayMax,bwd.delayMax=0:0:0,25:25:0,26:26:0"])
    results = {k: np.asarray(v) for k, v in sweep.run(threads=2).items()}
    assert (results["status"] == "ok").all()
    # Trials in order: compensate (true, false) x delay (0, 25, 26) x 10 seeds.
    mean = results["sse"].reshape(2, 3, 10).mean(axis=2)
    (npc_0, npc_n, npc_past), (base_0, base_n, base_past) = mean
    starved = results["comp.starved"].reshape(2, 3, 10)[0]
    assert npc_0 == base_0
    assert abs(npc_n - npc_0) < 1e-4 * npc_0
    assert base_n > 2 * npc_n and base_past > base_n
    assert (starved[2] == spec.steps).all(), "every sample starved"
    assert npc_past > 3 * base_past


def test_a_model_error_of_ten_percent_reverses_none_of_it(fmu_dir):
    """The README's reading of the default study's model-error cells: NPC
    stays below the baseline for every K >= 1 and grows by less than 0.1 %
    from K = 0 to K = 40 with 30 % drops, at both gains."""
    spec = replace(StudySpec(), bounds=(0, 1, 25, 40), drops=(0.0, 0.3), gains=(0.9, 1.1),
                   seeds=10)
    study = Study.of(spec, fmu_dir)
    results = {k: np.asarray(v) for k, v in native(study, threads=2).items()}
    assert (results["status"] == "ok").all()
    cells = summarise(spec, results)
    for m in spec.gains:
        def mean(compensate, k, p):
            return cell(cells, gain=m, compensate=compensate, bound=k, drop=p).mean

        for p in spec.drops:
            for k in spec.bounds[1:]:
                assert mean(True, k, p) < mean(False, k, p), (m, k, p)
        assert mean(True, 0, 0.0) <= mean(True, 40, 0.3) < 1.001 * mean(True, 0, 0.0), m


def test_the_exact_cost_lies_in_each_cells_interval(fmu_dir):
    """The study's exact E[sse] column against its own Monte Carlo means:
    within 3.9 standard errors in each of the cells the model takes (8
    here: a false alarm below 1e-3 by Bonferroni); the others name why."""
    spec = StudySpec(bounds=(0, 10, 40), drops=(0.0, 0.3), gains=(0.9, 1.0), seeds=300, steps=120)
    study = Study.of(spec, fmu_dir)
    results = {k: np.asarray(v) for k, v in native(study, threads=2).items()}
    costs = exact_costs(spec, fmu_dir)
    cells = with_exact(summarise(spec, results), costs)
    modelled = [c for c in cells if not np.isnan(c.exact)]
    assert len(modelled) == 8, costs
    for c in modelled:
        half_width = 3.9 * c.std / np.sqrt(c.trials - c.failed)
        assert abs(c.mean - c.exact) <= half_width, c
    reasons = [e for e in costs if isinstance(e, str)]
    # Lost measurements and backward delays beyond f make the measurement's
    # age a second chain: Example 1's model is then too large.
    named = ("the analysis would hold", "forward channel drops packets")
    assert reasons and all(any(n in r for n in named) for r in reasons), reasons
    assert "| exact E[sse] |" in format_summary(cells)


def test_the_bundle_is_the_same_bytes_on_every_run(fmu_dir, tmp_path):
    """Fixed zip times and sorted entries: neither the clock nor the FMU
    files' times change the digest a resumed study checks."""
    import shutil

    from npc_fmu.system import SystemBundle

    copies = tmp_path / "fmus"
    shutil.copytree(fmu_dir, copies)
    config = SMALL.base()
    first = SystemBundle.of(config, 50, step_reference(10), copies)
    time.sleep(2.1)  # the zip format's times count in 2 s steps
    for fmu in copies.iterdir():
        os.utime(fmu, (1e9, 1e9))
    again = SystemBundle.of(config, 50, step_reference(10), copies)
    assert first.digest == again.digest and first.ssp == again.ssp


def test_a_study_stopped_with_ctrl_c_resumes_in_a_new_process(fmu_dir, tmp_path):
    """SIGINT to the study's process group, as a terminal sends it: one line
    says what was saved and how to resume; the same command in a new process
    finishes, counting only the trials it ran, and the folder then reads
    with pandas as the uninterrupted study's results."""
    import pandas as pd

    env = dict(os.environ, NPC_FMU_DIR=str(fmu_dir))

    def study(folder, arguments, *extra, **options):
        return subprocess.Popen([sys.executable, "-m", "npc_fmu.montecarlo", "--out", str(folder),
                                 *arguments, *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, env=env, **options)

    # One worker: the run usually lasts seconds after its second chunk, so
    # the interrupt lands inside it. On a loaded machine the client may save
    # the chunks in one burst at the end and the run is over before the
    # interrupt: then a study four times as large is stopped instead.
    for seeds in (60, 240):
        arguments = ["--seeds", str(seeds), "--bounds", "0,5,10,25", "--chunk-size", "120",
                     "--no-exact", "--workers", "1"]
        trials, stopped = 96 * seeds, tmp_path / f"stopped{seeds}"
        chunks = trials // 120
        run = study(stopped, arguments, start_new_session=True)
        deadline = time.monotonic() + 120
        while len(list(stopped.glob("*.parquet"))) < 2 and run.poll() is None:
            assert time.monotonic() < deadline, "no chunk saved in 120 s"
            time.sleep(0.1)
        os.killpg(run.pid, signal.SIGINT)
        _, err = run.communicate(timeout=300)
        if not (run.returncode == 0 and len(list(stopped.glob("*.parquet"))) == chunks):
            break
    assert run.returncode == 130, err
    (line,) = err.strip().splitlines()
    saved = len(list(stopped.glob("*.parquet")))
    assert line.startswith(f"interrupted: {saved} of {chunks} chunks saved in {stopped}"), line
    assert line.endswith("the same command resumes: python -m npc_fmu.montecarlo --out "
                         f"{stopped} {' '.join(arguments)}"), line
    assert 0 < saved < chunks

    resumed = study(stopped, arguments)
    out, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    ran = trials - saved * 120
    assert f"\n{ran} trials in " in out and f"{saved * 120} saved before" in out, out

    whole, plot = tmp_path / "whole", tmp_path / "study.png"
    complete = study(whole, arguments, "--plot", str(plot))
    _, err = complete.communicate(timeout=300)
    assert complete.returncode == 0, err
    assert plot.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    frames = [pd.read_parquet(folder).sort_values("trial").reset_index(drop=True)
              for folder in (stopped, whole)]
    pd.testing.assert_frame_equal(*frames)
    assert len(frames[0]) == trials and sorted(frames[0]["gain"].unique()) == [0.9, 1.0, 1.1]
