"""npc_fmu.exact.moments against Monte Carlo through the FMUs (the native
sweep of the same system) and against the deterministic case."""

import numpy as np
import pytest

from npc_fmu import example1, step_reference
from npc_fmu.system import SystemBundle

npc_fmu_native = pytest.importorskip(
    "npc_fmu_native", reason="the native extension: maturin develop -m python/native/Cargo.toml")
from npc_fmu.exact import moments  # noqa: E402

STEPS = 120


def small(**changes):
    """Example 1 cut to N = f = 6, delays 0..6 both ways, preview d + N."""
    cut = dict(generator_N=6, compensator_N=6, generator_feedback_delay=6, generator_preview=7,
               forward_delay_max=6, backward_delay_max=6)
    return example1("random", **(cut | changes))


def test_an_exact_model_has_no_spread_and_the_delay_free_response(fmu_dir):
    m = moments(small(), STEPS, step_reference(20), fmu_dir=fmu_dir)
    free = moments(example1("delay-free"), STEPS, step_reference(20), fmu_dir=fmu_dir)
    assert np.all(m["y_std"] < 1e-6)
    np.testing.assert_allclose(m["y_mean"], free["y_mean"], atol=1e-9)
    assert m["y_mean"][-1] == pytest.approx(1.0, abs=0.05)
    assert m["mss_radius"] < 1.0 and m["stationary_variance_y"] is None


def test_the_expected_cost_lies_in_the_interval_of_a_sweep(fmu_dir, tmp_path):
    config = small(plant_noise_std=0.02, plant_B=(0.009201 * 1.1, 0.005709), model="keep")
    reference = step_reference(20)
    m = moments(config, STEPS, reference, fmu_dir=fmu_dir, error="plant.y:gen.r@7")
    ssp, csv = SystemBundle.of(config, STEPS, reference, fmu_dir).write(tmp_path)
    study = npc_fmu_native.Study(str(ssp), error="plant.y:gen.r@7", seeds="0..599", input=str(csv),
                                 stop_time=(STEPS - 1) * config.Ts)
    sse = study.run(threads=2)["sse"]
    half_width = 3.29 * sse.std(ddof=1) / np.sqrt(len(sse))
    assert abs(sse.mean() - m["expected_sse"]) <= half_width, (sse.mean(), half_width, m["expected_sse"])
    assert half_width < 0.02 * sse.mean()
    assert m["stationary_variance_y"] > 0
    assert len(m["y_mean"]) == STEPS and np.all(np.diff(m["time"]) == config.Ts)


def test_measurements_beyond_f_with_an_exact_model_keep_the_delay_free_response(fmu_dir):
    # Delays 0..8 against f = 6, 10 % lost: the predictor fills what is missing exactly.
    m = moments(small(backward_delay_max=8, backward_drop_probability=0.1), STEPS,
                step_reference(20), fmu_dir=fmu_dir)
    free = moments(example1("delay-free"), STEPS, step_reference(20), fmu_dir=fmu_dir)
    assert np.all(m["y_std"] < 1e-6)
    np.testing.assert_allclose(m["y_mean"], free["y_mean"], atol=1e-9)
    assert m["states"] > 100


def test_what_the_model_cannot_represent_is_named(fmu_dir):
    with pytest.raises(ValueError, match="fallback 1 is not modelled"):
        moments(small(compensator_fallback=1), 20, fmu_dir=fmu_dir)
    with pytest.raises(TypeError, match="config must be a LoopConfig"):
        moments(None, 20)
