"""npc_fmu.exact.moments against Monte Carlo through the FMUs (the native
sweep of the same system) and against the deterministic case."""

import numpy as np
import pytest

from npc_fmu import example1, step_reference
from npc_fmu.system import SystemBundle

from npc_fmu import _native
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
    study = _native.Study(str(ssp), error="plant.y:gen.r@7", seeds="0..599", input=str(csv),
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


def test_constant_delays_is_the_nominal_loop_where_the_design_holds_and_rows_are_forward(fmu_dir):
    """Eq. (29) at the design's own delays (k <= N, f = feedbackDelay, the
    model exact) has the nominal loop's poles, the roots of C A + D B (numpy);
    a grid's rows are its forward delays, each cell the single point's value."""
    from npc_fmu.exact import constant_delays
    from npc_fmu.figures import nominal_poles

    config = small()
    g = config.generator
    nominal = np.abs(nominal_poles(config.plant, g.C, g.D)).max()
    at_design = constant_delays(config, [0, 3, 6], [6], fmu_dir=fmu_dir)
    assert at_design.shape == (3, 1)
    np.testing.assert_allclose(at_design[:, 0], nominal, rtol=1e-9)
    grid = constant_delays(config, [0, 30], [0, 40], fmu_dir=fmu_dir)
    assert grid.shape == (2, 2)
    for i, k in enumerate([0, 30]):
        for j, f in enumerate([0, 40]):
            assert grid[i, j] == constant_delays(config, [k], [f], fmu_dir=fmu_dir)[0, 0]
    assert grid[1, 0] != grid[0, 1]


def test_constant_delays_agrees_with_the_loop_through_the_fmus(fmu_dir):
    """Example 2 with N = 6: eq. (29) is stable at (k, f) = (2, 1), unstable at
    (3, 2) (docs/stability.md's table); through the FMUs with those constant
    delays and the generator designed for f, the output released from
    y(0) = 0.1 decays, resp. grows."""
    from npc_fmu import example2, run_loop
    from npc_fmu.exact import constant_delays

    base = example2("a")
    base = base.with_(generator_N=6, compensator_N=6, generator_preview=base.generator.delay + 6)
    for (k, f), stable in (((2, 1), True), ((3, 2), False)):
        (modulus,), = constant_delays(base, [k], [f], fmu_dir=fmu_dir)
        assert (modulus < 1) == stable, (k, f, modulus)
        loop = base.with_(generator_feedback_delay=f, forward_delay_min=k, forward_delay_max=k,
                          backward_delay_min=f, backward_delay_max=f)
        # The delay-free loop's dominant pair is 0.9944: 1,200 samples to decay by 1e-3.
        y = np.abs(run_loop(loop, 1200, fmu_dir=fmu_dir)["y"])
        growth = y[-100:].max() / y[:100].max()
        assert (growth < 1e-2) == stable and (stable or growth > 1e6), (k, f, growth)


@pytest.mark.parametrize("forward, backward, rule", [
    ([], [0], "forward holds no delay"),
    ([0], [-1], "backward delay -1 is not a number of samples"),
    ([True], [0], "forward delay True is not a number of samples"),
    ([0], [100_000], "--bwd"),
])
def test_constant_delays_refuses_a_bad_grid_naming_it(fmu_dir, forward, backward, rule):
    from npc_fmu.exact import constant_delays

    with pytest.raises(ValueError, match=rule):
        constant_delays(small(), forward, backward, fmu_dir=fmu_dir)
