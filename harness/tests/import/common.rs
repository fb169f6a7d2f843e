//! What the import tests share: this project's FMUs, packed once per run,
//! and short ways to set up instances.

use fmi_export::model::Standard;
use harness::fmu::{CallError, Fmu, Instance};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The folder holding this project's .fmu files, packed by
/// `harness::pack::pack` from the FMU binary cargo built for the tests. It
/// is packed on first use in each run, into cargo's temporary folder for
/// integration tests (packing the debug binary takes seconds, so the tests
/// of this binary share it).
pub fn fmus() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    packed(&DIR, "import-fmus", Standard::Fmi2)
}

/// The same models as FMI 3.0 FMUs, packed as [`fmus`] are.
pub fn fmus3() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    packed(&DIR, "import-fmus3", Standard::Fmi3)
}

fn packed(cell: &'static OnceLock<PathBuf>, folder: &str, standard: Standard) -> &'static Path {
    cell.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(folder);
        let binary = harness::pack::host_binary().unwrap_or_else(|e| panic!("{e}"));
        let timing = fmi_export::Timing::SameSample;
        harness::pack::pack(&dir, &[binary], timing, standard).unwrap_or_else(|e| panic!("{e}"));
        dir
    })
}

/// This project's FMU `model` (NpcGenerator, NpcCompensator, NetworkDelay, ArxPlant).
pub fn open(model: &str) -> Fmu {
    Fmu::open(fmus().join(format!("{model}.fmu"))).unwrap_or_else(|e| panic!("{e}"))
}

/// The result, or a panic that shows the error's own text.
pub fn ok<T>(result: Result<T, CallError>) -> T {
    result.unwrap_or_else(|e| panic!("{e}"))
}

/// The value reference of variable `name`.
pub fn vr(fmu_or_instance: &harness::fmu::ModelDescription, name: &str) -> u32 {
    fmu_or_instance
        .variable(name)
        .unwrap_or_else(|| panic!("{} has no variable '{name}'", fmu_or_instance.model_name))
        .value_reference
}

/// A parameter value to set before initialization ends.
#[derive(Clone, Copy, Debug)]
pub enum Param {
    Real(f64),
    Integer(i32),
    Text(&'static str),
}

pub fn set_params(instance: &mut Instance, params: &[(&str, Param)]) -> Result<(), CallError> {
    for &(name, value) in params {
        let r = vr(instance.description(), name);
        match value {
            Param::Real(v) => instance.set_real(&[r], &[v])?,
            Param::Integer(v) => instance.set_integer(&[r], &[v])?,
            Param::Text(v) => instance.set_string(&[r], &[v])?,
        };
    }
    Ok(())
}

/// An instance of `fmu` with `params` set, initialized at time 0 and ready
/// for its first step.
pub fn initialized(fmu: &Fmu, name: &str, params: &[(&str, Param)]) -> Instance {
    let mut instance = ok(fmu.instantiate(name, false));
    ok(instance.setup_experiment(0.0, None));
    ok(instance.enter_initialization_mode());
    ok(set_params(&mut instance, params));
    ok(instance.exit_initialization_mode());
    instance
}

/// The models the cross-checks with rust-fmi run, each with parameters
/// away from its defaults.
pub const CROSS_CHECKED: [(&str, &[(&str, Param)]); 4] = [
    (
        "ArxPlant",
        &[
            ("A[1]", Param::Real(-0.7)),
            ("B[0]", Param::Real(1.0)),
            ("B[1]", Param::Real(0.4)),
            ("noiseStd", Param::Real(0.3)),
            ("seed", Param::Integer(5)),
        ],
    ),
    (
        "NpcCompensator",
        &[("N", Param::Integer(4)), ("fallback", Param::Integer(1))],
    ),
    (
        "NpcGenerator",
        &[
            ("A[1]", Param::Real(-0.5)),
            ("B[0]", Param::Real(1.0)),
            ("D[0]", Param::Real(0.4)),
            ("N", Param::Integer(6)),
            ("feedbackDelay", Param::Integer(1)),
        ],
    ),
    (
        "NetworkDelay",
        &[
            ("delayMax", Param::Integer(3)),
            ("dropProbability", Param::Real(0.2)),
            ("seed", Param::Integer(3)),
        ],
    ),
];
