//! The roadmap (docs/method.md, Step 4: buffer to Step 6: filter): buffer + union of the obstacles
//! by `et1`, exact segment Voronoi of the free-space boundary, filtering into a graph of edges with
//! their clearances.
//!
//! Guarantee: every kept edge lies in free space, i.e. outside the snapped buffered obstacles,
//! which contain the exact `et1` offset of every obstacle (the buffer distance is grown for the
//! polygonal joins and for the grid, see [`RoadmapParams::buffer_distance`]); so every point of
//! every edge is at least `et1 + clearance` from every original obstacle.

pub mod buffer;
pub mod filter;
pub mod geom;
pub mod graph;
pub mod layers;
mod params;
pub mod split;
pub mod turn;
pub mod voronoi;

pub use filter::FilterStats;
pub use graph::{Edge, EdgeId, Node, NodeId, Roadmap};
pub use params::RoadmapParams;
pub use turn::{TurnStats, admissible_turns, turn_ok};

use crate::map::MapData;
use geo::MultiPolygon;
use std::collections::BTreeMap;
use std::time::Instant;

/// Everything the roadmap stage produces.
#[derive(Debug, Clone)]
pub struct RoadmapBuild {
    /// Buffered, unioned obstacles (ENU metres, not clipped to the area).
    pub buffered: MultiPolygon<f64>,
    /// Every primary finite Voronoi edge as a polyline (figure (f)), ENU metres.
    pub raw_voronoi: Vec<Vec<[f64; 2]>>,
    /// The filtered roadmap.
    pub roadmap: Roadmap,
    /// Counts before and after each filter.
    pub stats: FilterStats,
    /// Wall time per stage, milliseconds (`buffer`, `free_space`, `voronoi`, `filter`; and
    /// `voronoi_sweep`, the part of `voronoi` spent in boostvoronoi's sweep).
    pub stage_ms: BTreeMap<String, f64>,
    /// Free-space boundary segments fed to the Voronoi (the buffered boundary vertices).
    pub voronoi_sites: usize,
    /// The buffer distance actually used (≥ et1), metres.
    pub buffer_distance_m: f64,
}

/// Why a roadmap cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoadmapError {
    /// A parameter is invalid.
    #[error("roadmap parameter `{field}`: {why}")]
    BadParam {
        /// The TOML field.
        field: &'static str,
        /// What is wrong.
        why: &'static str,
    },
    /// `et1` is negative or not finite.
    #[error("et1 = {0} m is invalid: must be finite and non-negative")]
    BadEt1(f64),
    /// The mission area is empty or not finite.
    #[error("mission area {0:?} (ENU m) is empty or not finite")]
    BadArea([f64; 4]),
    /// A coordinate does not fit the integer grid.
    #[error(
        "point {point:?} (ENU m) lies outside the Voronoi grid (|x|, |y| <= {limit_m:.0} m at grid {grid_m} m)"
    )]
    OffGrid {
        /// The point.
        point: [f64; 2],
        /// The largest coordinate representable.
        limit_m: f64,
        /// The grid.
        grid_m: f64,
    },
    /// The buffered obstacles cover the whole mission area.
    #[error(
        "no free space: the obstacles buffered by {buffer_m:.2} m cover the whole mission area"
    )]
    NoFreeSpace {
        /// The buffer distance used.
        buffer_m: f64,
    },
    /// The Voronoi builder failed.
    #[error(transparent)]
    Voronoi(#[from] voronoi::VoronoiError),
}

/// Builds the roadmap of `map` with obstacles buffered by `et1`.
pub fn build(
    map: &MapData,
    et1: f64,
    params: &RoadmapParams,
) -> Result<RoadmapBuild, RoadmapError> {
    params
        .validate()
        .map_err(|(field, why)| RoadmapError::BadParam { field, why })?;
    if !(et1.is_finite() && et1 >= 0.0) {
        return Err(RoadmapError::BadEt1(et1));
    }
    let area = map.area;
    if !(area.iter().all(|v| v.is_finite()) && area[0] < area[2] && area[1] < area[3]) {
        return Err(RoadmapError::BadArea(area));
    }
    let mut stage_ms = BTreeMap::new();
    let mut clock = Instant::now();
    let mut lap = |name: &str, stage_ms: &mut BTreeMap<String, f64>| {
        let now = Instant::now();
        stage_ms.insert(name.to_string(), (now - clock).as_secs_f64() * 1e3);
        clock = now;
    };

    let buffered = buffer::buffer_union(&map.obstacles, et1, params);
    lap("buffer", &mut stage_ms);

    let off_grid = |point: [f64; 2]| RoadmapError::OffGrid {
        point,
        limit_m: buffer::MAX_GRID_COORD as f64 * params.grid_m,
        grid_m: params.grid_m,
    };
    let shapes = buffer::free_space(&buffered, area, params.grid_m).map_err(off_grid)?;
    let buffer_distance_m = params.buffer_distance(et1);
    if shapes.is_empty() {
        return Err(RoadmapError::NoFreeSpace {
            buffer_m: buffer_distance_m,
        });
    }
    let g = |p: [f64; 2]| buffer::to_grid(p, params.grid_m).ok_or_else(|| off_grid(p));
    let sw = g([area[0], area[1]])?;
    let ne = g([area[2], area[3]])?;
    let sites = voronoi::Sites::new(&shapes, [sw[0], sw[1], ne[0], ne[1]], params.grid_m);
    lap("free_space", &mut stage_ms);

    let vd = voronoi::build(
        &sites,
        params.grid_m,
        params.arc_max_deviation_m,
        params.min_clearance_m,
    )?;
    let raw_voronoi = vd.raw.clone();
    lap("voronoi", &mut stage_ms);
    stage_ms.insert("voronoi_sweep".into(), vd.build_ms);

    let (roadmap, stats) = filter::filter(
        vd,
        &sites,
        filter::FilterOptions {
            min_clearance: params.min_clearance_m,
            prune_dead_ends: params.prune_dead_ends,
            spur_max_length: params.spur_max_length_m,
            turn_profile: (
                params.turn_vmin_mps,
                params.turn_vmax_mps,
                params.turn_amax_mps2,
            ),
            keep_all_components: params.keep_all_components,
            max_edge_length: params.max_edge_length_m,
        },
    );
    lap("filter", &mut stage_ms);
    Ok(RoadmapBuild {
        buffered,
        raw_voronoi,
        roadmap,
        stats,
        stage_ms,
        voronoi_sites: sites.seg.len(),
        buffer_distance_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::{LineString, Polygon};

    fn poly(pts: &[(f64, f64)]) -> Polygon<f64> {
        let mut v = pts.to_vec();
        v.push(pts[0]);
        Polygon::new(LineString::from(v), vec![])
    }

    fn passes_near(r: &Roadmap, p: [f64; 2], tol: f64) -> bool {
        r.edges.iter().any(|e| {
            e.polyline
                .windows(2)
                .any(|w| geom::point_segment(p, w[0], w[1]) < tol)
        })
    }

    #[test]
    fn corridor_between_two_arms_of_one_obstacle_is_kept_when_it_joins_two_regions() {
        // A U open to the north with a small obstacle C in its slot: the channel above C lies
        // between two parts of the same obstacle, but it joins the loop around C to the outside.
        let u = poly(&[
            (0.0, 0.0),
            (100.0, 0.0),
            (100.0, 100.0),
            (70.0, 100.0),
            (70.0, 20.0),
            (30.0, 20.0),
            (30.0, 100.0),
            (0.0, 100.0),
        ]);
        let c = poly(&[(45.0, 30.0), (55.0, 30.0), (55.0, 40.0), (45.0, 40.0)]);
        let m = MapData::from_polygons(vec![u.clone(), c], 30.0, None);
        let b = build(&m, 2.0, &RoadmapParams::default()).unwrap();
        assert!(passes_near(&b.roadmap, [50.0, 80.0], 0.5), "{:?}", b.stats);
        assert!(
            passes_near(&b.roadmap, [50.0, 26.0], 1.5),
            "loop around C kept"
        );
        assert_eq!(b.stats.components, 1);
        // Without C the slot is a pocket of the U alone: its axis separates the U from itself.
        let m = MapData::from_polygons(vec![u], 30.0, None);
        let b = build(&m, 2.0, &RoadmapParams::default()).unwrap();
        assert!(!passes_near(&b.roadmap, [50.0, 60.0], 0.5), "{:?}", b.stats);
        assert!(b.stats.dropped_self_separating > 0);
    }

    #[test]
    fn two_squares_give_a_corridor_with_exact_clearance() {
        let a = poly(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let c = poly(&[(30.0, 0.0), (40.0, 0.0), (40.0, 10.0), (30.0, 10.0)]);
        let m = MapData::from_polygons(vec![a, c], 30.0, None);
        let p = RoadmapParams::default();
        let b = build(&m, 2.0, &p).unwrap();
        // The corridor x = 20 between the squares: clearance 10 - buffer distance.
        let e = b
            .roadmap
            .edges
            .iter()
            .find(|e| e.polyline.iter().all(|q| (q[0] - 20.0).abs() < 1e-6))
            .expect("a straight corridor edge at x = 20");
        let want = 10.0 - p.buffer_distance(2.0);
        assert!(
            (e.clearance - want).abs() < p.grid_m,
            "{} vs {want}",
            e.clearance
        );
    }

    #[test]
    fn a_wall_across_the_area_gives_two_components_and_the_flag_keeps_both() {
        // A wall splits the area into two halves, each with one obstacle and a loop around it;
        // the left loop is longer (bigger half).
        let wall = poly(&[(-2.0, -200.0), (2.0, -200.0), (2.0, 200.0), (-2.0, 200.0)]);
        let left = poly(&[
            (-120.0, -10.0),
            (-100.0, -10.0),
            (-100.0, 10.0),
            (-120.0, 10.0),
        ]);
        let right = poly(&[(50.0, -10.0), (70.0, -10.0), (70.0, 10.0), (50.0, 10.0)]);
        let mut m = MapData::from_polygons(vec![wall, left, right], 0.0, None);
        m.area = [-200.0, -100.0, 120.0, 100.0];
        let p = RoadmapParams::default();
        let one = build(&m, 3.0, &p).unwrap();
        assert_eq!(one.stats.components, 2, "{:?}", one.stats);
        assert!(
            one.roadmap.nodes.iter().all(|n| n.pos[0] < 0.0),
            "largest = left half"
        );
        let all = build(
            &m,
            3.0,
            &RoadmapParams {
                keep_all_components: true,
                ..p.clone()
            },
        )
        .unwrap();
        assert!(all.roadmap.nodes.iter().any(|n| n.pos[0] > 0.0));
        assert_eq!(
            all.roadmap.edges.len(),
            all.stats.component_edges.iter().sum::<usize>() + all.stats.split_nodes
        );
        assert!(all.stats.split_nodes > 0, "the loops are longer than 60 m");
        assert!(
            all.roadmap
                .edges
                .iter()
                .all(|e| e.length <= p.max_edge_length_m + 1e-9)
        );
        // With every dead end pruned, no node is a leaf.
        let cyc = build(
            &m,
            3.0,
            &RoadmapParams {
                prune_dead_ends: true,
                keep_all_components: true,
                ..p
            },
        )
        .unwrap();
        assert!(cyc.roadmap.adjacency.iter().all(|a| a.len() >= 2));
        assert!(!cyc.roadmap.edges.is_empty());
    }
}
