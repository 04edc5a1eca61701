//! The mission blob: types, encoding (for the planner) and decoding + validation (for the
//! vehicle).
//!
//! ## Wire format, version 1
//!
//! ```text
//! offset  size  field
//! 0       4     magic  b"SRTM"
//! 4       2     format version (u16 LE) = 1
//! 6       2     flags (u16 LE), none defined: must be 0
//! 8       4     payload length N (u32 LE)
//! 12      4     CRC-32/ISO-HDLC over bytes 0..12 followed by the N payload bytes (u32 LE)
//! 16      N     payload: postcard-encoded sections, in this order:
//!               identity (vehicle_id u8, fleet_size u8), origin, profile, budget,
//!               route (count, waypoints), launch, layers (count, altitudes, nominal, fallback),
//!               nodes (count, nodes), edges (count, edges), base (u16),
//!               neighbours (count, headers), neighbour points (count, points), failsafe,
//!               contingencies (count, then per contingency: lost u8, count, waypoints)
//! ```
//!
//! Counts are postcard varints, checked against the capacities of [`crate::config`] before any
//! entry is read. Bytes after `16 + N` are ignored (a flash section may be padded).

mod codec;
mod error;
mod types;
pub mod validate;

pub use codec::{
    HEADER_LEN, MAGIC, VERSION, contingency, contingency_at, decode, decode_into, encode,
    encode_with_contingencies,
};
pub use error::{DecodeError, EncodeError, Problem, Section, ValidationError};
pub use types::{
    AltitudeLayers, Contingency, ContingencyIndex, ErrorBudget, FailsafeAction, FailsafeConfig,
    GeoOrigin, LaunchDirection, Mission, NeighbourSchedule, RoadEdge, RoadNode, Roadmap,
    SchedulePoint, VehicleProfile, Waypoint,
};
