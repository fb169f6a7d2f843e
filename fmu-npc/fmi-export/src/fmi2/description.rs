//! `modelDescription.xml` of FMI 2.0 for Co-Simulation, generated from a
//! model's variable table.

use crate::log;
use crate::model::Model;
use crate::variables::{Causality, Variable};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn event(&mut self, e: Event) {
        self.0
            .write_event(e)
            .expect("writing XML into memory cannot fail");
    }

    fn empty(&mut self, name: &str, attributes: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        for a in attributes {
            e.push_attribute(*a);
        }
        self.event(Event::Empty(e));
    }

    fn open(&mut self, name: &str, attributes: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        for a in attributes {
            e.push_attribute(*a);
        }
        self.event(Event::Start(e));
    }

    fn close(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name)));
    }
}

/// modelDescription.xml for model `M`.
pub fn model_description<M: Model>() -> String {
    let layout = M::layout();
    let version = M::PACKAGE.version;
    let tool = format!("{} {version}", M::PACKAGE.name);
    let step_size = layout
        .table
        .start_values()
        .get(layout.table.sample_period())
        .to_string();
    let stop_time = M::DEFAULT_STOP_TIME.to_string();

    let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
    x.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0"),
            ("modelName", M::IDENTIFIER),
            ("guid", M::guid()),
            ("description", M::DESCRIPTION),
            ("version", version),
            ("generationTool", &tool),
            ("variableNamingConvention", "structured"),
            ("numberOfEventIndicators", "0"),
        ],
    );
    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", M::IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "false"),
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
    x.open("UnitDefinitions", &[]);
    x.open("Unit", &[("name", "s")]);
    x.empty("BaseUnit", &[("s", "1")]);
    x.close("Unit");
    x.close("UnitDefinitions");
    x.open("LogCategories", &[]);
    for (name, description) in log::categories::<M>() {
        x.empty("Category", &[("name", name), ("description", description)]);
    }
    x.close("LogCategories");
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", "0"),
            ("stopTime", &stop_time),
            ("stepSize", &step_size),
        ],
    );

    x.open("ModelVariables", &[]);
    for v in layout.table.variables() {
        let vr = v.value_reference.to_string();
        let mut attributes = vec![
            ("name", v.name.as_str()),
            ("valueReference", vr.as_str()),
            ("description", v.description.as_str()),
            ("causality", v.causality.xml_name()),
            ("variability", v.variability()),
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
    // which are the value references plus one.
    let outputs: Vec<&Variable> = layout
        .table
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    x.open("ModelStructure", &[]);
    x.open("Outputs", &[]);
    for v in &outputs {
        let index = (v.value_reference + 1).to_string();
        let deps: Vec<String> = v.depends_on.iter().map(|d| (d + 1).to_string()).collect();
        let deps = deps.join(" ");
        x.empty("Unknown", &[("index", &index), ("dependencies", &deps)]);
    }
    x.close("Outputs");
    x.open("InitialUnknowns", &[]);
    for v in &outputs {
        let index = (v.value_reference + 1).to_string();
        x.empty("Unknown", &[("index", &index)]);
    }
    x.close("InitialUnknowns");
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    let mut text = String::from_utf8(x.0.into_inner()).expect("the writer emits UTF-8");
    text.push('\n');
    text
}
