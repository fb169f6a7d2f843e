//! FMI 3.0 for Co-Simulation over the version-neutral core: its variables
//! (arrays as one variable each) and its model description.

pub mod description;
pub mod variables;

pub use description::model_description;
