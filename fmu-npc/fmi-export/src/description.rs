//! What the model descriptions of every FMI version share: the XML writer
//! and the model's `description` sentence.

use crate::model::Model;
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
