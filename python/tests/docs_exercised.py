"""Every documented command was run: each `harness SUBCOMMAND --option` and
`python -m npc_fmu.MODULE --option` in the project's Markdown (test_docs.py
finds them) against the log of invocations the test command keeps
($NPC_INVOCATION_LOG; the harness and npc_fmu's command lines append to it).

    python python/tests/docs_exercised.py LOG
"""

import sys
from pathlib import Path

from test_docs import DOCUMENTS, OPTION, commands


def invoked(lines: list[str]) -> dict[str, set[str]]:
    """The options each program and subcommand was run with: keys
    "harness SUB" and "python -m npc_fmu.MODULE"; options without `=VALUE`."""
    runs: dict[str, set[str]] = {}
    subcommands = {sub for _, sub, _, _ in commands("harness")}
    for line in lines:
        program, *arguments = line.rstrip("\n").split("\t")
        if program == "harness":
            sub = next((word for word in arguments if word in subcommands), None)
            if sub is None:
                continue
            program = f"harness {sub}"
        options = {word.split("=", 1)[0] for word in arguments if OPTION.fullmatch(word.split("=", 1)[0])}
        runs.setdefault(program, set()).update(options)
    return runs


def documented(documents=DOCUMENTS) -> list[tuple[str, str, set[str]]]:
    """(where, program, options) for every documented command."""
    found = [(f"{d}:{line}", f"harness {sub}", set(OPTION.findall(rest)))
             for d, sub, line, rest in commands("harness", documents)]
    found += [(f"{d}:{line}", f"python -m {module}", set(OPTION.findall(rest)))
              for d, module, line, rest in commands("python -m", documents) if module.startswith("npc_fmu.")]
    return found


def unexercised(lines: list[str], documents=DOCUMENTS) -> list[str]:
    """The documented commands, or their options, no invocation used."""
    runs = invoked(lines)
    missing = []
    for where, program, options in documented(documents):
        if program not in runs:
            missing.append(f"{where}: {program} was never run")
        missing += [f"{where}: {program} {option} was never used" for option in sorted(options - runs.get(program, set()))]
    return missing


def main(log: str) -> int:
    lines = Path(log).read_text(encoding="utf-8").splitlines()
    missing = unexercised(lines)
    if missing:
        print("documented but not run by the test command:\n  " + "\n  ".join(missing), file=sys.stderr)
        return 1
    entries = documented()
    print(f"each of the {len(entries)} documented commands ({len({p for _, p, _ in entries})} programs) "
          f"was run with its options, among {len(lines)} invocations")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__.rsplit("\n\n", 1)[1].strip())
    sys.exit(main(sys.argv[1]))
