//! The local frame: WGS84 ellipsoid → east/north metres (ENU) at an origin, and back.
//!
//! Points are taken on the ellipsoid surface (height 0), converted to ECEF and rotated into the
//! ENU frame of the origin; the up component is dropped. The inverse solves for the surface point
//! whose ENU east/north match, by fixed-point iteration on the local radii (converges to below a
//! nanometre in a few steps for areas of tens of kilometres), so `to_lonlat(to_enu(p)) == p` to
//! ~1e-12 degrees.

use serde::{Deserialize, Serialize};

/// WGS84 semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared.
const E2: f64 = F * (2.0 - F);

/// A local east/north frame on the WGS84 ellipsoid, tangent at `origin`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    lon0: f64,
    lat0: f64,
    ecef0: [f64; 3],
    /// sin/cos of the origin longitude and latitude.
    trig: [f64; 4],
}

fn ecef(lon_deg: f64, lat_deg: f64) -> [f64; 3] {
    let (sl, cl) = lon_deg.to_radians().sin_cos();
    let (sp, cp) = lat_deg.to_radians().sin_cos();
    let n = A / (1.0 - E2 * sp * sp).sqrt();
    [n * cp * cl, n * cp * sl, n * (1.0 - E2) * sp]
}

impl Frame {
    /// A frame tangent at (`lon`, `lat`) in degrees.
    pub fn new(lon: f64, lat: f64) -> Self {
        let (sl, cl) = lon.to_radians().sin_cos();
        let (sp, cp) = lat.to_radians().sin_cos();
        Frame {
            lon0: lon,
            lat0: lat,
            ecef0: ecef(lon, lat),
            trig: [sl, cl, sp, cp],
        }
    }

    /// Origin longitude, degrees.
    pub fn origin_lon(&self) -> f64 {
        self.lon0
    }

    /// Origin latitude, degrees.
    pub fn origin_lat(&self) -> f64 {
        self.lat0
    }

    /// East/north metres of a surface point given in degrees.
    pub fn to_enu(&self, lon: f64, lat: f64) -> [f64; 2] {
        let p = ecef(lon, lat);
        let d = [
            p[0] - self.ecef0[0],
            p[1] - self.ecef0[1],
            p[2] - self.ecef0[2],
        ];
        let [sl, cl, sp, cp] = self.trig;
        let e = -sl * d[0] + cl * d[1];
        let n = -sp * cl * d[0] - sp * sl * d[1] + cp * d[2];
        [e, n]
    }

    /// [`Frame::to_enu`] on typed points.
    pub fn enu(&self, p: crate::coords::LonLat) -> crate::coords::Enu {
        self.to_enu(p.lon, p.lat).into()
    }

    /// [`Frame::to_lonlat`] as a `[lon, lat]` array, the form reports and exports write.
    pub fn lonlat_array(&self, enu: [f64; 2]) -> [f64; 2] {
        let (lon, lat) = self.to_lonlat(enu);
        [lon, lat]
    }

    /// [`Frame::to_lonlat`] on typed points.
    pub fn lonlat(&self, p: crate::coords::Enu) -> crate::coords::LonLat {
        let (lon, lat) = self.to_lonlat(p.into());
        crate::coords::LonLat::new(lon, lat)
    }

    /// The surface point (longitude, latitude in degrees) whose east/north are `enu`.
    pub fn to_lonlat(&self, enu: [f64; 2]) -> (f64, f64) {
        let sp = self.trig[2];
        let w = (1.0 - E2 * sp * sp).sqrt();
        let n_radius = A / w;
        let m_radius = A * (1.0 - E2) / (w * w * w);
        let k_lon = (n_radius * self.trig[3]).max(1e-6).recip().to_degrees();
        let k_lat = m_radius.recip().to_degrees();
        let mut lon = self.lon0 + enu[0] * k_lon;
        let mut lat = self.lat0 + enu[1] * k_lat;
        for _ in 0..30 {
            let got = self.to_enu(lon, lat);
            let (re, rn) = (enu[0] - got[0], enu[1] - got[1]);
            lon += re * k_lon;
            lat += rn * k_lat;
            if re.abs().max(rn.abs()) < 1e-10 {
                break;
            }
        }
        (lon, lat)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_scale() {
        let f = Frame::new(14.4, 50.1);
        assert_eq!(f.to_enu(14.4, 50.1), [0.0, 0.0]);
        // One arc-minute of latitude at 50° is about 1853 m.
        let p = f.to_enu(14.4, 50.1 + 1.0 / 60.0);
        assert!((p[1] - 1853.3).abs() < 1.0, "{p:?}");
        assert!(p[0].abs() < 1e-6);
        for (lon, lat) in [(14.43, 50.12), (14.37, 50.08), (14.4, 50.1)] {
            let (lo, la) = f.to_lonlat(f.to_enu(lon, lat));
            assert!((lo - lon).abs() < 1e-11 && (la - lat).abs() < 1e-11);
        }
    }
}
