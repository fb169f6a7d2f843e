"""Fig. 5 benchmark: `harness stability` against `numpy.roots` on the same polynomials.

In one run:
1. `harness stability` writes the grid's polynomials of eq. (29) (`--polys`, format in
   harness/src/stability/mod.rs) and, in separate timed runs, the grid CSV alone;
2. numpy.roots computes every polynomial's roots (timed), twice: on the coefficients as
   written, and on the same polynomial in the scaled variable w = z / rho, rho the
   geometric mean of the root moduli (`scaled_roots`);
3. the largest root modulus of each grid point is compared, to 1e-6: numpy on the scaled
   variable must agree everywhere; where numpy on the raw coefficients disagrees, its
   largest root is checked independently (residual, argument principle).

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
    parser.add_argument("--winding", type=int, default=40,
                        help="points where they differ to check by the argument principle")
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
    numpy_roots = [np.roots(c) for _, _, c in polys]
    numpy_max = [np.abs(r).max() if r.size else 0.0 for r in numpy_roots]
    numpy_time = time.perf_counter() - start
    start = time.perf_counter()
    scaled_max = [np.abs(r).max() if r.size else 0.0 for r in (scaled_roots(c) for _, _, c in polys)]
    scaled_time = time.perf_counter() - start

    if len(polys) != len(grid):
        print(f"{len(polys)} polynomials but {len(grid)} CSV rows", file=sys.stderr)
        return 1
    degrees = [c.size - 1 for _, _, c in polys]
    best = min(harness_times)
    print(f"grid: {len(polys)} polynomials, degree {min(degrees)}..{max(degrees)}")
    print(f"harness stability (whole command, best of {args.repeat}): {best:.3f} s "
          f"(all runs: {', '.join(f'{t:.3f}' for t in harness_times)})")
    print(f"numpy.roots on the coefficients: {numpy_time:.2f} s, ratio numpy / harness "
          f"{numpy_time / best:.0f}")
    print(f"numpy.roots in the scaled variable: {scaled_time:.2f} s, ratio numpy / harness "
          f"{scaled_time / best:.0f}")
    scaled_diffs = np.array([abs(grid[(k, f)] - m) for (k, f, _), m in zip(polys, scaled_max)])
    scaled_agree = int((scaled_diffs <= 1e-6).sum())
    print(f"largest modulus within 1e-6 of numpy in the scaled variable: {scaled_agree} of "
          f"{len(polys)} points (largest difference {scaled_diffs.max():.1e})")
    diffs = np.array([abs(grid[(k, f)] - m) for (k, f, _), m in zip(polys, numpy_max)])
    agree = diffs <= 1e-6
    print(f"largest modulus within 1e-6 of numpy on the coefficients: {int(agree.sum())} of {len(polys)} points "
          f"(largest difference there {diffs[agree].max() if agree.any() else 0.0:.1e})")
    # Where they differ, decide independently who is right. Numpy's largest
    # root must be a root: its relative residual |p(z)| / sum |p_i| |z|^(n-i)
    # is ~1e-15 for a backward-stable root. And the argument principle on the
    # circle between the two answers counts the roots inside it (at an even
    # sample of the points: each count evaluates p at up to 4 million points).
    disagree = np.flatnonzero(~agree)
    if disagree.size == 0:
        ok = scaled_agree == len(polys)
        print("within 1e-6 of numpy everywhere, both ways:", "yes" if ok else "NO")
        return 0 if ok else 1
    residuals = np.array([
        abs(np.polyval(polys[i][2], z)) / np.polyval(np.abs(polys[i][2]), abs(z))
        for i in disagree
        for z in [numpy_roots[i][np.argmax(np.abs(numpy_roots[i]))]]
    ])
    not_roots = int((residuals > 1e-8).sum())
    print(f"where they differ by more than 1e-6 ({len(disagree)} points): numpy's largest root has "
          f"relative residual {residuals.min():.1e} .. {residuals.max():.1e}; above 1e-8 (not a root) "
          f"at {not_roots}")
    gaps = np.array([abs(grid[polys[i][:2]] - numpy_max[i]) for i in disagree])
    print(f"  differences {gaps.min():.1e} .. {gaps.max():.1e}")
    checked = disagree[:: max(1, len(disagree) // args.winding)]
    refuted_numpy = refuted_harness = 0
    for i in checked:
        k, f, c = polys[i]
        ours, theirs = grid[(k, f)], numpy_max[i]
        radius = np.sqrt(ours * theirs)
        count = roots_inside(c, radius, abs(np.log(theirs / ours)) / 2)
        n = c.size - 1
        if theirs > ours:
            # All roots inside a circle below numpy's root: it is no root.
            wrong_numpy, wrong_harness = count == n, count < n
        else:
            # A root outside a circle above numpy's largest: numpy missed it.
            wrong_numpy, wrong_harness = count < n, count == n
        refuted_numpy += wrong_numpy
        refuted_harness += wrong_harness
        if wrong_harness:
            print(f"  k = {k}, f = {f}: harness {ours:.9f}, numpy {theirs:.9f}: {count} of {n} roots "
                  f"inside radius {radius:.9f}")
    print(f"  argument principle at {len(checked)} of them: numpy refuted at {refuted_numpy}, "
          f"harness at {refuted_harness}")
    refuted_ok = refuted_harness == 0 and refuted_numpy == len(checked) and not_roots == len(disagree)
    print("where numpy on the coefficients differs, numpy refuted at every point checked:",
          "yes" if refuted_ok else "NO")
    ok = refuted_ok and scaled_agree == len(polys)
    print("within 1e-6 of numpy in the scaled variable at every grid point:",
          "yes" if scaled_agree == len(polys) else "NO")
    return 0 if ok else 1


def scaled_roots(c: np.ndarray) -> np.ndarray:
    """numpy.roots of c (numpy order) in the variable w = z / rho, times rho, with rho =
    |c_n / c_0|^(1/n) the geometric mean of the root moduli: the same polynomial, but its
    coefficients, which here fall off geometrically to 1e-64, are levelled. numpy's
    eigenvalues are backward stable only normwise (1e-16 of the largest coefficient),
    which on the raw coefficients moves small roots out past the dominant one."""
    n = c.size - 1
    rho = abs(c[-1] / c[0]) ** (1.0 / n) if n > 0 else 1.0
    if not (np.isfinite(rho) and rho > 0.0):
        rho = 1.0
    with np.errstate(divide="ignore"):
        magnitude = np.log(np.abs(c)) - np.arange(n + 1) * np.log(rho)
    return np.roots(np.sign(c) * np.exp(magnitude)) * rho


def roots_inside(c: np.ndarray, radius: float, gap: float) -> int:
    """The number of roots of c (numpy order) inside |z| < radius: the winding
    number of p on the circle, sampled densely enough to resolve roots at the
    relative distance `gap` from it (about 40 samples per gap)."""
    points = int(np.clip(40.0 / max(gap, 1e-12), 1 << 14, 1 << 22))
    phase = np.empty(points + 1)
    for chunk in np.array_split(np.arange(points + 1), max(1, points >> 18)):
        z = radius * np.exp(2j * np.pi * chunk / points)
        phase[chunk] = np.angle(np.polyval(c, z))
    phase = np.unwrap(phase)
    return int(round((phase[-1] - phase[0]) / (2.0 * np.pi)))


if __name__ == "__main__":
    sys.exit(main())
