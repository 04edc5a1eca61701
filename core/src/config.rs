//! Capacity constants of the onboard core.
//!
//! Every container in the core is a fixed-capacity `heapless` container sized by one of these
//! constants; the RAM each one costs is stated next to it (bytes on a 32-bit target). The planner
//! refuses a plan that does not fit (see [`crate::mission::EncodeError`]).

/// Waypoints of one vehicle's timed route (and of any contingency route).
/// RAM: 24 B per [`crate::mission::Waypoint`] → 24 KiB.
pub const MAX_WAYPOINTS: usize = 1024;

/// Roadmap nodes carried onboard for re-routing (return to base).
/// RAM: 12 B per node → 24 KiB, plus 2 B per node of adjacency offsets (4 KiB).
pub const MAX_NODES: usize = 2048;

/// Undirected roadmap edges carried onboard. A Voronoi roadmap is planar with mean degree ≈ 3,
/// so 1.5 × [`MAX_NODES`] covers it. RAM: 8 B per edge → 24 KiB, plus 4 B per edge of adjacency
/// (both directions, 12 KiB) and the Dijkstra scratch of [`crate::route`].
pub const MAX_EDGES: usize = 3072;

/// Vehicles in one fleet (own vehicle included). RAM: 8 B per neighbour schedule header.
pub const MAX_VEHICLES: usize = 16;

/// Altitude layers inside the vehicle's band. RAM: 4 B per layer.
pub const MAX_LAYERS: usize = 8;

/// Points of all neighbour schedules together (compact, subsampled by the planner).
/// RAM: 16 B per point → 16 KiB.
pub const MAX_NEIGHBOUR_POINTS: usize = 1024;

/// Contingency schedules in one blob (one per vehicle whose loss is covered). They stay in flash
/// and are decoded on demand, so they cost no RAM until one is switched to.
pub const MAX_CONTINGENCIES: usize = MAX_VEHICLES;

/// Largest blob the core accepts (flash): header + mission at full capacity + every contingency.
pub const MAX_BLOB_BYTES: usize = 512 * 1024;

/// Latest mission time a route or schedule may reach, s (13.9 h: beyond the endurance of any
/// vehicle the planner serves, and far inside `f32` precision at the control period).
pub const MAX_MISSION_TIME_S: f32 = 5.0e4;

/// Entries of the event ring buffer ([`crate::autopilot::Autopilot::events`]). RAM: 12 B each.
pub const MAX_EVENTS: usize = 32;
