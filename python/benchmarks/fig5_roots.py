"""Fig. 5 benchmark: `harness stability` against `numpy.roots` on the same polynomials.

In one run:
1. `harness stability` writes the grid's polynomials of eq. (29) (`--polys`, format in
   harness/src/stability/mod.rs) and, in separate timed runs, the grid CSV alone;
2. numpy.roots computes every polynomial's roots (timed);
3. the largest root modulus of each grid point is compared, to 1e-6.

Usage (from the repository root, after `cargo build --release -p harness`):
    python/.venv/bin/python python/benchmarks/fig5_roots.py [--harness target/release/harness]
        [--fwd 0..30] [--bwd 0..200] [--repeat 3]
The design is Example 1 (DC motor (36), PID (37), N = 25).
"""

from __future__ import annotations

import argparse
import csv
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

EXAMPLE1 = {
    "A[1]": -1.088,
    "A[2]": 0.2369,
    "B[0]": 0.009201,
    "B[1]": 0.005709,
    "C[1]": -1.0,
    "D[0]": 0.5,
    "D[1]": 0.1,
    "D[2]": 0.16,
    "N": 25,
    "feedbackDelay": 25,
}


def read_polynomials(path: Path) -> list[tuple[int, int, np.ndarray]]:
    data = path.read_bytes()
    if data[:8] != b"NPCPOLY1":
        raise ValueError(f"{path}: not a polynomial file (magic {data[:8]!r})")
    (count,) = struct.unpack_from("<Q", data, 8)
    offset, out = 16, []
    for _ in range(count):
        fwd, bwd, length = struct.unpack_from("<QQQ", data, offset)
        offset += 24
        coeffs = np.frombuffer(data, dtype="<f8", count=length, offset=offset)
        offset += 8 * length
        out.append((fwd, bwd, coeffs))
    if offset != len(data):
        raise ValueError(f"{path}: {len(data) - offset} bytes after the last polynomial")
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--harness", default="target/release/harness")
    parser.add_argument("--fwd", default="0..30")
    parser.add_argument("--bwd", default="0..200")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    sets = [arg for name, value in EXAMPLE1.items() for arg in ("--set", f"{name}={value}")]
    base = [args.harness, "stability", *sets, "--fwd", args.fwd, "--bwd", args.bwd]
    with tempfile.TemporaryDirectory() as tmp:
        polys_path, csv_path = Path(tmp) / "grid.polys", Path(tmp) / "grid.csv"
        subprocess.run([*base, "--polys", str(polys_path)], check=True, capture_output=True)
        harness_times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            subprocess.run([*base, "--out", str(csv_path)], check=True, capture_output=True)
            harness_times.append(time.perf_counter() - start)
        with csv_path.open() as f:
            grid = {(int(r["fwd"]), int(r["bwd"])): float(r["max_pole_modulus"]) for r in csv.DictReader(f)}
        polys = read_polynomials(polys_path)

    start = time.perf_counter()
    numpy_max = [np.abs(np.roots(c)).max() if c.size > 1 else 0.0 for _, _, c in polys]
    numpy_time = time.perf_counter() - start

    if len(polys) != len(grid):
        print(f"{len(polys)} polynomials but {len(grid)} CSV rows", file=sys.stderr)
        return 1
    diffs = np.array([abs(grid[(k, f)] - m) for (k, f, _), m in zip(polys, numpy_max)])
    worst = int(diffs.argmax())
    degrees = [c.size - 1 for _, _, c in polys]
    best = min(harness_times)
    print(f"grid: {len(polys)} polynomials, degree {min(degrees)}..{max(degrees)}")
    print(f"harness stability (whole command, best of {args.repeat}): {best:.3f} s "
          f"(all runs: {', '.join(f'{t:.3f}' for t in harness_times)})")
    print(f"numpy.roots on the same polynomials: {numpy_time:.2f} s")
    print(f"ratio numpy / harness: {numpy_time / best:.0f}")
    k, f, _ = polys[worst]
    print(f"largest |harness - numpy| of the largest modulus: {diffs[worst]:.2e} at k = {k}, f = {f}")
    ok = bool(diffs.max() <= 1e-6)
    print("agreement to 1e-6 on every grid point:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
