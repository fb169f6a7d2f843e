//! `write_plain`: a [`System`] as plain SSP 1.0, without the shorthand, so
//! that any SSP tool can read it.

use super::lexical::format_double;
use super::read::FMU_TYPE;
use super::{Connector, ConnectorKind, System, Value};
use super::{SSC, SSD, SSV};

/// Indented XML text, escaped for attribute values.
struct Xml {
    text: String,
    depth: usize,
}

impl Xml {
    fn tag(&mut self, name: &str, attributes: &[(&str, &str)], end: &str) {
        self.text.push_str(&"  ".repeat(self.depth));
        self.text.push('<');
        self.text.push_str(name);
        for (key, value) in attributes {
            self.text.push_str(&format!(" {key}=\"{}\"", escape(value)));
        }
        self.text.push_str(end);
        self.text.push('\n');
    }

    fn empty(&mut self, name: &str, attributes: &[(&str, &str)]) {
        self.tag(name, attributes, "/>");
    }

    fn open(&mut self, name: &str, attributes: &[(&str, &str)]) {
        self.tag(name, attributes, ">");
        self.depth += 1;
    }

    fn close(&mut self, name: &str) {
        self.depth -= 1;
        self.text.push_str(&"  ".repeat(self.depth));
        self.text.push_str(&format!("</{name}>\n"));
    }
}

/// Escapes an attribute value so that an XML reader gives back exactly
/// `value`: besides the markup characters, tabs and line breaks become
/// character references, which attribute normalisation leaves alone.
fn escape(value: &str) -> String {
    let mut escaped = String::with_capacity(value.len());
    for c in value.chars() {
        match c {
            '&' => escaped.push_str("&amp;"),
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '"' => escaped.push_str("&quot;"),
            '\t' => escaped.push_str("&#9;"),
            '\n' => escaped.push_str("&#10;"),
            '\r' => escaped.push_str("&#13;"),
            c => escaped.push(c),
        }
    }
    escaped
}

/// Where [`write`] puts the parameter values.
#[derive(Clone, Copy)]
enum Parameters<'a> {
    /// One inline binding per component.
    Inline,
    /// One binding of the system to the `.ssv` file at this URI, which
    /// [`parameter_file`] writes.
    File(&'a str),
}

/// The system as a plain SSP 1.0 `SystemStructure.ssd`: every connector
/// and connection scalar, one parameter binding per component holding its
/// parameters with their final values. Component sources are written as
/// they were read (`source_uri`), relative to the original .ssd's folder or
/// the .ssp's root, so the text belongs there. Reading it back with
/// [`load`](super::load) gives the same system, except for the lines.
pub fn write_plain(system: &System) -> String {
    write(system, Parameters::Inline)
}

/// [`write_plain`], but with every parameter value in the `.ssv` file at
/// `uri` (relative to the SSD), bound by the system: the file is
/// [`parameter_file`]`(system)`.
pub fn write_with_parameter_file(system: &System, uri: &str) -> String {
    write(system, Parameters::File(uri))
}

/// The SSP 1.0 parameter file (`.ssv`) of every component's parameter
/// values, each named `component.variable`, as a binding of the system
/// names them.
pub fn parameter_file(system: &System) -> String {
    let mut x = Xml {
        text: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
        depth: 0,
    };
    let parameters = system.components.iter().flat_map(|c| {
        c.parameters
            .iter()
            .map(move |p| (format!("{}.{}", c.name, p.name), &p.value))
    });
    parameter_set(
        &mut x,
        &[
            ("xmlns:ssv", SSV),
            ("version", "1.0"),
            ("name", &system.name),
        ],
        parameters,
    );
    x.text
}

/// An `ssv:ParameterSet` with `attributes` and the named values.
fn parameter_set<'v>(
    x: &mut Xml,
    attributes: &[(&str, &str)],
    parameters: impl Iterator<Item = (String, &'v Value)>,
) {
    x.open("ssv:ParameterSet", attributes);
    x.open("ssv:Parameters", &[]);
    for (name, value) in parameters {
        let (element, text) = match value {
            Value::Real(v) => ("ssv:Real", format_double(*v)),
            Value::Integer(v) => ("ssv:Integer", v.to_string()),
            Value::Boolean(v) => ("ssv:Boolean", v.to_string()),
            Value::String(v) => ("ssv:String", v.clone()),
        };
        x.open("ssv:Parameter", &[("name", &name)]);
        x.empty(element, &[("value", &text)]);
        x.close("ssv:Parameter");
    }
    x.close("ssv:Parameters");
    x.close("ssv:ParameterSet");
}

/// `ssd:Connectors` holding `connectors`, if there are any.
fn connectors(x: &mut Xml, connectors: &[Connector]) {
    if connectors.is_empty() {
        return;
    }
    x.open("ssd:Connectors", &[]);
    for connector in connectors {
        let attributes = [
            ("name", connector.name.as_str()),
            ("kind", connector.kind.as_str()),
        ];
        match connector.data_type {
            Some(t) => {
                x.open("ssd:Connector", &attributes);
                x.empty(&format!("ssc:{}", t.as_str()), &[]);
                x.close("ssd:Connector");
            }
            None => x.empty("ssd:Connector", &attributes),
        }
    }
    x.close("ssd:Connectors");
}

fn write(system: &System, parameters: Parameters) -> String {
    let mut x = Xml {
        text: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
        depth: 0,
    };
    x.open(
        "ssd:SystemStructureDescription",
        &[
            ("xmlns:ssd", SSD),
            ("xmlns:ssc", SSC),
            ("xmlns:ssv", SSV),
            ("version", "1.0"),
            ("name", &system.document_name),
        ],
    );
    x.open("ssd:System", &[("name", &system.name)]);
    // The order of SSP 1.0's schema: Connectors, ParameterBindings,
    // Elements, Connections.
    connectors(&mut x, &system.connectors);
    let has_parameters = system.components.iter().any(|c| !c.parameters.is_empty());
    if let (Parameters::File(uri), true) = (parameters, has_parameters) {
        x.open("ssd:ParameterBindings", &[]);
        x.empty("ssd:ParameterBinding", &[("source", uri)]);
        x.close("ssd:ParameterBindings");
    }
    if !system.components.is_empty() {
        x.open("ssd:Elements", &[]);
        for component in &system.components {
            let attributes = [
                ("name", component.name.as_str()),
                ("type", FMU_TYPE),
                ("source", &component.source_uri),
            ];
            let inline =
                matches!(parameters, Parameters::Inline) && !component.parameters.is_empty();
            if component.connectors.is_empty() && !inline {
                x.empty("ssd:Component", &attributes);
                continue;
            }
            x.open("ssd:Component", &attributes);
            connectors(&mut x, &component.connectors);
            if inline {
                x.open("ssd:ParameterBindings", &[]);
                x.open("ssd:ParameterBinding", &[]);
                x.open("ssd:ParameterValues", &[]);
                parameter_set(
                    &mut x,
                    &[("version", "1.0"), ("name", &component.name)],
                    component
                        .parameters
                        .iter()
                        .map(|p| (p.name.clone(), &p.value)),
                );
                x.close("ssd:ParameterValues");
                x.close("ssd:ParameterBinding");
                x.close("ssd:ParameterBindings");
            }
            x.close("ssd:Component");
        }
        x.close("ssd:Elements");
    }
    if !system.connections.is_empty() || !system.boundary.is_empty() {
        x.open("ssd:Connections", &[]);
        for c in &system.connections {
            x.empty(
                "ssd:Connection",
                &[
                    ("startElement", &c.start_element),
                    ("startConnector", &c.start_connector),
                    ("endElement", &c.end_element),
                    ("endConnector", &c.end_connector),
                ],
            );
        }
        // The system's side names no element; data flows from start to end.
        for b in &system.boundary {
            let is_input = system
                .connectors
                .iter()
                .any(|c| c.name == b.system_connector && c.kind == ConnectorKind::Input);
            let attributes: [(&str, &str); 3] = if is_input {
                [
                    ("startConnector", &b.system_connector),
                    ("endElement", &b.element),
                    ("endConnector", &b.connector),
                ]
            } else {
                [
                    ("startElement", &b.element),
                    ("startConnector", &b.connector),
                    ("endConnector", &b.system_connector),
                ]
            };
            x.empty("ssd:Connection", &attributes);
        }
        x.close("ssd:Connections");
    }
    x.close("ssd:System");
    if system.start_time.is_some() || system.stop_time.is_some() {
        let start = system.start_time.map(format_double);
        let stop = system.stop_time.map(format_double);
        let attributes: Vec<(&str, &str)> = [("startTime", &start), ("stopTime", &stop)]
            .into_iter()
            .filter_map(|(key, value)| value.as_deref().map(|v| (key, v)))
            .collect();
        x.empty("ssd:DefaultExperiment", &attributes);
    }
    x.close("ssd:SystemStructureDescription");
    x.text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xml::parse;

    #[test]
    fn escaped_values_read_back_unchanged() {
        let value = "a<b>&\"c\"\td\r\ne 'f' ä";
        let text = format!("<r v=\"{}\"/>", escape(value));
        assert_eq!(parse(&text).unwrap().attribute("v"), Some(value));
    }
}
