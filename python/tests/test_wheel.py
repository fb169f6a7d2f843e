"""The wheel as a user gets it: `pip wheel ./python` builds one manylinux2014
wheel with the extension and the FMUs inside; installed into a fresh venv in
an empty folder (no checkout on sys.path, no $NPC_FMU_DIR), it runs the README
example, a design, a small Dask study read back with pandas and the notebooks
of python/examples."""

import json
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from npc_fmu.descriptions import REPO, model_names

PYTHON = REPO / "python"
FMUS = REPO / "out" / "fmus"


def run(command, **options):
    done = subprocess.run(command, capture_output=True, text=True, **options)
    assert done.returncode == 0, f"{command} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}"
    return done.stdout


def test_the_build_tools_are_the_pinned_ones():
    """The isolated build of `pip wheel ./python` installs the backend's
    requirements; they are the versions this venv pins, with which the
    fixture below builds."""
    import tomllib

    backend = tomllib.loads((PYTHON / "pyproject.toml").read_text())["build-system"]["requires"]
    pins = set((PYTHON / "requirements.txt").read_text().split())
    assert backend and set(backend) <= pins, backend


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """`pip wheel ./python`, here without build isolation: with this venv's
    pinned build tools (above), so cargo reuses the editable install's
    compilation instead of building the extension again (2 minutes)."""
    folder = tmp_path_factory.mktemp("wheel")
    path = f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "--quiet", "-w", str(folder), str(PYTHON)],
        env=dict(os.environ, PATH=path))
    (built,) = folder.glob("*.whl")
    return built


@pytest.fixture(scope="module")
def user(wheel, tmp_path_factory):
    """A fresh venv with the wheel and its study extra, and a function that
    runs Python code in it from an empty folder, isolated from this checkout."""
    venv = tmp_path_factory.mktemp("venv")
    run([sys.executable, "-m", "venv", str(venv)])
    python = venv / "bin" / "python"
    # The versions the checkout pins (a constraint names no extras).
    pins = venv / "constraints.txt"
    pins.write_text(re.sub(r"\[[^]]*\]", "", (PYTHON / "requirements.txt").read_text()))
    run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
         f"{wheel}[study]", "scipy", "nbclient", "ipykernel", "-c", str(pins)])
    home = tmp_path_factory.mktemp("empty")
    env = {key: value for key, value in os.environ.items()
           if key not in ("NPC_FMU_DIR", "PYTHONPATH", "VIRTUAL_ENV")}

    def python_in_venv(*arguments: str) -> str:
        # -I: neither the current folder nor PYTHON* variables reach sys.path.
        return run([str(python), "-I", *arguments], cwd=home, env=env)

    return python_in_venv, home


def test_the_wheel_is_manylinux2014(wheel):
    assert re.search(r"manylinux_2_17_x86_64|manylinux2014_x86_64", wheel.name), wheel.name
    shown = run([sys.executable, "-m", "auditwheel", "show", str(wheel)])
    assert re.search(r'consistent with the\s+following platform tag:\s+"manylinux_2_17_x86_64"', shown), shown


def test_the_wheel_holds_the_package_the_fmus_and_nothing_else(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        models = model_names(REPO / "modelDescription")
        for model in models:
            assert archive.read(f"npc_fmu/fmus/{model}.fmu") == (FMUS / f"{model}.fmu").read_bytes(), model
            assert (archive.read(f"npc_fmu/modelDescription/{model}.xml")
                    == (REPO / "modelDescription" / f"{model}.xml").read_bytes()), model
    code = {f"npc_fmu/{path.name}" for path in (PYTHON / "npc_fmu").glob("*.py")}
    data = {f"npc_fmu/fmus/{m}.fmu" for m in models} | {f"npc_fmu/modelDescription/{m}.xml" for m in models}
    native = [name for name in names if re.fullmatch(r"npc_fmu/_native\.[\w.-]+\.so", name)]
    assert len(native) == 1, names
    others = set(names) - code - data - set(native)
    assert all(name.startswith("npc_fmu-0.1.0.dist-info/") for name in others), sorted(others)
    assert code <= set(names)


def test_the_readme_example_runs_from_the_installed_wheel(user):
    from test_readme import readme_example

    python, home = user
    where = python("-c", "import npc_fmu, npc_fmu.loop as l; print(npc_fmu.__file__); print(l.fmu_folder()[0])")
    package, fmus = where.splitlines()
    assert "site-packages" in package and not package.startswith(str(REPO)), package
    assert Path(fmus) == Path(package).parent / "fmus"
    printed = python("-c", readme_example())
    assert re.fullmatch(r"starved samples: \d+\noldest control packet applied: \d+ samples\n", printed), printed
    assert (home / "example1_random.png").is_file()


def test_a_design_runs_from_the_installed_wheel(user):
    """A plant not of the paper, designed for delays 0..6 and 0..3: through
    the FMUs under those random delays, the nominal step response to 1e-9."""
    python, _ = user
    code = (
        "import numpy as np\n"
        "from npc_fmu import run_loop, step_reference\n"
        "from npc_fmu.design import design\n"
        "d = design(([2.0], [1.0, 0.6, 1.0]), ts=0.5, fwd=6, bwd=3, bandwidth=0.5, damping=0.8)\n"
        "result = run_loop(d.config, d.step.size, step_reference(0))\n"
        "print(d.config.generator.N, result['age'].max() > 0, np.abs(result['y'] - d.step).max() < 1e-9)\n"
    )
    assert python("-c", code) == "6 True True\n"


def test_a_small_dask_study_runs_from_the_installed_wheel(user):
    python, home = user
    printed = python("-m", "npc_fmu.montecarlo", "--out", "study", "--bounds", "0,5", "--drops", "0",
                     "--gains", "1", "--seeds", "4", "--chunk-size", "4", "--workers", "1", "--no-exact")
    assert printed.startswith("16 trials of 200 samples"), printed  # 2 bounds x NPC on, off x 4 seeds
    rows = python("-c", "import pandas as pd; t = pd.read_parquet('study'); "
                        "print(len(t), sorted(set(t['status'])), sorted(set(t['gain'])))")
    assert rows == "16 ['ok'] [1.0]\n"


NOTEBOOKS = sorted((PYTHON / "examples").glob("*.ipynb"))


def test_there_are_the_three_notebooks_and_they_are_stored_without_outputs():
    assert [path.stem for path in NOTEBOOKS] == ["design", "example1", "study"]
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "code":
                assert cell["outputs"] == [] and cell["execution_count"] is None, path.name


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda path: path.stem)
def test_the_notebook_runs_headless_against_the_installed_wheel(user, notebook):
    """nbclient runs every cell in a kernel of the fresh venv; a cell that
    raises fails the run (CellExecutionError names the cell)."""
    python, home = user
    code = (
        "import sys, nbformat, nbclient\n"
        "book = nbformat.read(sys.argv[1], as_version=4)\n"
        "nbclient.NotebookClient(book, timeout=600, kernel_name='python3',\n"
        "                        resources={'metadata': {'path': sys.argv[2]}}).execute()\n"
        "errors = [o for c in book.cells for o in c.get('outputs', []) if o.output_type == 'error']\n"
        "print(len(book.cells), len(errors))\n"
    )
    folder = home / f"notebook-{notebook.stem}"
    folder.mkdir()
    cells = len(json.loads(notebook.read_text())["cells"])
    assert python("-c", code, str(notebook), str(folder)) == f"{cells} 0\n"
