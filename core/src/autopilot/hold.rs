//! The hold pattern.

use crate::geometry::{Vec3, ZERO3};

/// The hold pattern around `centre`, `dt` seconds into the hold: a hover-capable vehicle holds
/// the point; a fixed-wing, which cannot fly slower than vmin, circles it anticlockwise at vmin
/// on the tightest comfortable circle, radius `1.25·vmin²/amax` (80 % of amax), entered at the
/// angle `a0` where the circle's direction matches the vehicle's heading. The circle is centred
/// on the centreline, so the corridor it needs is that radius plus the tracking error.
pub(super) fn hold_pattern(
    p: &crate::mission::VehicleProfile,
    centre: &Vec3,
    a0: f32,
    dt: f32,
) -> (Vec3, Vec3) {
    if p.hover || p.vmin <= 0.0 || p.amax <= 0.0 {
        return (*centre, ZERO3);
    }
    let r = 1.25 * p.vmin * p.vmin / p.amax;
    let w = p.vmin / r;
    let a = a0 + w * dt.max(0.0);
    let (s, c) = (libm::sinf(a), libm::cosf(a));
    (
        Vec3::new(centre.x + r * c, centre.y + r * s, centre.z),
        Vec3::new(-r * w * s, r * w * c, 0.0),
    )
}
