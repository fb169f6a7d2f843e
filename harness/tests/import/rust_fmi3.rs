//! The FMI 3.0 FMUs through an independent importer, the `fmi` crate
//! (rust-fmi, FMI 3.0): each model instantiated, its parameters set through
//! their arrays, stepped with an input sequence and its output arrays read,
//! against the FMI 2.0 FMU of the same model through this harness's
//! importer: bit-identical at every sample.

use crate::common::{CROSS_CHECKED, Param, fmus, fmus3, initialized, ok};
use crate::rust_fmi::{inputs_at, select};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::instance::InstanceCS;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
use harness::fmu::{Causality, Fmu, ModelDescription};
use std::collections::HashMap;

/// Where an FMI 2.0 scalar is in FMI 3.0: its array's value reference (a
/// scalar's own) and the array's length; the elements are consecutive.
type Arrays = HashMap<u32, (u32, usize)>;

/// The FMI 3.0 variables of the FMI 2.0 description `md`: `name[i]`
/// elements are one array, whose value reference is element 0's.
fn arrays(md: &ModelDescription) -> Arrays {
    let mut lengths: HashMap<&str, (u32, usize)> = HashMap::new();
    for v in &md.variables {
        let base = v.name.split('[').next().unwrap();
        let entry = lengths.entry(base).or_insert((v.value_reference, 0));
        entry.1 += 1;
    }
    md.variables
        .iter()
        .map(|v| {
            (
                v.value_reference,
                lengths[v.name.split('[').next().unwrap()],
            )
        })
        .collect()
}

/// The FMI 3.0 value references that the FMI 2.0 scalars `vrs` (whole
/// arrays, in element order) make up.
fn references(arrays: &Arrays, vrs: &[u32]) -> Vec<u32> {
    let mut found: Vec<u32> = Vec::new();
    for vr in vrs {
        let (array, _) = arrays[vr];
        if found.last() != Some(&array) {
            found.push(array);
        }
    }
    let covered: usize = found.iter().map(|a| arrays[a].1).sum();
    assert_eq!(covered, vrs.len(), "whole arrays only");
    found
}

/// Every output, the reals as bits, so that equality is exact.
type Outputs = (Vec<u64>, Vec<i32>, Vec<bool>);

/// Sets the element `name` (`A[1]`, or a scalar) of an FMI 3.0 instance:
/// the whole array is written, its other elements as they are.
fn set_parameter(
    i: &mut InstanceCS,
    md: &ModelDescription,
    arrays: &Arrays,
    name: &str,
    value: Param,
) {
    let vr = md.variable(name).unwrap().value_reference;
    let (array, len) = arrays[&vr];
    let at = (vr - array) as usize;
    match value {
        Param::Real(v) => {
            let mut values = vec![0.0; len];
            i.get_float64(&[array], &mut values)
                .expect("rust-fmi fmi3GetFloat64");
            values[at] = v;
            i.set_float64(&[array], &values)
                .expect("rust-fmi fmi3SetFloat64");
        }
        Param::Integer(v) => {
            let mut values = vec![0; len];
            i.get_int32(&[array], &mut values)
                .expect("rust-fmi fmi3GetInt32");
            values[at] = v;
            i.set_int32(&[array], &values)
                .expect("rust-fmi fmi3SetInt32");
        }
        Param::Text(_) => panic!("{name}: no string parameters in this test"),
    }
}

fn cross_check(model: &str, params: &[(&str, Param)]) {
    let ours = Fmu::open(fmus().join(format!("{model}.fmu"))).unwrap_or_else(|e| panic!("{e}"));
    let path = fmus3().join(format!("{model}.fmu"));
    let import: Fmi3Import = fmi::import::from_path(&path).expect("rust-fmi opens the FMI 3.0 FMU");
    let md = ours.description().clone();
    let arrays = arrays(&md);
    let (inputs, outputs) = (
        select(&md, Causality::Input),
        select(&md, Causality::Output),
    );
    let mut a = initialized(&ours, "harness", params);
    let mut b = import
        .instantiate_cs("rust-fmi", false, false, false, false, &[])
        .expect("rust-fmi fmi3InstantiateCoSimulation");
    b.enter_initialization_mode(None, 0.0, None)
        .expect("rust-fmi fmi3EnterInitializationMode");
    for &(name, value) in params {
        set_parameter(&mut b, &md, &arrays, name, value);
    }
    b.exit_initialization_mode()
        .expect("rust-fmi fmi3ExitInitializationMode");
    let (real_in, integer_in) = (
        references(&arrays, &inputs.reals),
        references(&arrays, &inputs.integers),
    );
    let real_out = references(&arrays, &outputs.reals);
    let integer_out = references(&arrays, &outputs.integers);
    let boolean_out = references(&arrays, &outputs.booleans);
    let mut distinct = std::collections::HashSet::new();
    for t in 0..40 {
        let (stamps, reals) = inputs_at(&inputs, t);
        ok(a.set_integer(&inputs.integers, &stamps));
        ok(a.set_real(&inputs.reals, &reals));
        b.set_int32(&integer_in, &stamps)
            .expect("rust-fmi fmi3SetInt32");
        b.set_float64(&real_in, &reals)
            .expect("rust-fmi fmi3SetFloat64");

        let mut theirs: (Vec<f64>, Vec<i32>, Vec<bool>) = (
            vec![0.0; outputs.reals.len()],
            vec![0; outputs.integers.len()],
            vec![false; outputs.booleans.len()],
        );
        b.get_float64(&real_out, &mut theirs.0)
            .expect("rust-fmi fmi3GetFloat64");
        b.get_int32(&integer_out, &mut theirs.1)
            .expect("rust-fmi fmi3GetInt32");
        b.get_boolean(&boolean_out, &mut theirs.2)
            .expect("rust-fmi fmi3GetBoolean");
        let mut mine = (
            vec![0.0; theirs.0.len()],
            vec![0; theirs.1.len()],
            vec![false; theirs.2.len()],
        );
        ok(a.get_real(&outputs.reals, &mut mine.0));
        ok(a.get_integer(&outputs.integers, &mut mine.1));
        ok(a.get_boolean(&outputs.booleans, &mut mine.2));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let theirs: Outputs = (bits(&theirs.0), theirs.1, theirs.2);
        let mine: Outputs = (bits(&mine.0), mine.1, mine.2);
        assert_eq!(theirs, mine, "{model} at sample {t}");
        distinct.insert(mine.0);

        ok(a.do_step(t as f64, 1.0));
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        b.do_step(
            t as f64,
            1.0,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .expect("rust-fmi fmi3DoStep");
        assert_eq!(
            (event, terminate, early, last),
            (false, false, false, t as f64 + 1.0)
        );
    }
    assert!(
        distinct.len() > 5,
        "{model}: the outputs change over the run"
    );
}

#[test]
fn each_cross_checked_model_in_fmi3_agrees_with_fmi2() {
    for (model, params) in CROSS_CHECKED {
        cross_check(model, params);
    }
}

/// Every FMI 3.0 FMU packed (one per registry model, SignalTable and
/// ContinuousPlant too): rust-fmi opens it, instantiates it, steps it at its
/// default step and reads each Float64 variable, arrays whole.
#[test]
fn every_fmi3_fmu_opens_steps_and_reads_in_rust_fmi() {
    let mut opened = 0;
    for model in fmu_npc::models::MODELS {
        let path = fmus3().join(format!("{}.fmu", model.identifier));
        let import: Fmi3Import = fmi::import::from_path(&path).expect("rust-fmi opens the FMU");
        let table = (model.table)();
        let mut i = import
            .instantiate_cs("rust-fmi", false, false, false, false, &[])
            .expect("rust-fmi fmi3InstantiateCoSimulation");
        i.enter_initialization_mode(None, 0.0, None)
            .expect("enter initialization");
        i.exit_initialization_mode().expect("exit initialization");
        let h = table.default_step();
        for n in 0..3 {
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            i.do_step(
                f64::from(n) * h,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
            .expect("rust-fmi fmi3DoStep");
            assert_eq!(last, f64::from(n + 1) * h, "{}", model.identifier);
        }
        for d in fmi_export::fmi3::variables::declared(&table) {
            if d.first().kind == fmi_export::variables::Kind::Real {
                let mut values = vec![f64::NAN; d.elements.len()];
                i.get_float64(&[d.value_reference()], &mut values)
                    .unwrap_or_else(|e| panic!("{} {}: {e:?}", model.identifier, d.name));
                assert!(
                    values.iter().all(|v| v.is_finite()),
                    "{} {}",
                    model.identifier,
                    d.name
                );
            }
        }
        opened += 1;
    }
    assert_eq!(opened, fmu_npc::models::MODELS.len());
}
