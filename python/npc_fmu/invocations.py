"""The record of command-line invocations the test command keeps: with
``$NPC_INVOCATION_LOG`` set, each ``python -m npc_fmu.MODULE`` appends its
arguments to that file as the harness does (python/tests/docs_exercised.py
checks that every documented command was run)."""

import os
import sys
from collections.abc import Sequence

INVOCATION_LOG = "NPC_INVOCATION_LOG"


def record_invocation(program: str, argv: Sequence[str] | None) -> None:
    """Append `program` and its arguments, tab-separated, as one line."""
    log = os.environ.get(INVOCATION_LOG)
    if not log:
        return
    arguments = sys.argv[1:] if argv is None else list(argv)
    words = [program, *(str(word).replace("\t", " ").replace("\n", " ") for word in arguments)]
    try:
        with open(log, "a", encoding="utf-8") as file:
            file.write("\t".join(words) + "\n")
    except OSError as error:
        print(f"{program}: warning: cannot append to {log} (${INVOCATION_LOG}): {error}", file=sys.stderr)
