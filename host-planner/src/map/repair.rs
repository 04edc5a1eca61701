//! Polygon clean-up at ingest (ENU metres): close unclosed rings, drop repeated points, refuse
//! degenerate rings, and repair self-crossing outlines by a non-zero union of the ring (which
//! covers every lobe, so the repaired obstacle is never smaller than what the map drew).
//!
//! A union keeps area only, so it would drop a spike (the outline runs out to a tip and straight
//! back, enclosing nothing), and the buffer would then leave a route free to fly through what the
//! map drew. Each spike is therefore kept as a wall [`SPIKE_WALL_M`] thick, unioned in.

use geo::{Area, Coord, LineString, Polygon};
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;

/// Area under which a kept obstacle is reported as tiny, m².
pub const TINY_AREA_M2: f64 = 0.1;
/// Area under which a polygon is refused as degenerate, m².
pub const DEGENERATE_AREA_M2: f64 = 1e-6;
/// Thickness of the wall a spike of an outline is kept as, m.
pub const SPIKE_WALL_M: f64 = 0.05;
/// An outline turning back by less than this sine of the angle between its edges (0.06°) has a
/// spike: at that angle a 40 m spike is 4 cm wide at its base.
const SPIKE_SIN: f64 = 1e-3;
/// Rings longer than this skip the quadratic self-crossing test and are always re-unioned.
const MAX_CHECKED_RING: usize = 4000;

/// Result of cleaning one polygon: the valid polygons and what was done.
#[derive(Debug)]
pub(crate) struct Cleaned {
    pub polygons: Vec<Polygon<f64>>,
    pub notes: Vec<String>,
}

/// Removes repeated and closing points; notes an unclosed ring.
fn open_ring(ring: &[[f64; 2]], label: &str, notes: &mut Vec<String>) -> Vec<[f64; 2]> {
    let mut r: Vec<[f64; 2]> = Vec::with_capacity(ring.len());
    for &p in ring {
        if r.last() != Some(&p) {
            r.push(p);
        }
    }
    if r.len() >= 2 {
        if r.first() == r.last() {
            r.pop();
        } else {
            notes.push(format!("{label} was not closed: closed it"));
        }
    }
    r
}

fn signed_area(r: &[[f64; 2]]) -> f64 {
    let n = r.len();
    (0..n)
        .map(|i| {
            let (a, b) = (r[i], r[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}

/// An edge of a ring, from its first point to its second.
type Edge = [[f64; 2]; 2];

/// The spikes of a ring (open form, no repeated points): for each vertex where the ring turns
/// back on itself (see [`SPIKE_SIN`]), the vertex's index and the two edges at it.
pub(crate) fn spikes(r: &[[f64; 2]]) -> Vec<(usize, Edge, Edge)> {
    let n = r.len();
    if n < 3 {
        return Vec::new();
    }
    (0..n)
        .filter_map(|i| {
            let (a, b, c) = (r[(i + n - 1) % n], r[i], r[(i + 1) % n]);
            let u = [b[0] - a[0], b[1] - a[1]];
            let v = [c[0] - b[0], c[1] - b[1]];
            let cross = u[0] * v[1] - u[1] * v[0];
            let dot = u[0] * v[0] + u[1] * v[1];
            let lengths = u[0].hypot(u[1]) * v[0].hypot(v[1]);
            (dot < 0.0 && cross.abs() <= SPIKE_SIN * lengths).then_some((i, [a, b], [b, c]))
        })
        .collect()
}

/// A counter-clockwise rectangle `SPIKE_WALL_M` thick along the segment `a`–`b`.
fn wall(a: [f64; 2], b: [f64; 2]) -> Vec<[f64; 2]> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    let h = 0.5 * SPIKE_WALL_M;
    let n = [-dy / l * h, dx / l * h];
    vec![
        [a[0] + n[0], a[1] + n[1]],
        [a[0] - n[0], a[1] - n[1]],
        [b[0] - n[0], b[1] - n[1]],
        [b[0] + n[0], b[1] + n[1]],
    ]
}

fn orient(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (orient(a, b, c), orient(a, b, d));
    let (d3, d4) = (orient(c, d, a), orient(c, d, b));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2], o: f64| {
        o == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Whether a ring (open form, no repeated points) touches or crosses itself.
pub(crate) fn is_simple(r: &[[f64; 2]]) -> bool {
    let n = r.len();
    for i in 0..n {
        let (a, b) = (r[i], r[(i + 1) % n]);
        for j in i + 1..n {
            // Adjacent segments share an endpoint; skip them.
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (c, d) = (r[j], r[(j + 1) % n]);
            if segments_cross(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

fn to_polygon(shape: &[Vec<[f64; 2]>]) -> Polygon<f64> {
    let ring = |r: &Vec<[f64; 2]>| {
        let mut c: Vec<Coord<f64>> = r.iter().map(|p| Coord { x: p[0], y: p[1] }).collect();
        if let Some(&f) = c.first() {
            c.push(f);
        }
        LineString::new(c)
    };
    Polygon::new(ring(&shape[0]), shape[1..].iter().map(ring).collect())
}

/// Why a polygon was refused: nothing is left to avoid.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub(crate) enum Refused {
    /// A coordinate is NaN or infinite.
    #[error("non-finite coordinate")]
    NonFinite,
    /// The outer ring has fewer than three distinct points.
    #[error("degenerate outer ring ({0} distinct point(s)): nothing to avoid")]
    DegenerateOuterRing(usize),
    /// The repaired polygon has no area.
    #[error("zero area ({0:.2e} m²): nothing to avoid")]
    ZeroArea(f64),
}

/// Cleans one polygon (exterior + holes, ENU metres). `Err` says why it was refused.
pub(crate) fn clean(exterior: &[[f64; 2]], holes: &[Vec<[f64; 2]>]) -> Result<Cleaned, Refused> {
    let mut notes = Vec::new();
    if exterior
        .iter()
        .chain(holes.iter().flatten())
        .any(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(Refused::NonFinite);
    }
    let mut ext = open_ring(exterior, "outer ring", &mut notes);
    if ext.len() < 3 {
        return Err(Refused::DegenerateOuterRing(ext.len()));
    }
    let mut hs = Vec::new();
    for (k, h) in holes.iter().enumerate() {
        let label = format!("inner ring {k}");
        let h = open_ring(h, &label, &mut notes);
        if h.len() < 3 || signed_area(&h).abs() < DEGENERATE_AREA_M2 {
            notes.push(format!(
                "{label} is degenerate: dropped (the obstacle stays solid)"
            ));
        } else {
            hs.push(h);
        }
    }
    if signed_area(&ext) < 0.0 {
        ext.reverse();
    }
    for h in &mut hs {
        if signed_area(h) > 0.0 {
            h.reverse();
        }
    }
    // A ring with area whose outline has spikes keeps them as walls; a ring that is all spike
    // (a line drawn as a polygon) is refused below as having no area.
    let mut walls: Vec<Vec<[f64; 2]>> = Vec::new();
    if signed_area(&ext).abs() >= DEGENERATE_AREA_M2 {
        for (i, e1, e2) in spikes(&ext) {
            let len = |e: Edge| (e[1][0] - e[0][0]).hypot(e[1][1] - e[0][1]);
            let length = len(e1).min(len(e2));
            notes.push(format!(
                "outer ring turns straight back at vertex {i} (a spike {length:.1} m long): kept as a {SPIKE_WALL_M} m wall"
            ));
            walls.push(wall(e1[0], e1[1]));
            walls.push(wall(e2[0], e2[1]));
        }
    }
    let simple = ext.len() <= MAX_CHECKED_RING && is_simple(&ext);
    let polygons = if simple && hs.is_empty() && walls.is_empty() {
        vec![to_polygon(std::slice::from_ref(&ext))]
    } else {
        if !simple {
            notes.push("self-crossing outline: repaired by a non-zero union of the ring".into());
        }
        // Outer ring and walls counter-clockwise, holes clockwise: non-zero fill is their union
        // minus the holes.
        let mut shape = vec![ext];
        shape.extend(walls);
        shape.extend(hs);
        let shapes = shape.simplify_shape(FillRule::NonZero);
        shapes
            .iter()
            .filter(|s| !s.is_empty())
            .map(|s| to_polygon(s))
            .collect()
    };
    let area: f64 = polygons.iter().map(|p| p.unsigned_area()).sum();
    if polygons.is_empty() || area < DEGENERATE_AREA_M2 {
        return Err(Refused::ZeroArea(area));
    }
    if area < TINY_AREA_M2 {
        notes.push(format!("tiny obstacle ({area:.4} m²): kept"));
    }
    Ok(Cleaned { polygons, notes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bowtie_is_repaired_into_both_lobes() {
        let bowtie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0], [0.0, 0.0]];
        let c = clean(&bowtie, &[]).unwrap();
        let area: f64 = c.polygons.iter().map(|p| p.unsigned_area()).sum();
        assert!((area - 2.0).abs() < 1e-6, "{area}");
        assert!(c.notes.iter().any(|n| n.contains("self-crossing")));
    }

    /// A square with a 30 m spike out of its top-left corner: the outline runs up to the tip
    /// and back down the west side past the corner, 6 µm off its way up (a generated L-shaped
    /// building had this shape, read back from lon/lat). A union alone drops the spike; it is
    /// kept as a wall, and so it is buffered like the rest of the building.
    #[test]
    fn a_spike_is_kept_as_a_wall_and_buffered() {
        use crate::roadmap::{RoadmapParams, buffer::buffer_union};
        use geo::{Contains, Point};
        let spiked = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [0.0, 10.0],
            [0.0, 40.0],
            [-6e-6, 0.0],
        ];
        let c = clean(&spiked, &[]).unwrap();
        assert!(
            c.notes
                .iter()
                .any(|n| n.contains("vertex 4") && n.contains("30.0 m long")),
            "{:?}",
            c.notes
        );
        assert_eq!(c.polygons.len(), 1);
        let p = &c.polygons[0];
        for y in [11.0, 25.0, 39.99] {
            assert!(p.contains(&Point::new(0.0, y)), "spike lost at y = {y}");
        }
        let area = p.unsigned_area();
        assert!(
            area > 100.0 && area < 100.0 + 30.0 * SPIKE_WALL_M + 1.0,
            "{area}"
        );
        let obstacles = [crate::map::Obstacle {
            id: "b".into(),
            polygon: p.clone(),
            properties: Default::default(),
        }];
        let b = buffer_union(&obstacles, 5.0, &RoadmapParams::default());
        for q in [(0.0, 44.9), (4.9, 40.0), (-4.9, 25.0), (4.9, 25.0)] {
            assert!(b.contains(&Point::new(q.0, q.1)), "{q:?} not buffered");
        }
        assert!(!b.contains(&Point::new(0.0, 46.0)));
    }

    #[test]
    fn unclosed_square_is_closed_and_a_line_is_refused() {
        let c = clean(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], &[]).unwrap();
        assert!(c.notes.iter().any(|n| n.contains("not closed")));
        assert!((c.polygons[0].unsigned_area() - 1.0).abs() < 1e-12);
        assert!(clean(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], &[]).is_err());
        assert!(clean(&[[0.0, 0.0]], &[]).is_err());
    }
}
