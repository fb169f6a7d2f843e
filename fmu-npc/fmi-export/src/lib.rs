//! A generic FMI export layer, after the Modelica Association's Reference
//! FMUs: a model author writes a [`Model`] (a variable table, a configure,
//! an evaluate and a step) and lists it in a registry ([`registry`]); this
//! crate turns it into an FMU that any FMI tool can call.
//!
//! - [`model`], [`variables`]: what a model author sees; no FMI version.
//! - [`core`]: the version-neutral instance (values, parameters, clock);
//!   [`clock`]: how a constant communication step meets the samples.
//! - [`session`]: what every version's instance shares (the state-machine
//!   check, logging, FMU states) over its [`session::Machine`].
//! - [`snapshot`]: FMU states and their serialized form; [`description`]:
//!   what every version's model description shares.
//! - [`variant`]: one FMU's timing (same-sample or decoupled) and start
//!   values, carried in its resources.
//! - [`fmi2`]: FMI 2.0 for Co-Simulation: state machine, instance, model
//!   description.
//! - [`fmi3`]: FMI 3.0 for Co-Simulation: its variables (arrays as one
//!   variable each), state machine, instance and model description.
//! - [`ffi`]: the C functions of each version (the only `unsafe` code),
//!   exported by [`export_fmi2!`] and [`export_fmi3!`] from the crate that
//!   lists the models.
//! - [`registry`], [`docs`]: the models of a binary and their documents,
//!   over every FMI version's layer.
//!
//! The graph points one way: the version-neutral modules (those above
//! [`fmi2`]) import no FMI version's module, a version's layer imports
//! them, and only the registry and the documents know every version.

pub mod clock;
pub mod core;
pub mod description;
pub mod docs;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod log;
pub mod model;
pub mod registry;
pub mod session;
pub mod snapshot;
#[cfg(test)]
mod test_exports;
#[cfg(test)]
mod test_model;
pub mod variables;
pub mod variant;

pub use fmi_abi::fmi2 as abi;
pub use fmi_abi::fmi3 as abi3;
pub use log::Logger;
pub use model::{Environment, Events, LayoutCell, Model, Package};
pub use registry::{Documents, ModelEntry, entry};
pub use variables::{Array, Dependency, TableBuilder, TimeBase, Values, Var};
pub use variant::{Timing, Variant, VariantError};

#[cfg(test)]
mod layering {
    /// The version-neutral modules, as the compiler reads them.
    const NEUTRAL: [(&str, &str); 9] = [
        ("clock.rs", include_str!("clock.rs")),
        ("core.rs", include_str!("core.rs")),
        ("description.rs", include_str!("description.rs")),
        ("log.rs", include_str!("log.rs")),
        ("model.rs", include_str!("model.rs")),
        ("session.rs", include_str!("session.rs")),
        ("snapshot.rs", include_str!("snapshot.rs")),
        ("variables.rs", include_str!("variables.rs")),
        ("variant.rs", include_str!("variant.rs")),
    ];

    #[test]
    fn no_version_neutral_module_uses_a_versions_layer() {
        for (file, text) in NEUTRAL {
            for layer in ["fmi2::", "fmi3::"] {
                assert!(!text.contains(layer), "{file} uses {layer}");
            }
        }
    }
}
