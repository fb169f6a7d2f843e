//! FMUs from foreign exporters, made during the run: pythonfmu (a Python
//! class) and fmucontainer (a container of two of our FMUs).
//!
//! The tools come from the Python virtual environment `$NPC_PYTHON_VENV`,
//! by default `<repo>/python/.venv` (which scripts/test-all.sh creates); a
//! tool missing there is looked up on PATH, and a tool found nowhere fails
//! the test with a message saying where it was looked for.

use crate::common::{Param, fmus, initialized, ok, open, vr};
use harness::fmu::{Dependencies, Fmi2Error, Fmu, Instance, LogStatus};
use std::path::{Path, PathBuf};
use std::process::Command;

const VENV_VARIABLE: &str = "NPC_PYTHON_VENV";

fn venv() -> PathBuf {
    std::env::var_os(VENV_VARIABLE)
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../python/.venv"))
}

/// `<venv>/bin/<name>`, else `name` on PATH (saying so), else a failure
/// that says where it looked.
fn tool(name: &str) -> PathBuf {
    let in_venv = venv().join("bin").join(name);
    if in_venv.is_file() {
        return in_venv;
    }
    let on_path = std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .map(|dir| dir.join(name))
        .find(|p| p.is_file());
    if let Some(found) = &on_path {
        eprintln!(
            "note: {name} is not in {}; using {} from PATH",
            in_venv.display(),
            found.display()
        );
    }
    on_path.unwrap_or_else(|| {
        panic!(
            "{name} is neither in {} nor on PATH: run scripts/test-all.sh (it creates \
             python/.venv) or set {VENV_VARIABLE} to a virtual environment with pythonfmu \
             and fmu-manipulation-toolbox",
            in_venv.display()
        )
    })
}

/// Runs `command`, failing the test with its output if it fails.
fn run(command: &mut Command) -> String {
    let output = command
        .output()
        .unwrap_or_else(|e| panic!("cannot run {command:?}: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success(), "{command:?} failed:\n{text}");
    text
}

/// What an embedded Python needs: its home, its library and the venv's
/// site-packages, as the venv's interpreter reports them.
struct Python {
    home: String,
    library: PathBuf,
    site_packages: String,
}

fn python() -> Python {
    let report = run(Command::new(tool("python3")).args([
        "-c",
        "import sys, sysconfig\n\
         print(sys.base_prefix)\n\
         print(sysconfig.get_config_var('LIBDIR'))\n\
         print(sysconfig.get_config_var('LDLIBRARY'))\n\
         print(sysconfig.get_paths()['purelib'])",
    ]));
    let lines: Vec<&str> = report.lines().collect();
    let [home, libdir, ldlibrary, site_packages] = lines[..] else {
        panic!("unexpected report from python: {report}");
    };
    let library = Path::new(libdir).join(ldlibrary);
    assert!(
        library.is_file(),
        "{} does not exist: pythonfmu FMUs need a Python built with --enable-shared",
        library.display()
    );
    Python {
        home: home.into(),
        library,
        site_packages: site_packages.into(),
    }
}

/// The Python model: `y(t+1) = a y(t) + b u(t)`, with a step counter,
/// a warning logged for large inputs, and a failing step for NaN. Its
/// messages contain no '%': pythonfmu passes them to the logger as the
/// printf format.
const PYTHON_PLANT: &str = r#"
import math
from pythonfmu import Fmi2Causality, Fmi2Variability, Fmi2Slave, Integer, Real
from pythonfmu.enums import Fmi2Status


class PyPlant(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.a = 0.5
        self.b = 1.0
        self.u = 0.0
        self.y = 0.0
        self.steps = 0
        for name in ("a", "b"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Integer("steps", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if math.isnan(self.u):
            self.log("input u is NaN at t=" + str(current_time), Fmi2Status.error)
            return False
        if abs(self.u) > 100.0:
            self.log("input u=" + str(self.u) + " is large", Fmi2Status.warning)
        self.y = self.a * self.y + self.b * self.u
        self.steps += 1
        return True
"#;

/// The environment variable that makes a run of this test binary the child
/// that imports the pythonfmu FMU (its value: the .fmu).
const CHILD: &str = "HARNESS_TEST_PYTHONFMU_CHILD";

/// pythonfmu's binary runs an embedded Python, which reads PYTHONHOME and
/// PYTHONPATH when it starts. Setting them in this multi-threaded test
/// process would race with other threads, so the test builds the FMU and
/// runs itself again with them set, as a child that does the import.
#[test]
fn a_pythonfmu_fmu_runs_through_the_import_layer() {
    if let Some(fmu) = std::env::var_os(CHILD) {
        return import_the_python_plant(Path::new(&fmu));
    }
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("PyPlant.py");
    std::fs::write(&script, PYTHON_PLANT).unwrap();
    let fmu = dir.path().join("PyPlant.fmu");
    run(Command::new(tool("pythonfmu"))
        .arg("build")
        .arg("-f")
        .arg(&script)
        .arg("-d")
        .arg(&fmu)
        .args(["--handle-state", "--serialize-state", "--no-external-tool"]));
    let py = python();
    let test = "foreign::a_pythonfmu_fmu_runs_through_the_import_layer";
    let output = run(Command::new(std::env::current_exe().unwrap())
        .args(["--exact", test, "--nocapture", "--test-threads=1"])
        .env(CHILD, &fmu)
        .env("HARNESS_TEST_LIBPYTHON", &py.library)
        .env("PYTHONHOME", &py.home)
        .env("PYTHONPATH", &py.site_packages));
    assert!(
        output.contains("1 passed"),
        "the child ran the test:\n{output}"
    );
}

/// y(k) = Σ_{j<k} a^(k-1-j) b u(j): the recursion's solution as a sum.
fn convolution(a: f64, b: f64, u: &[f64], k: usize) -> f64 {
    (0..k).map(|j| a.powi((k - 1 - j) as i32) * b * u[j]).sum()
}

fn py_run(plant: &mut Instance, inputs: &[f64], from: usize) -> Vec<(f64, i32)> {
    let md = plant.description().clone();
    let (u, y, steps) = (vr(&md, "u"), vr(&md, "y"), vr(&md, "steps"));
    let h = 0.1;
    inputs
        .iter()
        .enumerate()
        .map(|(i, &input)| {
            let (mut real, mut int) = ([0.0], [0]);
            ok(plant.get_real(&[y], &mut real));
            ok(plant.get_integer(&[steps], &mut int));
            ok(plant.set_real(&[u], &[input]));
            ok(plant.do_step((from + i) as f64 * h, h));
            (real[0], int[0])
        })
        .collect()
}

/// The child's part: preload libpython, open the FMU, check it.
fn import_the_python_plant(path: &Path) {
    let library = std::env::var_os("HARNESS_TEST_LIBPYTHON").expect("set by the parent");
    harness::fmu::preload_global(Path::new(&library)).unwrap_or_else(|e| panic!("{e}"));
    let fmu = Fmu::open(path).unwrap_or_else(|e| panic!("{e}"));
    let md = fmu.description();
    assert_eq!(md.generation_tool.as_deref(), Some("PythonFMU 0.7.0"));
    assert!(md.co_simulation.can_get_and_set_fmu_state);
    let y = md.variable("y").unwrap();
    let y_index = md.variables.iter().position(|v| v.name == "y").unwrap() + 1;
    let listed = md.outputs.iter().find(|o| o.index == y_index).unwrap();
    assert_eq!(
        listed.dependencies,
        Dependencies::All,
        "pythonfmu declares none"
    );
    assert_eq!(y.causality, harness::fmu::Causality::Output);

    let (a, b) = (0.8, 0.5);
    let mut plant = initialized(&fmu, "py", &[("a", Param::Real(a)), ("b", Param::Real(b))]);
    let inputs: Vec<f64> = (0..12).map(|t| f64::from((t * 7) % 5) - 1.5).collect();
    let first = py_run(&mut plant, &inputs[..6], 0);
    let saved = ok(plant.get_state());
    let bytes = ok(plant.serialize_state(&saved));
    let rest = py_run(&mut plant, &inputs[6..], 6);
    for (k, &(y, steps)) in first.iter().chain(&rest).enumerate() {
        let expected = convolution(a, b, &inputs, k);
        assert!(
            (y - expected).abs() < 1e-12,
            "sample {k}: {y} vs {expected}"
        );
        assert_eq!(steps, k as i32);
    }
    ok(plant.set_state(&saved));
    assert_eq!(
        py_run(&mut plant, &inputs[6..], 6),
        rest,
        "after fmi2SetFMUstate"
    );
    let mut other = initialized(&fmu, "py2", &[("a", Param::Real(a)), ("b", Param::Real(b))]);
    let restored = ok(other.deserialize_state(&bytes));
    ok(other.set_state(&restored));
    assert_eq!(
        py_run(&mut other, &inputs[6..], 6),
        rest,
        "after deserializing"
    );

    // The Python model's own messages come through the logger; pythonfmu
    // forwards them only to an instance made with loggingOn, errors too.
    let mut plant = ok(fmu.instantiate("py-logged", true));
    ok(plant.setup_experiment(0.0, None));
    ok(plant.enter_initialization_mode());
    ok(plant.exit_initialization_mode());
    let u = vr(md, "u");
    ok(plant.set_real(&[u], &[250.0]));
    ok(plant.do_step(1.2, 0.1));
    let warning = plant.take_log();
    assert!(
        warning
            .iter()
            .any(|r| r.status == LogStatus::Warning && r.message.contains("u=250.0 is large")),
        "{warning:?}"
    );
    ok(plant.set_real(&[u], &[f64::NAN]));
    // A do_step that returns False is fmi2Discard in pythonfmu.
    let e = plant.do_step(1.3, 0.1).unwrap_err();
    assert_eq!(e.status(), Fmi2Error::Discard);
    assert_eq!(e.messages[0].status, LogStatus::Error);
    assert!(e.to_string().contains("input u is NaN at t=1.3"), "{e}");
}

/// A container of an ArxPlant and an NpcCompensator wired in a loop
/// (plant.y -> comp.y, comp.u -> plant.u), with the control packet's stamp
/// and first three values as container inputs.
const CONTAINER: &str = "rule;from_fmu;from_port;to_fmu;to_port
FMU;ArxPlant.fmu;;;
FMU;NpcCompensator.fmu;;;
LINK;ArxPlant.fmu;y;NpcCompensator.fmu;y
LINK;NpcCompensator.fmu;u;ArxPlant.fmu;u
INPUT;;stamp;NpcCompensator.fmu;ctrl.stamp
INPUT;;u0;NpcCompensator.fmu;ctrl.u[0]
INPUT;;u1;NpcCompensator.fmu;ctrl.u[1]
INPUT;;u2;NpcCompensator.fmu;ctrl.u[2]
OUTPUT;ArxPlant.fmu;y;;y
OUTPUT;NpcCompensator.fmu;u;;u
OUTPUT;NpcCompensator.fmu;age;;age
OUTPUT;NpcCompensator.fmu;meas.y[1];;y1
START;ArxPlant.fmu;B[0];0.5;
START;ArxPlant.fmu;A[1];-0.9;
START;NpcCompensator.fmu;N;2;
";

/// The parameters the container's START rules give.
const PLANT_START: [(&str, Param); 2] = [("B[0]", Param::Real(0.5)), ("A[1]", Param::Real(-0.9))];
const COMPENSATOR_START: [(&str, Param); 1] = [("N", Param::Integer(2))];

/// The control packet the container receives at sample t.
fn container_packet(t: usize) -> (i32, [f64; 3]) {
    match t {
        0..=1 => (-1, [0.0; 3]),
        2..=5 => (2, [1.0, 2.0, 3.0]),
        _ => (6, [-1.0, 0.5, 4.0]),
    }
}

/// One sample's observation: y, u, meas.y[1], age.
type Row = (f64, f64, f64, i32);

const SAMPLES: usize = 14;

/// Builds the container with fmucontainer (`-sequential` or not) from this
/// run's FMUs, in `dir`.
fn build_container(dir: &Path, sequential: bool) -> PathBuf {
    let name = if sequential { "sequential" } else { "parallel" };
    for part in ["ArxPlant.fmu", "NpcCompensator.fmu"] {
        std::fs::copy(fmus().join(part), dir.join(part)).unwrap();
    }
    std::fs::write(dir.join(format!("{name}.csv")), CONTAINER).unwrap();
    let mut command = Command::new(tool("fmucontainer"));
    command
        .arg("-container")
        .arg(format!("{name}.csv:1.0"))
        .arg("-fmu-directory")
        .arg(dir)
        .args(["-no-auto-input", "-no-auto-output"]);
    if sequential {
        command.arg("-sequential");
    }
    run(&mut command);
    dir.join(format!("{name}.fmu"))
}

fn run_container(path: &Path) -> Vec<Row> {
    let fmu = Fmu::open(path).unwrap_or_else(|e| panic!("{e}"));
    let md = fmu.description().clone();
    assert!(
        md.generation_tool
            .as_deref()
            .unwrap_or("")
            .starts_with("FMUContainer")
    );
    assert_eq!(
        md.variable("time").map(|v| v.causality),
        Some(harness::fmu::Causality::Independent)
    );
    assert!(
        md.outputs
            .iter()
            .all(|o| o.dependencies == Dependencies::All)
    );
    let mut container = initialized(&fmu, "container", &[]);
    let refused = container.get_state().unwrap_err();
    assert!(
        refused
            .to_string()
            .contains("canGetAndSetFMUstate=\"false\""),
        "{refused}"
    );
    let inputs = [vr(&md, "u0"), vr(&md, "u1"), vr(&md, "u2")];
    let (stamp, y, u, y1, age) = (
        vr(&md, "stamp"),
        vr(&md, "y"),
        vr(&md, "u"),
        vr(&md, "y1"),
        vr(&md, "age"),
    );
    let rows = (0..SAMPLES)
        .map(|t| {
            let (s, values) = container_packet(t);
            ok(container.set_integer(&[stamp], &[s]));
            ok(container.set_real(&inputs, &values));
            let (mut real, mut int) = ([0.0; 3], [0]);
            ok(container.get_real(&[y, u, y1], &mut real));
            ok(container.get_integer(&[age], &mut int));
            ok(container.do_step(t as f64, 1.0));
            (real[0], real[1], real[2], int[0])
        })
        .collect();
    ok(container.terminate());
    rows
}

/// The container's schedule, run on the two FMUs separately: links are
/// copied through buffers when a step begins (from the outputs read after
/// the previous one, or after initialization, plant first). In parallel mode
/// both FMUs step on the buffers of the previous step; in sequential mode
/// the compensator gets the plant output of the step just made.
fn run_parts(sequential: bool) -> Vec<Row> {
    let plant_fmu = open("ArxPlant");
    let comp_fmu = open("NpcCompensator");
    let mut plant = initialized(&plant_fmu, "plant", &PLANT_START);
    let mut comp = initialized(&comp_fmu, "comp", &COMPENSATOR_START);
    let (pmd, cmd) = (plant_fmu.description(), comp_fmu.description());
    let (plant_u, plant_y) = (vr(pmd, "u"), vr(pmd, "y"));
    let (comp_y, comp_u, comp_y1, comp_age, comp_stamp) = (
        vr(cmd, "y"),
        vr(cmd, "u"),
        vr(cmd, "meas.y[1]"),
        vr(cmd, "age"),
        vr(cmd, "ctrl.stamp"),
    );
    let comp_inputs = [
        vr(cmd, "ctrl.u[0]"),
        vr(cmd, "ctrl.u[1]"),
        vr(cmd, "ctrl.u[2]"),
    ];
    let read = |instance: &mut Instance, r: u32| {
        let mut v = [0.0];
        ok(instance.get_real(&[r], &mut v));
        v[0]
    };
    let mut y_link = read(&mut plant, plant_y);
    ok(comp.set_real(&[comp_y], &[y_link]));
    let mut u_link = read(&mut comp, comp_u);
    (0..SAMPLES)
        .map(|t| {
            let (s, values) = container_packet(t);
            ok(comp.set_integer(&[comp_stamp], &[s]));
            ok(comp.set_real(&comp_inputs, &values));
            let mut age = [0];
            ok(comp.get_integer(&[comp_age], &mut age));
            let row = (
                read(&mut plant, plant_y),
                read(&mut comp, comp_u),
                read(&mut comp, comp_y1),
                age[0],
            );
            let time = t as f64;
            ok(plant.set_real(&[plant_u], &[u_link]));
            if sequential {
                ok(plant.do_step(time, 1.0));
                y_link = read(&mut plant, plant_y);
                ok(comp.set_real(&[comp_y], &[y_link]));
                ok(comp.do_step(time, 1.0));
            } else {
                ok(comp.set_real(&[comp_y], &[y_link]));
                ok(plant.do_step(time, 1.0));
                ok(comp.do_step(time, 1.0));
                y_link = read(&mut plant, plant_y);
            }
            u_link = read(&mut comp, comp_u);
            row
        })
        .collect()
}

#[test]
fn an_fmucontainer_fmu_runs_like_its_parts_run_separately() {
    let runs: Vec<Vec<Row>> = [false, true]
        .into_iter()
        .map(|sequential| {
            let dir = tempfile::tempdir().unwrap();
            let whole = run_container(&build_container(dir.path(), sequential));
            assert_eq!(whole, run_parts(sequential), "sequential = {sequential}");
            whole
        })
        .collect();
    // The loop is closed (the plant follows the packets' controls), and the
    // two schedules differ, so each reproduction is tested.
    assert!(runs[0].iter().any(|r| r.0 != 0.0 && r.2 != 0.0));
    assert_ne!(runs[0], runs[1]);
}

/// A component that fails its step at `fail_at`: `mode` 0 returns False
/// (pythonfmu answers fmi2Discard), 1 raises (pythonfmu answers fmi2Fatal),
/// 2 aborts the process, as a failed allocation does.
const FAULTY: &str = r#"
import os

from pythonfmu import Fmi2Causality, Fmi2Variability, Fmi2Slave, Integer, Real
from pythonfmu.enums import Fmi2Status


class Faulty(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.fail_at = 20.0
        self.mode = 0
        self.register_variable(Real("fail_at", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Integer("mode", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= self.fail_at:
            if self.mode == 2:
                os.abort()
            if self.mode == 1:
                raise RuntimeError("deliberate failure in do_step")
            self.log("deliberately cannot complete the step", Fmi2Status.error)
            return False
        self.y = 2.0 * self.u
        return True
"#;

/// A folder holding Faulty.fmu, built from [`FAULTY`] with pythonfmu.
fn faulty_fmu() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("Faulty.py");
    std::fs::write(&script, FAULTY).unwrap();
    run(Command::new(tool("pythonfmu"))
        .args(["build", "-f"])
        .arg(&script)
        .arg("-d")
        .arg(dir.path())
        .arg("--no-external-tool"));
    dir
}

fn faulty_system(dir: &Path, mode: i32) -> PathBuf {
    std::fs::copy(fmus().join("ArxPlant.fmu"), dir.join("ArxPlant.fmu")).unwrap();
    let system = dir.join(format!("faulty{mode}.ssd"));
    std::fs::write(
        &system,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="faulty"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="faulty">
    <ssd:Elements>
      <ssd:Component name="plant" source="ArxPlant.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="A[1]"><ssv:Real value="-0.5"/></ssv:Parameter>
            <ssv:Parameter name="y0[0]"><ssv:Real value="1"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="faulty" source="Faulty.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="f"><ssv:Parameters>
            <ssv:Parameter name="mode"><ssv:Integer value="{mode}"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="plant" startConnector="y" endElement="faulty" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="50"/>
</ssd:SystemStructureDescription>
"#
        ),
    )
    .unwrap();
    system
}

/// An FMU returning fmi2Discard or fmi2Fatal mid-run: the harness stops
/// with the instance, the function and the FMU's message, frees what it may
/// (nothing more is called on a fatal instance), keeps the samples recorded
/// before the fault, and exits normally with an error status.
#[test]
fn the_harness_stops_cleanly_when_an_fmu_discards_or_fails_fatally() {
    let dir = faulty_fmu();
    let py = python();
    for (mode, status) in [(0, "fmi2Discard"), (1, "fmi2Fatal")] {
        let system = faulty_system(dir.path(), mode);
        let out = dir.path().join(format!("run{mode}.csv"));
        let output = Command::new(env!("CARGO_BIN_EXE_harness"))
            .arg("run")
            .arg(&system)
            .arg("--out")
            .arg(&out)
            .arg("--preload")
            .arg(&py.library)
            .arg("--fmu-logging")
            .env("PYTHONHOME", &py.home)
            .env("PYTHONPATH", &py.site_packages)
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
        assert_eq!(
            output.status.code(),
            Some(1),
            "an error exit, not a crash:\n{text}"
        );
        assert!(
            text.contains("at time 20 (sample 20)")
                && text.contains("instance 'faulty'")
                && text.contains(&format!("fmi2DoStep returned {status}")),
            "mode {mode}:\n{text}"
        );
        if mode == 0 {
            assert!(
                text.contains("deliberately cannot complete the step"),
                "{text}"
            );
        } else {
            assert!(text.contains("instance 'faulty' is left unfreed"), "{text}");
        }
        assert!(!out.exists());
        let kept =
            std::fs::read_to_string(dir.path().join(format!("run{mode}.incomplete.csv"))).unwrap();
        assert_eq!(
            kept.lines().count(),
            1 + 21,
            "the header and samples 0..20:\n{kept}"
        );
        let header = kept.lines().next().unwrap();
        assert_eq!(header, "time,plant.y,faulty.y");
    }
}

/// abort() inside an FMU (what a failed allocation does, in Rust or C):
/// the aborting thread is held while the unpacked FMUs and the hidden
/// result file are removed, then the process ends by SIGABRT.
#[test]
fn an_abort_inside_an_fmu_leaves_no_unpacked_folder_or_hidden_result() {
    use std::os::unix::process::ExitStatusExt;
    let dir = faulty_fmu();
    let py = python();
    let system = faulty_system(dir.path(), 2);
    let (tmp, results) = (dir.path().join("tmp"), dir.path().join("results"));
    std::fs::create_dir(&tmp).unwrap();
    std::fs::create_dir(&results).unwrap();
    // No core file: the test writes only in its own folder.
    let output = Command::new("sh")
        .arg("-c")
        .arg("ulimit -c 0 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_harness"))
        .arg("run")
        .arg(&system)
        .arg("--out")
        .arg(results.join("run.csv"))
        .arg("--preload")
        .arg(&py.library)
        .current_dir(dir.path())
        .env("TMPDIR", &tmp)
        .env("PYTHONHOME", &py.home)
        .env("PYTHONPATH", &py.site_packages)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.signal(),
        Some(6),
        "{:?}: {stderr}",
        output.status
    );
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().collect();
    assert!(left.is_empty(), "left in the temporary folder: {left:?}");
    let written: Vec<_> = std::fs::read_dir(&results).unwrap().collect();
    assert!(written.is_empty(), "left beside the result: {written:?}");
}

/// The child's part of the test below.
const FATAL_CHILD: &str = "HARNESS_TEST_FATAL_CHILD";

/// After fmi2Fatal the import layer calls nothing more on the instance, not
/// even fmi2FreeInstance (pythonfmu frees the model's Python objects on the
/// fatal error and again when freed, a double free that crashes later).
#[test]
fn a_fatal_instance_is_abandoned_by_the_import_layer() {
    if let Some(fmu) = std::env::var_os(FATAL_CHILD) {
        let library = std::env::var("HARNESS_TEST_LIBPYTHON").unwrap();
        harness::fmu::preload_global(Path::new(&library)).unwrap();
        let fmu = Fmu::open(Path::new(&fmu)).unwrap();
        let mut faulty = initialized(&fmu, "faulty", &[("mode", Param::Integer(1))]);
        for n in 0..20 {
            ok(faulty.do_step(f64::from(n), 1.0));
        }
        let fatal = faulty.do_step(20.0, 1.0).unwrap_err();
        assert_eq!(fatal.status(), Fmi2Error::Fatal, "{fatal}");
        for refused in [faulty.terminate().unwrap_err(), faulty.reset().unwrap_err()] {
            assert!(
                matches!(refused.failure, harness::fmu::Failure::Refused(_))
                    && refused.to_string().contains("allows no call"),
                "{refused}"
            );
        }
        // Dropping it calls no fmi2FreeInstance; the process then ends normally.
        drop(faulty);
        return;
    }
    let dir = faulty_fmu();
    let py = python();
    let test = "foreign::a_fatal_instance_is_abandoned_by_the_import_layer";
    let output = run(Command::new(std::env::current_exe().unwrap())
        .args(["--exact", test, "--nocapture", "--test-threads=1"])
        .env(FATAL_CHILD, dir.path().join("Faulty.fmu"))
        .env("HARNESS_TEST_LIBPYTHON", &py.library)
        .env("PYTHONHOME", &py.home)
        .env("PYTHONPATH", &py.site_packages));
    assert!(
        output.contains("1 passed"),
        "the child ran the test:\n{output}"
    );
}
