"""python/README.md's opening example, run verbatim."""

import re

import numpy as np

from npc_fmu.compare import first_difference
from npc_fmu.config import example1, step_reference
from npc_fmu.descriptions import REPO
from npc_fmu.reference import simulate_loop

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def readme_example() -> str:
    text = (REPO / "python" / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "python/README.md has no ```python block"
    return blocks[0]


def test_readme_example_runs_and_plots(fmu_dir, tmp_path, monkeypatch, capsys):
    code = readme_example()
    assert len(code.splitlines()) <= 10
    monkeypatch.setenv("NPC_FMU_DIR", str(fmu_dir))
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)

    result = namespace["result"]
    expected = simulate_loop(example1("random"), 200, step_reference(50))
    assert first_difference(result, expected, tol=1e-9) is None
    printed = capsys.readouterr().out.splitlines()
    assert printed == [
        f"starved samples: {expected['starved'].sum()}",
        f"oldest control packet applied: {expected['age'].max()} samples",
    ]
    assert (tmp_path / "example1_random.png").read_bytes().startswith(PNG_SIGNATURE)
    figure = namespace["figure"]
    y_axes, u_axes, age_axes = figure.axes
    assert [line.get_label() for line in y_axes.get_lines()] == ["r, reference", "y, plant output"]
    np.testing.assert_array_equal(y_axes.get_lines()[1].get_ydata(), result["y"])
    assert age_axes.get_ylabel() == "age [samples]"
    import matplotlib.pyplot as plt

    plt.close(figure)
