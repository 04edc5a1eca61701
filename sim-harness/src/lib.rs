//! sortie-sim: the simulation harness that drives the real `sortie-core` code.
//!
//! The harness plays everything around the onboard core: the vehicle ([`vehicle`]), the wind
//! ([`wind`]), the GPS error ([`gps`]) and the true world ([`world`]). It never re-implements
//! the controller.
#![warn(missing_docs)]

pub mod gps;
pub mod grid;
pub mod math;
pub mod vehicle;
pub mod wind;
