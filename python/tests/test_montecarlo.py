"""npc_fmu.montecarlo: a handful of tasks on a one-worker LocalCluster against
the numpy reference loop."""

import numpy as np
import pytest

from npc_fmu.config import example1, step_reference
from npc_fmu.montecarlo import (
    FmuBundle,
    Task,
    TaskResult,
    connect,
    make_tasks,
    run_study,
    summarise,
    task_config,
)
from npc_fmu.reference import simulate_loop

STEPS = 120
# delays within and beyond N = 25, drops, exact and wrong models
TASKS = [Task(10, 0.0, 1.0, 0), Task(25, 0.2, 1.1, 1), Task(40, 0.3, 1.0, 2), Task(5, 0.1, 0.9, 3)]


def test_study_on_a_local_cluster_matches_the_reference_loop(fmu_dir):
    with connect(workers=1) as local:
        assert len(local.scheduler_info()["workers"]) == 1
        # the same cluster reached by its address, as --scheduler does
        with connect(scheduler=local.scheduler.address) as client:
            results = run_study(client, fmu_dir, TASKS, STEPS)
    for task, result in zip(TASKS, results, strict=True):
        expected = simulate_loop(task_config(task), STEPS, step_reference(50))
        cost = float(np.sum((expected["r"] - expected["y"]) ** 2))
        assert result.cost == pytest.approx(cost, rel=1e-9), task
        assert result.starved == expected["starved"].sum(), task
    assert len({round(result.cost, 6) for result in results}) > 1  # the tasks differ


def test_task_config():
    base = example1("random")
    config = task_config(Task(delay_bound=7, drop_probability=0.25, mismatch=1.2, seed=5))
    for channel, seed in ((config.forward, 10), (config.backward, 11)):
        assert (channel.delay_min, channel.delay_max) == (0, 7)
        assert (channel.drop_probability, channel.seed) == (0.25, seed)
    assert config.generator == base.generator and config.compensator == base.compensator
    assert config.plant.A == (1.0, 1.2 * -1.088, 1.2 * 0.2369)
    assert config.plant.B == (1.2 * 0.009201, 1.2 * 0.005709)
    assert task_config(Task(7, 0.25, 1.0, 5)).plant == base.plant


def test_make_tasks_and_summarise():
    tasks = make_tasks(bounds=(0, 5), drops=(0.0,), mismatches=(1.0,), seeds=(0, 1))
    assert tasks == [Task(0, 0.0, 1.0, 0), Task(0, 0.0, 1.0, 1),
                     Task(5, 0.0, 1.0, 0), Task(5, 0.0, 1.0, 1)]
    results = [TaskResult(1.0, 0), TaskResult(3.0, 2), TaskResult(5.0, 1), TaskResult(5.0, 1)]
    first, second = summarise(tasks, results)
    assert (first.delay_bound, first.tasks, first.starved) == (0, 2, 1.0)
    assert (first.mean, first.std, first.min, first.max) == (2.0, 1.0, 1.0, 3.0)
    assert (second.delay_bound, second.mean, second.std, second.starved) == (5, 5.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="4 tasks but 3 results"):
        summarise(tasks, results[:3])


def test_fmu_bundle(fmu_dir, tmp_path):
    bundle = FmuBundle.read(fmu_dir)
    local = bundle.local_dir()
    assert local == bundle.local_dir()  # written once per process
    for name, data in bundle.files.items():
        assert (local / f"{name}.fmu").read_bytes() == data
        assert data == (fmu_dir / f"{name}.fmu").read_bytes()
    with pytest.raises(FileNotFoundError, match="NpcGenerator.fmu"):
        FmuBundle.read(tmp_path)
