//! The one place where the core's local East-North-Up frame meets MAVLink's North-East-Down.
//!
//! Both frames share the origin: the mission origin of the blob is taken to be the autopilot's
//! local (EKF) origin, which the ground station sets with `SET_GPS_GLOBAL_ORIGIN` before flight.
//! The conversion is a permutation with one sign change, so it is exact in `f32`. The core's
//! side is a [`Vec3`]; MAVLink's side is the plain `[north, east, down]` array its messages hold.

use crate::geometry::Vec3;

/// ENU `(east, north, up)` → NED `[north, east, down]`.
#[must_use]
pub fn enu_to_ned(enu: &Vec3) -> [f32; 3] {
    [enu.y, enu.x, -enu.z]
}

/// NED `[north, east, down]` → ENU `(east, north, up)`.
#[must_use]
pub fn ned_to_enu([north, east, down]: [f32; 3]) -> Vec3 {
    Vec3::new(east, north, -down)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact_and_axes_are_right() {
        let enu = Vec3::new(3.5, -7.25, 30.0);
        assert_eq!(enu_to_ned(&enu), [-7.25, 3.5, -30.0]);
        assert_eq!(ned_to_enu(enu_to_ned(&enu)), enu);
    }
}
