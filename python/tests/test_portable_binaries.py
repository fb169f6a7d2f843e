"""Every FMU carries binaries that load beyond this machine: binaries/linux64
asks for no glibc symbol newer than 2.17 (manylinux2014: RHEL/CentOS 7, Ubuntu
14.04 and later), and binaries/win64 runs: the Windows build of the harness,
under Wine, runs every scenario through the win64 binaries with the result of
the Linux run.

The Windows side needs harness.exe ($NPC_WIN64_HARNESS, by default the one
`bash scripts/fmu-binaries.sh --win64-harness` builds) and Wine's loader
($NPC_WINE, by default wine64 on PATH or Debian's /usr/lib/wine/wine64)."""

import csv
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from binaries import (
    PE_FILE_DLL,
    PE_MACHINE_AMD64,
    elf_version_needs,
    highest_glibc,
    highest_glibc_in_objdump,
    pe_header,
)
from conftest import MODEL_NAMES
from npc_fmu.descriptions import REPO

SYSTEMS = REPO / "tests" / "systems"
SCENARIOS = sorted(p.stem for p in SYSTEMS.glob("*.ssd"))
HARNESS = REPO / "target" / "release" / "harness"
WIN64_HARNESS = Path(
    os.environ.get("NPC_WIN64_HARNESS", REPO / "target" / "x86_64-pc-windows-gnu" / "release" / "harness.exe")
)
MANYLINUX2014_GLIBC = (2, 17)


def binary(fmu: Path, platform: str, extension: str) -> bytes:
    identifier = read_model_description(str(fmu)).coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu) as archive:
        return archive.read(f"binaries/{platform}/{identifier}.{extension}")


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_linux64_binaries_need_glibc_2_17_at_most(fmu_dir, tmp_path, name):
    data = binary(fmu_dir / f"{name}.fmu", "linux64", "so")
    needs = elf_version_needs(data)
    assert ("libc.so.6", "GLIBC_2.2.5") in needs, f"{name}: the base version of x86-64 glibc is among {needs}"
    highest = highest_glibc(needs)
    assert highest <= MANYLINUX2014_GLIBC, f"{name}: needs GLIBC_{'.'.join(map(str, highest))}: {needs}"
    # The same reading by binutils.
    library = tmp_path / f"{name}.so"
    library.write_bytes(data)
    objdump = subprocess.run(["objdump", "-T", str(library)], check=True, capture_output=True, text=True)
    assert highest_glibc_in_objdump(objdump.stdout) == highest


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_win64_binaries_are_x86_64_dlls(fmu_dir, name):
    machine, characteristics = pe_header(binary(fmu_dir / f"{name}.fmu", "win64", "dll"))
    assert machine == PE_MACHINE_AMD64, f"{name}: machine {machine:#x}"
    assert characteristics & PE_FILE_DLL, f"{name}: not a DLL ({characteristics:#x})"


def wine() -> list[str]:
    """The command that runs a Windows program, with its environment."""
    loader = os.environ.get("NPC_WINE") or shutil.which("wine64") or "/usr/lib/wine/wine64"
    assert Path(loader).is_file(), f"no Wine loader at {loader}: apt-get install wine64, or set $NPC_WINE"
    assert WIN64_HARNESS.is_file(), f"{WIN64_HARNESS} is missing: bash scripts/fmu-binaries.sh --win64-harness"
    return [loader, str(WIN64_HARNESS)]


@pytest.fixture(scope="session")
def wine_env(tmp_path_factory) -> dict[str, str]:
    """Wine's environment: headless (no display variables), quiet, and a
    prefix of its own in a temporary folder, made on first use."""
    headless = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    return {**headless, "WINEPREFIX": str(tmp_path_factory.mktemp("wine")), "WINEDEBUG": "-all"}


def run_arguments(scenario: str, out: Path) -> list[str]:
    """`run` of a scenario with its reference, as in tests/test_two_masters.py."""
    reference = SYSTEMS / f"{scenario.split('_')[0]}_reference.csv"
    inputs = ["--input", str(reference)] if reference.is_file() else []
    return ["run", str(SYSTEMS / f"{scenario}.ssd"), *inputs, "--out", str(out)]


def read_table(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in row] for row in rows[1:]])


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_win64_binaries_under_wine_give_the_linux_result(fmu_dir, tmp_path, wine_env, scenario):
    assert fmu_dir.resolve() == (REPO / "out" / "fmus").resolve(), "the scenarios use out/fmus"
    assert HARNESS.is_file(), f"{HARNESS} is missing: cargo build --release -p harness"
    linux, windows = tmp_path / "linux.csv", tmp_path / "windows.csv"
    subprocess.run([str(HARNESS), *run_arguments(scenario, linux)], check=True, capture_output=True, cwd=REPO)
    columns, expected = read_table(linux)
    # harness.exe is the generic harness, without the NPC convention that
    # the step is the FMUs' Ts: it is given the step the Linux run took.
    step = ["--step", repr(float(expected[1, 0] - expected[0, 0]))]
    done = subprocess.run(
        [*wine(), *run_arguments(scenario, windows), *step], capture_output=True, text=True, cwd=REPO, env=wine_env
    )
    assert done.returncode == 0, done.stdout + done.stderr
    windows_columns, got = read_table(windows)
    assert windows_columns == columns
    assert got.shape == expected.shape
    scale = np.maximum(np.abs(expected), 1.0)
    worst = np.max(np.abs(got - expected) / scale)
    assert worst <= 1e-12, f"{scenario}: win64 differs from linux64 by {worst:.3e} (relative)"


def test_an_fmu_error_under_wine_names_the_function_and_the_rule(tmp_path, wine_env):
    """The FMU logs through the harness's C logger, compiled by MinGW here."""
    systems = tmp_path / "tests" / "systems"
    systems.mkdir(parents=True)
    (tmp_path / "out").symlink_to(REPO / "out")
    text = (SYSTEMS / "example1_random25.ssd").read_text()
    bad = text.replace('name="N"><ssv:Integer value="25"', 'name="N"><ssv:Integer value="40"', 1)
    assert bad != text
    (systems / "bad.ssd").write_text(bad)
    done = subprocess.run(
        [*wine(), "run", str(systems / "bad.ssd"), "--stop-time", "3"], capture_output=True, text=True, env=wine_env
    )
    assert done.returncode != 0
    assert "fmi2ExitInitializationMode: parameter N = 40 is outside its range [0, 32]" in done.stderr, done.stderr
