"""The exact moments of a loop under its channels' random delays, without
Monte Carlo: what `harness moments` computes (docs/stability.md, "Mean-square
stability under random delays"), through the native extension.

    from npc_fmu import example1, step_reference
    from npc_fmu.exact import moments
    m = moments(example1("random"), 200, step_reference(50))
    m["y_mean"], m["y_std"], m["expected_sse"], m["mss_radius"]
"""

from __future__ import annotations

import numbers
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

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
    from . import _native

    if not isinstance(config, LoopConfig):
        raise TypeError(f"moments: config must be a LoopConfig, not {type(config).__name__}")
    steps = sample_count("moments", "steps", steps)
    bundle = SystemBundle.of(config, steps, reference, fmu_dir)
    with tempfile.TemporaryDirectory(prefix="npc-moments-") as folder:
        ssp, csv = bundle.write(folder)
        return _native.moments(str(ssp), input=str(csv),
                                      stop_time=(steps - 1) * config.Ts, error=error)


def constant_delays(config: LoopConfig, forward: Sequence[int], backward: Sequence[int],
                    fmu_dir: str | Path | None = None) -> np.ndarray:
    """Eq. (29), the paper's fixed-delay criterion: the largest pole modulus
    of `config`'s loop with a constant forward delay k and backward delay f,
    the generator designed for f (feedbackDelay = f, N raised to k), for k in
    `forward` (rows) and f in `backward` (columns); below 1 the loop is
    stable (the paper's Fig. 5). What `harness stability --fwd --bwd`
    computes; a grid beyond its bounds raises ValueError naming them."""
    from . import _native

    if not isinstance(config, LoopConfig):
        raise TypeError(f"constant_delays: config must be a LoopConfig, not {type(config).__name__}")
    delays = {"forward": list(forward), "backward": list(backward)}
    for name, values in delays.items():
        if not values:
            raise ValueError(f"constant_delays: {name} holds no delay")
        for k in values:
            if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 0:
                raise ValueError(f"constant_delays: {name} delay {k!r} is not a number of samples >= 0")
    bundle = SystemBundle.of(config, 1, 0.0, fmu_dir)
    with tempfile.TemporaryDirectory(prefix="npc-grid-") as folder:
        ssp, _ = bundle.write(folder)
        return _native.constant_delays(str(ssp), delays["forward"], delays["backward"])
