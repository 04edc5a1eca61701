//! Exact segment Voronoi of the free-space boundary (boostvoronoi on the integer grid).
//!
//! Input sites are the segments of every free-space ring (buffered obstacles' boundaries and the
//! mission rectangle, clipped against each other). The diagram is exact for those integer sites;
//! the only approximation is the snapping to the grid done before. Every primary, finite edge is
//! classified as in free space, inside a buffered obstacle (or outside the area), or touching the
//! boundary; parabolic arcs become polylines whose chords deviate at most `max_dev` from the arc.
//! Clearances come from the Voronoi property (the nearest sites of an edge point are the edge's
//! two sites) with exact point/segment distances.

use super::buffer::GridShapes;
use super::geom::{cross, point_segment, segment_segment};
use boostvoronoi::prelude::{Builder, Line, Point, SourceCategory};

/// Group id of the mission-area boundary.
pub const AREA_GROUP: u32 = 0;

/// The Voronoi input: free-space boundary segments (metres) with their ring neighbours.
#[derive(Debug, Default)]
pub struct Sites {
    /// Segment endpoints in metres; free space is on the left of `a → b`.
    pub seg: Vec<[[f64; 2]; 2]>,
    /// Integer endpoints (the Voronoi input).
    pub grid: Vec<[[i32; 2]; 2]>,
    /// Which obstacle chain the segment belongs to ([`AREA_GROUP`] for the mission rectangle).
    pub group: Vec<u32>,
    /// Previous segment in the ring (ends where this one starts).
    pub prev: Vec<u32>,
    /// Next segment in the ring.
    pub next: Vec<u32>,
}

impl Sites {
    /// Builds the sites from the free-space shapes. A segment on the rectangle's boundary gets
    /// [`AREA_GROUP`]; every maximal run of other segments in a ring is one obstacle chain.
    pub fn new(shapes: &GridShapes, area_grid: [i32; 4], grid_m: f64) -> Self {
        let mut s = Sites::default();
        let mut next_group = AREA_GROUP + 1;
        let [w, so, e, n] = area_grid;
        let on_rect = |p: [i32; 2], q: [i32; 2]| {
            (p[0] == w && q[0] == w)
                || (p[0] == e && q[0] == e)
                || (p[1] == so && q[1] == so)
                || (p[1] == n && q[1] == n)
        };
        for contour in shapes.iter().flatten() {
            let m = contour.len();
            let base = s.seg.len() as u32;
            let rect: Vec<bool> = (0..m)
                .map(|i| on_rect(contour[i], contour[(i + 1) % m]))
                .collect();
            // Start the run numbering right after a rectangle segment, if any.
            let start = rect.iter().position(|&r| r).map_or(0, |i| (i + 1) % m);
            let mut groups = vec![AREA_GROUP; m];
            let mut current = None;
            for k in 0..m {
                let i = (start + k) % m;
                if rect[i] {
                    current = None;
                } else {
                    let g = *current.get_or_insert_with(|| {
                        next_group += 1;
                        next_group - 1
                    });
                    groups[i] = g;
                }
            }
            for i in 0..m {
                let (p, q) = (contour[i], contour[(i + 1) % m]);
                s.grid.push([p, q]);
                let f = |v: [i32; 2]| [v[0] as f64 * grid_m, v[1] as f64 * grid_m];
                s.seg.push([f(p), f(q)]);
                s.group.push(groups[i]);
                s.prev.push(base + ((i + m - 1) % m) as u32);
                s.next.push(base + ((i + 1) % m) as u32);
            }
        }
        s
    }
}

/// A Voronoi site: a segment, or one endpoint of a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Site {
    /// The open segment.
    Segment(u32),
    /// The start (`false`) or end (`true`) point of a segment.
    Point(u32, bool),
}

impl Site {
    /// The obstacle chain the site belongs to.
    pub fn group(self, sites: &Sites) -> u32 {
        match self {
            Site::Segment(i) | Site::Point(i, _) => sites.group[i as usize],
        }
    }

    /// Distance from `p` to the site.
    pub fn dist_point(self, sites: &Sites, p: [f64; 2]) -> f64 {
        match self {
            Site::Segment(i) => {
                let [a, b] = sites.seg[i as usize];
                point_segment(p, a, b)
            }
            Site::Point(i, end) => super::geom::dist(p, sites.seg[i as usize][end as usize]),
        }
    }

    /// Distance from the segment `a–b` to the site.
    pub fn dist_segment(self, sites: &Sites, a: [f64; 2], b: [f64; 2]) -> f64 {
        match self {
            Site::Segment(i) => {
                let [c, d] = sites.seg[i as usize];
                segment_segment(a, b, c, d)
            }
            Site::Point(i, end) => point_segment(sites.seg[i as usize][end as usize], a, b),
        }
    }
}

/// Where an edge lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeClass {
    /// In free space, positive clearance.
    Free,
    /// Inside a buffered obstacle or outside the mission area.
    Inside,
    /// Reaches the boundary (an end vertex at zero clearance).
    Touching,
}

/// One undirected primary finite Voronoi edge.
#[derive(Debug, Clone)]
pub struct VEdge {
    /// Diagram vertex ids of the two ends.
    pub v: [u32; 2],
    /// The two sites the edge separates.
    pub sites: [Site; 2],
    /// Classification.
    pub class: EdgeClass,
    /// Polyline, metres (discretised for parabolic arcs); empty unless `class == Free`.
    pub polyline: Vec<[f64; 2]>,
    /// Minimum distance of the polyline to its sites (= to the free-space boundary), metres.
    pub clearance: f64,
}

/// The classified diagram.
#[derive(Debug, Default)]
pub struct VoronoiOut {
    /// Vertex positions, metres.
    pub vertices: Vec<[f64; 2]>,
    /// Vertex clearance (distance to the nearest site), metres.
    pub vertex_clearance: Vec<f64>,
    /// Primary finite edges.
    pub edges: Vec<VEdge>,
    /// Every primary finite edge as a polyline (for the Voronoi figure).
    pub raw: Vec<Vec<[f64; 2]>>,
    /// Time spent in the sweep itself (boostvoronoi), milliseconds.
    pub build_ms: f64,
}

/// Failure inside the Voronoi builder.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("segment Voronoi failed: {0}")]
pub struct VoronoiError(pub String);

fn site_of(cat: SourceCategory, idx: u32) -> Site {
    match cat {
        SourceCategory::Segment => Site::Segment(idx),
        SourceCategory::SegmentEnd => Site::Point(idx, true),
        SourceCategory::SegmentStart | SourceCategory::SinglePoint => Site::Point(idx, false),
    }
}

/// Whether `q` lies on the free side of `site` (`q` in the site's cell, not on the boundary).
fn free_side(sites: &Sites, site: Site, q: [f64; 2]) -> bool {
    match site {
        Site::Segment(i) => {
            let [a, b] = sites.seg[i as usize];
            cross(a, b, q) > 0.0
        }
        Site::Point(i, end) => {
            let i = i as usize;
            let (before, after) = if end {
                (i, sites.next[i] as usize)
            } else {
                (sites.prev[i] as usize, i)
            };
            let [a, p] = sites.seg[before];
            let b = sites.seg[after][1];
            let d = [p[0] + (q[0] - p[0]), p[1] + (q[1] - p[1])];
            let left_in = cross(a, p, d) > 0.0;
            let left_out = cross(p, b, d) > 0.0;
            if cross(a, p, b) > 0.0 {
                left_in && left_out
            } else {
                left_in || left_out
            }
        }
    }
}

/// Discretises the parabola equidistant from point `f` and the line through `a–b`, between its
/// points `p0` and `p1`, into chords deviating at most `max_dev` from it.
fn parabola(
    f: [f64; 2],
    a: [f64; 2],
    b: [f64; 2],
    p0: [f64; 2],
    p1: [f64; 2],
    max_dev: f64,
) -> Vec<[f64; 2]> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return vec![p0, p1];
    }
    let u = [dx / len, dy / len];
    let nrm = [-u[1], u[0]];
    let local = |p: [f64; 2]| {
        let r = [p[0] - a[0], p[1] - a[1]];
        [r[0] * u[0] + r[1] * u[1], r[0] * nrm[0] + r[1] * nrm[1]]
    };
    let fl = local(f);
    if fl[1].abs() < 1e-12 {
        return vec![p0, p1];
    }
    // y = ((x - fx)² + fy²) / (2 fy): chord deviation over Δx is |k| Δx² / 4 with k = 1/(2 fy).
    let k = 0.5 / fl[1];
    let (x0, x1) = (local(p0)[0], local(p1)[0]);
    let step = (4.0 * max_dev / k.abs()).sqrt();
    let n = (((x1 - x0).abs() / step).ceil() as usize).clamp(1, 100_000);
    let mut out = Vec::with_capacity(n + 1);
    out.push(p0);
    for j in 1..n {
        let x = x0 + (x1 - x0) * j as f64 / n as f64;
        let y = ((x - fl[0]).powi(2) + fl[1] * fl[1]) * k;
        out.push([a[0] + x * u[0] + y * nrm[0], a[1] + x * u[1] + y * nrm[1]]);
    }
    out.push(p1);
    out
}

/// Builds and classifies the segment Voronoi of `sites`.
pub fn build(
    sites: &Sites,
    grid_m: f64,
    max_dev: f64,
    min_clearance: f64,
) -> Result<VoronoiOut, VoronoiError> {
    let err = |e: boostvoronoi::prelude::BvError| VoronoiError(e.to_string());
    let lines = sites
        .grid
        .iter()
        .map(|s| Line::new(Point::new(s[0][0], s[0][1]), Point::new(s[1][0], s[1][1])));
    let t0 = std::time::Instant::now();
    // boostvoronoi documents remaining bugs inherited from Boost; a panic inside the sweep is
    // turned into an error naming the stage rather than taking the planner down.
    let sweep = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Builder::<i32>::default().with_segments(lines)?.build()
    }));
    let diagram = match sweep {
        Ok(r) => r.map_err(err)?,
        Err(_) => {
            return Err(VoronoiError(format!(
                "the sweep panicked on {} segments (degenerate input after snapping?)",
                sites.grid.len()
            )));
        }
    };
    let mut out = VoronoiOut {
        vertices: diagram
            .vertices()
            .iter()
            .map(|v| [v.x() * grid_m, v.y() * grid_m])
            .collect(),
        vertex_clearance: vec![f64::NAN; diagram.vertices().len()],
        build_ms: t0.elapsed().as_secs_f64() * 1e3,
        ..VoronoiOut::default()
    };
    let site_point = |s: Site| match s {
        Site::Point(i, end) => Some(sites.seg[i as usize][end as usize]),
        Site::Segment(_) => None,
    };
    for (i, e) in diagram.edges().iter().enumerate() {
        let twin = e.twin().map_err(err)?;
        if twin.usize() < i || !e.is_primary() {
            continue;
        }
        let (Some(v0), Some(v1)) = (e.vertex0(), diagram.edge_get_vertex1(e.id()).map_err(err)?)
        else {
            continue;
        };
        let te = diagram.edge(twin).map_err(err)?;
        let c0 = diagram.cell(e.cell().map_err(err)?).map_err(err)?;
        let c1 = diagram.cell(te.cell().map_err(err)?).map_err(err)?;
        let s = [
            site_of(c0.source_category(), c0.source_index().u32()),
            site_of(c1.source_category(), c1.source_index().u32()),
        ];
        let (i0, i1) = (v0.usize(), v1.usize());
        let (p0, p1) = (out.vertices[i0], out.vertices[i1]);
        for (k, p) in [(i0, p0), (i1, p1)] {
            if out.vertex_clearance[k].is_nan() {
                out.vertex_clearance[k] = s[0].dist_point(sites, p);
            }
        }
        let touching = diagram.vertex(v0).map_err(err)?.is_site_point()
            || diagram.vertex(v1).map_err(err)?.is_site_point()
            || out.vertex_clearance[i0] <= min_clearance
            || out.vertex_clearance[i1] <= min_clearance;
        let polyline = if e.is_curved() {
            let (pt, seg) = match (site_point(s[0]), site_point(s[1])) {
                (Some(f), None) => (f, s[1]),
                (None, Some(f)) => (f, s[0]),
                _ => (p0, s[0]),
            };
            match seg {
                Site::Segment(j) => {
                    let [a, b] = sites.seg[j as usize];
                    parabola(pt, a, b, p0, p1, max_dev)
                }
                Site::Point(..) => vec![p0, p1],
            }
        } else {
            vec![p0, p1]
        };
        let class = if touching {
            EdgeClass::Touching
        } else {
            let q = [0.5 * (p0[0] + p1[0]), 0.5 * (p0[1] + p1[1])];
            let q = if polyline.len() > 2 {
                polyline[polyline.len() / 2]
            } else {
                q
            };
            let judge = if matches!(s[0], Site::Segment(_)) {
                s[0]
            } else {
                s[1]
            };
            if free_side(sites, judge, q) {
                EdgeClass::Free
            } else {
                EdgeClass::Inside
            }
        };
        let (polyline, clearance) = if class == EdgeClass::Free {
            let mut c = f64::INFINITY;
            for w in polyline.windows(2) {
                c = c.min(s[0].dist_segment(sites, w[0], w[1]));
                c = c.min(s[1].dist_segment(sites, w[0], w[1]));
            }
            out.raw.push(polyline.clone());
            (polyline, c)
        } else {
            out.raw.push(polyline);
            (Vec::new(), 0.0)
        };
        out.edges.push(VEdge {
            v: [v0.u32(), v1.u32()],
            sites: s,
            class,
            polyline,
            clearance,
        });
    }
    Ok(out)
}
