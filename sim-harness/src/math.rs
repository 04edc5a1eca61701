//! Small `[f64; 3]` / `[f64; 2]` vector helpers: the sim keeps its truth in plain arrays so the
//! per-step path is branch-light and allocation-free.

/// A 3D vector (ENU metres, or m/s).
pub type V3 = [f64; 3];

/// `a + b`.
#[inline]
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a − b`.
#[inline]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `k · a`.
#[inline]
pub fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// `a · b`.
#[inline]
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `|a|`.
#[inline]
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// Horizontal length `|(a.x, a.y)|`.
#[inline]
pub fn norm_xy(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

/// Widens the core's `f32` vector to the sim's `f64` triple.
#[inline]
pub fn from_f32(a: sortie_core::Vec3) -> V3 {
    [f64::from(a.x), f64::from(a.y), f64::from(a.z)]
}

/// Narrows to the core's `f32` vector (positions relative to the origin keep centimetres).
#[inline]
pub fn to_f32(a: V3) -> sortie_core::Vec3 {
    sortie_core::Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// The vector from the point of segment `a`–`b` closest to `p`, to `p`, in the plane (`p − a`
/// less its projection onto the segment, clamped to the ends). Its length is the distance from
/// `p` to the segment: this is the one point-to-segment projection of the simulator and the
/// planner (the planner's `roadmap::geom::point_segment` is its length).
#[inline]
pub fn point_segment_offset(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [px - t * dx, py - t * dy]
}

/// Squared distance from point `p` to segment `a`–`b` in the plane (no square root, for the
/// per-step clearance queries).
#[inline]
pub fn dist2_point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let [ex, ey] = point_segment_offset(p, a, b);
    ex * ex + ey * ey
}

/// Whether segment `p`–`q` crosses edge `a`–`b` with the half-open rule used for ray casting:
/// the edge counts when its endpoints lie on strictly opposite sides of the line `pq` (one side
/// taken as closed) and `p`, `q` lie on opposite sides of the edge. Crossing counts are then
/// consistent for point-in-polygon parity.
#[inline]
pub fn segments_cross(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let side = |o: [f64; 2], d: [f64; 2], r: [f64; 2]| {
        (d[0] - o[0]) * (r[1] - o[1]) - (d[1] - o[1]) * (r[0] - o[0])
    };
    let sa = side(p, q, a);
    let sb = side(p, q, b);
    if (sa >= 0.0) == (sb >= 0.0) {
        return false;
    }
    let sp = side(a, b, p);
    let sq = side(a, b, q);
    (sp >= 0.0) != (sq >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_segment_distance() {
        assert!((dist2_point_segment([0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!((dist2_point_segment([3.0, 0.0], [-1.0, 0.0], [1.0, 0.0]) - 4.0).abs() < 1e-12);
        assert!((dist2_point_segment([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]) - 25.0).abs() < 1e-12);
    }

    #[test]
    fn crossing() {
        assert!(segments_cross(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, -1.0],
            [1.0, 1.0]
        ));
        assert!(!segments_cross(
            [0.0, 0.0],
            [0.5, 0.0],
            [1.0, -1.0],
            [1.0, 1.0]
        ));
        assert!(!segments_cross(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.5],
            [1.0, 1.0]
        ));
    }
}
