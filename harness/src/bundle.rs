//! `harness bundle`: a system as a self-contained SSP 1.0 archive that any
//! SSP 1.0 tool opens, without this harness's shorthand (docs/ssp.md,
//! "Bundles").
//!
//! The archive holds `SystemStructure.ssd` (plain connectors and
//! connections), the components' FMUs under `resources/`, and the parameter
//! values the components still have in `resources/parameters.ssv`, bound
//! by the system (with the `npc` feature, [`crate::variants`] has the FMUs
//! of this project carry theirs first). Every output of every component is
//! declared as a connector, and every connected input, so a master that
//! exchanges only declared connectors (fmpy's) moves and records them all.
//! The chosen component outputs become output connectors of the system;
//! with [`BundleOptions::system_connectors`], so do the Real outputs that
//! depend on no input, and each input that the system declares but no
//! connection feeds becomes an input connector of the system.

use crate::fmu::{self, Causality, Dependencies, ImportError, ModelDescription, VariableType};
use crate::output::{OutputError, OutputFile};
use crate::ssp::{
    self, BoundaryConnection, Connector, ConnectorKind, DEFAULT_SSD, ScalarType, SspError, System,
};
use crate::text::excerpt;
use crate::unpack;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// Where the bundle keeps the parameter values, relative to its root.
pub const PARAMETER_FILE: &str = "resources/parameters.ssv";

/// Why a bundle could not be written.
#[derive(Debug)]
pub enum BundleError {
    /// A component's FMU cannot be read.
    Import(ImportError),
    /// `--output` names no output of the system, or a name is used twice.
    Usage(String),
    /// The FMU file cannot be read, or is larger than an archive entry may be.
    Read { path: PathBuf, problem: String },
    /// The archive cannot be written.
    Write { path: PathBuf, problem: String },
    /// The destination cannot take a result file.
    Output(OutputError),
    /// The written archive does not read back (a bug of this module).
    ReadBack(SspError),
}

impl fmt::Display for BundleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BundleError::Import(e) => write!(f, "{e}"),
            BundleError::Usage(message) => f.write_str(message),
            BundleError::Read { path, problem } => {
                write!(f, "cannot bundle {}: {problem}", path.display())
            }
            BundleError::Write { path, problem } => {
                write!(f, "writing {}: {problem}", path.display())
            }
            BundleError::Output(e) => write!(f, "{e}"),
            BundleError::ReadBack(e) => write!(f, "the bundle does not read back: {e}"),
        }
    }
}

impl std::error::Error for BundleError {}

/// What a bundle exposes beyond its components.
#[derive(Debug, Clone, Default)]
pub struct BundleOptions {
    /// Component outputs that become output connectors of the system,
    /// `[NAME=]component.variable`.
    pub outputs: Vec<String>,
    /// Also make the open inputs the system declares its input connectors,
    /// and (without `outputs`) the Real outputs that depend on no input
    /// (a plant's) its output connectors. Some tools need them (fmucontainer
    /// exposes only these), others refuse them (libcosim).
    pub system_connectors: bool,
}

/// What a bundle exposes: the names of its system connectors.
#[derive(Debug, Clone, PartialEq)]
pub struct Bundled {
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// The connector type of a variable the harness exchanges, if it is one.
fn scalar_type(ty: &VariableType) -> Option<ScalarType> {
    match ty {
        VariableType::Real { .. } => Some(ScalarType::Real),
        VariableType::Integer { .. } | VariableType::Enumeration { .. } => {
            Some(ScalarType::Integer)
        }
        VariableType::Boolean { .. } => Some(ScalarType::Boolean),
        VariableType::String { .. } => None,
    }
}

/// The Real outputs that depend on no input (a plant's outputs): the
/// default output connectors of a bundle.
fn outputs_without_feedthrough(description: &ModelDescription) -> Vec<String> {
    let is_input = |index: usize| {
        index
            .checked_sub(1)
            .and_then(|i| description.variables.get(i))
            .is_some_and(|v| v.causality == Causality::Input)
    };
    description
        .outputs
        .iter()
        .filter(
            |u| matches!(&u.dependencies, Dependencies::Only(d) if !d.iter().any(|&i| is_input(i))),
        )
        .filter_map(|u| description.variables.get(u.index.checked_sub(1)?))
        .filter(|v| v.causality == Causality::Output && matches!(v.ty, VariableType::Real { .. }))
        .map(|v| v.name.clone())
        .collect()
}

/// A file name made of letters, digits, `.`, `-` and `_` only, so that it
/// is its own URI, distinct from `taken` (compared ignoring case, as the
/// unpacker does).
fn resource_name(source: &Path, taken: &mut HashSet<String>) -> String {
    let stem: String = source
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let stem = if stem.is_empty() { "fmu".into() } else { stem };
    let mut name = format!("{stem}.fmu");
    let mut n = 2;
    while !taken.insert(name.to_ascii_lowercase()) {
        name = format!("{stem}_{n}.fmu");
        n += 1;
    }
    name
}

/// Copies the FMU file at `path` into `to`, an entry of the archive `out`,
/// in pieces, so that a bundle's memory does not grow with its FMUs;
/// refuses one larger than an archive entry may unpack to.
fn copy_fmu(path: &Path, to: &mut impl Write, out: &Path) -> Result<(), BundleError> {
    let limit = unpack::limits().entry;
    let fail = |problem: String| BundleError::Read {
        path: path.to_path_buf(),
        problem,
    };
    let mut file = File::open(path).map_err(|e| fail(e.to_string()))?;
    let mut buffer = vec![0; 1 << 16];
    let mut copied = 0u64;
    loop {
        let n = match file.read(&mut buffer) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            read => read.map_err(|e| fail(e.to_string()))?,
        };
        if n == 0 {
            return Ok(());
        }
        copied += n as u64;
        if copied > limit {
            return Err(fail(format!(
                "it is larger than {limit} bytes, the most an archive entry may unpack to"
            )));
        }
        to.write_all(&buffer[..n]).map_err(|e| BundleError::Write {
            path: out.to_path_buf(),
            problem: e.to_string(),
        })?;
    }
}

/// The system as a bundle: sources under `resources/`, every output and
/// connected input declared, the system connectors `options` asks for.
/// Returns it with the FMU file of each resource.
fn bundled_system(
    system: &System,
    options: &BundleOptions,
) -> Result<(System, Vec<(String, PathBuf)>), BundleError> {
    let outputs = &options.outputs;
    let mut descriptions: HashMap<&Path, ModelDescription> = HashMap::new();
    let mut resources: Vec<(String, PathBuf)> = Vec::new();
    let mut uri_of: HashMap<&Path, String> = HashMap::new();
    let mut taken = HashSet::new();
    for c in &system.components {
        if descriptions.contains_key(c.source.as_path()) {
            continue;
        }
        let description = fmu::read_description(&c.source).map_err(BundleError::Import)?;
        descriptions.insert(&c.source, description);
        let name = resource_name(&c.source, &mut taken);
        uri_of.insert(&c.source, format!("resources/{name}"));
        resources.push((format!("resources/{name}"), c.source.clone()));
    }

    let mut fed: HashSet<(&str, &str)> = system
        .connections
        .iter()
        .map(|c| (c.end_element.as_str(), c.end_connector.as_str()))
        .collect();
    let system_inputs: HashSet<&str> = system
        .connectors
        .iter()
        .filter(|c| c.kind == ConnectorKind::Input)
        .map(|c| c.name.as_str())
        .collect();
    fed.extend(
        system
            .boundary
            .iter()
            .filter(|b| system_inputs.contains(b.system_connector.as_str()))
            .map(|b| (b.element.as_str(), b.connector.as_str())),
    );

    let mut bundle = system.clone();
    bundle.archive = None;
    let mut names: HashSet<String> = system.connectors.iter().map(|c| c.name.clone()).collect();
    let mut open_inputs: Vec<(String, String)> = Vec::new();
    for c in &mut bundle.components {
        let description = &descriptions[c.source.as_path()];
        c.source_uri = uri_of[c.source.as_path()].clone();
        // Parameter connectors stay as declared. Every output is declared,
        // and every input a connection feeds; an input the system declared
        // but left unconnected is open, and fed by a system input. Other
        // inputs stay undeclared: no master sets them.
        let declared: HashSet<String> = c
            .connectors
            .iter()
            .filter(|k| k.kind == ConnectorKind::Input)
            .map(|k| k.name.clone())
            .collect();
        c.connectors
            .retain(|k| !matches!(k.kind, ConnectorKind::Input | ConnectorKind::Output));
        for v in &description.variables {
            let Some(data_type) = scalar_type(&v.ty) else {
                continue;
            };
            let kind = match v.causality {
                Causality::Output => ConnectorKind::Output,
                Causality::Input if fed.contains(&(c.name.as_str(), v.name.as_str())) => {
                    ConnectorKind::Input
                }
                Causality::Input if options.system_connectors && declared.contains(&v.name) => {
                    open_inputs.push((c.name.clone(), v.name.clone()));
                    ConnectorKind::Input
                }
                _ => continue,
            };
            c.connectors.push(Connector {
                name: v.name.clone(),
                kind,
                data_type: Some(data_type),
                line: 0,
            });
        }
    }

    let unique = variables_named_once(open_inputs.iter().map(|(_, v)| v.as_str()));
    for (component, variable) in &open_inputs {
        let name = connector_name(&mut names, component, variable, &unique);
        push_boundary(
            &mut bundle,
            &name,
            ConnectorKind::Input,
            component,
            variable,
        );
    }

    let chosen: Vec<(Option<String>, String, String)> =
        if outputs.is_empty() && options.system_connectors {
            system
                .components
                .iter()
                .flat_map(|c| {
                    outputs_without_feedthrough(&descriptions[c.source.as_path()])
                        .into_iter()
                        .map(|v| (None, c.name.clone(), v))
                })
                .collect()
        } else {
            outputs
                .iter()
                .map(|o| output_choice(o, &bundle, &descriptions))
                .collect::<Result<_, _>>()?
        };
    let unique = variables_named_once(chosen.iter().map(|(_, _, v)| v.as_str()));
    for (given, component, variable) in &chosen {
        let name = match given {
            Some(name) => {
                if !names.insert(name.clone()) {
                    return Err(BundleError::Usage(format!(
                        "--output {name}=...: the system has a connector named '{}' already",
                        excerpt(name)
                    )));
                }
                name.clone()
            }
            None => connector_name(&mut names, component, variable, &unique),
        };
        push_boundary(
            &mut bundle,
            &name,
            ConnectorKind::Output,
            component,
            variable,
        );
    }
    Ok((bundle, resources))
}

/// The variable names that occur once in `names`.
fn variables_named_once<'a>(names: impl Iterator<Item = &'a str>) -> HashSet<&'a str> {
    let mut count: HashMap<&str, usize> = HashMap::new();
    for name in names {
        *count.entry(name).or_default() += 1;
    }
    count
        .into_iter()
        .filter(|&(_, n)| n == 1)
        .map(|(name, _)| name)
        .collect()
}

/// The name of the system connector of `component.variable`: the
/// variable's name where it is `unique`, else `component_variable`, made
/// distinct from the names `taken` (and added to them).
fn connector_name(
    taken: &mut HashSet<String>,
    component: &str,
    variable: &str,
    unique: &HashSet<&str>,
) -> String {
    let mut name = if unique.contains(variable) {
        variable.to_owned()
    } else {
        format!("{component}_{variable}")
    };
    let mut n = 2;
    while !taken.insert(name.clone()) {
        name = format!("{component}_{variable}_{n}");
        n += 1;
    }
    name
}

/// Declares the system connector `name` of `kind` and connects it to
/// `component.variable`.
fn push_boundary(
    system: &mut System,
    name: &str,
    kind: ConnectorKind,
    component: &str,
    variable: &str,
) {
    let data_type = system
        .components
        .iter()
        .find(|c| c.name == component)
        .and_then(|c| c.connectors.iter().find(|k| k.name == variable))
        .and_then(|k| k.data_type);
    system.connectors.push(Connector {
        name: name.to_owned(),
        kind,
        data_type,
        line: 0,
    });
    system.boundary.push(BoundaryConnection {
        system_connector: name.to_owned(),
        element: component.to_owned(),
        connector: variable.to_owned(),
        line: 0,
    });
}

/// `--output [NAME=]component.variable`: the name (if given), the component
/// and the output variable.
fn output_choice(
    text: &str,
    system: &System,
    descriptions: &HashMap<&Path, ModelDescription>,
) -> Result<(Option<String>, String, String), BundleError> {
    let (name, full) = match text.split_once('=') {
        Some((name, full)) if !name.is_empty() => (Some(name.to_owned()), full),
        Some(_) => {
            return Err(BundleError::Usage(format!(
                "--output '{}': the connector name before '=' is empty",
                excerpt(text)
            )));
        }
        None => (None, text),
    };
    if let Some((i, variable)) = ssp::component_variable(&system.components, full) {
        let c = &system.components[i];
        let found = descriptions[c.source.as_path()]
            .variables
            .iter()
            .find(|v| v.name == variable);
        return match found {
            Some(v) if v.causality == Causality::Output && scalar_type(&v.ty).is_some() => {
                Ok((name, c.name.clone(), variable.to_owned()))
            }
            _ => Err(BundleError::Usage(format!(
                "--output '{}': component '{}' has no Real, Integer or Boolean output '{}'",
                excerpt(text),
                c.name,
                excerpt(variable)
            ))),
        };
    }
    Err(BundleError::Usage(format!(
        "--output '{}': expected [NAME=]component.variable naming a component of the system",
        excerpt(text)
    )))
}

/// Writes `system` as the SSP 1.0 archive `out` (a `.ssp` file), with the
/// system connectors `options` asks for. The archive is written as an
/// [`OutputFile`] (created exclusively beside `out`), read back, and only
/// then renamed to `out`.
pub fn bundle(
    system: &System,
    out: &Path,
    options: &BundleOptions,
) -> Result<Bundled, BundleError> {
    if out.extension().and_then(|e| e.to_str()) != Some("ssp") {
        return Err(BundleError::Usage(format!(
            "--out {}: an SSP archive's name ends in .ssp",
            out.display()
        )));
    }
    // Created first: an unwritable destination is refused before any work.
    let mut archive = OutputFile::create_regular(out).map_err(BundleError::Output)?;
    let (bundle, resources) = bundled_system(system, options)?;
    let write_fail = |problem: &dyn fmt::Display| BundleError::Write {
        path: out.to_path_buf(),
        problem: problem.to_string(),
    };
    let has_parameters = bundle.components.iter().any(|c| !c.parameters.is_empty());
    let mut texts = vec![(
        DEFAULT_SSD,
        ssp::write_with_parameter_file(&bundle, PARAMETER_FILE),
    )];
    if has_parameters {
        texts.push((PARAMETER_FILE, ssp::parameter_file(&bundle)));
    }
    let options = |method| {
        SimpleFileOptions::default()
            .compression_method(method)
            .last_modified_time(DateTime::default())
            .unix_permissions(0o644)
    };
    let mut zip = ZipWriter::new(archive.file());
    for (name, text) in texts {
        zip.start_file(name, options(CompressionMethod::Deflated))
            .map_err(|e| write_fail(&e))?;
        zip.write_all(text.as_bytes()).map_err(|e| write_fail(&e))?;
    }
    for (entry, source) in &resources {
        // An FMU is compressed already.
        zip.start_file(entry.as_str(), options(CompressionMethod::Stored))
            .map_err(|e| write_fail(&e))?;
        copy_fmu(source, &mut zip, out)?;
    }
    zip.finish().map_err(|e| write_fail(&e))?;
    let read_back = ssp::load(archive.temporary_path()).map_err(BundleError::ReadBack)?;
    let exposed = Bundled {
        inputs: connector_names(&read_back, ConnectorKind::Input),
        outputs: connector_names(&read_back, ConnectorKind::Output),
    };
    drop(read_back);
    archive.commit().map_err(BundleError::Output)?;
    Ok(exposed)
}

fn connector_names(system: &System, kind: ConnectorKind) -> Vec<String> {
    system
        .connectors
        .iter()
        .filter(|c| c.kind == kind)
        .map(|c| c.name.clone())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_names_are_uris_and_distinct_ignoring_case() {
        let mut taken = HashSet::new();
        let names: Vec<String> = ["a/My Plant.fmu", "b/my plant.fmu", "c/ü.fmu"]
            .iter()
            .map(|p| resource_name(Path::new(p), &mut taken))
            .collect();
        assert_eq!(names, ["My_Plant.fmu", "my_plant_2.fmu", "_.fmu"]);
    }
}
