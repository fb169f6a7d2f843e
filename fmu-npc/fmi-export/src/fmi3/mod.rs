//! FMI 3.0 for Co-Simulation over the version-neutral core: its variables
//! (arrays as one variable each), its state machine, its instance and its
//! model description.

pub mod description;
pub mod instance;
pub mod state_machine;
pub mod variables;

pub use description::model_description;
pub use instance::{Fmu, Instance};
pub use state_machine::{Function, State};
