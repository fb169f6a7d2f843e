//! The generic FMI 2.0 co-simulation layer. Model authors write a
//! [`model::Model`]; everything FMI-specific lives here, and all `unsafe`
//! code in [`ffi`].

pub mod description;
pub mod ffi;
pub mod instance;
pub mod model;
pub mod status;
pub mod variables;
