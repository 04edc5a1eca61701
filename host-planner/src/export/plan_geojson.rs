//! `plan.geojson`: the roadmap layers of `sortie roadmap` (features with `properties.layer` in
//! `obstacle`, `buffer`, `edge`, `node`) plus one `route` feature per vehicle (a LineString of
//! `[lon, lat, alt]` with `vehicle`, `altitude_m`, `tour_time_s`, `length_m`, `energy_j`,
//! `reversed`, `launch_t_s`, `targets`), the `base` point and, when present, `traffic` and
//! `conflict` points.

use serde_json::{Value, json};

/// One vehicle's route in WGS84.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteFeature {
    /// Vehicle number (1-based).
    pub vehicle: usize,
    /// `[lon, lat, altitude above the origin's ground]`.
    pub coords: Vec<[f64; 3]>,
    /// Altitude layer, metres.
    pub altitude_m: f64,
    /// Tour time, s.
    pub tour_time_s: f64,
    /// Length, m.
    pub length_m: f64,
    /// Energy, J.
    pub energy_j: f64,
    /// Flown against the solver's direction.
    pub reversed: bool,
    /// Launch time, s.
    pub launch_t_s: f64,
    /// Number of targets visited.
    pub targets: usize,
}

/// Rounds to 1e-7 degrees (≈ 1 cm) so output is compact and stable.
fn r7(x: f64) -> f64 {
    (x * 1e7).round() / 1e7
}

/// Rounds to millimetres / milliseconds.
fn r3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// The route feature of one vehicle.
pub fn route(r: &RouteFeature) -> Value {
    let coords: Vec<Value> = r
        .coords
        .iter()
        .map(|c| json!([r7(c[0]), r7(c[1]), r3(c[2])]))
        .collect();
    json!({
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": coords},
        "properties": {
            "layer": "route",
            "vehicle": r.vehicle,
            "altitude_m": r3(r.altitude_m),
            "tour_time_s": r3(r.tour_time_s),
            "length_m": r3(r.length_m),
            "energy_j": r3(r.energy_j),
            "reversed": r.reversed,
            "launch_t_s": r3(r.launch_t_s),
            "targets": r.targets,
        }
    })
}

/// A point feature with a layer name and extra properties.
pub fn point(layer: &str, lonlat: [f64; 2], mut props: serde_json::Map<String, Value>) -> Value {
    props.insert("layer".into(), json!(layer));
    json!({
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": [r7(lonlat[0]), r7(lonlat[1])]},
        "properties": props,
    })
}

/// A polygon feature (outer ring then holes, each `[lon, lat]`, closed on output).
pub fn polygon(
    layer: &str,
    rings: &[Vec<[f64; 2]>],
    mut props: serde_json::Map<String, Value>,
) -> Value {
    props.insert("layer".into(), json!(layer));
    let rings: Vec<Value> = rings
        .iter()
        .map(|ring| {
            let mut v: Vec<Value> = ring.iter().map(|p| json!([r7(p[0]), r7(p[1])])).collect();
            if let (Some(f), Some(l)) = (ring.first(), ring.last())
                && f != l
            {
                v.push(json!([r7(f[0]), r7(f[1])]));
            }
            Value::Array(v)
        })
        .collect();
    json!({
        "type": "Feature",
        "geometry": {"type": "Polygon", "coordinates": rings},
        "properties": props,
    })
}

/// A LineString feature of `[lon, lat]` with a layer name and extra properties.
pub fn line(layer: &str, pts: &[[f64; 2]], mut props: serde_json::Map<String, Value>) -> Value {
    props.insert("layer".into(), json!(layer));
    let coords: Vec<Value> = pts.iter().map(|p| json!([r7(p[0]), r7(p[1])])).collect();
    json!({
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": coords},
        "properties": props,
    })
}

/// A FeatureCollection of `features`, with a top-level `attribution` member.
pub fn collection(features: Vec<Value>, attribution: &str) -> Value {
    json!({"type": "FeatureCollection", "attribution": attribution, "features": features})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn route_feature_has_the_documented_properties() {
        let f = route(&RouteFeature {
            vehicle: 2,
            coords: vec![[14.0, 50.0, 30.0], [14.001, 50.0, 30.0]],
            altitude_m: 30.0,
            tour_time_s: 123.4567,
            length_m: 70.0,
            energy_j: 9000.0,
            reversed: true,
            launch_t_s: 3.0,
            targets: 5,
        });
        let p = &f["properties"];
        for k in [
            "vehicle",
            "altitude_m",
            "tour_time_s",
            "length_m",
            "energy_j",
            "reversed",
        ] {
            assert!(p.get(k).is_some(), "{k}");
        }
        assert_eq!(p["layer"], "route");
        assert_eq!(p["tour_time_s"], 123.457);
        assert_eq!(f["geometry"]["coordinates"][1][2], 30.0);
        let poly = polygon(
            "obstacle",
            &[vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]],
            Default::default(),
        );
        assert_eq!(
            poly["geometry"]["coordinates"][0].as_array().unwrap().len(),
            4
        );
    }
}
