"""Networked predictive control (Liu, Mu, Rees, Chai, IFAC 2005): a numpy
reference implementation and an fmpy co-simulation master for the NPC FMUs."""

from .config import (
    ChannelConfig,
    CompensatorConfig,
    GeneratorConfig,
    LoopConfig,
    PlantConfig,
    example1,
    example2,
    step_reference,
)
from .reference import RESULT_DTYPE, simulate_loop

__all__ = [
    "ChannelConfig",
    "CompensatorConfig",
    "GeneratorConfig",
    "LoopConfig",
    "PlantConfig",
    "RESULT_DTYPE",
    "example1",
    "example2",
    "simulate_loop",
    "step_reference",
]
