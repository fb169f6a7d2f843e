#!/usr/bin/env bash
# The main job: build the four FMUs into out/fmus/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# Clarabel's SDP cones (harness stability) link the system's BLAS and LAPACK.
if ! dpkg -s liblapack-dev libblas-dev >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq --no-install-recommends liblapack-dev libblas-dev
fi
cargo run --release -p harness -- pack --out out/fmus
