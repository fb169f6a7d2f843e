#!/usr/bin/env bash
# The main job: build the four FMUs into out/fmus/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo run --release -p harness -- pack --out out/fmus
