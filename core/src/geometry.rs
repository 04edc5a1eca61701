//! The core's vector types and the point–segment geometry used by the monitors.
//!
//! Positions, velocities and the tracker's state are nalgebra fixed-size vectors in `f32`
//! ([`Vec3`] in local ENU metres, [`Vec2`] for horizontal EN points). nalgebra's fixed-size
//! operations compile to the same straight-line arithmetic a hand-written `[f32; 3]` helper
//! would, without heap or `std`. In the mission blob a vector is stored as its plain array
//! (`[f32; 3]` / `[f32; 2]`, see [`wire`]), so the postcard wire format does not depend on
//! nalgebra.

/// A 3-vector in `f32`: local ENU metres (`z` up) for positions, m/s for velocities.
pub type Vec3 = nalgebra::Vector3<f32>;

/// A horizontal 2-vector in `f32` (east, north).
pub type Vec2 = nalgebra::Vector2<f32>;

/// The zero 3-vector (`const`, for `static` initialisers).
pub const ZERO3: Vec3 = Vec3::new(0.0, 0.0, 0.0);

/// The zero 2-vector (`const`).
pub const ZERO2: Vec2 = Vec2::new(0.0, 0.0);

/// `x` with its height set to zero: cross-track and layer-independent distances are measured
/// horizontally.
#[inline]
pub fn flat(x: &Vec3) -> Vec3 {
    Vec3::new(x.x, x.y, 0.0)
}

/// `x` limited to `[lo, hi]` without `f32::clamp`'s panic on `lo > hi` or NaN bounds (a NaN `x`
/// gives `lo`; if `lo > hi` the result is `hi`).
#[inline]
pub fn clampf(x: f32, lo: f32, hi: f32) -> f32 {
    x.max(lo).min(hi)
}

/// Whether every component of `v` is finite.
#[inline]
pub fn is_finite3(v: &Vec3) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// Distance from `x` to the segment `a–b` (to `a` if the segment is degenerate).
pub fn segment_distance(x: &Vec3, a: &Vec3, b: &Vec3) -> f32 {
    (x - closest_on_segment(x, a, b)).norm()
}

/// The point of segment `a–b` closest to `x`.
pub fn closest_on_segment(x: &Vec3, a: &Vec3, b: &Vec3) -> Vec3 {
    let ab = b - a;
    let len2 = ab.dot(&ab);
    if len2 <= 1e-12 {
        return *a;
    }
    let s = ((x - a).dot(&ab) / len2).clamp(0.0, 1.0);
    a + ab * s
}

/// Serde adapters that store the vector types as plain arrays, so the blob's postcard layout
/// is that of `[f32; 3]` / `[f32; 2]` (three / two little-endian `f32`, no length prefix).
pub mod wire {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::{Vec2, Vec3};

    /// `#[serde(with = "crate::geometry::wire::vec3")]` for a [`Vec3`] field.
    pub mod vec3 {
        use super::*;

        /// Serializes `v` as `[f32; 3]`.
        pub fn serialize<S: Serializer>(v: &Vec3, s: S) -> Result<S::Ok, S::Error> {
            [v.x, v.y, v.z].serialize(s)
        }

        /// Deserializes a `[f32; 3]` into a [`Vec3`].
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec3, D::Error> {
            <[f32; 3]>::deserialize(d).map(Vec3::from)
        }
    }

    /// `#[serde(with = "crate::geometry::wire::vec2")]` for a [`Vec2`] field.
    pub mod vec2 {
        use super::*;

        /// Serializes `v` as `[f32; 2]`.
        pub fn serialize<S: Serializer>(v: &Vec2, s: S) -> Result<S::Ok, S::Error> {
            [v.x, v.y].serialize(s)
        }

        /// Deserializes a `[f32; 2]` into a [`Vec2`].
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec2, D::Error> {
            <[f32; 2]>::deserialize(d).map(Vec2::from)
        }
    }
}
