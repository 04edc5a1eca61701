//! sortie-planner: the host side of sortie.
//!
//! Each stage is a plain function from one value to the next (see ARCHITECTURE.md):
//! map ingest → error budget → buffer + Voronoi roadmap → speed profiles and all-pairs travel
//! times → allocation and tours → deconfliction and timed schedules → mission blobs and exports.

pub mod budget;
pub mod config;
pub mod contingency;
pub mod coords;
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

/// An error and its sources on one line, `outer: inner: innermost`, as the command prints it.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut next = e.source();
    while let Some(s) = next {
        out.push_str(": ");
        out.push_str(&s.to_string());
        next = s.source();
    }
    out
}
