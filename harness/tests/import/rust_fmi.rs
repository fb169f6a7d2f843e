//! Cross-check with an independent importer, the `fmi` crate (rust-fmi):
//! both load the same .fmu, get the same parameters and input sequence,
//! and must read bit-identical outputs at every sample.

use crate::common::{CROSS_CHECKED, Param, fmus, initialized, ok};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use harness::fmu::{Causality, Fmu, Instance, ModelDescription, VariableType};

/// What one sample reads: every output, by type.
#[derive(Debug, PartialEq)]
struct Outputs {
    /// As bits, so that equality is exact.
    reals: Vec<u64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
}

/// The calls the comparison makes, for both importers.
trait Driver {
    fn set_real(&mut self, vrs: &[u32], values: &[f64]);
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]);
    fn read(&mut self, outputs: &Selection) -> Outputs;
    fn step(&mut self, time: f64, step: f64);
}

impl Driver for Instance {
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) {
        ok(Instance::set_real(self, vrs, values));
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) {
        ok(Instance::set_integer(self, vrs, values));
    }
    fn read(&mut self, s: &Selection) -> Outputs {
        let mut reals = vec![0.0; s.reals.len()];
        let mut integers = vec![0; s.integers.len()];
        let mut booleans = vec![false; s.booleans.len()];
        ok(self.get_real(&s.reals, &mut reals));
        ok(self.get_integer(&s.integers, &mut integers));
        ok(self.get_boolean(&s.booleans, &mut booleans));
        Outputs {
            reals: reals.iter().map(|v| v.to_bits()).collect(),
            integers,
            booleans,
        }
    }
    fn step(&mut self, time: f64, step: f64) {
        ok(self.do_step(time, step));
    }
}

impl Driver for InstanceCS {
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) {
        Common::set_real(self, vrs, values).expect("rust-fmi fmi2SetReal");
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) {
        Common::set_integer(self, vrs, values).expect("rust-fmi fmi2SetInteger");
    }
    fn read(&mut self, s: &Selection) -> Outputs {
        let mut reals = vec![0.0; s.reals.len()];
        let mut integers = vec![0; s.integers.len()];
        let mut booleans = vec![0; s.booleans.len()];
        Common::get_real(self, &s.reals, &mut reals).expect("rust-fmi fmi2GetReal");
        Common::get_integer(self, &s.integers, &mut integers).expect("rust-fmi fmi2GetInteger");
        Common::get_boolean(self, &s.booleans, &mut booleans).expect("rust-fmi fmi2GetBoolean");
        Outputs {
            reals: reals.iter().map(|v| v.to_bits()).collect(),
            integers,
            booleans: booleans.iter().map(|&b| b != 0).collect(),
        }
    }
    fn step(&mut self, time: f64, step: f64) {
        CoSimulation::do_step(self, time, step, false).expect("rust-fmi fmi2DoStep");
    }
}

/// Value references of the variables of one causality, by type.
#[derive(Default)]
pub struct Selection {
    pub reals: Vec<u32>,
    pub integers: Vec<u32>,
    pub booleans: Vec<u32>,
}

pub fn select(md: &ModelDescription, causality: Causality) -> Selection {
    let mut s = Selection::default();
    for v in md.variables.iter().filter(|v| v.causality == causality) {
        match v.ty {
            VariableType::Real { .. } => s.reals.push(v.value_reference),
            VariableType::Integer { .. } => s.integers.push(v.value_reference),
            VariableType::Boolean { .. } => s.booleans.push(v.value_reference),
            _ => panic!(
                "{}: no inputs or outputs of type {}",
                md.model_name,
                v.ty.name()
            ),
        }
    }
    s
}

/// The inputs at sample t: integers are packet stamps (a new one every
/// third sample, none before sample 2), reals a deterministic wave.
pub fn inputs_at(inputs: &Selection, t: usize) -> (Vec<i32>, Vec<f64>) {
    let stamp = if t < 2 { -1 } else { (t - t % 3) as i32 };
    let reals = (0..inputs.reals.len())
        .map(|i| (1.3 * t as f64 + 0.7 * i as f64).sin() * 2.0)
        .collect();
    (vec![stamp; inputs.integers.len()], reals)
}

fn drive(driver: &mut dyn Driver, inputs: &Selection, t: usize) {
    let (stamps, reals) = inputs_at(inputs, t);
    driver.set_integer(&inputs.integers, &stamps);
    driver.set_real(&inputs.reals, &reals);
}

/// The same parameters through rust-fmi.
fn rust_fmi_instance(
    import: &Fmi2Import,
    md: &ModelDescription,
    params: &[(&str, Param)],
) -> InstanceCS {
    let mut instance = import
        .instantiate_cs("rust-fmi", false, false)
        .expect("rust-fmi fmi2Instantiate");
    Common::setup_experiment(&mut instance, None, 0.0, None).expect("rust-fmi fmi2SetupExperiment");
    Common::enter_initialization_mode(&mut instance).expect("rust-fmi fmi2EnterInitializationMode");
    for &(name, value) in params {
        let vr = [md.variable(name).unwrap().value_reference];
        match value {
            Param::Real(v) => Common::set_real(&mut instance, &vr, &[v]).map(|_| ()),
            Param::Integer(v) => Common::set_integer(&mut instance, &vr, &[v]).map(|_| ()),
            Param::Text(v) => {
                Common::set_string(&mut instance, &vr, &[std::ffi::CString::new(v).unwrap()])
            }
        }
        .expect("rust-fmi parameter");
    }
    Common::exit_initialization_mode(&mut instance).expect("rust-fmi fmi2ExitInitializationMode");
    instance
}

fn cross_check(model: &str, params: &[(&str, Param)]) {
    let path = fmus().join(format!("{model}.fmu"));
    let ours = Fmu::open(&path).unwrap_or_else(|e| panic!("{e}"));
    let theirs: Fmi2Import = fmi::import::from_path(&path).expect("rust-fmi opens the FMU");
    let md = ours.description().clone();
    let (inputs, outputs) = (
        select(&md, Causality::Input),
        select(&md, Causality::Output),
    );
    let mut a = initialized(&ours, "harness", params);
    let mut b = rust_fmi_instance(&theirs, &md, params);
    let mut distinct = std::collections::HashSet::new();
    for t in 0..40 {
        let time = t as f64;
        drive(&mut a, &inputs, t);
        drive(&mut b, &inputs, t);
        let (ra, rb) = (a.read(&outputs), b.read(&outputs));
        assert_eq!(ra, rb, "{model} at sample {t}");
        distinct.insert(ra.reals.clone());
        a.step(time, 1.0);
        b.step(time, 1.0);
    }
    assert!(
        distinct.len() > 5,
        "{model}: the outputs change over the run"
    );
}

#[test]
fn each_cross_checked_model_agrees_with_rust_fmi() {
    for (model, params) in CROSS_CHECKED {
        cross_check(model, params);
    }
}
