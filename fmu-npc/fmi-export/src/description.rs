//! What the model descriptions of every FMI version share: the XML writer
//! and the model's `description` sentence.

use crate::log;
use crate::model::Model;
use crate::variables::{Table, TimeBase};
use crate::variant::{Timing, Variant};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

/// An indented XML document in memory.
pub struct Xml(Writer<Vec<u8>>);

impl Xml {
    /// A document that has its XML declaration.
    pub fn document() -> Self {
        let mut x = Xml(Writer::new_with_indent(Vec::new(), b' ', 2));
        x.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        x
    }

    /// The text, ending with a newline.
    pub fn finish(self) -> String {
        let mut text = String::from_utf8(self.0.into_inner()).expect("the writer emits UTF-8");
        text.push('\n');
        text
    }

    pub fn event(&mut self, e: Event) {
        self.0
            .write_event(e)
            .expect("writing XML into memory cannot fail");
    }

    pub fn empty(&mut self, name: &str, attributes: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        for a in attributes {
            e.push_attribute(*a);
        }
        self.event(Event::Empty(e));
    }

    pub fn open(&mut self, name: &str, attributes: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        for a in attributes {
            e.push_attribute(*a);
        }
        self.event(Event::Start(e));
    }

    pub fn close(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name)));
    }
}

/// The model description's `description`: the model's sentence, and in the
/// decoupled timing what that means for a master and how the variant runs.
pub fn description_text<M: Model>(variant: &Variant) -> String {
    if variant.timing == Timing::SameSample {
        return M::DESCRIPTION.to_string();
    }
    let mut text = format!(
        "{}. Decoupled timing: no output depends on an input of the same communication point, \
         so any master computes the same",
        M::DESCRIPTION
    );
    if let Some(k) = variant.steps_per_sample {
        text.push_str(&format!(
            "; at least {k} communication steps per sample (h <= Ts/{k})"
        ));
    }
    if variant.hold {
        text.push_str("; anticipated outputs held for the whole sample");
    }
    text
}

/// What every version's description says of model `M` in `variant` besides
/// its variables: the tool, the default experiment, the step it takes.
pub struct Heading {
    pub version: &'static str,
    pub tool: String,
    pub description: String,
    /// The default step, one the variant takes.
    pub step_size: String,
    pub stop_time: String,
    /// `canHandleVariableCommunicationStepSize`: continuous-time models only.
    pub variable_step: &'static str,
}

impl Heading {
    pub fn of<M: Model>(table: &Table, variant: &Variant) -> Self {
        let version = M::PACKAGE.version;
        let steps = variant.steps_per_sample.map_or(1.0, f64::from);
        Heading {
            version,
            tool: format!("{} {version}", M::PACKAGE.name),
            description: description_text::<M>(variant),
            step_size: (table.default_step() / steps).to_string(),
            stop_time: M::DEFAULT_STOP_TIME.to_string(),
            variable_step: match table.time_base() {
                TimeBase::Sampled(_) => "false",
                TimeBase::Continuous { .. } => "true",
            },
        }
    }

    /// `<UnitDefinitions>` (seconds, the only unit).
    pub fn write_units(&self, x: &mut Xml) {
        x.open("UnitDefinitions", &[]);
        x.open("Unit", &[("name", "s")]);
        x.empty("BaseUnit", &[("s", "1")]);
        x.close("Unit");
        x.close("UnitDefinitions");
    }

    /// `<LogCategories>` of model `M` and `<DefaultExperiment>`.
    pub fn write_categories_and_experiment<M: Model>(&self, x: &mut Xml) {
        x.open("LogCategories", &[]);
        for (name, description) in log::categories::<M>() {
            x.empty("Category", &[("name", name), ("description", description)]);
        }
        x.close("LogCategories");
        x.empty(
            "DefaultExperiment",
            &[
                ("startTime", "0"),
                ("stopTime", &self.stop_time),
                ("stepSize", &self.step_size),
            ],
        );
    }
}
