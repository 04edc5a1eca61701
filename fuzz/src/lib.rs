//! What every map reader's output must satisfy, shared by the map fuzz targets: a map that loads
//! is one the roadmap stage can take as it is, so any non-finite number, open ring or vertex
//! outside the mission area is a reader bug even when nothing panics.

use geo::Area;
use sortie_planner::map::{LoadOptions, MapData, MapError};

/// The options the fuzz targets load with: the command's defaults.
pub fn options() -> LoadOptions {
    LoadOptions::default()
}

/// Panics (a fuzz failure) unless a loaded map is sane; errors are fine, they are the reader's
/// answer to bad input.
pub fn check_map(result: Result<MapData, MapError>, opts: &LoadOptions) {
    let Ok(map) = result else { return };
    assert!(
        map.frame.origin_lon().is_finite() && map.frame.origin_lat().is_finite(),
        "non-finite frame origin"
    );
    let [w, s, e, n] = map.area;
    assert!(
        map.area.iter().all(|v| v.is_finite()) && w < e && s < n,
        "bad mission area {:?}",
        map.area
    );
    // The extent limit is checked in degrees; the ENU box (plus the margin) may differ a little.
    let limit_m = 2.0 * opts.max_extent_km * 1000.0 + 2.0 * opts.margin_m;
    assert!(
        e - w <= limit_m && n - s <= limit_m,
        "mission area {:?} beyond the extent limit",
        map.area
    );
    assert!(!map.obstacles.is_empty(), "a loaded map has no obstacle");
    for o in &map.obstacles {
        let rings = std::iter::once(o.polygon.exterior()).chain(o.polygon.interiors());
        for ring in rings {
            assert!(
                ring.0.len() >= 4,
                "{}: ring of {} points",
                o.id,
                ring.0.len()
            );
            assert!(ring.is_closed(), "{}: open ring", o.id);
            for c in &ring.0 {
                assert!(
                    c.x.is_finite() && c.y.is_finite(),
                    "{}: non-finite vertex",
                    o.id
                );
                let tol = 1e-6 * (1.0 + c.x.abs().max(c.y.abs()));
                if opts.area_lonlat.is_none() {
                    assert!(
                        c.x >= w - tol && c.x <= e + tol && c.y >= s - tol && c.y <= n + tol,
                        "{}: vertex ({}, {}) outside the mission area {:?}",
                        o.id,
                        c.x,
                        c.y,
                        map.area
                    );
                }
            }
        }
        let a = o.polygon.unsigned_area();
        assert!(a.is_finite() && a > 0.0, "{}: area {a}", o.id);
    }
}
