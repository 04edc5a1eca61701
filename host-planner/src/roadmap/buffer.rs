//! Buffer + union of the obstacles by `et1`, and the free space (mission area minus buffers) on
//! the integer grid of the Voronoi stage.
//!
//! Each obstacle is offset with round joins (geo's `Buffer`, i_overlay underneath) and all
//! offsets are unioned in the same pass, so coalescing buffers merge. The result is snapped to the
//! grid and subtracted from the mission rectangle by i_overlay's integer overlay, which resolves
//! any contact created by snapping: the free-space rings it returns meet only at vertices, as the
//! segment Voronoi requires.

use super::RoadmapParams;
use crate::map::Obstacle;
use geo::algorithm::buffer::{BufferStyle, LineJoin};
use geo::{Buffer, MultiPolygon};
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::Overlay;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::i_float::int::point::IntPoint;

/// Largest coordinate magnitude accepted on the grid (leaves headroom in i32 arithmetic).
pub const MAX_GRID_COORD: i64 = 1 << 29;

/// Buffers and unions all obstacles by the conservative distance for `et1`.
pub fn buffer_union(obstacles: &[Obstacle], et1: f64, params: &RoadmapParams) -> MultiPolygon<f64> {
    if obstacles.is_empty() || et1 < 0.0 {
        return MultiPolygon::new(Vec::new());
    }
    let all = MultiPolygon::new(obstacles.iter().map(|o| o.polygon.clone()).collect());
    let style = BufferStyle::new(params.buffer_distance(et1))
        .line_join(LineJoin::Round(params.join_step()));
    all.buffer_with_style(style)
}

/// Free space on the integer grid: shapes of contours (first outer, then holes), each contour
/// without the closing point, free space on the left of every directed edge.
pub type GridShapes = Vec<Vec<Vec<[i32; 2]>>>;

/// Converts metres to grid units, or `None` if out of range.
pub fn to_grid(p: [f64; 2], grid_m: f64) -> Option<[i32; 2]> {
    let x = (p[0] / grid_m).round();
    let y = (p[1] / grid_m).round();
    let lim = MAX_GRID_COORD as f64;
    (x.abs() <= lim && y.abs() <= lim).then_some([x as i32, y as i32])
}

fn signed_area2(c: &[[i32; 2]]) -> i128 {
    let n = c.len();
    (0..n)
        .map(|i| {
            let (a, b) = (c[i], c[(i + 1) % n]);
            a[0] as i128 * b[1] as i128 - b[0] as i128 * a[1] as i128
        })
        .sum()
}

/// `area` minus the buffers, on the grid. `Err` names the coordinate that does not fit.
pub fn free_space(
    buffers: &MultiPolygon<f64>,
    area: [f64; 4],
    grid_m: f64,
) -> Result<GridShapes, [f64; 2]> {
    let g = |p: [f64; 2]| to_grid(p, grid_m).ok_or(p);
    let [w, s, e, n] = area;
    let rect: Vec<IntPoint> = [[w, s], [e, s], [e, n], [w, n]]
        .into_iter()
        .map(|p| g(p).map(|q| IntPoint::new(q[0], q[1])))
        .collect::<Result<_, _>>()?;
    let mut clip: Vec<Vec<IntPoint>> = Vec::new();
    for poly in buffers {
        for ring in std::iter::once(poly.exterior()).chain(poly.interiors()) {
            let mut c: Vec<IntPoint> = Vec::with_capacity(ring.0.len());
            for p in &ring.0 {
                let q = g([p.x, p.y])?;
                let q = IntPoint::new(q[0], q[1]);
                if c.last() != Some(&q) {
                    c.push(q);
                }
            }
            if c.len() > 1 && c.first() == c.last() {
                c.pop();
            }
            if c.len() >= 3 {
                clip.push(c);
            }
        }
    }
    let shapes = Overlay::from_subj_and_clip(&vec![rect], &clip)
        .overlay(OverlayRule::Difference, FillRule::NonZero);
    let mut out: GridShapes = Vec::with_capacity(shapes.len());
    for shape in shapes {
        let mut s: Vec<Vec<[i32; 2]>> = Vec::with_capacity(shape.len());
        for (k, contour) in shape.into_iter().enumerate() {
            let mut c: Vec<[i32; 2]> = contour.iter().map(|p| [p.x, p.y]).collect();
            // Outer contours counter-clockwise, holes clockwise: free space on the left.
            let a = signed_area2(&c);
            if (k == 0 && a < 0) || (k > 0 && a > 0) {
                c.reverse();
            }
            if c.len() >= 3 {
                s.push(c);
            }
        }
        if !s.is_empty() {
            out.push(s);
        }
    }
    Ok(out)
}
