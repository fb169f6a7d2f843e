//! The C interface of the Functional Mock-up Interface, written out once for
//! both sides of it: the exporter (`fmi-export`), whose functions must have
//! exactly these signatures, and the importer (the harness), which calls
//! them through pointers of these types. Declarations only: no code runs here.
//!
//! One module per FMI version: [`fmi2`] is FMI 2.0 for Co-Simulation, [`fmi3`]
//! FMI 3.0 (all three interface types).

pub mod fmi2;
pub mod fmi3;
pub mod status;

pub use status::{Fmi2Error, Fmi2Res, Fmi2Result, LogStatus};
