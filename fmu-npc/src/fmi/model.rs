//! What a model author writes: a variable table and three functions.

use super::variables::{Table, TableBuilder, Values};
use crate::codec::Persist;
use crate::generator::ParameterError;

/// A model's table, the handles its code uses, and its GUID.
pub struct Layout<V> {
    pub table: Table,
    pub vars: V,
    pub guid: String,
}

impl<V> Layout<V> {
    pub fn new(identifier: &str, build: impl FnOnce(&mut TableBuilder) -> V) -> Self {
        let mut builder = TableBuilder::new();
        let vars = build(&mut builder);
        let table = builder.build();
        let guid = table.guid(identifier);
        Layout { table, vars, guid }
    }
}

/// Where a model reports notable events of a step (packets ignored, the
/// compensator's fallback engaging); collected only when the host asked for
/// the `logEvents` category.
pub struct Events<'a> {
    sink: Option<&'a mut Vec<String>>,
}

impl<'a> Events<'a> {
    pub fn new(sink: Option<&'a mut Vec<String>>) -> Self {
        Events { sink }
    }

    pub fn note(&mut self, message: impl FnOnce() -> String) {
        if let Some(sink) = &mut self.sink {
            sink.push(message());
        }
    }
}

/// One FMU's own code. The generic layer handles the FMI state machine,
/// value references, time and logging; the model only sees its values.
pub trait Model: Sized + Clone + Send + Persist + 'static {
    /// The modelIdentifier (and modelName).
    const IDENTIFIER: &'static str;
    /// One sentence for the model description.
    const DESCRIPTION: &'static str;
    /// The handles to the model's variables.
    type Vars: Send + Sync + 'static;

    fn layout() -> &'static Layout<Self::Vars>;

    /// Validates the parameters in `values` and builds the model at sample 0.
    fn configure(vars: &Self::Vars, values: &Values) -> Result<Self, ParameterError>;

    /// Writes the outputs of the current sample into `values`, from the
    /// committed state and the inputs in `values`; the state is unchanged.
    fn evaluate(&mut self, vars: &Self::Vars, values: &mut Values);

    /// Commits the current sample with the inputs in `values`.
    fn step(&mut self, vars: &Self::Vars, values: &Values, events: &mut Events);
}
