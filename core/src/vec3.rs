//! Small `[f32; 3]` helpers (the core's vectors are plain arrays; these keep the hot path free
//! of generic linear-algebra overhead).

/// `a − b`.
#[inline]
pub fn sub(a: &[f32; 3], b: &[f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline]
pub fn add(a: &[f32; 3], b: &[f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `k · a`.
#[inline]
pub fn scale(a: &[f32; 3], k: f32) -> [f32; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// Dot product.
#[inline]
pub fn dot(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: &[f32; 3]) -> f32 {
    libm::sqrtf(dot(a, a))
}

/// Distance between two points.
#[inline]
pub fn dist(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    norm(&sub(a, b))
}

/// `x` limited to `[lo, hi]` without `f32::clamp`'s panic on `lo > hi` or NaN bounds (a NaN `x`
/// gives `lo`; if `lo > hi` the result is `hi`).
#[inline]
pub fn clampf(x: f32, lo: f32, hi: f32) -> f32 {
    x.max(lo).min(hi)
}
