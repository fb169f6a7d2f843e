//! Networked predictive control (Liu, Mu, Rees, Chai, IFAC 2005) as FMI 2.0
//! co-simulation FMUs.
//!
//! The algorithm modules ([`poly`], [`generator`], [`compensator`], [`stability`],
//! [`plant`], [`continuous`], [`network`], [`signal`], and [`packet`], the
//! packet format they share) know nothing of FMI; [`models`] holds the FMUs' variable
//! tables and steps and their registry, which the generic `fmi-export` layer
//! exports as C symbols in [`ffi`]; [`timing`] says what the decoupled
//! timing costs the loop and how a design pays for it.

pub mod compensator;
pub mod continuous;
pub mod ffi;
pub mod file;
pub mod generator;
pub mod models;
pub mod network;
pub mod packet;
pub mod plant;
pub mod poly;
pub mod ring;
pub mod rng;
pub mod signal;
pub mod stability;
pub mod synthesis;
pub mod timing;
