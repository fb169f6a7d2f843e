//! The co-simulation harness: imports FMI 2.0 co-simulation FMUs, runs SSP
//! systems of them, records and checks the results, and packs this
//! project's own FMUs.

pub mod pack;
pub mod stability;
