//! The committed model descriptions, read by the importer, say exactly
//! what each model's variable table says, for every model of the registry.

use fmi_export::ModelEntry;
use fmi_export::variables::{self, Kind, Start, Table};
use fmu_npc::models::MODELS;
use harness::fmu::{
    Causality, Dependencies, ModelDescription, NamingConvention, Unknown, Variability, VariableType,
};
use std::path::Path;

/// The committed model description of `model`, parsed.
fn committed(model: &ModelEntry) -> ModelDescription {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription")
        .join(format!("{}.xml", model.identifier));
    ModelDescription::read(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn variability(v: variables::Variability) -> Variability {
    match v {
        variables::Variability::Fixed => Variability::Fixed,
        variables::Variability::Discrete => Variability::Discrete,
        variables::Variability::Continuous => Variability::Continuous,
    }
}

fn causality(c: variables::Causality) -> Causality {
    match c {
        variables::Causality::Parameter => Causality::Parameter,
        variables::Causality::Input => Causality::Input,
        variables::Causality::Output => Causality::Output,
    }
}

/// The parsed type and start equal the table's.
fn same_type(ty: &VariableType, kind: Kind, start: &Option<Start>) -> bool {
    match (ty, kind, start) {
        (VariableType::Real { start: s }, Kind::Real, t) => {
            *s == t.as_ref().map(|t| match t {
                Start::Real(v) => *v,
                _ => f64::NAN,
            })
        }
        (VariableType::Integer { start: s }, Kind::Integer, t) => {
            *s == t.as_ref().and_then(|t| match t {
                Start::Integer(v) => Some(*v),
                _ => None,
            })
        }
        (VariableType::Boolean { start: s }, Kind::Boolean, t) => {
            *s == t.as_ref().and_then(|t| match t {
                Start::Boolean(v) => Some(*v),
                _ => None,
            })
        }
        (VariableType::String { start: s }, Kind::String, t) => {
            s.as_deref()
                == t.as_ref().and_then(|t| match t {
                    Start::String(v) => Some(v.as_str()),
                    _ => None,
                })
        }
        _ => false,
    }
}

/// Checks a parsed description against the model's own variable table,
/// matching dependencies by name, not by index.
fn matches_table(model: &ModelEntry) {
    let md = committed(model);
    let table: &Table = &(model.table)();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, model.identifier);
    assert_eq!(md.guid, (model.guid)());
    assert_eq!(md.co_simulation.model_identifier, model.identifier);
    assert_eq!(md.variable_naming_convention, NamingConvention::Structured);
    assert_eq!(md.variables.len(), table.variables().len());
    for (parsed, own) in md.variables.iter().zip(table.variables()) {
        assert_eq!(parsed.name, own.name);
        assert_eq!(parsed.value_reference, own.value_reference);
        assert_eq!(parsed.causality, causality(own.causality), "{}", own.name);
        assert_eq!(
            parsed.variability,
            variability(own.variability),
            "{}",
            own.name
        );
        assert_eq!(
            parsed.description.as_deref(),
            Some(own.description.as_str())
        );
        assert!(
            same_type(&parsed.ty, own.kind, &own.start),
            "{}: {:?} vs {:?} {:?}",
            own.name,
            parsed.ty,
            own.kind,
            own.start
        );
    }
    let own_outputs: Vec<_> = table
        .variables()
        .iter()
        .filter(|v| v.causality == variables::Causality::Output)
        .collect();
    assert_eq!(md.outputs.len(), own_outputs.len());
    assert_eq!(md.initial_unknowns.len(), own_outputs.len());
    let names = |unknown: &Unknown| -> Vec<String> {
        let Dependencies::Only(indices) = &unknown.dependencies else {
            panic!("{}: outputs declare their dependencies", unknown.index);
        };
        indices
            .iter()
            .map(|&i| md.variable_at(i).unwrap().name.clone())
            .collect()
    };
    let named = |vrs: &mut dyn Iterator<Item = u32>| -> Vec<String> {
        vrs.map(|vr| table.get(vr).unwrap().name.clone()).collect()
    };
    for ((unknown, initial), own) in md
        .outputs
        .iter()
        .zip(&md.initial_unknowns)
        .zip(&own_outputs)
    {
        assert_eq!(md.variable_at(unknown.index).unwrap().name, own.name);
        assert_eq!(initial.index, unknown.index);
        // At a sample: the inputs the table names.
        let declared = named(&mut own.depends_on.iter().copied());
        assert_eq!(names(unknown), declared, "{}", own.name);
        // In initialization: those inputs and the parameters.
        let mut knowns: Vec<u32> = table.parameters().map(|p| p.value_reference).collect();
        knowns.extend(&own.depends_on);
        knowns.sort_unstable();
        assert_eq!(
            names(initial),
            named(&mut knowns.into_iter()),
            "{}",
            own.name
        );
    }
    let experiment = &md.default_experiment;
    assert_eq!(experiment.start_time, Some(0.0));
    assert_eq!(experiment.step_size, Some(table.default_step()));
    assert_eq!(experiment.tolerance, None);
    let stop = experiment.stop_time.expect("a stop time");
    assert!(stop >= 10.0 * table.default_step(), "{stop}");
    let cs = &md.co_simulation;
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    // A sampled model takes a constant step only; a continuous one any step.
    assert_eq!(
        cs.can_handle_variable_communication_step_size,
        table.sample_period().is_none()
    );
    assert!(!cs.can_be_instantiated_only_once_per_process);
    assert!(md.log_categories.iter().any(|c| c == "logEvents"));
}

/// The registry drives the loop: a model added to it is checked here
/// without an edit.
#[test]
fn the_generated_descriptions_match_the_variable_tables() {
    for model in MODELS {
        matches_table(model);
    }
}
