"""Instructions per sample of the harness's Example 1 loop, by where they run.

Timings on this shared machine vary by tens of per cent from run to run;
instruction counts do not. The harness runs the loop of
loop_throughput.py under valgrind's callgrind for two lengths; the
difference over the difference of the lengths is the cost of one sample,
free of the set-up (unzipping the FMUs), split into the FMU binaries, the
harness (master loop and import layer) and the C library. (The four FMUs
share one binary, so callgrind cannot tell them apart reliably: they are
counted together.)

    cd <repo> && cargo build --release -p harness && ./target/release/harness pack
    python/.venv/bin/python python/benchmarks/loop_instructions.py
"""

import argparse
import collections
import re
import subprocess
import tempfile
from pathlib import Path

from loop_throughput import HARNESS, RECORD, REFERENCE, SYSTEM

# callgrind_annotate's lines: "  1,234 (12.3%)  file:function [object]"
LINE = re.compile(r"^\s*([\d,]+)\s+(?:\([^)]*\)\s+)?\S.*\[(.+)\]\s*$")


def instructions_by_object(samples: int, workdir: Path) -> collections.Counter:
    out = workdir / f"callgrind.{samples}"
    subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(HARNESS), "run", str(SYSTEM),
         "--input", str(REFERENCE), "--stop-time", str(samples - 1), "--record", RECORD],
        capture_output=True, check=True,
    )
    listing = subprocess.run(["callgrind_annotate", "--threshold=100", str(out)],
                             capture_output=True, text=True, check=True).stdout
    totals = collections.Counter()
    for line in listing.splitlines():
        m = LINE.match(line)
        if m:
            totals[where(m.group(2))] += int(m.group(1).replace(",", ""))
    return totals


def where(obj: str) -> str:
    """The FMU binaries (unpacked under binaries/), the harness, or other."""
    name = Path(obj).name
    if "/binaries/" in obj:
        return "FMU binaries"
    if name == "harness":
        return "harness"
    if name.startswith("libc.so"):
        return "libc"
    return "other"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=30_000, help="the longer run")
    args = parser.parse_args()
    short, long = args.samples // 3, args.samples
    with tempfile.TemporaryDirectory() as tmp:
        a = instructions_by_object(short, Path(tmp))
        b = instructions_by_object(long, Path(tmp))
    per_sample = {k: (b[k] - a[k]) / (long - short) for k in b}
    total = sum(per_sample.values())
    print(f"instructions per sample: {total:,.0f}")
    for k, v in sorted(per_sample.items(), key=lambda kv: -kv[1]):
        print(f"  {k:16s} {v:8,.0f}  {100 * v / total:5.1f} %")


if __name__ == "__main__":
    main()
