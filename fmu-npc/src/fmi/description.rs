//! The documents generated from a model's variable table: modelDescription.xml,
//! the FMU's HTML documentation and the README's Markdown tables.

use super::instance::LOG_CATEGORIES;
use super::model::Model;
use super::variables::{Causality, Kind, Start, TS, Variable};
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

fn start_text(v: &Variable) -> Option<String> {
    v.start.as_ref().map(Start::xml_value)
}

/// modelDescription.xml for model `M`.
pub fn model_description<M: Model>() -> String {
    let layout = M::layout();
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("fmu-npc {version}");
    let ts_start = layout
        .table
        .get(0)
        .and_then(start_text)
        .expect("Ts comes first");
    debug_assert_eq!(layout.table.start_values().real(TS).to_string(), ts_start);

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
    for (name, description) in LOG_CATEGORIES {
        x.empty("Category", &[("name", name), ("description", description)]);
    }
    x.close("LogCategories");
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", "0"),
            ("stopTime", "100"),
            ("stepSize", &ts_start),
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
        let start = start_text(v);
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

/// A variable's row: arrays `X[0]..X[n]` collapse into one row `X[0..n]`.
struct Row {
    name: String,
    kind: Kind,
    causality: Causality,
    start: String,
    description: String,
    depends_on: String,
}

fn rows<M: Model>() -> Vec<Row> {
    let table = &M::layout().table;
    let base = |v: &Variable| v.name.split('[').next().unwrap_or(&v.name).to_string();
    let mut groups: Vec<Vec<&Variable>> = Vec::new();
    for v in table.variables() {
        match groups.last_mut() {
            Some(g) if v.array_index.is_some_and(|i| i > 0) && base(g[0]) == base(v) => g.push(v),
            _ => groups.push(vec![v]),
        }
    }
    groups
        .into_iter()
        .map(|g| {
            let first = g[0];
            let name = if g.len() > 1 || first.array_index.is_some() {
                format!("{}[0..{}]", base(first), g.len() - 1)
            } else {
                first.name.clone()
            };
            let mut starts: Vec<String> = g.iter().filter_map(|v| start_text(v)).collect();
            if starts.windows(2).all(|w| w[0] == w[1]) {
                starts.truncate(1);
            }
            let mut deps: Vec<String> = Vec::new();
            for d in &first.depends_on {
                let b = base(table.get(*d).expect("dependencies are variables"));
                if deps.last() != Some(&b) {
                    deps.push(b);
                }
            }
            Row {
                name,
                kind: first.kind,
                causality: first.causality,
                start: starts.join(", "),
                description: first.summary.clone(),
                depends_on: deps.join(", "),
            }
        })
        .collect()
}

/// The README's Markdown table of model `M`'s variables.
pub fn markdown_table<M: Model>() -> String {
    let mut s = format!(
        "| {} variable | type | causality | start | depends on | description |\n\
         |---|---|---|---|---|---|\n",
        M::IDENTIFIER
    );
    let cell = |t: &str| t.replace('|', "\\|");
    for r in rows::<M>() {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            r.name,
            r.kind.xml_name(),
            r.causality.xml_name(),
            r.start,
            r.depends_on,
            cell(&r.description)
        ));
    }
    s
}

/// The FMU's `documentation/index.html`.
pub fn html_documentation<M: Model>() -> String {
    let escape = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut s = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{desc}</p>\n<p>GUID {guid}. Generated by fmu-npc {ver}; the \
         sample-by-sample definition is docs/semantics.md of the project.</p>\n<table border=\"1\">\n\
         <tr><th>variable</th><th>type</th><th>causality</th><th>start</th><th>depends on</th>\
         <th>description</th></tr>\n",
        id = M::IDENTIFIER,
        desc = escape(M::DESCRIPTION),
        guid = M::guid(),
        ver = env!("CARGO_PKG_VERSION"),
    );
    for r in rows::<M>() {
        s.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.name),
            r.kind.xml_name(),
            r.causality.xml_name(),
            escape(&r.start),
            escape(&r.depends_on),
            escape(&r.description)
        ));
    }
    s.push_str("</table>\n</body></html>\n");
    s
}
