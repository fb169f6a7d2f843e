"""The PEP 517 backend of the npc_fmu wheel: maturin, with the two things a
standard `pip wheel ./python` cannot say to it.

- Linking: the extension `npc_fmu._native` is linked with zig against glibc
  2.17, the level of the FMUs' linux64 binaries, so the wheel is tagged
  manylinux2014 and the two agree. `MATURIN_PEP517_ARGS`, if set, replaces
  these arguments.
- The FMUs: a wheel carries the FMUs and model descriptions of the
  repository's own build (`<repo>/out/fmus`, written by `harness pack`, and
  `<repo>/modelDescription`). They are copied into the package for the build
  and removed after it, so a checkout never holds a second, stale copy. An
  editable install reads them from the checkout and copies nothing.
"""

from __future__ import annotations

import os
import shutil
from contextlib import contextmanager
from pathlib import Path

import maturin

PYTHON = Path(__file__).resolve().parents[1]
REPO = PYTHON.parent
PACKAGE = PYTHON / "npc_fmu"
DESCRIPTIONS = REPO / "modelDescription"
FMUS = REPO / "out" / "fmus"
LINKING = "--zig --compatibility manylinux2014"


def _staged_files() -> dict[Path, Path]:
    """Packaged path -> source of every file a wheel carries besides the code:
    one FMU per committed model description, and the description."""
    names = sorted(path.stem for path in DESCRIPTIONS.glob("*.xml"))
    if not names:
        raise RuntimeError(f"no model descriptions (*.xml) in {DESCRIPTIONS}: the wheel is built from a checkout")
    missing = [f"{name}.fmu" for name in names if not (FMUS / f"{name}.fmu").is_file()]
    if missing:
        raise RuntimeError(
            f"{', '.join(missing)} not found in {FMUS}: the wheel carries the FMUs of this checkout's build; "
            f"write them first with `bash scripts/main-job.sh` in {REPO}"
        )
    files = {PACKAGE / "fmus" / f"{name}.fmu": FMUS / f"{name}.fmu" for name in names}
    files.update({PACKAGE / "modelDescription" / f"{name}.xml": DESCRIPTIONS / f"{name}.xml" for name in names})
    return files


@contextmanager
def _staged():
    folders = (PACKAGE / "fmus", PACKAGE / "modelDescription")
    for folder in folders:
        if folder.exists():
            raise RuntimeError(f"{folder} exists: it is staged only during a wheel build; remove it")
    try:
        for target, source in _staged_files().items():
            target.parent.mkdir(exist_ok=True)
            shutil.copyfile(source, target)
        yield
    finally:
        for folder in folders:
            shutil.rmtree(folder, ignore_errors=True)


def _linking():
    os.environ.setdefault("MATURIN_PEP517_ARGS", LINKING)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    _linking()
    with _staged():
        return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    _linking()
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)


get_requires_for_build_wheel = maturin.get_requires_for_build_wheel
get_requires_for_build_editable = maturin.get_requires_for_build_editable
prepare_metadata_for_build_wheel = maturin.prepare_metadata_for_build_wheel
prepare_metadata_for_build_editable = maturin.prepare_metadata_for_build_editable
