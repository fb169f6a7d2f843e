//! The co-simulation harness: imports FMI 2.0 co-simulation FMUs, runs SSP
//! systems of them, records and checks the results; with the `npc` feature
//! (the default) it also packs this project's own FMUs and analyses the
//! stability of its designs.
//!
//! The generic part ([`fmu`], [`ssp`], [`schedule`], [`master`], [`table`],
//! [`plot`], [`output`], [`record`], and for files from elsewhere [`unpack`],
//! [`cleanup`], [`text`]) knows no model: what is NPC-specific sits in [`npc`],
//! [`pack`] and [`stability`], behind the feature.

pub mod bundle;
pub mod cleanup;
#[cfg(feature = "npc")]
pub mod design;
pub mod fmu;
pub mod master;
#[cfg(feature = "npc")]
pub mod moments;
#[cfg(feature = "npc")]
pub mod npc;
pub mod output;
#[cfg(feature = "npc")]
pub mod pack;
pub mod plot;
pub mod record;
pub mod schedule;
pub mod ssp;
#[cfg(feature = "npc")]
pub mod stability;
pub mod sweep;
pub mod table;
pub mod text;
pub mod unpack;
#[cfg(feature = "npc")]
pub mod variants;
pub mod xml;
