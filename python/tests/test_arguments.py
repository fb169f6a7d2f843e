"""Arguments a hostile or careless caller passes to the Python API: each is
refused at once with an error naming it and its rule, never a hang, an
exception from deep inside numpy, or a temporary folder left behind."""

import tempfile
from pathlib import Path

import pytest

from npc_fmu.config import MAX_SAMPLES, example1, step_reference
from npc_fmu.loop import run_loop
from npc_fmu.reference import simulate_loop


@pytest.mark.parametrize("steps, error, message", [
    # It looped over 10^12 samples to warn of a constant reference.
    (10**12, ValueError, r"steps = 1000000000000 is outside 1..10000000"),
    # A bool is an int to Python: it ran one sample.
    (True, TypeError, r"steps is a number of samples, an integer, not True"),
    (2.5, TypeError, r"steps is a number of samples, an integer, not 2.5"),
    (0, ValueError, r"steps = 0 is outside 1..10000000"),
])
def test_sample_counts_are_checked_before_any_work(fmu_dir, steps, error, message):
    with pytest.raises(error, match=f"run_loop: {message}"):
        run_loop(example1(), steps, fmu_dir=fmu_dir)
    with pytest.raises(error, match=f"simulate_loop: {message}"):
        simulate_loop(example1(), steps)


def test_steps_per_sample_multiply_the_work(fmu_dir):
    with pytest.raises(ValueError, match=r"steps = 1000000 times 100 steps per sample is outside"):
        run_loop(example1(), 10**6, fmu_dir=fmu_dir, steps_per_sample=100)
    with pytest.raises(TypeError, match="steps_per_sample is a number of samples, an integer"):
        run_loop(example1(), 10, fmu_dir=fmu_dir, steps_per_sample=False)
    assert MAX_SAMPLES == 10_000_000


def test_an_fmu_that_fails_to_extract_leaves_no_folder(fmu_dir, tmp_path, monkeypatch):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    broken = tmp_path / "Broken.fmu"
    broken.write_bytes(b"PK\x03\x04 not a zip archive after all")
    with pytest.raises(Exception, match="zip"):
        run_loop(example1(), 5, step_reference(1), fmu_dir=fmu_dir, plant_fmu=broken)
    assert list(scratch.iterdir()) == []
    # The extraction of the other FMUs before it was removed too; a run that
    # works leaves nothing either.
    run_loop(example1(), 5, step_reference(1), fmu_dir=fmu_dir)
    assert list(scratch.iterdir()) == []
    assert Path(tempfile.gettempdir()) == scratch
