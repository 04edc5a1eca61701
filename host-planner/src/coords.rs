//! Two kinds of 2D point that must not be mixed up: [`LonLat`] (WGS84 degrees, as files and the
//! user give them) and [`Enu`] (east/north metres in a map's local [`Frame`](crate::map::Frame),
//! where every geometric computation happens). Both serialize as a plain `[x, y]` array.

use serde::{Deserialize, Serialize};

/// WGS84 longitude and latitude, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(into = "[f64; 2]", from = "[f64; 2]")]
pub struct LonLat {
    /// Longitude, degrees east.
    pub lon: f64,
    /// Latitude, degrees north.
    pub lat: f64,
}

impl LonLat {
    /// A point from its longitude and latitude.
    pub const fn new(lon: f64, lat: f64) -> Self {
        LonLat { lon, lat }
    }

    /// Whether both values are finite and within ±180° / ±90°.
    pub fn is_valid(self) -> bool {
        self.lon.is_finite()
            && self.lat.is_finite()
            && self.lon.abs() <= 180.0
            && self.lat.abs() <= 90.0
    }

    /// Rounded to 1e-7° (about 1 cm), as the blobs and reports store it.
    pub fn rounded_e7(self) -> Self {
        LonLat::new(
            (self.lon * 1e7).round() / 1e7,
            (self.lat * 1e7).round() / 1e7,
        )
    }
}

impl From<[f64; 2]> for LonLat {
    fn from([lon, lat]: [f64; 2]) -> Self {
        LonLat { lon, lat }
    }
}

impl From<LonLat> for [f64; 2] {
    fn from(p: LonLat) -> Self {
        [p.lon, p.lat]
    }
}

impl std::fmt::Display for LonLat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.lon, self.lat)
    }
}

/// East and north metres in a local tangent frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(into = "[f64; 2]", from = "[f64; 2]")]
pub struct Enu {
    /// East, m.
    pub e: f64,
    /// North, m.
    pub n: f64,
}

impl Enu {
    /// A point from its east and north metres.
    pub const fn new(e: f64, n: f64) -> Self {
        Enu { e, n }
    }

    /// Euclidean distance, m.
    pub fn distance(self, other: Enu) -> f64 {
        (self.e - other.e).hypot(self.n - other.n)
    }
}

impl From<[f64; 2]> for Enu {
    fn from([e, n]: [f64; 2]) -> Self {
        Enu { e, n }
    }
}

impl From<Enu> for [f64; 2] {
    fn from(p: Enu) -> Self {
        [p.e, p.n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_serialize_as_plain_pairs() {
        let ll = LonLat::new(14.4, 50.1);
        assert_eq!(serde_json::to_string(&ll).unwrap(), "[14.4,50.1]");
        let back: LonLat = serde_json::from_str("[14.4,50.1]").unwrap();
        assert_eq!(back, ll);
        assert_eq!(
            serde_json::to_string(&Enu::new(1.5, -2.0)).unwrap(),
            "[1.5,-2.0]"
        );
    }

    #[test]
    fn validity_and_distance() {
        assert!(LonLat::new(-180.0, 90.0).is_valid());
        assert!(!LonLat::new(200.0, 0.0).is_valid());
        assert!(!LonLat::new(f64::NAN, 0.0).is_valid());
        assert_eq!(Enu::new(0.0, 0.0).distance(Enu::new(3.0, 4.0)), 5.0);
    }
}
