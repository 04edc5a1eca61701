//! sortie-core: everything that flies.
//!
//! `#![no_std]`, no heap: the mission blob format (shared with the planner), the reference
//! generator, the discrete tracker of Eq. (4), the monitors and the onboard state machine.
#![cfg_attr(not(test), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

#[macro_use]
mod fmt;

pub mod autopilot;
pub mod config;
pub mod events;
pub mod geometry;
pub mod margin;
pub mod mavlink;
pub mod mission;
pub mod reference;
pub mod replan;
pub mod route;
pub mod separation;
mod slice;
pub mod tracker;

pub use autopilot::{
    Alarms, Autopilot, Command, FlightState, MarginLevel, NeighbourReport, StepInput, StepOutput,
};
pub use geometry::{Vec2, Vec3};
pub use mission::{DecodeError, EncodeError, Mission};
