"""The paper's simulation figures, run through the FMUs by the fmpy master.

    python -m npc_fmu.figures --out DIR [--fmu-dir FMUS]

writes DIR/fig2.png ... fig4.png (Example 1, DC motor: no delay, 25-sample
constant delays, random delays 0..25) and DIR/fig6.png ... fig9.png (Example 2,
pendulum: no delay, cases a, b, c), each with a caption computed from its data,
and prints the captions (also written to DIR/captions.txt).

Every figure shows y with r, u, and the network (the age of the applied control
packet, of the newest measurement at the generator, the starved samples),
against the nominal loop: the plant under the nominal controller (2) without
network, computed directly by `nominal_response`, sharing no code with the FMUs
or the NPC reference. `figure_data(number)` returns the data behind a figure and
its caption; `draw(data)` draws it.
"""

from __future__ import annotations

import argparse
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config import (
    ChannelConfig,
    LoopConfig,
    PlantConfig,
    Reference,
    StepReference,
    example1,
    example2,
    reference_function,
    step_reference,
)
from .invocations import record_invocation
from .loop import run_loop
from .plotting import draw_run, measurement_age, start_up_samples

EXAMPLE1_STEPS = 200  # the unit step at sample 50
EXAMPLE2_STEPS = 1000  # long enough for the slow nominal loop to settle (see Fig. 6's caption)
LAW_TOLERANCE = 1e-9  # |C u(t) - D e(t+d)| below which u obeys the nominal law (2)
SETTLED_FRACTION = 0.05  # settled: |y| within 5 % of its peak from then on


@dataclass(frozen=True)
class Scenario:
    """One of the paper's figures: its caption in the paper, the example in
    words, and its runs, (label, loop) each; a label only when there are two.
    `settling`: the caption says how long the nominal loop takes to settle."""

    number: int
    title: str
    example: str
    runs: tuple[tuple[str, LoopConfig], ...]
    steps: int
    reference: Reference
    settling: bool = False


def scenarios() -> dict[int, Scenario]:
    """Figs. 2-4 and 6-9 of Section 4 with the configs of config.py; Fig. 8 also
    runs case b with the generator designed for its backward delay, f = 2."""
    motor = ("Example 1: DC motor (36) under the PID controller (37)", EXAMPLE1_STEPS,
             step_reference(50))
    pendulum = ("Example 2: inverted pendulum (37) under controller (38)", EXAMPLE2_STEPS, 0.0)
    figures = [
        (2, "The step response without network delay", motor, [("", example1("delay-free"))]),
        (3, "The step response with 25-step constant network delay in both channels", motor,
         [("", example1("constant"))]),
        (4, "The step response with random network delay within 25 steps in both channels",
         motor, [("", example1("random"))]),
        (6, "Output response for the system without forward and backward time delay",
         pendulum, [("", example2("delay-free"))]),
        (7, "Output response for Case a)", pendulum, [("", example2("a"))]),
        (8, "Output response for Case b)", pendulum,
         [("the paper's design, f = 1 (as for cases a and c)", example2("b")),
          ("designed for the backward delay, f = 2", example2("b", feedback_delay=2))]),
        (9, "Output response for Case c)", pendulum, [("", example2("c"))]),
    ]
    return {
        number: Scenario(number, title, example, tuple(runs), steps, reference,
                         settling=number == 6)  # the paper calls Fig. 6 acceptable
        for number, title, (example, steps, reference), runs in figures
    }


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


def nominal_poles(plant: PlantConfig, C: Sequence[float], D: Sequence[float]) -> np.ndarray:
    """The poles of the nominal loop, the roots of C A + D B in z (errata 9)."""
    A, B, C, D = (_coefficients(p) for p in (plant.A, plant.B, C, D))
    width = max(C.size + A.size, D.size + B.size) - 1
    characteristic = np.zeros(width)
    characteristic[: C.size + A.size - 1] += np.convolve(C, A)
    characteristic[: D.size + B.size - 1] += np.convolve(D, B)
    return np.roots(characteristic)


@dataclass(frozen=True)
class Run:
    """One loop of a figure: the FMU run and the nominal loop without network."""

    label: str
    config: LoopConfig
    result: np.ndarray  # RESULT_DTYPE rows of run_loop
    y_nominal: np.ndarray
    u_nominal: np.ndarray

    def deviation(self) -> tuple[float, int]:
        """max_t |y(t) - y_nominal(t)| and the sample where it occurs."""
        gap = np.abs(self.result["y"] - self.y_nominal)
        return float(gap.max()), int(gap.argmax())

    def law_residual(self) -> np.ndarray:
        """C u(t) - D e(t+d), e(k) = r(k) - y(k), for t = 0..steps-1-d: zero where
        the applied u obeys the nominal law (2) (with u and e before the start 0)."""
        generator, result = self.config.generator, self.result
        d, steps = generator.delay, len(result)
        error = result["r"] - result["y"]
        error[:d] = 0.0
        Cu = np.convolve(_coefficients(generator.C), result["u"])[:steps]
        De = np.convolve(_coefficients(generator.D), error)[:steps]
        return Cu[: steps - d] - De[d:]

    def law_holds_from(self) -> int | None:
        """The first sample from which u obeys (2) to LAW_TOLERANCE; None if never."""
        off = np.flatnonzero(np.abs(self.law_residual()) > LAW_TOLERANCE)
        if not off.size:
            return 0
        return int(off[-1]) + 1 if off[-1] + 1 < len(self.law_residual()) else None

    def diverges(self) -> bool:
        """y ends a hundred times beyond the nominal loop's largest |y|."""
        return abs(self.result["y"][-1]) > 100 * max(np.abs(self.y_nominal).max(), 1.0)


@dataclass(frozen=True)
class FigureData:
    """What a figure shows and says."""

    scenario: Scenario
    runs: tuple[Run, ...]
    caption: str


def _range(values: np.ndarray) -> str:
    lo, hi = int(values.min()), int(values.max())
    return f"{lo}" if lo == hi else f"{lo}..{hi}"


def sample_ranges(samples: np.ndarray) -> str:
    """Consecutive samples as ranges: [0 1 2 7] -> '0..2, 7'."""
    breaks = np.flatnonzero(np.diff(samples) != 1) + 1
    return ", ".join(_range(run) for run in np.split(samples, breaks))


def _number(x: float) -> str:
    """3 significant digits, or 2 in powers of ten (1.3e-15, 5.3e6, 1e-9) when tiny or huge."""
    if 1e-3 <= abs(x) < 1e4 or x == 0:
        return f"{x:.3g}"
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa.removesuffix('.0')}e{int(exponent)}"


def _samples(count: str) -> str:
    return f"{count} sample{'' if count == '1' else 's'}"


def _delays(channel: ChannelConfig) -> str:
    if channel.delay_min == channel.delay_max:
        return f"{channel.delay_min} constant"
    return f"uniform {channel.delay_min}..{channel.delay_max} per packet"


def _setting(scenario: Scenario) -> str:
    """The example, its start, reference and delays."""
    config = scenario.runs[0][1]
    parts = [scenario.example]
    if any(config.plant.y0):
        start = ", ".join(f"y({-j}) = {v:g}" for j, v in enumerate(config.plant.y0))
        parts.append(f"released from {start}")
    if isinstance(scenario.reference, StepReference):
        parts.append(f"step of r to {scenario.reference.value:g} at sample {scenario.reference.at}")
    else:
        parts.append(f"r = {reference_function(scenario.reference)(0):g}")
    delayed = config.forward.delay_max or config.backward.delay_max
    parts.append(
        f"delays: forward {_delays(config.forward)}, backward {_delays(config.backward)} [samples]"
        if delayed else "no network delay"
    )
    return "; ".join(parts) + "."


def _describe(run: Run, settling: bool) -> str:
    """The caption sentences of one run, every number from its data."""
    result, generator = run.result, run.config.generator
    N, f = generator.N, generator.feedback_delay
    sentences = [f"NPC design N = {N}, f = {f}, preview {generator.preview}."]

    served = ~result["starved"]
    control = f"{_samples(_range(result['age'][served]))} old" if served.any() else "never"
    measured = measurement_age(result)
    measured = measured[~np.isnan(measured)]
    network = (f"Control packets applied {control}; measurements {_samples(_range(measured))} "
               "old at the generator")
    if measured.max() > f:
        network += f", older than the f = {f} the design compensates"
    starved = np.flatnonzero(result["starved"])
    if starved.size:
        network += f"; {_samples(str(starved.size))} starved ({sample_ranges(starved)})"
    else:
        network += "; no starved sample"
    sentences.append(network + ".")

    start_up = start_up_samples(result)
    if start_up:
        text = (f"Start-up (shaded), samples 0..{start_up - 1}: no packet yet, or packets "
                "computed before the first measurement reached the generator")
        if not np.any(result["u"][:start_up]):
            text += ", so u = 0"
        y = result["y"][:start_up]
        if np.any(y):
            text += f"; meanwhile y goes from {_number(y[0])} to {_number(y[-1])} unopposed"
        else:
            text += "; the plant is at rest meanwhile, as the generator assumes"
        sentences.append(text + ".")

    holds = run.law_holds_from()
    if holds is None:
        sentences.append("u never obeys the nominal law (2).")
    elif holds == 0:
        sentences.append(f"u obeys the nominal law (2) at every sample (to {_number(LAW_TOLERANCE)}).")
    else:
        sentences.append(
            f"u obeys the nominal law (2) to {_number(LAW_TOLERANCE)} from sample {holds} on; "
            "before, the generator's predictions still carry the start-up."
        )

    largest, at = run.deviation()
    text = f"Largest |y - y_nominal| = {_number(largest)} at sample {at}"
    if holds == 0 and largest < LAW_TOLERANCE:
        text += ": y is the nominal loop's"
    elif holds is not None:
        text += (f", left by the start-up; from sample {holds} on the gap fades as the "
                 "nominal loop's own transients do")
    sentences.append(text + ".")

    if run.diverges():
        sentences.append(
            f"Unstable: |y| reaches {_number(abs(result['y'][-1]))} at sample {len(result) - 1} "
            "(symmetric-log axes)."
        )
    if settling:
        modulus = np.abs(nominal_poles(run.config.plant, generator.C, generator.D)).max()
        y = np.abs(result["y"])
        settled = int(np.flatnonzero(y > SETTLED_FRACTION * y.max())[-1]) + 1
        sentences.append(
            f"The nominal loop's slowest poles have modulus {modulus:.4f} (time constant "
            f"{-1.0 / np.log(modulus):.0f} samples): |y| stays within "
            f"{SETTLED_FRACTION:.0%} of its peak {_number(y.max())} only from sample {settled}."
        )
    return " ".join(sentences)


def figure_data(number: int, fmu_dir: str | Path | None = None) -> FigureData:
    """Run Fig. `number`'s loops through the FMUs (in `fmu_dir`, default as
    run_loop finds them) and the nominal loop; the caption says what they show."""
    all_scenarios = scenarios()
    if number not in all_scenarios:
        raise ValueError(f"the paper has no simulation Fig. {number}; figures: {sorted(all_scenarios)}")
    scenario = all_scenarios[number]
    runs = []
    for label, config in scenario.runs:
        result = run_loop(config, scenario.steps, scenario.reference, fmu_dir=fmu_dir)
        y, u = nominal_response(
            config.plant, config.generator.C, config.generator.D, scenario.steps, scenario.reference
        )
        runs.append(Run(label, config, result, y, u))
    paragraphs = [f"Fig. {number}. {scenario.title}. {_setting(scenario)}"]
    for run in runs:
        prefix = f"{run.label[0].upper()}{run.label[1:]}: " if run.label else ""
        paragraphs.append(prefix + _describe(run, scenario.settling))
    return FigureData(scenario, tuple(runs), "\n".join(paragraphs))


ZOOM_SAMPLES = 40  # the first samples, drawn beside a run whose start-up is short


def _zoomed(run: Run) -> bool:
    """A start-up too short to see on the whole run gets a column of its own."""
    start_up = start_up_samples(run.result)
    return 0 < start_up and 20 * start_up < len(run.result)


def draw(data: FigureData):
    """The figure of `data`: per run a row of three panels, beside them (when the
    start-up is short) its first ZOOM_SAMPLES samples; the caption below."""
    from matplotlib.figure import Figure  # no pyplot: no global figure state

    width, run_height = 11.0, 6.4
    caption = "\n".join(textwrap.fill(paragraph, width=int(15.5 * width), break_on_hyphens=False)
                        for paragraph in data.caption.split("\n"))
    caption_height = 0.16 * (caption.count("\n") + 1) + 0.3
    height = 0.5 + run_height * len(data.runs) + caption_height
    figure = Figure(figsize=(width, height))
    figure.suptitle(f"Fig. {data.scenario.number}. {data.scenario.title}", y=1 - 0.15 / height)
    for row, run in enumerate(data.runs):
        top = 1 - (0.5 + row * run_height) / height
        bottom = 1 - (0.5 + (row + 1) * run_height) / height
        zoom = _zoomed(run)
        grid = figure.add_gridspec(
            3, 2 if zoom else 1, left=0.07, right=0.98, top=top - 0.35 / height,
            bottom=bottom + 0.55 / height, hspace=0.12, wspace=0.15,
            height_ratios=(2.0, 1.4, 1.0), width_ratios=(1.0, 3.0) if zoom else None,
        )
        columns = [(True, ZOOM_SAMPLES)] if zoom else []
        for column, (zoomed, samples) in enumerate([*columns, (False, len(run.result))]):
            first = figure.add_subplot(grid[0, column])
            axes = [first] + [figure.add_subplot(grid[k, column], sharex=first) for k in (1, 2)]
            for ax in axes[:2]:
                ax.tick_params(labelbottom=False)
            shown = slice(0, samples)
            nominal = (run.y_nominal[shown], run.u_nominal[shown])
            draw_run(axes, run.result[shown], nominal, start_up_samples(run.result),
                     run.diverges() and not zoomed, legend=not zoomed)
            title = f"the first {samples} samples" if zoomed else run.label
            if title:
                first.set_title(title, fontsize=10)
    figure.text(0.01, 0.01, caption, fontsize=8.5, va="bottom", ha="left")
    return figure


def make_figures(out: str | Path, fmu_dir: str | Path | None = None) -> list[FigureData]:
    """Write out/figN.png for every figure and out/captions.txt; return the data."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures = [figure_data(number, fmu_dir) for number in scenarios()]
    for data in figures:
        draw(data).savefig(out / f"fig{data.scenario.number}.png", dpi=100)
    (out / "captions.txt").write_text("\n\n".join(data.caption for data in figures) + "\n")
    return figures


def main(argv: Sequence[str] | None = None) -> None:
    """The command line: python -m npc_fmu.figures --out DIR [--fmu-dir FMUS]."""
    parser = argparse.ArgumentParser(
        prog="python -m npc_fmu.figures", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", required=True, type=Path, help="directory for the PNGs and captions.txt")
    parser.add_argument(
        "--fmu-dir", type=Path, default=None,
        help="directory holding the FMUs (default: $NPC_FMU_DIR, else those of the installed wheel, else <repo>/out/fmus)",
    )
    args = parser.parse_args(argv)
    record_invocation("python -m npc_fmu.figures", argv)
    figures = make_figures(args.out, args.fmu_dir)
    print("\n\n".join(data.caption for data in figures))


if __name__ == "__main__":
    main()
