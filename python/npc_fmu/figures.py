"""The paper's simulation figures, run through the FMUs by the fmpy master.

    python -m npc_fmu.figures --out DIR [--fmu-dir FMUS]

writes DIR/fig2.png ... fig4.png (Example 1, DC motor: delay-free, 25-sample
constant delays in both channels, random delays 0..25 in both channels) and
DIR/fig6.png ... fig9.png (Example 2, pendulum: delay-free, cases a, b, c),
each with the delay-free response overlaid, and prints (and writes to
DIR/deviations.txt) the largest deviation max_t |y(t) - y_free(t)| per figure.

The delay-free response is the paper's loop "without network": the plant under
the nominal controller (2), computed directly by `nominal_response`, sharing
no code with the FMUs or the NPC reference. Figs. 2 and 6 (the NPC FMUs with
no delays) therefore check that NPC reduces to the nominal controller.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config import (
    LoopConfig,
    PlantConfig,
    Reference,
    example1,
    example2,
    reference_function,
    step_reference,
)
from .loop import run_loop

DEFAULT_FMU_DIR = Path(__file__).resolve().parents[2] / "out" / "fmus"
EXAMPLE1_STEPS = 200  # unit step at sample 50
EXAMPLE2_STEPS = 400  # the pendulum loop is slow: it settles over some 500 samples


@dataclass(frozen=True)
class Scenario:
    """One of the paper's figures: a loop, its length and its reference."""

    number: int
    title: str
    config: LoopConfig
    steps: int
    reference: Reference


def scenarios() -> list[Scenario]:
    """Figs. 2-4 and 6-9 of Section 4, with the configs of config.py
    (Example 2: one generator design, N = 2, f = 1, for the three cases)."""
    step = step_reference(50)
    dc_motor = [
        (2, "delay-free", "Example 1 (DC motor), no network delay"),
        (3, "constant", "Example 1, 25-sample constant delays, both channels"),
        (4, "random", "Example 1, random delays 0..25, both channels"),
    ]
    pendulum = [
        (6, "delay-free", "Example 2 (pendulum), no network delay"),
        (7, "a", "Example 2 case a: forward 2, backward 1 constant"),
        (8, "b", "Example 2 case b: forward 2, backward 2 constant"),
        (9, "c", "Example 2 case c: forward 0..2, backward 0..1 random"),
    ]
    return [
        *(Scenario(n, title, example1(case), EXAMPLE1_STEPS, step) for n, case, title in dc_motor),
        *(Scenario(n, title, example2(case), EXAMPLE2_STEPS, 0.0) for n, case, title in pendulum),
    ]


def _coefficients(p: Sequence[float]) -> np.ndarray:
    p = np.trim_zeros(np.asarray(p, dtype=float), "b")
    return p if p.size else np.zeros(1)


def nominal_response(
    plant: PlantConfig, C: Sequence[float], D: Sequence[float], steps: int, reference: Reference
) -> tuple[np.ndarray, np.ndarray]:
    """(y, u) for samples 0..steps-1 of the delay-free loop: the noise-free plant
    A y(t) = z^-d B u(t) (y(-j) = y0[j]) under the nominal controller (2),

        C u(t) = D e(t+d),   e(t+d) = r(t+d) - y(t+d),

    where, the controller's model being the plant, the prediction ŷ(t+d|t) of (2)
    is the output y(t+d) itself (errata 9). y(t+d) depends on u(t) through b0/a0,
    so u(t) = [d0 (r(t+d) - y⁰(t+d)) + Σ_{l>=1} (d_l e(t+d-l) - c_l u(t-l))] / (c0 + d0 b0/a0),
    y⁰(t+d) being y(t+d) with u(t) = 0. The controller starts at sample 0 at rest:
    u(τ) = 0 for τ < 0 and the errors of predictions it would have made before,
    e(k) for k < d, are 0.
    """
    A, B, C, D = (_coefficients(p) for p in (plant.A, plant.B, C, D))
    d = plant.delay
    r = reference_function(reference)
    y = {-j: float(value) for j, value in enumerate(plant.y0)}
    y.setdefault(0, 0.0)
    u: dict[int, float] = {}
    e: dict[int, float] = {}

    def output(k: int) -> float:
        """a0 y(k) = Σ b_j u(k-d-j) - Σ_{j>=1} a_j y(k-j), for k >= 1."""
        acc = 0.0
        for j, b in enumerate(B):
            acc += b * u.get(k - d - j, 0.0)
        for j in range(1, A.size):
            acc -= A[j] * y.get(k - j, 0.0)
        return acc / A[0]

    for k in range(1, d):  # outputs before u(0) can act
        y[k] = output(k)
    gain = C[0] + D[0] * B[0] / A[0]
    for t in range(steps):
        u[t] = 0.0  # for y⁰(t+d)
        unforced = output(t + d)
        past = sum(D[l] * e.get(t + d - l, 0.0) for l in range(1, D.size))
        past -= sum(C[l] * u.get(t - l, 0.0) for l in range(1, C.size))
        u[t] = (D[0] * (r(t + d) - unforced) + past) / gain
        y[t + d] = output(t + d)
        e[t + d] = r(t + d) - y[t + d]
    return np.array([y[t] for t in range(steps)]), np.array([u[t] for t in range(steps)])


@dataclass(frozen=True)
class Deviation:
    """A figure's largest deviation from the delay-free response."""

    number: int
    title: str
    largest: float  # max_t |y(t) - y_free(t)|
    at: int  # the sample where it occurs


def _plot(scenario: Scenario, result: np.ndarray, y_free: np.ndarray, u_free: np.ndarray, path: Path):
    # The object-oriented API: no pyplot, so no global backend or figure state.
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.0, 5.0))
    # Fixed margins: a layout engine would draw every figure twice.
    figure.subplots_adjust(left=0.11, right=0.97, top=0.93, bottom=0.1, hspace=0.08)
    y_ax, u_ax = figure.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    t = np.arange(scenario.steps)
    y_ax.plot(t, result["r"], "k:", label="r")
    y_ax.plot(t, y_free, "C7", linestyle="--", linewidth=2.5, label="delay-free")
    y_ax.plot(t, result["y"], "C0", label="y (FMUs)")
    y_ax.set_ylabel("y")
    y_ax.legend(loc="best")
    y_ax.set_title(f"Fig. {scenario.number}. {scenario.title}")
    u_ax.step(t, u_free, "C7", where="post", linestyle="--", linewidth=2.5, label="delay-free")
    u_ax.step(t, result["u"], "C1", where="post", label="u (FMUs)")
    u_ax.set_ylabel("u")
    u_ax.set_xlabel("sample")
    u_ax.legend(loc="best")
    figure.savefig(path, dpi=100)


def make_figures(fmu_dir: str | Path, out: str | Path) -> list[Deviation]:
    """Run every scenario through the FMUs in `fmu_dir`, write out/figN.png,
    and return each figure's largest deviation from the delay-free response."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    deviations = []
    for scenario in scenarios():
        config = scenario.config
        result = run_loop(fmu_dir, config, scenario.steps, scenario.reference)
        y_free, u_free = nominal_response(
            config.plant, config.generator.C, config.generator.D, scenario.steps, scenario.reference
        )
        gap = np.abs(result["y"] - y_free)
        at = int(np.argmax(gap))
        deviations.append(Deviation(scenario.number, scenario.title, float(gap[at]), at))
        _plot(scenario, result, y_free, u_free, out / f"fig{scenario.number}.png")
    return deviations


def format_table(deviations: Sequence[Deviation]) -> str:
    """One line per figure: number, title, max |y - y_free| and its sample."""
    width = max(len(d.title) for d in deviations)
    lines = [f"{'figure':<8}{'scenario':<{width}}  {'max|y - y_free|':>15}  {'at sample':>9}"]
    for d in deviations:
        lines.append(f"{'Fig. ' + str(d.number):<8}{d.title:<{width}}  {d.largest:>15.3e}  {d.at:>9}")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m npc_fmu.figures", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--out", required=True, type=Path, help="directory for the PNGs and deviations.txt"
    )
    parser.add_argument(
        "--fmu-dir", type=Path, default=Path(os.environ.get("NPC_FMU_DIR", DEFAULT_FMU_DIR)),
        help="directory holding the four FMUs (default: $NPC_FMU_DIR, else <repo>/out/fmus)",
    )
    args = parser.parse_args(argv)
    table = format_table(make_figures(args.fmu_dir, args.out))
    (args.out / "deviations.txt").write_text(table)
    print(table, end="")


if __name__ == "__main__":
    main()
