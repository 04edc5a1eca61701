//! What a mission blob holds, as plain data for `sortie inspect` (table or JSON).

use serde::Serialize;
use sortie_core::mission::{self, FailsafeConfig, Mission, VehicleProfile, Waypoint};

/// Summary of a route (the main one or a contingency).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteSummary {
    /// Number of waypoints.
    pub waypoints: usize,
    /// Length of the polyline, m (3D).
    pub length_m: f64,
    /// Planned duration from the first to the last waypoint, s.
    pub duration_s: f64,
    /// Lowest and highest planned speed, m/s.
    pub speed_range: Option<(f32, f32)>,
    /// Lowest and highest altitude, m.
    pub altitude_range: Option<(f32, f32)>,
    /// Narrowest corridor half-width, m.
    pub min_half_width: Option<f32>,
    /// Whether the route ends where it starts (within 1 m).
    pub closed: bool,
    /// First waypoint.
    pub first: Option<Waypoint>,
    /// Last waypoint.
    pub last: Option<Waypoint>,
}

impl RouteSummary {
    /// Summarises `route`.
    pub fn of(route: &[Waypoint]) -> Self {
        let length_m = route
            .windows(2)
            .map(|w| {
                let d = [
                    f64::from(w[1].pos[0] - w[0].pos[0]),
                    f64::from(w[1].pos[1] - w[0].pos[1]),
                    f64::from(w[1].pos[2] - w[0].pos[2]),
                ];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .sum();
        let range = |f: fn(&Waypoint) -> f32| {
            route
                .iter()
                .map(f)
                .fold(None, |acc: Option<(f32, f32)>, v| {
                    Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
                })
        };
        let (first, last) = (route.first().copied(), route.last().copied());
        let closed = match (first, last) {
            (Some(a), Some(b)) if route.len() > 1 => {
                let d: f32 = (0..3).map(|k| (a.pos[k] - b.pos[k]).powi(2)).sum();
                d.sqrt() <= 1.0
            }
            _ => false,
        };
        Self {
            waypoints: route.len(),
            length_m,
            duration_s: match (first, last) {
                (Some(a), Some(b)) => f64::from(b.t - a.t),
                _ => 0.0,
            },
            speed_range: range(|w| w.speed),
            altitude_range: range(|w| w.pos[2]),
            min_half_width: range(|w| w.half_width).map(|r| r.0),
            closed,
            first,
            last,
        }
    }
}

/// One neighbour schedule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NeighbourSummary {
    /// The neighbour's vehicle id.
    pub vehicle: u8,
    /// Points in its compact schedule.
    pub points: u16,
    /// Time span of the schedule, s.
    pub span_s: Option<(f32, f32)>,
}

/// One contingency schedule, read on demand from the blob bytes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContingencySummary {
    /// The vehicle whose loss it covers.
    pub lost: u8,
    /// Its route, or why it could not be read.
    pub route: Result<RouteSummary, ContingencyReadError>,
}

/// Why a contingency schedule listed in a blob could not be read. Serializes as its message.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ContingencyReadError {
    /// The index says the blob covers the loss, but no schedule is stored for it.
    #[error("listed as covered but not found")]
    Missing,
    /// The stored schedule does not decode.
    #[error(transparent)]
    Decode(#[from] mission::DecodeError),
}

impl Serialize for ContingencyReadError {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Everything `sortie inspect` shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionSummary {
    /// Blob size, bytes.
    pub blob_bytes: usize,
    /// Blob format version.
    pub format_version: u16,
    /// Vehicle id.
    pub vehicle_id: u8,
    /// Fleet size.
    pub fleet_size: u8,
    /// Origin latitude, degrees.
    pub origin_lat_deg: f64,
    /// Origin longitude, degrees.
    pub origin_lon_deg: f64,
    /// Origin altitude, m.
    pub origin_alt_m: f32,
    /// Vehicle profile.
    pub profile: VehicleProfile,
    /// Error budget: `e_map`, `e_pos`, `e_wind`, `et1`, m.
    pub budget: [f32; 4],
    /// The route.
    pub route: RouteSummary,
    /// Launch direction.
    pub launch: String,
    /// Altitude layers, m.
    pub layers: Vec<f32>,
    /// Index of the nominal layer.
    pub nominal_layer: u8,
    /// Index of the fallback layer.
    pub fallback_layer: u8,
    /// Roadmap nodes.
    pub roadmap_nodes: usize,
    /// Roadmap edges.
    pub roadmap_edges: usize,
    /// Base node index.
    pub base_node: u16,
    /// Narrowest roadmap edge clearance, m.
    pub min_edge_clearance: Option<f32>,
    /// Neighbour schedules.
    pub neighbours: Vec<NeighbourSummary>,
    /// Failsafe settings.
    pub failsafe: FailsafeConfig,
    /// Contingency schedules.
    pub contingencies: Vec<ContingencySummary>,
}

/// Summarises a decoded mission; `blob` (the bytes it came from) is read for the contingencies.
pub fn summarize(m: &Mission, blob: &[u8]) -> MissionSummary {
    let neighbours = m
        .neighbours
        .iter()
        .map(|n| {
            let pts = m
                .neighbour_points
                .get(usize::from(n.start)..usize::from(n.start) + usize::from(n.len))
                .unwrap_or(&[]);
            NeighbourSummary {
                vehicle: n.vehicle,
                points: n.len,
                span_s: pts.first().zip(pts.last()).map(|(a, b)| (a.t, b.t)),
            }
        })
        .collect();
    let mut contingencies = Vec::new();
    let mut scratch = m.route.clone();
    for lost in 0..16u8 {
        if m.contingencies.covered & (1u16 << lost) == 0 {
            continue;
        }
        scratch.clear();
        let route = match mission::contingency(blob, m, lost, &mut scratch) {
            Ok(true) => Ok(RouteSummary::of(&scratch)),
            Ok(false) => Err(ContingencyReadError::Missing),
            Err(e) => Err(ContingencyReadError::Decode(e)),
        };
        contingencies.push(ContingencySummary { lost, route });
    }
    let version = blob
        .get(4..6)
        .map_or(0, |b| u16::from_le_bytes([b[0], b[1]]));
    MissionSummary {
        blob_bytes: blob.len(),
        format_version: version,
        vehicle_id: m.vehicle_id,
        fleet_size: m.fleet_size,
        origin_lat_deg: f64::from(m.origin.lat_e7) * 1e-7,
        origin_lon_deg: f64::from(m.origin.lon_e7) * 1e-7,
        origin_alt_m: m.origin.alt_m,
        profile: m.profile,
        budget: [
            m.budget.e_map,
            m.budget.e_pos,
            m.budget.e_wind,
            m.budget.et1,
        ],
        route: RouteSummary::of(&m.route),
        launch: format!("{:?}", m.launch),
        layers: m.layers.layers.iter().copied().collect(),
        nominal_layer: m.layers.nominal,
        fallback_layer: m.layers.fallback,
        roadmap_nodes: m.roadmap.nodes.len(),
        roadmap_edges: m.roadmap.edges.len(),
        base_node: m.roadmap.base,
        min_edge_clearance: m.roadmap.edges.iter().map(|e| e.clearance).reduce(f32::min),
        neighbours,
        failsafe: m.failsafe,
        contingencies,
    }
}
