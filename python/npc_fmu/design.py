"""An NPC loop from the user's own plant: `harness design` through the
native extension.

    import control
    from npc_fmu import run_loop, step_reference
    from npc_fmu.design import design
    d = design(control.tf([2], [1, 0.6, 1]), ts=1.0, fwd=5, bwd=3, bandwidth=0.8, damping=0.8)
    print(d.report)
    result = run_loop(d.config, steps=80, reference=step_reference(0))

The plant is a python-control `TransferFunction`, a scipy.signal LTI
object (`TransferFunction`, `ZerosPolesGain`, `StateSpace`, continuous or
discrete: `dlti`), or a plain `(num, den)` in descending powers as those
libraries write them (continuous unless `continuous=False`). A continuous
plant is sampled with a zero-order hold at `ts`; the model and its delay d
follow. The controller: closed-loop `poles` in z (the rest at the origin),
a continuous `bandwidth` and `damping` for the dominant pair, or a given
`controller=(C, D)` in ascending powers of z^-1 (the generator's order);
placed controllers have integral action unless `integral=False`. The
horizon N is `fwd`, feedbackDelay `bwd`, preview d + N.
"""

from __future__ import annotations

import dataclasses
import numbers
import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .config import LoopConfig, PlantConfig, nominal_loop, random_delay


@dataclass(frozen=True)
class Design:
    """A designed loop: `config` for `run_loop` and the studies (channels
    uniform on 0..fwd and 0..bwd, seeds 1 and 2), the text `report`, the
    nominal closed-loop poles (roots of C A + D B, largest first), how many
    of them were placed at the origin, the exact loop's largest pole modulus
    per constant forward delay 0..N, the mean-square radius under delays
    uniform on 0..N, a lower bound on the joint spectral radius over every
    sequence of forward delays in 0..N and the verdict for that worst case
    (`harness stability --random N` without its SDP bounds), and the delay-free unit-step response with its
    overshoot (a fraction of the final value) and 2 % settling time."""

    config: LoopConfig
    report: str
    nominal_poles: np.ndarray
    at_origin: int
    constant_delays: np.ndarray
    mss_radius: float
    jsr_lower: float
    worst_case: str
    step: np.ndarray
    overshoot: float
    settling_time: float


def _siso(name: str, coefficients) -> list[float]:
    array = np.asarray(coefficients, dtype=float)
    if array.ndim == 2 and array.shape[0] == 1:
        array = array[0]
    if array.ndim != 1:
        raise ValueError(f"design: the plant's {name} has shape {array.shape}: one input and "
                         "one output are designed for")
    return [float(c) for c in array]


def transfer_function(plant, ts: float | None = None, continuous: bool | None = None
                      ) -> tuple[list[float], list[float], bool, float]:
    """(num, den, continuous, ts) of `plant`, descending powers; a discrete
    plant's own sample time must agree with `ts` when both are given."""
    if type(plant).__module__.startswith("scipy.signal"):
        from scipy.signal import BadCoefficients, TransferFunction

        with warnings.catch_warnings():
            # From zeros and poles or a state space, the numerator's leading
            # coefficients may be rounding-level zeros, dropped below.
            warnings.simplefilter("ignore", BadCoefficients)
            tf = plant.to_tf()
        num, den = _siso("numerator", tf.num), _siso("denominator", tf.den)
        if not isinstance(plant, TransferFunction):
            largest = max(abs(c) for c in num)
            num = [0.0 if abs(c) <= 1e-12 * largest else c for c in num]
        own = None if plant.dt is None else float(plant.dt)
    elif type(plant).__module__.startswith("control"):
        if (getattr(plant, "ninputs", 1), getattr(plant, "noutputs", 1)) != (1, 1):
            raise ValueError("design: the plant has several inputs or outputs: one of each is "
                             "designed for")
        num, den = _siso("numerator", plant.num[0][0]), _siso("denominator", plant.den[0][0])
        # python-control: dt 0 (or None) continuous, True discrete of no
        # stated period, a number the period.
        if plant.dt is True:
            if ts is None:
                raise ValueError("design: the plant is discrete without a sample time: give ts")
            own = float(ts)
        else:
            own = float(plant.dt) if plant.dt else None
    elif isinstance(plant, (tuple, list)) and len(plant) == 2:
        num, den = _siso("numerator", plant[0]), _siso("denominator", plant[1])
        own = None
        if continuous is False:
            if ts is None:
                raise ValueError("design: a discrete (num, den) needs ts")
            own = float(ts)
    else:
        raise TypeError(f"design: plant {plant!r}: expected a python-control TransferFunction, a "
                        "scipy.signal LTI object or (num, den) in descending powers")
    is_continuous = own is None
    if continuous is not None and continuous != is_continuous and not isinstance(plant, tuple):
        raise ValueError(f"design: continuous={continuous} but the plant is "
                         f"{'continuous' if is_continuous else 'discrete'}")
    if is_continuous:
        if ts is None:
            raise ValueError("design: a continuous plant needs ts, the sample period")
        period = ts
    else:
        if ts is not None and abs(float(ts) - own) > 1e-12 * own:
            raise ValueError(f"design: ts = {ts} but the discrete plant samples every {own}")
        period = own
    if not isinstance(period, numbers.Real) or not np.isfinite(period) or period <= 0:
        raise ValueError(f"design: ts = {period!r} is not a positive sample period")
    return num, den, is_continuous, float(period)


def design(plant, ts: float | None = None, *, fwd: int, bwd: int,
           poles: Sequence[complex] | None = None, bandwidth: float | None = None,
           damping: float | None = None, controller: tuple[Sequence[float], Sequence[float]] | None = None,
           integral: bool = True, continuous: bool | None = None) -> Design:
    """The NPC loop for `plant` with forward delays up to `fwd` and backward
    delays up to `bwd` samples; see the module's text. A specification that
    cannot be met raises ValueError naming the argument and the rule."""
    from . import _native

    for name, value in (("fwd", fwd), ("bwd", bwd)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
            raise ValueError(f"design: {name} = {value!r} must be a count of samples (an int >= 0)")
    num, den, is_continuous, period = transfer_function(plant, ts, continuous)
    pairs = None if poles is None else [(complex(p).real, complex(p).imag) for p in poles]
    given = None if controller is None else (
        [float(c) for c in controller[0]], [float(d) for d in controller[1]])
    found = _native.design(
        is_continuous, num, den, period, int(fwd), int(bwd), poles=pairs,
        bandwidth=None if bandwidth is None else float(bandwidth),
        damping=None if damping is None else float(damping), controller=given,
        integral=bool(integral))
    p = found["parameters"]

    def coefficients(name: str) -> tuple[float, ...]:
        out = []
        while f"{name}[{len(out)}]" in p:
            out.append(p[f"{name}[{len(out)}]"])
        return tuple(out)

    model = PlantConfig(A=coefficients("A"), B=coefficients("B"), delay=int(p["delay"]))
    config = nominal_loop(model, coefficients("C"), coefficients("D"), int(p["N"]),
                          int(p["feedbackDelay"]), forward=random_delay(int(fwd), 1),
                          backward=random_delay(int(bwd), 2))
    return Design(
        config=dataclasses.replace(config, Ts=period),
        report=found["report"],
        nominal_poles=np.array([complex(re, im) for re, im in found["nominal_poles"]]),
        at_origin=found["at_origin"],
        constant_delays=found["constant_delays"],
        mss_radius=found["mss_radius"],
        jsr_lower=found["jsr_lower"],
        worst_case=found["worst_case"],
        step=found["step"],
        overshoot=found["overshoot"],
        settling_time=found["settling_time"],
    )
