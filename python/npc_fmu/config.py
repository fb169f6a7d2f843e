"""Loop configuration shared by the numpy reference and the fmpy master.

Every dataclass mirrors the parameters of one FMU (docs/semantics.md); its
`fmi_parameters()` gives them under the FMUs' exact variable names.
The paper's two examples (Section 4) are provided as ready-made configs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

POLY_LEN = 9  # A[0..8], B[0..8], C[0..8], D[0..8], y0[0..8]
PACKET_LEN = 33  # ctrl.u[0..32], in.x[0..32], out.x[0..32]
MEAS_LEN = 8  # meas.y[0..7]


def _array_parameters(name: str, values: Sequence[float]) -> dict[str, float]:
    if len(values) > POLY_LEN:
        raise ValueError(f"{name} has {len(values)} coefficients, at most {POLY_LEN} fit")
    padded = list(values) + [0.0] * (POLY_LEN - len(values))
    return {f"{name}[{i}]": float(v) for i, v in enumerate(padded)}


@dataclass(frozen=True)
class PlantConfig:
    """ArxPlant: A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t), y(-j) = y0[j]."""

    A: tuple[float, ...]
    B: tuple[float, ...]
    delay: int = 1
    y0: tuple[float, ...] = ()
    noise_std: float = 0.0
    seed: int = 0

    def fmi_parameters(self) -> dict[str, object]:
        return {
            **_array_parameters("A", self.A),
            **_array_parameters("B", self.B),
            "delay": self.delay,
            **_array_parameters("y0", self.y0),
            "noiseStd": self.noise_std,
            "seed": self.seed,
        }


@dataclass(frozen=True)
class GeneratorConfig:
    """NpcGenerator: model (A, B, d), nominal controller C u(t) = D e(t+d) (eq. (2)),
    horizon N, backward delay f and reference preview p."""

    A: tuple[float, ...]
    B: tuple[float, ...]
    delay: int
    C: tuple[float, ...]
    D: tuple[float, ...]
    N: int
    feedback_delay: int
    preview: int

    def fmi_parameters(self) -> dict[str, object]:
        return {
            **_array_parameters("A", self.A),
            **_array_parameters("B", self.B),
            "delay": self.delay,
            **_array_parameters("C", self.C),
            **_array_parameters("D", self.D),
            "N": self.N,
            "feedbackDelay": self.feedback_delay,
            "preview": self.preview,
        }


@dataclass(frozen=True)
class CompensatorConfig:
    """NpcCompensator: fallback 0 = hold the last applied u, 1 = last prediction u[N],
    2 = u_default."""

    N: int
    u_default: float = 0.0
    fallback: int = 0

    def fmi_parameters(self) -> dict[str, object]:
        return {"N": self.N, "uDefault": self.u_default, "fallback": self.fallback}


@dataclass(frozen=True)
class ChannelConfig:
    """NetworkDelay: uniform integer delays delay_min..delay_max (or a trace file)
    and independent drops."""

    delay_min: int = 0
    delay_max: int = 0
    drop_probability: float = 0.0
    seed: int = 0
    trace: str = ""

    def fmi_parameters(self) -> dict[str, object]:
        return {
            "delayMin": self.delay_min,
            "delayMax": self.delay_max,
            "dropProbability": self.drop_probability,
            "seed": self.seed,
            "trace": self.trace,
        }


@dataclass(frozen=True)
class LoopConfig:
    """The closed loop of eq. (27): plant, compensator, both channels, generator."""

    plant: PlantConfig
    generator: GeneratorConfig
    compensator: CompensatorConfig
    forward: ChannelConfig = field(default_factory=ChannelConfig)
    backward: ChannelConfig = field(default_factory=ChannelConfig)
    Ts: float = 1.0


Reference = Callable[[int], float] | Sequence[float] | np.ndarray | float


def reference_function(reference: Reference) -> Callable[[int], float]:
    """r(τ) as a function of the sample index: a callable is used as is, a constant
    is constant, an array gives r(τ) = reference[τ], held at its last value beyond."""
    if callable(reference):
        return lambda tau: float(reference(tau))
    values = np.atleast_1d(np.asarray(reference, dtype=float))
    if values.size == 0:
        raise ValueError("an empty reference array")
    return lambda tau: float(values[min(max(tau, 0), values.size - 1)])


def step_reference(at: int = 50, value: float = 1.0) -> Callable[[int], float]:
    """A step of height `value` at sample `at` (Example 1 uses a unit step)."""
    return lambda tau: value if tau >= at else 0.0


def nominal_loop(
    plant: PlantConfig,
    C: Sequence[float],
    D: Sequence[float],
    N: int = 0,
    feedback_delay: int = 0,
    forward: ChannelConfig | None = None,
    backward: ChannelConfig | None = None,
) -> LoopConfig:
    """NPC loop whose generator uses the plant itself as its model, preview = d + N
    (the setting in which the delays are fully compensated)."""
    return LoopConfig(
        plant=plant,
        generator=GeneratorConfig(
            A=plant.A,
            B=plant.B,
            delay=plant.delay,
            C=tuple(C),
            D=tuple(D),
            N=N,
            feedback_delay=feedback_delay,
            preview=plant.delay + N,
        ),
        compensator=CompensatorConfig(N=N),
        forward=forward or ChannelConfig(seed=1),
        backward=backward or ChannelConfig(seed=2),
    )


# Example 1 (Section 4.1): DC motor, eq. (36), with the PID controller (37).
DC_MOTOR = PlantConfig(A=(1.0, -1.088, 0.2369), B=(0.009201, 0.005709), delay=1)
DC_MOTOR_C = (1.0, -1.0)
DC_MOTOR_D = (0.5, 0.1, 0.16)

# Example 2 (Section 4.2): inverted pendulum, eq. (37), with controller (38),
# released from y(0) = 0.1, y(-1) = 0.
PENDULUM = PlantConfig(A=(1.0, -2.099, 1.0), B=(-0.005041, -0.005041), delay=1, y0=(0.1, 0.0))
PENDULUM_C = (1.0, 0.0683, 0.2201)
PENDULUM_D = (-5.6419, -4.1665, -2.8598)


def mismatched(config: LoopConfig, factor: float = 1.1) -> LoopConfig:
    """The loop with a model error: the plant's coefficients (all but a0) times
    `factor`, the generator's model left as it is."""
    plant = config.plant
    A = (plant.A[0], *(factor * a for a in plant.A[1:]))
    B = tuple(factor * b for b in plant.B)
    return replace(config, plant=replace(plant, A=A, B=B))


def constant_delay(k: int, seed: int) -> ChannelConfig:
    return ChannelConfig(delay_min=k, delay_max=k, seed=seed)


def random_delay(k_max: int, seed: int) -> ChannelConfig:
    return ChannelConfig(delay_min=0, delay_max=k_max, seed=seed)


def example1(case: str = "random") -> LoopConfig:
    """Example 1, `case` one of "delay-free" (Fig. 2), "constant" (25/25 samples,
    Fig. 3) or "random" (uniform 0..25 in both channels, Fig. 4).
    Delayed cases use N = f = 25 and preview d + N; use with step_reference(50)."""
    if case == "delay-free":
        return nominal_loop(DC_MOTOR, DC_MOTOR_C, DC_MOTOR_D)
    channels = {
        "constant": (constant_delay(25, 1), constant_delay(25, 2)),
        "random": (random_delay(25, 1), random_delay(25, 2)),
    }
    forward, backward = channels[case]
    return nominal_loop(DC_MOTOR, DC_MOTOR_C, DC_MOTOR_D, 25, 25, forward, backward)


def example2(case: str = "a", feedback_delay: int = 1) -> LoopConfig:
    """Example 2, `case` one of "delay-free" (Fig. 6), "a" (forward 2, backward 1
    constant), "b" (2 and 2 constant) or "c" (forward uniform 0..2, backward 0..1);
    reference 0.

    N = 2, the forward bound. One generator design serves the three cases, with
    f = 1: case a's backward delay and case c's bound. In case b the backward delay
    (2) then exceeds f and the loop is unstable, as the paper reports (errata 11);
    example2("b", feedback_delay=2) compensates that delay and is stable.
    """
    if case == "delay-free":
        return nominal_loop(PENDULUM, PENDULUM_C, PENDULUM_D)
    channels = {
        "a": (constant_delay(2, 1), constant_delay(1, 2)),
        "b": (constant_delay(2, 1), constant_delay(2, 2)),
        "c": (random_delay(2, 1), random_delay(1, 2)),
    }
    forward, backward = channels[case]
    return nominal_loop(PENDULUM, PENDULUM_C, PENDULUM_D, 2, feedback_delay, forward, backward)
