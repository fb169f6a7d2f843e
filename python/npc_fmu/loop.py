"""fmpy co-simulation master for the four NPC FMUs, wired as in eq. (27).

    plant.y -> comp.y;  comp.meas -> bwd.in;  bwd.out -> gen.meas;  r -> gen.r;
    gen.ctrl -> fwd.in;  fwd.out -> comp.ctrl;  comp.u -> plant.u

At each communication point the outputs are read in that dependency order
(semantics.md, "Wiring"), and then every FMU takes one step: of Ts, or of
Ts/k with `steps_per_sample=k` (the NPC FMUs sample at every k-th point and
hold their outputs in between, semantics.md "Time"; for a continuous-time
plant). The rows are the sample points.

    from npc_fmu import example1, plot, run_loop, step_reference
    result = run_loop(example1("random"), 200, step_reference(50))
    plot(result)
"""

from __future__ import annotations

import os
import tempfile
import warnings
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from pathlib import Path

import numpy as np
from fmpy import extract, fmi2, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Fatal

from . import fmi3
from .config import (
    LoopConfig,
    Reference,
    constant_reference_warning,
    reference_function,
    sample_count,
)
from .descriptions import PACKAGE, PACKAGED, REPO, PacketWidths, array_length
from .reference import RESULT_DTYPE, record_channel

__all__ = [
    "ConstantReferenceWarning",
    "FmuError",
    "FmuInstance",
    "find_fmus",
    "fmu_folder",
    "open_fmu",
    "run_loop",
]

FMU_NAMES = ("NpcGenerator", "NpcCompensator", "NetworkDelay", "ArxPlant")  # the loop's
DEFAULT_FMU_DIR = PACKAGE / "fmus" if PACKAGED else REPO / "out" / "fmus"
CHANNEL_COUNTERS = ("sent", "delivered", "dropped", "superseded")


class ConstantReferenceWarning(UserWarning):
    """run_loop: the reference never changes inside the run and nothing else moves the loop."""


def fmu_folder(fmu_dir: str | Path | None = None) -> tuple[Path, str]:
    """The folder holding the FMUs, as the command-line tools choose it, and
    where the choice came from: `fmu_dir` if given, else $NPC_FMU_DIR, else
    the FMUs an installed wheel carries, else a checkout's <repo>/out/fmus
    (where `harness pack --out out/fmus` writes them)."""
    if fmu_dir is not None:
        return Path(fmu_dir), "fmu_dir"
    if os.environ.get("NPC_FMU_DIR"):
        return Path(os.environ["NPC_FMU_DIR"]), "$NPC_FMU_DIR"
    return DEFAULT_FMU_DIR, "the default, as $NPC_FMU_DIR is not set"


def find_fmus(fmu_dir: str | Path | None = None, names: Sequence[str] = FMU_NAMES) -> dict[str, Path]:
    """NAME -> path of NAME.fmu in `fmu_folder(fmu_dir)`; FileNotFoundError saying
    where it looked when any is missing."""
    folder, source = fmu_folder(fmu_dir)
    paths = {name: folder / f"{name}.fmu" for name in names}
    missing = [path.name for path in paths.values() if not path.is_file()]
    if missing:
        raise FileNotFoundError(
            f"{', '.join(missing)} not found in {folder} ({source}): build the FMUs with "
            f"`bash scripts/fmu-binaries.sh && cargo run --release -p harness -- pack --out out/fmus` in {REPO}, or give "
            "their folder as fmu_dir or in $NPC_FMU_DIR"
        )
    return paths


def _indexed(name: str, count: int) -> list[str]:
    return [f"{name}[{i}]" for i in range(count)]


class FmuError(FMICallException):
    """An FMI call that failed, with the instance's name and what the FMU
    logged through the FMI logger callback (its own explanation)."""

    def __init__(self, instance: str, error: FMICallException, messages: Sequence[str]):
        super().__init__(error.function, error.status)
        self.instance = instance
        self.messages = list(messages)
        said = "; ".join(self.messages) or "the FMU logged nothing"
        self.args = (f"{instance}: {error.function} failed with status {error.status}: {said}",)


MAX_LOGGED = 50
"""The most log messages an instance keeps for its error (the newest)."""


class _Calls:
    """An FMU's calls, each failure raised as its instance's FmuError (the
    instance that failed, not the one whose block it passes through)."""

    def __init__(self, owner: FmuInstance, slave: FMU2Slave):
        self._owner, self._slave = owner, slave

    def __getattr__(self, name: str):
        attribute = getattr(self._slave, name)
        if not callable(attribute):
            return attribute

        def call(*args, **kwargs):
            try:
                return attribute(*args, **kwargs)
            except FmuError:
                raise
            except FMICallException as error:
                raise self._owner.error(error) from None

        return call


class FmuInstance:
    """One initialized FMU instance, its variables looked up by name; what it
    logs of warnings and errors is kept for the exception of a failed call."""

    def __init__(self, path: Path, unzipdir: str, name: str):
        description = read_model_description(str(path))
        self.name = name
        self.logged: list[str] = []
        if description.fmiVersion.startswith("3."):
            # An FMI 3.0 FMU's arrays are reached by element, as FMI 2.0's scalars.
            self._variables = fmi3.elements(description)
            slave = fmi3.Fmi3Slave(description, unzipdir, name, self._keep)
        else:
            self._variables = {v.name: v for v in description.modelVariables}
            slave = FMU2Slave(
                guid=description.guid,
                unzipDirectory=unzipdir,
                modelIdentifier=description.coSimulation.modelIdentifier,
                instanceName=name,
            )
            slave.instantiate(callbacks=self._callbacks())
        self.fmu = _Calls(self, slave)

    def _keep(self, status: int, text: str) -> None:
        """Keep a warning's or an error's message for the exception."""
        if status >= fmi2.fmi2Warning:
            self.logged = [*self.logged[-(MAX_LOGGED - 1):], text]

    def _callbacks(self) -> fmi2.fmi2CallbackFunctions:
        def logger(_env, _instance, status, category, message):
            # A printf format without arguments: this project's FMUs pass
            # the text whole, a literal % as %%. (fmpy's C proxy that
            # formats arguments keeps one logger per process, which
            # instances of their own cannot share.)
            self._keep(status, message.decode("utf-8", "replace").replace("%%", "%"))

        callbacks = fmi2.fmi2CallbackFunctions()
        callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
        callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
        # fmpy keeps the structure (and so its functions) on the slave.
        return callbacks

    def error(self, error: FMICallException) -> FmuError:
        """`error` with this instance's name and its logged messages."""
        return FmuError(self.name, error, self.logged)

    @property
    def names(self) -> list[str]:
        """Its variables' names."""
        return list(self._variables)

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


def extracted(stack: ExitStack, path: str | Path) -> str:
    """The FMU at `path` extracted to a temporary folder that `stack` removes,
    even when the extraction fails half way."""
    folder = stack.enter_context(tempfile.TemporaryDirectory(prefix="npc_fmu-"))
    return str(extract(str(path), unzipdir=folder))


@contextmanager
def open_fmu(
    path: str | Path,
    name: str,
    Ts: float,
    parameters: dict[str, object],
    unzipdir: str | None = None,
) -> Iterator[FmuInstance]:
    """An instance of the FMU at `path`, initialized as semantics.md expects:
    setupExperiment(startTime=0), enterInitializationMode, Ts (if the FMU is
    sampled: has a parameter Ts) and the parameters, exitInitializationMode. Terminated and freed on exit; extracted to a
    temporary directory unless `unzipdir` holds the extracted FMU.

    When a call fails with fmi2Fatal and its FMICallException leaves the
    `with` block, nothing more is called, not even fmi2FreeInstance: FMI 2.0
    (section 2.1.3) forbids it, and pythonfmu's instances release their Python
    objects once on the fatal error and again when freed, which corrupts the
    interpreter of this process. (So do not swallow a fatal error inside the block.)"""
    with ExitStack() as stack:
        if unzipdir is None:
            unzipdir = extracted(stack, path)
        instance = FmuInstance(Path(path), unzipdir, name)
        fatal = False
        try:
            instance.fmu.setupExperiment(startTime=0.0)
            instance.fmu.enterInitializationMode()
            sample_period = {"Ts": Ts} if "Ts" in instance.names else {}
            instance.set({**sample_period, **parameters})
            instance.fmu.exitInitializationMode()
            yield instance
            instance.fmu.terminate()
        except FMICallException as error:
            fatal = error.status == fmi2Fatal
            raise
        finally:
            if not fatal:
                instance.fmu.freeInstance()


def _channel_io(channel: FmuInstance, width: int) -> dict[str, list[int]]:
    return {
        "in_stamp": channel.vr(["in.stamp"]),
        "in_x": channel.vr(_indexed("in.x", width)),
        # out.stamp first, then the counters: one getInteger per sample
        "out_ints": channel.vr(["out.stamp", *CHANNEL_COUNTERS]),
        "out_x": channel.vr(_indexed("out.x", width)),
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


def packet_widths(generator: FmuInstance, compensator: FmuInstance, channel: FmuInstance) -> PacketWidths:
    """The packets' widths as the compensator declares them, after checking that
    the generator and the channel declare the same (a measurement packet travels
    in a channel as wide as a control packet)."""
    widths = PacketWidths.of(compensator.names)
    expected = [
        (generator, "ctrl.u", widths.controls),
        (generator, "meas.y", widths.measurements),
        (channel, "in.x", widths.controls),
        (channel, "out.x", widths.controls),
    ]
    for instance, array, count in expected:
        found = array_length(instance.names, array)
        if found != count:
            raise ValueError(
                f"the FMUs do not fit together: {instance.name} has {found} {array}[i], "
                f"{compensator.name} {count}"
            )
    return widths


def run_loop(
    config: LoopConfig,
    steps: int,
    reference: Reference = 0.0,
    *,
    fmu_dir: str | Path | None = None,
    plant_fmu: str | Path | None = None,
    plant_parameters: dict[str, object] | None = None,
    steps_per_sample: int = 1,
) -> np.ndarray:
    """Co-simulate the closed loop of `config` for `steps` samples through the FMUs.

    config: the loop (example1(...), example2(...) or a LoopConfig).
    steps: the number of samples; row t is sample t, at time t Ts [s].
    reference: r(τ), τ in samples: a callable such as step_reference(50), an
      array (r(τ) = reference[τ], held at its last value beyond), or a constant
      (default 0: regulation, as in Example 2). The generator receives
      r(t + preview). A ConstantReferenceWarning says when r is 0 throughout
      the run and the plant starts at rest without noise (so that nothing but
      the generator's preview of a later change can move the loop).
    fmu_dir: the folder of the four FMUs (default: $NPC_FMU_DIR, else those
      of the installed wheel, else <repo>/out/fmus); FileNotFoundError says
      where it looked.
    plant_fmu: an FMU to use as the plant instead of ArxPlant.fmu: any FMU
      with ArxPlant's variables (Ts, A[i], B[i], delay, y0[i], noiseStd, seed;
      input u; output y not depending on u), or, with plant_parameters, any
      FMU with an input u and an output y not depending on u (such as
      ContinuousPlant.fmu).
    plant_parameters: the plant's parameters, instead of config.plant's.
    steps_per_sample: k communication steps of Ts/k per sample (default 1);
      every FMU is stepped, and every value exchanged, at each of them.

    Returns one RESULT_DTYPE row per sample (the fields of
    reference.simulate_loop): time [s], r = r(t), r_gen = r(t + preview), y,
    u (applied), u_gen = u(t|t), age = t - s of the newest control packet s
    (-1 before any arrived), starved (no prediction covers t: the
    compensator's fallback acts), and per channel (fwd_, bwd_) the newest
    delivered stamp, whether a packet arrived, and the packets sent, delivered,
    dropped and superseded so far.
    """
    if not isinstance(config, LoopConfig):
        raise TypeError(f"run_loop: config must be a LoopConfig, not {type(config).__name__}")
    steps_per_sample = sample_count("run_loop", "steps_per_sample", steps_per_sample)
    steps = sample_count("run_loop", "steps", steps, steps_per_sample)
    paths = find_fmus(fmu_dir)
    if plant_fmu is not None:
        if not Path(plant_fmu).is_file():
            raise FileNotFoundError(f"plant_fmu {plant_fmu} not found")
        paths["ArxPlant"] = Path(plant_fmu)
    message = constant_reference_warning(config, steps, reference)
    if message:
        warnings.warn(message, ConstantReferenceWarning, stacklevel=2)
    r_of = reference_function(reference)
    Ts = config.Ts
    result = np.zeros(steps, RESULT_DTYPE)
    with ExitStack() as stack:
        unzipped = {name: extracted(stack, path) for name, path in paths.items()}

        def instance(fmu: str, name: str, parameters: dict[str, object]) -> FmuInstance:
            return stack.enter_context(open_fmu(paths[fmu], name, Ts, parameters, unzipped[fmu]))

        plant_values = config.plant.fmi_parameters() if plant_parameters is None else plant_parameters
        plant = instance("ArxPlant", "plant", plant_values)
        comp = instance("NpcCompensator", "comp", config.compensator.fmi_parameters())
        bwd = instance("NetworkDelay", "bwd", config.backward.fmi_parameters())
        gen = instance("NpcGenerator", "gen", config.generator.fmi_parameters())
        fwd = instance("NetworkDelay", "fwd", config.forward.fmi_parameters())
        parts = (plant, comp, bwd, gen, fwd)
        widths = packet_widths(gen, comp, fwd)

        plant_y, plant_u = plant.vr(["y"]), plant.vr(["u"])
        comp_y = comp.vr(["y"])
        comp_meas_stamp = comp.vr(["meas.stamp"])
        comp_meas_y = comp.vr(_indexed("meas.y", widths.measurements))
        comp_ctrl_stamp = comp.vr(["ctrl.stamp"])
        comp_ctrl_u = comp.vr(_indexed("ctrl.u", widths.controls))
        comp_u, comp_age, comp_starved = comp.vr(["u"]), comp.vr(["age"]), comp.vr(["starved"])
        gen_meas_stamp = gen.vr(["meas.stamp"])
        gen_meas_y_r = gen.vr([*_indexed("meas.y", widths.measurements), "r"])
        gen_ctrl_stamp = gen.vr(["ctrl.stamp"])
        gen_ctrl_u = gen.vr(_indexed("ctrl.u", widths.controls))
        bwd_io, fwd_io = _channel_io(bwd, widths.controls), _channel_io(fwd, widths.controls)
        padding = [0.0] * (widths.controls - widths.measurements)
        preview = config.generator.preview

        h = Ts / steps_per_sample
        for t in range(steps):
            for j in range(steps_per_sample):
                time = t * Ts + j * h
                y = plant.fmu.getReal(plant_y)[0]
                comp.fmu.setReal(comp_y, [y])
                meas_stamp = comp.fmu.getInteger(comp_meas_stamp)[0]
                meas_y = comp.fmu.getReal(comp_meas_y)
                b_stamp, b_x, b_counters, b_arrived = _send(bwd, bwd_io, meas_stamp, meas_y + padding)
                r_gen = r_of(t + preview)
                gen.fmu.setInteger(gen_meas_stamp, [b_stamp])
                gen.fmu.setReal(gen_meas_y_r, b_x[: widths.measurements] + [r_gen])
                ctrl_stamp = gen.fmu.getInteger(gen_ctrl_stamp)[0]
                ctrl_u = gen.fmu.getReal(gen_ctrl_u)
                f_stamp, f_x, f_counters, f_arrived = _send(fwd, fwd_io, ctrl_stamp, ctrl_u)
                comp.fmu.setInteger(comp_ctrl_stamp, [f_stamp])
                comp.fmu.setReal(comp_ctrl_u, f_x)
                u = comp.fmu.getReal(comp_u)[0]
                age = comp.fmu.getInteger(comp_age)[0]
                starved = comp.fmu.getBoolean(comp_starved)[0]
                plant.fmu.setReal(plant_u, [u])

                if j == 0:
                    row = result[t]
                    row["time"], row["r"], row["r_gen"] = time, r_of(t), r_gen
                    row["y"], row["u"], row["u_gen"] = y, u, ctrl_u[0]
                    row["age"], row["starved"] = age, starved
                    record_channel(row, "fwd", [f_stamp, f_arrived, *f_counters])
                    record_channel(row, "bwd", [b_stamp, b_arrived, *b_counters])

                for part in parts:
                    part.fmu.doStep(currentCommunicationPoint=time, communicationStepSize=h)
    return result
