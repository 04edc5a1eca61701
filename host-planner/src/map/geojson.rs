//! GeoJSON (RFC 7946) reader: Polygon and MultiPolygon features (also inside
//! GeometryCollections), holes and properties kept; other geometry types are skipped and reported.

use super::{MapWarning, RawFeature, RawPolygon};
use serde_json::{Map, Value};

/// Why GeoJSON text could not be read; the message names the feature (its id, or `#index`).
#[derive(Debug, thiserror::Error)]
pub enum GeoJsonError {
    /// The text is not JSON.
    #[error("not JSON")]
    NotJson(#[source] serde_json::Error),
    /// The top-level value has no `type`.
    #[error("not GeoJSON: the top-level object has no \"type\"")]
    NoType,
    /// A FeatureCollection without its `features`.
    #[error("FeatureCollection without a \"features\" array")]
    NoFeatures,
    /// A member of `features` is not a Feature.
    #[error("feature {index}: \"type\" is not \"Feature\"")]
    NotAFeature {
        /// Its index in `features`.
        index: usize,
    },
    /// A geometry without `type`.
    #[error("feature {id}: geometry without \"type\"")]
    GeometryWithoutType {
        /// The feature.
        id: String,
    },
    /// A geometry without `coordinates`.
    #[error("feature {id}: {kind} without \"coordinates\"")]
    NoCoordinates {
        /// The feature.
        id: String,
        /// The geometry type.
        kind: String,
    },
    /// A MultiPolygon whose coordinates are not an array.
    #[error("feature {id}: MultiPolygon coordinates not an array")]
    MultiPolygonNotArray {
        /// The feature.
        id: String,
    },
    /// A GeometryCollection without `geometries`.
    #[error("feature {id}: GeometryCollection without geometries")]
    NoGeometries {
        /// The feature.
        id: String,
    },
    /// A geometry type GeoJSON does not define.
    #[error("feature {id}: unknown geometry type \"{kind}\"")]
    UnknownGeometry {
        /// The feature.
        id: String,
        /// The type given.
        kind: String,
    },
    /// Polygon coordinates that are not an array of rings.
    #[error("feature {id}: polygon coordinates not an array of rings")]
    RingsNotArray {
        /// The feature.
        id: String,
    },
    /// A ring that is not an array.
    #[error("feature {id}: ring {ring} is not an array")]
    RingNotArray {
        /// The feature.
        id: String,
        /// The ring (0: the exterior).
        ring: usize,
    },
    /// A position that is not a finite `[lon, lat]` with |lat| ≤ 90.
    #[error("feature {id}: ring {ring} position {position} is not a [lon, lat] pair in range")]
    BadPosition {
        /// The feature.
        id: String,
        /// The ring (0: the exterior).
        ring: usize,
        /// The position in the ring.
        position: usize,
    },
}

/// Parses GeoJSON text into raw lon/lat polygons.
pub(crate) fn read(text: &str) -> Result<(Vec<RawFeature>, Vec<MapWarning>), GeoJsonError> {
    let root: Value = serde_json::from_str(text).map_err(GeoJsonError::NotJson)?;
    let kind = root
        .get("type")
        .and_then(Value::as_str)
        .ok_or(GeoJsonError::NoType)?;
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    match kind {
        "FeatureCollection" => {
            let features = root
                .get("features")
                .and_then(Value::as_array)
                .ok_or(GeoJsonError::NoFeatures)?;
            for (i, f) in features.iter().enumerate() {
                feature(f, i, &mut out, &mut warnings)?;
            }
        }
        "Feature" => feature(&root, 0, &mut out, &mut warnings)?,
        _ => {
            let mut polys = Vec::new();
            geometry(&root, "geometry", &mut polys, &mut warnings)?;
            out.push(RawFeature {
                id: "geometry".into(),
                polygons: polys,
                properties: Map::new(),
            });
        }
    }
    Ok((out, warnings))
}

fn feature_id(f: &Value, index: usize) -> String {
    let props = f.get("properties");
    let candidates = [
        f.get("id"),
        props.and_then(|p| p.get("id")),
        props.and_then(|p| p.get("osm_id")),
    ];
    for c in candidates.into_iter().flatten() {
        match c {
            Value::String(s) => return s.clone(),
            Value::Number(n) => return n.to_string(),
            _ => {}
        }
    }
    format!("#{index}")
}

fn feature(
    f: &Value,
    index: usize,
    out: &mut Vec<RawFeature>,
    warnings: &mut Vec<MapWarning>,
) -> Result<(), GeoJsonError> {
    if f.get("type").and_then(Value::as_str) != Some("Feature") {
        return Err(GeoJsonError::NotAFeature { index });
    }
    let id = feature_id(f, index);
    let properties = match f.get("properties") {
        Some(Value::Object(m)) => m.clone(),
        _ => Map::new(),
    };
    let mut polygons = Vec::new();
    match f.get("geometry") {
        None | Some(Value::Null) => warnings.push(MapWarning::new(&id, "no geometry: skipped")),
        Some(g) => geometry(g, &id, &mut polygons, warnings)?,
    }
    if !polygons.is_empty() {
        out.push(RawFeature {
            id,
            polygons,
            properties,
        });
    }
    Ok(())
}

fn geometry(
    g: &Value,
    id: &str,
    polys: &mut Vec<RawPolygon>,
    warnings: &mut Vec<MapWarning>,
) -> Result<(), GeoJsonError> {
    let kind = g
        .get("type")
        .and_then(Value::as_str)
        .ok_or_else(|| GeoJsonError::GeometryWithoutType { id: id.to_string() })?;
    let coords = || {
        g.get("coordinates")
            .ok_or_else(|| GeoJsonError::NoCoordinates {
                id: id.to_string(),
                kind: kind.to_string(),
            })
    };
    match kind {
        "Polygon" => polys.push(polygon(coords()?, id)?),
        "MultiPolygon" => {
            let parts = coords()?
                .as_array()
                .ok_or_else(|| GeoJsonError::MultiPolygonNotArray { id: id.to_string() })?;
            for p in parts {
                polys.push(polygon(p, id)?);
            }
        }
        "GeometryCollection" => {
            let parts = g
                .get("geometries")
                .and_then(Value::as_array)
                .ok_or_else(|| GeoJsonError::NoGeometries { id: id.to_string() })?;
            for p in parts {
                geometry(p, id, polys, warnings)?;
            }
        }
        "Point" | "MultiPoint" | "LineString" | "MultiLineString" => warnings.push(
            MapWarning::new(id, format!("{kind} is not an area obstacle: skipped")),
        ),
        other => {
            return Err(GeoJsonError::UnknownGeometry {
                id: id.to_string(),
                kind: other.to_string(),
            });
        }
    }
    Ok(())
}

fn polygon(v: &Value, id: &str) -> Result<RawPolygon, GeoJsonError> {
    let rings = v
        .as_array()
        .ok_or_else(|| GeoJsonError::RingsNotArray { id: id.to_string() })?;
    let mut parsed = Vec::with_capacity(rings.len());
    for (k, r) in rings.iter().enumerate() {
        let pts = r.as_array().ok_or_else(|| GeoJsonError::RingNotArray {
            id: id.to_string(),
            ring: k,
        })?;
        let mut ring = Vec::with_capacity(pts.len());
        for (j, p) in pts.iter().enumerate() {
            let xy = p.as_array().filter(|a| a.len() >= 2);
            let lon = xy.and_then(|a| a[0].as_f64());
            let lat = xy.and_then(|a| a[1].as_f64());
            match (lon, lat) {
                (Some(lon), Some(lat))
                    if lon.is_finite() && lat.is_finite() && lat.abs() <= 90.0 =>
                {
                    ring.push([lon, lat])
                }
                _ => {
                    return Err(GeoJsonError::BadPosition {
                        id: id.to_string(),
                        ring: k,
                        position: j,
                    });
                }
            }
        }
        parsed.push(ring);
    }
    let mut it = parsed.into_iter();
    let exterior = it.next().unwrap_or_default();
    Ok(RawPolygon {
        exterior,
        holes: it.collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multipolygon_with_hole_keeps_rings_and_properties() {
        let text = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","id":"m1","properties":{"h":12},"geometry":{"type":"MultiPolygon","coordinates":[
            [[[0,0],[1,0],[1,1],[0,1],[0,0]],[[0.2,0.2],[0.4,0.2],[0.4,0.4],[0.2,0.2]]],
            [[[2,0],[3,0],[3,1],[2,0]]]]}},
          {"type":"Feature","properties":{"osm_id":77},"geometry":{"type":"GeometryCollection","geometries":[
            {"type":"Point","coordinates":[5,5]},
            {"type":"Polygon","coordinates":[[[4,4],[5,4],[5,5],[4,4]]]}]}},
          {"type":"Feature","properties":null,"geometry":null}]}"#;
        let (f, w) = read(text).unwrap();
        assert_eq!(f.len(), 2);
        assert_eq!(f[0].id, "m1");
        assert_eq!(f[0].polygons.len(), 2);
        assert_eq!(f[0].polygons[0].holes.len(), 1);
        assert_eq!(f[0].properties["h"], 12);
        assert_eq!(f[1].id, "77");
        assert_eq!(w.len(), 2, "{w:?}"); // the point and the null geometry
    }

    #[test]
    fn bad_structure_is_located() {
        assert!(
            read("[1,2]")
                .unwrap_err()
                .to_string()
                .contains("not GeoJSON")
        );
        let e = read(r#"{"type":"FeatureCollection","features":[{"type":"Feature","id":3,"geometry":{"type":"Polygon","coordinates":[[[0,0],[1]]]}}]}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("feature 3") && e.contains("position 1"), "{e}");
        let e = read(r#"{"type":"Feature","geometry":{"type":"Blob","coordinates":[]}}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown geometry type"), "{e}");
    }
}
