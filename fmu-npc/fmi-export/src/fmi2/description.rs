//! `modelDescription.xml` of FMI 2.0 for Co-Simulation, generated from a
//! model's variable table.

use crate::description::{Heading, Xml};
use crate::model::{self, Model, Standard};
use crate::variables::{Causality, Table, Variable};
use crate::variant::{Timing, Variant, VariantError};

/// modelDescription.xml for model `M` (its default variant).
pub fn model_description<M: Model>() -> String {
    write::<M>(&M::layout().table, &Variant::default(), guid::<M>())
}

/// The GUID of model `M`: a hash of its model description with an empty
/// GUID, so that any change of what a tool reads there gives a new GUID;
/// computed once per library load.
pub fn guid<M: Model>() -> &'static str {
    model::token::<M>(Standard::Fmi2, fingerprint::<M>)
}

/// The GUID of model `M`, computed: a hash of its model description with an
/// empty GUID.
pub fn fingerprint<M: Model>() -> String {
    model::guid_of(write::<M>(&M::layout().table, &Variant::default(), "").as_bytes())
}

/// The GUID and modelDescription.xml of `variant` of model `M`: the GUID is
/// a hash of the description with an empty GUID, as for the default.
pub fn varied_description<M: Model>(variant: &Variant) -> Result<(String, String), VariantError> {
    let table = variant.apply(&M::layout().table)?;
    let guid = model::guid_of(write::<M>(&table, variant, "").as_bytes());
    let text = write::<M>(&table, variant, &guid);
    Ok((guid, text))
}

/// The indices (1-based positions in ModelVariables: value reference + 1)
/// of `value_references`, as a `dependencies` list.
fn indices(value_references: impl Iterator<Item = u32>) -> String {
    let indices: Vec<String> = value_references.map(|vr| (vr + 1).to_string()).collect();
    indices.join(" ")
}

/// The description of model `M` with variables `table` in `variant`'s timing.
fn write<M: Model>(table: &Table, variant: &Variant, guid: &str) -> String {
    let timing = variant.timing;
    let h = Heading::of::<M>(table, variant);

    let mut x = Xml::document();
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0"),
            ("modelName", M::IDENTIFIER),
            ("guid", guid),
            ("description", &h.description),
            ("version", h.version),
            ("generationTool", &h.tool),
            ("variableNamingConvention", "structured"),
            ("numberOfEventIndicators", "0"),
        ],
    );
    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", M::IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", h.variable_step),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("canRunAsynchronuously", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "false"),
        ],
    );
    h.write_units(&mut x);
    h.write_categories_and_experiment::<M>(&mut x);

    x.open("ModelVariables", &[]);
    for v in table.variables() {
        let vr = v.value_reference.to_string();
        let mut attributes = vec![
            ("name", v.name.as_str()),
            ("valueReference", vr.as_str()),
            ("description", v.description.as_str()),
            ("causality", v.causality.xml_name()),
            ("variability", v.variability.xml_name()),
        ];
        if v.causality == Causality::Output {
            attributes.push(("initial", "calculated"));
        }
        x.open("ScalarVariable", &attributes);
        let start = v.start_text();
        let (min, max) = (v.min.map(|m| m.to_string()), v.max.map(|m| m.to_string()));
        let mut type_attributes: Vec<(&str, &str)> = Vec::new();
        if let Some(s) = &start {
            type_attributes.push(("start", s));
        }
        if let Some(u) = v.unit {
            type_attributes.push(("unit", u));
        }
        if let Some(m) = &min {
            type_attributes.push(("min", m));
        }
        if let Some(m) = &max {
            type_attributes.push(("max", m));
        }
        x.empty(v.kind.xml_name(), &type_attributes);
        x.close("ScalarVariable");
    }
    x.close("ModelVariables");

    // Indices in ModelStructure are 1-based positions in ModelVariables,
    // which are the value references plus one. In the decoupled timing no
    // output depends on an input of the same communication point.
    let same_sample = |v: &Variable| match timing {
        Timing::SameSample => v.depends_on.clone(),
        Timing::Decoupled => Vec::new(),
    };
    let outputs: Vec<&Variable> = table
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    x.open("ModelStructure", &[]);
    x.open("Outputs", &[]);
    for v in &outputs {
        let index = (v.value_reference + 1).to_string();
        let deps = indices(same_sample(v).into_iter());
        x.empty("Unknown", &[("index", &index), ("dependencies", &deps)]);
    }
    x.close("Outputs");
    // In initialization mode an output is that of the first sample (or the
    // start instant): it depends on the same inputs as then, and on the
    // parameters, which are known (initial="exact") there.
    x.open("InitialUnknowns", &[]);
    for v in &outputs {
        let index = (v.value_reference + 1).to_string();
        let mut knowns: Vec<u32> = table
            .parameters()
            .map(|p| p.value_reference)
            .chain(same_sample(v))
            .collect();
        knowns.sort_unstable();
        let deps = indices(knowns.into_iter());
        x.empty("Unknown", &[("index", &index), ("dependencies", &deps)]);
    }
    x.close("InitialUnknowns");
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    x.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::{Counter, Integrator};
    use crate::variant::Variant;

    /// The attributes of the first element `<name ...>` after `after`.
    fn element<'t>(text: &'t str, after: &str, name: &str) -> &'t str {
        let rest = &text[text.find(after).unwrap()..];
        let start = rest.find(&format!("<{name} ")).unwrap();
        let end = start + rest[start..].find('>').unwrap();
        &rest[start..end]
    }

    #[test]
    fn a_sampled_model_steps_by_its_ts_and_a_continuous_one_by_any_step() {
        let counter = model_description::<Counter>();
        assert!(
            element(&counter, "", "CoSimulation")
                .contains(r#"canHandleVariableCommunicationStepSize="false""#)
        );
        assert!(element(&counter, "", "DefaultExperiment").contains(r#"stepSize="1""#));
        let integrator = model_description::<Integrator>();
        assert!(
            element(&integrator, "", "CoSimulation")
                .contains(r#"canHandleVariableCommunicationStepSize="true""#)
        );
        let experiment = element(&integrator, "", "DefaultExperiment");
        assert!(experiment.contains(r#"stepSize="0.05""#), "{experiment}");
        assert!(experiment.contains(r#"stopTime="5""#), "{experiment}");
        for (text, variable, variability) in [
            (&counter, "u", "discrete"),
            (&counter, "y", "discrete"),
            (&integrator, "u", "continuous"),
            (&integrator, "y", "continuous"),
            (&integrator, "gain", "fixed"),
        ] {
            let v = element(
                text,
                "<ModelVariables>",
                &format!("ScalarVariable name=\"{variable}\""),
            );
            assert!(v.contains(&format!("variability=\"{variability}\"")), "{v}");
        }
    }

    #[test]
    fn initial_unknowns_depend_on_the_parameters_and_the_same_sample_inputs() {
        // Counter: Ts 1, u 2, y 3, echo 4 (echo depends on u), samples 5.
        let text = model_description::<Counter>();
        let initial = &text[text.find("<InitialUnknowns>").unwrap()..];
        assert!(
            initial.contains(r#"<Unknown index="3" dependencies="1"/>"#),
            "{initial}"
        );
        assert!(
            initial.contains(r#"<Unknown index="4" dependencies="1 2"/>"#),
            "{initial}"
        );
        assert!(
            initial.contains(r#"<Unknown index="5" dependencies="1"/>"#),
            "{initial}"
        );
        let outputs = &text[text.find("<Outputs>").unwrap()..text.find("</Outputs>").unwrap()];
        assert!(
            outputs.contains(r#"<Unknown index="4" dependencies="2"/>"#),
            "{outputs}"
        );
    }

    #[test]
    fn a_decoupled_description_declares_no_same_sample_dependency() {
        let mut variant = Variant::with_timing(Timing::Decoupled);
        variant.steps_per_sample = Some(4);
        variant.hold = true;
        let (varied, text) = varied_description::<Counter>(&variant).unwrap();
        assert!(text.contains(&format!("guid=\"{varied}\"")));
        assert_ne!(varied, guid::<Counter>());
        assert!(
            text.contains(
                "Sums its input. Decoupled timing: no output depends on an input of the same \
             communication point, so any master computes the same; at least 4 communication \
             steps per sample (h &lt;= Ts/4); anticipated outputs held for the whole sample"
            ),
            "{text}"
        );
        assert!(element(&text, "", "DefaultExperiment").contains(r#"stepSize="0.25""#));
        // What the variant file says is in the description, so in the GUID.
        variant.hold = false;
        assert_ne!(varied_description::<Counter>(&variant).unwrap().0, varied);
        let outputs = &text[text.find("<Outputs>").unwrap()..text.find("</Outputs>").unwrap()];
        assert!(
            outputs.contains(r#"<Unknown index="4" dependencies=""/>"#),
            "{outputs}"
        );
        let initial = &text[text.find("<InitialUnknowns>").unwrap()..];
        assert!(
            initial.contains(r#"<Unknown index="4" dependencies="1"/>"#),
            "{initial}"
        );
        // The default variant is the model's own description.
        let (default_guid, default_text) =
            varied_description::<Counter>(&Variant::default()).unwrap();
        assert_eq!(
            (default_guid.as_str(), default_text),
            (guid::<Counter>(), model_description::<Counter>())
        );
    }

    #[test]
    fn a_variant_description_shows_its_start_values_and_has_its_own_guid() {
        let mut variant = Variant::default();
        variant.set_start("Ts", &crate::variables::Start::Real(0.25));
        let (varied, text) = varied_description::<Counter>(&variant).unwrap();
        assert_ne!(varied, guid::<Counter>());
        assert!(
            text.contains(r#"<Real start="0.25" unit="s" min="0"/>"#),
            "{text}"
        );
        assert!(element(&text, "", "DefaultExperiment").contains(r#"stepSize="0.25""#));
        assert_eq!(
            varied_description::<Counter>(&variant).unwrap().0,
            varied,
            "deterministic"
        );
    }

    #[test]
    fn the_guid_is_a_hash_of_the_description() {
        let text = model_description::<Counter>();
        assert!(text.contains(&format!("guid=\"{}\"", guid::<Counter>())));
        assert_eq!(guid::<Counter>(), fingerprint::<Counter>());
        assert_ne!(guid::<Counter>(), guid::<Integrator>());
        let table = &Counter::layout().table;
        let other = write::<Counter>(table, &Variant::default(), "")
            .replace("Sums its input", "Adds its input");
        assert_ne!(model::guid_of(other.as_bytes()), guid::<Counter>());
        assert_eq!(guid::<Counter>().len(), model::GUID_LEN);
    }
}
