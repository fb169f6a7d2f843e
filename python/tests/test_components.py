"""Plant, channel and compensator of the reference against direct computations."""

import math

import numpy as np
import pytest

from conftest import WIDTHS
from npc_fmu.config import ChannelConfig, CompensatorConfig, PlantConfig
from npc_fmu.reference import (
    Channel,
    Compensator,
    Plant,
    uniform01,
    uniform_int,
)


def run_plant(cfg: PlantConfig, u) -> np.ndarray:
    plant = Plant(cfg)
    ys = []
    for t, value in enumerate(u):
        ys.append(plant.output(t))
        plant.apply(t, value)
    return np.array(ys)


def test_plant_impulse_response_is_the_series_of_b_over_a():
    A, B, d = np.array([1.25, -1.36, 0.296]), np.array([0.0115, 0.0071]), 2
    steps = 40
    # Coefficients h of B/A from the lower-triangular Toeplitz system A * h = B.
    toeplitz = np.zeros((steps, steps))
    for k, a in enumerate(A):
        toeplitz += a * np.eye(steps, k=-k)
    b_padded = np.zeros(steps)
    b_padded[: B.size] = B
    h = np.linalg.solve(toeplitz, b_padded)
    u = np.zeros(steps)
    u[0] = 1.0
    y = run_plant(PlantConfig(A=tuple(A), B=tuple(B), delay=d), u)
    np.testing.assert_allclose(y[d:], h[: steps - d], rtol=0, atol=1e-14)
    assert np.all(y[:d] == 0.0)


def test_plant_free_response_from_initial_outputs():
    # The pendulum from y(0) = 0.1, y(-1) = 0: y(t) = c1 λ1^t + c2 λ2^t.
    A = (1.0, -2.099, 1.0)
    lam = np.roots(A)
    c = np.linalg.solve([[1.0, 1.0], 1.0 / lam], [0.1, 0.0])
    t = np.arange(30)
    expected = (c[:, None] * lam[:, None] ** t).sum(axis=0).real
    y = run_plant(PlantConfig(A=A, B=(1.0,), delay=1, y0=(0.1, 0.0)), np.zeros(30))
    np.testing.assert_allclose(y, expected, rtol=1e-12, atol=1e-14)


def test_plant_noise_is_the_seeded_gaussian_from_sample_1():
    cfg = PlantConfig(A=(2.0,), B=(0.0,), delay=1, y0=(0.7,), noise_std=0.5, seed=-3)
    y = run_plant(cfg, np.zeros(50))
    assert y[0] == 0.7
    for t in range(1, 50):
        u3, u4 = uniform01(-3, t, 3), uniform01(-3, t, 4)
        g = math.sqrt(-2 * math.log(1 - u3)) * math.cos(2 * math.pi * u4)
        assert y[t] == pytest.approx(0.5 * g / 2.0, abs=1e-15)


def send_all(channel: Channel, stamps, width=WIDTHS.controls):
    """Feed one stamp per sample, x[0] = stamp; return the per-sample outputs."""
    outputs = []
    for t, stamp in enumerate(stamps):
        x = np.zeros(width)
        x[0] = stamp
        outputs.append(channel.step(t, stamp, x))
    return outputs


@pytest.mark.parametrize("k", [0, 1, 25])
def test_constant_delay_delivers_stamp_t_minus_k(k):
    steps = 60
    outputs = send_all(Channel(ChannelConfig(delay_min=k, delay_max=k, seed=4)), range(steps))
    for t, out in enumerate(outputs):
        arrived = t >= k
        assert out.arrived == arrived
        assert out.stamp == (t - k if arrived else -1)
        assert out.x[0] == (t - k if arrived else 0.0)
        assert (out.sent, out.delivered, out.dropped, out.superseded) == (
            t + 1, max(0, t - k + 1), 0, 0,
        )


def test_random_delays_newest_arrival_wins():
    cfg = ChannelConfig(delay_min=1, delay_max=7, drop_probability=0.2, seed=99)
    rng = np.random.default_rng(5)
    stamps = []
    for t in range(300):
        # Mostly fresh stamps, sometimes held (not resent) or absent, sometimes older.
        choice = rng.random()
        held = stamps[-1] if stamps else -1
        stamps.append(held if choice < 0.15 else -1 if choice < 0.2 else
                      max(t - 3, 0) if choice < 0.25 else t)
    outputs = send_all(Channel(cfg), stamps)

    sent = [(t, s) for t, s in enumerate(stamps) if s >= 0 and s != (stamps[t - 1] if t else -1)]
    lost = {(t, s) for t, s in sent if uniform01(99, s, 2) < 0.2}
    arrival = {(t, s): t + uniform_int(99, s, 1, 1, 7) for t, s in sent if (t, s) not in lost}
    stamp, delivered, superseded = -1, 0, 0
    for t, out in enumerate(outputs):
        arriving = [(s, t_sent) for (t_sent, s), t_arr in arrival.items() if t_arr == t]
        if arriving:
            stamp = max(arriving)[0]  # newest stamp, then the last sent
            delivered += 1
            superseded += len(arriving) - 1
        assert out.arrived == bool(arriving)
        assert out.stamp == stamp and out.x[0] == max(stamp, 0)
        n_sent = sum(1 for t_sent, _ in sent if t_sent <= t)
        n_lost = sum(1 for t_sent, _ in lost if t_sent <= t)
        assert (out.sent, out.delivered, out.dropped, out.superseded) == (
            n_sent, delivered, n_lost, superseded,
        )
    assert superseded > 0 and lost  # the run exercised both


def test_drop_probability_fraction():
    outputs = send_all(Channel(ChannelConfig(drop_probability=0.3, seed=8)), range(5000))
    assert outputs[-1].sent == 5000
    assert abs(outputs[-1].dropped / 5000 - 0.3) < 0.03
    assert outputs[-1].delivered == 5000 - outputs[-1].dropped


def test_trace_file_gives_delays_and_drops(tmp_path):
    trace = tmp_path / "trace.txt"
    trace.write_text("# delays in samples\n2\n\n0   # immediate\ndrop\n1\n")
    entries = [2, 0, None, 1]
    outputs = send_all(Channel(ChannelConfig(trace=str(trace))), range(40))
    arrivals: dict[int, list[int]] = {}
    for s in range(40):
        if entries[s % 4] is not None:
            arrivals.setdefault(s + entries[s % 4], []).append(s)
    for t, out in enumerate(outputs):
        assert out.arrived == (t in arrivals)
        if t in arrivals:
            assert out.stamp == max(arrivals[t])
    assert outputs[-1].dropped == 10


def test_trace_file_rejects_garbage(tmp_path):
    trace = tmp_path / "bad.txt"
    trace.write_text("3\nsoon\n")
    with pytest.raises(ValueError):
        Channel(ChannelConfig(trace=str(trace)))


@pytest.mark.parametrize("fallback", [0, 1, 2])
def test_compensator_applies_element_t_minus_stamp_of_newest_packet(fallback):
    N, u_default = 4, 0.3
    comp = Compensator(CompensatorConfig(N=N, u_default=u_default, fallback=fallback), WIDTHS)
    rng = np.random.default_rng(fallback)
    first_seen: dict[int, np.ndarray] = {}  # valid packets by stamp, first reception
    previous_u = u_default
    starved_count = 0
    for t in range(400):
        stamp = t - int(rng.integers(0, 9)) if rng.random() < 0.7 else int(rng.choice([-1, t + 2]))
        u = rng.normal(size=WIDTHS.controls)
        if rng.random() < 0.05:
            u[int(rng.integers(0, N + 1))] = np.nan  # makes the packet invalid
        u[N + 1 + int(rng.integers(0, WIDTHS.controls - N - 1))] = np.nan  # beyond N: irrelevant
        if 0 <= stamp <= t and np.all(np.isfinite(u[: N + 1])):
            first_seen.setdefault(stamp, u.copy())
        value, age, starved = comp.control(t, stamp, u)

        newest = max((s for s in first_seen), default=-1)
        assert age == (t - newest if newest >= 0 else -1)
        if newest >= 0 and t - newest <= N:
            assert not starved and value == first_seen[newest][t - newest]
        else:
            starved_count += 1
            expected = {
                0: previous_u,
                1: first_seen[newest][N] if newest >= 0 else u_default,
                2: u_default,
            }[fallback]
            assert starved and value == expected
        previous_u = value
    assert starved_count > 10


def test_compensator_measurement_packet():
    comp = Compensator(CompensatorConfig(N=2), WIDTHS)
    for t in range(12):
        stamp, y = comp.measure(t, 10.0 + t)
        assert stamp == t
        expected = [10.0 + t - j if t - j >= 0 else 0.0 for j in range(WIDTHS.measurements)]
        assert list(y) == expected

