"""The documentation names only what exists: every `harness SUBCOMMAND
--option` and `python -m npc_fmu.MODULE --option` in the project's Markdown
is one the program's own --help lists, and every `from npc_fmu... import
NAME` and `npc_fmu.module.name` resolves."""

import importlib
import importlib.util
import re
import subprocess
import sys

from npc_fmu.descriptions import REPO
from scenarios import HARNESS

DOCUMENTS = sorted([REPO / "README.md", REPO / "ARCHITECTURE.md", REPO / "BENCHMARKS.md",
                    REPO / "python" / "README.md", *(REPO / "docs").glob("*.md")])
OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def code(document) -> list[tuple[int, str]]:
    """(line, text) of the code in a Markdown document: code spans, fenced
    blocks and indented blocks, continuation lines (a trailing \\) joined."""
    found, fenced = [], False
    lines = document.read_text().splitlines()
    for number, line in enumerate(lines, 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if fenced or line.startswith("    "):
            found.append((number, line))
        found += [(number, span) for span in re.findall(r"`([^`]+)`", line)]
    joined = []
    for number, text in found:
        if joined and joined[-1][1].endswith("\\") and number == joined[-1][2] + 1:
            joined[-1] = (joined[-1][0], joined[-1][1][:-1] + " " + text.strip(), number)
        else:
            joined.append((number, text, number))
    return [(number, text) for number, text, _ in joined]


def commands(program: str, documents=DOCUMENTS) -> list[tuple[str, str, int, str]]:
    """(document, subcommand or module, line, the rest of the command) for
    every `program WORD ...` in the documents' code."""
    found = []
    for document in documents:
        for number, text in code(document):
            for match in re.finditer(rf"(?:^|[\s/]){program} ([a-z][\w.-]*)([^|;&]*)", text):
                found.append((document.name, match[1], number, match[2]))
    return found


def options_of(arguments: list[str]) -> set[str] | None:
    """The options `arguments --help` lists; None if it fails."""
    shown = subprocess.run(arguments + ["--help"], capture_output=True, text=True)
    return set(OPTION.findall(shown.stdout)) if shown.returncode == 0 else None


def unknown_harness_options(documents=DOCUMENTS) -> list[str]:
    known = {None: options_of([str(HARNESS)])}
    unknown = []
    for document, sub, line, rest in commands("harness", documents):
        if sub not in known:
            known[sub] = options_of([str(HARNESS), sub])
        if known[sub] is None:
            unknown.append(f"{document}:{line}: harness {sub} is no subcommand")
            continue
        unknown += [f"{document}:{line}: harness {sub} {o}" for o in OPTION.findall(rest)
                    if o not in known[sub] | known[None]]
    return unknown


def test_every_documented_harness_option_exists():
    assert len(commands("harness")) > 30, "the documents' harness commands were not found"
    assert unknown_harness_options() == []


def test_the_option_check_catches_a_made_up_option(tmp_path):
    document = tmp_path / "made_up.md"
    document.write_text("Run `harness sweep SYSTEM --compare-workers 2` or `harness frobnicate`.\n")
    assert unknown_harness_options([document]) == [
        "made_up.md:1: harness sweep --compare-workers", "made_up.md:1: harness frobnicate is no subcommand"]


def test_every_documented_module_option_exists():
    used = [c for c in commands(r"python -m") if c[1].startswith("npc_fmu.")]
    assert used, "no python -m npc_fmu... in the documents"
    unknown = []
    for module in sorted({c[1] for c in used}):
        known = options_of([sys.executable, "-m", module])
        assert known is not None, f"python -m {module} --help fails"
        unknown += [f"{d}:{line}: python -m {m} {o}" for d, m, line, rest in used if m == module
                    for o in OPTION.findall(rest) if o not in known]
    assert not unknown, "\n".join(unknown)


def resolves(module: str, name: str) -> bool:
    """`module.name` is an attribute or a submodule."""
    try:
        if hasattr(importlib.import_module(module), name):
            return True
        return importlib.util.find_spec(f"{module}.{name}") is not None
    except ImportError:
        return False


def test_every_documented_import_resolves():
    unresolved, checked = [], 0
    for document in DOCUMENTS:
        text = document.read_text()
        names = [(m[1], n.strip().split(" as ")[0]) for m in
                 re.finditer(r"from (npc_fmu[\w.]*) import ([\w, ]+)", text) for n in m[2].split(",")]
        # npc_fmu.module.name(...) and `npc_fmu.module` or `npc_fmu.module.name`.
        names += [(m[1], m[2]) for m in re.finditer(r"\b(npc_fmu(?:\.[a-z_]+)*)\.([A-Za-z_]\w*)[(`]", text)]
        if document.name == "README.md" and document.parent.name == "python":
            # The notebook API's entries, `name(...)`, are imported from npc_fmu.
            api = text.split("## The notebook API", 1)[1].split("\n## ", 1)[0]
            names += [("npc_fmu", m[1]) for m in re.finditer(r"^- `(\w+)\(", api, flags=re.M)]
        for module, name in names:
            checked += 1
            if not resolves(module, name):
                unresolved.append(f"{document.name}: {module}.{name}")
    assert checked > 20, checked
    assert not unresolved, "\n".join(unresolved)
    assert not resolves("npc_fmu.montecarlo", "make_tasks")


def test_the_run_check_names_each_documented_command_never_run(tmp_path):
    from docs_exercised import unexercised
    document = tmp_path / "doc.md"
    document.write_text("Run `harness sweep S --seeds 4 --threads 2`, then `harness expand S`,\n"
                        "and `python -m npc_fmu.figures --out D`.\n")
    log = ["harness\t--max-unpacked\t1G\tsweep\tS\t--seeds=4", "harness\tsweep\t--help-me",
           "python -m npc_fmu.figures\t--out\tD"]
    assert unexercised(log, [document]) == [
        "doc.md:1: harness sweep --threads was never used", "doc.md:1: harness expand was never run"]
    assert unexercised(log + ["harness\trun\texpand\t--threads\t2", "harness\texpand\tS"], [document]) == [
        "doc.md:1: harness sweep --threads was never used"]
    assert unexercised(log + ["harness\tsweep\tS\t--threads\t1", "harness\texpand"], [document]) == []
