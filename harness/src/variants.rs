//! Systems whose parameters reach every master: each component made of one
//! of this project's FMUs becomes an FMU variant of its own (fmi-export's
//! `variant`), carrying the component's parameter values as its start
//! values, in the timing asked for (docs/ssp.md, "Which files are
//! portable").
//!
//! In the decoupled timing a same-sample design is shifted by what that
//! timing costs the loop ([`fmu_npc::timing`]), and each input that one of
//! these FMUs feeds starts at what the FMU outputs at the start, which is
//! what the first step of the decoupled timing takes. Input signals
//! (`--input`) become SignalTable components. The FMUs of others are kept
//! as they are; in the decoupled timing only when nothing of them depends
//! on a master: no parameter values to carry, no output that follows an
//! input of its communication point.

use crate::bundle::BundleError;
use crate::cleanup::{self, Registration};
use crate::fmu::{self, Causality, Dependencies, ModelDescription, VariableType};
use crate::ssp::{self, Component, Connection, System, Value};
use crate::table::{CsvRows, push_number};
use crate::text::excerpt;
use crate::unpack::Unpacked;
use fmi_export::model::Standard;
use fmi_export::variables::{Kind, Start, Table};
use fmi_export::variant::VARIANT_FILE;
use fmi_export::{Model, ModelEntry, Timing, Variant, registry};
use fmu_npc::models::{MODELS, SignalTable};
use fmu_npc::signal::{MAX_TABLE_BYTES, MAX_TABLE_ROWS};
use std::collections::{HashMap, HashSet};
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use tempfile::TempDir;
use zip::ZipWriter;

/// The parameter every sampled NPC FMU holds its sample period in.
const SAMPLE_PERIOD: &str = crate::npc::STEP_PARAMETER;
/// The file a SignalTable component's table is kept in, in its resources.
const TABLE_FILE: &str = "table.csv";

/// A system whose components of this project carry their parameters, and
/// the folder their FMUs are written to (removed when this is dropped).
pub struct Carried {
    pub system: System,
    /// What was changed for the timing, one sentence each, for the user.
    pub notes: Vec<String>,
    _workspace: TempDir,
    _registration: Registration,
}

/// One component of this project: its model, the variant it is (its
/// parameters as start values) and the unpacked FMU its files come from.
struct Ours {
    entry: &'static ModelEntry,
    variant: Variant,
    /// The folder of the unpacked FMU its files are copied from: its own,
    /// or for a SignalTable from `--input` another component's.
    files: PathBuf,
    _unpacked: Option<Unpacked>,
    /// For a SignalTable: the table's text.
    table: Option<String>,
}

fn usage(message: String) -> BundleError {
    BundleError::Usage(message)
}

/// The model and variant of this project that `description` (unpacked at
/// `dir`) is, if it is one; an FMU of a model of this project that another
/// build wrote is refused, since its binary would not accept the variant.
fn recognise(
    source: &Path,
    description: &ModelDescription,
    dir: &Path,
) -> Result<Option<(&'static ModelEntry, Variant)>, BundleError> {
    let identifier = &description.co_simulation.model_identifier;
    let Some(entry) = registry::by_identifier(MODELS, identifier) else {
        return Ok(None);
    };
    if !description
        .generation_tool
        .as_deref()
        .is_some_and(|t| t.starts_with(fmu_npc::models::PACKAGE.name))
    {
        return Ok(None);
    }
    let variant = match Variant::read(&dir.join("resources")) {
        Ok(Some((model, variant))) if model == *identifier => variant,
        Ok(Some((model, _))) => {
            return Err(usage(format!(
                "{}: its {VARIANT_FILE} names model {model}, its model description {identifier}",
                source.display()
            )));
        }
        Ok(None) => Variant::default(),
        Err(e) => return Err(usage(format!("{}: {e}", source.display()))),
    };
    let guid = (entry.documents)(&variant)
        .map_err(|e| usage(format!("{}: {e}", source.display())))?
        .guid;
    if guid != description.guid {
        return Err(usage(format!(
            "{} is a {identifier} FMU of another build (GUID {}, this harness's is {guid}): \
             repack it with this harness (harness pack) to bundle it",
            source.display(),
            description.guid
        )));
    }
    Ok(Some((entry, variant)))
}

/// `value` as the start value of `variable` (a parameter or input of
/// `table`) of component `component`, or why it cannot be one.
fn start_of(table: &Table, component: &str, name: &str, value: &Value) -> Result<Start, String> {
    let v = table
        .by_name(name)
        .ok_or_else(|| format!("component {component} has no variable '{}'", excerpt(name)))?;
    match (v.kind, value) {
        (Kind::Real, Value::Real(x)) => Ok(Start::Real(*x)),
        (Kind::Real, Value::Integer(x)) => Ok(Start::Real(f64::from(*x))),
        (Kind::Integer, Value::Integer(x)) => Ok(Start::Integer(*x)),
        (Kind::Boolean, Value::Boolean(x)) => Ok(Start::Boolean(*x)),
        (Kind::String, Value::String(x)) => Ok(Start::String(x.clone())),
        (kind, _) => Err(format!(
            "{component}.{name}: a value of another type for a {} variable",
            kind.xml_name()
        )),
    }
}

/// The start value of Integer parameter `name` in `table`.
fn integer_start(table: &Table, name: &str) -> i32 {
    match table.by_name(name).and_then(|v| v.start.clone()) {
        Some(Start::Integer(x)) => x,
        _ => 0,
    }
}

/// `base` made into a component name (letters, digits and `_`) that is
/// not in `taken`, and added to it.
fn unique_name(base: &str, taken: &mut HashSet<String>) -> String {
    let base: String = base
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let mut name = base.clone();
    let mut n = 2;
    while !taken.insert(name.clone()) {
        name = format!("{base}_{n}");
        n += 1;
    }
    name
}

/// What a foreign component's FMU declares that a master's order changes.
fn master_dependence(description: &ModelDescription) -> Option<String> {
    let is_input = |index: usize| {
        index
            .checked_sub(1)
            .and_then(|i| description.variables.get(i))
            .is_some_and(|v| v.causality == Causality::Input)
    };
    description.outputs.iter().find_map(|u| {
        let name = description
            .variables
            .get(u.index.checked_sub(1)?)
            .map_or("?", |v| v.name.as_str());
        match &u.dependencies {
            Dependencies::Only(d) if !d.iter().any(|&i| is_input(i)) => None,
            _ => Some(format!(
                "its output '{}' depends on an input of the same communication point",
                excerpt(name)
            )),
        }
    })
}

/// `system` with each component of this project carried by an FMU variant
/// in `timing`, and the columns of `input` (a CSV as `harness run --input`
/// reads it) fed by SignalTable components.
pub fn carry(
    system: &System,
    timing: Timing,
    input: Option<&Path>,
) -> Result<Carried, BundleError> {
    let workspace =
        cleanup::creating(|| tempfile::Builder::new().prefix("harness-bundle-").tempdir())
            .map_err(|e| BundleError::Write {
                path: std::env::temp_dir(),
                problem: format!("cannot make a folder for the bundle's FMUs: {e}"),
            })?;
    let registration = cleanup::register(workspace.path());
    let mut carried = system.clone();
    let mut ours: Vec<Option<Ours>> = Vec::new();
    for c in &mut carried.components {
        let (unpacked, description) = fmu::unpacked(&c.source).map_err(BundleError::Import)?;
        let Some((entry, base)) = recognise(&c.source, &description, unpacked.path())? else {
            if timing == Timing::Decoupled {
                let why = if !c.parameters.is_empty() {
                    Some(format!(
                        "it has parameter values ({}...) that no FMU of it can carry",
                        c.parameters[0].name
                    ))
                } else {
                    master_dependence(&description)
                };
                if let Some(why) = why {
                    return Err(usage(format!(
                        "component {} ({}) is not an FMU of this project, and {why}: the \
                         system cannot be master-independent (bundle it with --timing \
                         same-sample for masters that honour ModelStructure)",
                        c.name,
                        c.source.display()
                    )));
                }
            }
            ours.push(None);
            continue;
        };
        let mut variant = base.clone();
        let table = (entry.table)();
        for p in &c.parameters {
            let start = start_of(&table, &c.name, &p.name, &p.value).map_err(usage)?;
            variant.set_start(&p.name, &start);
        }
        c.parameters.clear();
        ours.push(Some(Ours {
            entry,
            variant,
            files: unpacked.path().to_path_buf(),
            _unpacked: Some(unpacked),
            table: None,
        }));
    }
    if let Some(path) = input {
        add_signal_tables(&mut carried, &mut ours, path)?;
    }
    let notes = match timing {
        Timing::Decoupled => decouple(&carried, &mut ours)?,
        Timing::SameSample => {
            for o in ours.iter_mut().flatten() {
                o.variant.timing = timing;
                o.variant.hold = false;
                o.variant.steps_per_sample = None;
            }
            Vec::new()
        }
    };
    for (c, carrier) in carried.components.iter_mut().zip(&ours) {
        if let Some(o) = carrier {
            let path = workspace.path().join(format!("{}.fmu", c.name));
            write_variant(&path, o)?;
            c.source = path;
        }
    }
    Ok(Carried {
        system: carried,
        notes,
        _workspace: workspace,
        _registration: registration,
    })
}

/// The index of each component of `system` by its name.
fn component_index(system: &System) -> HashMap<&str, usize> {
    system
        .components
        .iter()
        .enumerate()
        .map(|(i, c)| (c.name.as_str(), i))
        .collect()
}

/// The connections between components of `system`, with the indices of
/// their start and end components.
fn component_connections(system: &System) -> impl Iterator<Item = (usize, usize, &Connection)> {
    let index = component_index(system);
    system.connections.iter().filter_map(move |c| {
        Some((
            *index.get(c.start_element.as_str())?,
            *index.get(c.end_element.as_str())?,
            c,
        ))
    })
}

/// Whether the FMU of a component may integrate its inputs between
/// samples: one of this project's without a sample period (a
/// continuous-time plant), or one of others.
fn integrates(ours: &Option<Ours>) -> bool {
    ours.as_ref()
        .is_none_or(|o| (o.entry.table)().sample_period().is_none())
}

/// The decoupled timing for the carried components of `system`: the
/// compensators hold their control where it feeds an FMU that integrates it
/// (or one of others, which may), every component takes the steps per
/// sample at which the loop settles within a sample, each same-sample
/// design is shifted by the samples that adds, and each input fed by a
/// carried component starts at that component's initial output. Returns
/// what it changed, for the user.
fn decouple(system: &System, ours: &mut [Option<Ours>]) -> Result<Vec<String>, BundleError> {
    let mut holds = vec![false; ours.len()];
    for (from, to, connection) in component_connections(system) {
        let Some(source) = &ours[from] else {
            continue;
        };
        let table = (source.entry.table)();
        let anticipated = table.by_name(&connection.start_connector).is_some_and(|v| {
            matches!(
                v.decoupled,
                fmi_export::variables::Decoupled::Anticipated { .. }
            )
        });
        holds[from] |= anticipated && integrates(&ours[to]);
    }
    let hold = holds.iter().any(|&h| h);
    let settling = settling_steps(system, ours, &holds)?;
    let (forward, backward) = fmu_npc::timing::added_samples(hold, settling, settling)
        .expect("a loop settles in its settling steps");
    let mut notes = vec![format!(
        "decoupled timing at {settling} or more communication steps per sample (h <= Ts/{settling}): \
         a sample's values cross the FMUs between the plant's output and its input within the \
         sample{}",
        if hold {
            format!(
                "; the control is held for the whole sample for the FMU that integrates it, \
                 which ages each control packet by {forward} sample"
            )
        } else {
            String::new()
        }
    )];
    for ((c, o), held) in system.components.iter().zip(ours.iter_mut()).zip(&holds) {
        let Some(o) = o else {
            continue;
        };
        if o.variant.timing == Timing::SameSample {
            let table = (o.entry.table)();
            let current = o
                .variant
                .apply(&table)
                .map_err(|e| usage(format!("component {}: {e}", c.name)))?;
            let shifted =
                fmu_npc::timing::decoupled_design(o.entry.identifier, (forward, backward), |p| {
                    integer_start(&current, p)
                })
                .map_err(|e| usage(format!("component {}: {e}", c.name)))?;
            let changes: Vec<String> = shifted
                .iter()
                .map(|&(p, new)| format!("{p} {} -> {new}", integer_start(&current, p)))
                .collect();
            for (p, new) in shifted {
                o.variant.set_start(p, &Start::Integer(new));
            }
            if !changes.is_empty() {
                notes.push(format!(
                    "{}: {} (the decoupled timing adds {forward} sample(s) to the control \
                     packets' age, {backward} to the measurements')",
                    c.name,
                    changes.join(", "),
                ));
            }
        }
        o.variant.timing = Timing::Decoupled;
        o.variant.hold = *held;
        o.variant.steps_per_sample = Some(settling);
    }
    start_inputs_at_initial_outputs(system, ours)?;
    Ok(notes)
}

/// The fewest communication steps per sample at which every value of a
/// sample reaches the inputs of `system` within the sample: one more than
/// the longest chain of FMUs a value crosses, through outputs that follow
/// inputs of their communication point (a held output, and one that
/// follows no input, start a chain).
fn settling_steps(
    system: &System,
    ours: &[Option<Ours>],
    holds: &[bool],
) -> Result<u32, BundleError> {
    let index = component_index(system);
    let feeds: HashMap<(usize, &str), (usize, &str)> = system
        .connections
        .iter()
        .filter_map(|c| {
            let from = *index.get(c.start_element.as_str())?;
            let to = *index.get(c.end_element.as_str())?;
            Some((
                (to, c.end_connector.as_str()),
                (from, c.start_connector.as_str()),
            ))
        })
        .collect();
    let mut chains = Chains {
        tables: ours
            .iter()
            .map(|o| o.as_ref().map(|o| (o.entry.table)()))
            .collect(),
        holds,
        feeds: &feeds,
        lengths: HashMap::new(),
        open: HashSet::new(),
    };
    let mut longest = 0;
    for &(from, output) in feeds.values() {
        longest = longest.max(chains.length(from, output).map_err(usage)?);
    }
    Ok(longest + 1)
}

/// The chains of FMUs that reach each output, memoised.
struct Chains<'s> {
    tables: Vec<Option<Table>>,
    holds: &'s [bool],
    feeds: &'s HashMap<(usize, &'s str), (usize, &'s str)>,
    lengths: HashMap<(usize, String), u32>,
    /// The outputs whose length is being found, to refuse a cycle.
    open: HashSet<(usize, String)>,
}

impl Chains<'_> {
    /// The FMUs a value crosses to reach `output` of `component` (0 for an
    /// FMU of others, which may not follow its inputs in the decoupled
    /// timing).
    fn length(&mut self, component: usize, output: &str) -> Result<u32, String> {
        let key = (component, output.to_string());
        if let Some(&n) = self.lengths.get(&key) {
            return Ok(n);
        }
        let Some(v) = self.tables[component]
            .as_ref()
            .and_then(|t| t.by_name(output))
            .cloned()
        else {
            return Ok(0);
        };
        let held = self.holds[component]
            && matches!(
                v.decoupled,
                fmi_export::variables::Decoupled::Anticipated { .. }
            );
        if held || v.depends_on.is_empty() {
            return Ok(0);
        }
        if !self.open.insert(key.clone()) {
            return Err(format!(
                "a cycle of same-sample dependencies through {output}"
            ));
        }
        let mut longest = 0;
        for vr in v.depends_on {
            let table = self.tables[component].as_ref().expect("a table");
            let input = table.variables()[vr as usize].name.clone();
            if let Some(&(from, out)) = self.feeds.get(&(component, input.as_str())) {
                longest = longest.max(self.length(from, out)?);
            }
        }
        self.open.remove(&key);
        self.lengths.insert(key, longest + 1);
        Ok(longest + 1)
    }
}

/// Adds, for every column of the CSV at `path`, a SignalTable component
/// holding it, connected to the input the column names.
fn add_signal_tables(
    system: &mut System,
    ours: &mut Vec<Option<Ours>>,
    path: &Path,
) -> Result<(), BundleError> {
    let mut rows = CsvRows::open(path).map_err(|e| usage(e.to_string()))?;
    let columns = rows.columns().to_vec();
    let fed: HashSet<(String, String)> = system
        .connections
        .iter()
        .map(|c| (c.end_element.clone(), c.end_connector.clone()))
        .collect();
    let mut targets = Vec::new();
    let names = ssp::ComponentNames::new(&system.components);
    let mut descriptions = HashMap::new();
    for column in &columns {
        let (index, variable) = names.find(column).ok_or_else(|| {
            usage(format!(
                "--input {}: column '{}' names no component.variable of the system",
                path.display(),
                excerpt(column)
            ))
        })?;
        let component = &system.components[index];
        let description = match descriptions.entry(index) {
            std::collections::hash_map::Entry::Occupied(known) => known.into_mut(),
            std::collections::hash_map::Entry::Vacant(new) => {
                new.insert(fmu::read_description(&component.source).map_err(BundleError::Import)?)
            }
        };
        let Some(v) = description.variable(variable) else {
            return Err(usage(format!(
                "--input {}: component {} has no variable '{}'",
                path.display(),
                component.name,
                excerpt(variable)
            )));
        };
        if v.causality != Causality::Input
            || !matches!(v.ty, VariableType::Real { .. })
            || fed.contains(&(component.name.clone(), variable.to_string()))
        {
            return Err(usage(format!(
                "--input {}: {column} is not a Real input that no connection feeds",
                path.display()
            )));
        }
        let start = match v.ty {
            VariableType::Real { start, .. } => start.unwrap_or(0.0),
            _ => 0.0,
        };
        let ts = sample_period(component, description, ours[index].as_ref())?;
        targets.push((index, variable.to_string(), start, ts));
    }
    // Each column's table: times from the start, and the input's start
    // value until the first row, as --input leaves an input before it.
    let origin = system.start_time.unwrap_or(0.0);
    let mut texts: Vec<Vec<u8>> = columns
        .iter()
        .map(|c| format!("time,{c}\n").into_bytes())
        .collect();
    let mut values = Vec::new();
    let mut count = 0usize;
    while let Some(time) = rows
        .next_row(&mut values)
        .map_err(|e| usage(e.to_string()))?
    {
        count += 1;
        for ((text, value), target) in texts.iter_mut().zip(&values).zip(&targets) {
            if count == 1 && time - origin > 0.0 {
                text.extend_from_slice(b"0,");
                push_number(text, target.2);
                text.push(b'\n');
            }
            push_number(text, time - origin);
            text.push(b',');
            push_number(text, *value);
            text.push(b'\n');
        }
        if count > MAX_TABLE_ROWS - 1 || texts.iter().any(|t| t.len() as u64 > MAX_TABLE_BYTES) {
            return Err(usage(format!(
                "--input {}: more than {} rows or {MAX_TABLE_BYTES} bytes a column, the most a \
                 SignalTable holds",
                path.display(),
                MAX_TABLE_ROWS - 1
            )));
        }
    }
    let binaries = ours
        .iter()
        .flatten()
        .next()
        .map(|o| o.files.clone())
        .ok_or_else(|| {
            usage(
                "--input: the system has no FMU of this project to take the SignalTable's \
                 binaries from"
                    .into(),
            )
        })?;
    let entry = registry::by_identifier(MODELS, SignalTable::IDENTIFIER)
        .expect("SignalTable is a model of this project");
    let mut taken: HashSet<String> = system.components.iter().map(|c| c.name.clone()).collect();
    for ((index, variable, _, ts), text) in targets.into_iter().zip(texts) {
        let receiver = system.components[index].name.clone();
        let name = unique_name(&format!("{receiver}_{variable}_table"), &mut taken);
        let mut variant = Variant::default();
        variant.set_start(SAMPLE_PERIOD, &Start::Real(ts));
        variant.set_start("table", &Start::String(TABLE_FILE.into()));
        ours.push(Some(Ours {
            entry,
            variant,
            files: binaries.clone(),
            _unpacked: None,
            table: Some(String::from_utf8(text).expect("numbers and the header are text")),
        }));
        system.components.push(Component {
            name: name.clone(),
            source: PathBuf::new(),
            source_uri: String::new(),
            connectors: Vec::new(),
            parameters: Vec::new(),
            line: 0,
        });
        system.connections.push(Connection {
            start_element: name,
            start_connector: "y".into(),
            end_element: receiver,
            end_connector: variable,
            line: 0,
        });
    }
    Ok(())
}

/// The sample period of `component`: its variant's Ts, else its bound or
/// start value; a component without one cannot take a SignalTable.
fn sample_period(
    component: &Component,
    description: &ModelDescription,
    ours: Option<&Ours>,
) -> Result<f64, BundleError> {
    if let Some(o) = ours {
        let table = o
            .variant
            .apply(&(o.entry.table)())
            .map_err(|e| usage(e.to_string()))?;
        if let Some(Some(Start::Real(ts))) = table.by_name(SAMPLE_PERIOD).map(|v| v.start.clone()) {
            return Ok(ts);
        }
    }
    let bound = component
        .parameters
        .iter()
        .rev()
        .find(|p| p.name == SAMPLE_PERIOD);
    match (bound.map(|p| &p.value), description.variable(SAMPLE_PERIOD)) {
        (Some(Value::Real(x)), _) => Ok(*x),
        (_, Some(v)) => match v.ty {
            VariableType::Real { start: Some(x), .. } => Ok(x),
            _ => Ok(1.0),
        },
        _ => Err(usage(format!(
            "--input: component {} has no sample period {SAMPLE_PERIOD}, which a SignalTable \
             feeding it would sample at",
            component.name
        ))),
    }
}

/// Makes every input of a carried component that another carried component
/// feeds start at the value the feeding output has at the start: the value
/// the decoupled timing's first step takes, whatever a master sets before.
fn start_inputs_at_initial_outputs(
    system: &System,
    ours: &mut [Option<Ours>],
) -> Result<(), BundleError> {
    let start_time = system.start_time.unwrap_or(0.0);
    let mut initial: Vec<Option<Vec<(String, Start)>>> = vec![None; ours.len()];
    for (from, to, connection) in component_connections(system) {
        if ours[to].is_none() {
            continue;
        }
        let Some(source) = &ours[from] else {
            continue;
        };
        if initial[from].is_none() {
            initial[from] = Some(
                initial_outputs(source, &system.components[from].name, start_time)
                    .map_err(usage)?,
            );
        }
        let outputs = initial[from].as_ref().expect("computed above");
        let Some((_, value)) = outputs
            .iter()
            .find(|(n, _)| *n == connection.start_connector)
        else {
            continue;
        };
        let destination = ours[to].as_mut().expect("checked above");
        let table = (destination.entry.table)();
        let start = match (
            table.by_name(&connection.end_connector).map(|v| v.kind),
            value,
        ) {
            (Some(Kind::Real), Start::Integer(x)) => Start::Real(f64::from(*x)),
            (Some(Kind::Real), Start::Boolean(x)) => Start::Real(f64::from(u8::from(*x))),
            _ => value.clone(),
        };
        destination
            .variant
            .set_start(&connection.end_connector, &start);
    }
    Ok(())
}

/// The outputs of `ours` in initialization mode, by name, from an instance
/// in this process (the binary is this harness's own models).
fn initial_outputs(
    ours: &Ours,
    name: &str,
    start_time: f64,
) -> Result<Vec<(String, Start)>, String> {
    struct Kept(std::sync::Arc<std::sync::Mutex<Vec<String>>>);
    impl fmi_export::Logger for Kept {
        fn log(&self, _: fmi_abi::LogStatus, _: &str, message: &str) {
            self.0
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .push(message.to_string());
        }
    }
    let messages = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let resources = ours.files.join("resources");
    let scratch;
    let resources = match &ours.table {
        Some(text) => {
            scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
            fs::write(scratch.path().join(TABLE_FILE), text).map_err(|e| e.to_string())?;
            scratch.path().to_path_buf()
        }
        None => resources,
    };
    let environment = fmi_export::Environment {
        resources: Some(resources),
    };
    let failed = |what: &str, messages: &std::sync::Arc<std::sync::Mutex<Vec<String>>>| {
        let log = messages
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .join("; ");
        format!("component {name}: {what} failed: {log}")
    };
    let mut fmu = (ours.entry.instantiate_fmi2)(
        name,
        Box::new(Kept(messages.clone())),
        false,
        environment,
        &ours.variant,
    )
    .map_err(|e| format!("component {name}: {e}"))?;
    fmu.setup_experiment(start_time, None)
        .map_err(|_| failed("fmi2SetupExperiment", &messages))?;
    fmu.enter_initialization_mode()
        .map_err(|_| failed("fmi2EnterInitializationMode", &messages))?;
    let table = (ours.entry.table)();
    let mut outputs = Vec::new();
    for v in table
        .variables()
        .iter()
        .filter(|v| v.causality == fmi_export::variables::Causality::Output)
    {
        let vr = [v.value_reference];
        let value = match v.kind {
            Kind::Real => {
                let mut x = [0.0];
                fmu.get_real(&vr, &mut x).map(|_| Start::Real(x[0]))
            }
            Kind::Integer => {
                let mut x = [0];
                fmu.get_integer(&vr, &mut x).map(|_| Start::Integer(x[0]))
            }
            Kind::Boolean => {
                let mut x = [0];
                fmu.get_boolean(&vr, &mut x)
                    .map(|_| Start::Boolean(x[0] != 0))
            }
            Kind::String => continue,
        };
        outputs.push((
            v.name.clone(),
            value.map_err(|_| failed("reading the initial outputs", &messages))?,
        ));
    }
    fmu.free_instance();
    Ok(outputs)
}

/// Writes the FMU of `ours` to `path`: its unpacked FMU's files, with the
/// model description, documentation and variant file of its variant (and a
/// SignalTable's table); a SignalTable takes another model's binaries,
/// which serve every model of this project.
fn write_variant(path: &Path, ours: &Ours) -> Result<(), BundleError> {
    let fail = |problem: String| BundleError::Write {
        path: path.to_path_buf(),
        problem,
    };
    let documents = (ours.entry.documents)(&ours.variant).map_err(|e| fail(e.to_string()))?;
    let generated = crate::pack::generated_entries(&documents, &ours.variant, Standard::Fmi2)
        .map_err(|e| fail(e.to_string()))?;
    let replaced: HashSet<&str> = generated.iter().map(|(n, _, _)| n.as_str()).collect();
    let file = File::create(path).map_err(|e| fail(e.to_string()))?;
    let mut zip = ZipWriter::new(file);
    let mut add = |name: &str, bytes: &[u8], mode: u32| -> Result<(), BundleError> {
        zip.start_file(name, crate::pack::entry_options(mode))
            .map_err(|e| fail(e.to_string()))?;
        zip.write_all(bytes).map_err(|e| fail(e.to_string()))
    };
    let (description, rest) = generated.split_first().expect("a model description");
    add(&description.0, &description.1, description.2)?;
    for (name, from) in files(&ours.files).map_err(fail)? {
        let name = match (&ours.table, name.strip_prefix("binaries/")) {
            // A SignalTable: every binary of the donor, as SignalTable's.
            (Some(_), Some(binary)) => {
                let (platform, file) = binary.split_once('/').unwrap_or(("", binary));
                let extension = Path::new(file)
                    .extension()
                    .map_or(String::new(), |e| format!(".{}", e.to_string_lossy()));
                format!("binaries/{platform}/{}{extension}", ours.entry.identifier)
            }
            (Some(_), None) => continue,
            (None, _) if replaced.contains(name.as_str()) => continue,
            (None, _) => name,
        };
        let mode = if name.starts_with("binaries/") {
            0o755
        } else {
            0o644
        };
        let bytes = fs::read(&from).map_err(|e| fail(format!("{}: {e}", from.display())))?;
        add(&name, &bytes, mode)?;
    }
    for (name, bytes, mode) in rest {
        add(name, bytes, *mode)?;
    }
    if let Some(text) = &ours.table {
        add(&format!("resources/{TABLE_FILE}"), text.as_bytes(), 0o644)?;
    }
    zip.finish().map_err(|e| fail(e.to_string()))?;
    Ok(())
}

/// The files under `root`, as archive names (`/`-separated) and paths,
/// sorted by name.
fn files(root: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let mut found = Vec::new();
    let mut folders = vec![root.to_path_buf()];
    while let Some(folder) = folders.pop() {
        let entries = fs::read_dir(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        for entry in entries {
            let path = entry.map_err(|e| e.to_string())?.path();
            if path.is_dir() {
                folders.push(path);
            } else {
                let relative = path.strip_prefix(root).expect("under the root");
                let name: Vec<String> = relative
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                found.push((name.join("/"), path));
            }
        }
    }
    found.sort();
    Ok(found)
}
