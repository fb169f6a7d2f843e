//! The SSP reader on small systems written here: what it reads, the
//! index-range shorthand against hand-written plain SSP, every rejected
//! construct with its line and element, .ssp archives, and write_plain's
//! round trip. FMU sources are empty placeholder files: the reader only
//! checks that they exist.

use harness::ssp::{
    Component, Connection, Connector, ConnectorKind, Parameter, ScalarType, SspError, System,
    Value, load, write_plain,
};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

const OPEN: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="doc">"#;
const CLOSE: &str = "</ssd:SystemStructureDescription>\n";

/// A folder holding the test's files, with placeholder FMUs.
struct Folder(TempDir);

impl Folder {
    fn new(fmus: &[&str]) -> Self {
        let folder = Folder(tempfile::tempdir().unwrap());
        for fmu in fmus {
            folder.write(fmu, "");
        }
        folder
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.path(name);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(&path, text).unwrap();
        path
    }
}

/// The line (from 1) of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    1 + text
        .lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` is not in the text"))
}

/// `system` with every line set to 0, for comparing readings of one system
/// written in different ways.
fn without_lines(system: &System) -> System {
    let mut s = system.clone();
    for c in &mut s.components {
        c.line = 0;
        c.connectors.iter_mut().for_each(|k| k.line = 0);
        c.parameters.iter_mut().for_each(|p| p.line = 0);
    }
    s.connections.iter_mut().for_each(|c| c.line = 0);
    s.connectors.iter_mut().for_each(|k| k.line = 0);
    s.boundary.iter_mut().for_each(|b| b.line = 0);
    s
}

fn connection(a: &str, x: &str, b: &str, y: &str, line: usize) -> Connection {
    Connection {
        start_element: a.into(),
        start_connector: x.into(),
        end_element: b.into(),
        end_connector: y.into(),
        line,
    }
}

#[test]
fn reads_components_connectors_parameters_and_the_experiment() {
    let folder = Folder::new(&["resources/Gen.fmu", "Plant.fmu"]);
    let text = format!(
        r#"{OPEN}
  <ssd:System name="loop" description="a test">
    <ssd:Elements>
      <ssd:Component name="gen" source="resources/Gen.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="ctrl.u" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="r" kind="input">
            <ssc:Real/>
            <ssd:ConnectorGeometry x="0" y="0.5"/>
          </ssd:Connector>
          <ssd:Connector name="N" kind="parameter"><ssc:Integer/></ssd:Connector>
          <ssd:Connector name="on" kind="input"/>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="first">
                <ssv:Parameters>
                  <ssv:Parameter name="N"><ssv:Integer value="4"/></ssv:Parameter>
                  <ssv:Parameter name="Ts"><ssv:Real value="0.1"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
          <ssd:ParameterBinding prefix="A[">
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="second">
                <ssv:Parameters>
                  <ssv:Parameter name="0]"><ssv:Real value="-1.5E2"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="later">
                <ssv:Parameters>
                  <ssv:Parameter name="N"><ssv:Integer value="7"/></ssv:Parameter>
                  <ssv:Parameter name="trace"><ssv:String value="a &amp; b.txt"/></ssv:Parameter>
                  <ssv:Parameter name="verbose"><ssv:Boolean value="1"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
        <ssd:Annotations>
          <ssc:Annotation type="org.example"><anything xmlns="urn:x"/></ssc:Annotation>
        </ssd:Annotations>
      </ssd:Component>
      <ssd:Component name="plant" source="./Plant.fmu">
        <ssd:ElementGeometry x1="0" y1="0" x2="1" y2="1"/>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="gen" startConnector="ctrl.u" endElement="plant" endConnector="u"/>
      <ssd:Connection startElement="gen" startConnector="r" endElement="plant" endConnector="y"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="12.5"/>
{CLOSE}"#
    );
    let path = folder.write("SystemStructure.ssd", &text);
    let system = load(&path).unwrap();
    let line = |needle| line_of(&text, needle);
    let expected = System {
        name: "loop".into(),
        document_name: "doc".into(),
        source: path.clone(),
        components: vec![
            Component {
                name: "gen".into(),
                source: folder.path("resources/Gen.fmu"),
                source_uri: "resources/Gen.fmu".into(),
                connectors: vec![
                    Connector {
                        name: "ctrl.u".into(),
                        kind: ConnectorKind::Output,
                        data_type: Some(ScalarType::Real),
                        line: line("\"ctrl.u\" kind"),
                    },
                    Connector {
                        name: "r".into(),
                        kind: ConnectorKind::Input,
                        data_type: Some(ScalarType::Real),
                        line: line("\"r\" kind"),
                    },
                    Connector {
                        name: "N".into(),
                        kind: ConnectorKind::Parameter,
                        data_type: Some(ScalarType::Integer),
                        line: line("\"N\" kind"),
                    },
                    Connector {
                        name: "on".into(),
                        kind: ConnectorKind::Input,
                        data_type: None,
                        line: line("\"on\" kind"),
                    },
                ],
                // N keeps its place, with the later binding's value and line.
                parameters: vec![
                    Parameter {
                        name: "N".into(),
                        value: Value::Integer(7),
                        line: line("value=\"7\""),
                    },
                    Parameter {
                        name: "Ts".into(),
                        value: Value::Real(0.1),
                        line: line("\"Ts\""),
                    },
                    Parameter {
                        name: "A[0]".into(),
                        value: Value::Real(-150.0),
                        line: line("\"0]\""),
                    },
                    Parameter {
                        name: "trace".into(),
                        value: Value::String("a & b.txt".into()),
                        line: line("\"trace\""),
                    },
                    Parameter {
                        name: "verbose".into(),
                        value: Value::Boolean(true),
                        line: line("\"verbose\""),
                    },
                ],
                line: line("name=\"gen\""),
            },
            Component {
                name: "plant".into(),
                source: folder.path("Plant.fmu"),
                source_uri: "./Plant.fmu".into(),
                connectors: vec![],
                parameters: vec![],
                line: line("name=\"plant\""),
            },
        ],
        connections: vec![
            connection("gen", "ctrl.u", "plant", "u", line("\"ctrl.u\" endElement")),
            // gen.r is an input: data flows from plant.y, so the reader
            // turns the connection round.
            connection("plant", "y", "gen", "r", line("\"r\" endElement")),
        ],
        connectors: vec![],
        boundary: vec![],
        start_time: Some(0.0),
        stop_time: Some(12.5),
        parameter_files: Vec::new(),
        archive: None,
    };
    assert_eq!(system, expected);
}

/// The connectors and connections of a generator and a network channel,
/// written with the shorthand.
const SHORTHAND: &str = r#"
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="gen" source="gen.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ctrl.stamp" kind="output"><ssc:Integer/></ssd:Connector>
          <ssd:Connector name="ctrl.u[0..2]" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="fwd" source="fwd.fmu">
        <ssd:Connectors>
          <ssd:Connector name="in.stamp" kind="input"/>
          <ssd:Connector name="in.x[0..3]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="out.x[7..8].v" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="comp" source="comp.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="gen" startConnector="ctrl.stamp" endElement="fwd" endConnector="in.stamp"/>
      <ssd:Connection startElement="gen" startConnector="ctrl.u[0..2]" endElement="fwd" endConnector="in.x[1..3]"/>
      <ssd:Connection startElement="comp" startConnector="ctrl.u[3..4]" endElement="fwd" endConnector="out.x[7..8].v"/>
    </ssd:Connections>
  </ssd:System>
"#;

/// The same system in plain SSP 1.0, written out by hand.
const PLAIN: &str = r#"
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="gen" source="gen.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ctrl.stamp" kind="output"><ssc:Integer/></ssd:Connector>
          <ssd:Connector name="ctrl.u[0]" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="ctrl.u[1]" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="ctrl.u[2]" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="fwd" source="fwd.fmu">
        <ssd:Connectors>
          <ssd:Connector name="in.stamp" kind="input"/>
          <ssd:Connector name="in.x[0]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="in.x[1]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="in.x[2]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="in.x[3]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="out.x[7].v" kind="output"/>
          <ssd:Connector name="out.x[8].v" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="comp" source="comp.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="gen" startConnector="ctrl.stamp" endElement="fwd" endConnector="in.stamp"/>
      <ssd:Connection startElement="gen" startConnector="ctrl.u[0]" endElement="fwd" endConnector="in.x[1]"/>
      <ssd:Connection startElement="gen" startConnector="ctrl.u[1]" endElement="fwd" endConnector="in.x[2]"/>
      <ssd:Connection startElement="gen" startConnector="ctrl.u[2]" endElement="fwd" endConnector="in.x[3]"/>
      <ssd:Connection startElement="fwd" startConnector="out.x[7].v" endElement="comp" endConnector="ctrl.u[3]"/>
      <ssd:Connection startElement="fwd" startConnector="out.x[8].v" endElement="comp" endConnector="ctrl.u[4]"/>
    </ssd:Connections>
  </ssd:System>
"#;

#[test]
fn the_shorthand_expands_to_exactly_the_plain_connections() {
    let folder = Folder::new(&["gen.fmu", "fwd.fmu", "comp.fmu"]);
    let shorthand_text = format!("{OPEN}{SHORTHAND}{CLOSE}");
    let shorthand = load(folder.write("short.ssd", &shorthand_text)).unwrap();
    let plain = load(folder.write("plain.ssd", &format!("{OPEN}{PLAIN}{CLOSE}"))).unwrap();
    let mut expanded = without_lines(&shorthand);
    expanded.source = plain.source.clone();
    assert_eq!(expanded, without_lines(&plain));
    // Each expanded connection remembers the element it came from.
    let lines: Vec<usize> = shorthand.connections.iter().map(|c| c.line).collect();
    let stamp = line_of(&shorthand_text, "\"ctrl.stamp\" endElement");
    let packet = line_of(&shorthand_text, "\"ctrl.u[0..2]\" endElement");
    let back = line_of(&shorthand_text, "\"ctrl.u[3..4]\"");
    assert_eq!(lines, [stamp, packet, packet, packet, back, back]);
    let declared = line_of(&shorthand_text, "\"in.x[0..3]\"");
    let fwd = &shorthand.components[1];
    assert!(fwd.connectors[1..5].iter().all(|k| k.line == declared));
}

#[test]
fn a_packet_of_33_signals_is_one_connection_element() {
    let folder = Folder::new(&["gen.fmu", "fwd.fmu"]);
    let text = format!(
        r#"{OPEN}
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="gen" source="gen.fmu"/>
      <ssd:Component name="fwd" source="fwd.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="gen" startConnector="ctrl.u[0..32]" endElement="fwd" endConnector="in.x[0..32]"/>
    </ssd:Connections>
  </ssd:System>
{CLOSE}"#
    );
    let system = load(folder.write("s.ssd", &text)).unwrap();
    let pairs: Vec<(&str, &str)> = system
        .connections
        .iter()
        .map(|c| (c.start_connector.as_str(), c.end_connector.as_str()))
        .collect();
    let names: Vec<(String, String)> = (0..=32)
        .map(|i| (format!("ctrl.u[{i}]"), format!("in.x[{i}]")))
        .collect();
    let expected: Vec<(&str, &str)> = names
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    assert_eq!(pairs, expected);
}

#[test]
fn write_plain_round_trips() {
    let folder = Folder::new(&["gen.fmu", "fwd.fmu", "comp.fmu"]);
    // A system with every kind of value, characters that need escaping, a
    // connection written end to start and the shorthand.
    let text = format!(
        r#"{OPEN}
  <ssd:System name="loop &lt;1&gt;">
    <ssd:Elements>
      <ssd:Component name="gen" source="gen.fmu">
        <ssd:ParameterBindings>
          <ssd:ParameterBinding prefix="p.">
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="set">
                <ssv:Parameters>
                  <ssv:Parameter name="a"><ssv:Real value="0.1"/></ssv:Parameter>
                  <ssv:Parameter name="b"><ssv:Real value="-1e-7"/></ssv:Parameter>
                  <ssv:Parameter name="c"><ssv:Real value="-0"/></ssv:Parameter>
                  <ssv:Parameter name="d"><ssv:Real value="-INF"/></ssv:Parameter>
                  <ssv:Parameter name="e"><ssv:Integer value="-2147483648"/></ssv:Parameter>
                  <ssv:Parameter name="f"><ssv:Boolean value="false"/></ssv:Parameter>
                  <ssv:Parameter name="g"><ssv:String value="say &quot;hi&quot;&#10;&amp; &lt;go&gt;&#9;"/></ssv:Parameter>
                  <ssv:Parameter name="h"><ssv:String value=""/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="fwd" source="fwd.fmu">
        <ssd:Connectors>
          <ssd:Connector name="in.x[0..2]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="flag" kind="output"><ssc:Boolean/></ssd:Connector>
          <ssd:Connector name="label" kind="calculatedParameter"><ssc:String/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="comp" source="comp.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="fwd" startConnector="in.x[0..2]" endElement="gen" endConnector="ctrl.u[0..2]"/>
      <ssd:Connection startElement="fwd" startConnector="flag" endElement="comp" endConnector="flag"/>
      <ssd:Connection startElement="comp" startConnector="name" endElement="fwd" endConnector="label"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment stopTime="100"/>
{CLOSE}"#
    );
    let original = load(folder.write("short.ssd", &text)).unwrap();
    let plain = write_plain(&original);
    assert!(!plain.contains(".."), "the shorthand is expanded:\n{plain}");
    let path = folder.write("plain.ssd", &plain);
    let reread = load(&path).unwrap();
    let mut expected = without_lines(&original);
    expected.source = path;
    assert_eq!(without_lines(&reread), expected, "\n{plain}");
    // The turned-round connections read back as they were written.
    let first = &reread.connections[0];
    assert_eq!(
        (first.start_element.as_str(), first.end_element.as_str()),
        ("gen", "fwd")
    );
    // Writing the plain system again gives the same text.
    assert_eq!(write_plain(&reread), plain);
    // Each expanded connection and connector is on a line of its own.
    let lines: Vec<usize> = reread.connections.iter().map(|c| c.line).collect();
    let distinct: std::collections::BTreeSet<usize> = lines.iter().copied().collect();
    assert_eq!(distinct.len(), lines.len());
}

/// A system with one placeholder per place the rejection cases put a
/// construct; component `a` declares connectors, `b` declares none.
const TEMPLATE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="doc" @root-attributes@>
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="a" source="a.fmu" @component-attributes@>
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x[0..2]" kind="output"/>
          @connectors@
        </ssd:Connectors>
        @component@
      </ssd:Component>
      <ssd:Component name="b" source="b.fmu"/>
      @elements@
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
      @connections@
    </ssd:Connections>
    @system@
  </ssd:System>
  @root@
</ssd:SystemStructureDescription>
"#;

const SLOTS: [&str; 8] = [
    "@root-attributes@",
    "@component-attributes@",
    "@connectors@",
    "@component@",
    "@elements@",
    "@connections@",
    "@system@",
    "@root@",
];

/// The template with `snippet` in `slot` and the other slots empty.
fn with(slot: &str, snippet: &str) -> String {
    assert!(SLOTS.contains(&slot), "{slot}");
    let mut text = TEMPLATE.replace(slot, snippet);
    for other in SLOTS {
        text = text.replace(other, "");
    }
    text
}

/// An inline parameter binding of `parameters`.
fn binding(parameters: &str) -> String {
    format!(
        r#"<ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  {parameters}
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>"#
    )
}

struct Rejection {
    text: String,
    /// Marks the line the error must name: its first line containing this.
    needle: &'static str,
    element: &'static str,
    message: &'static str,
}

fn reject(
    text: String,
    needle: &'static str,
    element: &'static str,
    message: &'static str,
) -> Rejection {
    Rejection {
        text,
        needle,
        element,
        message,
    }
}

fn check_rejection(folder: &Folder, case: &Rejection) {
    let path = folder.write("case.ssd", &case.text);
    let error: SspError = match load(&path) {
        Ok(_) => panic!("accepted:\n{}", case.text),
        Err(e) => e,
    };
    let line = line_of(&case.text, case.needle);
    let context = format!("{error}\n{}", case.text);
    assert_eq!(error.file, path.display().to_string(), "{context}");
    assert_eq!(error.line, Some(line), "{context}");
    assert_eq!(error.element.as_deref(), Some(case.element), "{context}");
    assert!(error.message.contains(case.message), "{context}");
    let prefix = format!("{}:{line}: {}: ", path.display(), case.element);
    assert!(error.to_string().starts_with(&prefix), "{context}");
}

#[test]
fn the_template_itself_is_accepted() {
    let folder = Folder::new(&["a.fmu", "b.fmu"]);
    let system = load(folder.write("ok.ssd", &with("@root@", ""))).unwrap();
    assert_eq!(system.connections, [connection("a", "y", "b", "u", 20)]);
    assert_eq!(line_of(TEMPLATE, "endConnector=\"u\""), 20);
}

#[test]
fn constructs_outside_the_subset_are_rejected_with_their_line_and_element() {
    let folder = Folder::new(&["a.fmu", "b.fmu"]);
    let values = binding(r#"<ssv:Parameter name="k"><ssv:Real value="1"/></ssv:Parameter>"#);
    let cases = [
        reject(
            with(
                "@component@",
                r#"<ssd:ParameterBindings>
          <ssd:ParameterBinding source="resources/a.ssv"/>
        </ssd:ParameterBindings>"#,
            ),
            "resources/a.ssv",
            "ssd:ParameterBinding",
            "parameter file `resources/a.ssv` resolves to",
        ),
        reject(
            with(
                "@component@",
                &values.replace(
                    "</ssd:ParameterValues>",
                    "</ssd:ParameterValues>\n            <ssd:ParameterMapping source=\"m.ssm\"/>",
                ),
            ),
            "<ssd:ParameterMapping",
            "ssd:ParameterMapping",
            "parameter mappings",
        ),
        reject(
            with("@elements@", r#"<ssd:System name="inner"/>"#),
            "\"inner\"",
            "ssd:System",
            "nested systems",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startConnector="in" endElement="b" endConnector="v"/>"#,
            ),
            "\"in\"",
            "ssd:Connection",
            "the system declares no connector `in`",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="y" endConnector="out"/>"#,
            ),
            "\"out\"",
            "ssd:Connection",
            "the system declares no connector `out`",
        ),
        reject(
            with(
                "@system@",
                r#"<ssd:Connectors><ssd:Connector name="k" kind="parameter"/></ssd:Connectors>"#,
            ),
            "\"k\"",
            "ssd:Connector",
            "system connector `k` of kind parameter",
        ),
        reject(
            with(
                "@system@",
                r#"<ssd:Connectors><ssd:Connector name="in" kind="input"/></ssd:Connectors>"#,
            )
            .replace(
                "@connections@",
                "",
            )
            .replace(
                r#"<ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>"#,
                r#"<ssd:Connection startConnector="in" endElement="a" endConnector="y"/>"#,
            ),
            "startConnector=\"in\"",
            "ssd:Connection",
            "the system's `in` to `a.y`: a system input feeds a component input",
        ),
        reject(
            with(
                "@system@",
                &binding(r#"<ssv:Parameter name="c.k"><ssv:Real value="1"/></ssv:Parameter>"#),
            ),
            "<ssd:ParameterBindings>",
            "ssd:ParameterBindings",
            "system parameter `c.k` (line",
        ),
        reject(
            with("@system@", "<ssd:SignalDictionaries/>"),
            "SignalDictionaries",
            "ssd:SignalDictionaries",
            "signal dictionaries",
        ),
        reject(
            with(
                "@elements@",
                r#"<ssd:SignalDictionaryReference name="d" dictionary="bus"/>"#,
            ),
            "SignalDictionaryReference",
            "ssd:SignalDictionaryReference",
            "signal dictionary references",
        ),
        reject(
            with("@root@", "<ssd:Units/>"),
            "<ssd:Units/>",
            "ssd:Units",
            "unit definitions",
        ),
        reject(
            with("@root@", "<ssd:Enumerations/>"),
            "<ssd:Enumerations/>",
            "ssd:Enumerations",
            "enumeration definitions",
        ),
        reject(
            with("@component@", "<ssd:Connectors/>"),
            "<ssd:Connectors/>",
            "ssd:Connectors",
            "may appear only once here (first at line 9)",
        ),
        reject(
            with(
                "@component@",
                "<ssd:ParameterBindings>\n<ssd:ParameterBinding/></ssd:ParameterBindings>",
            ),
            "<ssd:ParameterBinding/>",
            "ssd:ParameterBinding",
            "has no ssd:ParameterValues",
        ),
        reject(
            with(
                "@component@",
                "<ssd:ParameterBindings><ssd:ParameterBinding>\n<ssd:ParameterValues/>\n\
                 </ssd:ParameterBinding></ssd:ParameterBindings>",
            ),
            "<ssd:ParameterValues/>",
            "ssd:ParameterValues",
            "exactly one ssv:ParameterSet",
        ),
        reject(
            with("@component@", "<ssd:Bogus/>"),
            "Bogus",
            "ssd:Bogus",
            "not an SSP 1.0 element of ssd:Component",
        ),
        reject(
            with("@component@", r#"<tool:Extra xmlns:tool="urn:tool"/>"#),
            "tool:Extra",
            "tool:Extra",
            "in namespace urn:tool",
        ),
        reject(
            with(
                "@connectors@",
                r#"<ssd:Connector name="e" kind="output"><ssc:Enumeration name="E"/></ssd:Connector>"#,
            ),
            "\"e\"",
            "ssc:Enumeration",
            "enumeration connectors",
        ),
        reject(
            with(
                "@connectors@",
                r#"<ssd:Connector name="m" kind="output"><ssc:Real unit="m"/></ssd:Connector>"#,
            ),
            "\"m\"",
            "ssc:Real",
            "units",
        ),
        reject(
            with(
                "@connectors@",
                r#"<ssd:Connector name="t" kind="output"><ssc:Integer>
            <ssc:Real description="inner"/>
          </ssc:Integer></ssd:Connector>"#,
            ),
            "\"inner\"",
            "ssc:Real",
            "not an SSP 1.0 element of ssc:Integer",
        ),
        reject(
            with(
                "@component@",
                &binding(
                    r#"<ssv:Parameter name="k"><ssv:Real value="1"><ssv:Annotations/></ssv:Real></ssv:Parameter>"#,
                ),
            ),
            "<ssv:Annotations/>",
            "ssv:Annotations",
            "not an SSP 1.0 element of ssv:Real",
        ),
        reject(
            with("@connectors@", r#"<ssd:Connector name="io" kind="inout"/>"#),
            "\"io\"",
            "ssd:Connector",
            "inout",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="x[0]" endElement="b" endConnector="g">
        <ssc:LinearTransformation factor="2"/>
      </ssd:Connection>"#,
            ),
            "LinearTransformation",
            "ssc:LinearTransformation",
            "transformations",
        ),
        reject(
            with(
                "@component-attributes@",
                "type=\"application/x-ssp-definition\"",
            ),
            "name=\"a\"",
            "ssd:Component",
            "component type `application/x-ssp-definition`",
        ),
        reject(
            with("@component-attributes@", "implementation=\"ModelExchange\""),
            "name=\"a\"",
            "ssd:Component",
            "co-simulation",
        ),
        reject(
            with("@component-attributes@", "colour=\"red\""),
            "name=\"a\"",
            "ssd:Component",
            "`colour` is not an SSP 1.0 attribute",
        ),
        reject(
            with("@elements@", "stray text"),
            "stray text",
            "ssd:Elements",
            "text is not allowed",
        ),
        reject(
            with("@root@", "").replace("version=\"1.0\" name", "version=\"2.0\" name"),
            "<ssd:SystemStructureDescription",
            "ssd:SystemStructureDescription",
            "version `2.0` is not SSP 1.0",
        ),
        reject(
            with("@root@", "").replace(
                "\"http://ssp-standard.org/SSP1/SystemStructureDescription\"",
                "\"http://example.org/other\"",
            ),
            "<ssd:SystemStructureDescription",
            "ssd:SystemStructureDescription",
            "must be SystemStructureDescription in namespace",
        ),
        reject(
            with("@elements@", r#"<ssd:Component source="b.fmu"/>"#),
            "<ssd:Component source=\"b.fmu\"/>",
            "ssd:Component",
            "`name` is missing",
        ),
        reject(
            with(
                "@root@",
                r#"<ssd:DefaultExperiment startTime="10" stopTime="1"/>"#,
            ),
            "DefaultExperiment",
            "ssd:DefaultExperiment",
            "before startTime",
        ),
        reject(
            with("@root@", r#"<ssd:DefaultExperiment stopTime="ten"/>"#),
            "DefaultExperiment",
            "ssd:DefaultExperiment",
            "`ten` is not a number",
        ),
    ];
    for case in &cases {
        check_rejection(&folder, case);
    }
}

#[test]
fn inconsistent_systems_are_rejected_with_their_line_and_element() {
    let folder = Folder::new(&["a.fmu", "b.fmu"]);
    let parameter = |element: &str, value: &str| {
        binding(&format!(
            r#"<ssv:Parameter name="k"><ssv:{element} value="{value}"/></ssv:Parameter>"#
        ))
    };
    let cases = [
        reject(
            with("@elements@", r#"<ssd:Component name="b" source="a.fmu"/>"#),
            "name=\"b\" source=\"a.fmu\"",
            "ssd:Component",
            "component name `b` is already used by the component at line 16",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="y" endElement="c" endConnector="u"/>"#,
            ),
            "endElement=\"c\"",
            "ssd:Connection",
            "no component is named `c`",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="x[1]" endElement="b" endConnector="u"/>"#,
            ),
            "\"x[1]\"",
            "ssd:Connection",
            "`b.u` is already connected at line 20",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="x[0..2]" endElement="b" endConnector="w[0..1]"/>"#,
            ),
            "endConnector=\"w[0..1]\"",
            "ssd:Connection",
            "stands for 3 connectors but `endConnector` `w[0..1]` for 2",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="x[0..2]" endElement="b" endConnector="w"/>"#,
            ),
            "endConnector=\"w\"",
            "ssd:Connection",
            "for 1",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="x[2..0]" endElement="b" endConnector="w[0..2]"/>"#,
            ),
            "\"x[2..0]\"",
            "ssd:Connection",
            "is empty",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="z" endElement="b" endConnector="w"/>"#,
            ),
            "startConnector=\"z\"",
            "ssd:Connection",
            "component `a` declares no connector `z`",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="x[0..3]" endElement="b" endConnector="w[0..3]"/>"#,
            ),
            "\"x[0..3]\"",
            "ssd:Connection",
            "declares no connector `x[3]`",
        ),
        reject(
            with(
                "@connections@",
                r#"<ssd:Connection startElement="a" startConnector="y" endElement="a" endConnector="x[0]"/>"#,
            ),
            "endConnector=\"x[0]\"",
            "ssd:Connection",
            "a output cannot be connected to a output",
        ),
        reject(
            with(
                "@connectors@",
                r#"<ssd:Connector name="x[2]" kind="output"/>"#,
            ),
            "name=\"x[2]\"",
            "ssd:Connector",
            "connector `x[2]` is already declared at line 11",
        ),
        reject(
            with(
                "@connectors@",
                r#"<ssd:Connector name="v[0..1][0..1]" kind="input"/>"#,
            ),
            "v[0..1]",
            "ssd:Connector",
            "only one index range",
        ),
        reject(
            with("@component@", &parameter("Real", "1,5")),
            "value=\"1,5\"",
            "ssv:Real",
            "value `1,5` is not a number",
        ),
        reject(
            with("@component@", &parameter("Integer", "1.5")),
            "value=\"1.5\"",
            "ssv:Integer",
            "not a 32-bit integer",
        ),
        reject(
            with("@component@", &parameter("Integer", "3000000000")),
            "value=\"3000000000\"",
            "ssv:Integer",
            "not a 32-bit integer",
        ),
        reject(
            with("@component@", &parameter("Boolean", "yes")),
            "value=\"yes\"",
            "ssv:Boolean",
            "not true, false, 1 or 0",
        ),
        reject(
            with("@component@", &binding(r#"<ssv:Parameter name="k"/>"#)),
            "<ssv:Parameter name=\"k\"/>",
            "ssv:Parameter",
            "has no ssv:Real",
        ),
        reject(
            with(
                "@component@",
                &binding(
                    r#"<ssv:Parameter name="k"><ssv:Real value="1"/></ssv:Parameter>
                  <ssv:Parameter name="k"><ssv:Real value="2"/></ssv:Parameter>"#,
                ),
            ),
            "value=\"2\"",
            "ssv:Parameter",
            "parameter `k` is already given at line",
        ),
        reject(
            with(
                "@component@",
                &binding(r#"<ssv:Parameter name="A[0..8]"><ssv:Real value="1"/></ssv:Parameter>"#),
            ),
            "A[0..8]",
            "ssv:Parameter",
            "connector names only",
        ),
        reject(
            with(
                "@elements@",
                r#"<ssd:Component name="c" source="resources/c.fmu"/>"#,
            ),
            "resources/c.fmu",
            "ssd:Component",
            "component `c`: source `resources/c.fmu` resolves to",
        ),
        reject(
            with(
                "@elements@",
                r#"<ssd:Component name="c" source="file:///tmp/c.fmu"/>"#,
            ),
            "file:///tmp/c.fmu",
            "ssd:Component",
            "absolute URI",
        ),
    ];
    for case in &cases {
        check_rejection(&folder, case);
    }
    assert_eq!(line_of(TEMPLATE, "name=\"b\""), 16);
    assert_eq!(line_of(TEMPLATE, "name=\"x[0..2]\""), 11);
    assert_eq!(line_of(TEMPLATE, "<ssd:Connectors>"), 9);
}

#[test]
fn malformed_xml_names_the_line_of_the_fault() {
    let folder = Folder::new(&["a.fmu", "b.fmu"]);
    let text = with(
        "@elements@",
        "<ssd:Component name=\"c\" source=\"a.fmu\">\n      </ssd:Elements>",
    );
    let path = folder.write("bad.ssd", &text);
    let error = load(&path).unwrap_err();
    assert_eq!(
        error.line,
        Some(line_of(&text, "</ssd:Elements>")),
        "{error}"
    );
    // The element left open where the reader stopped.
    assert_eq!(error.element.as_deref(), Some("ssd:Component"));
    assert!(error.message.contains("not well-formed"), "{error}");
}

#[test]
fn files_that_cannot_be_read_are_named() {
    let folder = Folder::new(&[]);
    let missing = folder.path("missing.ssd");
    let error = load(&missing).unwrap_err();
    assert_eq!((error.line, error.element.as_deref()), (None, None));
    assert!(
        error
            .to_string()
            .starts_with(&format!("{}: cannot read", missing.display()))
    );
    let other = folder.write("system.xml", "<x/>");
    assert!(
        load(&other)
            .unwrap_err()
            .message
            .contains(".ssd file or a .ssp archive")
    );
    let not_zip = folder.write("system.ssp", "not a zip");
    assert!(
        load(&not_zip)
            .unwrap_err()
            .message
            .contains("not a ZIP archive")
    );
}

/// Writes a .ssp holding `entries` (name, contents).
fn write_ssp(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

fn archived_system(gen_source: &str) -> String {
    format!(
        r#"{OPEN}
  <ssd:System name="packed">
    <ssd:Elements>
      <ssd:Component name="gen" source="{gen_source}"/>
      <ssd:Component name="plant" source="resources/Plant.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="gen" startConnector="ctrl.u[0..1]" endElement="plant" endConnector="u[0..1]"/>
    </ssd:Connections>
  </ssd:System>
{CLOSE}"#
    )
}

#[test]
fn ssp_archives_resolve_sources_inside_the_archive() {
    let folder = Folder::new(&[]);
    let ssp = folder.path("loop.ssp");
    let ssd = archived_system("resources/Gen%20v2.fmu");
    write_ssp(
        &ssp,
        &[
            ("SystemStructure.ssd", ssd.as_bytes()),
            ("resources/Gen v2.fmu", b"generator"),
            ("resources/Plant.fmu", b"plant"),
            ("documentation/index.html", b"<html/>"),
        ],
    );
    let system = load(&ssp).unwrap();
    assert_eq!(system.source, ssp);
    let extracted = system
        .archive
        .clone()
        .expect("an extracted archive")
        .path()
        .to_path_buf();
    let sources: Vec<&Path> = system
        .components
        .iter()
        .map(|c| c.source.as_path())
        .collect();
    assert_eq!(
        sources,
        [
            extracted.join("resources/Gen v2.fmu"),
            extracted.join("resources/Plant.fmu")
        ]
    );
    assert_eq!(fs::read(sources[0]).unwrap(), b"generator");
    assert_eq!(fs::read(sources[1]).unwrap(), b"plant");
    assert_eq!(system.connections.len(), 2);
    // The extracted files live as long as some clone of the system does.
    let copy = system.clone();
    drop(system);
    assert!(extracted.join("resources/Plant.fmu").is_file());
    drop(copy);
    assert!(!extracted.exists());
}

#[test]
fn ssp_archives_without_their_parts_are_rejected() {
    let folder = Folder::new(&["outside.fmu"]);
    let ssp = folder.path("loop.ssp");
    let display = format!("{}!/SystemStructure.ssd", ssp.display());
    for (source, message) in [
        ("resources/Gen.fmu", "is not a file in the .ssp archive"),
        ("../outside.fmu", "leaves the .ssp archive"),
    ] {
        let ssd = archived_system(source);
        write_ssp(
            &ssp,
            &[
                ("SystemStructure.ssd", ssd.as_bytes()),
                ("resources/Plant.fmu", b"plant"),
            ],
        );
        let error = load(&ssp).unwrap_err();
        assert_eq!(error.file, display);
        assert_eq!(error.line, Some(line_of(&ssd, "name=\"gen\"")), "{error}");
        assert_eq!(error.element.as_deref(), Some("ssd:Component"));
        assert!(error.message.contains(message), "{error}");
    }
    write_ssp(&ssp, &[("Other.ssd", archived_system("x.fmu").as_bytes())]);
    let error = load(&ssp).unwrap_err();
    assert_eq!(error.file, ssp.display().to_string());
    assert!(error.message.contains("no SystemStructure.ssd"), "{error}");
}

/// A system with its own input and output connectors (one connection
/// written from end to start), and parameters in a `.ssv` file bound by the
/// system, which win over the component's inline value.
fn system_with_boundary(ssv: &str) -> String {
    format!(
        r#"{OPEN}
  <ssd:System name="open">
    <ssd:Connectors>
      <ssd:Connector name="r" kind="input"><ssc:Real/></ssd:Connector>
      <ssd:Connector name="y" kind="output"/>
    </ssd:Connectors>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="{ssv}"/>
    </ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="gen" source="gen.fmu">
        <ssd:Connectors>
          <ssd:Connector name="r" kind="input"/>
          <ssd:Connector name="u" kind="output"/>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="own">
                <ssv:Parameters>
                  <ssv:Parameter name="Ts"><ssv:Real value="2"/></ssv:Parameter>
                  <ssv:Parameter name="N"><ssv:Integer value="3"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="gen.2" source="gen.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startConnector="r" endElement="gen" endConnector="r"/>
      <ssd:Connection startConnector="y" endElement="gen" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
{CLOSE}"#
    )
}

const SYSTEM_PARAMETERS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="all">
  <ssv:Parameters>
    <ssv:Parameter name="gen.Ts"><ssv:Real value="0.5"/></ssv:Parameter>
    <ssv:Parameter name="gen.2.Ts"><ssv:Real value="0.25"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#;

#[test]
fn system_connectors_and_parameter_files_are_read() {
    use harness::ssp::{BoundaryConnection, parameter_file, write_with_parameter_file};
    let folder = Folder::new(&["gen.fmu"]);
    folder.write("resources/all.ssv", SYSTEM_PARAMETERS);
    let text = system_with_boundary("resources/all.ssv");
    let system = load(folder.write("open.ssd", &text)).unwrap();
    assert_eq!(
        system.parameter_files,
        [folder.path("resources/all.ssv")],
        "the files a system reads are known, so no result may overwrite them"
    );
    let kinds: Vec<(&str, ConnectorKind)> = system
        .connectors
        .iter()
        .map(|c| (c.name.as_str(), c.kind))
        .collect();
    assert_eq!(
        kinds,
        [("r", ConnectorKind::Input), ("y", ConnectorKind::Output)]
    );
    let boundary = |system_connector: &str, connector: &str, needle: &str| BoundaryConnection {
        system_connector: system_connector.into(),
        element: "gen".into(),
        connector: connector.into(),
        line: line_of(&text, needle),
    };
    assert_eq!(
        system.boundary,
        [
            boundary("r", "r", "startConnector=\"r\""),
            boundary("y", "u", "startConnector=\"y\"")
        ]
    );
    assert!(system.connections.is_empty());
    // The system's binding wins over the component's own; the longest
    // component name that matches is the one meant.
    let values = |i: usize| -> Vec<(String, Value)> {
        system.components[i]
            .parameters
            .iter()
            .map(|p| (p.name.clone(), p.value.clone()))
            .collect()
    };
    assert_eq!(
        values(0),
        [
            ("Ts".into(), Value::Real(0.5)),
            ("N".into(), Value::Integer(3))
        ]
    );
    assert_eq!(values(1), [("Ts".into(), Value::Real(0.25))]);

    // Written with a parameter file, it reads back the same.
    folder.write("resources/written.ssv", &parameter_file(&system));
    let written = folder.write(
        "written.ssd",
        &write_with_parameter_file(&system, "resources/written.ssv"),
    );
    let reread = load(&written).unwrap();
    let mut expected = without_lines(&system);
    expected.parameter_files = vec![folder.path("resources/written.ssv")];
    expected.source = written;
    assert_eq!(without_lines(&reread), expected);
}

#[test]
fn parameter_files_are_checked_and_named_in_errors() {
    let folder = Folder::new(&["gen.fmu"]);
    let text = system_with_boundary("resources/all.ssv");
    let ssd = folder.write("open.ssd", &text);
    let ssv = folder.write("resources/all.ssv", SYSTEM_PARAMETERS);
    for (contents, line, message) in [
        (
            SYSTEM_PARAMETERS.replace("0.25", "fast"),
            Some(6),
            "value `fast` is not a number",
        ),
        (
            SYSTEM_PARAMETERS.replace("ssv:ParameterSet", "ssv:Parameters"),
            Some(2),
            "the root element must be ParameterSet",
        ),
        (
            SYSTEM_PARAMETERS.replace("gen.2.Ts", "plant.Ts"),
            None,
            "system parameter `plant.Ts` (line 6) names no component",
        ),
    ] {
        fs::write(&ssv, &contents).unwrap();
        let error = load(&ssd).unwrap_err();
        match line {
            Some(line) => {
                assert_eq!(error.file, ssv.display().to_string(), "{error}");
                assert_eq!(error.line, Some(line), "{error}");
            }
            None => assert_eq!(error.file, ssd.display().to_string(), "{error}"),
        }
        assert!(error.message.contains(message), "{error}");
    }
    // Too large a file is refused before it is parsed.
    let big = fs::File::create(&ssv).unwrap();
    big.set_len(harness::ssp::MAX_PARAMETER_FILE_BYTES + 1)
        .unwrap();
    let error = load(&ssd).unwrap_err();
    assert!(error.message.contains("larger than"), "{error}");
    assert_eq!(error.line, None);
}
