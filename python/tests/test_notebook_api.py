"""The package as a notebook uses it: finding the FMUs, the arguments and
their errors, warnings, configs changed one field at a time, plot()."""

import dataclasses
import re
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from fmpy import read_model_description

from npc_fmu import (
    ConstantReferenceWarning,
    PlantConfig,
    example1,
    example2,
    mismatched,
    plot,
    run_loop,
    simulate_loop,
    step_reference,
)
from npc_fmu import loop
from npc_fmu.compare import first_difference
from npc_fmu.descriptions import REPO, PacketWidths, array_length, committed_packet_widths

SHORT = 60


def test_run_loop_takes_the_fmus_from_npc_fmu_dir(fmu_dir, monkeypatch):
    monkeypatch.setenv("NPC_FMU_DIR", str(fmu_dir))
    config = example1("random")
    result = run_loop(config, steps=SHORT, reference=step_reference(10))
    assert first_difference(result, simulate_loop(config, SHORT, step_reference(10))) is None


def test_run_loop_says_where_it_looked(tmp_path, monkeypatch):
    config = example1("random")
    every_fmu = r"NpcGenerator\.fmu, NpcCompensator\.fmu, NetworkDelay\.fmu, ArxPlant\.fmu"
    with pytest.raises(FileNotFoundError, match=rf"{every_fmu} not found in {tmp_path} \(fmu_dir\)"):
        run_loop(config, SHORT, fmu_dir=tmp_path)
    monkeypatch.setenv("NPC_FMU_DIR", str(tmp_path / "from-env"))
    with pytest.raises(FileNotFoundError, match=r"not found in \S+/from-env \(\$NPC_FMU_DIR\)"):
        run_loop(config, SHORT)
    monkeypatch.delenv("NPC_FMU_DIR")
    assert loop.fmu_folder()[0] == REPO / "out" / "fmus"
    monkeypatch.setattr(loop, "DEFAULT_FMU_DIR", tmp_path / "default")
    with pytest.raises(FileNotFoundError, match=r"/default \(the default, as \$NPC_FMU_DIR is not set\)"):
        run_loop(config, SHORT)


def test_bad_arguments_are_named(fmu_dir):
    with pytest.raises(TypeError, match="config must be a LoopConfig, not NoneType"):
        run_loop(None, SHORT, fmu_dir=fmu_dir)
    for steps in (0, -3):
        with pytest.raises(ValueError, match=rf"run_loop: steps = {steps} is outside 1\.\.10000000"):
            run_loop(example1("random"), steps, fmu_dir=fmu_dir)
    with pytest.raises(TypeError, match="run_loop: steps is a number of samples, an integer, not 2.5"):
        run_loop(example1("random"), 2.5, fmu_dir=fmu_dir)
    with pytest.raises(TypeError, match="at is the sample of the step, an integer, not 50.5"):
        step_reference(50.5)


def constant_reference_warnings(fmu_dir, config, steps, reference):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run_loop(config, steps, reference, fmu_dir=fmu_dir)
    messages = [str(w.message) for w in caught if w.category is ConstantReferenceWarning]
    return result, messages


def test_warning_when_the_reference_never_changes_in_the_run(fmu_dir):
    config = example1("random")
    result, messages = constant_reference_warnings(fmu_dir, config, 200, 0.0)
    assert len(messages) == 1 and "r(t) = 0 at every sample 0..199 (0.0)" in messages[0], messages
    assert "so y and u stay 0" in messages[0]
    assert not np.any(result["y"]) and not np.any(result["u"])  # as the warning says

    result, messages = constant_reference_warnings(fmu_dir, config, 200, step_reference(200))
    assert len(messages) == 1 and "StepReference(at=200, value=1.0)" in messages[0], messages
    (seen,) = re.search(r"only the generator, receiving r\(t \+ 26\), sees a change, from sample (\d+)",
                        messages[0]).groups()
    assert int(seen) == np.flatnonzero(result["r_gen"])[0] and not np.any(result["r"])
    assert not np.any(result["y"])  # the all-zero run



def test_no_warning_when_something_moves_the_loop(fmu_dir):
    # a step inside the run; a plant released away from rest (Example 2); noise;
    # a constant r != 0 (or a step at 0), which the loop rises to from rest
    noisy = example1("random", plant_noise_std=0.01)
    for config, reference in ((example1("random"), step_reference(199)),
                              (example2("a"), 0.0), (noisy, 0.0), (example1("random"), 1.0),
                              (example1("random"), step_reference(0))):
        result, messages = constant_reference_warnings(fmu_dir, config, 200, reference)
        assert messages == [] and np.any(result["y"]), config


def test_step_reference():
    step = step_reference(at=50, value=2.5)
    assert [step(t) for t in (-1, 0, 49, 50, 51, 10_000)] == [0.0, 0.0, 0.0, 2.5, 2.5, 2.5]
    assert repr(step) == "StepReference(at=50, value=2.5)"


def test_unknown_cases_list_the_valid_ones():
    cases = "its cases: 'delay-free', 'constant', 'random'"
    with pytest.raises(ValueError, match=f"Example 1 has no case 'nonsense'; {cases}"):
        example1("nonsense")
    with pytest.raises(ValueError, match="Example 2 has no case 'd'; its cases: 'delay-free', 'a', 'b', 'c'"):
        example2("d")


def test_with_changes_the_named_fields_only():
    config = example1("random")
    changed = config.with_(forward_seed=3, plant_noise_std=0.01, compensator_fallback=2, Ts=0.5)
    expected = dataclasses.replace(
        config,
        forward=dataclasses.replace(config.forward, seed=3),
        plant=dataclasses.replace(config.plant, noise_std=0.01),
        compensator=dataclasses.replace(config.compensator, fallback=2),
        Ts=0.5,
    )
    assert changed == expected
    assert example1("random", forward_seed=3) == config.with_(forward_seed=3)
    designed = example2("b", feedback_delay=2)
    assert example2("b", feedback_delay=2, backward_seed=5) == designed.with_(backward_seed=5)
    whole = config.with_(backward=config.forward, backward_seed=9)
    assert whole.backward == dataclasses.replace(config.forward, seed=9)
    assert config.plant.with_(delay=2) == dataclasses.replace(config.plant, delay=2)


def test_with_names_unknown_fields():
    hint = r"\(did you mean plant_seed, forward_seed, backward_seed\?\)"
    with pytest.raises(TypeError, match=rf"LoopConfig has no field 'seed' {hint}; its fields: plant, .*backward_trace$"):
        example1("random").with_(seed=3)
    fields = "A, B, delay, y0, noise_std, seed"
    with pytest.raises(TypeError, match=f"PlantConfig has no field 'gain'; its fields: {fields}$"):
        example1("random").plant.with_(gain=2.0)
    with pytest.raises(TypeError, match="has no field 'forward_sed'"):
        example1("random", forward_sed=3)


def test_mismatched_scales_the_plant_only():
    config = example1("random")
    wrong = mismatched(config, 1.25)
    assert wrong.plant.A == (1.0, -1.088 * 1.25, 0.2369 * 1.25)
    assert wrong.plant.B == (0.009201 * 1.25, 0.005709 * 1.25)
    assert wrong.generator == config.generator and wrong.with_(plant=config.plant) == config


def test_plot_returns_a_figure_with_three_panels():
    import matplotlib.pyplot as plt

    config = example1("random", Ts=0.5)
    result = simulate_loop(config, 120, step_reference(30))
    figure = plot(result, title="random delays")
    try:
        y_ax, u_ax, age_ax = figure.axes
        assert figure._suptitle.get_text() == "random delays"
        lines = {ax: {line.get_label(): line for line in ax.get_lines()} for ax in figure.axes}
        np.testing.assert_array_equal(lines[y_ax]["y, plant output"].get_ydata(), result["y"])
        np.testing.assert_array_equal(lines[y_ax]["r, reference"].get_ydata(), result["r"])
        np.testing.assert_array_equal(lines[u_ax]["u, applied control"].get_ydata(), result["u"])
        starved = lines[age_ax][f"starved ({result['starved'].sum()})"]
        np.testing.assert_array_equal(starved.get_xdata(), np.flatnonzero(result["starved"]))
        ages = lines[age_ax]["control packet age"].get_ydata()
        served = result["age"] >= 0
        np.testing.assert_array_equal(ages[served], result["age"][served])
        assert np.isnan(ages[~served]).all()
        assert age_ax.get_xlabel() == "sample t (Ts = 0.5 s)"
        labels = (y_ax.get_ylabel(), u_ax.get_ylabel(), age_ax.get_ylabel())
        assert labels == ("plant output y", "applied control u", "age [samples]")
    finally:
        plt.close(figure)


def test_packet_widths_of_the_fmus_are_the_committed_ones(fmu_dir):
    names = [v.name for v in read_model_description(str(fmu_dir / "NpcCompensator.fmu")).modelVariables]
    widths = PacketWidths.of(names)
    assert widths == committed_packet_widths()
    assert widths.controls == array_length(names, "ctrl.u") and widths.measurements == array_length(names, "meas.y")


def test_array_length_needs_indices_without_gaps():
    assert array_length(["u[0]", "u[1]", "y", "uu[0]", "u[2]"], "u") == 3
    with pytest.raises(ValueError, match=r"u\[i\] is not numbered 0\.\.1: indices \[0, 2\]"):
        array_length(["u[0]", "u[2]"], "u")


def test_fmus_whose_packets_differ_are_refused():
    def instance(name, **arrays):
        names = [f"{array}[{i}]" for array, count in arrays.items() for i in range(count)]
        return SimpleNamespace(name=name, names=names)

    compensator = instance("comp", **{"ctrl.u": 5, "meas.y": 3})
    channel = instance("fwd", **{"in.x": 5, "out.x": 5})
    fitting = instance("gen", **{"ctrl.u": 5, "meas.y": 3})
    assert loop.packet_widths(fitting, compensator, channel) == PacketWidths(5, 3)
    narrow = instance("gen", **{"ctrl.u": 4, "meas.y": 3})
    with pytest.raises(ValueError, match=r"the FMUs do not fit together: gen has 4 ctrl.u\[i\], comp 5"):
        loop.packet_widths(narrow, compensator, channel)


def test_plant_config_pads_and_bounds_its_coefficients():
    parameters = PlantConfig(A=(1.0, -0.5), B=(2.0,)).fmi_parameters()
    assert parameters["A[1]"] == -0.5 and parameters["A[8]"] == 0.0 and parameters["B[0]"] == 2.0
    with pytest.raises(ValueError, match="A has 10 coefficients, at most 9 fit"):
        PlantConfig(A=(1.0,) * 10, B=(1.0,)).fmi_parameters()


def test_a_config_keeps_one_horizon_one_model_and_one_preview():
    from npc_fmu.config import mismatched

    changed = example1("random", generator_N=10)
    assert (changed.generator.N, changed.compensator.N, changed.generator.preview) == (10, 10, 11)
    own = example1("random", plant_A=(1.0, -0.9), plant_B=(0.1,))
    assert (own.generator.A, own.generator.B) == ((1.0, -0.9), (0.1,))
    kept = example1("random", plant_B=(0.02, 0.01), model="keep")
    assert kept.generator.B == (0.009201, 0.005709) and kept.plant.B == (0.02, 0.01)
    both = example1("random", generator_N=10, compensator_N=25)  # named both: deliberate
    assert (both.generator.N, both.compensator.N) == (10, 25)
    assert mismatched(example1("random")).generator == example1("random").generator
    with pytest.raises(TypeError, match="GeneratorConfig.N is an integer, not '25'"):
        example1("random").with_(generator_N="25")
    with pytest.raises(TypeError, match="Config.B is a sequence of real numbers, not .0.1."):
        example1("random", plant_B="0.1")
    with pytest.raises(ValueError, match=r"C\[0\] must not be 0"):
        example1("random", generator_C=(0.0, 1.0))
    with pytest.raises(ValueError, match="model='other'"):
        example1("random").with_(model="other")


def test_an_fmu_error_carries_the_fmus_message_and_the_instance(fmu_dir, capfd):
    from fmpy.fmi1 import FMICallException

    from npc_fmu.loop import FmuError

    with pytest.raises(FmuError) as caught:
        run_loop(example1("random", compensator_N=40), 20, step_reference(5), fmu_dir=fmu_dir)
    error = caught.value
    assert isinstance(error, FMICallException) and error.instance == "comp"
    assert str(error) == ("comp: fmi2ExitInitializationMode failed with status 3: "
                          "fmi2ExitInitializationMode: parameter N = 40 is outside its range "
                          "[0, 32]"), str(error)
    assert "outside its range" not in capfd.readouterr().out  # no longer only on stdout
