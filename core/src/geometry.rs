//! Point–segment geometry used by the monitors.

use crate::vec3;

/// Distance from `x` to the segment `a–b` (to `a` if the segment is degenerate).
pub fn segment_distance(x: &[f32; 3], a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let ab = vec3::sub(b, a);
    let ax = vec3::sub(x, a);
    let len2 = vec3::dot(&ab, &ab);
    if len2 <= 1e-12 {
        return vec3::norm(&ax);
    }
    let s = (vec3::dot(&ax, &ab) / len2).clamp(0.0, 1.0);
    vec3::dist(x, &vec3::add(a, &vec3::scale(&ab, s)))
}

/// The point of segment `a–b` closest to `x`.
pub fn closest_on_segment(x: &[f32; 3], a: &[f32; 3], b: &[f32; 3]) -> [f32; 3] {
    let ab = vec3::sub(b, a);
    let len2 = vec3::dot(&ab, &ab);
    if len2 <= 1e-12 {
        return *a;
    }
    let s = (vec3::dot(&vec3::sub(x, a), &ab) / len2).clamp(0.0, 1.0);
    vec3::add(a, &vec3::scale(&ab, s))
}
