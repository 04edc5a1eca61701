//! Known traffic (`--traffic <FILE>`): documented flight plans of other aircraft, treated by
//! the deconfliction as vehicles whose schedule cannot change.
//!
//! Two formats are read:
//!
//! * **GeoJSON**: a FeatureCollection (or a single Feature) of `LineString` features. Each
//!   vertex is `[lon, lat, alt]` (WGS84 degrees, metres) and carries a time, given either as
//!   `properties.times` (an array of seconds, one per vertex) or as a fourth coordinate
//!   `[lon, lat, alt, t]`. Optional properties: `id` (string or number; else the feature's `id`,
//!   else `feature-<index>`) and `buffer_m` (the horizontal distance our vehicles must keep from
//!   it; else the configured default).
//! * **CSV**: a header `id,t,lon,lat,alt` (an optional sixth column `buffer_m`), one row per
//!   sample; rows of one `id` must have increasing `t`. Blank lines and lines starting with `#`
//!   are skipped.
//!
//! Times are seconds from mission start (t = 0 is the first vehicle's launch); altitudes are
//! metres above the ground at the mission origin, the same reference as the altitude layers.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use crate::deconflict::{FixedTrack, Separation, Track, TrackPoint};

/// One traffic sample in geographic coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GeoSample {
    /// Seconds from mission start.
    pub t: f64,
    /// Longitude, degrees.
    pub lon: f64,
    /// Latitude, degrees.
    pub lat: f64,
    /// Altitude above the origin's ground, metres.
    pub alt: f64,
}

/// One known aircraft and its timed flight plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Traffic {
    /// Name from the file.
    pub id: String,
    /// Horizontal buffer, metres, when the file gives one.
    pub buffer_m: Option<f64>,
    /// Samples in increasing time.
    pub samples: Vec<GeoSample>,
}

/// Traffic that cannot be used: the message names the file and the feature or line, or the
/// aircraft.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrafficError {
    /// The file cannot be read or parsed.
    #[error("traffic file {file}: {msg}")]
    File {
        /// The file (empty when parsing text that came from no file).
        file: String,
        /// What is wrong and where.
        msg: String,
    },
    /// An aircraft's track cannot be placed in the local frame.
    #[error("traffic `{id}`: {why}")]
    Track {
        /// The aircraft.
        id: String,
        /// What is wrong with its track.
        why: String,
    },
}

impl From<String> for TrafficError {
    fn from(msg: String) -> Self {
        TrafficError::File {
            file: String::new(),
            msg,
        }
    }
}

impl From<&str> for TrafficError {
    fn from(msg: &str) -> Self {
        msg.to_string().into()
    }
}

impl TrafficError {
    fn in_file(self, name: &str) -> Self {
        match self {
            TrafficError::File { msg, .. } => TrafficError::File {
                file: name.to_string(),
                msg,
            },
            other => other,
        }
    }
}

/// Reads a traffic file; the format is chosen by extension (`.csv` → CSV, else GeoJSON).
pub fn load(path: &Path) -> Result<Vec<Traffic>, TrafficError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| TrafficError::File {
        file: file.clone(),
        msg: format!("cannot read: {e}"),
    })?;
    let is_csv = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let parsed = if is_csv {
        parse_csv(&text)
    } else {
        parse_geojson(&text)
    };
    parsed.map_err(|e| e.in_file(&file))
}

/// Parses the CSV form.
pub fn parse_csv(text: &str) -> Result<Vec<Traffic>, TrafficError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Err("empty file: expected a header `id,t,lon,lat,alt`".into());
    };
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let col = |name: &str| cols.iter().position(|c| c == name);
    let (Some(ci), Some(ct), Some(clon), Some(clat), Some(calt)) =
        (col("id"), col("t"), col("lon"), col("lat"), col("alt"))
    else {
        return Err(format!(
            "line {hline}: header must name the columns id,t,lon,lat,alt (found `{header}`)"
        )
        .into());
    };
    let cbuf = col("buffer_m");
    let mut by_id: BTreeMap<String, Traffic> = BTreeMap::new();
    // Keep the order of first appearance for reports.
    let mut order: Vec<String> = Vec::new();
    for (ln, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |c: usize, name: &str| -> Result<f64, TrafficError> {
            let s = f
                .get(c)
                .ok_or_else(|| format!("line {ln}: missing column `{name}`"))?;
            let v: f64 = s
                .parse()
                .map_err(|_| format!("line {ln}: `{name}` is not a number: `{s}`"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!("line {ln}: `{name}` is not finite").into())
            }
        };
        let id = f
            .get(ci)
            .filter(|s| !s.is_empty())
            .ok_or_else(|| format!("line {ln}: missing `id`"))?
            .to_string();
        let s = GeoSample {
            t: get(ct, "t")?,
            lon: get(clon, "lon")?,
            lat: get(clat, "lat")?,
            alt: get(calt, "alt")?,
        };
        if let Some(m) = lon_lat_problem(s.lon, s.lat) {
            return Err(format!("line {ln}: {m}").into());
        }
        let buffer = match cbuf {
            Some(c) if f.get(c).is_some_and(|s| !s.is_empty()) => Some(get(c, "buffer_m")?),
            _ => None,
        };
        if buffer.is_some_and(|b| b < 0.0) {
            return Err(format!("line {ln}: `buffer_m` is negative").into());
        }
        let entry = by_id.entry(id.clone()).or_insert_with(|| {
            order.push(id.clone());
            Traffic {
                id: id.clone(),
                buffer_m: None,
                samples: Vec::new(),
            }
        });
        if let Some(last) = entry.samples.last()
            && s.t <= last.t
        {
            return Err(format!(
                "line {ln}: time {} s of `{id}` does not increase (previous {} s)",
                s.t, last.t
            )
            .into());
        }
        if buffer.is_some() {
            entry.buffer_m = buffer;
        }
        entry.samples.push(s);
    }
    let mut out = Vec::with_capacity(order.len());
    for id in order {
        if let Some(t) = by_id.remove(&id) {
            if t.samples.len() < 2 {
                return Err(format!("`{id}` has a single sample; a trajectory needs two").into());
            }
            out.push(t);
        }
    }
    if out.is_empty() {
        return Err("no traffic rows after the header".into());
    }
    Ok(out)
}

/// Parses the GeoJSON form.
pub fn parse_geojson(text: &str) -> Result<Vec<Traffic>, TrafficError> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let features: Vec<&Value> = match v.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => v
            .get("features")
            .and_then(Value::as_array)
            .ok_or("FeatureCollection without a `features` array")?
            .iter()
            .collect(),
        Some("Feature") => vec![&v],
        other => {
            return Err(format!(
                "expected a GeoJSON FeatureCollection or Feature, found type {other:?}"
            )
            .into());
        }
    };
    let mut out = Vec::new();
    for (i, f) in features.iter().enumerate() {
        let props = f.get("properties").filter(|p| p.is_object());
        let id = props
            .and_then(|p| p.get("id"))
            .or_else(|| f.get("id"))
            .and_then(|x| match x {
                Value::String(s) => Some(s.clone()),
                Value::Number(n) => Some(n.to_string()),
                _ => None,
            })
            .unwrap_or_else(|| format!("feature-{i}"));
        let here = format!("feature {i} (id `{id}`)");
        let geom = f
            .get("geometry")
            .ok_or_else(|| format!("{here}: no geometry"))?;
        if geom.get("type").and_then(Value::as_str) != Some("LineString") {
            return Err(format!(
                "{here}: geometry must be a LineString, found {:?}",
                geom.get("type").and_then(Value::as_str)
            )
            .into());
        }
        let coords = geom
            .get("coordinates")
            .and_then(Value::as_array)
            .ok_or_else(|| format!("{here}: LineString without coordinates"))?;
        if coords.len() < 2 {
            return Err(format!("{here}: a trajectory needs at least two vertices").into());
        }
        let times: Option<Vec<f64>> = match props.and_then(|p| p.get("times")) {
            None => None,
            Some(Value::Array(a)) => Some(
                a.iter()
                    .enumerate()
                    .map(|(j, t)| {
                        t.as_f64()
                            .filter(|x| x.is_finite())
                            .ok_or_else(|| format!("{here}: properties.times[{j}] is not a number"))
                    })
                    .collect::<Result<_, _>>()?,
            ),
            Some(_) => return Err(format!("{here}: properties.times must be an array").into()),
        };
        if let Some(ts) = &times
            && ts.len() != coords.len()
        {
            return Err(format!(
                "{here}: properties.times has {} entries for {} vertices",
                ts.len(),
                coords.len()
            )
            .into());
        }
        let buffer_m = match props.and_then(|p| p.get("buffer_m")) {
            None | Some(Value::Null) => None,
            Some(b) => Some(
                b.as_f64()
                    .filter(|x| x.is_finite() && *x >= 0.0)
                    .ok_or_else(|| format!("{here}: buffer_m must be a non-negative number"))?,
            ),
        };
        let mut samples = Vec::with_capacity(coords.len());
        for (j, c) in coords.iter().enumerate() {
            let nums: Vec<f64> = c
                .as_array()
                .ok_or_else(|| format!("{here}: vertex {j} is not an array"))?
                .iter()
                .map(|x| x.as_f64().filter(|x| x.is_finite()))
                .collect::<Option<_>>()
                .ok_or_else(|| format!("{here}: vertex {j} has a non-numeric coordinate"))?;
            if nums.len() < 3 {
                return Err(format!(
                    "{here}: vertex {j} needs [lon, lat, alt] (altitude in metres)"
                )
                .into());
            }
            let t = match (&times, nums.get(3)) {
                (Some(ts), _) => ts[j],
                (None, Some(&t)) => t,
                (None, None) => {
                    return Err(format!(
                        "{here}: vertex {j} has no time: give properties.times or a fourth coordinate"
                    ).into());
                }
            };
            if let Some(m) = lon_lat_problem(nums[0], nums[1]) {
                return Err(format!("{here}: vertex {j}: {m}").into());
            }
            if let Some(prev) = samples.last().map(|s: &GeoSample| s.t)
                && t <= prev
            {
                return Err(format!(
                    "{here}: vertex {j}: time {t} s does not increase (previous {prev} s)"
                )
                .into());
            }
            samples.push(GeoSample {
                t,
                lon: nums[0],
                lat: nums[1],
                alt: nums[2],
            });
        }
        out.push(Traffic {
            id,
            buffer_m,
            samples,
        });
    }
    if out.is_empty() {
        return Err("no LineString features".into());
    }
    Ok(out)
}

/// Why (lon, lat) is not a WGS84 position, if it is not.
fn lon_lat_problem(lon: f64, lat: f64) -> Option<String> {
    (!(-180.0..=180.0).contains(&lon) || !(-90.0..=90.0).contains(&lat))
        .then(|| format!("lon/lat ({lon}, {lat}) out of range"))
}

/// Converts traffic to fixed tracks in the local frame. `to_local(lon, lat)` gives ENU metres;
/// the separation from an aircraft is its buffer (or `default_buffer_m`) plus `own_error_m`
/// (our vehicle's position error) horizontally, and `vertical_m` vertically.
pub fn to_fixed_tracks<F>(
    traffic: &[Traffic],
    mut to_local: F,
    default_buffer_m: f64,
    own_error_m: f64,
    vertical_m: f64,
) -> Result<Vec<FixedTrack>, TrafficError>
where
    F: FnMut(f64, f64) -> [f64; 2],
{
    traffic
        .iter()
        .map(|tr| {
            let points = tr
                .samples
                .iter()
                .map(|s| {
                    let p = to_local(s.lon, s.lat);
                    TrackPoint {
                        t: s.t,
                        pos: [p[0], p[1], s.alt],
                    }
                })
                .collect();
            Ok(FixedTrack {
                name: format!("traffic `{}`", tr.id),
                track: Track::new(points).map_err(|e| TrafficError::Track {
                    id: tr.id.clone(),
                    why: e.to_string(),
                })?,
                separation: Separation {
                    horizontal_m: tr.buffer_m.unwrap_or(default_buffer_m) + own_error_m,
                    vertical_m,
                },
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_groups_by_id_in_order_of_appearance() {
        let t = parse_csv(
            "id,t,lon,lat,alt\n# comment\nheli,0,14.4,50.1,30\nplane,0,14.5,50.1,60\nheli,10,14.41,50.1,30\n\nplane,5,14.5,50.2,60\n",
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].id, "heli");
        assert_eq!(t[0].samples.len(), 2);
        assert_eq!(t[1].samples[1].lat, 50.2);
    }

    #[test]
    fn csv_errors_name_the_line() {
        let e = parse_csv("id,t,lon,lat,alt\nh,0,14,50,30\nh,0,14,50,30\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 3") && e.contains("does not increase"),
            "{e}"
        );
        let e = parse_csv("id,t,lon,lat,alt\nh,zero,14,50,30\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("`t`"), "{e}");
        let e = parse_csv("id,time,lon,lat\n").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
        let e = parse_csv("id,t,lon,lat,alt\nh,0,14,95,30\nh,1,14,50,30\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("out of range"), "{e}");
    }

    #[test]
    fn geojson_times_as_property_or_fourth_coordinate() {
        let g = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{"id":"a","times":[0,10],"buffer_m":20},
           "geometry":{"type":"LineString","coordinates":[[14.4,50.1,30],[14.5,50.1,30]]}},
          {"type":"Feature","id":7,"properties":{},
           "geometry":{"type":"LineString","coordinates":[[14.4,50.1,30,5],[14.5,50.1,30,15]]}}]}"#;
        let t = parse_geojson(g).unwrap();
        assert_eq!(t[0].buffer_m, Some(20.0));
        assert_eq!(t[1].id, "7");
        assert_eq!(t[1].samples[1].t, 15.0);
    }

    #[test]
    fn geojson_errors_name_the_feature() {
        let g = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{"id":"a"},
           "geometry":{"type":"LineString","coordinates":[[14.4,50.1,30],[14.5,50.1,30]]}}]}"#;
        let e = parse_geojson(g).unwrap_err().to_string();
        assert!(
            e.contains("feature 0 (id `a`)") && e.contains("no time"),
            "{e}"
        );
        let g = r#"{"type":"Feature","properties":{"times":[0,1]},
           "geometry":{"type":"Point","coordinates":[14.4,50.1]}}"#;
        assert!(
            parse_geojson(g)
                .unwrap_err()
                .to_string()
                .contains("LineString")
        );
        assert!(parse_geojson("[").unwrap_err().to_string().contains("JSON"));
    }

    #[test]
    fn fixed_tracks_carry_buffer_plus_own_error() {
        let t = parse_csv("id,t,lon,lat,alt,buffer_m\nh,0,0,0,30,50\nh,10,0.001,0,30,\n").unwrap();
        let f = to_fixed_tracks(&t, |lon, lat| [lon * 1e5, lat * 1e5], 30.0, 8.0, 10.0).unwrap();
        assert_eq!(f[0].separation.horizontal_m, 58.0);
        assert_eq!(f[0].track.points[1].pos, [100.0, 0.0, 30.0]);
    }
}
