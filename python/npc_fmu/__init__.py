"""Networked predictive control (Liu, Mu, Rees, Chai, IFAC 2005): a numpy
reference implementation and an fmpy co-simulation master for the NPC FMUs.

    from npc_fmu import example1, plot, run_loop, step_reference
    result = run_loop(example1("random"), steps=200, reference=step_reference(50))
    plot(result).savefig("example1.png")
"""

from .config import (
    ChannelConfig,
    CompensatorConfig,
    GeneratorConfig,
    LoopConfig,
    PlantConfig,
    example1,
    example2,
    mismatched,
    nominal_loop,
    step_reference,
)
from .loop import ConstantReferenceWarning, run_loop
from .plotting import plot
from .reference import RESULT_DTYPE, simulate_loop

__all__ = [
    "ChannelConfig",
    "CompensatorConfig",
    "ConstantReferenceWarning",
    "GeneratorConfig",
    "LoopConfig",
    "PlantConfig",
    "RESULT_DTYPE",
    "example1",
    "example2",
    "mismatched",
    "nominal_loop",
    "plot",
    "run_loop",
    "simulate_loop",
    "step_reference",
]
