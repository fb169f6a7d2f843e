#!/usr/bin/env bash
# Runs the harness on every scenario in tests/systems under valgrind's
# memcheck: any invalid access, use of uninitialised memory, or leak
# definitely or indirectly lost fails. ("Possibly lost" blocks are listed but
# not counted: the only one is std's handle of the main thread, made when the
# tempfile crate seeds its random names.)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
HARNESS=./target/release/harness
[ -x "$HARNESS" ] || cargo build --release --quiet -p harness
failed=0
for system in tests/systems/*.ssd; do
    name=$(basename "$system" .ssd)
    input=()
    if [ -f "tests/systems/${name}_reference.csv" ]; then
        input=(--input "tests/systems/${name}_reference.csv")
    elif [[ $name == example1_* ]]; then
        input=(--input tests/systems/example1_reference.csv)
    fi
    log=$(mktemp)
    if valgrind --quiet --keep-debuginfo=yes --leak-check=full \
        --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
        --error-exitcode=99 "$HARNESS" run "$system" "${input[@]}" >/dev/null 2>"$log"; then
        echo "memcheck $name: no invalid access, no leak"
    else
        echo "memcheck $name: FAILED"; cat "$log"; failed=1
    fi
    rm -f "$log"
done
exit $failed
