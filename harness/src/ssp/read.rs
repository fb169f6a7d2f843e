//! Reads an SSD's element tree as a [`System`], checking the supported
//! subset of SSP 1.0 (docs/ssp.md): every element and attribute is either
//! read, ignored because it only concerns presentation (annotations,
//! geometry, `id`, `description`, authoring metadata), or rejected.

use super::lexical::{is_ssp1_version, parse_bool, parse_double, parse_int};
use super::shorthand::{MAX_EXPANDED, count, expand, has_range};
use super::{
    BoundaryConnection, Component, Connection, Connector, ConnectorKind, Parameter, ScalarType,
    SspError, System, Value,
};
use super::{SSC, SSD, SSV};
use crate::text::{excerpt, number};
use crate::xml::{self, Element};
use std::cell::RefCell;
use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The only component type read: an FMU.
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
/// The only parameter binding type: an SSP parameter set.
const PARAMETER_SET_TYPE: &str = "application/x-ssp-parameter-set";
/// Attributes every SSP element may carry; they do not change the system.
const BASE_ATTRIBUTES: [&str; 2] = ["id", "description"];
/// The authoring metadata of the root element and of parameter sets.
const TOP_LEVEL_METADATA: [&str; 6] = [
    "author",
    "fileversion",
    "copyright",
    "license",
    "generationTool",
    "generationDateAndTime",
];

/// The largest `.ssv` parameter file read: far beyond any parameter set
/// (a million parameters take some 100 MB of XML).
pub const MAX_PARAMETER_FILE_BYTES: u64 = 256 << 20;

/// The most components of a system: each is an FMU instance, and a run
/// calls each at every communication point.
pub const MAX_COMPONENTS: usize = 100_000;

/// Where component sources are resolved.
#[derive(Clone, Copy)]
pub enum Base<'a> {
    /// The folder of a .ssd on disk; `..` may leave it.
    Folder(&'a Path),
    /// The root of an extracted .ssp; sources must stay inside it.
    Archive(&'a Path),
}

/// The document being read.
pub struct Document<'a> {
    /// The file as error messages name it.
    pub file: &'a str,
    pub base: Base<'a>,
    /// [`System::source`].
    pub source: &'a Path,
    /// The parameter files read so far ([`System::parameter_files`]).
    pub parameter_files: &'a RefCell<Vec<PathBuf>>,
}

type Result<T> = std::result::Result<T, SspError>;

/// Reads the SSD `text`.
pub fn read_system(text: &str, doc: &Document) -> Result<System> {
    let root = xml::parse(text).map_err(|e| SspError {
        file: doc.file.to_owned(),
        line: Some(e.line),
        element: e.element,
        message: e.message,
    })?;
    doc.root(&root)
}

impl Document<'_> {
    /// Keeps `child` in `slot`, an element that may appear once.
    fn once<'e>(&self, slot: &mut Option<&'e Element>, child: &'e Element) -> Result<()> {
        match slot {
            Some(first) => Err(self.error(
                child,
                format!("may appear only once here (first at line {})", first.line),
            )),
            None => {
                *slot = Some(child);
                Ok(())
            }
        }
    }

    fn error(&self, e: &Element, message: impl Into<String>) -> SspError {
        self.error_at(e, e.line, message)
    }

    fn error_at(&self, e: &Element, line: usize, message: impl Into<String>) -> SspError {
        SspError {
            file: self.file.to_owned(),
            line: Some(line),
            element: Some(e.qname.to_string()),
            message: message.into(),
        }
    }

    /// A valid SSP 1.0 element that this reader does not support.
    fn unsupported(&self, e: &Element, why: &str) -> SspError {
        self.error(e, format!("not supported: {why} (see docs/ssp.md)"))
    }

    /// An element that SSP 1.0 does not allow in `parent`.
    fn unexpected(&self, e: &Element, parent: &Element) -> SspError {
        let namespace = if e.ns.is_empty() {
            "no namespace".to_owned()
        } else {
            format!("namespace {}", excerpt(&e.ns))
        };
        self.error(
            e,
            format!(
                "not an SSP 1.0 element of {} (found `{}` in {namespace})",
                excerpt(&parent.qname),
                excerpt(&e.local)
            ),
        )
    }

    /// Checks that `e` holds no text and no attributes beyond `allowed`
    /// and [`BASE_ATTRIBUTES`].
    fn check(&self, e: &Element, allowed: &[&str]) -> Result<()> {
        for name in e.attributes.iter().map(|a| &a.name) {
            if !allowed.contains(&name.as_ref()) && !BASE_ATTRIBUTES.contains(&name.as_ref()) {
                return Err(self.error(
                    e,
                    format!(
                        "`{}` is not an SSP 1.0 attribute of this element",
                        excerpt(name)
                    ),
                ));
            }
        }
        match e.text_line {
            Some(line) => Err(self.error_at(e, line, "text is not allowed in this element")),
            None => Ok(()),
        }
    }

    /// [`check`](Self::check) for an element whose content SSP 1.0 leaves empty.
    fn check_leaf(&self, e: &Element, allowed: &[&str]) -> Result<()> {
        self.check(e, allowed)?;
        match e.children.first() {
            Some(child) => Err(self.unexpected(child, e)),
            None => Ok(()),
        }
    }

    fn required<'e>(&self, e: &'e Element, name: &str) -> Result<&'e str> {
        e.attribute(name)
            .ok_or_else(|| self.error(e, format!("the required attribute `{name}` is missing")))
    }

    fn check_version(&self, e: &Element) -> Result<()> {
        let version = self.required(e, "version")?;
        if is_ssp1_version(version) {
            Ok(())
        } else {
            Err(self.error(
                e,
                format!(
                    "version `{}` is not SSP 1.0 (expected `1.0`)",
                    excerpt(version)
                ),
            ))
        }
    }

    fn double(&self, e: &Element, attribute: &str) -> Result<Option<f64>> {
        e.attribute(attribute)
            .map(|text| {
                parse_double(text).ok_or_else(|| {
                    self.error(
                        e,
                        format!(
                            "`{attribute}`: `{}` is not a number (xs:double)",
                            excerpt(text)
                        ),
                    )
                })
            })
            .transpose()
    }

    /// `ssd:SystemStructureDescription`.
    fn root(&self, root: &Element) -> Result<System> {
        if (root.ns.as_ref(), root.local.as_ref()) != (SSD, "SystemStructureDescription") {
            return Err(self.error(
                root,
                format!(
                    "the root element must be SystemStructureDescription in namespace {SSD}, \
                     not `{}` in {}",
                    excerpt(&root.local),
                    if root.ns.is_empty() {
                        "no namespace".into()
                    } else {
                        excerpt(&root.ns)
                    }
                ),
            ));
        }
        let allowed: Vec<&str> = ["version", "name"]
            .into_iter()
            .chain(TOP_LEVEL_METADATA)
            .collect();
        self.check(root, &allowed)?;
        self.check_version(root)?;
        let document_name = self.required(root, "name")?.to_owned();
        let (mut system, mut experiment) = (None, None);
        for child in &root.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (SSD, "System") => self.once(&mut system, child)?,
                (SSD, "DefaultExperiment") => self.once(&mut experiment, child)?,
                (SSD, "Annotations") => {}
                (SSD, "Enumerations") => {
                    return Err(self.unsupported(child, "enumeration definitions"));
                }
                (SSD, "Units") => return Err(self.unsupported(child, "unit definitions")),
                _ => return Err(self.unexpected(child, root)),
            }
        }
        let system = system.ok_or_else(|| self.error(root, "has no ssd:System"))?;
        let (start_time, stop_time) = match experiment {
            Some(e) => self.default_experiment(e)?,
            None => (None, None),
        };
        let SystemParts {
            name,
            components,
            connections,
            connectors,
            boundary,
        } = self.system(system)?;
        Ok(System {
            name,
            document_name,
            source: self.source.to_path_buf(),
            parameter_files: self.parameter_files.borrow().clone(),
            components,
            connections,
            connectors,
            boundary,
            start_time,
            stop_time,
            archive: None,
        })
    }

    fn default_experiment(&self, e: &Element) -> Result<(Option<f64>, Option<f64>)> {
        self.check(e, &["startTime", "stopTime"])?;
        for child in &e.children {
            if (child.ns.as_ref(), child.local.as_ref()) != (SSD, "Annotations") {
                return Err(self.unexpected(child, e));
            }
        }
        let start = self.double(e, "startTime")?;
        let stop = self.double(e, "stopTime")?;
        for (name, time) in [("startTime", start), ("stopTime", stop)] {
            if time.is_some_and(|t| !t.is_finite()) {
                return Err(self.error(e, format!("`{name}` must be finite")));
            }
        }
        if let (Some(start), Some(stop)) = (start, stop)
            && stop < start
        {
            return Err(self.error(
                e,
                format!(
                    "stopTime {} is before startTime {}",
                    number(stop),
                    number(start)
                ),
            ));
        }
        Ok((start, stop))
    }

    /// `ssd:System`: its name, connectors, components and connections.
    /// Its parameter bindings name `component.variable` and are applied
    /// after the components' own, so their values win.
    fn system(&self, e: &Element) -> Result<SystemParts> {
        self.check(e, &["name"])?;
        let name = self.required(e, "name")?.to_owned();
        let (mut elements, mut connections, mut connectors, mut bindings) =
            (None, None, None, None);
        for child in &e.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (SSD, "Elements") => self.once(&mut elements, child)?,
                (SSD, "Connections") => self.once(&mut connections, child)?,
                (SSD, "Connectors") => self.once(&mut connectors, child)?,
                (SSD, "ParameterBindings") => self.once(&mut bindings, child)?,
                (
                    SSD,
                    "Annotations" | "ElementGeometry" | "SystemGeometry" | "GraphicalElements",
                ) => {}
                (SSD, "SignalDictionaries") => {
                    return Err(self.unsupported(child, "signal dictionaries"));
                }
                _ => return Err(self.unexpected(child, e)),
            }
        }
        let connectors = match connectors {
            Some(c) => self.system_connectors(c)?,
            None => Vec::new(),
        };
        let mut components = match elements {
            Some(elements) => self.elements(elements)?,
            None => Vec::new(),
        };
        if let Some(bindings) = bindings {
            self.bind_system_parameters(bindings, &mut components)?;
        }
        let (connections, boundary) = match connections {
            Some(c) => self.connections(c, &components, &connectors)?,
            None => (Vec::new(), Vec::new()),
        };
        Ok(SystemParts {
            name,
            components,
            connections,
            connectors,
            boundary,
        })
    }

    /// `ssd:Connectors` of the system: inputs and outputs only.
    fn system_connectors(&self, e: &Element) -> Result<Vec<Connector>> {
        self.check_expansion(
            e.children.iter().filter(|c| is(c, SSD, "Connector")),
            "name",
            "connectors",
        )?;
        let connectors = self.connectors(e)?;
        if let Some(c) = connectors
            .iter()
            .find(|c| !matches!(c.kind, ConnectorKind::Input | ConnectorKind::Output))
        {
            let element = e.children.iter().find(|x| x.line == c.line).unwrap_or(e);
            return Err(self.unsupported(
                element,
                &format!(
                    "system connector `{}` of kind {}; a system's own connectors are inputs \
                     and outputs",
                    excerpt(&c.name),
                    c.kind.as_str()
                ),
            ));
        }
        Ok(connectors)
    }

    /// The system's `ssd:ParameterBindings`: each parameter is named
    /// `component.variable` (the longest component name that matches wins)
    /// and replaces the component's own value of that variable.
    fn bind_system_parameters(&self, e: &Element, components: &mut [Component]) -> Result<()> {
        let names = super::ComponentNames::new(components);
        for parameter in self.parameter_bindings(e)? {
            let found = names
                .find(&parameter.name)
                .map(|(i, variable)| (i, variable.to_owned()));
            let Some((i, variable)) = found else {
                return Err(self.error(
                    e,
                    format!(
                        "system parameter `{}` (line {}) names no component: the parameters of \
                         a system are named component.variable",
                        excerpt(&parameter.name),
                        parameter.line
                    ),
                ));
            };
            let own = &mut components[i].parameters;
            let parameter = Parameter {
                name: variable,
                ..parameter
            };
            match own.iter_mut().find(|p| p.name == parameter.name) {
                Some(slot) => *slot = parameter,
                None => own.push(parameter),
            }
        }
        Ok(())
    }

    /// `ssd:Elements`: the components, with unique names.
    fn elements(&self, e: &Element) -> Result<Vec<Component>> {
        self.check(e, &[])?;
        let mut components: Vec<Component> = Vec::new();
        let mut lines: HashMap<String, usize> = HashMap::new();
        let declarations = e
            .children
            .iter()
            .filter(|c| is(c, SSD, "Component"))
            .flat_map(|c| c.children.iter().filter(|c| is(c, SSD, "Connectors")))
            .flat_map(|c| c.children.iter().filter(|c| is(c, SSD, "Connector")));
        self.check_expansion(declarations, "name", "connectors")?;
        for child in &e.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (SSD, "Component") => {
                    if components.len() == MAX_COMPONENTS {
                        return Err(self.error(
                            child,
                            format!(
                                "the system has more than {MAX_COMPONENTS} components, more \
                                 than a system may have"
                            ),
                        ));
                    }
                    let component = self.component(child)?;
                    if let Some(first) = lines.insert(component.name.clone(), component.line) {
                        return Err(self.error(
                            child,
                            format!(
                                "component name `{}` is already used by the component at line \
                                 {first}",
                                excerpt(&component.name)
                            ),
                        ));
                    }
                    components.push(component);
                }
                (SSD, "System") => {
                    return Err(self.unsupported(child, "nested systems; use one flat ssd:System"));
                }
                (SSD, "SignalDictionaryReference") => {
                    return Err(self.unsupported(child, "signal dictionary references"));
                }
                _ => return Err(self.unexpected(child, e)),
            }
        }
        Ok(components)
    }

    /// Checks, before any name is expanded, that the names the attribute
    /// `attribute` of `elements` stands for (`what`) are at most
    /// [`MAX_EXPANDED`] in all; a malformed name counts once here and is
    /// reported where it is read.
    fn check_expansion<'e>(
        &self,
        elements: impl Iterator<Item = &'e Element>,
        attribute: &str,
        what: &str,
    ) -> Result<()> {
        let mut total = 0;
        for e in elements {
            total += e
                .attribute(attribute)
                .and_then(|n| count(n).ok())
                .unwrap_or(1);
            if total > MAX_EXPANDED {
                return Err(self.error(
                    e,
                    format!(
                        "the system has more than {MAX_EXPANDED} {what} once index ranges are \
                         expanded, more than a system may have"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `ssd:Component`.
    fn component(&self, e: &Element) -> Result<Component> {
        self.check(e, &["name", "source", "type", "implementation"])?;
        let name = self.required(e, "name")?;
        if name.is_empty() {
            return Err(self.error(e, "the component name is empty"));
        }
        if let Some(kind) = e.attribute("type")
            && kind != FMU_TYPE
        {
            return Err(self.unsupported(
                e,
                &format!(
                    "component type `{}`; only FMUs ({FMU_TYPE}) are read",
                    excerpt(kind)
                ),
            ));
        }
        match e.attribute("implementation") {
            None | Some("any" | "CoSimulation") => {}
            Some("ModelExchange") => {
                return Err(self.unsupported(
                    e,
                    "implementation=\"ModelExchange\"; the harness runs FMUs as co-simulation",
                ));
            }
            Some(other) => {
                return Err(self.error(
                    e,
                    format!(
                        "`implementation` is `{}`, not any, CoSimulation or ModelExchange",
                        excerpt(other)
                    ),
                ));
            }
        }
        let source_uri = self.required(e, "source")?;
        let source = resolve_source(&self.base, source_uri).map_err(|message| {
            self.error(
                e,
                format!(
                    "component `{}`: source `{}` {message}",
                    excerpt(name),
                    excerpt(source_uri)
                ),
            )
        })?;
        let (mut connectors, mut bindings) = (None, None);
        for child in &e.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (SSD, "Connectors") => self.once(&mut connectors, child)?,
                (SSD, "ParameterBindings") => self.once(&mut bindings, child)?,
                (SSD, "ElementGeometry" | "Annotations") => {}
                _ => return Err(self.unexpected(child, e)),
            }
        }
        Ok(Component {
            name: name.to_owned(),
            source,
            source_uri: source_uri.to_owned(),
            connectors: match connectors {
                Some(c) => self.connectors(c)?,
                None => Vec::new(),
            },
            parameters: match bindings {
                Some(b) => self.parameter_bindings(b)?,
                None => Vec::new(),
            },
            line: e.line,
        })
    }

    /// `ssd:Connectors` of a component, index ranges expanded.
    fn connectors(&self, e: &Element) -> Result<Vec<Connector>> {
        self.check(e, &[])?;
        let mut connectors = Vec::new();
        let mut lines: HashMap<String, usize> = HashMap::new();
        for child in &e.children {
            if (child.ns.as_ref(), child.local.as_ref()) != (SSD, "Connector") {
                return Err(self.unexpected(child, e));
            }
            for connector in self.connector(child)? {
                match lines.entry(connector.name.clone()) {
                    Entry::Occupied(first) => {
                        return Err(self.error(
                            child,
                            format!(
                                "connector `{}` is already declared at line {}",
                                excerpt(&connector.name),
                                first.get()
                            ),
                        ));
                    }
                    Entry::Vacant(slot) => {
                        slot.insert(connector.line);
                    }
                }
                connectors.push(connector);
            }
        }
        Ok(connectors)
    }

    /// One `ssd:Connector`: one connector per name its name stands for.
    fn connector(&self, e: &Element) -> Result<Vec<Connector>> {
        self.check(e, &["name", "kind"])?;
        let name = self.required(e, "name")?;
        let kind = match self.required(e, "kind")? {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            "inout" => {
                return Err(self.error(
                    e,
                    "kind `inout` is only for signal dictionary references, not components",
                ));
            }
            other => {
                return Err(self.error(
                    e,
                    format!(
                        "kind `{}` is not input, output, parameter or calculatedParameter",
                        excerpt(other)
                    ),
                ));
            }
        };
        let mut data_type: Option<(ScalarType, &Element)> = None;
        for child in &e.children {
            let found = match (child.ns.as_ref(), child.local.as_ref()) {
                (SSC, "Real") => ScalarType::Real,
                (SSC, "Integer") => ScalarType::Integer,
                (SSC, "Boolean") => ScalarType::Boolean,
                (SSC, "String") => ScalarType::String,
                (SSC, "Enumeration") => {
                    return Err(self.unsupported(child, "enumeration connectors"));
                }
                (SSC, "Binary") => return Err(self.unsupported(child, "binary connectors")),
                (SSD, "ConnectorGeometry" | "Annotations") => continue,
                _ => return Err(self.unexpected(child, e)),
            };
            if found == ScalarType::Real && child.attribute("unit").is_some() {
                return Err(self.unsupported(
                    child,
                    "units (`unit` refers to ssd:Units, which this reader does not read)",
                ));
            }
            self.check_leaf(child, &[])?;
            if let Some((_, first)) = data_type {
                return Err(self.error(
                    child,
                    format!("the connector already has a type at line {}", first.line),
                ));
            }
            data_type = Some((found, child));
        }
        let names = expand(name).map_err(|r| self.error(e, r.to_string()))?;
        Ok(names
            .into_iter()
            .map(|name| Connector {
                name,
                kind,
                data_type: data_type.map(|(t, _)| t),
                line: e.line,
            })
            .collect())
    }

    /// `ssd:ParameterBindings`: the parameters, a later binding's value
    /// replacing an earlier one's.
    fn parameter_bindings(&self, e: &Element) -> Result<Vec<Parameter>> {
        self.check(e, &[])?;
        let mut parameters: Vec<Parameter> = Vec::new();
        let mut index: HashMap<String, usize> = HashMap::new();
        for child in &e.children {
            if (child.ns.as_ref(), child.local.as_ref()) != (SSD, "ParameterBinding") {
                return Err(self.unexpected(child, e));
            }
            for parameter in self.parameter_binding(child)? {
                match index.entry(parameter.name.clone()) {
                    Entry::Occupied(i) => parameters[*i.get()] = parameter,
                    Entry::Vacant(slot) => {
                        slot.insert(parameters.len());
                        parameters.push(parameter);
                    }
                }
            }
        }
        Ok(parameters)
    }

    /// One `ssd:ParameterBinding`, with inline values or an `.ssv` file.
    fn parameter_binding(&self, e: &Element) -> Result<Vec<Parameter>> {
        self.check(e, &["type", "source", "sourceBase", "prefix"])?;
        if let Some(kind) = e.attribute("type")
            && kind != PARAMETER_SET_TYPE
        {
            return Err(self.unsupported(
                e,
                &format!(
                    "binding type `{}`; only {PARAMETER_SET_TYPE} is read",
                    excerpt(kind)
                ),
            ));
        }
        if let Some(base) = e.attribute("sourceBase")
            && base != "SSD"
            && base != "component"
        {
            return Err(self.error(
                e,
                format!("`sourceBase` is `{}`, not SSD or component", excerpt(base)),
            ));
        }
        if e.attribute("sourceBase") == Some("component") && e.attribute("source").is_some() {
            return Err(self.unsupported(
                e,
                "sourceBase=\"component\" (a parameter file inside the FMU); give the file's \
                 path relative to the SSD",
            ));
        }
        let prefix = e.attribute("prefix").unwrap_or("");
        let mut values = None;
        for child in &e.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (SSD, "ParameterValues") => self.once(&mut values, child)?,
                (SSD, "ParameterMapping") => {
                    return Err(self.unsupported(
                        child,
                        "parameter mappings; name the FMU's variables in the parameter set",
                    ));
                }
                (SSD, "Annotations") => {}
                _ => return Err(self.unexpected(child, e)),
            }
        }
        let values = match (e.attribute("source"), values) {
            (Some(source), None) => return self.parameter_file(e, source, prefix),
            (Some(_), Some(values)) => {
                return Err(self.error(
                    values,
                    "a binding takes its values from `source` or from ssd:ParameterValues, not \
                     both",
                ));
            }
            (None, Some(values)) => values,
            (None, None) => {
                return Err(self.error(e, "has no ssd:ParameterValues and no `source`"));
            }
        };
        self.check(values, &[])?;
        let [set] = &values.children[..] else {
            return Err(self.error(values, "must hold exactly one ssv:ParameterSet"));
        };
        if (set.ns.as_ref(), set.local.as_ref()) != (SSV, "ParameterSet") {
            return Err(self.unexpected(set, values));
        }
        self.parameter_set(set, prefix)
    }

    /// The parameter set of the `.ssv` file `uri` (resolved as component
    /// sources are; at most [`MAX_PARAMETER_FILE_BYTES`]), its names
    /// prefixed with `prefix`. Its errors name the file and its lines.
    fn parameter_file(&self, e: &Element, uri: &str, prefix: &str) -> Result<Vec<Parameter>> {
        let path = resolve_source(&self.base, uri).map_err(|message| {
            self.error(e, format!("parameter file `{}` {message}", excerpt(uri)))
        })?;
        let file = match (self.base, self.file.split_once("!/")) {
            (Base::Archive(root), Some((archive, _))) => {
                let inside = path.strip_prefix(root).unwrap_or(&path);
                format!("{archive}!/{}", inside.display())
            }
            _ => path.display().to_string(),
        };
        let whole = |message: String| SspError {
            file: file.clone(),
            line: None,
            element: None,
            message,
        };
        let mut bytes = Vec::new();
        self.parameter_files.borrow_mut().push(path.clone());
        std::fs::File::open(&path)
            .and_then(|f| f.take(MAX_PARAMETER_FILE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|err| whole(format!("cannot read: {err}")))?;
        if bytes.len() as u64 > MAX_PARAMETER_FILE_BYTES {
            return Err(whole(format!(
                "is larger than {MAX_PARAMETER_FILE_BYTES} bytes, more than a parameter file \
                 may have"
            )));
        }
        let text = xml::decode(&bytes).map_err(|(line, message)| SspError {
            file: file.clone(),
            line: Some(line),
            element: None,
            message,
        })?;
        let root = xml::parse(text).map_err(|err| SspError {
            file: file.clone(),
            line: Some(err.line),
            element: err.element,
            message: err.message,
        })?;
        let document = Document {
            file: &file,
            base: self.base,
            source: self.source,
            parameter_files: self.parameter_files,
        };
        if !is(&root, SSV, "ParameterSet") {
            return Err(document.error(
                &root,
                format!("the root element must be ParameterSet in namespace {SSV}"),
            ));
        }
        document.parameter_set(&root, prefix)
    }

    /// `ssv:ParameterSet`, its names prefixed with `prefix`.
    fn parameter_set(&self, e: &Element, prefix: &str) -> Result<Vec<Parameter>> {
        let allowed: Vec<&str> = ["version", "name"]
            .into_iter()
            .chain(TOP_LEVEL_METADATA)
            .collect();
        self.check(e, &allowed)?;
        self.check_version(e)?;
        self.required(e, "name")?;
        let mut list = None;
        for child in &e.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (SSV, "Parameters") => self.once(&mut list, child)?,
                (SSV, "Annotations") => {}
                (SSV, "Enumerations") => {
                    return Err(self.unsupported(child, "enumeration definitions"));
                }
                (SSV, "Units") => return Err(self.unsupported(child, "unit definitions")),
                _ => return Err(self.unexpected(child, e)),
            }
        }
        let list = list.ok_or_else(|| self.error(e, "has no ssv:Parameters"))?;
        self.check(list, &[])?;
        let mut parameters = Vec::new();
        let mut lines: HashMap<String, usize> = HashMap::new();
        for child in &list.children {
            if (child.ns.as_ref(), child.local.as_ref()) != (SSV, "Parameter") {
                return Err(self.unexpected(child, list));
            }
            let parameter = self.parameter(child, prefix)?;
            if let Some(first) = lines.insert(parameter.name.clone(), parameter.line) {
                return Err(self.error(
                    child,
                    format!(
                        "parameter `{}` is already given at line {first} of this parameter set",
                        excerpt(&parameter.name)
                    ),
                ));
            }
            parameters.push(parameter);
        }
        Ok(parameters)
    }

    /// `ssv:Parameter` and its value.
    fn parameter(&self, e: &Element, prefix: &str) -> Result<Parameter> {
        self.check(e, &["name"])?;
        let name = format!("{prefix}{}", self.required(e, "name")?);
        match has_range(&name) {
            Ok(false) => {}
            Ok(true) => {
                return Err(self.error(
                    e,
                    format!(
                        "`{}`: index ranges are expanded in connector names only; give one \
                         ssv:Parameter per index",
                        excerpt(&name)
                    ),
                ));
            }
            Err(r) => return Err(self.error(e, r.to_string())),
        }
        let mut value: Option<(Value, &Element)> = None;
        for child in &e.children {
            let parsed = match (child.ns.as_ref(), child.local.as_ref()) {
                (SSV, "Real" | "Integer" | "Boolean" | "String") => self.value(child)?,
                (SSV, "Enumeration") => {
                    return Err(self.unsupported(child, "enumeration parameters"));
                }
                (SSV, "Binary") => return Err(self.unsupported(child, "binary parameters")),
                (SSV, "Annotations") => continue,
                _ => return Err(self.unexpected(child, e)),
            };
            if let Some((_, first)) = value {
                return Err(self.error(
                    child,
                    format!("the parameter already has a value at line {}", first.line),
                ));
            }
            value = Some((parsed, child));
        }
        let (value, _) = value.ok_or_else(|| {
            self.error(
                e,
                format!(
                    "parameter `{}` has no ssv:Real, ssv:Integer, ssv:Boolean or ssv:String value",
                    excerpt(&name)
                ),
            )
        })?;
        Ok(Parameter {
            name,
            value,
            line: e.line,
        })
    }

    /// `ssv:Real`, `ssv:Integer`, `ssv:Boolean` or `ssv:String`.
    fn value(&self, e: &Element) -> Result<Value> {
        if e.local.as_ref() == "Real" && e.attribute("unit").is_some() {
            return Err(self.unsupported(
                e,
                "units (`unit` refers to ssv:Units, which this reader does not read)",
            ));
        }
        self.check_leaf(e, &["value"])?;
        let text = self.required(e, "value")?;
        let invalid =
            |what: &str| self.error(e, format!("value `{}` is not {what}", excerpt(text)));
        Ok(match e.local.as_ref() {
            "Real" => {
                Value::Real(parse_double(text).ok_or_else(|| invalid("a number (xs:double)"))?)
            }
            "Integer" => {
                Value::Integer(parse_int(text).ok_or_else(|| invalid("a 32-bit integer (xs:int)"))?)
            }
            "Boolean" => Value::Boolean(
                parse_bool(text).ok_or_else(|| invalid("true, false, 1 or 0 (xs:boolean)"))?,
            ),
            _ => Value::String(text.to_owned()),
        })
    }

    /// `ssd:Connections`, expanded and oriented, each input (of a component
    /// or a system output) fed once: the connections between components,
    /// and those across the system's boundary.
    fn connections(
        &self,
        e: &Element,
        components: &[Component],
        system_connectors: &[Connector],
    ) -> Result<(Vec<Connection>, Vec<BoundaryConnection>)> {
        self.check(e, &[])?;
        let ends = Ends {
            components: components.iter().map(|c| (c.name.as_str(), c)).collect(),
            kinds: components
                .iter()
                .flat_map(|c| {
                    c.connectors
                        .iter()
                        .map(move |k| ((c.name.as_str(), k.name.as_str()), k.kind))
                })
                .chain(
                    system_connectors
                        .iter()
                        .map(|k| ((SYSTEM, k.name.as_str()), k.kind)),
                )
                .collect(),
        };
        let mut fed: HashMap<(String, String), usize> = HashMap::new();
        let (mut connections, mut boundary) = (Vec::new(), Vec::new());
        let connections_elements = e.children.iter().filter(|c| is(c, SSD, "Connection"));
        self.check_expansion(connections_elements, "startConnector", "connections")?;
        for child in &e.children {
            if (child.ns.as_ref(), child.local.as_ref()) != (SSD, "Connection") {
                return Err(self.unexpected(child, e));
            }
            for connection in self.connection(child, &ends)? {
                let input = (
                    connection.end_element.clone(),
                    connection.end_connector.clone(),
                );
                if let Some(first) = fed.insert(input, connection.line) {
                    let input = if connection.end_element == SYSTEM {
                        format!(
                            "the system's output `{}`",
                            excerpt(&connection.end_connector)
                        )
                    } else {
                        format!(
                            "`{}.{}`",
                            excerpt(&connection.end_element),
                            excerpt(&connection.end_connector)
                        )
                    };
                    return Err(self.error(
                        child,
                        format!(
                            "{input} is already connected at line {first}; an input takes one \
                             connection"
                        ),
                    ));
                }
                if connection.start_element == SYSTEM {
                    boundary.push(BoundaryConnection {
                        system_connector: connection.start_connector,
                        element: connection.end_element,
                        connector: connection.end_connector,
                        line: connection.line,
                    });
                } else if connection.end_element == SYSTEM {
                    boundary.push(BoundaryConnection {
                        system_connector: connection.end_connector,
                        element: connection.start_element,
                        connector: connection.start_connector,
                        line: connection.line,
                    });
                } else {
                    connections.push(connection);
                }
            }
        }
        Ok((connections, boundary))
    }

    /// One `ssd:Connection`: one connection per index of its range. An end
    /// without its element attribute is a connector of the system itself,
    /// named [`SYSTEM`] here.
    fn connection(&self, e: &Element, ends: &Ends) -> Result<Vec<Connection>> {
        self.check(
            e,
            &[
                "startElement",
                "startConnector",
                "endElement",
                "endConnector",
                "suppressUnitConversion",
            ],
        )?;
        if let Some(text) = e.attribute("suppressUnitConversion")
            && parse_bool(text).is_none()
        {
            return Err(self.error(
                e,
                format!(
                    "`suppressUnitConversion` is `{}`, not a boolean",
                    excerpt(text)
                ),
            ));
        }
        for child in &e.children {
            match (child.ns.as_ref(), child.local.as_ref()) {
                (
                    SSC,
                    "LinearTransformation"
                    | "BooleanMappingTransformation"
                    | "IntegerMappingTransformation"
                    | "EnumerationMappingTransformation",
                ) => {
                    return Err(self.unsupported(
                        child,
                        "transformations on connections; connections pass values unchanged",
                    ));
                }
                (SSD, "ConnectionGeometry" | "Annotations") => {}
                _ => return Err(self.unexpected(child, e)),
            }
        }
        let mut endpoints = Vec::new();
        for (element_attribute, connector_attribute) in [
            ("startElement", "startConnector"),
            ("endElement", "endConnector"),
        ] {
            let connector = self.required(e, connector_attribute)?;
            let end = match e.attribute(element_attribute) {
                None => End::System,
                Some(element) => match ends.components.get(element) {
                    Some(component) => End::Component(component),
                    None => {
                        return Err(self.error(
                            e,
                            format!(
                                "`{element_attribute}`: no component is named `{}`",
                                excerpt(element)
                            ),
                        ));
                    }
                },
            };
            let names = count(connector).map_err(|r| self.error(e, r.to_string()))?;
            endpoints.push((end, connector_attribute, connector, names));
        }
        let [
            (start, start_attribute, start_text, start_count),
            (end, end_attribute, end_text, end_count),
        ] = endpoints[..]
        else {
            unreachable!("a connection has a start and an end");
        };
        if matches!((start, end), (End::System, End::System)) {
            return Err(self.unsupported(
                e,
                "a connection from the system's connector to another of its own (both \
                 `startElement` and `endElement` are missing); connect a component",
            ));
        }
        if start_count != end_count {
            return Err(self.error(
                e,
                format!(
                    "`{start_attribute}` `{}` stands for {start_count} connectors but \
                     `{end_attribute}` `{}` for {end_count}; both ends must have the same count",
                    excerpt(start_text),
                    excerpt(end_text),
                ),
            ));
        }
        let expanded = |text: &str| expand(text).map_err(|r| self.error(e, r.to_string()));
        let (starts, ends_names) = (expanded(start_text)?, expanded(end_text)?);
        // The kind that sets the direction: a system input is a source
        // inside the system, as an output of a component is; a system
        // output is a destination.
        let kind_of = |end: End, connector: &str| -> Result<Option<ConnectorKind>> {
            match end {
                End::System => match ends.kinds.get(&(SYSTEM, connector)) {
                    Some(ConnectorKind::Input) => Ok(Some(ConnectorKind::Output)),
                    Some(_) => Ok(Some(ConnectorKind::Input)),
                    None => Err(self.error(
                        e,
                        format!(
                            "the system declares no connector `{}` (a connection without an \
                             element attribute names a connector of the system)",
                            excerpt(connector)
                        ),
                    )),
                },
                End::Component(component) if component.connectors.is_empty() => Ok(None),
                End::Component(component) => {
                    match ends.kinds.get(&(component.name.as_str(), connector)) {
                        Some(kind) => Ok(Some(*kind)),
                        None => Err(self.error(
                            e,
                            format!(
                                "component `{}` declares no connector `{}` (a component that \
                                 declares connectors must declare every connected one)",
                                excerpt(&component.name),
                                excerpt(connector)
                            ),
                        )),
                    }
                }
            }
        };
        starts
            .iter()
            .zip(&ends_names)
            .map(|(s, t)| {
                let (start_kind, end_kind) = (kind_of(start, s)?, kind_of(end, t)?);
                let a = (start.name(), s.as_str());
                let b = (end.name(), t.as_str());
                let reversed = reversed(start_kind, end_kind).map_err(|why| {
                    let shown = |(element, connector): (&str, &str)| {
                        if element == SYSTEM {
                            format!("the system's `{}`", excerpt(connector))
                        } else {
                            format!("`{}.{}`", excerpt(element), excerpt(connector))
                        }
                    };
                    let why = if start == End::System || end == End::System {
                        "a system input feeds a component input, and a component output feeds \
                         a system output"
                            .to_owned()
                    } else {
                        why
                    };
                    self.error(e, format!("{} to {}: {why}", shown(a), shown(b)))
                })?;
                let ((start_element, start_connector), (end_element, end_connector)) =
                    if reversed { (b, a) } else { (a, b) };
                Ok(Connection {
                    start_element: start_element.to_owned(),
                    start_connector: start_connector.to_owned(),
                    end_element: end_element.to_owned(),
                    end_connector: end_connector.to_owned(),
                    line: e.line,
                })
            })
            .collect()
    }
}

/// What [`Document::system`] reads.
struct SystemParts {
    name: String,
    components: Vec<Component>,
    connections: Vec<Connection>,
    connectors: Vec<Connector>,
    boundary: Vec<BoundaryConnection>,
}

/// The element name that stands for the system itself while connections
/// are read: no component has it, as component names are not empty.
const SYSTEM: &str = "";

/// One end of a connection.
#[derive(Clone, Copy)]
enum End<'c> {
    System,
    Component(&'c Component),
}

impl<'c> End<'c> {
    /// The element name: the component's, or [`SYSTEM`].
    fn name(self) -> &'c str {
        match self {
            End::System => SYSTEM,
            End::Component(c) => c.name.as_str(),
        }
    }
}

impl PartialEq for End<'_> {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (End::System, End::System) => true,
            (End::Component(a), End::Component(b)) => std::ptr::eq(*a, *b),
            _ => false,
        }
    }
}

/// What the ends of connections may name: the components by name, and
/// the declared kind of each (element, connector), [`SYSTEM`] for the
/// system's own.
struct Ends<'c> {
    components: HashMap<&'c str, &'c Component>,
    kinds: HashMap<(&'c str, &'c str), ConnectorKind>,
}

/// Whether `e` is the element `local` of namespace `ns`.
fn is(e: &Element, ns: &str, local: &str) -> bool {
    (e.ns.as_ref(), e.local.as_ref()) == (ns, local)
}

/// Whether a connection from a connector of kind `start` to one of kind
/// `end` (`None`: not declared) carries data from end to start. SSP 1.0
/// lets the kinds, not the attribute names, set the direction: data flows
/// from an output to an input, or from a calculatedParameter to a
/// parameter. Without any declared kind, data flows from start to end.
fn reversed(
    start: Option<ConnectorKind>,
    end: Option<ConnectorKind>,
) -> std::result::Result<bool, String> {
    match (start, end) {
        (Some(a), Some(b)) if a.feeds(b) => Ok(false),
        (Some(a), Some(b)) if b.feeds(a) => Ok(true),
        (Some(a), Some(b)) => Err(format!(
            "a {} cannot be connected to a {}: one end must be an output and the other an \
             input, or a calculatedParameter and a parameter",
            a.as_str(),
            b.as_str()
        )),
        (Some(a), None) => Ok(!a.is_source()),
        (None, Some(b)) => Ok(b.is_source()),
        (None, None) => Ok(false),
    }
}

/// The longest `source` read: a path of the most bytes Linux takes (4096),
/// every one of them percent-encoded.
const MAX_SOURCE_BYTES: usize = 3 * 4096;

/// Resolves a component's `source`, a relative URI reference (RFC 3986),
/// against `base`, and checks that the file exists. Percent escapes are
/// decoded; `.` and `..` segments are removed as RFC 3986 prescribes (in a
/// .ssp, a source may not leave the archive). Absolute URIs, absolute
/// paths, queries and fragments are not supported. The error completes
/// "source `...` ".
fn resolve_source(base: &Base, uri: &str) -> std::result::Result<PathBuf, String> {
    let first_segment = uri.split('/').next().unwrap_or_default();
    if uri.is_empty() {
        return Err("is empty".into());
    }
    if uri.len() > MAX_SOURCE_BYTES {
        return Err(format!(
            "is {} bytes long, longer than the path of a file can be",
            uri.len()
        ));
    }
    if first_segment.contains(':') {
        return Err("is an absolute URI; use a path relative to the SSD".into());
    }
    if uri.starts_with('/') {
        return Err("is an absolute path; use a path relative to the SSD".into());
    }
    if uri.contains(['?', '#']) {
        return Err("has a query or fragment, which are not supported".into());
    }
    let (mut path, in_archive) = match base {
        Base::Folder(folder) => (folder.to_path_buf(), false),
        Base::Archive(root) => (root.to_path_buf(), true),
    };
    let mut depth = 0usize;
    for segment in uri.split('/') {
        let segment = percent_decode(segment)?;
        match segment.as_str() {
            "" | "." => {}
            ".." if depth > 0 => {
                path.pop();
                depth -= 1;
            }
            ".." if in_archive => return Err("leaves the .ssp archive".into()),
            ".." => {
                path.pop();
            }
            name if name.contains(['/', '\0']) => {
                return Err(format!(
                    "has a segment `{}` that is not a file name once decoded",
                    excerpt(name)
                ));
            }
            name => {
                path.push(name);
                depth += 1;
            }
        }
    }
    if path.is_file() {
        Ok(path)
    } else if in_archive {
        Err("is not a file in the .ssp archive".into())
    } else {
        Err(format!(
            "resolves to {}, which is not a file",
            excerpt(&path.to_string_lossy())
        ))
    }
}

/// Decodes the `%XX` escapes of one URI segment; the result must be UTF-8.
fn percent_decode(segment: &str) -> std::result::Result<String, String> {
    let bytes = segment.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = segment
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .filter(|_| bytes[i + 1].is_ascii_hexdigit() && bytes[i + 2].is_ascii_hexdigit());
            let Some(byte) = hex else {
                return Err(format!(
                    "has a malformed percent escape in `{}`",
                    excerpt(segment)
                ));
            };
            decoded.push(byte);
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(decoded)
        .map_err(|_| format!("`{}` does not decode to UTF-8", excerpt(segment)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn connections_are_oriented_by_the_declared_kinds() {
        use ConnectorKind::*;
        assert_eq!(reversed(Some(Output), Some(Input)), Ok(false));
        assert_eq!(reversed(Some(Input), Some(Output)), Ok(true));
        assert_eq!(
            reversed(Some(CalculatedParameter), Some(Parameter)),
            Ok(false)
        );
        assert_eq!(
            reversed(Some(Parameter), Some(CalculatedParameter)),
            Ok(true)
        );
        assert_eq!(reversed(Some(Output), None), Ok(false));
        assert_eq!(reversed(Some(Input), None), Ok(true));
        assert_eq!(reversed(None, Some(Input)), Ok(false));
        assert_eq!(reversed(None, Some(Output)), Ok(true));
        assert_eq!(reversed(None, None), Ok(false));
        for (a, b) in [
            (Output, Output),
            (Input, Input),
            (Output, Parameter),
            (CalculatedParameter, Input),
            (Parameter, Parameter),
        ] {
            let error = reversed(Some(a), Some(b)).unwrap_err();
            assert!(
                error.contains(a.as_str()) && error.contains(b.as_str()),
                "{error}"
            );
        }
    }

    #[test]
    fn percent_escapes_decode_to_utf8() {
        assert_eq!(percent_decode("My%20FMU.fmu").unwrap(), "My FMU.fmu");
        assert_eq!(percent_decode("%C3%A4%2e").unwrap(), "ä.");
        assert_eq!(percent_decode("plain").unwrap(), "plain");
        for bad in ["%", "%2", "%zz", "a%+1b", "%FF"] {
            assert!(percent_decode(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn sources_resolve_relative_to_the_base() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        fs::create_dir_all(root.join("ssd/resources")).unwrap();
        fs::write(root.join("ssd/resources/A B.fmu"), b"").unwrap();
        fs::write(root.join("up.fmu"), b"").unwrap();
        let folder = Base::Folder(&root.join("ssd"));
        let expected = root.join("ssd/resources/A B.fmu");
        for uri in [
            "resources/A%20B.fmu",
            "./resources//A%20B.fmu",
            "resources/../resources/A%20B.fmu",
            "%2E/resources/A%20B.fmu",
        ] {
            assert_eq!(resolve_source(&folder, uri).unwrap(), expected, "{uri}");
        }
        assert_eq!(
            resolve_source(&folder, "../up.fmu").unwrap(),
            root.join("up.fmu")
        );
        let archive = Base::Archive(&root.join("ssd"));
        assert_eq!(
            resolve_source(&archive, "resources/A%20B.fmu").unwrap(),
            expected
        );
        let long = "a".repeat(MAX_SOURCE_BYTES + 1);
        let cases: [(&Base, &str, &str); 10] = [
            (
                &folder,
                &long,
                "is 12289 bytes long, longer than the path of a file can be",
            ),
            (&archive, "../up.fmu", "leaves the .ssp archive"),
            (
                &archive,
                "resources/../../up.fmu",
                "leaves the .ssp archive",
            ),
            (&archive, "resources/B.fmu", "not a file in the .ssp"),
            (&folder, "resources/B.fmu", "which is not a file"),
            (&folder, "resources", "which is not a file"),
            (&folder, "file:resources/A.fmu", "absolute URI"),
            (&folder, "/tmp/A.fmu", "absolute path"),
            (&folder, "resources/A.fmu#x", "fragment"),
            (&folder, "a%2Fb.fmu", "not a file name"),
        ];
        for (base, uri, message) in cases {
            let error = resolve_source(base, uri).unwrap_err();
            assert!(error.contains(message), "{uri}: {error}");
        }
        assert_eq!(resolve_source(&folder, "").unwrap_err(), "is empty");
    }
}
