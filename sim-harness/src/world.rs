//! The true world: obstacle polygons in local ENU metres (the real buildings, not the planner's
//! buffered ones) and a fast signed clearance query.
//!
//! Obstacles are vertical prisms of unbounded height: the planner treats footprints in 2D, so
//! does the check. Each obstacle is a set of closed rings combined with the even–odd rule (the
//! first ring is normally the outline and the others holes, but the rule does not depend on it).
//! Callers pass the obstacles in; a plan directory, a map file or a perturbed copy (map error)
//! all end up here.

use crate::grid::{Segment, SegmentGrid};

/// One true obstacle: closed rings (the last point need not repeat the first).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Obstacle {
    /// Rings in local EN metres; even–odd rule within the obstacle.
    pub rings: Vec<Vec<[f64; 2]>>,
}

impl Obstacle {
    /// An obstacle with a single outline.
    pub fn polygon(outline: Vec<[f64; 2]>) -> Self {
        Self {
            rings: vec![outline],
        }
    }

    /// An axis-aligned rectangle `[x0, x1] × [y0, y1]`.
    pub fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Self::polygon(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    }
}

/// Settings of the clearance query.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WorldOptions {
    /// Grid cell size, metres.
    pub cell: f64,
    /// Clearances beyond this are reported as this value, metres.
    pub cap: f64,
}

impl Default for WorldOptions {
    /// 4 m cells; clearances are exact up to 50 m (far beyond any buffer the planner uses).
    fn default() -> Self {
        Self {
            cell: 4.0,
            cap: 50.0,
        }
    }
}

/// A malformed obstacle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A ring has fewer than three distinct points.
    #[error("obstacle {obstacle} ring {ring}: fewer than 3 points")]
    DegenerateRing {
        /// Obstacle index.
        obstacle: usize,
        /// Ring index within the obstacle.
        ring: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("obstacle {obstacle} ring {ring} point {point}: coordinate is not finite")]
    NonFinite {
        /// Obstacle index.
        obstacle: usize,
        /// Ring index within the obstacle.
        ring: usize,
        /// Point index within the ring.
        point: usize,
    },
    /// The settings are not positive and finite.
    #[error("world options: cell and cap must be positive and finite")]
    BadOptions,
}

/// True obstacles with their clearance grid.
#[derive(Debug, Clone)]
pub struct World {
    obstacles: Vec<Obstacle>,
    grid: SegmentGrid,
    map_error: f64,
}

impl World {
    /// A world without obstacles (every clearance is the cap).
    pub fn empty() -> Self {
        let opts = WorldOptions::default();
        Self {
            obstacles: Vec::new(),
            grid: SegmentGrid::new(&[], true, opts.cell, opts.cap),
            map_error: 0.0,
        }
    }

    /// Checks the obstacles and builds the clearance grid.
    pub fn new(obstacles: Vec<Obstacle>, options: WorldOptions) -> Result<Self, WorldError> {
        Self::with_map_error(obstacles, options, 0.0)
    }

    /// Like [`Self::new`], and also answers [`Self::clearance_shifted`] exactly for obstacles
    /// each displaced by `d` and grown by `g` with `|d| + g ≤ map_error` metres (the true world
    /// of a map drawn with that error).
    pub fn with_map_error(
        obstacles: Vec<Obstacle>,
        options: WorldOptions,
        map_error: f64,
    ) -> Result<Self, WorldError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(options.cell) || !ok(options.cap) {
            return Err(WorldError::BadOptions);
        }
        let mut segs = Vec::new();
        for (oi, ob) in obstacles.iter().enumerate() {
            for (ri, ring) in ob.rings.iter().enumerate() {
                if let Some(pi) = ring
                    .iter()
                    .position(|p| !(p[0].is_finite() && p[1].is_finite()))
                {
                    return Err(WorldError::NonFinite {
                        obstacle: oi,
                        ring: ri,
                        point: pi,
                    });
                }
                let mut pts: Vec<[f64; 2]> = ring.clone();
                pts.dedup();
                if pts.len() > 1 && pts.first() == pts.last() {
                    pts.pop();
                }
                if pts.len() < 3 {
                    return Err(WorldError::DegenerateRing {
                        obstacle: oi,
                        ring: ri,
                    });
                }
                let owner = u32::try_from(oi).unwrap_or(u32::MAX);
                for i in 0..pts.len() {
                    segs.push(Segment {
                        a: pts[i],
                        b: pts[(i + 1) % pts.len()],
                        owner,
                    });
                }
            }
        }
        let grid = SegmentGrid::with_slack(&segs, true, options.cell, options.cap, map_error);
        Ok(Self {
            obstacles,
            grid,
            map_error: map_error.max(0.0),
        })
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Signed horizontal clearance of `p` from the obstacles, metres: positive outside, negative
    /// inside (penetration depth), clamped to `±cap`.
    #[inline]
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        self.grid.signed_distance(p)
    }

    /// Signed clearance of `p` from the obstacles moved by `shifts` (`shifts[i] = [dx, dy, g]`:
    /// obstacle `i` displaced by `(dx, dy)` and grown by `g`), clamped to `±cap`; exact while
    /// every `|d| + g` is within [`Self::map_error`].
    #[inline]
    pub fn clearance_shifted(&self, p: [f64; 2], shifts: &[[f64; 3]]) -> f64 {
        if shifts.is_empty() {
            return self.grid.signed_distance(p);
        }
        self.grid.signed_distance_shifted(p, shifts)
    }

    /// How far [`Self::clearance_shifted`] may move an obstacle and stay exact, m.
    pub fn map_error(&self) -> f64 {
        self.map_error
    }

    /// The clamp of [`Self::clearance`].
    pub fn cap(&self) -> f64 {
        self.grid.cap()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_signs() {
        let w = World::new(
            vec![Obstacle::rectangle(0.0, 0.0, 10.0, 10.0)],
            WorldOptions::default(),
        )
        .unwrap();
        assert!((w.clearance([15.0, 5.0]) - 5.0).abs() < 1e-12);
        assert!((w.clearance([5.0, 4.0]) + 4.0).abs() < 1e-12);
        assert_eq!(w.clearance([500.0, 5.0]), 50.0);
    }

    #[test]
    fn bad_rings_are_named() {
        let e = World::new(
            vec![
                Obstacle::rectangle(0.0, 0.0, 1.0, 1.0),
                Obstacle::polygon(vec![[0.0, 0.0], [1.0, 1.0]]),
            ],
            WorldOptions::default(),
        )
        .unwrap_err();
        assert_eq!(
            e,
            WorldError::DegenerateRing {
                obstacle: 1,
                ring: 0
            }
        );
        let e = World::new(
            vec![Obstacle::polygon(vec![
                [0.0, 0.0],
                [f64::NAN, 1.0],
                [1.0, 0.0],
            ])],
            WorldOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("obstacle 0 ring 0 point 1"));
    }
}
