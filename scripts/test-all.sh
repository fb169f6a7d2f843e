#!/usr/bin/env bash
# Every test of the project, on a fresh machine: installs what the tests need
# (Debian packages, a Python virtual environment with the pinned PyPI
# packages; the Rust tests take pythonfmu and fmucontainer from it, or from
# the venv named by NPC_PYTHON_VENV), then runs the
# Rust checks and tests, packs the FMUs and runs the Python tests against them.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
VENV=$ROOT/python/.venv

# One build from scratch: incremental caches and full debug info would only
# fill the disk (together about 3 of the 6 GiB a fresh clone's target took);
# line tables keep file and line in backtraces.
export CARGO_INCREMENTAL=0
export CARGO_PROFILE_DEV_DEBUG=line-tables-only

step() { printf '\n== %s (at %d s)\n' "$*" "$SECONDS"; }

# Every harness and python -m npc_fmu... run appends its arguments here; the
# last step checks that each documented command and option was among them.
export NPC_INVOCATION_LOG=$ROOT/target/invocations.log
mkdir -p target
: >"$NPC_INVOCATION_LOG"

step "Debian packages"
# libclang-dev: bindgen in fmi-sys, the importer the harness's tests check against;
# valgrind: the memory check of the harness on every scenario;
# liblapack-dev, libblas-dev: Clarabel's SDP cones in harness stability;
# time: GNU time, the peak memory of the harness in its hostile-input tests;
# gcc-mingw-w64-x86-64: the win64 FMU binaries; wine64: running them;
# binutils: objdump, which the glibc-version test of the linux64 binaries checks against.
missing=()
for package in libclang-dev valgrind liblapack-dev libblas-dev time gcc-mingw-w64-x86-64 wine64 binutils; do
    dpkg -s "$package" >/dev/null 2>&1 || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

step "Python environment ($VENV)"
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check -r python/requirements.txt
# The editable install builds the native extension npc_fmu._native (maturin,
# linked with zig against glibc 2.17, python/build_backend/npc_fmu_build.py)
# with the venv's pinned build tools, so that the wheel test's build reuses
# this one's compilation.
PATH=$VENV/bin:$PATH "$VENV/bin/pip" install --quiet --disable-pip-version-check --no-build-isolation -e python

step "Rust: formatting and lints"
cargo fmt --all --check
cargo clippy --workspace --all-targets --quiet -- -D warnings

step "Rust: the generic harness, without the NPC crate"
# Without the default feature `npc` the harness is a general FMI 2.0 master:
# it must build and pass its own tests without fmu-npc, Clarabel or BLAS.
cargo build --quiet -p harness --no-default-features
cargo test --quiet -p harness --no-default-features --lib
if cargo tree -p harness --no-default-features -e normal,build --prefix none |
    grep -E '^(fmu-npc|fmi-export|clarabel|blas|lapack|netlib)'; then
    echo "the generic harness depends on the crates above" >&2
    exit 1
fi
echo "cargo tree for harness --no-default-features lists none of fmu-npc, fmi-export, clarabel, blas, lapack"

step "Rust: tests"
cargo test --workspace --quiet

step "FMUs: linux64 (glibc 2.17) and win64 binaries, the Windows harness, FMI 2.0 and 3.0 FMUs"
bash scripts/fmu-binaries.sh --win64-harness
# The main job as the README gives it (its builds are done by now): the FMI
# 2.0 FMUs in out/fmus, the FMI 3.0 ones in out/fmus3 (python/tests/
# test_fmi3.py runs them) and Example 1 through them.
bash scripts/main-job.sh

step "Memory: the harness on every scenario under valgrind"
bash scripts/memcheck.sh

step "Fuzzing the FMI 2.0 and 3.0 interfaces for ${FUZZ_SECONDS:=40} s each (cargo-fuzz, AddressSanitizer)"
command -v cargo-fuzz >/dev/null || cargo install --quiet --locked cargo-fuzz
# cargo-fuzz needs -Zsanitizer; RUSTC_BOOTSTRAP lets the stable toolchain accept it.
(
    cd fmu-npc
    # Every input that once failed, then a bounded search for new ones.
    RUSTC_BOOTSTRAP=1 cargo fuzz run fmi_calls fuzz/regressions/* 2>&1 | grep -c "^Executed" |
        xargs printf 'replayed %s past failure(s) without a crash\n'
    for target in fmi_calls fmi3_calls; do
        RUSTC_BOOTSTRAP=1 cargo fuzz run "$target" -- -max_total_time="$FUZZ_SECONDS" 2>&1 |
            tail -n 1 | sed "s/^/$target: /"
    done
)

step "Python: tests"
# Two processes (pytest-xdist), each test file in one of them. The container
# FMU fmucontainer builds crashed once in fmi2Instantiate inside a worker
# process: the bundle tests run in this process, after the others.
NPC_FMU_DIR=$ROOT/out/fmus "$VENV/bin/python" -m pytest python/tests -q -p no:cacheprovider \
    -n 2 --dist loadfile --ignore python/tests/test_bundle.py
NPC_FMU_DIR=$ROOT/out/fmus "$VENV/bin/python" -m pytest python/tests/test_bundle.py -q -p no:cacheprovider

step "Docs: every documented command was run by a test"
"$VENV/bin/python" python/tests/docs_exercised.py "$NPC_INVOCATION_LOG"
echo "all tests passed in $SECONDS s"
