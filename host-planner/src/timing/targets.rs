//! Surveillance targets: by default every roadmap node (the paper); otherwise user points
//! (GeoJSON points or a lon/lat list) snapped to the nearest roadmap node ([`snap`]) or onto the
//! nearest edge, split there ([`snap_to_edges`]), reachable in a straight line through free
//! space, with the snap distance reported. A point inside a
//! buffered obstacle, or with no reachable node close enough, is infeasible and listed with the
//! reason.

use geo::{Intersects, Line, Point, Polygon};
use serde::Serialize;

use crate::roadmap::{NodeId, Roadmap};

/// The paper's default: every roadmap node is a target.
pub fn all_nodes(roadmap: &Roadmap) -> Vec<NodeId> {
    (0..roadmap.nodes.len() as NodeId).collect()
}

/// A user target before snapping.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetPoint {
    /// Where it came from: the GeoJSON feature id (or `feature N`), or `line N` of a list.
    pub id: String,
    /// WGS84 longitude and latitude, degrees.
    pub lonlat: [f64; 2],
}

/// Why a target file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("targets {source_name}: {location}: {problem}")]
pub struct TargetsError {
    /// File name.
    pub source_name: String,
    /// Feature or line.
    pub location: String,
    /// What is wrong.
    pub problem: String,
}

/// A coordinate pair outside WGS84 longitude/latitude ranges.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("({lon}, {lat}) is not a WGS84 lon/lat")]
pub struct NotLonLat {
    /// The longitude given.
    pub lon: f64,
    /// The latitude given.
    pub lat: f64,
}

fn lonlat_ok(lon: f64, lat: f64) -> Result<[f64; 2], NotLonLat> {
    if !(-180.0..=180.0).contains(&lon) || !(-90.0..=90.0).contains(&lat) {
        return Err(NotLonLat { lon, lat });
    }
    Ok([lon, lat])
}

/// Reads a targets file: GeoJSON points when the extension is `.geojson`/`.json` or the text
/// starts with `{`, else a lon/lat list ([`parse_lonlat_list`]). The one reader of
/// `sortie roadmap --targets` and `sortie plan --targets`.
pub fn read(path: &std::path::Path) -> Result<Vec<TargetPoint>, TargetsError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| TargetsError {
        source_name: name.clone(),
        location: "file".into(),
        problem: format!("cannot read: {e}"),
    })?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if matches!(ext, "geojson" | "json") || text.trim_start().starts_with('{') {
        parse_geojson(&text, &name)
    } else {
        parse_lonlat_list(&text, &name)
    }
}

/// Reads GeoJSON target points: a FeatureCollection, Feature or bare geometry of `Point` /
/// `MultiPoint`. Any other geometry is an error naming the feature.
pub fn parse_geojson(text: &str, source_name: &str) -> Result<Vec<TargetPoint>, TargetsError> {
    use geojson::{GeoJson, GeometryValue};
    let err = |location: String, problem: String| TargetsError {
        source_name: source_name.to_string(),
        location,
        problem,
    };
    let gj: GeoJson = text
        .parse()
        .map_err(|e: geojson::Error| err("document".into(), e.to_string()))?;
    let features: Vec<(String, Option<geojson::Geometry>)> = match gj {
        GeoJson::FeatureCollection(fc) => fc
            .features
            .into_iter()
            .enumerate()
            .map(|(i, f)| (feature_name(i, &f.id), f.geometry))
            .collect(),
        GeoJson::Feature(f) => vec![(feature_name(0, &f.id), f.geometry)],
        GeoJson::Geometry(g) => vec![("geometry".to_string(), Some(g))],
    };
    let mut out = Vec::new();
    for (name, geometry) in features {
        let Some(g) = geometry else {
            return Err(err(name, "has no geometry".into()));
        };
        let positions = match g.value {
            GeometryValue::Point { coordinates } => vec![coordinates],
            GeometryValue::MultiPoint { coordinates } => coordinates,
            other => {
                return Err(err(
                    name,
                    format!("is a {}, expected Point or MultiPoint", other.type_name()),
                ));
            }
        };
        let multi = positions.len() > 1;
        for (k, p) in positions.iter().enumerate() {
            let c = p.as_slice();
            if c.len() < 2 {
                return Err(err(
                    name.clone(),
                    "position has fewer than 2 coordinates".into(),
                ));
            }
            let lonlat = lonlat_ok(c[0], c[1]).map_err(|e| err(name.clone(), e.to_string()))?;
            let id = if multi {
                format!("{name}[{k}]")
            } else {
                name.clone()
            };
            out.push(TargetPoint { id, lonlat });
        }
    }
    Ok(out)
}

fn feature_name(index: usize, id: &Option<geojson::feature::Id>) -> String {
    match id {
        Some(geojson::feature::Id::String(s)) => format!("feature {s}"),
        Some(geojson::feature::Id::Number(n)) => format!("feature {n}"),
        None => format!("feature {index}"),
    }
}

/// Reads a lon/lat list: one `lon,lat` or `lon lat` per line; blank lines and `#` comments are
/// skipped.
pub fn parse_lonlat_list(text: &str, source_name: &str) -> Result<Vec<TargetPoint>, TargetsError> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let location = format!("line {}", i + 1);
        let err = |problem: String| TargetsError {
            source_name: source_name.to_string(),
            location: location.clone(),
            problem,
        };
        let parts: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .collect();
        if parts.len() != 2 {
            return Err(err(format!("expected `lon,lat`, got `{line}`")));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| err(format!("`{s}` is not a number")))
        };
        let lonlat = lonlat_ok(num(parts[0])?, num(parts[1])?).map_err(|e| err(e.to_string()))?;
        out.push(TargetPoint {
            id: location,
            lonlat,
        });
    }
    Ok(out)
}

/// A target snapped to a roadmap node.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SnappedTarget {
    /// The target's id.
    pub id: String,
    /// Its position, local ENU metres.
    pub enu: [f64; 2],
    /// The roadmap node it is flown to.
    pub node: NodeId,
    /// Distance from the point to that node, m.
    pub snap_distance: f64,
}

/// A target that cannot be flown to.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InfeasibleTarget {
    /// The target's id.
    pub id: String,
    /// Its position, local ENU metres.
    pub enu: [f64; 2],
    /// Why.
    pub reason: String,
}

/// The result of snapping user targets.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TargetSet {
    /// Feasible targets, in input order.
    pub snapped: Vec<SnappedTarget>,
    /// Infeasible targets, in input order.
    pub infeasible: Vec<InfeasibleTarget>,
}

impl TargetSet {
    /// The roadmap nodes of the feasible targets, in input order, each node once.
    pub fn nodes(&self) -> Vec<NodeId> {
        let mut seen = std::collections::BTreeSet::new();
        self.snapped
            .iter()
            .filter(|t| seen.insert(t.node))
            .map(|t| t.node)
            .collect()
    }
}

/// The infeasibility of a target lying inside a buffered obstacle, if it does.
fn inside_buffer(
    t: &TargetPoint,
    enu: [f64; 2],
    p: &Point<f64>,
    buffered: &[Polygon<f64>],
) -> Option<InfeasibleTarget> {
    let k = buffered.iter().position(|poly| poly.intersects(p))?;
    Some(InfeasibleTarget {
        id: t.id.clone(),
        enu,
        reason: format!("inside buffered obstacle {k}"),
    })
}

/// Snaps targets to the roadmap. `to_enu(lon, lat)` converts to the map's local ENU frame;
/// `buffered` are the buffered obstacles (ENU). A target inside one is infeasible; otherwise it
/// goes to the nearest node whose straight connection crosses no buffered obstacle, if that node
/// is within `max_snap` metres.
pub fn snap(
    points: &[TargetPoint],
    to_enu: impl Fn(f64, f64) -> [f64; 2],
    roadmap: &Roadmap,
    buffered: &[Polygon<f64>],
    max_snap: f64,
) -> TargetSet {
    let mut set = TargetSet::default();
    for t in points {
        let enu = to_enu(t.lonlat[0], t.lonlat[1]);
        let p = Point::new(enu[0], enu[1]);
        if let Some(infeasible) = inside_buffer(t, enu, &p, buffered) {
            set.infeasible.push(infeasible);
            continue;
        }
        let mut by_distance: Vec<(f64, NodeId)> = roadmap
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| ((n.pos[0] - enu[0]).hypot(n.pos[1] - enu[1]), i as NodeId))
            .filter(|(d, _)| *d <= max_snap)
            .collect();
        by_distance.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let clear = |node: NodeId| {
            let q = roadmap.nodes[node as usize].pos;
            let line = Line::new((enu[0], enu[1]), (q[0], q[1]));
            !buffered.iter().any(|poly| poly.intersects(&line))
        };
        match by_distance.iter().find(|(_, n)| clear(*n)) {
            Some(&(snap_distance, node)) => set.snapped.push(SnappedTarget {
                id: t.id.clone(),
                enu,
                node,
                snap_distance,
            }),
            None => set.infeasible.push(InfeasibleTarget {
                id: t.id.clone(),
                enu,
                reason: if by_distance.is_empty() {
                    format!("no roadmap node within {max_snap} m")
                } else {
                    format!("every roadmap node within {max_snap} m is behind a buffered obstacle")
                },
            }),
        }
    }
    set
}

/// Snaps targets onto the nearest point of the roadmap's edges instead of its nodes: an edge is
/// split there (the new node is appended, the edge keeps its id for the part from `a` and a new
/// edge is appended for the rest; both keep the edge's clearance, which is a lower bound of the new
/// node's clearance). A point within `merge_m` of an edge end goes to that node. Returns the
/// augmented roadmap and the targets on it; the infeasibility rules are those of [`snap`].
pub fn snap_to_edges(
    points: &[TargetPoint],
    to_enu: impl Fn(f64, f64) -> [f64; 2],
    roadmap: &Roadmap,
    buffered: &[Polygon<f64>],
    max_snap: f64,
    merge_m: f64,
) -> (Roadmap, TargetSet) {
    use crate::roadmap::{Edge, Node};
    let mut nodes: Vec<Node> = roadmap.nodes.clone();
    let mut edges: Vec<Edge> = roadmap.edges.clone();
    let mut set = TargetSet::default();
    let dist = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    for t in points {
        let enu = to_enu(t.lonlat[0], t.lonlat[1]);
        let p = Point::new(enu[0], enu[1]);
        if let Some(infeasible) = inside_buffer(t, enu, &p, buffered) {
            set.infeasible.push(infeasible);
            continue;
        }
        // (distance, edge, segment, foot point), nearest first.
        let mut feet: Vec<(f64, usize, usize, [f64; 2])> = Vec::new();
        for (ei, e) in edges.iter().enumerate() {
            for (k, w) in e.polyline.windows(2).enumerate() {
                let (u, v) = (w[0], w[1]);
                let (dx, dy) = (v[0] - u[0], v[1] - u[1]);
                let l2 = dx * dx + dy * dy;
                let s = if l2 > 0.0 {
                    (((enu[0] - u[0]) * dx + (enu[1] - u[1]) * dy) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let q = [u[0] + s * dx, u[1] + s * dy];
                let d = dist(enu, q);
                if d <= max_snap {
                    feet.push((d, ei, k, q));
                }
            }
        }
        feet.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let clear = |q: [f64; 2]| {
            let line = Line::new((enu[0], enu[1]), (q[0], q[1]));
            !buffered.iter().any(|poly| poly.intersects(&line))
        };
        let Some(&(d, ei, k, q)) = feet.iter().find(|f| clear(f.3)) else {
            set.infeasible.push(InfeasibleTarget {
                id: t.id.clone(),
                enu,
                reason: if feet.is_empty() {
                    format!("no roadmap edge within {max_snap} m")
                } else {
                    format!("every roadmap edge within {max_snap} m is behind a buffered obstacle")
                },
            });
            continue;
        };
        let e = edges[ei].clone();
        let (pa, pb) = (nodes[e.a as usize].pos, nodes[e.b as usize].pos);
        let node = if dist(q, pa) <= merge_m {
            e.a
        } else if dist(q, pb) <= merge_m {
            e.b
        } else {
            let id = nodes.len() as NodeId;
            nodes.push(Node {
                pos: q,
                clearance: e.clearance,
            });
            let mut first: Vec<[f64; 2]> = e.polyline[..=k].to_vec();
            if first.last() != Some(&q) {
                first.push(q);
            }
            let mut second = vec![q];
            second.extend(e.polyline[k + 1..].iter().copied().filter(|&x| x != q));
            let length = |pl: &[[f64; 2]]| pl.windows(2).map(|w| dist(w[0], w[1])).sum::<f64>();
            let (l1, l2) = (length(&first), length(&second));
            edges[ei] = Edge {
                a: e.a,
                b: id,
                polyline: first,
                length: l1,
                clearance: e.clearance,
            };
            edges.push(Edge {
                a: id,
                b: e.b,
                polyline: second,
                length: l2,
                clearance: e.clearance,
            });
            id
        };
        set.snapped.push(SnappedTarget {
            id: t.id.clone(),
            enu,
            node,
            snap_distance: d,
        });
    }
    (Roadmap::new(nodes, edges), set)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roadmap::{Edge, Node};
    use geo::polygon;

    fn map() -> Roadmap {
        let nodes = vec![
            Node {
                pos: [0.0, 0.0],
                clearance: 10.0,
            },
            Node {
                pos: [100.0, 0.0],
                clearance: 10.0,
            },
        ];
        let edges = vec![Edge {
            a: 0,
            b: 1,
            polyline: vec![[0.0, 0.0], [100.0, 0.0]],
            length: 100.0,
            clearance: 10.0,
        }];
        Roadmap::new(nodes, edges)
    }

    /// Toy frame for the tests: 1e-3 degree = 100 m.
    fn enu(lon: f64, lat: f64) -> [f64; 2] {
        [lon * 1e5, lat * 1e5]
    }

    #[test]
    fn points_snap_to_the_nearest_clear_node_or_are_listed_infeasible() {
        let wall = polygon![(x: 20.0, y: -50.0), (x: 30.0, y: -50.0), (x: 30.0, y: 50.0), (x: 20.0, y: 50.0)];
        let pts = parse_lonlat_list(
            "# targets\n0.0001, 0.0001\n0.00025 0.0\n0.00045,0\n0.01,0.01\n",
            "t.txt",
        )
        .unwrap();
        let set = snap(&pts, enu, &map(), &[wall], 80.0);
        assert_eq!(set.snapped.len(), 2);
        assert_eq!(set.snapped[0].node, 0);
        assert!((set.snapped[0].snap_distance - 200f64.sqrt()).abs() < 1e-9);
        // (45, 0) is nearer node 0, but the wall is in the way: it goes to node 1.
        assert_eq!(set.snapped[1].node, 1);
        assert!((set.snapped[1].snap_distance - 55.0).abs() < 1e-9);
        assert_eq!(set.infeasible.len(), 2);
        assert!(
            set.infeasible[0]
                .reason
                .contains("inside buffered obstacle 0")
        );
        assert_eq!(set.infeasible[0].id, "line 3");
        assert!(set.infeasible[1].reason.contains("no roadmap node"));
        assert_eq!(set.nodes(), vec![0, 1]);
    }

    #[test]
    fn points_snap_onto_edges_by_splitting_them() {
        let pts = parse_lonlat_list("0.0005,0.0001\n0.00001,0.00002\n", "t.txt").unwrap();
        let (r, set) = snap_to_edges(&pts, enu, &map(), &[], 30.0, 1.0);
        assert_eq!(r.nodes.len(), 3);
        assert_eq!(r.edges.len(), 2);
        assert_eq!(set.snapped[0].node, 2);
        assert!((set.snapped[0].snap_distance - 10.0).abs() < 1e-9);
        assert_eq!(r.nodes[2].pos, [50.0, 0.0]);
        assert!((r.edges[0].length - 50.0).abs() < 1e-9 && (r.edges[1].length - 50.0).abs() < 1e-9);
        assert_eq!(r.adjacency[2].len(), 2);
        // Within merge distance of node 0 it stays node 0.
        assert_eq!(set.snapped[1].node, 0);
        let tt = crate::paths::all_pairs(
            &r,
            &set.nodes(),
            &crate::timing::VehicleProfile::fixed_wing(),
            &crate::timing::Wind::CALM,
            crate::paths::Objective::Time,
        )
        .unwrap();
        assert!((tt.time(0, 1).unwrap() - 5.25).abs() < 1e-4);
    }

    #[test]
    fn geojson_points_and_bad_input_are_named() {
        let text = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","id":"north","properties":{},"geometry":{"type":"Point","coordinates":[24.9,60.2]}},
            {"type":"Feature","properties":{},"geometry":{"type":"MultiPoint","coordinates":[[24.0,60.0],[24.1,60.1]]}}]}"#;
        let pts = parse_geojson(text, "t.geojson").unwrap();
        let ids: Vec<&str> = pts.iter().map(|p| p.id.as_str()).collect();
        assert_eq!(ids, ["feature north", "feature 1[0]", "feature 1[1]"]);
        let bad = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]}}]}"#;
        let e = parse_geojson(bad, "t.geojson").unwrap_err();
        assert_eq!(e.location, "feature 0");
        assert!(e.problem.contains("LineString"));
        let e = parse_lonlat_list("1,2\n500,1\n", "l.txt").unwrap_err();
        assert_eq!(e.location, "line 2");
        assert!(
            parse_lonlat_list("1,x", "l.txt")
                .unwrap_err()
                .problem
                .contains("`x`")
        );
    }
}
