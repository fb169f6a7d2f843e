"""The exact moments of a loop under its channels' random delays, without
Monte Carlo: what `harness moments` computes (docs/stability.md, "Mean-square
stability under random delays"), through the native extension.

    from npc_fmu import example1, step_reference
    from npc_fmu.exact import moments
    m = moments(example1("random"), 200, step_reference(50))
    m["y_mean"], m["y_std"], m["expected_sse"], m["mss_radius"]
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from .config import LoopConfig, Reference, sample_count
from .system import SystemBundle


def moments(config: LoopConfig, steps: int, reference: Reference = 0.0,
            fmu_dir: str | Path | None = None, error: str | None = None) -> dict:
    """The exact per-sample mean and standard deviation of y (`y_mean`,
    `y_std`), u and the error (`error` as `harness sweep --error`; default
    `plant.y:gen.r@preview`) over samples 0..steps-1, as NumPy arrays, with
    `expected_sse`, `mss_radius` and, for a noisy plant, the stationary
    variance of y. What the model cannot represent raises ValueError naming
    it."""
    import npc_fmu_native

    if not isinstance(config, LoopConfig):
        raise TypeError(f"moments: config must be a LoopConfig, not {type(config).__name__}")
    steps = sample_count("moments", "steps", steps)
    bundle = SystemBundle.of(config, steps, reference, fmu_dir)
    with tempfile.TemporaryDirectory(prefix="npc-moments-") as folder:
        ssp, csv = bundle.write(folder)
        return npc_fmu_native.moments(str(ssp), input=str(csv),
                                      stop_time=(steps - 1) * config.Ts, error=error)
