#!/usr/bin/env bash
# Every test of the project, on a fresh machine: installs what the tests need
# (a Python virtual environment with the pinned PyPI packages), then runs the
# Rust checks and tests, packs the FMUs and runs the Python tests against them.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
VENV=$ROOT/python/.venv

step() { printf '\n== %s\n' "$*"; }

step "Debian packages"
# Clarabel's SDP cones (harness stability) link the system's BLAS and LAPACK.
if ! dpkg -s liblapack-dev libblas-dev >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq --no-install-recommends liblapack-dev libblas-dev
fi

step "Python environment ($VENV)"
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check -r python/requirements.txt
"$VENV/bin/pip" install --quiet --disable-pip-version-check -e python

step "Rust: formatting and lints"
cargo fmt --all --check
cargo clippy --workspace --all-targets --quiet -- -D warnings

step "Rust: tests"
cargo test --workspace --quiet

step "FMUs"
cargo run --release --quiet -p harness -- pack --out out/fmus

step "Python: tests"
NPC_FMU_DIR=$ROOT/out/fmus "$VENV/bin/python" -m pytest python/tests -q -p no:cacheprovider
