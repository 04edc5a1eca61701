//! The hold pattern.

use crate::geometry::{Vec2, Vec3, ZERO3};

/// The hold pattern around `centre` for a vehicle at `x_hat`, `dt` seconds into the hold: a
/// hover-capable vehicle holds the point; a fixed-wing, which cannot fly slower than vmin,
/// circles it at vmin on the tightest comfortable circle, radius `1.25·vmin²/amax` (80 % of
/// amax), in the direction `dir` (+1 anticlockwise, −1 clockwise) chosen at entry to match the
/// way the vehicle was turning about the centre.
///
/// The reference point is not clocked round the circle: it is the point of the circle at the
/// vehicle's own bearing from the centre, led by `ω·τv` (the phase by which a first-order
/// velocity loop lags a circle flown at `ω = vmin/r`), with the circle's tangent velocity. A
/// vehicle that falls behind or is pushed off is pulled back onto the circle where it is, so
/// the orbit cannot drift away from the centre. Within a tenth of the radius of the centre
/// the bearing means nothing, and the point is clocked from the entry angle `a0` instead.
/// The circle is centred on the centreline, so the corridor it needs is that radius plus the
/// tracking error.
/// The fixed-wing hold circle's radius, `1.25·vmin²/amax`; `None` for a hover-capable vehicle
/// (or a profile without a speed floor), which holds the point itself.
pub(super) fn hold_radius(p: &crate::mission::VehicleProfile) -> Option<f32> {
    (!p.hover && p.vmin > 0.0 && p.amax > 0.0).then(|| 1.25 * p.vmin * p.vmin / p.amax)
}

pub(super) fn hold_pattern(
    p: &crate::mission::VehicleProfile,
    centre: &Vec3,
    x_hat: &Vec3,
    (a0, dir): (f32, f32),
    dt: f32,
) -> (Vec3, Vec3) {
    let Some(r) = hold_radius(p) else {
        return (*centre, ZERO3);
    };
    let w = p.vmin / r;
    let rel: Vec2 = x_hat.xy() - centre.xy();
    let bearing = if rel.norm() > 0.1 * r && rel.x.is_finite() && rel.y.is_finite() {
        libm::atan2f(rel.y, rel.x)
    } else {
        a0 + dir * w * dt.max(0.0)
    };
    let a = bearing + dir * w * p.tau_v.max(0.0);
    let (s, c) = (libm::sinf(a), libm::cosf(a));
    (
        Vec3::new(centre.x + r * c, centre.y + r * s, centre.z),
        Vec3::new(-dir * p.vmin * s, dir * p.vmin * c, 0.0),
    )
}
