"""The paper's figures (npc_fmu.figures): every number and claim in a caption is
checked against the data the figure function returns, recomputed here by code
of its own (loops where figures.py uses numpy, the numpy reference loop for the
delay-free response, eigenvalues for the poles)."""

import math
import re
import subprocess
import sys

import numpy as np
import pytest

from npc_fmu.config import example1, example2
from npc_fmu.figures import draw, figure_data
from npc_fmu.reference import simulate_loop

NUMBERS = [2, 3, 4, 6, 7, 8, 9]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
NUMBER = r"(-?[\d.]+(?:e-?\d+)?)"
RANGE = r"(\d+(?:\.\.\d+)?)"


@pytest.fixture(scope="module")
def figures(fmu_dir):
    return {number: figure_data(number, fmu_dir) for number in NUMBERS}


def runs_with_paragraphs(figures):
    """(figure number, run, its caption paragraph) for every run of every figure."""
    for number, data in figures.items():
        paragraphs = data.caption.split("\n")
        assert len(paragraphs) == 1 + len(data.runs), number
        for run, paragraph in zip(data.runs, paragraphs[1:], strict=True):
            yield number, run, paragraph


def find(pattern, paragraph):
    match = re.search(pattern, paragraph)
    assert match, f"{pattern!r} not in {paragraph!r}"
    return match.groups()


def as_range(text):
    lo, _, hi = text.partition("..")
    return int(lo), int(hi or lo)


def close(printed, value):
    """A caption's number (3 significant digits, or 2 in powers of ten) is `value`."""
    return float(printed) == pytest.approx(value, rel=6e-3)


def newest_measurement_ages(result):
    ages, newest = [], -1
    for t, stamp in enumerate(result["bwd_stamp"]):
        newest = max(newest, int(stamp))
        if newest >= 0:
            ages.append(t - newest)
    return ages


def start_up(result):
    """Leading samples applying no packet or one computed before the generator's first measurement."""
    first_measured = next(t for t, stamp in enumerate(result["bwd_stamp"]) if stamp >= 0)
    count = 0
    for t, age in enumerate(result["age"]):
        if age >= 0 and t - age >= first_measured:
            break
        count += 1
    return count


def law_residual(run):
    """C u(t) - D (r(t+d) - y(t+d)) term by term, with u(τ < 0) = 0 and e(k < d) = 0."""
    generator, result = run.config.generator, run.result
    d = generator.delay
    error = lambda k: result["r"][k] - result["y"][k] if k >= d else 0.0  # noqa: E731
    control = lambda k: result["u"][k] if k >= 0 else 0.0  # noqa: E731
    return [
        sum(c * control(t - l) for l, c in enumerate(generator.C))
        - sum(dl * error(t + d - l) for l, dl in enumerate(generator.D))
        for t in range(len(result) - d)
    ]


def test_design_and_delays_in_the_captions(figures):
    for number, run, paragraph in runs_with_paragraphs(figures):
        generator, result = run.config.generator, run.result
        N, f, preview = map(int, find(r"NPC design N = (\d+), f = (\d+), preview (\d+)\.", paragraph))
        assert (N, f, preview) == (generator.N, generator.feedback_delay, generator.preview)
        served = ~result["starved"]
        (control,) = find(rf"Control packets applied {RANGE} samples? old", paragraph)
        assert as_range(control) == (result["age"][served].min(), result["age"][served].max())
        (measured,) = find(rf"measurements {RANGE} samples? old at the generator", paragraph)
        ages = newest_measurement_ages(result)
        assert as_range(measured) == (min(ages), max(ages)), number
        assert ("older than the f =" in paragraph) == (max(ages) > f), number
        starved = np.flatnonzero(result["starved"])
        if starved.size:
            count, ranges = find(r"(\d+) samples? starved \(([\d., ]+)\)", paragraph)
            listed = [k for part in ranges.split(", ") for k in range(as_range(part)[0], as_range(part)[1] + 1)]
            assert int(count) == starved.size and listed == list(starved), number
        else:
            assert "no starved sample" in paragraph, number


def test_constant_delays_are_the_ages_seen(figures):
    """The setting's delays are what the packets' ages show: a constant forward
    delay k is the age of every applied packet, a random one stays within its bound."""
    for number, run, _ in runs_with_paragraphs(figures):
        setting = figures[number].caption.split("\n")[0]
        forward, backward = run.config.forward, run.config.backward
        served = run.result["age"][~run.result["starved"]]
        if not forward.delay_max and not backward.delay_max:
            assert setting.endswith("no network delay.") and set(served) == {0}, number
            continue
        for name, channel in (("forward", forward), ("backward", backward)):
            (text,) = find(rf"{name} ((?:uniform )?\d+(?:\.\.\d+)?(?: constant)?)", setting)
            lo, hi = as_range(text.removeprefix("uniform ").removesuffix(" constant"))
            assert (lo, hi) == (channel.delay_min, channel.delay_max), (number, name)
        if forward.delay_min == forward.delay_max:
            assert set(served) == {forward.delay_min}, number
        assert served.max() <= forward.delay_max, number


def test_start_up_in_the_captions(figures):
    for number, run, paragraph in runs_with_paragraphs(figures):
        result, samples = run.result, start_up(run.result)
        if not samples:
            assert "Start-up" not in paragraph, number
            continue
        (last,) = find(r"Start-up \(shaded\), samples 0\.\.(\d+):", paragraph)
        assert int(last) == samples - 1, number
        assert ("so u = 0" in paragraph) == (not np.any(result["u"][:samples])), number
        if np.any(result["y"][:samples]):
            first, final = find(rf"meanwhile y goes from {NUMBER} to {NUMBER} unopposed", paragraph)
            assert close(first, result["y"][0]) and close(final, result["y"][samples - 1]), number
        else:
            assert "the plant is at rest meanwhile" in paragraph, number


def test_nominal_law_in_the_captions(figures):
    for number, run, paragraph in runs_with_paragraphs(figures):
        off = [t for t, value in enumerate(law_residual(run)) if abs(value) > 1e-9]
        if not off:
            assert "u obeys the nominal law (2) at every sample (to 1e-9)" in paragraph, number
        elif off[-1] == len(run.result) - 1 - run.config.generator.delay:
            assert "u never obeys the nominal law (2)" in paragraph, number
        else:
            (since,) = find(r"u obeys the nominal law \(2\) to 1e-9 from sample (\d+) on", paragraph)
            assert int(since) == off[-1] + 1, number


def test_after_the_start_up_the_gap_obeys_the_nominal_loop(figures):
    """'From sample s on the gap fades as the nominal loop's own transients do':
    with (2) holding, y - y_nominal solves (C A + D B) g(t + d) = 0 (errata 9)."""
    checked = []
    for number, run, paragraph in runs_with_paragraphs(figures):
        found = re.search(r"from sample (\d+) on the gap fades", paragraph)
        if not found:
            continue
        checked.append(number)
        plant, generator = run.config.plant, run.config.generator
        poly = np.polynomial.polynomial
        closed = poly.polyadd(poly.polymul(generator.C, plant.A), poly.polymul(generator.D, plant.B))
        gap = run.result["y"] - run.y_nominal
        d, since = plant.delay, int(found[1])
        residual = [sum(c * gap[t + d - k] for k, c in enumerate(closed))
                    for t in range(since + closed.size, len(gap) - d)]
        assert np.abs(residual).max() <= 1e-8 * np.abs(gap).max(), number
        assert np.abs(gap[since:]).max() > 1e-3, number  # there is a gap to fade
    assert checked == [7, 8, 9]  # cases a, b with f = 2, c


def test_deviation_from_the_delay_free_loop(figures):
    """Against the numpy reference of NPC without delays, which is the nominal
    controller (Figs. 2 and 6 check that the FMUs reduce to it as well)."""
    for number, run, paragraph in runs_with_paragraphs(figures):
        scenario = figures[number].scenario
        delay_free = example1("delay-free") if number < 5 else example2("delay-free")
        y_free = simulate_loop(delay_free, scenario.steps, scenario.reference)["y"]
        gap = np.abs(run.result["y"] - y_free)
        printed, at = find(rf"Largest \|y - y_nominal\| = {NUMBER} at sample (\d+)", paragraph)
        if gap.max() < 1e-12:  # round-off: where it peaks is noise
            assert float(printed) < 1e-12 and paragraph.count("y is the nominal loop's") == 1
        else:
            assert close(printed, gap.max()) and int(at) == gap.argmax(), (number, printed)


def test_stability_claims(figures):
    """The paper: Example 1 and cases a, c stable, case b unstable (with the
    paper's design f = 1); with f = 2 case b is stable."""
    for number, run, paragraph in runs_with_paragraphs(figures):
        y, r = run.result["y"], run.result["r"]
        if "Unstable" in paragraph:
            size, at = find(rf"Unstable: \|y\| reaches {NUMBER} at sample (\d+)", paragraph)
            assert close(size, abs(y[-1])) and int(at) == len(y) - 1
            assert abs(y[-1]) > 10 * abs(y[len(y) // 2]), number  # still growing
        else:
            assert abs(y[-1] - r[-1]) < 0.05 * np.abs(y).max(), number  # settled
    verdicts = {(n, run.config.generator.feedback_delay): "Unstable" in paragraph
                for n, run, paragraph in runs_with_paragraphs(figures)}
    assert verdicts == {(2, 0): False, (3, 25): False, (4, 25): False, (6, 0): False,
                        (7, 1): False, (8, 1): True, (8, 2): False, (9, 1): False}


def test_fig8_names_each_design(figures):
    labels = [(run.label, run.config.generator.feedback_delay) for run in figures[8].runs]
    for label, f in labels:
        assert f"f = {f}" in label
    assert [f for _, f in labels] == [1, 2]
    assert all(f"f = {f}" in figures[8].caption.split("\n")[i + 1] for i, (_, f) in enumerate(labels))


def test_fig6_settling_and_time_constant(figures):
    (run,) = figures[6].runs
    (paragraph,) = figures[6].caption.split("\n")[1:]
    modulus, tau, peak, since = find(
        rf"slowest poles have modulus {NUMBER} \(time constant (\d+) samples\): \|y\| stays "
        rf"within 5% of its peak {NUMBER} only from sample (\d+)\.", paragraph)
    plant, generator = run.config.plant, run.config.generator
    ca = np.polynomial.polynomial.polymul(generator.C, plant.A)
    db = np.polynomial.polynomial.polymul(generator.D, plant.B)
    characteristic = np.polynomial.polynomial.polyadd(ca, db)  # in z^-1, lowest power first
    companion = np.diag(np.ones(characteristic.size - 2), -1)
    companion[0] = -characteristic[1:] / characteristic[0]
    slowest = np.abs(np.linalg.eigvals(companion)).max()
    assert float(modulus) == pytest.approx(slowest, abs=5e-5)
    assert int(tau) == round(-1 / math.log(slowest))
    y = np.abs(run.result["y"])
    assert close(peak, y.max())
    assert int(since) == max(t for t in range(len(y)) if y[t] > 0.05 * y.max()) + 1
    assert int(since) < len(y) - 100, "the run ends before the loop has settled"


def test_figure_panels(figures):
    """Fig. 8's diverging run on a symmetric-log axis, the short start-ups of
    Figs. 7-9 drawn on a column of their own, and a caption on every figure."""
    for number, data in figures.items():
        figure = draw(data)
        titles = [ax.get_title() for ax in figure.axes]
        zooms = titles.count("the first 40 samples")
        assert zooms == (len(data.runs) if number in (7, 8, 9) else 0), number
        scales = {ax.get_yscale() for ax in figure.axes}
        assert ("symlog" in scales) == (number == 8), number
        texts = [text.get_text().replace("\n", " ") for text in figure.texts]
        assert any(text.startswith(f"Fig. {number}.") for text in texts), number
        labels = {ax.get_xlabel() for ax in figure.axes} - {""}  # the lowest panels'
        assert labels == {"sample t (Ts = 1 s)"}, number


def test_the_paper_has_no_fig5_simulation(fmu_dir):
    with pytest.raises(ValueError, match=r"no simulation Fig\. 5; figures: \[2, 3, 4, 6, 7, 8, 9\]"):
        figure_data(5, fmu_dir)


def test_reference_and_start_in_the_captions(figures):
    for number, data in figures.items():
        setting = data.caption.split("\n")[0]
        for run in data.runs:
            r, y = run.result["r"], run.result["y"]
            if number < 5:
                value, at = find(rf"step of r to {NUMBER} at sample (\d+);", setting)
                changes = np.flatnonzero(np.diff(r)) + 1
                assert list(changes) == [int(at)] and r[int(at)] == float(value), number
                assert "released" not in setting and y[0] == 0.0
            else:
                assert "; r = 0;" in setting and not np.any(r), number
                first, previous = find(rf"released from y\(0\) = {NUMBER}, y\(-1\) = {NUMBER};", setting)
                assert float(first) == y[0] and float(previous) == run.config.plant.y0[1], number


def test_command_line_writes_the_figures(figures, fmu_dir, tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "npc_fmu.figures", "--out", str(tmp_path), "--fmu-dir", str(fmu_dir)],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    for number in NUMBERS:
        png = (tmp_path / f"fig{number}.png").read_bytes()
        assert png.startswith(PNG_SIGNATURE) and len(png) > 10_000, f"fig{number}.png"
    captions = "\n\n".join(figures[number].caption for number in NUMBERS)
    assert done.stdout == captions + "\n"
    assert (tmp_path / "captions.txt").read_text() == captions + "\n"
