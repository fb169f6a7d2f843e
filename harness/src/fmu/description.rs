//! `modelDescription.xml` of an FMI 2.0 Co-Simulation FMU: what an importer
//! needs to instantiate it, address its variables and order its outputs.
//!
//! The parser checks what it reads (FMI 2.0 standard, section 2.2): every
//! error names the file, the line, the element and the attribute.

use crate::text::{excerpt, number};
use crate::xml::{self, Element};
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
    /// The position in `variables` of each name, for [`Self::variable`].
    by_name: HashMap<String, usize>,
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
    /// The type element's `min` and `max` (Real, Integer, Enumeration).
    pub range: Range,
}

/// A variable's declared bounds, either of which may be absent.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Range {
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Range {
    /// Whether `x` is within the bounds.
    pub fn contains(&self, x: f64) -> bool {
        self.min.is_none_or(|m| x >= m) && self.max.is_none_or(|m| x <= m)
    }
}

impl fmt::Display for Range {
    /// `[min, max]`, an absent bound left empty.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let bound = |b: Option<f64>| b.map_or(String::new(), |b| b.to_string());
        write!(f, "[{}, {}]", bound(self.min), bound(self.max))
    }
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
        self.by_name.get(name).map(|&i| &self.variables[i])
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
        let error = |line, element: Option<String>, message| DescriptionError {
            file: file.to_string(),
            line,
            element: element.unwrap_or_else(|| "fmiModelDescription".into()),
            attribute: None,
            message,
        };
        let text = xml::decode(bytes).map_err(|(line, message)| error(line, None, message))?;
        let root = xml::parse(text).map_err(|e| error(e.line, e.element, e.message))?;
        read_root(&Tag {
            element: &root,
            file,
        })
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
        write!(
            f,
            "{}:{}: <{}>",
            self.file,
            self.line,
            excerpt(&self.element)
        )?;
        if let Some(attribute) = &self.attribute {
            write!(f, " attribute '{attribute}'")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for DescriptionError {}

/// One element of the document, with the file errors name.
struct Tag<'e> {
    element: &'e Element,
    file: &'e str,
}

type Parsed<T> = Result<T, DescriptionError>;

impl<'e> Tag<'e> {
    fn name(&self) -> &str {
        &self.element.qname
    }

    /// An error at the element, or at its attribute `attribute`.
    fn error(&self, attribute: Option<&str>, message: String) -> DescriptionError {
        DescriptionError {
            file: self.file.to_string(),
            line: attribute.map_or(self.element.line, |a| self.element.line_of(a)),
            element: self.element.qname.to_string(),
            attribute: attribute.map(str::to_string),
            message,
        }
    }

    /// The child elements called `local`.
    fn children(&self, local: &'e str) -> impl Iterator<Item = Tag<'e>> + 'e {
        let file = self.file;
        self.element
            .children
            .iter()
            .filter(move |c| *c.local == *local)
            .map(move |element| Tag { element, file })
    }

    fn optional(&self, name: &str) -> Option<&'e str> {
        self.element.attribute(name)
    }

    fn missing(&self, name: &str) -> DescriptionError {
        self.error(Some(name), "required, but missing".into())
    }

    fn required(&self, name: &str) -> Parsed<&'e str> {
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
                parse(v).map_err(|expected| {
                    self.error(Some(name), format!("'{}' is not {expected}", excerpt(v)))
                })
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

    /// A real attribute that must be a finite number: a time, a step size,
    /// a tolerance (Rust reads `NaN` and `inf` as numbers).
    fn finite(&self, name: &str) -> Parsed<Option<f64>> {
        let value = self.real(name)?;
        match value {
            Some(v) if !v.is_finite() => {
                Err(self.error(Some(name), format!("{} is not a finite number", number(v))))
            }
            _ => Ok(value),
        }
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

/// The attributes of `<fmiModelDescription>`.
struct Header {
    fmi_version: String,
    model_name: String,
    guid: String,
    description: Option<String>,
    generation_tool: Option<String>,
    naming: NamingConvention,
}

/// Reads the model description rooted at `root`.
fn read_root(root: &Tag) -> Parsed<ModelDescription> {
    if root.element.local.as_ref() != "fmiModelDescription" {
        return Err(root.error(
            None,
            format!(
                "the root element must be <fmiModelDescription>, not <{}>",
                excerpt(root.name())
            ),
        ));
    }
    let header = header(root)?;
    let co_simulation = match single(root, "CoSimulation")? {
        Some(tag) => co_simulation(&tag)?,
        None => {
            let only = if root.children("ModelExchange").next().is_some() {
                " (it is for Model Exchange only)"
            } else {
                ""
            };
            return Err(root.error(
                None,
                format!(
                    "the FMU has no <CoSimulation> element{only}; this importer runs FMI 2.0 \
                     Co-Simulation FMUs"
                ),
            ));
        }
    };
    let default_experiment = match single(root, "DefaultExperiment")? {
        Some(tag) => DefaultExperiment {
            start_time: tag.finite("startTime")?,
            stop_time: tag.finite("stopTime")?,
            step_size: tag.finite("stepSize")?,
            tolerance: tag.finite("tolerance")?,
        },
        None => DefaultExperiment::default(),
    };
    let mut log_categories = Vec::new();
    for list in root.children("LogCategories") {
        for category in list.children("Category") {
            log_categories.push(category.required("name")?.to_string());
        }
    }
    let (variables, by_name) = match single(root, "ModelVariables")? {
        Some(list) => model_variables(&list)?,
        None => Default::default(),
    };
    let (outputs, initial_unknowns) = match single(root, "ModelStructure")? {
        Some(structure) => (
            unknowns(&structure, "Outputs", &variables)?,
            unknowns(&structure, "InitialUnknowns", &variables)?,
        ),
        None => (Vec::new(), Vec::new()),
    };
    Ok(ModelDescription {
        fmi_version: header.fmi_version,
        model_name: header.model_name,
        guid: header.guid,
        description: header.description,
        generation_tool: header.generation_tool,
        variable_naming_convention: header.naming,
        co_simulation,
        log_categories,
        default_experiment,
        variables,
        outputs,
        initial_unknowns,
        by_name,
    })
}

/// The child `<name>` of `parent`, which may appear once.
fn single<'e>(parent: &Tag<'e>, name: &'static str) -> Parsed<Option<Tag<'e>>> {
    let mut found = parent.children(name);
    let first = found.next();
    if let Some(second) = found.next() {
        return Err(second.error(None, format!("<{name}> may appear only once")));
    }
    Ok(first)
}

/// The `<ScalarVariable>`s of `<ModelVariables>`, each with its type, and
/// the position of each name.
fn model_variables(list: &Tag) -> Parsed<(Vec<ScalarVariable>, HashMap<String, usize>)> {
    let mut variables = Vec::new();
    let mut lines = Vec::new();
    let mut by_name: HashMap<String, usize> = HashMap::new();
    // Per base type (an enumeration is set as an Integer) and value
    // reference, the first variable that has them.
    let mut by_reference: HashMap<(u8, u32), usize> = HashMap::new();
    for tag in list.children("ScalarVariable") {
        let variable = scalar_variable(&tag)?;
        if let Some(&first) = by_name.get(&variable.name) {
            return Err(tag.error(
                Some("name"),
                format!(
                    "'{}' is already the name of the variable on line {}",
                    excerpt(&variable.name),
                    lines[first]
                ),
            ));
        }
        let mut types = tag.element.children.iter().filter(|c| {
            matches!(
                c.local.as_ref(),
                "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
            )
        });
        let typed = |element| Tag {
            element,
            file: tag.file,
        };
        let (ty, range) = match types.next() {
            Some(element) => {
                let t = typed(element);
                let bounded =
                    matches!(t.element.local.as_ref(), "Real" | "Integer" | "Enumeration");
                let range = if bounded {
                    Range {
                        min: t.real("min")?,
                        max: t.real("max")?,
                    }
                } else {
                    Range::default()
                };
                (variable_type(&t)?, range)
            }
            None => {
                return Err(tag.error(
                    None,
                    format!(
                        "variable '{}' has no type element (Real, Integer, Boolean, String or \
                         Enumeration)",
                        excerpt(&variable.name)
                    ),
                ));
            }
        };
        if let Some(second) = types.next() {
            return Err(typed(second).error(
                None,
                format!(
                    "variable '{}' already has the type element <{}>; a variable has exactly one",
                    excerpt(&variable.name),
                    ty.name()
                ),
            ));
        }
        let base = match ty {
            VariableType::Real { .. } => 0,
            VariableType::Integer { .. } | VariableType::Enumeration { .. } => 1,
            VariableType::Boolean { .. } => 2,
            VariableType::String { .. } => 3,
        };
        let key = (base, variable.value_reference);
        if let Some(&first) = by_reference.get(&key) {
            let alias: &ScalarVariable = &variables[first];
            if alias.causality != variable.causality {
                return Err(tag.error(
                    Some("valueReference"),
                    format!(
                        "{} ({}) is also the value reference of '{}' ({}) on line {}: variables \
                         that share one are aliases, one value, and must have one causality",
                        variable.value_reference,
                        variable.causality.xml_name(),
                        excerpt(&alias.name),
                        alias.causality.xml_name(),
                        lines[first]
                    ),
                ));
            }
        } else {
            by_reference.insert(key, variables.len());
        }
        by_name.insert(variable.name.clone(), variables.len());
        lines.push(tag.element.line);
        variables.push(ScalarVariable {
            ty,
            range,
            ..variable
        });
    }
    Ok((variables, by_name))
}

/// The `<Unknown>`s of the list `<name>` (`Outputs` or `InitialUnknowns`)
/// of `<ModelStructure>`, checked against the variables.
fn unknowns(
    structure: &Tag,
    name: &'static str,
    variables: &[ScalarVariable],
) -> Parsed<Vec<Unknown>> {
    let count = variables.len();
    let in_range = |i: usize| (1..=count).contains(&i);
    let mut found = Vec::new();
    let mut listed = vec![false; count + 1];
    for list in structure.children(name) {
        for tag in list.children("Unknown") {
            let unknown = unknown(&tag, &mut listed)?;
            if !in_range(unknown.index) {
                return Err(tag.error(
                    Some("index"),
                    format!(
                        "{} in <{name}> is not the index of a variable (1..{count})",
                        unknown.index
                    ),
                ));
            }
            let variable = &variables[unknown.index - 1];
            if name == "Outputs" && variable.causality != Causality::Output {
                return Err(tag.error(
                    Some("index"),
                    format!(
                        "{} is variable '{}' of causality {}, but <Outputs> lists outputs only",
                        unknown.index,
                        excerpt(&variable.name),
                        variable.causality.xml_name()
                    ),
                ));
            }
            found.push(unknown);
        }
    }
    Ok(found)
}

fn header(tag: &Tag) -> Parsed<Header> {
    let version = tag.required("fmiVersion")?;
    if version != "2.0" {
        return Err(tag.error(
            Some("fmiVersion"),
            format!(
                "'{}': this importer reads FMI 2.0 model descriptions (fmiVersion=\"2.0\")",
                excerpt(version)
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
            format!(
                "'{}' is not a file name (it names the binary)",
                excerpt(model_identifier)
            ),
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
        range: Range::default(),
    })
}

fn variable_type(tag: &Tag) -> Parsed<VariableType> {
    let integer = parse_integer::<i32>("a 32-bit integer");
    Ok(match tag.element.local.as_ref() {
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

/// An `<Unknown>`: its index, and its dependencies, each the index of a
/// variable (`listed` has a place for each, and comes back all false),
/// none twice: a list is a set, so it holds at most as many indices as there
/// are variables, and its parsed form is at most four times its text.
fn unknown(tag: &Tag, listed: &mut [bool]) -> Parsed<Unknown> {
    let index = tag.required_parsed("index", parse_integer("a variable index (1, 2, ...)"))?;
    let dependencies = match tag.optional("dependencies") {
        None => Dependencies::All,
        Some(list) => {
            let count = listed.len() - 1;
            let mut indices = Vec::new();
            let fail = |message: String| tag.error(Some("dependencies"), message);
            for item in list.split_whitespace() {
                let Ok(i) = item.parse::<usize>() else {
                    return Err(fail(format!(
                        "'{}' is not a variable index (1, 2, ...)",
                        excerpt(item)
                    )));
                };
                if !(1..=count).contains(&i) {
                    return Err(fail(format!(
                        "{i} is not the index of a variable (1..{count})"
                    )));
                }
                if listed[i] {
                    return Err(fail(format!(
                        "{i} is listed twice: the dependencies are a set of variables"
                    )));
                }
                listed[i] = true;
                indices.push(i);
            }
            for &i in &indices {
                listed[i] = false;
            }
            Dependencies::Only(indices)
        }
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
        for (bad, says) in [
            ("NaN", "NaN is not a finite"),
            ("-inf", "-inf is not a finite"),
        ] {
            refused(
                r#"stepSize="0.5""#,
                &format!(r#"stepSize="{bad}""#),
                "stepSize",
                "DefaultExperiment",
                Some("stepSize"),
                says,
            );
        }
        refused(
            r#"stopTime="10""#,
            r#"stopTime="inf""#,
            "stopTime",
            "DefaultExperiment",
            Some("stopTime"),
            "inf is not a finite",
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
            "not well-formed XML",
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
            "<?xml version=\"1.0\"?>\n<ssd:SystemStructureDescription xmlns:ssd=\"urn:ssd\"/>",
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
