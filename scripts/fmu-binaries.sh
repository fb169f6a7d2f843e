#!/usr/bin/env bash
# Builds the FMU binary of every shipped platform, where `harness pack`
# finds them, installing what the builds need on a fresh Debian machine:
#
#   linux64  target/x86_64-unknown-linux-gnu/release/libfmu_npc.so, linked
#            against glibc 2.17 (manylinux2014) with cargo-zigbuild and zig
#            (PyPI packages, in the tools venv target/build-tools);
#   win64    target/x86_64-pc-windows-gnu/release/fmu_npc.dll, with Rust's
#            x86_64-pc-windows-gnu target and Debian's MinGW-w64 linker.
#
# With --win64-harness it also builds the Windows harness (harness.exe,
# without the `npc` feature), which the Wine test runs the systems with, and
# next to it the bcryptprimitives.dll that Rust's standard library imports
# and Wine 8 lacks (scripts/wine/bcryptprimitives.c).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
TOOLS=$ROOT/target/build-tools
# The glibc the linux64 binary is linked against: the oldest that Rust's
# standard library supports, that of manylinux2014 (RHEL/CentOS 7).
GLIBC=2.17
WINDOWS=x86_64-pc-windows-gnu

win64_harness=false
for arg in "$@"; do
    case "$arg" in
        --win64-harness) win64_harness=true ;;
        *) echo "usage: $0 [--win64-harness]" >&2; exit 2 ;;
    esac
done

if ! dpkg -s gcc-mingw-w64-x86-64 >/dev/null 2>&1; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        gcc-mingw-w64-x86-64 >/dev/null
fi
rustup target list --installed | grep -qx "$WINDOWS" || rustup target add "$WINDOWS"
if [ ! -x "$TOOLS/bin/cargo-zigbuild" ]; then
    python3 -m venv "$TOOLS"
    "$TOOLS/bin/pip" install --quiet --disable-pip-version-check -r scripts/build-tools.txt
fi

PATH=$TOOLS/bin:$PATH cargo zigbuild --release --quiet -p fmu-npc \
    --target "x86_64-unknown-linux-gnu.$GLIBC"
cargo build --release --quiet -p fmu-npc --target "$WINDOWS"
if $win64_harness; then
    cargo build --release --quiet -p harness --no-default-features --target "$WINDOWS"
    x86_64-w64-mingw32-gcc -O2 -Wall -Wextra -Werror -shared -s scripts/wine/bcryptprimitives.c \
        -lbcrypt -o "target/$WINDOWS/release/bcryptprimitives.dll"
fi
