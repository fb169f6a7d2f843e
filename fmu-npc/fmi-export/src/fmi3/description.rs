//! `modelDescription.xml` of FMI 3.0 for Co-Simulation, generated from the
//! same variable table as FMI 2.0's: arrays as one variable with their
//! `<Dimension>`, the independent variable `time`, dependencies by value
//! reference.

use super::variables::{Declared, declared, time_reference, type_name};
use crate::description::{Heading, Xml};
use crate::model::{self, Model, Standard};
use crate::variables::{Causality, Kind, Table};
use crate::variant::{Timing, Variant, VariantError};

/// modelDescription.xml for model `M` (its default variant).
pub fn model_description<M: Model>() -> String {
    write::<M>(&M::layout().table, &Variant::default(), token::<M>())
}

/// The instantiation token of model `M`: a hash of its FMI 3.0 model
/// description with an empty token; computed once per library load.
pub fn token<M: Model>() -> &'static str {
    model::token::<M>(Standard::Fmi3, || {
        model::guid_of(write::<M>(&M::layout().table, &Variant::default(), "").as_bytes())
    })
}

/// The instantiation token and modelDescription.xml of `variant` of model
/// `M`: the token is a hash of the description with an empty token.
pub fn varied_description<M: Model>(variant: &Variant) -> Result<(String, String), VariantError> {
    let table = variant.apply(&M::layout().table)?;
    let token = model::guid_of(write::<M>(&table, variant, "").as_bytes());
    let text = write::<M>(&table, variant, &token);
    Ok((token, text))
}

/// The value references of the FMI 3.0 variables that `elements` are of,
/// sorted, each once, as a `dependencies` list.
fn dependencies(table: &Table, elements: impl Iterator<Item = u32>) -> String {
    let variables = table.variables();
    let mut owners: Vec<u32> = elements
        .map(|vr| {
            let v = &variables[vr as usize];
            vr - v.array_index.map_or(0, |i| i as u32)
        })
        .collect();
    owners.sort_unstable();
    owners.dedup();
    let owners: Vec<String> = owners.iter().map(u32::to_string).collect();
    owners.join(" ")
}

/// One variable's element: attributes, dimension, and String starts.
fn variable(x: &mut Xml, d: &Declared) {
    let v = d.first();
    let vr = d.value_reference().to_string();
    let description = if d.dimension().is_some() {
        &v.summary
    } else {
        &v.description
    };
    let mut attributes = vec![
        ("name", d.name),
        ("valueReference", vr.as_str()),
        ("description", description.as_str()),
        ("causality", v.causality.xml_name()),
        ("variability", v.variability.xml_name()),
    ];
    if v.causality == Causality::Output {
        attributes.push(("initial", "calculated"));
    }
    let (min, max) = (v.min.map(|m| m.to_string()), v.max.map(|m| m.to_string()));
    // A unit is a declared type's (rust-fmi's FMI 3.0 reader takes it only
    // there; the standard allows either).
    if let Some(u) = v.unit {
        attributes.push(("declaredType", u));
    }
    if let Some(m) = &min {
        attributes.push(("min", m));
    }
    if let Some(m) = &max {
        attributes.push(("max", m));
    }
    let starts: Option<Vec<String>> = d.elements.iter().map(|e| e.start_text()).collect();
    let joined = starts.as_ref().map(|s| s.join(" "));
    if let (Some(start), false) = (&joined, v.kind == Kind::String) {
        attributes.push(("start", start));
    }
    let name = type_name(v.kind);
    let dimension = d.dimension().map(|n| n.to_string());
    let string_starts = starts.filter(|_| v.kind == Kind::String);
    if dimension.is_none() && string_starts.is_none() {
        x.empty(name, &attributes);
        return;
    }
    x.open(name, &attributes);
    if let Some(n) = &dimension {
        x.empty("Dimension", &[("start", n)]);
    }
    for start in string_starts.iter().flatten() {
        x.empty("Start", &[("value", start)]);
    }
    x.close(name);
}

/// The description of model `M` with variables `table` in `variant`'s timing.
fn write<M: Model>(table: &Table, variant: &Variant, token: &str) -> String {
    let h = Heading::of::<M>(table, variant);

    let mut x = Xml::document();
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", "3.0"),
            ("modelName", M::IDENTIFIER),
            ("instantiationToken", token),
            ("description", &h.description),
            ("version", h.version),
            ("generationTool", &h.tool),
            ("variableNamingConvention", "structured"),
        ],
    );
    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", M::IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("providesDirectionalDerivatives", "false"),
            ("providesAdjointDerivatives", "false"),
            ("providesPerElementDependencies", "false"),
            ("canHandleVariableCommunicationStepSize", h.variable_step),
            ("maxOutputDerivativeOrder", "0"),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
            ("hasEventMode", "false"),
            ("providesEvaluateDiscreteStates", "false"),
        ],
    );
    h.write_units(&mut x);
    x.open("TypeDefinitions", &[]);
    x.empty(
        "Float64Type",
        &[("name", "s"), ("quantity", "Time"), ("unit", "s")],
    );
    x.close("TypeDefinitions");
    h.write_categories_and_experiment::<M>(&mut x);

    let declared = declared(table);
    let time = time_reference(table).to_string();
    x.open("ModelVariables", &[]);
    x.empty(
        "Float64",
        &[
            ("name", "time"),
            ("valueReference", &time),
            ("description", "Simulation time"),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("declaredType", "s"),
        ],
    );
    for d in &declared {
        variable(&mut x, d);
    }
    x.close("ModelVariables");

    // In the decoupled timing no output depends on an input of the same
    // communication point. In initialization mode an output is that of the
    // first sample: it depends on the same inputs, and on the parameters.
    let same_sample = |d: &Declared| -> Vec<u32> {
        match variant.timing {
            Timing::SameSample => d
                .elements
                .iter()
                .flat_map(|e| e.depends_on.clone())
                .collect(),
            Timing::Decoupled => Vec::new(),
        }
    };
    let outputs: Vec<&Declared> = declared
        .iter()
        .filter(|d| d.first().causality == Causality::Output)
        .collect();
    x.open("ModelStructure", &[]);
    for d in &outputs {
        let vr = d.value_reference().to_string();
        let deps = dependencies(table, same_sample(d).into_iter());
        x.empty(
            "Output",
            &[("valueReference", &vr), ("dependencies", &deps)],
        );
    }
    for d in &outputs {
        let vr = d.value_reference().to_string();
        let parameters = table.parameters().map(|p| p.value_reference);
        let deps = dependencies(table, parameters.chain(same_sample(d)));
        x.empty(
            "InitialUnknown",
            &[("valueReference", &vr), ("dependencies", &deps)],
        );
    }
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    x.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::{Counter, Integrator};

    #[test]
    fn the_token_is_a_hash_of_the_description_and_not_the_fmi2_guid() {
        let text = model_description::<Counter>();
        assert!(text.contains(&format!("instantiationToken=\"{}\"", token::<Counter>())));
        assert_ne!(
            token::<Counter>(),
            crate::fmi2::description::guid::<Counter>()
        );
        assert_ne!(token::<Counter>(), token::<Integrator>());
        let (default_token, default_text) =
            varied_description::<Counter>(&Variant::default()).unwrap();
        assert_eq!(
            (default_token.as_str(), default_text),
            (token::<Counter>(), text)
        );
    }

    #[test]
    fn outputs_name_their_same_sample_inputs_by_value_reference() {
        // Counter: Ts = 0, u = 1, y = 2, echo = 3 (echo follows u), samples = 4.
        let text = model_description::<Counter>();
        assert!(
            text.contains(r#"<Output valueReference="3" dependencies="1"/>"#),
            "{text}"
        );
        assert!(
            text.contains(r#"<Output valueReference="2" dependencies=""/>"#),
            "{text}"
        );
        assert!(
            text.contains(r#"<InitialUnknown valueReference="3" dependencies="0 1"/>"#),
            "{text}"
        );
        assert!(text.contains(r#"name="time" valueReference="5""#), "{text}");
        let decoupled = varied_description::<Counter>(&Variant::with_timing(Timing::Decoupled));
        let (_, decoupled) = decoupled.unwrap();
        assert!(decoupled.contains(r#"<Output valueReference="3" dependencies=""/>"#));
    }
}
