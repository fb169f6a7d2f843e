//! The documents generated from a model's variable table for people: the
//! FMU's HTML documentation and the README's Markdown tables.

use crate::clock::{MAX_RATIO, TOLERANCE};
use crate::description::description_text;
use crate::model::Model;
use crate::variables::{Causality, Kind, Table, TimeBase, Variable};
use crate::variant::{Timing, Variant, VariantError};

/// A variable's row: arrays `X[0]..X[n]` collapse into one row `X[0..n]`.
struct Row {
    name: String,
    kind: Kind,
    causality: Causality,
    start: String,
    description: String,
    depends_on: String,
}

fn rows(table: &Table) -> Vec<Row> {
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
            let mut starts: Vec<String> = g.iter().filter_map(|v| v.start_text()).collect();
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
    for r in rows(&M::layout().table) {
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

/// What the documentation says of the communication step.
fn step_rule(table: &Table) -> String {
    match table.time_base() {
        TimeBase::Sampled(_) => format!(
            "The FMU samples every Ts seconds from the start time (parameter Ts, start value \
             {ts}). The communication step h is fixed by the first fmi2DoStep and must be \
             Ts/k (the FMU samples at every k-th communication point and holds its outputs \
             between) or k·Ts (k samples per step), k a whole number from 1 to {MAX_RATIO}, to \
             {TOLERANCE:e} relative; any other step is refused with fmi2Error, naming Ts and the \
             nearest steps accepted. DefaultExperiment's stepSize is the start value of Ts: a \
             Ts set to another value does not change it, so give the master that step.",
            ts = table.default_step()
        ),
        TimeBase::Continuous { default_step } => format!(
            "The FMU runs in continuous time and takes any communication step h > 0, varying \
             from step to step; its inputs are held over each step (DefaultExperiment's \
             stepSize is {default_step})."
        ),
    }
}

/// What the documentation says of the timing and the masters it needs.
fn timing_rule(timing: Timing) -> &'static str {
    match timing {
        Timing::SameSample => {
            "Timing: same-sample. An output at a communication point follows the inputs set \
             at that point, as ModelStructure/Outputs declares: the master must set inputs \
             and read outputs in the order of those dependencies (the harness of this project, \
             Simulink, OMSimulator do). A Jacobi master (every output read before any input \
             is set: fmpy's SSP master, libcosim, fmucontainer) delays each such output by a \
             step and computes another loop: use the decoupled variant there."
        }
        Timing::Decoupled => {
            "Timing: decoupled. No output depends on an input of the same communication \
             point (ModelStructure/Outputs declares none): each output is what the same-sample \
             FMU showed one communication step before, a sample is committed at its last \
             communication point with the inputs set there, and the inputs set before the \
             first fmi2DoStep are not used (it takes the inputs' start values). Any master, \
             Jacobi or in dependency order, computes the same. With h = Ts/k, a value crosses \
             one FMU per step, so k at least one more than the FMUs a sample's values cross \
             (6 in the loop of eq. (27)) gives the same-sample loop; each FMU beyond that costs \
             a sample, stamped packets absorbing it in the horizon N and the backward delay f \
             (docs/semantics.md, \"Timing\")."
        }
    }
}

/// The FMU's `documentation/index.html` for `variant`, whose model
/// description has `guid`.
pub fn html_documentation<M: Model>(variant: &Variant, guid: &str) -> Result<String, VariantError> {
    let table = variant.apply(&M::layout().table)?;
    let escape = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut s = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{desc}</p>\n<p>Version {ver} of {tool}; GUID {guid}; {note}</p>\n\
         <p>{step}</p>\n<p>{timing}</p>\n",
        id = M::IDENTIFIER,
        desc = escape(&description_text::<M>(variant)),
        tool = M::PACKAGE.name,
        ver = M::PACKAGE.version,
        note = escape(M::PACKAGE.documentation),
        step = escape(&step_rule(&table)),
        timing = escape(timing_rule(variant.timing)),
    );
    if !M::PACKAGE.conventions.is_empty() {
        s.push_str(&format!("<p>{}</p>\n", escape(M::PACKAGE.conventions)));
    }
    s.push_str(
        "<table border=\"1\">\n<tr><th>variable</th><th>type</th><th>causality</th><th>start</th>\
         <th>depends on</th><th>description</th></tr>\n",
    );
    let same_sample = variant.timing == Timing::SameSample;
    for r in rows(&table) {
        s.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.name),
            r.kind.xml_name(),
            r.causality.xml_name(),
            escape(&r.start),
            if same_sample {
                escape(&r.depends_on)
            } else {
                String::new()
            },
            escape(&r.description)
        ));
    }
    s.push_str("</table>\n</body></html>\n");
    Ok(s)
}
