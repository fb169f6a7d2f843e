"""A LoopConfig as an SSP system the harness runs: the SSD of eq. (27)'s
loop, its reference input file, and both packed with the four FMUs into one
self-contained .ssp archive (what a Dask worker on another machine receives).

Components: plant (ArxPlant), comp (NpcCompensator), bwd and fwd
(NetworkDelay), gen (NpcGenerator), each with its config's parameters as
bindings; the generator's reference r(t + preview) comes from the input file
(`gen.r`).
"""

from __future__ import annotations

import hashlib
import io
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .config import LoopConfig, Reference, reference_function
from .descriptions import PacketWidths, committed_packet_widths
from .loop import FMU_NAMES, find_fmus

# component name -> (model, the LoopConfig field holding its parameters)
COMPONENTS = {
    "plant": ("ArxPlant", "plant"),
    "comp": ("NpcCompensator", "compensator"),
    "bwd": ("NetworkDelay", "backward"),
    "fwd": ("NetworkDelay", "forward"),
    "gen": ("NpcGenerator", "generator"),
}


def _value(value: object) -> str:
    if isinstance(value, bool):
        return f'<ssv:Boolean value="{str(value).lower()}"/>'
    if isinstance(value, int):
        return f'<ssv:Integer value="{value}"/>'
    if isinstance(value, float):
        return f'<ssv:Real value="{value!r}"/>'
    return f"<ssv:String value={quoteattr(str(value))}/>"


def connections(widths: PacketWidths) -> list[tuple[str, str, str, str]]:
    """eq. (27) as (from component, output, to component, input), one per scalar."""
    pairs = [("plant", "y", "comp", "y"), ("comp", "meas.stamp", "bwd", "in.stamp")]
    pairs += [("comp", f"meas.y[{j}]", "bwd", f"in.x[{j}]") for j in range(widths.measurements)]
    pairs += [("bwd", "out.stamp", "gen", "meas.stamp")]
    pairs += [("bwd", f"out.x[{j}]", "gen", f"meas.y[{j}]") for j in range(widths.measurements)]
    pairs += [("gen", "ctrl.stamp", "fwd", "in.stamp")]
    pairs += [("gen", f"ctrl.u[{i}]", "fwd", f"in.x[{i}]") for i in range(widths.controls)]
    pairs += [("fwd", "out.stamp", "comp", "ctrl.stamp")]
    pairs += [("fwd", f"out.x[{i}]", "comp", f"ctrl.u[{i}]") for i in range(widths.controls)]
    pairs += [("comp", "u", "plant", "u")]
    return pairs


def loop_ssd(config: LoopConfig, steps: int, sources: dict[str, str],
             widths: PacketWidths | None = None, name: str = "npc_loop") -> str:
    """The SSD of `config`'s loop for `steps` samples (stop time (steps - 1) Ts),
    each model's FMU at `sources[model]` (a URI relative to the SSD)."""
    widths = widths or committed_packet_widths()
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription version="1.0" name="{name}"',
        '    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"',
        '    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"',
        '    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">',
        '  <ssd:System name="npc_loop">',
        "    <ssd:Elements>",
    ]
    for component, (model, part) in COMPONENTS.items():
        parameters = {"Ts": float(config.Ts), **getattr(config, part).fmi_parameters()}
        lines += [
            f'      <ssd:Component name="{component}" source={quoteattr(sources[model])} '
            'type="application/x-fmu-sharedlibrary">',
            "        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>",
            f'          <ssv:ParameterSet version="1.0" name="{component}"><ssv:Parameters>',
        ]
        for key, value in parameters.items():
            if value == "":
                continue  # an empty String parameter is its start value
            lines.append(f"            <ssv:Parameter name={quoteattr(key)}>{_value(value)}</ssv:Parameter>")
        lines += [
            "          </ssv:Parameters></ssv:ParameterSet>",
            "        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>",
            "      </ssd:Component>",
        ]
    lines += ["    </ssd:Elements>", "    <ssd:Connections>"]
    for a, out, b, into in connections(widths):
        lines.append(f'      <ssd:Connection startElement="{a}" startConnector="{out}" '
                     f'endElement="{b}" endConnector="{into}"/>')
    lines += [
        "    </ssd:Connections>",
        "  </ssd:System>",
        f'  <ssd:DefaultExperiment startTime="0" stopTime="{(steps - 1) * config.Ts!r}"/>',
        "</ssd:SystemStructureDescription>",
        "",
    ]
    return "\n".join(lines)


def reference_csv(config: LoopConfig, steps: int, reference: Reference) -> str:
    """The input file feeding `gen.r` = r(t + preview) at every sample."""
    r_of = reference_function(reference)
    preview = config.generator.preview
    rows = ["time,gen.r"]
    rows += [f"{t * config.Ts!r},{r_of(t + preview)!r}" for t in range(steps)]
    return "\n".join(rows) + "\n"


@dataclass(frozen=True)
class SystemBundle:
    """A loop as bytes: the .ssp archive (SSD and FMUs) and its input file,
    identified by their SHA-256."""

    digest: str
    ssp: bytes
    input_csv: bytes

    @classmethod
    def of(cls, config: LoopConfig, steps: int, reference: Reference,
           fmu_dir: str | Path | None = None, names: Sequence[str] = FMU_NAMES) -> SystemBundle:
        paths = find_fmus(fmu_dir, names)
        sources = {model: f"resources/{model}.fmu" for model in names}
        entries = {"SystemStructure.ssd": loop_ssd(config, steps, sources).encode()}
        entries.update({sources[model]: Path(path).read_bytes() for model, path in paths.items()})
        archive = io.BytesIO()
        with zipfile.ZipFile(archive, "w", zipfile.ZIP_STORED) as ssp:
            # Sorted, with one fixed time and mode: the same loop is the same
            # bytes (and digest) on every run, which a resumed study needs.
            for name in sorted(entries):
                info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
                info.external_attr = 0o644 << 16
                ssp.writestr(info, entries[name])
        data, csv = archive.getvalue(), reference_csv(config, steps, reference).encode()
        digest = hashlib.sha256(data + b"\0" + csv).hexdigest()
        return cls(digest, data, csv)

    def write(self, folder: str | Path) -> tuple[Path, Path]:
        """The archive and the input file written into `folder`; their paths."""
        folder = Path(folder)
        ssp, csv = folder / f"{self.digest[:16]}.ssp", folder / f"{self.digest[:16]}.csv"
        ssp.write_bytes(self.ssp)
        csv.write_bytes(self.input_csv)
        return ssp, csv
