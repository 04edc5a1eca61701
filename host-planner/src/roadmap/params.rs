//! Parameters of the roadmap stage (TOML section `[roadmap]`).

use serde::{Deserialize, Serialize};

/// Roadmap parameters; every field has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoadmapParams {
    /// Integer grid of the exact Voronoi, metres per unit (default 1 cm). The buffered free-space
    /// boundary is snapped to it once; that snapping is the only approximation of the Voronoi
    /// stage, and the buffer distance is grown by one grid unit so it stays conservative.
    pub grid_m: f64,
    /// Segments per quarter circle in the buffer's round joins (default 8, as GEOS/shapely).
    /// The polygonal arcs have their vertices on the circle; the buffer distance is grown by
    /// `1/cos(step/2)` so that the chords stay at least `et1` from the obstacle.
    pub arc_segments_per_quarter: u32,
    /// Maximum deviation of the polylines that replace parabolic Voronoi arcs, metres.
    pub arc_max_deviation_m: f64,
    /// Margin added around the obstacles' bounding box when no `--area` is given, metres.
    pub area_margin_m: f64,
    /// Largest width or height of the mission area, km (default 20): a larger map or `--area`
    /// is refused before any work, naming the features farthest apart.
    pub max_extent_km: f64,
    /// Edges whose clearance (distance to the buffered obstacles) is at most this are dropped as
    /// touching, metres.
    pub min_clearance_m: f64,
    /// Dead-end edges (after merging degree-2 chains) shorter than this are spurs toward concave
    /// corners and are dropped, repeatedly, metres. Longer dead ends (cul-de-sacs, plazas
    /// reached by one street) are kept.
    pub spur_max_length_m: f64,
    /// Drop every dead end repeatedly, leaving only cycles (every node of degree ≥ 2).
    pub prune_dead_ends: bool,
    /// Keep every connected component instead of only the largest.
    pub keep_all_components: bool,
    /// Longest roadmap edge, metres (0 = no limit; default 60). Merging degree-2 chains can
    /// leave a whole street, or the whole loop around a merged block, as one edge, and every
    /// roadmap node is a surveillance target by default; longer edges are cut into the fewest
    /// even pieces that honour the limit, at merged Voronoi vertices where one is near, else at
    /// interpolated points (straight-through nodes). 60 m ≈ one city-block face, 6 s at 10 m/s:
    /// Prague's perimeter loop gets 28 nodes instead of 2.
    pub max_edge_length_m: f64,
    /// Turn profile (merging of degree-2 vertices, admissible turns in the report): minimum
    /// speed, m/s.
    pub turn_vmin_mps: f64,
    /// Turn profile: maximum speed, m/s.
    pub turn_vmax_mps: f64,
    /// Turn profile: maximum acceleration, m/s².
    pub turn_amax_mps2: f64,
}

impl Default for RoadmapParams {
    fn default() -> Self {
        RoadmapParams {
            grid_m: 0.01,
            arc_segments_per_quarter: 8,
            arc_max_deviation_m: 0.05,
            area_margin_m: crate::map::DEFAULT_AREA_MARGIN_M,
            max_extent_km: crate::map::DEFAULT_MAX_EXTENT_KM,
            min_clearance_m: 0.0,
            spur_max_length_m: 30.0,
            prune_dead_ends: false,
            keep_all_components: false,
            max_edge_length_m: 60.0,
            turn_vmin_mps: 5.0,
            turn_vmax_mps: 10.0,
            turn_amax_mps2: 10.0,
        }
    }
}

impl RoadmapParams {
    /// Checks the parameters; `Err((field, why))`.
    pub fn validate(&self) -> Result<(), (&'static str, &'static str)> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.grid_m) || self.grid_m > 1.0 {
            return Err(("grid_m", "must be in (0, 1] metres"));
        }
        if !(1..=90).contains(&self.arc_segments_per_quarter) {
            return Err(("arc_segments_per_quarter", "must be within 1..=90"));
        }
        if !pos(self.arc_max_deviation_m) {
            return Err(("arc_max_deviation_m", "must be positive"));
        }
        if !(self.area_margin_m.is_finite() && self.area_margin_m >= 0.0) {
            return Err(("area_margin_m", "must be finite and non-negative"));
        }
        if !(self.max_extent_km.is_finite() && self.max_extent_km > 0.0) {
            return Err(("max_extent_km", "must be a positive number of km"));
        }
        if !(self.min_clearance_m.is_finite() && self.min_clearance_m >= 0.0) {
            return Err(("min_clearance_m", "must be finite and non-negative"));
        }
        if !(self.spur_max_length_m.is_finite() && self.spur_max_length_m >= 0.0) {
            return Err(("spur_max_length_m", "must be finite and non-negative"));
        }
        if !(self.max_edge_length_m.is_finite() && self.max_edge_length_m >= 0.0) {
            return Err((
                "max_edge_length_m",
                "must be finite and non-negative (0 = no limit)",
            ));
        }
        if !(self.turn_vmin_mps >= 0.0 && self.turn_vmax_mps >= self.turn_vmin_mps) {
            return Err(("turn_vmin_mps", "need 0 <= vmin <= vmax"));
        }
        if !pos(self.turn_amax_mps2) {
            return Err(("turn_amax_mps2", "must be positive"));
        }
        Ok(())
    }

    /// Angular step of the buffer's round joins, radians.
    pub fn join_step(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 / self.arc_segments_per_quarter as f64
    }

    /// The distance actually used to buffer, so that the snapped polygonal buffer contains the
    /// exact `et1` offset: `et1 / cos(step/2) + grid`.
    pub fn buffer_distance(&self, et1: f64) -> f64 {
        et1 / (0.5 * self.join_step()).cos() + self.grid_m
    }
}
