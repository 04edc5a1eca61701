//! Small exact planar helpers: point–segment and segment–segment distances, orientation.

/// Twice the signed area of the triangle `p, q, r` (> 0 when `r` is left of `p → q`).
#[inline]
pub fn cross(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

/// Euclidean distance between two points.
#[inline]
pub fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance from point `p` to the closed segment `a–b`: the one point-to-segment distance of the
/// planner, the length of the simulator's [`sortie_sim::math::point_segment_offset`].
#[inline]
pub fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let [ex, ey] = sortie_sim::math::point_segment_offset(p, a, b);
    ex.hypot(ey)
}

/// Whether the closed segments `a–b` and `c–d` intersect (touching counts).
pub fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && point_segment(c, a, b) == 0.0)
        || (d2 == 0.0 && point_segment(d, a, b) == 0.0)
        || (d3 == 0.0 && point_segment(a, c, d) == 0.0)
        || (d4 == 0.0 && point_segment(b, c, d) == 0.0)
}

/// Distance between the closed segments `a–b` and `c–d` (0 when they intersect).
pub fn segment_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment(a, c, d)
        .min(point_segment(b, c, d))
        .min(point_segment(c, a, b))
        .min(point_segment(d, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(point_segment([0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]), 1.0);
        assert_eq!(point_segment([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]), 5.0);
        assert_eq!(point_segment([2.0, 0.0], [-1.0, 0.0], [1.0, 0.0]), 1.0);
        assert_eq!(
            segment_segment([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]),
            0.0
        );
        assert_eq!(
            segment_segment([0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [1.0, 3.0]),
            2.0
        );
    }
}
