//! OSM buildings → raw polygons: closed building ways, and building multipolygon relations whose
//! rings are assembled from their member ways (joined end to end, reversed where needed).

use super::osm::{OsmData, OsmWay};
use super::{MapWarning, RawFeature, RawPolygon};
use serde_json::{Map, Value};
use std::collections::BTreeMap;

fn is_building(tags: &BTreeMap<String, String>) -> bool {
    tags.get("building").is_some_and(|v| v != "no")
}

fn properties(kind: &str, id: i64, tags: &BTreeMap<String, String>) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("osm_type".into(), Value::from(kind));
    m.insert("osm_id".into(), Value::from(id));
    for (k, v) in tags {
        m.insert(k.clone(), Value::from(v.as_str()));
    }
    m
}

/// Coordinates of a way's nodes; missing nodes are dropped and counted.
fn coords(data: &OsmData, way: &OsmWay) -> (Vec<[f64; 2]>, usize) {
    let mut missing = 0;
    let pts = way
        .refs
        .iter()
        .filter_map(|r| {
            let p = data.nodes.get(r).copied();
            missing += usize::from(p.is_none());
            p
        })
        .collect();
    (pts, missing)
}

/// Joins node-id chains end to end into rings. Returns closed rings and chains left open.
fn join_rings(mut chains: Vec<Vec<i64>>) -> (Vec<Vec<i64>>, Vec<Vec<i64>>) {
    let mut closed = Vec::new();
    let mut open = Vec::new();
    chains.retain(|c| c.len() >= 2);
    chains.reverse(); // pop() takes them in member order
    while let Some(mut ring) = chains.pop() {
        loop {
            if ring.first() == ring.last() {
                closed.push(ring);
                break;
            }
            let end = *ring.last().expect("chains have >= 2 nodes");
            let next = chains
                .iter()
                .rposition(|c| c.first() == Some(&end) || c.last() == Some(&end));
            match next {
                Some(i) => {
                    let mut c = chains.remove(i);
                    if c.first() != Some(&end) {
                        c.reverse();
                    }
                    ring.extend_from_slice(&c[1..]);
                }
                None => {
                    open.push(ring);
                    break;
                }
            }
        }
    }
    (closed, open)
}

/// Building features of an OSM extract (lon/lat), with warnings for what was skipped.
pub(crate) fn buildings(data: &OsmData) -> (Vec<RawFeature>, Vec<MapWarning>) {
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for (&id, way) in &data.ways {
        if !is_building(&way.tags) {
            continue;
        }
        let name = format!("way/{id}");
        let (pts, missing) = coords(data, way);
        if missing > 0 {
            warnings.push(MapWarning::new(
                &name,
                format!(
                    "{missing} of {} nodes missing from the extract (cut by its edge): kept as the \
                     polygon of its {} known nodes, closed straight between the ends",
                    way.refs.len(),
                    pts.len()
                ),
            ));
        }
        out.push(RawFeature {
            id: name,
            polygons: vec![RawPolygon {
                exterior: pts,
                holes: Vec::new(),
            }],
            properties: properties("way", id, &way.tags),
        });
    }
    for rel in &data.relations {
        let kind = rel.tags.get("type").map(String::as_str);
        if !is_building(&rel.tags) || !matches!(kind, Some("multipolygon") | Some("building")) {
            continue;
        }
        let name = format!("relation/{}", rel.id);
        let mut outer = Vec::new();
        let mut inner = Vec::new();
        let mut missing = 0;
        for m in &rel.members {
            match data.ways.get(&m.way) {
                None => missing += 1,
                Some(w) => {
                    let refs: Vec<i64> = w
                        .refs
                        .iter()
                        .copied()
                        .filter(|r| data.nodes.contains_key(r))
                        .collect();
                    if m.role == "inner" {
                        inner.push(refs);
                    } else {
                        outer.push(refs);
                    }
                }
            }
        }
        let (outer_rings, outer_open) = join_rings(outer);
        let (inner_rings, inner_open) = join_rings(inner);
        if missing > 0 {
            let what = format!(
                "{missing} of {} member ways missing from the extract",
                rel.members.len()
            );
            if outer_rings.is_empty() || !outer_open.is_empty() || !inner_open.is_empty() {
                warnings.push(MapWarning::new(
                    &name,
                    format!("{what}: its rings cannot be assembled, refused"),
                ));
                continue;
            }
            warnings.push(MapWarning::new(
                &name,
                format!(
                    "{what}: kept the {} complete outer ring(s)",
                    outer_rings.len()
                ),
            ));
        } else if !outer_open.is_empty() || !inner_open.is_empty() {
            warnings.push(MapWarning::new(
                &name,
                "member ways do not join into closed rings: the open chains are closed straight",
            ));
        }
        let to_pts = |r: &Vec<i64>| -> Vec<[f64; 2]> { r.iter().map(|n| data.nodes[n]).collect() };
        let inners: Vec<Vec<[f64; 2]>> =
            inner_rings.iter().chain(&inner_open).map(to_pts).collect();
        let polygons: Vec<RawPolygon> = outer_rings
            .iter()
            .chain(&outer_open)
            .map(|r| RawPolygon {
                exterior: to_pts(r),
                holes: Vec::new(),
            })
            .collect();
        if polygons.is_empty() {
            warnings.push(MapWarning::new(&name, "no outer ring: refused"));
            continue;
        }
        // Holes go to the outer ring that contains their first vertex (the repair step
        // re-checks the geometry).
        let mut polygons = polygons;
        for h in inners {
            let Some(&p) = h.first() else { continue };
            let target = polygons
                .iter()
                .position(|poly| ring_contains(&poly.exterior, p));
            match target {
                Some(i) => polygons[i].holes.push(h),
                None => warnings.push(MapWarning::new(
                    &name,
                    "an inner ring lies in no outer ring: ignored (the obstacle stays solid)",
                )),
            }
        }
        out.push(RawFeature {
            id: name,
            polygons,
            properties: properties("relation", rel.id, &rel.tags),
        });
    }
    (out, warnings)
}

/// Even-odd point-in-ring test (planar, good enough to pair holes with outer rings).
pub(crate) fn ring_contains(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let n = ring.len();
    for i in 0..n {
        let a = ring[i];
        let b = ring[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<osm version="0.6">
  <node id="1" lat="50.0000" lon="10.0000"/>
  <node id="2" lat="50.0000" lon="10.0010"/>
  <node id="3" lat="50.0010" lon="10.0010"/>
  <node id="4" lat="50.0010" lon="10.0000"/>
  <node id="5" lat="50.0004" lon="10.0004"/>
  <node id="6" lat="50.0004" lon="10.0006"/>
  <node id="7" lat="50.0006" lon="10.0006"/>
  <node id="8" lat="50.0006" lon="10.0004"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/></way>
  <way id="11"><nd ref="1"/><nd ref="4"/><nd ref="3"/></way>
  <way id="12"><nd ref="5"/><nd ref="6"/><nd ref="7"/><nd ref="8"/><nd ref="5"/></way>
  <way id="13"><nd ref="5"/><nd ref="6"/><nd ref="7"/><nd ref="5"/><tag k="building" v="no"/></way>
  <way id="14"><nd ref="1"/><nd ref="99"/><nd ref="2"/><nd ref="3"/><nd ref="1"/><tag k="building" v="yes"/></way>
  <relation id="20">
    <member type="way" ref="10" role="outer"/>
    <member type="way" ref="11" role="outer"/>
    <member type="way" ref="12" role="inner"/>
    <tag k="type" v="multipolygon"/><tag k="building" v="yes"/><tag k="name" v="Court &amp; Co"/>
  </relation>
  <relation id="21">
    <member type="way" ref="77" role="outer"/>
    <tag k="type" v="multipolygon"/><tag k="building" v="yes"/>
  </relation>
</osm>"#;

    #[test]
    fn xml_multipolygon_rings_are_assembled_with_their_hole() {
        let data = crate::map::osm::read_xml(XML).unwrap();
        let (features, warnings) = buildings(&data);
        let ids: Vec<&str> = features.iter().map(|f| f.id.as_str()).collect();
        assert_eq!(
            ids,
            ["way/14", "relation/20"],
            "building=no is not a building"
        );
        let rel = &features[1];
        assert_eq!(rel.polygons.len(), 1);
        assert_eq!(
            rel.polygons[0].exterior.len(),
            5,
            "two ways joined into one closed ring"
        );
        assert_eq!(rel.polygons[0].holes.len(), 1);
        assert_eq!(rel.properties["name"], "Court & Co");
        assert!(
            warnings
                .iter()
                .any(|w| w.feature == "way/14" && w.message.contains("1 of 5 nodes missing"))
        );
        assert!(
            warnings
                .iter()
                .any(|w| w.feature == "relation/21" && w.message.contains("refused"))
        );
    }

    #[test]
    fn loaded_multipolygon_keeps_its_hole_in_enu() {
        let path = std::env::temp_dir().join(format!("sortie-assemble-{}.osm", std::process::id()));
        std::fs::write(&path, XML).unwrap();
        let m = crate::map::load(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        let rel = m.obstacles.iter().find(|o| o.id == "relation/20").unwrap();
        assert_eq!(rel.polygon.interiors().len(), 1);
        use geo::Area;
        // 0.001° square minus a 0.0002° square at 50°N: about 71.6 m × 111.2 m minus 4 %.
        let a = rel.polygon.unsigned_area();
        assert!((a - 0.96 * 71.6 * 111.2).abs() < 60.0, "{a}");
    }

    #[test]
    fn xml_errors_name_the_place() {
        assert!(
            crate::map::osm::read_xml("<html/>")
                .unwrap_err()
                .to_string()
                .contains("no <osm>")
        );
        let e = crate::map::osm::read_xml(r#"<osm><node id="1" lon="3"/></osm>"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("node lat"), "{e}");
    }

    #[test]
    fn chains_join_with_reversal_and_open_ones_are_reported() {
        let (closed, open) = join_rings(vec![vec![1, 2, 3], vec![1, 4, 3], vec![7, 8]]);
        assert_eq!(closed, vec![vec![1, 2, 3, 4, 1]]);
        assert_eq!(open, vec![vec![7, 8]]);
    }
}
