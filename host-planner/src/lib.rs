//! sortie-planner: the host side of sortie.
//!
//! Each stage is a plain function from one value to the next (see ARCHITECTURE.md):
//! map ingest → error budget → buffer + Voronoi roadmap → speed profiles and all-pairs travel
//! times → allocation and tours → deconfliction and timed schedules → mission blobs and exports.

pub mod budget;
pub mod config;
pub mod contingency;
pub mod deconflict;
pub mod export;
pub mod map;
pub mod mission;
pub mod paths;
pub mod plan;
pub mod roadmap;
pub mod schedule;
pub mod timing;
pub mod tours;
pub mod traffic;
