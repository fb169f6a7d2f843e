"""Loop configuration shared by the numpy reference and the fmpy master.

Every dataclass mirrors the parameters of one FMU (docs/semantics.md); its
`fmi_parameters()` gives them under the FMUs' exact variable names, and
`with_(name=value, ...)` gives a copy with some fields changed.
The paper's two examples (Section 4) are provided as ready-made configs.
Times are in samples unless a name says otherwise (`Ts` is in seconds).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields, is_dataclass, replace

import numpy as np

POLY_LEN = 9  # A[0..8], B[0..8], C[0..8], D[0..8], y0[0..8]


class Changeable:
    """`with_(**changes)`: a copy with the named fields changed. A field of a part
    is named part_field: `loop.with_(forward_seed=3, generator_N=10)`."""

    def with_(self, **changes):
        own = {f.name for f in fields(self)}
        direct: dict[str, object] = {}
        nested: dict[str, dict[str, object]] = {}
        for key, value in changes.items():
            if key in own:
                direct[key] = value
                continue
            part = next((p for p in own if key.startswith(p + "_") and key[len(p) + 1 :]
                         in self._part_fields(p)), None)
            if part is None:
                raise TypeError(self._unknown_field(key))
            nested.setdefault(part, {})[key[len(part) + 1 :]] = value
        for part, part_changes in nested.items():
            direct[part] = direct.get(part, getattr(self, part)).with_(**part_changes)
        return replace(self, **direct)

    def _part_fields(self, name: str) -> list[str]:
        value = getattr(self, name)
        return [f.name for f in fields(value)] if is_dataclass(value) else []

    def _unknown_field(self, key: str) -> str:
        valid = [f.name for f in fields(self)]
        valid += [f"{p}_{n}" for p in list(valid) for n in self._part_fields(p)]
        similar = [name for name in valid if name.endswith("_" + key)]
        hint = f" (did you mean {', '.join(similar)}?)" if similar else ""
        return f"{type(self).__name__} has no field {key!r}{hint}; its fields: {', '.join(valid)}"


def _is_count(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _check_types(config) -> None:
    """TypeError naming the first field whose value is not of its type:
    counts are integers (not bools), numbers real, coefficients sequences of
    real numbers, flags bools, names str."""
    for f in fields(config):
        value = getattr(config, f.name)
        kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        where = f"{type(config).__name__}.{f.name}"
        real = lambda v: isinstance(v, numbers.Real) and not isinstance(v, bool)  # noqa: E731
        if kind == "int" and not _is_count(value):
            raise TypeError(f"{where} is an integer, not {value!r}")
        if kind == "float" and not real(value):
            raise TypeError(f"{where} is a real number, not {value!r}")
        if kind == "bool" and not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{where} is True or False, not {value!r}")
        if kind == "str" and not isinstance(value, str):
            raise TypeError(f"{where} is a str, not {value!r}")
        if kind.startswith("tuple") and (isinstance(value, str) or not isinstance(value, Sequence)
                                         and not isinstance(value, np.ndarray)
                                         or not all(real(v) for v in value)):
            raise TypeError(f"{where} is a sequence of real numbers, not {value!r}")


class Checked:
    """Dataclasses whose field types are checked when made."""

    def __post_init__(self):
        _check_types(self)


def _array_parameters(name: str, values: Sequence[float]) -> dict[str, float]:
    if len(values) > POLY_LEN:
        raise ValueError(f"{name} has {len(values)} coefficients, at most {POLY_LEN} fit")
    padded = list(values) + [0.0] * (POLY_LEN - len(values))
    return {f"{name}[{i}]": float(v) for i, v in enumerate(padded)}


@dataclass(frozen=True)
class PlantConfig(Checked, Changeable):
    """ArxPlant: A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t).

    A, B: coefficients of z^0, z^-1, ... (at most 9); delay: d >= 1 [samples];
    y0: y(0), y(-1), ... before the loop starts; noise_std: standard deviation of
    the white noise e(t) (0: none); seed: its random stream."""

    A: tuple[float, ...]
    B: tuple[float, ...]
    delay: int = 1
    y0: tuple[float, ...] = ()
    noise_std: float = 0.0
    seed: int = 0

    def fmi_parameters(self) -> dict[str, object]:
        """The FMU's parameters by variable name (arrays padded with zeros)."""
        return {
            **_array_parameters("A", self.A),
            **_array_parameters("B", self.B),
            "delay": self.delay,
            **_array_parameters("y0", self.y0),
            "noiseStd": self.noise_std,
            "seed": self.seed,
        }


@dataclass(frozen=True)
class GeneratorConfig(Checked, Changeable):
    """NpcGenerator: the control prediction generator (Section 2.2).

    A, B, delay: its model of the plant (coefficients of z^0, z^-1, ...; d in
    samples); C, D: the nominal controller C u(t) = D e(t+d) (eq. (2)); N: the
    horizon, predictions u(t..t+N|t) per packet [samples]; feedback_delay: f, the
    backward delay the design compensates [samples]; preview: p, the generator
    receives r(t + p) [samples] (d + N for exact compensation)."""

    A: tuple[float, ...]
    B: tuple[float, ...]
    delay: int
    C: tuple[float, ...]
    D: tuple[float, ...]
    N: int
    feedback_delay: int
    preview: int

    def __post_init__(self):
        super().__post_init__()
        if not self.C or self.C[0] == 0:
            raise ValueError(f"GeneratorConfig.C = {self.C!r}: C[0] must not be 0 (the "
                             "controller C u = D e solves for u(t) through C[0])")

    def fmi_parameters(self) -> dict[str, object]:
        """The FMU's parameters by variable name (arrays padded with zeros)."""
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
class CompensatorConfig(Checked, Changeable):
    """NpcCompensator: applies u(t|s) of the newest control packet s (eq. (23)).

    N: the horizon of the packets [samples]; when no packet covers t (starved):
    fallback 0 holds the last applied u, 1 applies the newest packet's u[N],
    2 applies u_default (also the u before any packet). compensate=False: plain
    networked control, the newest packet's u(s|s) whatever its age (starved
    only before the first packet)."""

    N: int
    u_default: float = 0.0
    fallback: int = 0
    compensate: bool = True

    def fmi_parameters(self) -> dict[str, object]:
        """The FMU's parameters by variable name."""
        return {"N": self.N, "uDefault": self.u_default, "fallback": self.fallback,
                "compensate": self.compensate}


@dataclass(frozen=True)
class ChannelConfig(Checked, Changeable):
    """NetworkDelay: one channel. Each packet is delayed by an integer drawn
    uniformly from delay_min..delay_max [samples] (or the next entry of the
    `trace` file) and lost with probability drop_probability; seed: the random
    stream."""

    delay_min: int = 0
    delay_max: int = 0
    drop_probability: float = 0.0
    seed: int = 0
    trace: str = ""

    def fmi_parameters(self) -> dict[str, object]:
        """The FMU's parameters by variable name."""
        return {
            "delayMin": self.delay_min,
            "delayMax": self.delay_max,
            "dropProbability": self.drop_probability,
            "seed": self.seed,
            "trace": self.trace,
        }


@dataclass(frozen=True)
class LoopConfig(Changeable):
    """The closed loop of eq. (27): plant, compensator, forward channel (controls,
    generator -> compensator), backward channel (measurements, compensator ->
    generator), generator; Ts: the sample period [s]."""

    plant: PlantConfig
    generator: GeneratorConfig
    compensator: CompensatorConfig
    forward: ChannelConfig = field(default_factory=ChannelConfig)
    backward: ChannelConfig = field(default_factory=ChannelConfig)
    Ts: float = 1.0

    def with_(self, model: str = "follow", **changes) -> LoopConfig:
        """A copy with the named fields changed, keeping one horizon, one
        model and one preview: a new `generator_N` or `compensator_N` sets
        both N (and the preview d + N if it was that); a new `plant_A`,
        `plant_B` or `plant_delay` carries to the generator's model where the
        two agreed. Naming both sides in one call, or `model="keep"` (the
        plant changes, the generator's model stays: a model error), makes a
        deliberate mismatch."""
        if model not in ("follow", "keep"):
            raise ValueError(f"with_: model={model!r}: 'follow' (the generator's model follows "
                             "the plant) or 'keep' (a deliberate model error)")
        derived: dict[str, object] = {}
        if model == "follow":
            for name in ("A", "B", "delay"):
                ours = f"plant_{name}"
                if ours in changes and f"generator_{name}" not in changes and (
                        getattr(self.plant, name) == getattr(self.generator, name)):
                    derived[f"generator_{name}"] = changes[ours]
        horizon = changes.get("generator_N", changes.get("compensator_N"))
        if horizon is not None:
            for name in ("generator_N", "compensator_N"):
                derived.setdefault(name, horizon)
        generator = self.generator
        if "generator_preview" not in changes and generator.preview == generator.delay + generator.N:
            delay = changes.get("generator_delay", derived.get("generator_delay", generator.delay))
            n = derived.get("generator_N", generator.N)
            if (delay, n) != (generator.delay, generator.N) and _is_count(delay) and _is_count(n):
                derived["generator_preview"] = delay + n
        return Changeable.with_(self, **(derived | changes))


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


@dataclass(frozen=True)
class StepReference:
    """r(τ) = value from sample `at` on, 0 before."""

    at: int
    value: float = 1.0

    def __call__(self, tau: int) -> float:
        return self.value if tau >= self.at else 0.0


def step_reference(at: int, value: float = 1.0) -> StepReference:
    """A step of height `value` at sample `at`: r(τ) = value for τ >= at, else 0.
    Example 1 uses step_reference(50) in 200 samples."""
    if not isinstance(at, numbers.Integral):
        raise TypeError(f"step_reference: at is the sample of the step, an integer, not {at!r}")
    return StepReference(int(at), float(value))


MAX_SAMPLES = 10_000_000
"""The most samples (times communication steps per sample) a run takes, as the
harness's --max-samples: a run's result is built in memory, 100 bytes a sample."""


def sample_count(function: str, name: str, value: object, per_sample: int = 1) -> int:
    """`value` as a number of samples for `function`'s argument `name`: an
    integer (not a bool) in 1..MAX_SAMPLES, times `per_sample` steps each;
    TypeError or ValueError naming the argument and the rule otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{function}: {name} is a number of samples, an integer, not {value!r}")
    if not 1 <= value * per_sample <= MAX_SAMPLES:
        steps = f" times {per_sample} steps per sample" if per_sample > 1 else ""
        raise ValueError(f"{function}: {name} = {value!r}{steps} is outside 1..{MAX_SAMPLES}")
    return int(value)


def constant_reference_warning(config: LoopConfig, steps: int, reference: Reference) -> str | None:
    """Why the run would show little, or None: the reference is 0 at every
    sample 0..steps-1 and nothing else moves the loop (the plant starts at rest,
    y0 = 0, and has no noise; a constant r != 0 moves it from rest). Says whether the generator, which receives
    r(t + preview), sees a change within the run."""
    r_of = reference_function(reference)
    plant = config.plant
    recorded = {r_of(t) for t in range(steps)}
    if len(recorded) > 1 or any(plant.y0) or plant.noise_std:
        return None
    (value,) = recorded
    if value != 0.0:
        # A constant r != 0 from a plant at rest: the loop moves to it.
        return None
    preview = config.generator.preview
    seen = next((t for t in range(steps) if r_of(t + preview) != value), None)
    text = (
        f"the reference never changes inside the run: r(t) = {value:g} at every sample "
        f"0..{steps - 1} ({reference!r}), and the plant starts at rest without noise"
    )
    if seen is not None:
        text += f"; only the generator, receiving r(t + {preview}), sees a change, from sample {seen}"
    elif value == 0.0:
        text += ", so y and u stay 0"
    return text + f"; for a step inside the run give step_reference(at) with 0 < at < {steps}"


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
    (the setting in which the delays are fully compensated): C, D the nominal
    controller (2), N the horizon and feedback_delay f [samples], forward and
    backward the channels (default: no delay, seeds 1 and 2)."""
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
    """The loop with a model error: the plant's coefficients a1.., b0.. times
    `factor` (a0 kept), the generator's model left as it is. factor = 1.1 is
    10 % model error; 1.0 gives the loop unchanged."""
    plant = config.plant
    A = (plant.A[0], *(factor * a for a in plant.A[1:]))
    B = tuple(factor * b for b in plant.B)
    return config.with_(plant_A=A, plant_B=B, model="keep")


def constant_delay(k: int, seed: int) -> ChannelConfig:
    """A channel delaying every packet by k samples (seed: its drop stream)."""
    return ChannelConfig(delay_min=k, delay_max=k, seed=seed)


def random_delay(k_max: int, seed: int) -> ChannelConfig:
    """A channel delaying each packet by 0..k_max samples, uniform, from `seed`."""
    return ChannelConfig(delay_min=0, delay_max=k_max, seed=seed)


def _example(
    title: str,
    plant: PlantConfig,
    controller: tuple[Sequence[float], Sequence[float]],
    design: tuple[int, int],
    channels: dict[str, tuple[ChannelConfig, ChannelConfig]],
    case: str,
) -> LoopConfig:
    """The loop of `case`: "delay-free" is NPC with N = f = 0 and no delays, any
    other names its (forward, backward) channels and uses design (N, f)."""
    if case == "delay-free":
        return nominal_loop(plant, *controller)
    if case not in channels:
        valid = ", ".join(repr(name) for name in ["delay-free", *channels])
        raise ValueError(f"{title} has no case {case!r}; its cases: {valid}")
    return nominal_loop(plant, *controller, *design, *channels[case])


def example1(case: str = "random", **changes) -> LoopConfig:
    """Example 1 (Section 4.1): the DC motor (36) under the PID controller (37).

    case: "delay-free" (Fig. 2: N = f = 0, no delays), "constant" (Fig. 3: 25
    samples in both channels) or "random" (Fig. 4: uniform 0..25 per packet in
    both channels); the delayed cases use N = f = 25 and preview d + N = 26.
    `changes` are passed to `LoopConfig.with_`, e.g. forward_seed=3.
    The paper's run: 200 samples, step_reference(50)."""
    channels = {
        "constant": (constant_delay(25, 1), constant_delay(25, 2)),
        "random": (random_delay(25, 1), random_delay(25, 2)),
    }
    controller = (DC_MOTOR_C, DC_MOTOR_D)
    return _example("Example 1", DC_MOTOR, controller, (25, 25), channels, case).with_(**changes)


def example2(case: str = "a", feedback_delay: int = 1, **changes) -> LoopConfig:
    """Example 2 (Section 4.2): the inverted pendulum (37) under controller (38),
    released from y(0) = 0.1, y(-1) = 0; reference 0.

    case: "delay-free" (Fig. 6), "a" (Fig. 7: forward 2, backward 1, constant),
    "b" (Fig. 8: forward 2, backward 2, constant) or "c" (Fig. 9: forward
    uniform 0..2, backward 0..1). N = 2, the forward bound, and one generator
    design serves the three cases: feedback_delay f = 1, case a's backward delay
    and case c's bound. In case b the backward delay (2) then exceeds f and the
    loop is unstable, as the paper reports (errata 11); example2("b",
    feedback_delay=2) compensates that delay and is stable. `changes` are passed
    to `LoopConfig.with_`."""
    channels = {
        "a": (constant_delay(2, 1), constant_delay(1, 2)),
        "b": (constant_delay(2, 1), constant_delay(2, 2)),
        "c": (random_delay(2, 1), random_delay(1, 2)),
    }
    design = (2, feedback_delay)
    controller = (PENDULUM_C, PENDULUM_D)
    return _example("Example 2", PENDULUM, controller, design, channels, case).with_(**changes)
