//! The Rust types of a mission blob (format version 1).
//!
//! All positions are `f32` metres in a local East-North-Up frame whose origin is
//! [`Mission::origin`]; `z` is the height above the origin. Times are mission seconds.
//! Every struct derives `Default` so that callers can write `Mission { route, ..Default::default() }`
//! and stay source-compatible when the format grows.

use heapless::Vec;
use serde::{Deserialize, Serialize};

use crate::config::{
    MAX_EDGES, MAX_LAYERS, MAX_NEIGHBOUR_POINTS, MAX_NODES, MAX_VEHICLES, MAX_WAYPOINTS,
};
use crate::geometry::{Vec2, Vec3};

/// Geographic origin of the local ENU frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GeoOrigin {
    /// Latitude in 1e-7 degrees (WGS84).
    pub lat_e7: i32,
    /// Longitude in 1e-7 degrees (WGS84).
    pub lon_e7: i32,
    /// Ellipsoidal altitude of the origin, metres.
    pub alt_m: f32,
}

/// Dynamics and control parameters of one vehicle type (docs/method.md, Vehicles).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct VehicleProfile {
    /// Minimum airspeed, m/s (0 for a hover-capable vehicle).
    pub vmin: f32,
    /// Maximum speed, m/s.
    pub vmax: f32,
    /// Maximum acceleration, m/s².
    pub amax: f32,
    /// Position tracking time constant τx, s.
    pub tau_x: f32,
    /// Velocity tracking time constant τv of the vehicle's own velocity loop, s.
    pub tau_v: f32,
    /// Control period T, s.
    pub period: f32,
    /// Lowest permitted altitude, m above the origin.
    pub alt_min: f32,
    /// Highest permitted altitude, m above the origin.
    pub alt_max: f32,
    /// Normal cruise altitude, m above the origin.
    pub alt_nominal: f32,
    /// Whether the vehicle can hover (multirotor).
    pub hover: bool,
    /// Velocity damping gain `kd` of the onboard tracker (see [`crate::tracker`]); 0 is the
    /// paper's Eq. (4) literally.
    pub damping: f32,
}

impl VehicleProfile {
    /// The paper's fixed-wing profile (Section 4.1): vmin 5, vmax 10 m/s, amax 10 m/s², band
    /// 25–50 m, nominal 30 m, τx 0.25 s, τv 0.5 s, T 0.01 s, with critical damping.
    pub fn paper_fixed_wing() -> Self {
        let mut p = Self {
            vmin: 5.0,
            vmax: 10.0,
            amax: 10.0,
            tau_x: 0.25,
            tau_v: 0.5,
            period: 0.01,
            alt_min: 25.0,
            alt_max: 50.0,
            alt_nominal: 30.0,
            hover: false,
            damping: 0.0,
        };
        p.damping = crate::tracker::critical_damping(p.tau_x, p.tau_v);
        p
    }

    /// The paper's numbers for a hover-capable multirotor: as [`Self::paper_fixed_wing`] with
    /// `vmin = 0` and `hover = true`.
    pub fn paper_multirotor() -> Self {
        Self {
            vmin: 0.0,
            hover: true,
            ..Self::paper_fixed_wing()
        }
    }
}

/// The error budget the plan was built with (docs/method.md, Error budget), metres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ErrorBudget {
    /// Map / geo-referencing error `e_map`.
    pub e_map: f32,
    /// Vehicle position error `e_pos` (the position uncertainty the margin monitor adds).
    pub e_pos: f32,
    /// Wind gust allowance `e_wind`.
    pub e_wind: f32,
    /// Total buffer `et1 = e_map + e_pos + e_wind`.
    pub et1: f32,
}

/// One point of the timed route.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Waypoint {
    /// Position, local ENU metres (`z` = altitude above the origin); stored as `[f32; 3]`.
    #[serde(with = "crate::geometry::wire::vec3")]
    pub pos: Vec3,
    /// Planned arrival time, mission seconds.
    pub t: f32,
    /// Planned speed when passing this waypoint, m/s.
    pub speed: f32,
    /// Corridor half-width of the leg that starts here, m: how far the true position may stray
    /// from the leg's centreline before a mapped obstacle (grown by `e_map`) can be touched.
    pub half_width: f32,
}

/// Direction in which the vehicle flies its circuit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LaunchDirection {
    /// Fly the route as stored.
    #[default]
    Forward,
    /// Fly the route backwards (the reversed schedule, derived onboard from the stored one).
    Reversed,
}

/// Altitude layers within the vehicle's band.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AltitudeLayers {
    /// Layer altitudes, m above the origin, strictly increasing, inside the profile's band.
    pub layers: Vec<f32, MAX_LAYERS>,
    /// Index of the layer the route is planned at.
    pub nominal: u8,
    /// Index of the fallback layer used to avoid a neighbour or on breach.
    pub fallback: u8,
}

/// A roadmap node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RoadNode {
    /// Horizontal position, local EN metres; stored as `[f32; 2]`.
    #[serde(with = "crate::geometry::wire::vec2")]
    pub pos: Vec2,
    /// Distance to the nearest buffered obstacle, m (for the turn constraint `et2`).
    pub clearance: f32,
}

/// An undirected roadmap edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RoadEdge {
    /// First node index.
    pub a: u16,
    /// Second node index.
    pub b: u16,
    /// Smallest clearance along the edge, m (the corridor half-width when flying it).
    pub clearance: f32,
}

/// The roadmap carried onboard for re-routing.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Roadmap {
    /// Nodes.
    pub nodes: Vec<RoadNode, MAX_NODES>,
    /// Undirected edges between `nodes`.
    pub edges: Vec<RoadEdge, MAX_EDGES>,
    /// Index of the base (home) node.
    pub base: u16,
}

/// A point of a neighbour's compact schedule.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SchedulePoint {
    /// Position, local ENU metres; stored as `[f32; 3]`.
    #[serde(with = "crate::geometry::wire::vec3")]
    pub pos: Vec3,
    /// Time, mission seconds.
    pub t: f32,
}

/// Where one neighbour's schedule sits in [`Mission::neighbour_points`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NeighbourSchedule {
    /// The neighbour's vehicle id.
    pub vehicle: u8,
    /// First point index.
    pub start: u16,
    /// Number of points.
    pub len: u16,
}

/// What the vehicle does when a failsafe triggers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FailsafeAction {
    /// Stop advancing the reference and hold on the current leg's centreline.
    #[default]
    HoldOnCentreline,
    /// Keep following the route at the fallback altitude layer.
    ClimbToFallback,
    /// Leave the route and fly the roadmap back to the base node.
    ReturnToBase,
}

/// Onboard monitor and failsafe settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FailsafeConfig {
    /// Fraction of the corridor half-width (cross-track + uncertainty) that raises a caution.
    pub caution: f32,
    /// Fraction that raises a warning.
    pub warning: f32,
    /// Hysteresis: an alarm clears only below its threshold minus this fraction.
    pub hysteresis: f32,
    /// Action on a margin breach.
    pub on_breach: FailsafeAction,
    /// Action when no position update arrives for `lost_link_timeout` seconds.
    pub on_lost_link: FailsafeAction,
    /// Lost-link timeout, s.
    pub lost_link_timeout: f32,
    /// Minimum separation between vehicles at one altitude, m.
    pub separation: f32,
    /// Prediction horizon for neighbour conflicts, s.
    pub horizon: f32,
    /// Time a predicted conflict must stay clear before returning to the nominal layer, s.
    pub clear_time: f32,
}

impl Default for FailsafeConfig {
    fn default() -> Self {
        Self {
            caution: 0.5,
            warning: 0.75,
            hysteresis: 0.1,
            on_breach: FailsafeAction::HoldOnCentreline,
            on_lost_link: FailsafeAction::ReturnToBase,
            lost_link_timeout: 2.0,
            separation: 10.0,
            horizon: 5.0,
            clear_time: 3.0,
        }
    }
}

/// Where the contingency section sits in the blob (filled by [`super::decode`]; the schedules
/// stay in flash and are read on demand with [`super::contingency`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ContingencyIndex {
    /// Number of contingency schedules in the blob.
    pub count: u8,
    /// Byte offset of the contingency section from the start of the blob.
    pub offset: u32,
    /// Bitmask of vehicle ids whose loss is covered.
    pub covered: u16,
    /// CRC-32 of the blob validated before takeoff: a schedule is read on demand only from
    /// that same blob.
    pub crc: u32,
}

/// The schedule to fly when vehicle `lost` is lost. Times are relative: the first waypoint has
/// `t = 0` and the core re-times the schedule from the moment of the switch.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contingency {
    /// Vehicle id whose loss this covers.
    pub lost: u8,
    /// The route to fly instead.
    pub route: Vec<Waypoint, MAX_WAYPOINTS>,
}

/// A decoded mission blob: everything one vehicle flies with no planner in reach.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mission {
    /// This vehicle's id, `< fleet_size`.
    pub vehicle_id: u8,
    /// Number of vehicles in the fleet.
    pub fleet_size: u8,
    /// Geographic origin of the local frame.
    pub origin: GeoOrigin,
    /// Vehicle profile.
    pub profile: VehicleProfile,
    /// Error budget used by the planner.
    pub budget: ErrorBudget,
    /// Timed route (in its stored direction).
    pub route: Vec<Waypoint, MAX_WAYPOINTS>,
    /// Launch direction chosen by the planner.
    pub launch: LaunchDirection,
    /// Altitude layers and the fallback layer.
    pub layers: AltitudeLayers,
    /// Roadmap for re-routing.
    pub roadmap: Roadmap,
    /// The other vehicles' compact schedules.
    pub neighbours: Vec<NeighbourSchedule, MAX_VEHICLES>,
    /// Points of all neighbour schedules.
    pub neighbour_points: Vec<SchedulePoint, MAX_NEIGHBOUR_POINTS>,
    /// Monitor and failsafe settings.
    pub failsafe: FailsafeConfig,
    /// Index of the contingency schedules left in the blob (not encoded by [`super::encode`];
    /// pass contingencies to [`super::encode_with_contingencies`]).
    pub contingencies: ContingencyIndex,
}

impl Mission {
    /// An empty mission with every field zero (not valid: decode a blob into it). `const`, so a
    /// firmware can place a mission (or an [`crate::Autopilot`]) in a `static` in `.bss` instead
    /// of building ~90 KiB on the stack.
    pub const fn empty() -> Self {
        Self {
            vehicle_id: 0,
            fleet_size: 0,
            origin: GeoOrigin {
                lat_e7: 0,
                lon_e7: 0,
                alt_m: 0.0,
            },
            profile: VehicleProfile {
                vmin: 0.0,
                vmax: 0.0,
                amax: 0.0,
                tau_x: 0.0,
                tau_v: 0.0,
                period: 0.0,
                alt_min: 0.0,
                alt_max: 0.0,
                alt_nominal: 0.0,
                hover: false,
                damping: 0.0,
            },
            budget: ErrorBudget {
                e_map: 0.0,
                e_pos: 0.0,
                e_wind: 0.0,
                et1: 0.0,
            },
            route: Vec::new(),
            launch: LaunchDirection::Forward,
            layers: AltitudeLayers {
                layers: Vec::new(),
                nominal: 0,
                fallback: 0,
            },
            roadmap: Roadmap {
                nodes: Vec::new(),
                edges: Vec::new(),
                base: 0,
            },
            neighbours: Vec::new(),
            neighbour_points: Vec::new(),
            failsafe: FailsafeConfig {
                caution: 0.0,
                warning: 0.0,
                hysteresis: 0.0,
                on_breach: FailsafeAction::HoldOnCentreline,
                on_lost_link: FailsafeAction::HoldOnCentreline,
                lost_link_timeout: 0.0,
                separation: 0.0,
                horizon: 0.0,
                clear_time: 0.0,
            },
            contingencies: ContingencyIndex {
                count: 0,
                offset: 0,
                covered: 0,
                crc: 0,
            },
        }
    }
}
