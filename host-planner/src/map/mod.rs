//! Map ingest: GeoJSON, OSM XML and OSM PBF building footprints → obstacles in local ENU metres.
//!
//! Coordinates are converted from WGS84 to a local east/north frame (see [`Frame`]) once here;
//! exports convert back once. Invalid geometry is repaired where that is safe (closing an unclosed
//! ring, re-unioning a self-crossing outline) and reported as a [`MapWarning`], or the feature is
//! refused with its id (also a warning: a refused feature has no usable geometry).

mod assemble;
pub mod citygen;
mod frame;
mod geojson;
mod osm;
pub(crate) mod repair;

pub use frame::Frame;
pub use geojson::GeoJsonError;
pub use osm::OsmError;

use geo::Polygon;
use serde_json::{Map, Value};
use std::fmt;
use std::path::{Path, PathBuf};

/// The attribution the OpenStreetMap licence asks for, written on every output made from OSM
/// data (the plan's exports and the roadmap's GeoJSON).
pub const OSM_ATTRIBUTION: &str = "© OpenStreetMap contributors. Data available under the Open \
     Database License (ODbL) 1.0, https://www.openstreetmap.org/copyright";

/// Default margin added around the obstacles' bounding box to make the mission area, metres.
pub const DEFAULT_AREA_MARGIN_M: f64 = 40.0;

/// Default largest width or height of the mission area, km (`[roadmap] max_extent_km`,
/// `--max-extent-km`). A city district or a campus is a few km across; the roadmap, the
/// travel-time matrix and the tours grow with the area, so a map whose features lie hundreds
/// of km apart (a typo in one vertex, two extracts merged) is refused before any work.
pub const DEFAULT_MAX_EXTENT_KM: f64 = 20.0;

/// One obstacle polygon in ENU metres, with the properties of the feature it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Feature id (`way/123`, `relation/9`, the GeoJSON id, or `#index`); a multipolygon's parts
    /// get `id#k`.
    pub id: String,
    /// The footprint, ENU metres, exterior counter-clockwise.
    pub polygon: Polygon<f64>,
    /// The feature's properties (OSM tags for OSM input).
    pub properties: Map<String, Value>,
}

/// Something at ingest that was repaired or refused, naming the feature.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct MapWarning {
    /// Feature id.
    pub feature: String,
    /// What was done.
    pub message: String,
}

impl MapWarning {
    pub(crate) fn new(feature: &str, message: impl Into<String>) -> Self {
        MapWarning {
            feature: feature.to_string(),
            message: message.into(),
        }
    }
}

impl fmt::Display for MapWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "feature {}: {}", self.feature, self.message)
    }
}

/// A loaded map: obstacles and the mission area in one local frame.
#[derive(Debug, Clone)]
pub struct MapData {
    /// The local frame (origin = mission-area centre).
    pub frame: Frame,
    /// Obstacles, ENU metres.
    pub obstacles: Vec<Obstacle>,
    /// Mission area `[west, south, east, north]`, ENU metres.
    pub area: [f64; 4],
    /// Repairs and refusals, in input order.
    pub warnings: Vec<MapWarning>,
}

/// Why a map could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file could not be read.
    #[error("cannot read map {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The extension is not one of `.geojson`, `.json`, `.osm`, `.osm.pbf`.
    #[error("map {path}: unknown format (expected .geojson, .json, .osm or .osm.pbf)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The content does not parse as the format its extension says.
    #[error("map {path}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong and where.
        source: FormatError,
    },
    /// No usable polygon obstacle in the file (or in the given area).
    #[error("map {path}: no polygon obstacles{detail}")]
    NoPolygons {
        /// The file.
        path: PathBuf,
        /// Extra detail (how many features were refused).
        detail: String,
    },
    /// The `--area` given is not `W,S,E,N` with W < E and S < N inside WGS84 ranges.
    #[error("bad mission area {0:?}: expected W,S,E,N in degrees with W < E and S < N")]
    BadArea([f64; 4]),
    /// The extent limit is not a positive number.
    #[error("max_extent_km {0}: must be a positive number of km")]
    BadExtentLimit(f64),
    /// A vertex is not a WGS84 longitude/latitude.
    #[error(
        "map {path}: feature {feature}: invalid coordinates [{lon:?}, {lat:?}] (expected longitude \
         in [-180, 180] and latitude in [-90, 90] degrees)"
    )]
    BadCoordinate {
        /// The file.
        path: PathBuf,
        /// The feature id.
        feature: String,
        /// The longitude given.
        lon: f64,
        /// The latitude given.
        lat: f64,
    },
    /// The mission area is wider or taller than the limit.
    #[error(
        "map {path}: the mission area ({what}) spans {width_km:.1} km × {height_km:.1} km, more \
         than the limit of {limit_km} km; refused before any work (raise it with \
         --max-extent-km or [roadmap] max_extent_km if the area is meant)"
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What spans it: the `--area`, or the features farthest apart.
        what: String,
        /// East-west size, km.
        width_km: f64,
        /// North-south size, km.
        height_km: f64,
        /// The limit, km.
        limit_km: f64,
    },
}

/// What is wrong inside a map file, by format.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// A text format that is not UTF-8.
    #[error("not UTF-8 text (invalid byte at offset {0})")]
    NotUtf8(usize),
    /// GeoJSON.
    #[error(transparent)]
    GeoJson(#[from] GeoJsonError),
    /// OpenStreetMap XML or PBF.
    #[error(transparent)]
    Osm(#[from] OsmError),
}

/// Raw lon/lat polygon as read: exterior ring and holes, possibly unclosed or invalid.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawPolygon {
    pub exterior: Vec<[f64; 2]>,
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// Raw feature as read.
#[derive(Debug, Clone)]
pub(crate) struct RawFeature {
    pub id: String,
    pub polygons: Vec<RawPolygon>,
    pub properties: Map<String, Value>,
}

/// How to load a map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// Mission area `[W, S, E, N]` in degrees; `None` = the obstacles' bounding box grown by
    /// `margin_m`.
    pub area_lonlat: Option<[f64; 4]>,
    /// Margin around the obstacles' bounding box, metres.
    pub margin_m: f64,
    /// Largest width or height of the mission area, km ([`DEFAULT_MAX_EXTENT_KM`]).
    pub max_extent_km: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            area_lonlat: None,
            margin_m: DEFAULT_AREA_MARGIN_M,
            max_extent_km: DEFAULT_MAX_EXTENT_KM,
        }
    }
}

/// Loads a map with the default area (bounding box + [`DEFAULT_AREA_MARGIN_M`]).
pub fn load(path: &Path) -> Result<MapData, MapError> {
    load_with(path, &LoadOptions::default())
}

/// Loads a map, dispatching on the extension (`.geojson`/`.json`, `.osm`, `.osm.pbf`).
pub fn load_with(path: &Path, opts: &LoadOptions) -> Result<MapData, MapError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let parse_err = |e: OsmError| MapError::Parse {
        path: path.to_path_buf(),
        source: e.into(),
    };
    let read_bytes = || {
        std::fs::read(path).map_err(|source| MapError::Read {
            path: path.to_path_buf(),
            source,
        })
    };
    let (features, warnings) = if name.ends_with(".geojson") || name.ends_with(".json") {
        return parse_geojson_bytes(&read_bytes()?, path, opts);
    } else if name.ends_with(".osm.pbf") || name.ends_with(".pbf") {
        // The PBF reader opens the file itself: refuse what it cannot open with the OS reason.
        let unreadable = match std::fs::metadata(path) {
            Err(source) => Some(source),
            Ok(m) if m.is_dir() => Some(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a directory",
            )),
            Ok(_) => std::fs::File::open(path).err(),
        };
        if let Some(source) = unreadable {
            return Err(MapError::Read {
                path: path.to_path_buf(),
                source,
            });
        }
        assemble::buildings(&osm::read_pbf(path).map_err(parse_err)?)
    } else if name.ends_with(".osm") || name.ends_with(".xml") {
        return parse_osm_xml_bytes(&read_bytes()?, path, opts);
    } else {
        return Err(MapError::UnknownFormat {
            path: path.to_path_buf(),
        });
    };
    from_features(path, features, warnings, opts)
}

/// The bytes as UTF-8 text, or a parse error naming the first bad byte.
fn utf8<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str, MapError> {
    std::str::from_utf8(bytes).map_err(|e| MapError::Parse {
        path: path.to_path_buf(),
        source: FormatError::NotUtf8(e.valid_up_to()),
    })
}

/// Parses a GeoJSON map from memory (what [`load_with`] does for `.geojson`/`.json` files);
/// `path` only names the source in errors and warnings (e.g. `"<fuzz input>"`). Any byte string
/// gives a map or a [`MapError`], never a panic: this is the fuzzing entry point.
pub fn parse_geojson_bytes(
    bytes: &[u8],
    path: &Path,
    opts: &LoadOptions,
) -> Result<MapData, MapError> {
    let (features, warnings) = geojson::read(utf8(bytes, path)?).map_err(|e| MapError::Parse {
        path: path.to_path_buf(),
        source: e.into(),
    })?;
    from_features(path, features, warnings, opts)
}

/// Parses an OpenStreetMap XML map from memory (what [`load_with`] does for `.osm`/`.xml`
/// files); `path` only names the source in errors. Like [`parse_geojson_bytes`], a fuzzing
/// entry point.
pub fn parse_osm_xml_bytes(
    bytes: &[u8],
    path: &Path,
    opts: &LoadOptions,
) -> Result<MapData, MapError> {
    let osm = osm::read_xml(utf8(bytes, path)?).map_err(|e| MapError::Parse {
        path: path.to_path_buf(),
        source: e.into(),
    })?;
    let (features, warnings) = assemble::buildings(&osm);
    from_features(path, features, warnings, opts)
}

/// Parses an OpenStreetMap PBF map from memory (what [`load_with`] does for `.osm.pbf` files,
/// which it streams from disk instead); `path` only names the source in errors. Like
/// [`parse_geojson_bytes`], a fuzzing entry point.
pub fn parse_osm_pbf_bytes(
    bytes: &[u8],
    path: &Path,
    opts: &LoadOptions,
) -> Result<MapData, MapError> {
    let osm = osm::read_pbf_bytes(bytes).map_err(|e| MapError::Parse {
        path: path.to_path_buf(),
        source: e.into(),
    })?;
    let (features, warnings) = assemble::buildings(&osm);
    from_features(path, features, warnings, opts)
}

fn from_features(
    path: &Path,
    features: Vec<RawFeature>,
    mut warnings: Vec<MapWarning>,
    opts: &LoadOptions,
) -> Result<MapData, MapError> {
    let n_features = features.len();
    check_coordinates(path, &features)?;
    // Frame origin: the mission-area centre (given, or the lon/lat bounding box centre).
    let extremes = data_bbox(&features);
    let lonlat_bbox = match opts.area_lonlat {
        Some(a) => {
            let ok = a.iter().all(|v| v.is_finite())
                && a[0] < a[2]
                && a[1] < a[3]
                && a[0] >= -180.0
                && a[2] <= 180.0
                && a[1] >= -90.0
                && a[3] <= 90.0;
            if !ok {
                return Err(MapError::BadArea(a));
            }
            Some(a)
        }
        None => extremes.as_ref().map(|(b, _)| *b),
    };
    let Some(bb) = lonlat_bbox else {
        return Err(MapError::NoPolygons {
            path: path.to_path_buf(),
            detail: format!(
                " ({n_features} polygon features, {}{})",
                plural(warnings.len(), "warning"),
                listed(&warnings)
            ),
        });
    };
    check_extent(path, bb, extremes.as_ref().map(|(_, ids)| ids), opts)?;
    let frame = Frame::new(0.5 * (bb[0] + bb[2]), 0.5 * (bb[1] + bb[3]));
    let mut obstacles = Vec::new();
    let mut refused = 0;
    for f in features {
        let multi = f.polygons.len() > 1;
        for (k, p) in f.polygons.iter().enumerate() {
            let id = if multi {
                format!("{}#{k}", f.id)
            } else {
                f.id.clone()
            };
            let ext: Vec<[f64; 2]> = p
                .exterior
                .iter()
                .map(|q| frame.to_enu(q[0], q[1]))
                .collect();
            let holes: Vec<Vec<[f64; 2]>> = p
                .holes
                .iter()
                .map(|h| h.iter().map(|q| frame.to_enu(q[0], q[1])).collect())
                .collect();
            match repair::clean(&ext, &holes) {
                Err(why) => {
                    refused += 1;
                    warnings.push(MapWarning::new(&id, format!("refused: {why}")));
                }
                Ok(c) => {
                    for n in c.notes {
                        warnings.push(MapWarning::new(&id, n));
                    }
                    let parts = c.polygons.len();
                    for (j, polygon) in c.polygons.into_iter().enumerate() {
                        obstacles.push(Obstacle {
                            id: if parts > 1 {
                                format!("{id}~{j}")
                            } else {
                                id.clone()
                            },
                            polygon,
                            properties: f.properties.clone(),
                        });
                    }
                }
            }
        }
    }
    let area = match opts.area_lonlat {
        Some(a) => {
            // The ENU box that contains the lon/lat box's corners and edge midpoints.
            let pts = [
                frame.to_enu(a[0], a[1]),
                frame.to_enu(a[2], a[1]),
                frame.to_enu(a[2], a[3]),
                frame.to_enu(a[0], a[3]),
            ];
            let w = pts[0][0].max(pts[3][0]);
            let e = pts[1][0].min(pts[2][0]);
            let s = pts[0][1].max(pts[1][1]);
            let n = pts[2][1].min(pts[3][1]);
            let area = [w, s, e, n];
            let before = obstacles.len();
            obstacles.retain(|o| intersects_box(&o.polygon, area));
            if before != obstacles.len() {
                warnings.push(MapWarning::new(
                    "(area)",
                    format!(
                        "{} obstacle(s) outside the mission area dropped",
                        before - obstacles.len()
                    ),
                ));
            }
            area
        }
        None => {
            let b = enu_bbox(&obstacles);
            let m = opts.margin_m.max(0.0);
            [b[0] - m, b[1] - m, b[2] + m, b[3] + m]
        }
    };
    if obstacles.is_empty() {
        return Err(MapError::NoPolygons {
            path: path.to_path_buf(),
            detail: format!(
                " ({refused} refused, {}{})",
                plural(warnings.len(), "warning"),
                listed(&warnings)
            ),
        });
    }
    Ok(MapData {
        frame,
        obstacles,
        area,
        warnings,
    })
}

/// `n thing(s)`.
fn plural(n: usize, thing: &str) -> String {
    format!("{n} {thing}{}", if n == 1 { "" } else { "s" })
}

/// The first warnings as `: w1; w2; … and k more`, for a one-line refusal.
fn listed(warnings: &[MapWarning]) -> String {
    const SHOWN: usize = 5;
    if warnings.is_empty() {
        return String::new();
    }
    let mut s = String::from(": ");
    let shown: Vec<String> = warnings
        .iter()
        .take(SHOWN)
        .map(ToString::to_string)
        .collect();
    s.push_str(&shown.join("; "));
    if warnings.len() > SHOWN {
        s.push_str(&format!("; and {} more", warnings.len() - SHOWN));
    }
    s
}

/// Refuses the first vertex that is not a WGS84 longitude/latitude, naming its feature (every
/// reader hands its vertices here, so GeoJSON, OSM XML and PBF are checked alike).
fn check_coordinates(path: &Path, features: &[RawFeature]) -> Result<(), MapError> {
    for f in features {
        let rings = f
            .polygons
            .iter()
            .flat_map(|p| std::iter::once(&p.exterior).chain(&p.holes));
        for &[lon, lat] in rings.flatten() {
            let ok = lon.is_finite() && lat.is_finite() && lon.abs() <= 180.0 && lat.abs() <= 90.0;
            if !ok {
                return Err(MapError::BadCoordinate {
                    path: path.to_path_buf(),
                    feature: f.id.clone(),
                    lon,
                    lat,
                });
            }
        }
    }
    Ok(())
}

/// The lon/lat bounding box `[W, S, E, N]` of every vertex of the features and the ids of the
/// features that reach its west, south, east and north edges; `None` without a vertex.
///
/// Inner rings count too: a hole drawn outside its outer ring is filled by the non-zero repair
/// (see [`repair::clean`]), so a hole vertex far away (a typo) would otherwise make an obstacle
/// reaching past the extent limit that this box is checked against.
fn data_bbox(features: &[RawFeature]) -> Option<([f64; 4], [String; 4])> {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut ids: [&str; 4] = [""; 4];
    for f in features {
        let rings = f
            .polygons
            .iter()
            .flat_map(|p| std::iter::once(&p.exterior).chain(&p.holes));
        for p in rings.flatten() {
            let better = [p[0] < b[0], p[1] < b[1], p[0] > b[2], p[1] > b[3]];
            for (k, v) in [p[0], p[1], p[0], p[1]].into_iter().enumerate() {
                if better[k] {
                    b[k] = v;
                    ids[k] = &f.id;
                }
            }
        }
    }
    b[0].is_finite().then(|| (b, ids.map(str::to_string)))
}

/// Radius of the sphere the extent check measures on: WGS84's equatorial radius, m.
const EXTENT_RADIUS_M: f64 = 6_378_137.0;

/// East-west and north-south size of a lon/lat box, metres: the east-west size at the latitude
/// nearest the equator (where the box is widest), on a sphere of [`EXTENT_RADIUS_M`] (within
/// 0.7 % of the ellipsoid, on the large side).
fn box_size_m(b: [f64; 4]) -> (f64, f64) {
    let lat = if b[1] <= 0.0 && b[3] >= 0.0 {
        0.0
    } else {
        b[1].abs().min(b[3].abs())
    };
    let w = (b[2] - b[0]).to_radians() * EXTENT_RADIUS_M * lat.to_radians().cos();
    let h = (b[3] - b[1]).to_radians() * EXTENT_RADIUS_M;
    (w, h)
}

/// Refuses a mission area wider or taller than `opts.max_extent_km`, before any obstacle is
/// converted: `bb` is the `--area`, or the features' box (grown by the margin) whose edge
/// features are `ids`.
fn check_extent(
    path: &Path,
    bb: [f64; 4],
    ids: Option<&[String; 4]>,
    opts: &LoadOptions,
) -> Result<(), MapError> {
    if !(opts.max_extent_km.is_finite() && opts.max_extent_km > 0.0) {
        return Err(MapError::BadExtentLimit(opts.max_extent_km));
    }
    let (w, h) = box_size_m(bb);
    let grow = match opts.area_lonlat {
        Some(_) => 0.0,
        None => 2.0 * opts.margin_m.max(0.0),
    };
    let (w, h) = (w + grow, h + grow);
    let limit_m = opts.max_extent_km * 1e3;
    if w <= limit_m && h <= limit_m {
        return Ok(());
    }
    let what = match (opts.area_lonlat, ids) {
        (Some(a), _) => format!("--area {},{},{},{}", a[0], a[1], a[2], a[3]),
        (None, Some(ids)) if w > limit_m => {
            format!(
                "from feature {} in the west to {} in the east",
                ids[0], ids[2]
            )
        }
        (None, Some(ids)) => format!(
            "from feature {} in the south to {} in the north",
            ids[1], ids[3]
        ),
        (None, None) => "the features' bounding box".to_string(),
    };
    Err(MapError::TooLarge {
        path: path.to_path_buf(),
        what,
        width_km: w / 1e3,
        height_km: h / 1e3,
        limit_km: opts.max_extent_km,
    })
}

fn enu_bbox(obstacles: &[Obstacle]) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for o in obstacles {
        for c in o.polygon.exterior().coords() {
            b = [b[0].min(c.x), b[1].min(c.y), b[2].max(c.x), b[3].max(c.y)];
        }
    }
    b
}

fn intersects_box(p: &Polygon<f64>, a: [f64; 4]) -> bool {
    let b = enu_bbox(std::slice::from_ref(&Obstacle {
        id: String::new(),
        polygon: p.clone(),
        properties: Map::new(),
    }));
    b[0] <= a[2] && b[2] >= a[0] && b[1] <= a[3] && b[3] >= a[1]
}

impl MapData {
    /// Builds a map directly from ENU polygons (tests, synthetic maps); the area is their
    /// bounding box grown by `margin_m`. The frame origin is (0°, 0°) unless given.
    pub fn from_polygons(polygons: Vec<Polygon<f64>>, margin_m: f64, frame: Option<Frame>) -> Self {
        let obstacles: Vec<Obstacle> = polygons
            .into_iter()
            .enumerate()
            .map(|(i, polygon)| Obstacle {
                id: format!("#{i}"),
                polygon,
                properties: Map::new(),
            })
            .collect();
        let b = enu_bbox(&obstacles);
        let area = if b[0].is_finite() {
            [
                b[0] - margin_m,
                b[1] - margin_m,
                b[2] + margin_m,
                b[3] + margin_m,
            ]
        } else {
            [-margin_m, -margin_m, margin_m, margin_m]
        };
        MapData {
            frame: frame.unwrap_or_else(|| Frame::new(0.0, 0.0)),
            obstacles,
            area,
            warnings: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geojson_bytes_parse_like_the_file_and_bad_bytes_are_errors() {
        let text = r#"{"type":"FeatureCollection","features":[{"type":"Feature","id":"b1",
          "geometry":{"type":"Polygon","coordinates":[[[14.40,50.10],[14.401,50.10],
          [14.401,50.101],[14.40,50.10]]]}}]}"#;
        let src = Path::new("<memory>");
        let m = parse_geojson_bytes(text.as_bytes(), src, &LoadOptions::default()).unwrap();
        assert_eq!(m.obstacles.len(), 1);
        assert_eq!(m.obstacles[0].id, "b1");
        let file =
            std::env::temp_dir().join(format!("sortie-bytes-{}.geojson", std::process::id()));
        std::fs::write(&file, text).unwrap();
        let f = load(&file).unwrap();
        std::fs::remove_file(&file).ok();
        assert_eq!(f.obstacles[0].polygon, m.obstacles[0].polygon);
        assert_eq!(f.area, m.area);
        let e = parse_geojson_bytes(b"{\"type\":\xff}", src, &LoadOptions::default()).unwrap_err();
        let chain = crate::error_chain(&e);
        assert!(chain.contains("UTF-8"), "{chain}");
        for junk in [
            &b""[..],
            b"[",
            b"{}",
            b"\x00\x01",
            b"{\"type\":\"FeatureCollection\"}",
        ] {
            assert!(parse_geojson_bytes(junk, src, &LoadOptions::default()).is_err());
            assert!(parse_osm_xml_bytes(junk, src, &LoadOptions::default()).is_err());
            assert!(parse_osm_pbf_bytes(junk, src, &LoadOptions::default()).is_err());
        }
    }

    /// Found by the `geojson` fuzz target: a hole with one vertex 140 km west of its building
    /// was left out of the extent check, and the repair's non-zero union filled it into a
    /// 143 km obstacle. Every vertex is now checked, so the typo is refused before any work.
    #[test]
    fn a_far_hole_vertex_is_refused_by_the_extent_limit() {
        let text = r#"{"type":"FeatureCollection","features":[{"type":"Feature","id":"hole",
          "geometry":{"type":"Polygon","coordinates":[[[14.4,50.1],[14.401,50.1],[14.401,50.101],
          [14.4,50.101],[14.4,50.1]],[[14.4082,50.1002],[14.4004,50.1002],[12.4004,50.1004],
          [14.4002,50.1002]]]}}]}"#;
        let e = parse_geojson_bytes(
            text.as_bytes(),
            Path::new("<memory>"),
            &LoadOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, MapError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("feature hole"), "{e}");
        // Without the typo the map loads, within a few hundred metres (the hole's first vertex
        // still pokes out east of its building and is filled in).
        let inside = text.replace("12.4004", "14.4004");
        let m = parse_geojson_bytes(
            inside.as_bytes(),
            Path::new("<memory>"),
            &LoadOptions::default(),
        )
        .unwrap();
        assert!(m.area[2] - m.area[0] < 1000.0, "{:?}", m.area);
    }

    /// Found by the `osm_pbf` fuzz target: two bytes changed in a raw block of the Leeds
    /// campus extract give a relation member of type 13, on which osmpbf 0.3.8 panics. The
    /// reader now refuses the file with an error.
    #[test]
    fn an_unknown_relation_member_type_is_an_error_not_a_panic() {
        let seed = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../fuzz/seeds/osm_pbf/leeds-raw-block3.pbf");
        let mut bytes = std::fs::read(seed).unwrap();
        bytes[2388] = 1;
        bytes[2395] = 13;
        let e = parse_osm_pbf_bytes(&bytes, Path::new("<memory>"), &LoadOptions::default())
            .unwrap_err();
        let chain = crate::error_chain(&e);
        assert!(chain.contains("malformed"), "{chain}");
    }

    #[test]
    fn pbf_bytes_parse_like_the_streamed_file() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/maps/leeds-campus.osm.pbf");
        let bytes = std::fs::read(&path).unwrap();
        let m = parse_osm_pbf_bytes(&bytes, &path, &LoadOptions::default()).unwrap();
        let f = load(&path).unwrap();
        assert_eq!(m.obstacles, f.obstacles);
        assert_eq!(m.area, f.area);
        assert_eq!(m.warnings, f.warnings);
        // Cut inside a block: a decode error, not a panic or a partial map.
        let e = parse_osm_pbf_bytes(&bytes[..bytes.len() / 2], &path, &LoadOptions::default());
        assert!(matches!(e, Err(MapError::Parse { .. })), "{e:?}");
    }
}
