//! The models a binary exports, as one table: the FMI functions instantiate
//! from it, the packer and the documentation generator read it, and generic
//! tests iterate over it. A crate lists its models once:
//!
//! ```ignore
//! pub static MODELS: &[ModelEntry] = &[entry::<Gain>(), entry::<Delay>()];
//! ```

use crate::docs::{html_documentation, markdown_table};
use crate::fmi2;
use crate::log::Logger;
use crate::model::{Environment, Model};
use crate::variables::Table;

/// Makes an FMI 2.0 instance: instance name, logger, loggingOn, environment.
pub type InstantiateFmi2 = fn(&str, Box<dyn Logger>, bool, Environment) -> Box<dyn fmi2::Fmu>;

/// What the generic layer needs of one model, without its type.
#[derive(Clone, Copy)]
pub struct ModelEntry {
    pub identifier: &'static str,
    /// The GUID of its model description.
    pub guid: fn() -> &'static str,
    /// A copy of its variable table.
    pub table: fn() -> Table,
    /// Everything generated from the table.
    pub documents: fn() -> Documents,
    /// A new FMI 2.0 co-simulation instance.
    pub instantiate_fmi2: InstantiateFmi2,
}

/// The entry of model `M`.
pub const fn entry<M: Model>() -> ModelEntry {
    ModelEntry {
        identifier: M::IDENTIFIER,
        guid: M::guid,
        table: table::<M>,
        documents: documents::<M>,
        instantiate_fmi2: instantiate_fmi2::<M>,
    }
}

fn table<M: Model>() -> Table {
    M::layout().table.clone()
}

fn instantiate_fmi2<M: Model>(
    name: &str,
    logger: Box<dyn Logger>,
    on: bool,
    environment: Environment,
) -> Box<dyn fmi2::Fmu> {
    Box::new(fmi2::Instance::<M>::new(name, logger, on, environment))
}

/// What is generated from one model's table.
pub struct Documents {
    pub identifier: &'static str,
    pub guid: String,
    /// `modelDescription.xml` for FMI 2.0.
    pub model_description: String,
    /// The FMU's `documentation/index.html`.
    pub html: String,
    /// The Markdown table of its variables.
    pub markdown: String,
}

fn documents<M: Model>() -> Documents {
    Documents {
        identifier: M::IDENTIFIER,
        guid: M::guid().to_string(),
        model_description: fmi2::model_description::<M>(),
        html: html_documentation::<M>(),
        markdown: markdown_table::<M>(),
    }
}

/// The entry of `models` whose GUID is `guid`.
pub fn by_guid<'r>(models: &'r [ModelEntry], guid: &str) -> Option<&'r ModelEntry> {
    models.iter().find(|m| (m.guid)() == guid)
}

/// The entry of `models` named `identifier`.
pub fn by_identifier<'r>(models: &'r [ModelEntry], identifier: &str) -> Option<&'r ModelEntry> {
    models.iter().find(|m| m.identifier == identifier)
}
