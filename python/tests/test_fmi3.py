"""The FMI 3.0 FMUs: the interface as the project declares it (fmu-npc/
fmi-abi/src/fmi3.rs) against the standard's own header, fmi3FunctionTypes.h
as fmpy (PyPI) ships it; the model descriptions against fmpy's FMI 3.0
schema and the FMI 2.0 ones; the FMUs through fmpy's FMI 3.0 API (FMU3Slave)
in the loop of eq. (27), against the FMI 2.0 FMUs and the numpy loop."""

import re
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from cases import CASES
from conftest import MODEL_NAMES
from npc_fmu.compare import first_difference
from npc_fmu.descriptions import REPO
from npc_fmu.loop import FmuError, open_fmu, run_loop
from npc_fmu.reference import simulate_loop

HEADER = Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h"
DECLARED = REPO / "fmu-npc" / "fmi-abi" / "src" / "fmi3.rs"
CALLBACKS = {"fmi3LogMessageCallback", "fmi3IntermediateUpdateCallback", "fmi3ClockUpdateCallback",
             "fmi3LockPreemptionCallback", "fmi3UnlockPreemptionCallback"}


def c_type(parameter: str) -> str:
    """A C parameter as the Rust type of the same ABI: `const T x[]` and
    `const T* x` are `*const T`, `T x[]` and `T* x` `*mut T`, size_t usize,
    a callback an Option of its pointer type."""
    parameter = " ".join(parameter.split())
    array = parameter.endswith("[]")
    words = parameter.removesuffix("[]").replace("*", " * ").split()
    const = words[0] == "const"
    words = [w for w in words if w != "const"]
    pointers = words.count("*") + array
    base = {"size_t": "usize", "char": "c_char"}.get(words[0], words[0])
    if base in CALLBACKS:
        base = f"Option<{base}>"
    for _ in range(pointers):
        base = f"{'*const' if const else '*mut'} {base}"
    return base


def header_functions() -> dict[str, tuple[str, list[str]]]:
    """name -> (return type, parameter types) of every fmi3XxxTYPE."""
    text = re.sub(r"/\*.*?\*/", "", HEADER.read_text(), flags=re.S)
    found = {}
    for ret, name, params in re.findall(r"typedef\s+([\w\s\*]+?)\s*(fmi3\w+)TYPE\s*\(([^)]*)\)", text):
        params = [] if params.strip() in ("", "void") else [c_type(p) for p in params.split(",")]
        found[name] = (c_type(ret + " x") if ret != "void" else "()", params)
    return found


def declared_functions() -> dict[str, tuple[str, list[str]]]:
    text = DECLARED.read_text()
    found = {}
    for name, params, ret in re.findall(r"(fmi3\w+) => fmi3\w+TYPE: fn\(([^)]*(?:\)[^;]*?)?)\)(?: -> ([^;]+))?;",
                                        text):
        params = [p.strip() for p in re.split(r",(?![^<]*>)", params) if p.strip()]
        found[name] = ((ret or "()").strip(), params)
    return found


def test_the_declared_functions_are_the_headers():
    header, declared = header_functions(), declared_functions()
    assert len(header) == 75, sorted(header)
    assert sorted(declared) == sorted(header)
    different = {name: (declared[name], header[name]) for name in header if declared[name] != header[name]}
    assert not different, different


def test_the_type_reading_tells_const_from_mutable_pointers():
    assert c_type("const fmi3ValueReference valueReferences[]") == "*const fmi3ValueReference"
    assert c_type("fmi3Float64 values[]") == "*mut fmi3Float64"
    assert c_type("fmi3Boolean* earlyReturn") == "*mut fmi3Boolean"
    assert c_type("const fmi3String categories[]") == "*const fmi3String"
    assert c_type("fmi3LogMessageCallback logMessage") == "Option<fmi3LogMessageCallback>"


DESCRIPTIONS = REPO / "modelDescription"
FMI3_DESCRIPTIONS = sorted((DESCRIPTIONS / "fmi3").rglob("*.xml"))


def test_each_fmi3_description_is_valid_fmi3():
    from fmpy import read_model_description
    from fmpy.validation import validate_model_description

    assert len(FMI3_DESCRIPTIONS) == 2 * len(list(DESCRIPTIONS.glob("*.xml")))
    for path in FMI3_DESCRIPTIONS:
        description = read_model_description(str(path), validate=True)
        assert description.fmiVersion == "3.0"
        assert validate_model_description(description, validate_variable_names=True) == [], path


def test_each_fmi3_variable_is_its_fmi2_scalars():
    """An FMI 3.0 array is the FMI 2.0 elements name[0..n-1] at consecutive
    value references, with the same causality, variability, range, unit (its
    declared type's) and start values; every FMI 2.0 variable is covered
    once; `time` is extra."""
    from fmpy import read_model_description

    for path in FMI3_DESCRIPTIONS:
        fmi2_path = DESCRIPTIONS / path.relative_to(DESCRIPTIONS / "fmi3")
        fmi2 = {v.valueReference: v for v in read_model_description(str(fmi2_path)).modelVariables}
        covered = []
        for v in read_model_description(str(path)).modelVariables:
            if v.causality == "independent":
                assert (v.name, v.valueReference) == ("time", len(fmi2)), path
                continue
            size = int(v.dimensions[0].start) if v.dimensions else None
            references = range(v.valueReference, v.valueReference + (size or 1))
            starts = str(v.start).split() if size and v.start is not None else [v.start]
            for i, vr in enumerate(references):
                element = fmi2[vr]
                assert element.name == (f"{v.name}[{i}]" if size else v.name), (path, element.name)
                for attribute in ("causality", "variability", "min", "max"):
                    assert getattr(element, attribute) == getattr(v, attribute), (path, v.name, attribute)
                # An FMI 3.0 unit is its declared type's.
                unit = v.declaredType.unit if v.declaredType is not None else v.unit
                assert element.unit == unit, (path, v.name)
                if v.start is not None:
                    assert str(element.start) == str(starts[i]), (path, element.name)
                covered.append(vr)
        assert sorted(covered) == sorted(fmi2), path


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_fmpy_validates_and_simulates_each_fmi3_fmu(fmu3_dir, name):
    path = str(fmu3_dir / f"{name}.fmu")
    assert validate_fmu(path) == []
    description = read_model_description(path)
    assert description.fmiVersion == "3.0"
    result = simulate_fmu(path)
    assert len(result) > 10 and result["time"][-1] == pytest.approx(float(description.defaultExperiment.stopTime))
    assert all(np.all(np.isfinite(result[n])) for n in result.dtype.names)


@pytest.mark.parametrize("case", CASES)
def test_the_fmi3_loop_is_the_fmi2_loop_and_the_numpy_loop(fmu_dir, fmu3_dir, case):
    """Example 1 (random and constant delays), Example 2 a-c, model mismatch,
    noise, drops and every fallback, through FMU3Slave: the FMI 2.0 FMUs'
    run to 1e-12 and the numpy loop as the FMI 2.0 test has it (1e-9)."""
    config, steps, reference = CASES[case]
    fmi3 = run_loop(config, steps, reference, fmu_dir=fmu3_dir)
    fmi2 = run_loop(config, steps, reference, fmu_dir=fmu_dir)
    assert first_difference(fmi3, fmi2, tol=1e-12) is None
    assert first_difference(fmi3, simulate_loop(config, steps, reference), tol=1e-9) is None


def test_an_fmi3_error_carries_the_fmus_message_and_the_instance(fmu3_dir):
    with pytest.raises(FmuError) as raised:
        with open_fmu(fmu3_dir / "NpcGenerator.fmu", "gen", 1.0, {"N": 40}):
            pass
    text = str(raised.value)
    assert text.startswith("gen: fmi3ExitInitializationMode failed"), text
    assert "parameter N = 40 is outside its range [0, 32]" in text, text


def test_a_serialized_fmi3_state_resumes_the_run(fmu3_dir, tmp_path):
    """NetworkDelay (random delays, drops): save the state at sample 20,
    serialize it, run on; restore it into a fresh state handle and run the
    same inputs again: the outputs repeat, the random stream included."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    path = fmu3_dir / "NetworkDelay.fmu"
    description = read_model_description(str(path))
    variables = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU3Slave(guid=description.instantiationToken, unzipDirectory=extract(str(path), unzipdir=str(tmp_path)),
                      modelIdentifier="NetworkDelay", instanceName="channel")
    slave.instantiate()
    slave.enterInitializationMode(startTime=0.0)
    slave.setInt32([variables["delayMax"]], [6])
    slave.setFloat64([variables["dropProbability"]], [0.2])
    slave.exitInitializationMode()

    def run(first, count):
        seen = []
        for t in range(first, first + count):
            slave.setInt32([variables["in.stamp"]], [t])
            slave.setFloat64([variables["in.x"]], [float(t)] * 33)
            seen.append((slave.getInt32([variables["out.stamp"]])[0],
                         tuple(slave.getFloat64([variables["out.x"]], 33))))
            slave.doStep(float(t), 1.0)
        return seen

    run(0, 20)
    saved = slave.serializeFMUState(slave.getFMUState())
    later = run(20, 15)
    slave.setFMUState(slave.deserializeFMUState(saved))
    assert run(20, 15) == later
    assert len({stamp for stamp, _ in later}) > 3, "the channel delivered packets"
    slave.terminate()
    slave.freeInstance()
