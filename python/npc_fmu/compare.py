"""Compare two closed-loop runs (RESULT_DTYPE rows) sample by sample."""

from __future__ import annotations

import numpy as np

# Within one sample, the order in which the loop computes the quantities.
DEPENDENCY_ORDER = (
    "time", "r", "y",
    "bwd_stamp", "bwd_arrived", "bwd_sent", "bwd_delivered", "bwd_dropped", "bwd_superseded",
    "r_gen", "u_gen",
    "fwd_stamp", "fwd_arrived", "fwd_sent", "fwd_delivered", "fwd_dropped", "fwd_superseded",
    "age", "starved", "u",
)


def first_difference(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> str | None:
    """None when the runs agree, else where they first differ: the earliest sample,
    and the first quantity in dependency order at that sample.

    Integers and booleans must be equal. Reals must agree to `tol` times the
    larger of 1 and the magnitude the signal has reached so far: absolute for
    signals of order 1, relative for growing (unstable) ones.
    """
    if a.shape != b.shape:
        return f"lengths differ: {a.shape} vs {b.shape}"
    first: tuple[int, int, str] | None = None
    for rank, name in enumerate(DEPENDENCY_ORDER):
        x, y = a[name], b[name]
        if x.dtype.kind == "f":
            scale = np.maximum.accumulate(np.maximum(np.abs(x), np.abs(y)))
            bad = ~(np.abs(x - y) <= tol * np.maximum(scale, 1.0))
        else:
            bad = x != y
        if bad.any():
            t = int(np.argmax(bad))
            if first is None or (t, rank) < first[:2]:
                first = (t, rank, name)
    if first is None:
        return None
    t, _, name = first
    return f"sample {t}: {name} differs first: {a[name][t]!r} vs {b[name][t]!r}"
