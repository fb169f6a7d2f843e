"""NpcCompensator with compensate = false (plain networked control) against
the numpy reference, and what the compensation changes."""

import numpy as np

from npc_fmu.config import example1, step_reference
from npc_fmu.loop import run_loop
from npc_fmu.reference import simulate_loop

STEPS = 200


def test_the_baseline_applies_the_newest_packets_first_control(fmu_dir):
    cases = [
        example1("random", compensator_compensate=False),
        example1("random", compensator_compensate=False, forward_drop_probability=0.4,
                 forward_delay_min=28, forward_delay_max=40, backward_delay_max=40,
                 plant_noise_std=0.05, compensator_fallback=2, compensator_u_default=0.3),
    ]
    for config in cases:
        fmus = run_loop(config, STEPS, step_reference(50), fmu_dir=fmu_dir)
        numpy = simulate_loop(config, STEPS, step_reference(50))
        for name in ("y", "u", "u_gen", "age", "starved", "fwd_stamp"):
            np.testing.assert_allclose(fmus[name], numpy[name], rtol=1e-12, atol=1e-14, err_msg=name)
        # u(t) is u(s|s) of the newest packet s: its u_gen at sample s.
        stamps = fmus["fwd_stamp"]
        newest = np.maximum.accumulate(stamps)
        arrived = newest >= 0
        np.testing.assert_array_equal(fmus["u"][arrived], fmus["u_gen"][newest[arrived]])
        assert (fmus["starved"] == ~arrived).all()
    assert fmus["age"][arrived].min() > 25, "packets older than N are applied too"


def test_with_delays_the_baseline_differs_from_npc_and_without_it_does_not(fmu_dir):
    def y(case, compensate):
        loop = run_loop(example1(case, compensator_compensate=compensate), STEPS,
                        step_reference(50), fmu_dir=fmu_dir)
        return loop["y"]

    assert np.array_equal(y("delay-free", True), y("delay-free", False))
    assert np.abs(y("random", True) - y("random", False)).max() > 0.05
