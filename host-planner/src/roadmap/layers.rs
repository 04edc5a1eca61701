//! The roadmap's outputs in lon/lat and as figures: the GeoJSON layers (`obstacle`, `buffer`,
//! `edge`, `node`, with `clearance_m` on edges and nodes) and SVG figures of each stage like the
//! paper's Fig. 2: (b) obstacles, (e) buffer, (f) Voronoi, (g) filtered roadmap.

use super::RoadmapBuild;
use crate::export::geojson::LayerWriter;
use crate::export::svg::{Canvas, Style};
use crate::map::MapData;
use serde_json::{Map, Value, json};

/// File names of the figures returned by [`figures`], in order.
pub const FIGURE_FILES: [&str; 4] = [
    "fig_b_obstacles.svg",
    "fig_e_buffer.svg",
    "fig_f_voronoi.svg",
    "fig_g_roadmap.svg",
];

fn props(pairs: &[(&str, Value)]) -> Map<String, Value> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

fn round3(v: f64) -> f64 {
    (v * 1e3).round() / 1e3
}

/// The roadmap as one GeoJSON FeatureCollection (lon/lat), one `layer` per stage.
pub fn geojson(map: &MapData, b: &RoadmapBuild) -> Value {
    let mut w = LayerWriter::new(map.frame);
    for o in &map.obstacles {
        let mut p = o.properties.clone();
        p.insert("id".into(), Value::from(o.id.as_str()));
        w.polygon("obstacle", &o.polygon, p);
    }
    for poly in &b.buffered {
        w.polygon(
            "buffer",
            poly,
            props(&[("buffer_m", json!(round3(b.buffer_distance_m)))]),
        );
    }
    for (i, e) in b.roadmap.edges.iter().enumerate() {
        w.linestring(
            "edge",
            &e.polyline,
            props(&[
                ("id", json!(i)),
                ("a", json!(e.a)),
                ("b", json!(e.b)),
                ("length_m", json!(round3(e.length))),
                ("clearance_m", json!(round3(e.clearance))),
            ]),
        );
    }
    for (i, n) in b.roadmap.nodes.iter().enumerate() {
        w.point(
            "node",
            n.pos,
            props(&[
                ("id", json!(i)),
                ("degree", json!(b.roadmap.adjacency[i].len())),
                ("clearance_m", json!(round3(n.clearance))),
            ]),
        );
    }
    w.finish(props(&[(
        "attribution",
        json!(format!(
            "Derived from the input map; OSM-derived data {}",
            crate::map::OSM_ATTRIBUTION
        )),
    )]))
}

/// SVG figures (b) obstacles, (e) buffer, (f) Voronoi, (g) filtered roadmap.
pub fn figures(map: &MapData, b: &RoadmapBuild) -> Vec<String> {
    let area = map.area;
    let canvas = || Canvas::new(area, 1200.0);
    let obstacle = Style::fill("#444444");
    let buffer = Style::fill("#f4a259").with_opacity(0.55);
    let frame = Style::stroke("#000000", 1.0);
    let base = |c: &mut Canvas, with_buffer: bool| {
        c.rect(area, frame);
        if with_buffer {
            c.multipolygon(&b.buffered, buffer);
        }
        for o in &map.obstacles {
            c.polygon(&o.polygon, obstacle);
        }
    };
    let mut fb = canvas();
    base(&mut fb, false);
    fb.text_px(
        10.0,
        24.0,
        18.0,
        &format!("(b) obstacles: {}", map.obstacles.len()),
    );
    let mut fe = canvas();
    base(&mut fe, true);
    fe.text_px(
        10.0,
        24.0,
        18.0,
        &format!("(e) buffered by {:.2} m", b.buffer_distance_m),
    );
    let mut ff = canvas();
    base(&mut ff, true);
    for pl in &b.raw_voronoi {
        ff.polyline(pl, Style::stroke("#1f77b4", 0.6));
    }
    ff.text_px(
        10.0,
        24.0,
        18.0,
        &format!("(f) segment Voronoi: {} edges", b.stats.voronoi_edges),
    );
    let mut fg = canvas();
    base(&mut fg, true);
    for e in &b.roadmap.edges {
        fg.polyline(&e.polyline, Style::stroke("#d62728", 1.6));
    }
    for n in &b.roadmap.nodes {
        fg.circle(n.pos, 2.2, Style::fill("#2ca02c"));
    }
    fg.text_px(
        10.0,
        24.0,
        18.0,
        &format!(
            "(g) roadmap: {} nodes, {} edges",
            b.stats.nodes, b.stats.edges
        ),
    );
    vec![fb.finish(), fe.finish(), ff.finish(), fg.finish()]
}
