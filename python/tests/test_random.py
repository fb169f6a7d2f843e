"""The counter-based random numbers of semantics.md, "Random numbers"."""

import math

import numpy as np
import pytest

from npc_fmu.reference import (
    GOLDEN_GAMMA,
    MASK64,
    bits,
    gaussian,
    mix64,
    uniform01,
    uniform_int,
)


def mix64_numpy(x: np.ndarray) -> np.ndarray:
    """The same finaliser in numpy uint64 arithmetic (wraps natively)."""
    with np.errstate(over="ignore"):
        z = x + np.uint64(GOLDEN_GAMMA)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def test_mix64_is_sequential_splitmix64_seeded_0():
    # SplitMix64: state += gamma, output finalise(state); mix64 adds gamma itself.
    state, outputs = 0, []
    for _ in range(2):
        outputs.append(mix64(state))
        state = (state + GOLDEN_GAMMA) & MASK64
    assert outputs == [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4]


def test_mix64_wraps_like_uint64():
    rng = np.random.default_rng(1)
    x = rng.integers(0, 2**64, size=200, dtype=np.uint64, endpoint=False)
    x[:3] = [0, MASK64, MASK64 - GOLDEN_GAMMA + 1]  # edge cases of the first add
    expected = mix64_numpy(x)
    assert [mix64(int(v)) for v in x] == [int(v) for v in expected]


def test_bits_takes_seed_and_index_as_twos_complement():
    assert bits(-1, 5, 1) == bits(MASK64, 5, 1)
    assert bits(3, -2, 2) == bits(3, 2**64 - 2, 2)
    expected = mix64(mix64(mix64(42) ^ 4) ^ 7)
    assert bits(42, 7, 4) == expected
    # different streams and indices give different draws
    assert len({bits(42, i, s) for i in range(50) for s in (1, 2, 3, 4)}) == 200


def test_uniform01_and_uniform_int():
    u = np.array([uniform01(9, i, 2) for i in range(20000)])
    assert u.min() >= 0.0 and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 0.01
    assert uniform01(9, 3, 2) == (bits(9, 3, 2) >> 11) / 2.0**53
    k = np.array([uniform_int(5, i, 1, 3, 9) for i in range(20000)])
    assert set(k) == set(range(3, 10))
    counts = np.bincount(k - 3)
    assert counts.min() > 0.9 * 20000 / 7
    b = bits(5, 8, 1)
    assert uniform_int(5, 8, 1, 3, 9) == 3 + (b * 7 >> 64)
    assert uniform_int(5, 8, 1, 4, 4) == 4
    with pytest.raises(ValueError):
        uniform_int(5, 0, 1, 2, 1)


def test_gaussian_is_box_muller_and_standard():
    seed, t = 11, 17
    u3, u4 = uniform01(seed, t, 3), uniform01(seed, t, 4)
    assert gaussian(seed, t) == math.sqrt(-2 * math.log(1 - u3)) * math.cos(2 * math.pi * u4)
    g = np.array([gaussian(seed, i) for i in range(20000)])
    assert abs(g.mean()) < 0.03
    assert abs(g.std() - 1.0) < 0.03
