"""`python -m npc_fmu.figures`: the paper's figures through the FMUs, and the
deviation table checked against the numpy reference loop."""

import re
import subprocess
import sys

import numpy as np
import pytest

from npc_fmu.config import example2
from npc_fmu.figures import EXAMPLE2_STEPS
from npc_fmu.reference import simulate_loop

ROW = re.compile(r"^Fig\. (\d)\s+(.+?)\s+(\S+)\s+(\d+)$")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def figures(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    done = subprocess.run(
        [sys.executable, "-m", "npc_fmu.figures", "--out", str(out), "--fmu-dir", str(fmu_dir)],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    return out, done.stdout


def table_rows(text):
    rows = {}
    for line in text.splitlines()[1:]:
        match = ROW.match(line)
        assert match, f"not a table row: {line!r}"
        rows[int(match[1])] = (float(match[3]), int(match[4]))
    return rows


def reference_deviation(case, steps):
    """Example 2's max |y - y_free| by the numpy reference: the NPC loop with
    delays against the same loop without (the nominal controller, Fig. 6)."""
    y = simulate_loop(example2(case), steps, 0.0)["y"]
    y_free = simulate_loop(example2("delay-free"), steps, 0.0)["y"]
    return np.abs(y - y_free).max()


def test_figures_are_written(figures):
    out, stdout = figures
    for number in (2, 3, 4, 6, 7, 8, 9):
        png = (out / f"fig{number}.png").read_bytes()
        assert png.startswith(PNG_SIGNATURE) and len(png) > 10_000, f"fig{number}.png"
    assert (out / "deviations.txt").read_text() == stdout


def test_deviation_table(figures):
    rows = table_rows(figures[1])
    assert sorted(rows) == [2, 3, 4, 6, 7, 8, 9]
    # Delays within the horizon are compensated exactly (Figs. 3, 4) and NPC
    # without delay is the nominal controller (Figs. 2, 6).
    for number in (2, 3, 4, 6):
        assert rows[number][0] < 1e-9, (number, rows[number])
    # Example 2 starts away from rest: the start is not compensated; case b is unstable.
    for number, case in ((7, "a"), (8, "b"), (9, "c")):
        expected = reference_deviation(case, EXAMPLE2_STEPS)
        assert rows[number][0] == pytest.approx(expected, rel=1e-3), (number, case)
    assert rows[8][0] > 1000 and rows[8][1] == EXAMPLE2_STEPS - 1  # still growing at the end
    assert rows[7][0] < 20 and rows[9][0] < 20
