"""`npc_fmu.design`: the zero-order-hold model against scipy's
`cont2discrete`, python-control's and scipy's objects against plain
(num, den), placed poles against numpy's roots of C A + D B, and a designed
loop through the FMUs under random delays against the nominal response
`B D / (C A + D B)` from scipy's `lfilter`."""

import warnings

import control
import numpy as np
import pytest
import scipy.signal as sg

from npc_fmu import run_loop, step_reference
from npc_fmu.design import design

PLANTS = [
    ([2.0], [1.0, 0.6, 1.0], 1.0),  # a lightly damped oscillator
    ([1.0], [1.0, 1.0, 0.0], 0.1),  # a motor: a pole at the origin
    ([1.0, 2.0], [1.0, 2.0, 3.0, 1.0], 0.5),  # a zero, third order
]


def placed(plant, ts, **kwargs):
    return design(plant, ts, fwd=3, bwd=2, poles=[0.6, 0.5], **kwargs)


def zoh(num, den, ts):
    """A, B, d of scipy's zero-order hold, in the generator's z^-1 order."""
    with warnings.catch_warnings():
        # Its numerator's leading coefficient is a rounding-level zero.
        warnings.simplefilter("ignore", sg.BadCoefficients)
        num_d, den_d, _ = sg.cont2discrete((num, den), ts, method="zoh")
    num_d = np.ravel(num_d)
    scale = np.max(np.abs(num_d))
    first = int(np.argmax(np.abs(num_d) > 1e-12 * scale))
    return den_d / den_d[0], num_d[first:] / den_d[0], first


@pytest.mark.parametrize("num,den,ts", PLANTS)
def test_the_zero_order_hold_model_is_scipys(num, den, ts):
    d = placed((num, den), ts)
    A, B, delay = zoh(num, den, ts)
    assert d.config.plant.delay == delay == 1  # a sampled strictly proper plant
    np.testing.assert_allclose(d.config.plant.A, A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.config.plant.B, B, rtol=1e-10, atol=1e-14)
    assert d.config.generator.A == d.config.plant.A and d.config.Ts == ts


@pytest.mark.parametrize("num,den,ts", PLANTS)
def test_every_form_of_the_plant_gives_one_design(num, den, ts):
    plain = placed((num, den), ts).config
    forms = [
        control.tf(num, den),
        sg.TransferFunction(num, den),
        sg.TransferFunction(num, den).to_zpk(),
        sg.TransferFunction(num, den).to_ss(),
    ]
    for form in forms:
        got = placed(form, ts).config
        np.testing.assert_allclose(got.plant.A, plain.plant.A, atol=1e-9, err_msg=repr(form))
        np.testing.assert_allclose(got.plant.B, plain.plant.B, rtol=1e-8, atol=1e-14)
        np.testing.assert_allclose(got.generator.D, plain.generator.D, rtol=1e-6, atol=1e-9)
    # Sampled by python-control or scipy first: the discrete plant, same model.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sg.BadCoefficients)  # as in zoh()
        by_scipy = sg.TransferFunction(num, den).to_discrete(ts)
    for discrete in (control.sample_system(control.tf(num, den), ts), by_scipy):
        got = placed(discrete, None).config
        np.testing.assert_allclose(got.plant.A, plain.plant.A, atol=1e-9)
        np.testing.assert_allclose(got.plant.B, plain.plant.B, rtol=1e-8, atol=1e-14)


def test_placed_poles_are_numpys_roots_of_the_nominal_loop():
    d = design(control.tf([2], [1, 0.6, 1]), 1.0, fwd=5, bwd=3,
               poles=[0.7 + 0.2j, 0.7 - 0.2j])
    g, p = d.config.generator, d.config.plant
    characteristic = np.polyadd(np.convolve(g.C, p.A), np.convolve(g.D, p.B))
    # Ascending in z^-1 are descending in z.
    roots = np.sort_complex(np.roots(characteristic))
    assert d.at_origin == 1 and g.C[0] == 1 and abs(sum(g.C)) < 1e-12
    np.testing.assert_allclose(roots, np.sort_complex([0, 0.7 - 0.2j, 0.7 + 0.2j]), atol=1e-9)
    np.testing.assert_allclose(np.sort_complex(d.nominal_poles), roots, atol=1e-9)


def test_the_worst_case_bound_covers_every_constant_delay():
    """A constant delay is one admissible sequence: the joint spectral
    radius is at least each constant-delay modulus. Here switching between
    delays destabilises a loop stable at every constant delay, and the
    verdict says so with a periodic sequence."""
    slow = design(([2.0], [1.0, 0.6, 1.0]), 0.5, fwd=6, bwd=3, bandwidth=0.5, damping=0.8)
    fast = design(([2.0], [1.0, 0.6, 1.0]), 0.5, fwd=6, bwd=3, bandwidth=0.8, damping=0.8)
    for d in (slow, fast):
        assert d.jsr_lower >= max(d.constant_delays) * (1 - 1e-9), d.report
        assert d.worst_case in d.report
        assert d.worst_case.startswith("UNSTABLE") == (d.jsr_lower > 1), d.worst_case
    assert max(slow.constant_delays) < 1 < slow.jsr_lower
    assert "periodic admissible delay sequence" in slow.worst_case


def test_a_designed_loop_follows_the_nominal_response_through_the_fmus(fmu_dir):
    d = design(control.tf([2], [1, 0.6, 1]), 1.0, fwd=5, bwd=3, bandwidth=0.8, damping=0.8)
    assert d.mss_radius < 1 and max(d.constant_delays) < 1, d.report
    result = run_loop(d.config, steps=80, reference=step_reference(10), fmu_dir=fmu_dir)
    g, p = d.config.generator, d.config.plant
    r = np.where(np.arange(80) >= 10, 1.0, 0.0)
    nominal = sg.lfilter(np.convolve(p.B, g.D), np.polyadd(np.convolve(g.C, p.A),
                                                           np.convolve(g.D, p.B)), r)
    ages = result["age"][result["age"] >= 0]
    assert np.ptp(ages) > 0 and ages.max() <= 5, "random delays within the design"
    np.testing.assert_allclose(result["y"], nominal, rtol=0, atol=1e-9)
    assert abs(result["y"][-1] - 1) < 1e-3


@pytest.mark.parametrize("kwargs,message", [
    (dict(poles=[1.1]), "|z| = 1.100000 >= 1"),
    (dict(poles=[0.5 + 0.1j]), "has no conjugate"),
    (dict(poles=[0.5], bandwidth=1.0, damping=0.5), "exclude each other"),
    (dict(), "give poles, a bandwidth with a damping, or C and D"),
    (dict(poles=[0.5], fwd=40), "fwd: 40 exceeds 32"),
    (dict(poles=[0.5], fwd=-1), "fwd = -1 must be a count"),
])
def test_bad_specifications_name_the_rule(kwargs, message):
    arguments = dict(fwd=3, bwd=2) | kwargs
    with pytest.raises(ValueError, match=None) as caught:
        design(([2.0], [1.0, 0.6, 1.0]), 1.0, **arguments)
    assert message in str(caught.value)


def test_plants_that_cannot_be_designed_for_are_named():
    with pytest.raises(ValueError, match="strictly proper"):
        design(control.tf([1, 0], [1, 1]), 1.0, fwd=1, bwd=1, poles=[0.5])
    with pytest.raises(ValueError, match="needs ts"):
        design(control.tf([1], [1, 1]), fwd=1, bwd=1, poles=[0.5])
    with pytest.raises(ValueError, match="samples every 0.5"):
        design(sg.dlti([1], [1, -0.5], dt=0.5), 1.0, fwd=1, bwd=1, poles=[0.3])
    with pytest.raises(TypeError, match="expected a python-control TransferFunction"):
        design("1/(s+1)", 1.0, fwd=1, bwd=1, poles=[0.5])
