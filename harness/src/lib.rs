//! The co-simulation harness: imports FMI 2.0 co-simulation FMUs, runs SSP
//! systems of them, records and checks the results, and packs this
//! project's own FMUs.

pub mod fmu;
pub mod master;
pub mod pack;
pub mod plot;
pub mod schedule;
pub mod ssp;
pub mod stability;
pub mod table;
