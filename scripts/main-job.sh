#!/usr/bin/env bash
# The main job: build the FMUs (binaries for linux64, against glibc 2.17, and
# win64; FMI 2.0 FMUs in out/fmus, FMI 3.0 ones in out/fmus3), then run the
# paper's Example 1 (DC motor, random network delays of 0..25 samples in both
# channels) through them with the harness, writing out/example1_random25.csv
# and a plot like Fig. 4.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# Clarabel's SDP cones (harness stability) link the system's BLAS and LAPACK.
if ! dpkg -s liblapack-dev libblas-dev >/dev/null 2>&1; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends liblapack-dev libblas-dev
fi
cargo build --release -p harness
bash scripts/fmu-binaries.sh
./target/release/harness pack --out out/fmus
./target/release/harness pack --fmi 3 --out out/fmus3
./target/release/harness run tests/systems/example1_random25.ssd \
    --input tests/systems/example1_reference.csv \
    --out out/example1_random25.csv \
    --plot out/example1_random25.png
echo "wrote out/example1_random25.csv and out/example1_random25.png"
