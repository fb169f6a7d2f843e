"""Statistics of the NetworkDelay FMU alone, over many packets.

What is measured, exactly: packet j (stamp j, in.x[0] = the sample it is sent
at) is sent every `spacing` samples. A packet that is not lost is delivered at
its arrival unless a newer one arrives at the same sample (semantics.md,
"NetworkDelay"); at a delivery, out.stamp names the packet and out.x[0] gives
its send sample, so its delay is the delivery sample minus out.x[0].

- With spacing = delayMax - delayMin + 1 the arrival windows
  [send + delayMin, send + delayMax] of successive packets are disjoint, so no
  packet can be superseded and every delay is observed: the delay sample is
  the complete, unbiased realisation (the test checks superseded == 0 and
  delivered + dropped == sent). Sending every sample instead would hide the
  superseded packets, which are the longer-delayed ones: a biased sample.
- Losses are decided when a packet is sent, so the `dropped` counter counts
  them exactly at any spacing; the drop test sends every sample.
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np
import pytest

from npc_fmu.config import ChannelConfig
from npc_fmu.loop import open_fmu

COUNTERS = ("sent", "delivered", "dropped", "superseded")


class Run(NamedTuple):
    """One channel run: per-sample outputs, and the packets sent."""

    arrived: np.ndarray  # out.arrived at each sample
    stamp: np.ndarray  # out.stamp
    sent_at: np.ndarray  # out.x[0]: the send sample of the delivered packet
    counters: np.ndarray  # (samples, 4): sent, delivered, dropped, superseded
    send_samples: np.ndarray  # send_samples[j]: when packet j was sent


def drive(fmu_dir, channel: ChannelConfig, packets: int, spacing: int) -> Run:
    """Send packets 0..packets-1 every `spacing` samples, then run until the
    last one's latest arrival; the sender holds its stamp in between, which
    sends nothing."""
    samples = (packets - 1) * spacing + channel.delay_max + 1
    arrived = np.zeros(samples, bool)
    stamp = np.zeros(samples, np.int64)
    sent_at = np.zeros(samples)
    counters = np.zeros((samples, len(COUNTERS)), np.int64)
    with open_fmu(fmu_dir / "NetworkDelay.fmu", "channel", 1.0, channel.fmi_parameters()) as fmu:
        in_stamp, in_x0 = fmu.vr(["in.stamp"]), fmu.vr(["in.x[0]"])
        out_ints = fmu.vr(["out.stamp", *COUNTERS])
        out_x0, out_arrived = fmu.vr(["out.x[0]"]), fmu.vr(["out.arrived"])
        for t in range(samples):
            packet, phase = divmod(t, spacing)
            if phase == 0 and packet < packets:
                fmu.fmu.setInteger(in_stamp, [packet])
                fmu.fmu.setReal(in_x0, [float(t)])
            ints = fmu.fmu.getInteger(out_ints)
            stamp[t], counters[t] = ints[0], ints[1:]
            sent_at[t] = fmu.fmu.getReal(out_x0)[0]
            arrived[t] = fmu.fmu.getBoolean(out_arrived)[0]
            fmu.fmu.doStep(currentCommunicationPoint=float(t), communicationStepSize=1.0)
    return Run(arrived, stamp, sent_at, counters, spacing * np.arange(packets))


def observed_delays(run: Run) -> dict[int, int]:
    """{stamp: delay} of every delivered packet."""
    delivery = np.flatnonzero(run.arrived)
    stamps = run.stamp[delivery]
    assert len(set(stamps)) == stamps.size, "a packet was delivered twice"
    # out.x[0] carries the send sample: it must be the one of the stamp delivered
    np.testing.assert_array_equal(run.sent_at[delivery], run.send_samples[stamps])
    return dict(zip(stamps.tolist(), (delivery - run.sent_at[delivery]).astype(int).tolist()))


def chi2_sf_even(x: float, dof: int) -> float:
    """P(X > x) for X chi-square with an even number of degrees of freedom 2m:
    exp(-x/2) Σ_{i<m} (x/2)^i / i!  (the Poisson sum for the regularised upper
    incomplete gamma function Q(m, x/2), integer m)."""
    if dof <= 0 or dof % 2:
        raise ValueError(f"dof = {dof}: the closed form needs a positive even dof")
    half = x / 2.0
    return math.exp(-half) * sum(half**i / math.factorial(i) for i in range(dof // 2))


def test_chi2_survival_function_against_its_density():
    dof = 10
    grid = np.linspace(0.0, 200.0, 400_001)
    density = grid ** (dof / 2 - 1) * np.exp(-grid / 2) / (2 ** (dof / 2) * math.gamma(dof / 2))
    cdf = np.concatenate([[0.0], np.cumsum((density[1:] + density[:-1]) / 2 * np.diff(grid))])
    for x in (2.0, 9.34, 23.209, 40.0):
        assert chi2_sf_even(x, dof) == pytest.approx(1.0 - np.interp(x, grid, cdf), abs=1e-8)
    with pytest.raises(ValueError, match="even"):
        chi2_sf_even(3.0, 9)


UNIFORM = ChannelConfig(delay_min=3, delay_max=13, seed=20240611)  # 11 bins: dof 10
SPACING = UNIFORM.delay_max - UNIFORM.delay_min + 1
PACKETS = 2200  # 200 expected per bin


@pytest.fixture(scope="module")
def uniform_run(fmu_dir) -> Run:
    return drive(fmu_dir, UNIFORM, PACKETS, SPACING)


def test_every_packet_is_observed_alone(uniform_run):
    sent, delivered, dropped, superseded = uniform_run.counters[-1]
    assert (sent, dropped, superseded) == (PACKETS, 0, 0)
    assert delivered == PACKETS == len(observed_delays(uniform_run))


def test_uniform_delays_fill_every_bin_and_pass_chi_square(uniform_run):
    delays = np.array(list(observed_delays(uniform_run).values()))
    bins = np.arange(UNIFORM.delay_min, UNIFORM.delay_max + 1)
    assert set(delays) == set(bins.tolist())  # every bin, nothing outside
    observed = np.array([(delays == k).sum() for k in bins])
    expected = delays.size / bins.size
    statistic = float(((observed - expected) ** 2 / expected).sum())
    p_value = chi2_sf_even(statistic, bins.size - 1)
    assert p_value > 0.01, f"chi-square {statistic:.2f} on {bins.size - 1} dof, p = {p_value:.4f}"


def test_drop_rate_within_three_standard_errors(fmu_dir):
    p, packets = 0.25, 20_000
    channel = ChannelConfig(delay_min=0, delay_max=5, drop_probability=p, seed=-97)
    run = drive(fmu_dir, channel, packets, spacing=1)
    sent, delivered, dropped, superseded = run.counters[-1]
    assert sent == packets and delivered + superseded + dropped == packets
    # a loss is counted at the sample its packet is sent, and that packet never appears
    lost = np.flatnonzero(np.diff(run.counters[:, 2], prepend=0))
    assert lost.size == dropped
    assert not set(lost.tolist()) & set(run.stamp[run.arrived].tolist())
    standard_error = math.sqrt(p * (1 - p) / packets)
    assert abs(dropped / packets - p) <= 3 * standard_error, (dropped / packets, standard_error)


def test_seed_fixes_the_realisation(fmu_dir, uniform_run):
    again = drive(fmu_dir, UNIFORM, PACKETS, SPACING)
    for mine, theirs in zip(uniform_run, again, strict=True):
        np.testing.assert_array_equal(mine, theirs)
    other = drive(fmu_dir, dataclasses.replace(UNIFORM, seed=UNIFORM.seed + 1), PACKETS, SPACING)
    first, second = observed_delays(uniform_run), observed_delays(other)
    assert first.keys() == second.keys()
    differing = sum(first[s] != second[s] for s in first)
    # independent uniform draws on 11 values differ with probability 10/11
    assert differing > PACKETS / 2, differing
