"""fmpy co-simulation master for the four NPC FMUs, wired as in eq. (27).

    plant.y -> comp.y;  comp.meas -> bwd.in;  bwd.out -> gen.meas;  r -> gen.r;
    gen.ctrl -> fwd.in;  fwd.out -> comp.ctrl;  comp.u -> plant.u

At each sample the outputs are read in that dependency order (semantics.md,
"Wiring"), recorded, and then every FMU takes one step of Ts.

    from npc_fmu.loop import run_loop, plot
    from npc_fmu.config import example1, step_reference
    result = run_loop("out/fmus", example1("random"), 200, step_reference(50))
    plot(result)
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Fatal

from .config import (
    MEAS_LEN,
    PACKET_LEN,
    ChannelConfig,
    CompensatorConfig,
    GeneratorConfig,
    LoopConfig,
    PlantConfig,
    Reference,
    example1,
    example2,
    reference_function,
    step_reference,
)
from .reference import RESULT_DTYPE, record_channel

__all__ = [
    "ChannelConfig",
    "FmuInstance",
    "CompensatorConfig",
    "GeneratorConfig",
    "LoopConfig",
    "PlantConfig",
    "example1",
    "example2",
    "open_fmu",
    "plot",
    "run_loop",
    "step_reference",
]

FMU_NAMES = ("NpcGenerator", "NpcCompensator", "NetworkDelay", "ArxPlant")
CHANNEL_COUNTERS = ("sent", "delivered", "dropped", "superseded")


def _indexed(name: str, count: int) -> list[str]:
    return [f"{name}[{i}]" for i in range(count)]


class FmuInstance:
    """One initialized FMU instance, its variables looked up by name."""

    def __init__(self, path: Path, unzipdir: str, name: str):
        description = read_model_description(str(path))
        self._variables = {v.name: v for v in description.modelVariables}
        self.name = name
        self.fmu = FMU2Slave(
            guid=description.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def vr(self, names: Sequence[str]) -> list[int]:
        try:
            return [self._variables[n].valueReference for n in names]
        except KeyError as missing:
            raise KeyError(f"{self.name} has no variable {missing}") from None

    def set(self, values: dict[str, object]) -> None:
        """Set variables by name, one call per type."""
        by_type: dict[str, tuple[list[int], list[object]]] = {}
        for name, value in values.items():
            variable = self._variables.get(name)
            if variable is None:
                raise KeyError(f"{self.name} has no variable {name}")
            vrs, batch = by_type.setdefault(variable.type, ([], []))
            vrs.append(variable.valueReference)
            batch.append(value)
        setters = {
            "Real": self.fmu.setReal,
            "Integer": self.fmu.setInteger,
            "Boolean": self.fmu.setBoolean,
            "String": self.fmu.setString,
        }
        for kind, (vrs, batch) in by_type.items():
            setters[kind](vrs, batch)

    def get(self, names: Sequence[str]) -> dict[str, object]:
        """Get variables by name, one call per type."""
        getters = {
            "Real": self.fmu.getReal,
            "Integer": self.fmu.getInteger,
            "Boolean": self.fmu.getBoolean,
            "String": self.fmu.getString,
        }
        by_type: dict[str, list[str]] = {}
        for name in names:
            by_type.setdefault(self._variables[name].type, []).append(name)
        values = {}
        for kind, batch in by_type.items():
            values.update(zip(batch, getters[kind](self.vr(batch)), strict=True))
        return values


@contextmanager
def open_fmu(
    path: str | Path,
    name: str,
    Ts: float,
    parameters: dict[str, object],
    unzipdir: str | None = None,
) -> Iterator[FmuInstance]:
    """An instance of the FMU at `path`, initialized as semantics.md expects:
    setupExperiment(startTime=0), enterInitializationMode, Ts and the parameters,
    exitInitializationMode. Terminated and freed on exit; extracted to a
    temporary directory unless `unzipdir` holds the extracted FMU.

    When a call fails with fmi2Fatal and its FMICallException leaves the
    `with` block, nothing more is called, not even fmi2FreeInstance: FMI 2.0
    (section 2.1.3) forbids it, and pythonfmu's instances release their Python
    objects once on the fatal error and again when freed, which corrupts the
    interpreter of this process. (So do not swallow a fatal error inside the block.)"""
    with ExitStack() as stack:
        if unzipdir is None:
            unzipdir = extract(str(path))
            stack.callback(shutil.rmtree, unzipdir, ignore_errors=True)
        instance = FmuInstance(Path(path), unzipdir, name)
        fatal = False
        try:
            instance.fmu.setupExperiment(startTime=0.0)
            instance.fmu.enterInitializationMode()
            instance.set({"Ts": Ts, **parameters})
            instance.fmu.exitInitializationMode()
            yield instance
            instance.fmu.terminate()
        except FMICallException as error:
            fatal = error.status == fmi2Fatal
            raise
        finally:
            if not fatal:
                instance.fmu.freeInstance()


def _channel_io(channel: FmuInstance) -> dict[str, list[int]]:
    return {
        "in_stamp": channel.vr(["in.stamp"]),
        "in_x": channel.vr(_indexed("in.x", PACKET_LEN)),
        # out.stamp first, then the counters: one getInteger per sample
        "out_ints": channel.vr(["out.stamp", *CHANNEL_COUNTERS]),
        "out_x": channel.vr(_indexed("out.x", PACKET_LEN)),
        "out_arrived": channel.vr(["out.arrived"]),
    }


def _send(channel: FmuInstance, io: dict[str, list[int]], stamp: int, x: Sequence[float]):
    """Set a channel's input packet; return (out.stamp, out.x, counters, arrived)."""
    channel.fmu.setInteger(io["in_stamp"], [stamp])
    channel.fmu.setReal(io["in_x"], list(x))
    ints = channel.fmu.getInteger(io["out_ints"])
    x_out = channel.fmu.getReal(io["out_x"])
    arrived = channel.fmu.getBoolean(io["out_arrived"])[0]
    return ints[0], x_out, ints[1:], arrived


def run_loop(
    fmu_dir: str | Path,
    config: LoopConfig,
    steps: int,
    reference: Reference = 0.0,
    plant_fmu: str | Path | None = None,
) -> np.ndarray:
    """Co-simulate the closed loop for `steps` samples with the FMUs in `fmu_dir`.

    `reference` is r(τ) (a callable, an array held at its last value, or a
    constant); the generator receives r(t + preview). `plant_fmu`, when given,
    is the path of an FMU used as the plant instead of `fmu_dir`/ArxPlant.fmu:
    any FMU with ArxPlant's variables (Ts, A[0..8], B[0..8], delay, y0[0..8],
    noiseStd, seed; input u; output y not depending on u) takes its place.
    Returns RESULT_DTYPE rows, the same fields as reference.simulate_loop.
    """
    fmu_dir = Path(fmu_dir)
    paths = {name: fmu_dir / f"{name}.fmu" for name in FMU_NAMES}
    if plant_fmu is not None:
        paths["ArxPlant"] = Path(plant_fmu)
    missing = [str(p) for p in paths.values() if not p.is_file()]
    if missing:
        raise FileNotFoundError(f"missing FMUs: {', '.join(missing)}")
    r_of = reference_function(reference)
    Ts = config.Ts
    result = np.zeros(steps, RESULT_DTYPE)
    with ExitStack() as stack:
        unzipped = {}
        for name, path in paths.items():
            unzipped[name] = extract(str(path))
            stack.callback(shutil.rmtree, unzipped[name], ignore_errors=True)

        def instance(fmu: str, name: str, part_config) -> FmuInstance:
            parameters = part_config.fmi_parameters()
            return stack.enter_context(open_fmu(paths[fmu], name, Ts, parameters, unzipped[fmu]))

        plant = instance("ArxPlant", "plant", config.plant)
        comp = instance("NpcCompensator", "comp", config.compensator)
        bwd = instance("NetworkDelay", "bwd", config.backward)
        gen = instance("NpcGenerator", "gen", config.generator)
        fwd = instance("NetworkDelay", "fwd", config.forward)
        parts = (plant, comp, bwd, gen, fwd)

        plant_y, plant_u = plant.vr(["y"]), plant.vr(["u"])
        comp_y = comp.vr(["y"])
        comp_meas_stamp = comp.vr(["meas.stamp"])
        comp_meas_y = comp.vr(_indexed("meas.y", MEAS_LEN))
        comp_ctrl_stamp = comp.vr(["ctrl.stamp"])
        comp_ctrl_u = comp.vr(_indexed("ctrl.u", PACKET_LEN))
        comp_u, comp_age, comp_starved = comp.vr(["u"]), comp.vr(["age"]), comp.vr(["starved"])
        gen_meas_stamp = gen.vr(["meas.stamp"])
        gen_meas_y_r = gen.vr([*_indexed("meas.y", MEAS_LEN), "r"])
        gen_ctrl_stamp, gen_ctrl_u = gen.vr(["ctrl.stamp"]), gen.vr(_indexed("ctrl.u", PACKET_LEN))
        bwd_io, fwd_io = _channel_io(bwd), _channel_io(fwd)
        padding = [0.0] * (PACKET_LEN - MEAS_LEN)
        preview = config.generator.preview

        for t in range(steps):
            time = t * Ts
            y = plant.fmu.getReal(plant_y)[0]
            comp.fmu.setReal(comp_y, [y])
            meas_stamp = comp.fmu.getInteger(comp_meas_stamp)[0]
            meas_y = comp.fmu.getReal(comp_meas_y)
            b_stamp, b_x, b_counters, b_arrived = _send(bwd, bwd_io, meas_stamp, meas_y + padding)
            r_gen = r_of(t + preview)
            gen.fmu.setInteger(gen_meas_stamp, [b_stamp])
            gen.fmu.setReal(gen_meas_y_r, b_x[:MEAS_LEN] + [r_gen])
            ctrl_stamp = gen.fmu.getInteger(gen_ctrl_stamp)[0]
            ctrl_u = gen.fmu.getReal(gen_ctrl_u)
            f_stamp, f_x, f_counters, f_arrived = _send(fwd, fwd_io, ctrl_stamp, ctrl_u)
            comp.fmu.setInteger(comp_ctrl_stamp, [f_stamp])
            comp.fmu.setReal(comp_ctrl_u, f_x)
            u = comp.fmu.getReal(comp_u)[0]
            age = comp.fmu.getInteger(comp_age)[0]
            starved = comp.fmu.getBoolean(comp_starved)[0]
            plant.fmu.setReal(plant_u, [u])

            row = result[t]
            row["time"], row["r"], row["r_gen"] = time, r_of(t), r_gen
            row["y"], row["u"], row["u_gen"] = y, u, ctrl_u[0]
            row["age"], row["starved"] = age, starved
            record_channel(row, "fwd", [f_stamp, f_arrived, *f_counters])
            record_channel(row, "bwd", [b_stamp, b_arrived, *b_counters])

            for part in parts:
                part.fmu.doStep(currentCommunicationPoint=time, communicationStepSize=Ts)
    return result


def plot(result: np.ndarray, ax=None):
    """Plot y and r against time on `ax`, the applied u on a twin axis, with
    starved samples marked; returns `ax`."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    time = result["time"]
    ax.plot(time, result["r"], "k--", label="r")
    ax.plot(time, result["y"], label="y")
    ax.set_xlabel("time")
    ax.set_ylabel("y, r")
    u_ax = ax.twinx()
    u_ax.step(time, result["u"], where="post", color="C1", alpha=0.6, label="u")
    starved = result["starved"]
    if starved.any():
        u_ax.plot(time[starved], result["u"][starved], "rx", label="u (starved)")
    u_ax.set_ylabel("u")
    lines = ax.get_legend_handles_labels()
    u_lines = u_ax.get_legend_handles_labels()
    ax.legend(lines[0] + u_lines[0], lines[1] + u_lines[1])
    return ax
