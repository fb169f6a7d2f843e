"""The numpy closed loop of eq. (27) against the delay-free nominal loop."""

import dataclasses

import numpy as np
import pytest

from npc_fmu.config import (
    DC_MOTOR,
    DC_MOTOR_C,
    DC_MOTOR_D,
    PENDULUM,
    PENDULUM_C,
    PENDULUM_D,
    ChannelConfig,
    example1,
    example2,
    nominal_loop,
    step_reference,
)
from npc_fmu.reference import diophantine, simulate_loop, trim

from cases import CASES

STEPS = 200


def nominal_response(plant, C, D, reference, steps):
    """(C A + D B) y = D B r from rest (errata 9): the delay-free loop with
    C u(t) = D (r(t+d) - y(t+d)) and an exact prediction."""
    A, B, C, D = trim(plant.A), trim(plant.B), trim(C), trim(D)
    DB = np.convolve(D, B)
    closed = np.convolve(C, A)
    closed[: DB.size] += DB
    r = np.array([reference(t) for t in range(steps)])
    y = np.zeros(steps)
    for t in range(steps):
        acc = sum(DB[k] * r[t - k] for k in range(DB.size) if t >= k)
        acc -= sum(closed[k] * y[t - k] for k in range(1, closed.size) if t >= k)
        y[t] = acc / closed[0]
    return y


def random_reference(start=50, seed=3):
    """Piecewise-constant random levels from `start` on (zero before)."""
    levels = np.random.default_rng(seed).normal(size=STEPS + 100)
    return lambda t: float(levels[t // 10]) if t >= start else 0.0


REFERENCES = {"step": step_reference(50), "random": random_reference()}


@pytest.mark.parametrize("plant, C, D", [
    (DC_MOTOR, DC_MOTOR_C, DC_MOTOR_D),
    (dataclasses.replace(PENDULUM, y0=()), PENDULUM_C, PENDULUM_D),
])
@pytest.mark.parametrize("reference", REFERENCES)
def test_delay_free_loop_is_the_nominal_loop(plant, C, D, reference):
    r = REFERENCES[reference]
    result = simulate_loop(nominal_loop(plant, C, D), STEPS, r)
    expected = nominal_response(plant, C, D, r, STEPS)
    np.testing.assert_allclose(result["y"], expected, rtol=0, atol=1e-9 * max(1, abs(expected).max()))
    assert not result["starved"].any() and (result["age"] == 0).all()
    assert abs(expected).max() > 0.5  # the reference did move the loop


@pytest.mark.parametrize("case", ["constant", "random"])
@pytest.mark.parametrize("reference", REFERENCES)
def test_example1_delays_are_fully_compensated(case, reference):
    """Figs. 3 and 4 match Fig. 2: with N = f = 25 and preview d + N the plant
    output equals the delay-free response."""
    r = REFERENCES[reference]
    result = simulate_loop(example1(case), STEPS, r)
    expected = nominal_response(DC_MOTOR, DC_MOTOR_C, DC_MOTOR_D, r, STEPS)
    np.testing.assert_allclose(result["y"], expected, rtol=0, atol=1e-9)
    assert result["age"].max() == 25 if case == "constant" else result["age"].max() > 5
    assert not result["starved"][25:].any()
    if case == "constant":
        t = np.arange(STEPS)
        assert np.array_equal(result["fwd_stamp"], np.where(t >= 25, t - 25, -1))


def test_lost_measurements_are_predicted_by_the_model():
    """With an exact model, outputs that never arrive (backward drops, packets
    superseded) are predicted exactly, so the delays are still compensated."""
    config = dataclasses.replace(
        example1("random"),
        forward=ChannelConfig(delay_min=0, delay_max=10, drop_probability=0.2, seed=5),
        backward=ChannelConfig(delay_min=0, delay_max=25, drop_probability=0.6, seed=6),
    )
    r = REFERENCES["random"]
    result = simulate_loop(config, STEPS, r)
    expected = nominal_response(DC_MOTOR, DC_MOTOR_C, DC_MOTOR_D, r, STEPS)
    np.testing.assert_allclose(result["y"], expected, rtol=0, atol=1e-9)
    assert result["bwd_dropped"][-1] > 0.4 * STEPS and result["fwd_dropped"][-1] > 0


def test_model_mismatch_steady_state_offset():
    """With the plant gain 10 % above the model's, the integrator drives the
    predicted output y^(t+d|t) = y(t-f) + E(1) (B(1) u - A(1) y) (eq. (8) with
    A E + z^-(d+f) F = 1) to r, which leaves y at 1 / (1 - E(1) A(1) (1 - 1/1.1)).
    No forward delay, so the plant always gets u(t|t), the prediction of row 0."""
    config = example1("random")
    plant = dataclasses.replace(config.plant, B=tuple(1.1 * b for b in config.plant.B))
    config = dataclasses.replace(config, plant=plant, forward=ChannelConfig())
    result = simulate_loop(config, 600, step_reference(50))
    E, _ = diophantine(DC_MOTOR.A, DC_MOTOR.delay + 25)
    y_ss = 1.0 / (1.0 - E.sum() * sum(DC_MOTOR.A) * (1.0 - 1.0 / 1.1))
    assert abs(y_ss - 1.0) > 0.05  # the offset is not negligible
    assert result["y"][-1] == pytest.approx(y_ss, abs=1e-6)
    assert (result["age"] == 0).all()


def test_example2_stability_as_in_the_paper():
    """Cases a) and c) are stable, b) is unstable (errata 11) with one design,
    f = 1; compensating b)'s backward delay (f = 2) makes it stable."""
    steps = 3000
    for case, feedback_delay, stable in [("a", 1, True), ("c", 1, True), ("b", 1, False), ("b", 2, True)]:
        y = np.abs(simulate_loop(example2(case, feedback_delay), steps)["y"])
        early, late = y[:500].max(), y[-500:].max()
        if stable:
            assert late < 1e-3 * early, (case, feedback_delay, early, late)
        else:
            assert late > 1e6 * early, (case, feedback_delay, early, late)


def test_rough_cases_exercise_every_fallback():
    """The stress cases compared with the FMUs starve often enough, and in ways
    that tell the three fallbacks apart."""
    runs = [simulate_loop(*CASES[f"rough-fallback{k}"]) for k in range(3)]
    assert runs[0]["starved"].sum() > 10
    for i, j in [(0, 1), (0, 2), (1, 2)]:
        assert np.abs(runs[i]["u"] - runs[j]["u"]).max() > 1e-3
    assert np.all(runs[2]["u"][runs[2]["starved"]] == 0.2)
