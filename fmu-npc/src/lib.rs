//! Networked predictive control (Liu, Mu, Rees, Chai, IFAC 2005) as FMI 2.0
//! co-simulation FMUs.
//!
//! The algorithm modules ([`poly`], [`generator`], [`compensator`], [`stability`],
//! [`plant`], [`continuous`], [`network`]) know nothing of FMI; [`fmi`] is the
//! generic export layer and [`models`] holds the four FMUs' variable tables
//! and steps.

pub mod codec;
pub mod compensator;
pub mod continuous;
pub mod fmi;
pub mod generator;
pub mod models;
pub mod network;
pub mod packet;
pub mod plant;
pub mod poly;
pub mod ring;
pub mod rng;
pub mod stability;
