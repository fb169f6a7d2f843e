//! The four FMUs. Each model is its variable table and its step; the FMI
//! machinery is generic.

pub mod arx_plant;
pub mod network_delay;
pub mod npc_compensator;
pub mod npc_generator;

pub use arx_plant::ArxPlant;
pub use network_delay::NetworkDelay;
pub use npc_compensator::NpcCompensator;
pub use npc_generator::NpcGenerator;

use crate::fmi::description::{html_documentation, markdown_table, model_description};
use crate::fmi::instance::{Fmu, Instance, Logger};
use crate::fmi::model::{Events, Model};
use crate::packet::Verdict;

/// Notes (logEvents) why a packet of the named kind was ignored; packets
/// used, and stale ones, which eq. (23) ignores by design, go unnoted.
fn note_ignored_packet(events: &mut Events, kind: &str, stamp: i64, verdict: Verdict) {
    let why = match verdict {
        Verdict::Impossible => "no sample can send it now",
        Verdict::NotFinite => "a value is not finite",
        Verdict::New | Verdict::Stale => return,
    };
    events.note(|| format!("{kind} packet stamped {stamp} ignored: {why}"));
}

/// What is generated from one model's table.
pub struct ModelDocuments {
    pub identifier: &'static str,
    pub guid: String,
    pub model_description: String,
    pub html: String,
    pub markdown: String,
}

fn documents<M: Model>() -> ModelDocuments {
    ModelDocuments {
        identifier: M::IDENTIFIER,
        guid: M::guid().to_string(),
        model_description: model_description::<M>(),
        html: html_documentation::<M>(),
        markdown: markdown_table::<M>(),
    }
}

/// The documents of every model, in a fixed order.
pub fn all_documents() -> Vec<ModelDocuments> {
    vec![
        documents::<NpcGenerator>(),
        documents::<NpcCompensator>(),
        documents::<NetworkDelay>(),
        documents::<ArxPlant>(),
    ]
}

/// `(modelIdentifier, GUID)` of every model.
pub fn identities() -> [(&'static str, &'static str); 4] {
    fn id<M: Model>() -> (&'static str, &'static str) {
        (M::IDENTIFIER, M::guid())
    }
    [
        id::<NpcGenerator>(),
        id::<NpcCompensator>(),
        id::<NetworkDelay>(),
        id::<ArxPlant>(),
    ]
}

/// A new instance of the model whose GUID is `guid`, or `None`.
pub fn instantiate(
    guid: &str,
    name: &str,
    logger: Box<dyn Logger>,
    logging_on: bool,
) -> Result<Box<dyn Fmu>, Box<dyn Logger>> {
    type Maker = fn(&str, Box<dyn Logger>, bool) -> Box<dyn Fmu>;
    fn make<M: Model>(name: &str, logger: Box<dyn Logger>, on: bool) -> Box<dyn Fmu> {
        Box::new(Instance::<M>::new(name, logger, on))
    }
    let make: Maker = match guid {
        g if g == NpcGenerator::guid() => make::<NpcGenerator>,
        g if g == NpcCompensator::guid() => make::<NpcCompensator>,
        g if g == NetworkDelay::guid() => make::<NetworkDelay>,
        g if g == ArxPlant::guid() => make::<ArxPlant>,
        _ => return Err(logger),
    };
    Ok(make(name, logger, logging_on))
}
