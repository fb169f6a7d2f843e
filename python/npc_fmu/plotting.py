"""Plots of closed-loop runs (RESULT_DTYPE rows): y and r, u, and the network
on three panels over the sample index."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def sample_label(result: np.ndarray) -> str:
    """The x-axis label: samples, with the sample period the run's times give."""
    if len(result) < 2:
        return "sample t"
    return f"sample t (Ts = {result['time'][1] - result['time'][0]:g} s)"


def measurement_age(result: np.ndarray) -> np.ndarray:
    """t - s of the newest measurement packet s the generator has received (the
    channel may deliver an older one late), NaN before any."""
    t = np.arange(len(result))
    newest = np.maximum.accumulate(result["bwd_stamp"])
    return np.where(newest >= 0, t - newest, np.nan)


def start_up_samples(result: np.ndarray) -> int:
    """How many samples from the start applied no packet's prediction or one of a
    packet computed before any measurement had reached the generator."""
    t = np.arange(len(result))
    measured = np.flatnonzero(result["bwd_stamp"] >= 0)
    first_measured = measured[0] if measured.size else len(result)
    age = result["age"]
    uninformed = (age < 0) | (t - age < first_measured)
    informed = np.flatnonzero(~uninformed)
    return int(informed[0]) if informed.size else len(result)


def draw_run(
    axes: Sequence,
    result: np.ndarray,
    nominal: tuple[np.ndarray, np.ndarray] | None = None,
    start_up: int = 0,
    symlog: bool = False,
    legend: bool = True,
) -> None:
    """Draw `result` on three axes: y with r (and the nominal loop's y), u (and
    the nominal u), and the ages of the packets with the starved samples.
    `start_up` samples from the start are shaded; `symlog` puts y and u on
    symmetric-log scales (for a diverging run)."""
    y_ax, u_ax, age_ax = axes
    t = np.arange(len(result))
    y_ax.step(t, result["r"], "k:", where="post", label="r, reference")
    u_ax.axhline(0.0, color="0.8", linewidth=0.8)
    if nominal is not None:
        style = {"color": "0.6", "linestyle": "--", "linewidth": 2.5}
        y_ax.plot(t, nominal[0], label="nominal loop (2) without network", **style)
        u_ax.step(t, nominal[1], where="post", **style)
    y_ax.plot(t, result["y"], "C0", label="y, plant output")
    u_ax.step(t, result["u"], "C1", where="post", label="u, applied control")
    y_ax.set_ylabel("plant output y")
    u_ax.set_ylabel("applied control u")

    age = np.where(result["age"] >= 0, result["age"], np.nan)
    measured = measurement_age(result)
    age_ax.step(t, age, "C2", where="post", label="control packet age")
    age_ax.step(t, measured, "C4", where="post", linestyle="--", label="measurement age")
    starved = np.flatnonzero(result["starved"])
    age_ax.plot(starved, np.full(starved.size, -1.0), "|", color="C3", markersize=8,
                label=f"starved ({starved.size})")
    oldest = max(np.nanmax(age, initial=0.0), np.nanmax(measured, initial=0.0))
    age_ax.set_ylim(-1.8, 1.6 * oldest + 2.0)  # room for the legend above the steps
    age_ax.set_ylabel("age [samples]")
    age_ax.set_xlabel(sample_label(result))

    if start_up:
        label = f"start-up: samples 0..{start_up - 1}"
        for ax in axes:
            ax.axvspan(-0.5, start_up - 0.5, color="0.88", zorder=0,
                       label=label if ax is y_ax else None)
    if symlog:
        from matplotlib.ticker import SymmetricalLogLocator

        for ax in (y_ax, u_ax):
            ax.set_yscale("symlog", linthresh=1.0)
            ax.yaxis.set_major_locator(SymmetricalLogLocator(base=100.0, linthresh=1.0))
            ax.margins(y=0.02)
    for ax in axes:
        ax.set_xlim(-0.5, len(result) - 0.5)
    if legend:
        y_ax.legend(loc="best", fontsize=8)
        u_ax.legend(loc="best", fontsize=8)
        age_ax.legend(loc="upper left", fontsize=8, ncols=3)


def plot(result: np.ndarray, title: str | None = None, figure=None):
    """Plot a run of run_loop or simulate_loop on three panels: y and r; u; the
    age [samples] of the applied control packet and of the newest measurement
    at the generator, with the starved samples (no prediction: the fallback
    acted). The x axis is the sample t, with Ts from the run's times.

    title: the figure's title. figure: a matplotlib Figure to draw into
    (default: a new pyplot figure, shown inline in a notebook).
    Returns the Figure (fig.savefig("run.png") saves it)."""
    if figure is None:
        import matplotlib.pyplot as plt

        figure = plt.figure(figsize=(8.0, 7.0), layout="constrained")
    axes = figure.subplots(3, 1, sharex=True, height_ratios=(2.0, 1.4, 1.0))
    draw_run(axes, result)
    if title:
        figure.suptitle(title)
    return figure
