//! The plan's human-facing outputs: `plan.geojson`, `plan.kml` and the SVG figures (the paper's
//! Fig. 10 and 11 analogues).

use serde_json::{Value, json};

use crate::export::geojson::LayerWriter;
use crate::export::{kml, plan_geojson, plan_svg};
use crate::map::MapData;
use crate::plan::fleet::FleetPlan;
use crate::plan::report::{self, Report, r3};
use crate::roadmap::{NodeId, RoadmapBuild};
use crate::schedule::Schedule;

/// The exported files' contents.
#[derive(Debug, Clone)]
pub struct Exports {
    /// `plan.geojson`.
    pub geojson: String,
    /// `plan.kml`.
    pub kml: String,
    /// SVG figures `(file name, content)`.
    pub figures: Vec<(String, String)>,
    /// Original obstacles' outer rings, ENU metres.
    pub obstacles_enu: Vec<Vec<[f64; 2]>>,
}

/// Renders the exports of a finished plan.
pub fn exports(
    map: &MapData,
    build: &RoadmapBuild,
    fp: &FleetPlan,
    base: NodeId,
    rep: &Report,
) -> Exports {
    let frame = map.frame;
    let to_ll = |p: [f64; 2]| frame.lonlat_array(p);
    let obstacles_enu: Vec<Vec<[f64; 2]>> = map
        .obstacles
        .iter()
        .map(|o| o.polygon.exterior().coords().map(|c| [c.x, c.y]).collect())
        .collect();
    let buffers_enu: Vec<Vec<[f64; 2]>> = build
        .buffered
        .iter()
        .map(|p| p.exterior().coords().map(|c| [c.x, c.y]).collect())
        .collect();
    Exports {
        geojson: plan_geojson_text(map, build, &fp.schedules, rep, &to_ll, fp),
        kml: kml_text(map, build, fp, base, rep, &to_ll),
        figures: figures(build, &obstacles_enu, &buffers_enu, fp, base, rep),
        obstacles_enu,
    }
}

fn kml_text(
    map: &MapData,
    build: &RoadmapBuild,
    fp: &FleetPlan,
    base: NodeId,
    rep: &Report,
    to_ll: &dyn Fn([f64; 2]) -> [f64; 2],
) -> String {
    kml::render(&kml::KmlPlan {
        name: format!("sortie plan: {}", rep.map),
        ground_elevation_m: 0.0,
        routes: fp
            .schedules
            .iter()
            .map(|s| kml::KmlRoute {
                name: format!("vehicle {}", s.vehicle + 1),
                description: format!(
                    "layer {} m, tour {:.1} s, {:.0} m, launch at {:.1} s{}",
                    s.altitude_m,
                    s.tour_time_s,
                    s.length_m,
                    s.launch_t,
                    if s.reversed { ", reversed" } else { "" }
                ),
                coords: s
                    .waypoints
                    .iter()
                    .map(|w| {
                        let ll = to_ll([w.pos[0], w.pos[1]]);
                        [ll[0], ll[1], w.pos[2]]
                    })
                    .collect(),
            })
            .collect(),
        obstacles: map
            .obstacles
            .iter()
            .map(|o| {
                std::iter::once(o.polygon.exterior())
                    .chain(o.polygon.interiors())
                    .map(|r| r.coords().map(|c| to_ll([c.x, c.y])).collect())
                    .collect()
            })
            .collect(),
        buffers: build
            .buffered
            .iter()
            .map(|p| {
                std::iter::once(p.exterior())
                    .chain(p.interiors())
                    .map(|r| r.coords().map(|c| to_ll([c.x, c.y])).collect())
                    .collect()
            })
            .collect(),
        base: Some(to_ll(build.roadmap.nodes[base as usize].pos)),
        attribution: rep.attribution.clone(),
    })
}

fn plan_geojson_text(
    map: &MapData,
    build: &RoadmapBuild,
    schedules: &[Schedule],
    rep: &Report,
    to_ll: &dyn Fn([f64; 2]) -> [f64; 2],
    fp: &FleetPlan,
) -> String {
    let props = |pairs: Vec<(&str, Value)>| -> serde_json::Map<String, Value> {
        pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    };
    let mut w = LayerWriter::new(map.frame);
    for o in &map.obstacles {
        let mut p = o.properties.clone();
        p.insert("id".into(), json!(o.id));
        w.polygon("obstacle", &o.polygon, p);
    }
    for poly in &build.buffered {
        w.polygon(
            "buffer",
            poly,
            props(vec![("buffer_m", json!(r3(build.buffer_distance_m)))]),
        );
    }
    for (i, e) in build.roadmap.edges.iter().enumerate() {
        w.linestring(
            "edge",
            &e.polyline,
            props(vec![
                ("id", json!(i)),
                ("a", json!(e.a)),
                ("b", json!(e.b)),
                ("length_m", json!(r3(e.length))),
                ("clearance_m", json!(r3(e.clearance))),
            ]),
        );
    }
    for (i, n) in build.roadmap.nodes.iter().enumerate() {
        w.point(
            "node",
            n.pos,
            props(vec![
                ("id", json!(i)),
                ("clearance_m", json!(r3(n.clearance))),
            ]),
        );
    }
    let mut fc = w.finish(props(vec![("attribution", json!(rep.attribution))]));
    let mut extra: Vec<Value> = schedules
        .iter()
        .map(|s| {
            plan_geojson::route(&plan_geojson::RouteFeature {
                vehicle: s.vehicle + 1,
                coords: s
                    .waypoints
                    .iter()
                    .map(|wp| {
                        let ll = to_ll([wp.pos[0], wp.pos[1]]);
                        [ll[0], ll[1], wp.pos[2]]
                    })
                    .collect(),
                altitude_m: s.altitude_m,
                tour_time_s: s.tour_time_s,
                length_m: s.length_m,
                energy_j: s.energy_j,
                reversed: s.reversed,
                launch_t_s: s.launch_t,
                targets: s.visits.len(),
            })
        })
        .collect();
    extra.push(plan_geojson::point(
        "base",
        rep.base_lonlat,
        props(vec![("node", json!(rep.base_node))]),
    ));
    for r in &fp.deconfliction.resolutions {
        for c in &r.conflicts {
            let cr = report::conflict_report(c, to_ll);
            extra.push(plan_geojson::point(
                "conflict",
                cr.lonlat,
                props(vec![
                    ("vehicle", json!(cr.vehicle)),
                    ("with", json!(cr.with)),
                    ("t_start_s", json!(cr.t_start_s)),
                    ("t_end_s", json!(cr.t_end_s)),
                    ("resolved", json!(r.resolved)),
                ]),
            ));
        }
    }
    if let Some(arr) = fc.get_mut("features").and_then(Value::as_array_mut) {
        arr.extend(extra);
    }
    fc.to_string()
}

fn figures(
    build: &RoadmapBuild,
    obstacles: &[Vec<[f64; 2]>],
    buffers: &[Vec<[f64; 2]>],
    fp: &FleetPlan,
    base: NodeId,
    rep: &Report,
) -> Vec<(String, String)> {
    let r = &build.roadmap;
    let node = |n: NodeId| r.nodes[n as usize].pos;
    let base_p = node(base);
    let roadmap_lines: Vec<Vec<[f64; 2]>> = r.edges.iter().map(|e| e.polyline.clone()).collect();
    // Fig. 9/10 analogue: the allocation — targets by vehicle, tours as visiting order.
    let alloc = plan_svg::Figure {
        title: format!(
            "Allocation ({}): targets and visiting order of {} vehicles",
            rep.division, rep.vehicles
        ),
        obstacles: obstacles.to_vec(),
        buffers: buffers.to_vec(),
        roadmap: roadmap_lines.clone(),
        vehicles: fp
            .schedules
            .iter()
            .map(|s| {
                let mut line = vec![base_p];
                line.extend(s.visits.iter().map(|&n| node(n)));
                line.push(base_p);
                plan_svg::VehicleLayer {
                    label: format!("UAV {}: {} targets", s.vehicle + 1, s.visits.len()),
                    line,
                    targets: s.visits.iter().map(|&n| node(n)).collect(),
                }
            })
            .collect(),
        base: Some(base_p),
        marks: vec![],
        footer: rep.attribution.clone(),
    };
    // Fig. 11 analogue: the timed, deconflicted routes.
    let mut marks = Vec::new();
    for (i, c) in fp
        .deconfliction
        .resolutions
        .iter()
        .flat_map(|r| r.conflicts.iter())
        .enumerate()
    {
        marks.push((
            [c.encounter.at[0], c.encounter.at[1]],
            format!("c{}", i + 1),
        ));
    }
    let routes = plan_svg::Figure {
        title:
            "Collision-free routes (timed, deconflicted): circles mark conflicts found and resolved"
                .into(),
        obstacles: obstacles.to_vec(),
        buffers: buffers.to_vec(),
        roadmap: vec![],
        vehicles: fp
            .schedules
            .iter()
            .map(|s| plan_svg::VehicleLayer {
                label: format!(
                    "UAV {} · {} m · {:.0} s{}",
                    s.vehicle + 1,
                    s.altitude_m,
                    s.tour_time_s,
                    if s.reversed { " · reversed" } else { "" }
                ),
                line: s.waypoints.iter().map(|w| [w.pos[0], w.pos[1]]).collect(),
                targets: vec![],
            })
            .collect(),
        base: Some(base_p),
        marks,
        footer: rep.attribution.clone(),
    };
    vec![
        (
            "fig10-allocation.svg".into(),
            plan_svg::render(&alloc, 900.0),
        ),
        ("fig11-routes.svg".into(), plan_svg::render(&routes, 900.0)),
    ]
}
