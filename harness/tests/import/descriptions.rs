//! The committed model descriptions, read by the importer, say exactly
//! what each model's variable table says, for every model of the registry.

use fmi_export::ModelEntry;
use fmi_export::variables::{self, Kind, Start, Table};
use fmu_npc::models::MODELS;
use harness::fmu::{
    Causality, DefaultExperiment, Dependencies, ModelDescription, NamingConvention, VariableType,
};
use std::path::Path;

/// The committed model description of `model`, parsed.
fn committed(model: &ModelEntry) -> ModelDescription {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription")
        .join(format!("{}.xml", model.identifier));
    ModelDescription::read(&path).unwrap_or_else(|e| panic!("{e}"))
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
    for (unknown, own) in md.outputs.iter().zip(&own_outputs) {
        assert_eq!(md.variable_at(unknown.index).unwrap().name, own.name);
        let Dependencies::Only(indices) = &unknown.dependencies else {
            panic!("{}: outputs declare their dependencies", own.name);
        };
        let parsed: Vec<&str> = indices
            .iter()
            .map(|&i| md.variable_at(i).unwrap().name.as_str())
            .collect();
        let declared: Vec<&str> = own
            .depends_on
            .iter()
            .map(|&vr| table.get(vr).unwrap().name.as_str())
            .collect();
        assert_eq!(parsed, declared, "{}", own.name);
    }
    for unknown in &md.initial_unknowns {
        assert_eq!(unknown.dependencies, Dependencies::All);
    }
    let ts = table.start_values().get(table.sample_period());
    assert_eq!(
        md.default_experiment,
        DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(100.0),
            step_size: Some(ts),
            tolerance: None,
        }
    );
    let cs = &md.co_simulation;
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(!cs.can_handle_variable_communication_step_size);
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
