//! sortie-core: everything that flies.
//!
//! `#![no_std]`, no heap: the mission blob format (shared with the planner), the reference
//! generator, the discrete tracker of Eq. (4), the monitors and the onboard state machine.
#![cfg_attr(not(test), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]
pub mod mavlink;
