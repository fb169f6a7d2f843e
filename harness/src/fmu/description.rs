//! `modelDescription.xml` of an FMI 2.0 Co-Simulation FMU: what an importer
//! needs to instantiate it, address its variables and order its outputs.
//!
//! The parser checks what it reads (FMI 2.0 standard, section 2.2): every
//! error names the file, the line, the element and the attribute.

use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// The parsed model description.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    /// Always "2.0" (anything else is refused).
    pub fmi_version: String,
    pub model_name: String,
    /// Passed to fmi2Instantiate, which checks it against its binary.
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub variable_naming_convention: NamingConvention,
    pub co_simulation: CoSimulation,
    /// The names of `<LogCategories>`, for [`super::Instance::set_debug_logging`].
    pub log_categories: Vec<String>,
    /// All `None` when the element is absent.
    pub default_experiment: DefaultExperiment,
    /// In document order: [`Unknown::index`] `i` is `variables[i - 1]`.
    pub variables: Vec<ScalarVariable>,
    /// `<ModelStructure><Outputs>`.
    pub outputs: Vec<Unknown>,
    /// `<ModelStructure><InitialUnknowns>`.
    pub initial_unknowns: Vec<Unknown>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NamingConvention {
    Flat,
    Structured,
}

/// The `<CoSimulation>` element: the binary's name and its capability flags
/// (each `false` when absent, as the standard defaults them).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CoSimulation {
    /// The binary is `binaries/<platform>/<modelIdentifier>.so`.
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    /// Spelled `canRunAsynchronuously` in the standard.
    pub can_run_asynchronously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub tolerance: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` when the attribute is absent (the standard then derives it
    /// from causality and variability).
    pub initial: Option<Initial>,
    pub ty: VariableType,
}

/// The variable's type element and its `start` attribute.
#[derive(Clone, Debug, PartialEq)]
pub enum VariableType {
    Real {
        start: Option<f64>,
    },
    Integer {
        start: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<String>,
    },
    /// Read and written with fmi2GetInteger / fmi2SetInteger.
    Enumeration {
        declared_type: String,
        start: Option<i32>,
    },
}

impl VariableType {
    /// The element name: `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    pub fn name(&self) -> &'static str {
        match self {
            VariableType::Real { .. } => "Real",
            VariableType::Integer { .. } => "Integer",
            VariableType::Boolean { .. } => "Boolean",
            VariableType::String { .. } => "String",
            VariableType::Enumeration { .. } => "Enumeration",
        }
    }
}

/// Declares an attribute enumeration: its Rust variants, XML spellings and
/// the error text listing them.
macro_rules! xml_enum {
    ($(#[$doc:meta])* $name:ident { $($variant:ident = $xml:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name { $($variant),+ }

        impl $name {
            const ALL: &'static [(&'static str, $name)] = &[$(($xml, $name::$variant)),+];

            /// The attribute value in modelDescription.xml.
            pub fn xml_name(self) -> &'static str {
                match self { $($name::$variant => $xml),+ }
            }
        }
    };
}

xml_enum!(Causality {
    Parameter = "parameter",
    CalculatedParameter = "calculatedParameter",
    Input = "input",
    Output = "output",
    Local = "local",
    Independent = "independent",
});

xml_enum!(Variability {
    Constant = "constant",
    Fixed = "fixed",
    Tunable = "tunable",
    Discrete = "discrete",
    Continuous = "continuous",
});

xml_enum!(Initial {
    Exact = "exact",
    Approx = "approx",
    Calculated = "calculated",
});

/// One `<Unknown>` of `<ModelStructure>`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unknown {
    /// 1-based position of the variable in `<ModelVariables>`.
    pub index: usize,
    pub dependencies: Dependencies,
}

/// What an unknown depends on (1-based variable indices).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Dependencies {
    /// The attribute is absent: it may depend on every known variable.
    All,
    /// The listed variables only (`dependencies=""` is the empty list).
    Only(Vec<usize>),
}

impl ModelDescription {
    /// The variable at 1-based `index`, as [`Unknown`] names it.
    pub fn variable_at(&self, index: usize) -> Option<&ScalarVariable> {
        index.checked_sub(1).and_then(|i| self.variables.get(i))
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Reads and parses the file at `path`.
    pub fn read(path: &Path) -> Result<Self, DescriptionError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| DescriptionError {
            file: file.clone(),
            line: 0,
            element: "fmiModelDescription".into(),
            attribute: None,
            message: format!("cannot read the file: {e}"),
        })?;
        Self::parse_bytes(&bytes, &file)
    }

    /// Parses a document; `file` is the name errors give.
    pub fn parse(text: &str, file: &str) -> Result<Self, DescriptionError> {
        Self::parse_bytes(text.as_bytes(), file)
    }

    pub(super) fn parse_bytes(bytes: &[u8], file: &str) -> Result<Self, DescriptionError> {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let lines = Lines::new(file, &bytes[..e.valid_up_to()]);
            lines.error(
                e.valid_up_to(),
                "fmiModelDescription",
                None,
                "the document is not valid UTF-8".into(),
            )
        })?;
        Parser::new(file, text).run()
    }
}

/// A rule of the FMI 2.0 model description that the document breaks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DescriptionError {
    pub file: String,
    /// 1-based; 0 when the file could not be read.
    pub line: usize,
    pub element: String,
    pub attribute: Option<String>,
    pub message: String,
}

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: <{}>", self.file, self.line, self.element)?;
        if let Some(attribute) = &self.attribute {
            write!(f, " attribute '{attribute}'")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for DescriptionError {}

/// Byte offsets to line numbers.
struct Lines<'a> {
    file: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(file: &'a str, text: &[u8]) -> Self {
        let starts = std::iter::once(0)
            .chain(newlines(text).map(|i| i + 1))
            .collect();
        Lines { file, starts }
    }

    fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset)
    }

    fn error(
        &self,
        offset: usize,
        element: &str,
        attribute: Option<&str>,
        message: String,
    ) -> DescriptionError {
        DescriptionError {
            file: self.file.to_string(),
            line: self.line(offset),
            element: element.to_string(),
            attribute: attribute.map(str::to_string),
            message,
        }
    }
}

fn newlines(text: &[u8]) -> impl Iterator<Item = usize> + '_ {
    text.iter()
        .enumerate()
        .filter(|&(_, &b)| b == b'\n')
        .map(|(i, _)| i)
}

/// One start or empty tag: its name, attributes and where it is.
struct Tag<'t> {
    name: String,
    attributes: Vec<(String, String)>,
    /// The tag's source text and its byte offset, to find attributes' lines.
    source: &'t str,
    offset: usize,
    lines: &'t Lines<'t>,
}

type Parsed<T> = Result<T, DescriptionError>;

impl<'t> Tag<'t> {
    fn new(
        event: &BytesStart,
        source: &'t str,
        offset: usize,
        lines: &'t Lines<'t>,
    ) -> Parsed<Self> {
        let name = event.name().as_ref().to_string();
        let mut attributes = Vec::new();
        for attribute in event.attributes() {
            let attribute = attribute.map_err(|e| {
                lines.error(offset, &name, None, format!("malformed attribute: {e}"))
            })?;
            let key = attribute.key.as_ref().to_string();
            let value = attribute
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|e| {
                    lines.error(offset, &name, Some(&key), format!("malformed value: {e}"))
                })?
                .into_owned();
            attributes.push((key, value));
        }
        Ok(Tag {
            name,
            attributes,
            source,
            offset,
            lines,
        })
    }

    fn error(&self, attribute: Option<&str>, message: String) -> DescriptionError {
        let offset = attribute
            .and_then(|a| self.attribute_offset(a))
            .unwrap_or(self.offset);
        self.lines.error(offset, &self.name, attribute, message)
    }

    /// Where `name=` stands in the tag, so a tag spread over lines gives the
    /// attribute's own line.
    fn attribute_offset(&self, name: &str) -> Option<usize> {
        self.source.match_indices(name).find_map(|(i, _)| {
            let before = self.source[..i].chars().next_back()?;
            let after = self.source[i + name.len()..].trim_start();
            (before.is_whitespace() && after.starts_with('=')).then_some(self.offset + i)
        })
    }

    fn optional(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn missing(&self, name: &str) -> DescriptionError {
        self.error(Some(name), "required, but missing".into())
    }

    fn required(&self, name: &str) -> Parsed<&str> {
        self.optional(name).ok_or_else(|| self.missing(name))
    }

    fn required_parsed<T>(
        &self,
        name: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> Parsed<T> {
        self.parsed(name, parse)?.ok_or_else(|| self.missing(name))
    }

    /// An attribute read with `parse`, which says what it expects on failure.
    fn parsed<T>(
        &self,
        name: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> Parsed<Option<T>> {
        self.optional(name)
            .map(|v| {
                parse(v)
                    .map_err(|expected| self.error(Some(name), format!("'{v}' is not {expected}")))
            })
            .transpose()
    }

    fn flag(&self, name: &str) -> Parsed<bool> {
        Ok(self.parsed(name, parse_bool)?.unwrap_or(false))
    }

    fn real(&self, name: &str) -> Parsed<Option<f64>> {
        self.parsed(name, |v| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| "a real number".to_string())
        })
    }

    fn choice<T: Copy>(&self, name: &str, all: &[(&str, T)]) -> Parsed<Option<T>> {
        self.parsed(name, |v| {
            all.iter()
                .find(|(xml, _)| *xml == v)
                .map(|&(_, t)| t)
                .ok_or_else(|| {
                    let names: Vec<&str> = all.iter().map(|(xml, _)| *xml).collect();
                    format!("one of {}", names.join(", "))
                })
        })
    }
}

fn parse_bool(v: &str) -> Result<bool, String> {
    match v.trim() {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        _ => Err("a boolean (true, false, 1 or 0)".into()),
    }
}

fn parse_integer<T: std::str::FromStr>(what: &'static str) -> impl Fn(&str) -> Result<T, String> {
    move |v| v.trim().parse::<T>().map_err(|_| what.to_string())
}

/// A `<ScalarVariable>` whose type element has not been seen yet.
struct PendingVariable {
    variable: ScalarVariable,
    ty: Option<VariableType>,
    offset: usize,
}

/// An `<Unknown>` with where it stands, checked once all variables are known.
struct PendingUnknown {
    unknown: Unknown,
    offset: usize,
    in_outputs: bool,
}

/// The attributes of `<fmiModelDescription>`.
struct Header {
    fmi_version: String,
    model_name: String,
    guid: String,
    description: Option<String>,
    generation_tool: Option<String>,
    naming: NamingConvention,
}

struct Parser<'a> {
    text: &'a str,
    lines: Lines<'a>,
    /// The open elements, outermost first.
    stack: Vec<String>,
    header: Option<Header>,
    root_offset: usize,
    co_simulation: Option<CoSimulation>,
    has_model_exchange: bool,
    log_categories: Vec<String>,
    default_experiment: Option<DefaultExperiment>,
    variables: Vec<ScalarVariable>,
    /// Where the variable of each name starts, to name both places of a
    /// duplicate name.
    variable_offsets: HashMap<String, usize>,
    pending: Option<PendingVariable>,
    unknowns: Vec<PendingUnknown>,
    /// The elements that may appear once and have.
    seen: Vec<&'static str>,
}

impl<'a> Parser<'a> {
    fn new(file: &'a str, text: &'a str) -> Self {
        Parser {
            text,
            lines: Lines::new(file, text.as_bytes()),
            stack: Vec::new(),
            header: None,
            root_offset: 0,
            co_simulation: None,
            has_model_exchange: false,
            log_categories: Vec::new(),
            default_experiment: None,
            variables: Vec::new(),
            variable_offsets: HashMap::new(),
            pending: None,
            unknowns: Vec::new(),
            seen: Vec::new(),
        }
    }

    fn run(mut self) -> Parsed<ModelDescription> {
        let mut reader = Reader::from_str(self.text);
        loop {
            // Text is not trimmed, so a tag starts where the last event ended.
            let offset = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(|e| {
                let element = self
                    .stack
                    .last()
                    .map_or("fmiModelDescription", String::as_str);
                self.lines.error(
                    reader.error_position() as usize,
                    element,
                    None,
                    format!("malformed XML: {e}"),
                )
            })?;
            let end = reader.buffer_position() as usize;
            match event {
                Event::Start(e) => {
                    self.open(&e, offset, end, true)?;
                    self.stack.push(e.name().as_ref().to_string());
                }
                Event::Empty(e) => self.open(&e, offset, end, false)?,
                Event::End(_) => self.close()?,
                Event::Eof => break,
                _ => {}
            }
        }
        self.finish()
    }

    /// Handles a start or empty tag at `offset..end`; `has_content` for a
    /// start tag, whose children and end tag follow.
    fn open(&mut self, e: &BytesStart, offset: usize, end: usize, has_content: bool) -> Parsed<()> {
        let tag = Tag::new(e, &self.text[offset..end], offset, &self.lines)?;
        let parent = self.stack.last().map(String::as_str);
        let grandparent = self.stack.iter().rev().nth(1).map(String::as_str);
        match (parent, tag.name.as_str()) {
            (None, "fmiModelDescription") => {
                once(&mut self.seen, &tag, "fmiModelDescription")?;
                self.header = Some(header(&tag)?);
                self.root_offset = offset;
            }
            (None, other) => {
                return Err(tag.error(
                    None,
                    format!("the root element must be <fmiModelDescription>, not <{other}>"),
                ));
            }
            (Some("fmiModelDescription"), "CoSimulation") => {
                once(&mut self.seen, &tag, "CoSimulation")?;
                self.co_simulation = Some(co_simulation(&tag)?);
            }
            (Some("fmiModelDescription"), "ModelExchange") => self.has_model_exchange = true,
            (Some("fmiModelDescription"), "DefaultExperiment") => {
                once(&mut self.seen, &tag, "DefaultExperiment")?;
                self.default_experiment = Some(DefaultExperiment {
                    start_time: tag.real("startTime")?,
                    stop_time: tag.real("stopTime")?,
                    step_size: tag.real("stepSize")?,
                    tolerance: tag.real("tolerance")?,
                });
            }
            (Some("fmiModelDescription"), "ModelVariables") => {
                once(&mut self.seen, &tag, "ModelVariables")?
            }
            (Some("fmiModelDescription"), "ModelStructure") => {
                once(&mut self.seen, &tag, "ModelStructure")?
            }
            (Some("LogCategories"), "Category") => {
                self.log_categories.push(tag.required("name")?.to_string());
            }
            (Some("ModelVariables"), "ScalarVariable") => {
                let variable = scalar_variable(&tag)?;
                if let Some(&first) = self.variable_offsets.get(&variable.name) {
                    return Err(tag.error(
                        Some("name"),
                        format!(
                            "'{}' is already the name of the variable on line {}",
                            variable.name,
                            self.lines.line(first)
                        ),
                    ));
                }
                self.pending = Some(PendingVariable {
                    variable,
                    ty: None,
                    offset,
                });
                if !has_content {
                    self.finish_variable()?;
                }
            }
            (Some("ScalarVariable"), "Real" | "Integer" | "Boolean" | "String" | "Enumeration") => {
                // A <ScalarVariable> outside <ModelVariables> is not ours to read.
                let Some(pending) = self.pending.as_mut() else {
                    return Ok(());
                };
                let ty = variable_type(&tag)?;
                if let Some(first) = &pending.ty {
                    return Err(tag.error(
                        None,
                        format!(
                            "variable '{}' already has the type element <{}>; a variable has exactly one",
                            pending.variable.name,
                            first.name()
                        ),
                    ));
                }
                pending.ty = Some(ty);
            }
            (Some(list @ ("Outputs" | "InitialUnknowns")), "Unknown")
                if grandparent == Some("ModelStructure") =>
            {
                let in_outputs = list == "Outputs";
                self.unknowns.push(PendingUnknown {
                    unknown: unknown(&tag)?,
                    offset,
                    in_outputs,
                });
            }
            _ => {}
        }
        Ok(())
    }

    /// Handles an end tag.
    fn close(&mut self) -> Parsed<()> {
        match self.stack.pop() {
            Some(name) if name == "ScalarVariable" => self.finish_variable(),
            _ => Ok(()),
        }
    }

    /// The `<ScalarVariable>` just ended: it must have had its type element.
    fn finish_variable(&mut self) -> Parsed<()> {
        let Some(pending) = self.pending.take() else {
            return Ok(());
        };
        let ty = pending.ty.ok_or_else(|| {
            self.lines.error(
                pending.offset,
                "ScalarVariable",
                None,
                format!(
                    "variable '{}' has no type element (Real, Integer, Boolean, String or Enumeration)",
                    pending.variable.name
                ),
            )
        })?;
        self.variable_offsets
            .insert(pending.variable.name.clone(), pending.offset);
        self.variables.push(ScalarVariable {
            ty,
            ..pending.variable
        });
        Ok(())
    }

    fn finish(self) -> Parsed<ModelDescription> {
        let no_root = || {
            self.lines.error(
                0,
                "fmiModelDescription",
                None,
                "the document has no root element".into(),
            )
        };
        let header = self.header.ok_or_else(no_root)?;
        let Some(co_simulation) = self.co_simulation else {
            let only = if self.has_model_exchange {
                " (it is for Model Exchange only)"
            } else {
                ""
            };
            return Err(self.lines.error(
                self.root_offset,
                "fmiModelDescription",
                None,
                format!(
                    "the FMU has no <CoSimulation> element{only}; this importer runs FMI 2.0 \
                     Co-Simulation FMUs"
                ),
            ));
        };
        let count = self.variables.len();
        let (mut outputs, mut initial_unknowns) = (Vec::new(), Vec::new());
        for PendingUnknown {
            unknown,
            offset,
            in_outputs,
        } in self.unknowns
        {
            let list = if in_outputs {
                "Outputs"
            } else {
                "InitialUnknowns"
            };
            let at = |attribute: &str, message: String| {
                self.lines
                    .error(offset, "Unknown", Some(attribute), message)
            };
            let in_range = |i: usize| (1..=count).contains(&i);
            if !in_range(unknown.index) {
                return Err(at(
                    "index",
                    format!(
                        "{} in <{list}> is not the index of a variable (1..{count})",
                        unknown.index
                    ),
                ));
            }
            if let Dependencies::Only(indices) = &unknown.dependencies
                && let Some(bad) = indices.iter().find(|&&i| !in_range(i))
            {
                return Err(at(
                    "dependencies",
                    format!("{bad} is not the index of a variable (1..{count})"),
                ));
            }
            let variable = &self.variables[unknown.index - 1];
            if in_outputs && variable.causality != Causality::Output {
                return Err(at(
                    "index",
                    format!(
                        "{} is variable '{}' of causality {}, but <Outputs> lists outputs only",
                        unknown.index,
                        variable.name,
                        variable.causality.xml_name()
                    ),
                ));
            }
            if in_outputs {
                outputs.push(unknown);
            } else {
                initial_unknowns.push(unknown);
            }
        }
        Ok(ModelDescription {
            fmi_version: header.fmi_version,
            model_name: header.model_name,
            guid: header.guid,
            description: header.description,
            generation_tool: header.generation_tool,
            variable_naming_convention: header.naming,
            co_simulation,
            log_categories: self.log_categories,
            default_experiment: self.default_experiment.unwrap_or_default(),
            variables: self.variables,
            outputs,
            initial_unknowns,
        })
    }
}

/// Refuses a second `<name>` element; `seen` lists those met.
fn once(seen: &mut Vec<&'static str>, tag: &Tag, name: &'static str) -> Parsed<()> {
    if seen.contains(&name) {
        return Err(tag.error(None, format!("<{name}> may appear only once")));
    }
    seen.push(name);
    Ok(())
}

fn header(tag: &Tag) -> Parsed<Header> {
    let version = tag.required("fmiVersion")?;
    if version != "2.0" {
        return Err(tag.error(
            Some("fmiVersion"),
            format!(
                "'{version}': this importer reads FMI 2.0 model descriptions (fmiVersion=\"2.0\")"
            ),
        ));
    }
    let naming = tag
        .choice(
            "variableNamingConvention",
            &[
                ("flat", NamingConvention::Flat),
                ("structured", NamingConvention::Structured),
            ],
        )?
        .unwrap_or(NamingConvention::Flat);
    Ok(Header {
        fmi_version: version.to_string(),
        model_name: tag.required("modelName")?.to_string(),
        guid: tag.required("guid")?.to_string(),
        description: tag.optional("description").map(str::to_string),
        generation_tool: tag.optional("generationTool").map(str::to_string),
        naming,
    })
}

fn co_simulation(tag: &Tag) -> Parsed<CoSimulation> {
    let model_identifier = tag.required("modelIdentifier")?;
    if model_identifier.is_empty() || model_identifier.contains(['/', '\\']) {
        return Err(tag.error(
            Some("modelIdentifier"),
            format!("'{model_identifier}' is not a file name (it names the binary)"),
        ));
    }
    Ok(CoSimulation {
        model_identifier: model_identifier.to_string(),
        needs_execution_tool: tag.flag("needsExecutionTool")?,
        can_handle_variable_communication_step_size: tag
            .flag("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: tag.flag("canInterpolateInputs")?,
        max_output_derivative_order: tag
            .parsed(
                "maxOutputDerivativeOrder",
                parse_integer("an unsigned integer"),
            )?
            .unwrap_or(0),
        can_run_asynchronously: tag.flag("canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: tag
            .flag("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: tag.flag("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: tag.flag("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: tag.flag("canSerializeFMUstate")?,
        provides_directional_derivative: tag.flag("providesDirectionalDerivative")?,
    })
}

/// The attributes of a `<ScalarVariable>`; its type comes from the child.
fn scalar_variable(tag: &Tag) -> Parsed<ScalarVariable> {
    let name = tag.required("name")?;
    if name.is_empty() {
        return Err(tag.error(Some("name"), "a variable's name must not be empty".into()));
    }
    let value_reference = tag.required_parsed(
        "valueReference",
        parse_integer("an unsigned 32-bit integer"),
    )?;
    Ok(ScalarVariable {
        name: name.to_string(),
        value_reference,
        description: tag.optional("description").map(str::to_string),
        causality: tag
            .choice("causality", Causality::ALL)?
            .unwrap_or(Causality::Local),
        variability: tag
            .choice("variability", Variability::ALL)?
            .unwrap_or(Variability::Continuous),
        initial: tag.choice("initial", Initial::ALL)?,
        // Replaced by the type element's, which every variable must have.
        ty: VariableType::Real { start: None },
    })
}

fn variable_type(tag: &Tag) -> Parsed<VariableType> {
    let integer = parse_integer::<i32>("a 32-bit integer");
    Ok(match tag.name.as_str() {
        "Real" => VariableType::Real {
            start: tag.real("start")?,
        },
        "Integer" => VariableType::Integer {
            start: tag.parsed("start", integer)?,
        },
        "Boolean" => VariableType::Boolean {
            start: tag.parsed("start", parse_bool)?,
        },
        "String" => VariableType::String {
            start: tag.optional("start").map(str::to_string),
        },
        _ => VariableType::Enumeration {
            declared_type: tag.required("declaredType")?.to_string(),
            start: tag.parsed("start", integer)?,
        },
    })
}

fn unknown(tag: &Tag) -> Parsed<Unknown> {
    let index = tag.required_parsed("index", parse_integer("a variable index (1, 2, ...)"))?;
    let dependencies = match tag.optional("dependencies") {
        None => Dependencies::All,
        Some(list) => Dependencies::Only(
            list.split_whitespace()
                .map(|item| {
                    item.parse::<usize>().map_err(|_| {
                        tag.error(
                            Some("dependencies"),
                            format!("'{item}' is not a variable index (1, 2, ...)"),
                        )
                    })
                })
                .collect::<Parsed<_>>()?,
        ),
    };
    Ok(Unknown {
        index,
        dependencies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    const VALID: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{1}">
  <CoSimulation modelIdentifier="Gain" canGetAndSetFMUstate="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.5"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed">
      <Real start="2"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input">
      <Integer start="3"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="3" causality="output">
      <Enumeration declaredType="Modes" start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

    #[test]
    fn a_small_document_parses_with_defaults_and_dependencies() {
        let md = ModelDescription::parse(VALID, "gain.xml").unwrap();
        assert_eq!(md.variable_naming_convention, NamingConvention::Flat);
        assert_eq!(md.variables.len(), 4);
        let u = md.variable("u").unwrap();
        assert_eq!(u.variability, Variability::Continuous);
        assert_eq!(u.ty, VariableType::Integer { start: Some(3) });
        assert_eq!(md.variable("y").unwrap().initial, Some(Initial::Calculated));
        assert_eq!(
            md.variable("mode").unwrap().ty,
            VariableType::Enumeration {
                declared_type: "Modes".into(),
                start: Some(1)
            }
        );
        assert_eq!(md.outputs[0].dependencies, Dependencies::Only(vec![1, 2]));
        assert_eq!(md.outputs[1].dependencies, Dependencies::Only(vec![]));
        assert_eq!(md.initial_unknowns[0].dependencies, Dependencies::All);
        assert_eq!(md.default_experiment.step_size, Some(0.5));
        assert!(md.co_simulation.can_get_and_set_fmu_state);
        assert!(!md.co_simulation.can_serialize_fmu_state);
    }

    /// 1-based line of the first `needle` in `text`, counted here rather
    /// than by the parser.
    fn line_of(text: &str, needle: &str) -> usize {
        let at = text
            .find(needle)
            .unwrap_or_else(|| panic!("{needle} not in the document"));
        text[..at].matches('\n').count() + 1
    }

    /// Parses `VALID` with `from` replaced by `to`; checks that the error
    /// stands on the line of `marker` (in the changed document), names
    /// `element` and `attribute`, and says `says`.
    fn refused(
        from: &str,
        to: &str,
        marker: &str,
        element: &str,
        attribute: Option<&str>,
        says: &str,
    ) {
        assert!(VALID.contains(from), "{from}");
        let doc = VALID.replacen(from, to, 1);
        let e = ModelDescription::parse(&doc, "bad.xml").expect_err(to);
        assert_eq!(e.file, "bad.xml");
        assert_eq!(e.line, line_of(&doc, marker), "{e}");
        assert_eq!(e.element, element, "{e}");
        assert_eq!(e.attribute.as_deref(), attribute, "{e}");
        assert!(e.message.contains(says), "{e}");
    }

    #[test]
    fn malformed_documents_are_refused_with_file_line_element_and_attribute() {
        refused(
            r#"fmiVersion="2.0""#,
            r#"fmiVersion="3.0""#,
            "fmiVersion",
            "fmiModelDescription",
            Some("fmiVersion"),
            "FMI 2.0",
        );
        refused(
            r#"modelName="Gain" "#,
            "",
            "<fmiModelDescription",
            "fmiModelDescription",
            Some("modelName"),
            "required, but missing",
        );
        refused(
            "<CoSimulation",
            "<ModelExchange",
            "<fmiModelDescription",
            "fmiModelDescription",
            None,
            "Model Exchange only",
        );
        refused(
            r#"canGetAndSetFMUstate="true""#,
            r#"canGetAndSetFMUstate="yes""#,
            "canGetAndSetFMUstate",
            "CoSimulation",
            Some("canGetAndSetFMUstate"),
            "not a boolean",
        );
        refused(
            r#"stepSize="0.5""#,
            r#"stepSize="half""#,
            "stepSize",
            "DefaultExperiment",
            Some("stepSize"),
            "not a real number",
        );
        // An attribute on its own line of a tag spread over lines.
        refused(
            r#"name="u" valueReference="1""#,
            "name=\"u\"\n      valueReference=\"-1\"",
            "valueReference=\"-1\"",
            "ScalarVariable",
            Some("valueReference"),
            "unsigned 32-bit integer",
        );
        refused(
            r#"causality="input""#,
            r#"causality="inptu""#,
            "inptu",
            "ScalarVariable",
            Some("causality"),
            "one of parameter, calculatedParameter, input",
        );
        refused(
            r#"initial="calculated""#,
            r#"initial="guessed""#,
            "guessed",
            "ScalarVariable",
            Some("initial"),
            "one of exact, approx, calculated",
        );
        refused(
            r#"<Integer start="3"/>"#,
            r#"<Integer start="3.5"/>"#,
            "3.5",
            "Integer",
            Some("start"),
            "32-bit integer",
        );
        refused(
            "\n      <Real/>",
            "",
            r#"name="y""#,
            "ScalarVariable",
            None,
            "no type element",
        );
        refused(
            r#"<Integer start="3"/>"#,
            r#"<Integer start="3"/><Real/>"#,
            r#"<Integer start="3"/><Real/>"#,
            "Real",
            None,
            "exactly one",
        );
        refused(
            r#"name="mode""#,
            r#"name="k""#,
            r#"name="k" valueReference="3""#,
            "ScalarVariable",
            Some("name"),
            "already the name of the variable on line 6",
        );
        refused(
            r#"declaredType="Modes" "#,
            "",
            "<Enumeration",
            "Enumeration",
            Some("declaredType"),
            "required, but missing",
        );
        refused(
            r#"index="4""#,
            r#"index="9""#,
            r#"index="9""#,
            "Unknown",
            Some("index"),
            "9 in <Outputs> is not the index of a variable (1..4)",
        );
        refused(
            r#"dependencies="1 2""#,
            r#"dependencies="1 5""#,
            "1 5",
            "Unknown",
            Some("dependencies"),
            "5 is not the index",
        );
        refused(
            r#"dependencies="1 2""#,
            r#"dependencies="1 two""#,
            "1 two",
            "Unknown",
            Some("dependencies"),
            "'two' is not a variable index",
        );
        refused(
            r#"<Unknown index="3" dependencies"#,
            r#"<Unknown index="1" dependencies"#,
            r#"<Unknown index="1""#,
            "Unknown",
            Some("index"),
            "'k' of causality parameter",
        );
        refused(
            "</Outputs>",
            "</Output>",
            "</Output>",
            "Outputs",
            None,
            "malformed XML",
        );
        refused(
            r#"<DefaultExperiment startTime="0" stopTime="10" stepSize="0.5"/>"#,
            "<DefaultExperiment/>\n  <DefaultExperiment/>",
            "<DefaultExperiment/>\n  <ModelVariables>",
            "DefaultExperiment",
            None,
            "only once",
        );
    }

    #[test]
    fn errors_display_file_line_element_and_attribute() {
        let doc = VALID.replacen(r#"valueReference="2""#, r#"valueReference="x""#, 1);
        let e = ModelDescription::parse(&doc, "M.fmu:modelDescription.xml").unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "M.fmu:modelDescription.xml:{}: <ScalarVariable> attribute 'valueReference': \
                 'x' is not an unsigned 32-bit integer",
                line_of(&doc, r#"valueReference="x""#)
            )
        );
    }

    #[test]
    fn a_document_that_is_no_model_description_is_refused() {
        let e = ModelDescription::parse(
            "<?xml version=\"1.0\"?>\n<ssd:SystemStructureDescription/>",
            "x.xml",
        )
        .unwrap_err();
        assert_eq!(
            (e.line, e.element.as_str()),
            (2, "ssd:SystemStructureDescription")
        );
        assert!(e.message.contains("must be <fmiModelDescription>"), "{e}");

        let mut bytes = VALID.as_bytes().to_vec();
        let at = VALID.find("Gain").unwrap();
        bytes[at] = 0xff;
        let e = ModelDescription::parse_bytes(&bytes, "x.xml").unwrap_err();
        assert_eq!(e.line, line_of(VALID, "Gain"));
        assert!(e.message.contains("UTF-8"), "{e}");
    }
}
