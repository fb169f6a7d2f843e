"""Closed-loop cases run both by the fmpy master and by the numpy reference."""

import dataclasses

from npc_fmu.config import (
    ChannelConfig,
    CompensatorConfig,
    GeneratorConfig,
    LoopConfig,
    example1,
    example2,
    mismatched,
    step_reference,
)


def rough_network(fallback: int) -> LoopConfig:
    """Everything at once: model mismatch, plant noise, drops in both channels and
    forward delays beyond a short horizon, so the compensator starves and falls back."""
    config = mismatched(example1("random"))
    generator = dataclasses.replace(config.generator, N=5, feedback_delay=4, preview=6)
    return dataclasses.replace(
        config,
        plant=dataclasses.replace(config.plant, noise_std=0.01, seed=-7),
        generator=generator,
        compensator=CompensatorConfig(N=5, u_default=0.2, fallback=fallback),
        forward=ChannelConfig(delay_min=0, delay_max=12, drop_probability=0.3, seed=11),
        backward=ChannelConfig(delay_min=1, delay_max=6, drop_probability=0.3, seed=12),
    )


# A generator with a0, c0 != 1, d = 2 and a preview short of d + N.
RANDOM_MODEL = GeneratorConfig(
    A=(0.8, -0.3, 0.1, 0.05),
    B=(0.5, -0.2, 0.1),
    delay=2,
    C=(1.2, -0.4, 0.1),
    D=(0.7, 0.2, -0.1, 0.05),
    N=5,
    feedback_delay=3,
    preview=4,  # less than d + N: the reference is held beyond t + p
)

STEP = step_reference(50)

CASES = {
    "example1-random": (example1("random"), 200, STEP),
    "example1-constant": (example1("constant"), 200, STEP),
    "example2-a": (example2("a"), 200, 0.0),
    "example2-b": (example2("b"), 200, 0.0),
    "example2-c": (example2("c"), 200, 0.0),
    "mismatch-random": (mismatched(example1("random")), 200, STEP),
    **{f"rough-fallback{k}": (rough_network(k), 150, STEP) for k in (0, 1, 2)},
}
