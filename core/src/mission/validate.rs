//! Range and consistency checks of a decoded (or to-be-encoded) mission.

use super::error::{Problem, Section, ValidationError};
use super::types::{
    AltitudeLayers, ErrorBudget, FailsafeConfig, GeoOrigin, Mission, RoadEdge, RoadNode, Roadmap,
    VehicleProfile, Waypoint,
};
use crate::config::{MAX_MISSION_TIME_S, MAX_VEHICLES};

/// Relative slack allowed on speed and altitude checks (float rounding of the planner's f64).
const SLACK: f32 = 1e-3;

fn err(section: Section, index: usize, field: &'static str, problem: Problem) -> ValidationError {
    ValidationError {
        section,
        index: u32::try_from(index).unwrap_or(u32::MAX),
        field,
        problem,
    }
}

/// Checks `x` is finite and, if `positive`, `> 0`, else `≥ 0`.
fn check_nonneg(x: f32, s: Section, i: usize, field: &'static str) -> Result<(), ValidationError> {
    if !x.is_finite() {
        Err(err(s, i, field, Problem::NotFinite))
    } else if x < 0.0 {
        Err(err(s, i, field, Problem::Negative))
    } else {
        Ok(())
    }
}

fn check_positive(
    x: f32,
    s: Section,
    i: usize,
    field: &'static str,
) -> Result<(), ValidationError> {
    if !x.is_finite() {
        Err(err(s, i, field, Problem::NotFinite))
    } else if x <= 0.0 {
        Err(err(s, i, field, Problem::NotPositive))
    } else {
        Ok(())
    }
}

fn check_finite(x: f32, s: Section, i: usize, field: &'static str) -> Result<(), ValidationError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(err(s, i, field, Problem::NotFinite))
    }
}

/// Validates the vehicle id and fleet size.
pub fn identity(vehicle_id: u8, fleet_size: u8) -> Result<(), ValidationError> {
    let s = Section::Identity;
    if fleet_size == 0 || usize::from(fleet_size) > MAX_VEHICLES {
        return Err(err(s, 0, "fleet_size", Problem::OutOfRange));
    }
    if vehicle_id >= fleet_size {
        return Err(err(s, 0, "vehicle_id", Problem::BadIndex));
    }
    Ok(())
}

/// Validates the geographic origin.
pub fn origin(o: &GeoOrigin) -> Result<(), ValidationError> {
    let s = Section::Origin;
    if !(-900_000_000..=900_000_000).contains(&o.lat_e7) {
        return Err(err(s, 0, "lat_e7", Problem::OutOfRange));
    }
    if !(-1_800_000_000..=1_800_000_000).contains(&o.lon_e7) {
        return Err(err(s, 0, "lon_e7", Problem::OutOfRange));
    }
    check_finite(o.alt_m, s, 0, "alt_m")
}

/// Validates a vehicle profile.
pub fn profile(p: &VehicleProfile) -> Result<(), ValidationError> {
    let s = Section::Profile;
    check_nonneg(p.vmin, s, 0, "vmin")?;
    check_positive(p.vmax, s, 0, "vmax")?;
    if p.vmin > p.vmax {
        return Err(err(s, 0, "vmin", Problem::MinAboveMax));
    }
    check_positive(p.amax, s, 0, "amax")?;
    check_positive(p.tau_x, s, 0, "tau_x")?;
    check_positive(p.tau_v, s, 0, "tau_v")?;
    check_positive(p.period, s, 0, "period")?;
    // The discrete loop of Eq. (4) needs T ≤ τv (and T ≤ τx) to be stable.
    if p.period > p.tau_v || p.period > p.tau_x {
        return Err(err(s, 0, "period", Problem::OutOfRange));
    }
    check_finite(p.alt_min, s, 0, "alt_min")?;
    check_finite(p.alt_max, s, 0, "alt_max")?;
    check_finite(p.alt_nominal, s, 0, "alt_nominal")?;
    if p.alt_min > p.alt_max {
        return Err(err(s, 0, "alt_min", Problem::MinAboveMax));
    }
    if p.alt_nominal < p.alt_min || p.alt_nominal > p.alt_max {
        return Err(err(s, 0, "alt_nominal", Problem::OutOfRange));
    }
    check_nonneg(p.damping, s, 0, "damping")?;
    if p.hover != (p.vmin == 0.0) {
        return Err(err(s, 0, "hover", Problem::OutOfRange));
    }
    Ok(())
}

/// Validates the error budget.
pub fn budget(b: &ErrorBudget) -> Result<(), ValidationError> {
    let s = Section::Budget;
    check_nonneg(b.e_map, s, 0, "e_map")?;
    check_nonneg(b.e_pos, s, 0, "e_pos")?;
    check_nonneg(b.e_wind, s, 0, "e_wind")?;
    check_nonneg(b.et1, s, 0, "et1")?;
    let sum = b.e_map + b.e_pos + b.e_wind;
    if (b.et1 - sum).abs() > SLACK * (1.0 + sum) {
        return Err(err(s, 0, "et1", Problem::OutOfRange));
    }
    Ok(())
}

/// Validates waypoint `i` of a route given the previous one. Used for the route and, streaming,
/// for contingency routes.
pub fn waypoint(
    s: Section,
    i: usize,
    w: &Waypoint,
    prev: Option<&Waypoint>,
    p: &VehicleProfile,
) -> Result<(), ValidationError> {
    for (c, name) in w.pos.iter().zip(["pos.x", "pos.y", "pos.z"]) {
        check_finite(*c, s, i, name)?;
    }
    let z = w.pos.z;
    let band = SLACK * (1.0 + p.alt_max.abs());
    if z < p.alt_min - band || z > p.alt_max + band {
        return Err(err(s, i, "pos.z", Problem::OutOfRange));
    }
    check_nonneg(w.t, s, i, "t")?;
    if w.t > MAX_MISSION_TIME_S {
        return Err(err(s, i, "t", Problem::OutOfRange));
    }
    check_nonneg(w.speed, s, i, "speed")?;
    if w.speed > p.vmax * (1.0 + SLACK) {
        return Err(err(s, i, "speed", Problem::OutOfRange));
    }
    check_positive(w.half_width, s, i, "half_width")?;
    if let Some(q) = prev {
        if w.t <= q.t {
            return Err(err(s, i, "t", Problem::NotIncreasing));
        }
        let d = (w.pos - q.pos).norm();
        if d > p.vmax * (w.t - q.t) * (1.0 + SLACK) + SLACK {
            return Err(err(s, i, "t", Problem::TooFast));
        }
    }
    Ok(())
}

/// Validates a whole route (at least two waypoints).
pub fn route(s: Section, r: &[Waypoint], p: &VehicleProfile) -> Result<(), ValidationError> {
    if r.len() < 2 {
        return Err(err(s, r.len(), "len", Problem::TooShort));
    }
    let mut prev = None;
    for (i, w) in r.iter().enumerate() {
        waypoint(s, i, w, prev, p)?;
        prev = Some(w);
    }
    Ok(())
}

/// Validates the altitude layers against the profile's band.
pub fn layers(l: &AltitudeLayers, p: &VehicleProfile) -> Result<(), ValidationError> {
    let s = Section::Layers;
    if l.layers.is_empty() {
        return Err(err(s, 0, "layers", Problem::TooShort));
    }
    let mut prev: Option<f32> = None;
    for (i, &a) in l.layers.iter().enumerate() {
        check_finite(a, s, i, "layers")?;
        if a < p.alt_min || a > p.alt_max {
            return Err(err(s, i, "layers", Problem::OutOfRange));
        }
        if prev.is_some_and(|q| a <= q) {
            return Err(err(s, i, "layers", Problem::NotIncreasing));
        }
        prev = Some(a);
    }
    if usize::from(l.nominal) >= l.layers.len() {
        return Err(err(s, 0, "nominal", Problem::BadIndex));
    }
    if usize::from(l.fallback) >= l.layers.len() {
        return Err(err(s, 0, "fallback", Problem::BadIndex));
    }
    if l.layers.len() > 1 && l.fallback == l.nominal {
        return Err(err(s, 0, "fallback", Problem::Duplicate));
    }
    Ok(())
}

fn node(i: usize, n: &RoadNode) -> Result<(), ValidationError> {
    let s = Section::Nodes;
    check_finite(n.pos.x, s, i, "pos.x")?;
    check_finite(n.pos.y, s, i, "pos.y")?;
    check_nonneg(n.clearance, s, i, "clearance")
}

fn edge(i: usize, e: &RoadEdge, nodes: usize) -> Result<(), ValidationError> {
    let s = Section::Edges;
    if usize::from(e.a) >= nodes {
        return Err(err(s, i, "a", Problem::BadIndex));
    }
    if usize::from(e.b) >= nodes || e.b == e.a {
        return Err(err(s, i, "b", Problem::BadIndex));
    }
    check_nonneg(e.clearance, s, i, "clearance")
}

/// Validates the roadmap (an empty roadmap is allowed: no re-routing onboard).
pub fn roadmap(r: &Roadmap) -> Result<(), ValidationError> {
    for (i, n) in r.nodes.iter().enumerate() {
        node(i, n)?;
    }
    for (i, e) in r.edges.iter().enumerate() {
        edge(i, e, r.nodes.len())?;
    }
    if !r.nodes.is_empty() && usize::from(r.base) >= r.nodes.len() {
        return Err(err(Section::Base, 0, "base", Problem::BadIndex));
    }
    if r.nodes.is_empty() && r.base != 0 {
        return Err(err(Section::Base, 0, "base", Problem::BadIndex));
    }
    Ok(())
}

/// Validates the neighbour schedules.
pub fn neighbours(m: &Mission) -> Result<(), ValidationError> {
    let s = Section::Neighbours;
    let mut seen: u32 = 0;
    for (i, n) in m.neighbours.iter().enumerate() {
        if n.vehicle >= m.fleet_size || n.vehicle == m.vehicle_id {
            return Err(err(s, i, "vehicle", Problem::BadIndex));
        }
        let bit = 1u32 << n.vehicle;
        if seen & bit != 0 {
            return Err(err(s, i, "vehicle", Problem::Duplicate));
        }
        seen |= bit;
        let end = usize::from(n.start) + usize::from(n.len);
        let Some(points) = m.neighbour_points.get(usize::from(n.start)..end) else {
            return Err(err(s, i, "len", Problem::BadIndex));
        };
        let mut prev: Option<f32> = None;
        for (j, q) in points.iter().enumerate() {
            let k = usize::from(n.start) + j;
            let sp = Section::NeighbourPoints;
            for (c, name) in q.pos.iter().zip(["pos.x", "pos.y", "pos.z"]) {
                check_finite(*c, sp, k, name)?;
            }
            check_nonneg(q.t, sp, k, "t")?;
            if q.t > MAX_MISSION_TIME_S {
                return Err(err(sp, k, "t", Problem::OutOfRange));
            }
            if prev.is_some_and(|p| q.t <= p) {
                return Err(err(sp, k, "t", Problem::NotIncreasing));
            }
            prev = Some(q.t);
        }
    }
    Ok(())
}

/// Validates the failsafe settings.
pub fn failsafe(f: &FailsafeConfig) -> Result<(), ValidationError> {
    let s = Section::Failsafe;
    check_positive(f.caution, s, 0, "caution")?;
    check_positive(f.warning, s, 0, "warning")?;
    if f.caution >= f.warning {
        return Err(err(s, 0, "caution", Problem::MinAboveMax));
    }
    if f.warning >= 1.0 {
        return Err(err(s, 0, "warning", Problem::OutOfRange));
    }
    check_nonneg(f.hysteresis, s, 0, "hysteresis")?;
    if f.hysteresis >= f.caution {
        return Err(err(s, 0, "hysteresis", Problem::OutOfRange));
    }
    check_positive(f.lost_link_timeout, s, 0, "lost_link_timeout")?;
    check_positive(f.separation, s, 0, "separation")?;
    check_positive(f.horizon, s, 0, "horizon")?;
    check_nonneg(f.clear_time, s, 0, "clear_time")
}

/// Validates everything in a mission except the contingency section.
pub fn mission(m: &Mission) -> Result<(), ValidationError> {
    identity(m.vehicle_id, m.fleet_size)?;
    origin(&m.origin)?;
    profile(&m.profile)?;
    budget(&m.budget)?;
    route(Section::Route, &m.route, &m.profile)?;
    layers(&m.layers, &m.profile)?;
    roadmap(&m.roadmap)?;
    neighbours(m)?;
    failsafe(&m.failsafe)
}

/// Validates the header of a contingency (the lost vehicle's id).
pub fn contingency_lost(i: usize, lost: u8, m: &Mission) -> Result<(), ValidationError> {
    if lost >= m.fleet_size || lost == m.vehicle_id {
        return Err(err(Section::Contingencies, i, "lost", Problem::BadIndex));
    }
    if m.contingencies.covered & (1u16 << lost) != 0 {
        return Err(err(Section::Contingencies, i, "lost", Problem::Duplicate));
    }
    Ok(())
}
