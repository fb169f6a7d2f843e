//! FMI 2.0 for Co-Simulation over the version-neutral core: its state
//! machine, its instance, its model description and its C functions.

pub mod description;
pub mod ffi;
pub mod instance;
pub mod state_machine;

pub use description::model_description;
pub use instance::{Fmu, Instance};
pub use state_machine::{Function, State, StatusKind};
