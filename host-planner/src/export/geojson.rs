//! GeoJSON layer writer: one FeatureCollection of features in WGS84 lon/lat, each tagged with
//! `properties.layer`. Geometry comes in ENU metres and is converted through the map's frame.

use crate::map::Frame;
use geo::{MultiPolygon, Polygon};
use serde_json::{Map, Value, json};

/// Coordinates are rounded to 1e-8 degree (about 1 mm).
fn round(v: f64) -> f64 {
    (v * 1e8).round() / 1e8
}

/// Builds a FeatureCollection layer by layer.
#[derive(Debug, Clone)]
pub struct LayerWriter {
    frame: Frame,
    features: Vec<Value>,
}

impl LayerWriter {
    /// A writer converting through `frame`.
    pub fn new(frame: Frame) -> Self {
        LayerWriter {
            frame,
            features: Vec::new(),
        }
    }

    fn pos(&self, p: [f64; 2]) -> Value {
        let (lon, lat) = self.frame.to_lonlat(p);
        json!([round(lon), round(lat)])
    }

    fn ring(&self, pts: impl Iterator<Item = [f64; 2]>) -> Value {
        Value::Array(pts.map(|p| self.pos(p)).collect())
    }

    fn polygon_coords(&self, p: &Polygon<f64>) -> Value {
        Value::Array(
            std::iter::once(p.exterior())
                .chain(p.interiors())
                .map(|r| self.ring(r.coords().map(|c| [c.x, c.y])))
                .collect(),
        )
    }

    fn push(&mut self, layer: &str, geometry: Value, mut props: Map<String, Value>) {
        props.insert("layer".into(), Value::from(layer));
        self.features.push(json!({
            "type": "Feature",
            "properties": Value::Object(props),
            "geometry": geometry,
        }));
    }

    /// Adds a polygon feature.
    pub fn polygon(&mut self, layer: &str, p: &Polygon<f64>, props: Map<String, Value>) {
        let g = json!({"type": "Polygon", "coordinates": self.polygon_coords(p)});
        self.push(layer, g, props);
    }

    /// Adds a multipolygon feature.
    pub fn multipolygon(&mut self, layer: &str, mp: &MultiPolygon<f64>, props: Map<String, Value>) {
        let coords: Vec<Value> = mp.iter().map(|p| self.polygon_coords(p)).collect();
        let g = json!({"type": "MultiPolygon", "coordinates": coords});
        self.push(layer, g, props);
    }

    /// Adds a line-string feature.
    pub fn linestring(&mut self, layer: &str, pts: &[[f64; 2]], props: Map<String, Value>) {
        let g = json!({"type": "LineString", "coordinates": self.ring(pts.iter().copied())});
        self.push(layer, g, props);
    }

    /// Adds a point feature.
    pub fn point(&mut self, layer: &str, p: [f64; 2], props: Map<String, Value>) {
        let g = json!({"type": "Point", "coordinates": self.pos(p)});
        self.push(layer, g, props);
    }

    /// Number of features so far.
    pub fn len(&self) -> usize {
        self.features.len()
    }

    /// Whether no feature was added.
    pub fn is_empty(&self) -> bool {
        self.features.is_empty()
    }

    /// The FeatureCollection, with optional top-level members (e.g. an attribution).
    pub fn finish(self, extra: Map<String, Value>) -> Value {
        let mut top = Map::new();
        top.insert("type".into(), Value::from("FeatureCollection"));
        for (k, v) in extra {
            top.insert(k, v);
        }
        top.insert("features".into(), Value::Array(self.features));
        Value::Object(top)
    }
}
