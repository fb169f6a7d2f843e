//! The SSP reader: loads a system described in SSP 1.0 — a
//! `SystemStructure.ssd` file, or a `.ssp` archive holding one and the FMUs
//! it references — into a [`System`] of FMU components and plain scalar
//! connections, and writes a system back as plain SSP 1.0 ([`write_plain`]).
//!
//! [`load`] reads a subset of SSP 1.0 (an `ssd:System` of FMU components,
//! its own input and output connectors, parameter values inline or in
//! `.ssv` files, and connections) plus one shorthand: a connector name may
//! carry one index range `[a..b]`. Anything
//! outside the subset is an error naming the file, the line and the element.
//! docs/ssp.md describes the subset, the shorthand and what is rejected.

mod lexical;
mod read;
mod shorthand;
mod write;

/// The namespace of SSP 1.0 system structure descriptions (`ssd:`).
pub const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// The namespace of SSP 1.0 common content (`ssc:`).
pub const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// The namespace of SSP 1.0 parameter values (`ssv:`).
pub const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

pub use read::MAX_PARAMETER_FILE_BYTES;
pub use write::{parameter_file, write_plain, write_with_parameter_file};

use crate::unpack::{self, Unpacked};
use std::collections::HashMap;
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A system of FMU components and the scalar connections between them.
///
/// Equality compares everything, including the `line` of each part; to
/// compare two readings of one system written differently, compare them with
/// their lines cleared.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// The `name` of the `ssd:System`.
    pub name: String,
    /// The `name` of the root `ssd:SystemStructureDescription`.
    pub document_name: String,
    /// The file it was loaded from: the .ssd or .ssp, as an absolute path.
    pub source: PathBuf,
    /// The parameter files (`.ssv`) its bindings read, as absolute paths.
    pub parameter_files: Vec<PathBuf>,
    /// The components, in document order.
    pub components: Vec<Component>,
    /// The connections between components, expanded to one per scalar
    /// connector pair, in document order (a range in increasing index order).
    pub connections: Vec<Connection>,
    /// The system's own connectors (`ssd:Connectors` of the `ssd:System`):
    /// inputs, fed from outside the system, and outputs, fed by a component.
    pub connectors: Vec<Connector>,
    /// The connections between the system's connectors and its components'
    /// (an `ssd:Connection` without `startElement` or `endElement`), one
    /// per scalar, in document order.
    pub boundary: Vec<BoundaryConnection>,
    /// `startTime` of the `ssd:DefaultExperiment`.
    pub start_time: Option<f64>,
    /// `stopTime` of the `ssd:DefaultExperiment`.
    pub stop_time: Option<f64>,
    /// For a .ssp: the folder it was extracted to, holding the components'
    /// FMUs; it is deleted when the last clone of the system is dropped.
    pub archive: Option<ExtractedArchive>,
}

/// One `ssd:Component`: an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Unique within the system.
    pub name: String,
    /// The FMU file: absolute, and it existed when the system was loaded.
    pub source: PathBuf,
    /// The `source` attribute as written: a relative URI, resolved against
    /// the .ssd's folder or the .ssp's root.
    pub source_uri: String,
    /// The declared connectors, with index ranges expanded, in document order.
    /// Declaring none is allowed (the FMU's model description has them all);
    /// a component that declares any must declare every connector that a
    /// connection uses.
    pub connectors: Vec<Connector>,
    /// The parameter values to set before initialisation, one per name, in
    /// document order. When several bindings give one name, the later one's
    /// value (and line) replaces the earlier one's, as SSP 1.0 prescribes.
    pub parameters: Vec<Parameter>,
    /// The line of the `ssd:Component` element.
    pub line: usize,
}

/// One declared connector (`ssd:Connector`).
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// A scalar variable name of the FMU, e.g. `ctrl.u[3]`.
    pub name: String,
    pub kind: ConnectorKind,
    /// The declared type (`ssc:Real` ...), if any.
    pub data_type: Option<ScalarType>,
    pub line: usize,
}

/// The `kind` of a connector. Data flows from `Output` to `Input` and from
/// `CalculatedParameter` to `Parameter`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
}

impl ConnectorKind {
    /// The `kind` attribute's value.
    pub fn as_str(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }

    /// Whether data flows out of a connector of this kind.
    pub fn is_source(self) -> bool {
        matches!(
            self,
            ConnectorKind::Output | ConnectorKind::CalculatedParameter
        )
    }

    /// Whether a connection may carry data from `self` to `to`:
    /// output to input, or calculatedParameter to parameter.
    pub fn feeds(self, to: ConnectorKind) -> bool {
        matches!(
            (self, to),
            (ConnectorKind::Output, ConnectorKind::Input)
                | (ConnectorKind::CalculatedParameter, ConnectorKind::Parameter)
        )
    }
}

/// A connector's declared type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScalarType {
    Real,
    Integer,
    Boolean,
    String,
}

impl ScalarType {
    /// The element's local name (`Real` for `ssc:Real`).
    pub fn as_str(self) -> &'static str {
        match self {
            ScalarType::Real => "Real",
            ScalarType::Integer => "Integer",
            ScalarType::Boolean => "Boolean",
            ScalarType::String => "String",
        }
    }
}

/// One parameter value (`ssv:Parameter`), named as the FMU's variable
/// (the binding's `prefix` already prepended).
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: Value,
    /// The line of the `ssv:Parameter` element.
    pub line: usize,
}

/// A parameter value. `Integer` is 32-bit: SSP 1.0 types it `xs:int`, as
/// FMI 2.0's fmi2Integer is.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// One scalar connection, oriented in the direction data flows: from the
/// start (an output or calculatedParameter) to the end (an input or
/// parameter). SSP does not tie direction to start and end, so where the
/// declared kinds show that a connection was written end to start, the
/// reader turns it round; where neither end's kind is declared, data flows
/// from start to end as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
    /// The line of the `ssd:Connection` element it came from.
    pub line: usize,
}

/// A connection across the system's boundary: from a system input to a
/// component input, or from a component output to a system output, as the
/// system connector's kind says.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryConnection {
    /// The system connector's name.
    pub system_connector: String,
    /// The component and its connector at the other end.
    pub element: String,
    pub connector: String,
    /// The line of the `ssd:Connection` element it came from.
    pub line: usize,
}

/// The folder a .ssp archive was extracted to (by [`crate::unpack`]);
/// removed when the last clone is dropped. Two are equal when they are the
/// same folder.
#[derive(Debug, Clone)]
pub struct ExtractedArchive(Arc<Unpacked>);

impl ExtractedArchive {
    pub fn path(&self) -> &Path {
        self.0.path()
    }
}

impl PartialEq for ExtractedArchive {
    fn eq(&self, other: &Self) -> bool {
        self.path() == other.path()
    }
}

/// The names of a system's components, to find the component and the
/// variable that a name `component.variable` means: the longest component
/// name that matches wins (a component name may itself hold dots), and the
/// variable is not empty. The names go into a tree of their `.`-separated
/// segments, so a lookup takes time in proportion to the name's length,
/// whatever the number of components.
pub struct ComponentNames {
    children: HashMap<(usize, String), usize>,
    /// Per node of the tree: the component whose whole name ends there.
    component: Vec<Option<usize>>,
}

impl ComponentNames {
    pub fn new(components: &[Component]) -> Self {
        let mut names = ComponentNames {
            children: HashMap::new(),
            component: vec![None],
        };
        for (i, c) in components.iter().enumerate() {
            let mut node = 0;
            for segment in c.name.split('.') {
                let next = names.component.len();
                node = *names
                    .children
                    .entry((node, segment.to_string()))
                    .or_insert(next);
                if node == next {
                    names.component.push(None);
                }
            }
            // Two components of one name are refused when the system is read.
            names.component[node].get_or_insert(i);
        }
        names
    }

    /// The component and the variable that `full` names.
    pub fn find<'a>(&self, full: &'a str) -> Option<(usize, &'a str)> {
        let mut node = 0;
        let mut found = None;
        let mut rest = full;
        loop {
            let (segment, after) = match rest.split_once('.') {
                Some((segment, after)) => (segment, Some(after)),
                None => (rest, None),
            };
            let Some(&next) = self.children.get(&(node, segment.to_string())) else {
                break found;
            };
            node = next;
            match (after, self.component[node]) {
                (Some(variable), Some(i)) if !variable.is_empty() => found = Some((i, variable)),
                _ => {}
            }
            match after {
                Some(after) => rest = after,
                None => break found,
            }
        }
    }
}

/// The component of `components` and the variable that `full` names, as
/// [`ComponentNames::find`] finds them (for a single name; build the
/// [`ComponentNames`] once for many).
pub fn component_variable<'a>(components: &[Component], full: &'a str) -> Option<(usize, &'a str)> {
    ComponentNames::new(components).find(full)
}

/// Why a system could not be loaded. Displays as
/// `<file>:<line>: <element>: <message>`, leaving out the line and the
/// element when the error has none (a file that cannot be read). A file
/// inside a .ssp is named `archive.ssp!/SystemStructure.ssd`.
#[derive(Debug, Clone, PartialEq)]
pub struct SspError {
    pub file: String,
    pub line: Option<usize>,
    /// The element as written, e.g. `ssd:Connection`.
    pub element: Option<String>,
    pub message: String,
}

impl SspError {
    fn whole_file(file: &Path, message: String) -> Self {
        SspError {
            file: file.display().to_string(),
            line: None,
            element: None,
            message,
        }
    }
}

impl fmt::Display for SspError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(element) = &self.element {
            write!(f, ": {}", crate::text::excerpt(element))?;
        }
        write!(f, ": {}", crate::text::bounded(&self.message))
    }
}

impl std::error::Error for SspError {}

/// The name of the default system structure inside a .ssp archive.
pub const DEFAULT_SSD: &str = "SystemStructure.ssd";

/// Loads the system of a `.ssd` file, or of the `SystemStructure.ssd` of a
/// `.ssp` archive (which is extracted to a temporary folder that lives as
/// long as the returned system, see [`System::archive`]).
pub fn load(path: impl AsRef<Path>) -> Result<System, SspError> {
    let path = path.as_ref();
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let absolute = std::path::absolute(path)
        .map_err(|e| SspError::whole_file(path, format!("cannot resolve the path: {e}")))?;
    match extension.as_deref() {
        Some("ssd") => {
            let folder = absolute
                .parent()
                .expect("an absolute file path has a parent folder");
            let text = read_text(path, &path.display().to_string())?;
            read::read_system(
                &text,
                &read::Document {
                    file: &path.display().to_string(),
                    base: read::Base::Folder(folder),
                    source: &absolute,
                    parameter_files: &Default::default(),
                },
            )
        }
        Some("ssp") => load_archive(path, &absolute),
        _ => Err(SspError::whole_file(
            path,
            "expected a .ssd file or a .ssp archive".into(),
        )),
    }
}

/// The most bytes of an SSD: a thousand times the largest this project
/// writes, and what its element tree can take.
pub const MAX_SSD_BYTES: u64 = 64 << 20;

fn read_text(path: &Path, display: &str) -> Result<String, SspError> {
    use std::io::Read;
    let fail = |line: Option<usize>, message: String| SspError {
        file: display.to_owned(),
        line,
        element: None,
        message,
    };
    let mut bytes = Vec::new();
    fs::File::open(path)
        .and_then(|f| f.take(MAX_SSD_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| fail(None, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > MAX_SSD_BYTES {
        return Err(fail(
            None,
            format!(
                "is larger than {MAX_SSD_BYTES} bytes, more than a system description may have"
            ),
        ));
    }
    crate::xml::decode(&bytes)
        .map(str::to_owned)
        .map_err(|(line, message)| fail(Some(line), message))
}

fn load_archive(path: &Path, absolute: &Path) -> Result<System, SspError> {
    let folder = unpack::unpack(path, DEFAULT_SSD)
        .map_err(|e| SspError::whole_file(path, format!("refusing the archive: {e}")))?;
    let display = format!("{}!/{DEFAULT_SSD}", path.display());
    let text = read_text(&folder.path().join(DEFAULT_SSD), &display)?;
    let mut system = read::read_system(
        &text,
        &read::Document {
            file: &display,
            base: read::Base::Archive(folder.path()),
            source: absolute,
            parameter_files: &Default::default(),
        },
    )?;
    system.archive = Some(ExtractedArchive(Arc::new(folder)));
    Ok(system)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_component_name_that_leaves_a_variable_wins() {
        let components: Vec<Component> = ["a", "a.b", "a.b.c", "z"]
            .iter()
            .map(|name| Component {
                name: name.to_string(),
                source: PathBuf::new(),
                source_uri: String::new(),
                connectors: Vec::new(),
                parameters: Vec::new(),
                line: 0,
            })
            .collect();
        let names = ComponentNames::new(&components);
        // The same answers as trying every name as a prefix, the longest first.
        fn by_prefix<'a>(components: &[Component], full: &'a str) -> Option<(usize, &'a str)> {
            components
                .iter()
                .enumerate()
                .filter_map(|(i, c)| {
                    let variable = full.strip_prefix(c.name.as_str())?.strip_prefix('.')?;
                    (!variable.is_empty()).then_some((i, variable))
                })
                .max_by_key(|&(i, _)| components[i].name.len())
        }
        for full in [
            "a.b.x",
            "a.b",
            "a.b.c.d.e",
            "a.",
            "a",
            "z.x",
            "y.x",
            "a.b.c.",
            "a..b",
            "",
            ".",
            "z.ctrl.u[0]",
        ] {
            assert_eq!(names.find(full), by_prefix(&components, full), "{full:?}");
        }
        assert_eq!(names.find("a.b.c.d.e"), Some((2, "d.e")));
    }
}
