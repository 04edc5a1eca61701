//! SVG figures of a plan, after the paper's Fig. 9–11: the allocation of targets to vehicles
//! (tours as the solver ordered them), the final timed routes over obstacles and buffers with
//! altitude layers and launch direction, and flown tracks (from a simulation) when available.
//!
//! Coordinates are local ENU metres; north is up. Self-contained (no external styles).

use std::fmt::Write;

/// Distinct vehicle colours.
pub const PALETTE: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// A ring of ENU points.
pub type Ring = Vec<[f64; 2]>;

/// One vehicle layer of a figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VehicleLayer {
    /// Label, e.g. `UAV 1 · 30 m · 412 s`.
    pub label: String,
    /// Polyline (route or flown track).
    pub line: Vec<[f64; 2]>,
    /// Target points visited by this vehicle.
    pub targets: Vec<[f64; 2]>,
}

/// What one figure shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title at the top.
    pub title: String,
    /// Obstacles (outer rings).
    pub obstacles: Vec<Ring>,
    /// Buffered obstacles (outer rings).
    pub buffers: Vec<Ring>,
    /// Faint background polylines (roadmap edges).
    pub roadmap: Vec<Vec<[f64; 2]>>,
    /// One entry per vehicle.
    pub vehicles: Vec<VehicleLayer>,
    /// The base.
    pub base: Option<[f64; 2]>,
    /// Marked points (e.g. conflicts found), with a short label.
    pub marks: Vec<([f64; 2], String)>,
    /// Footer text (attribution).
    pub footer: String,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Renders the figure at `width` pixels.
pub fn render(fig: &Figure, width: f64) -> String {
    let mut pts = fig
        .obstacles
        .iter()
        .chain(&fig.buffers)
        .flatten()
        .chain(fig.roadmap.iter().flatten())
        .chain(
            fig.vehicles
                .iter()
                .flat_map(|v| v.line.iter().chain(&v.targets)),
        )
        .copied()
        .peekable();
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    if pts.peek().is_none() {
        (x0, y0, x1, y1) = (0.0, 0.0, 1.0, 1.0);
    }
    for p in pts {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let pad = 0.03 * (x1 - x0).max(y1 - y0).max(1.0);
    let (x0, y0, x1, y1) = (x0 - pad, y0 - pad, x1 + pad, y1 + pad);
    let scale = width / (x1 - x0);
    let legend_h = 18.0 * fig.vehicles.len() as f64 + 10.0;
    let map_h = (y1 - y0) * scale;
    let height = map_h + 40.0 + legend_h + 20.0;
    let tx = |p: [f64; 2]| ((p[0] - x0) * scale, 30.0 + (y1 - p[1]) * scale);
    let path = |ring: &[[f64; 2]], close: bool| {
        let mut d = String::new();
        for (i, p) in ring.iter().enumerate() {
            let (x, y) = tx(*p);
            let _ = write!(d, "{}{x:.1},{y:.1} ", if i == 0 { 'M' } else { 'L' });
        }
        if close {
            d.push('Z');
        }
        d
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" \
         viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        s,
        "<text x=\"8\" y=\"20\" font-size=\"15\">{}</text>",
        esc(&fig.title)
    );
    for r in &fig.buffers {
        let _ = writeln!(
            s,
            "<path d=\"{}\" fill=\"#f4c7c3\" fill-opacity=\"0.6\" stroke=\"#d9534f\" stroke-width=\"0.5\"/>",
            path(r, true)
        );
    }
    for r in &fig.obstacles {
        let _ = writeln!(
            s,
            "<path d=\"{}\" fill=\"#555\" stroke=\"none\"/>",
            path(r, true)
        );
    }
    for l in &fig.roadmap {
        let _ = writeln!(
            s,
            "<path d=\"{}\" fill=\"none\" stroke=\"#bbb\" stroke-width=\"0.6\"/>",
            path(l, false)
        );
    }
    for (i, v) in fig.vehicles.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        if v.line.len() >= 2 {
            let _ = writeln!(
                s,
                "<path d=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"1.6\" stroke-linejoin=\"round\"/>",
                path(&v.line, false)
            );
        }
        for p in &v.targets {
            let (x, y) = tx(*p);
            let _ = writeln!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"2.2\" fill=\"{c}\"/>"
            );
        }
    }
    for (p, label) in &fig.marks {
        let (x, y) = tx(*p);
        let _ = writeln!(
            s,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"6\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{}</text>",
            x + 7.0,
            y - 7.0,
            esc(label)
        );
    }
    if let Some(b) = fig.base {
        let (x, y) = tx(b);
        let _ = writeln!(
            s,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"10\" height=\"10\" fill=\"black\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\">base</text>",
            x - 5.0,
            y - 5.0,
            x + 8.0,
            y + 4.0
        );
    }
    // Scale bar: a round length near a fifth of the width.
    let target = (x1 - x0) / 5.0;
    let mag = 10f64.powf(target.log10().floor());
    let bar = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|k| k * mag)
        .rfind(|l| *l <= target)
        .unwrap_or(mag);
    let by = 30.0 + map_h + 15.0;
    let _ = writeln!(
        s,
        "<path d=\"M8,{by:.1} L{:.1},{by:.1}\" stroke=\"black\" stroke-width=\"2\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\">{bar:.0} m</text>",
        8.0 + bar * scale,
        12.0 + bar * scale,
        by + 4.0
    );
    for (i, v) in fig.vehicles.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let y = by + 20.0 + 18.0 * i as f64;
        let _ = writeln!(
            s,
            "<rect x=\"8\" y=\"{:.1}\" width=\"14\" height=\"4\" fill=\"{c}\"/>\
             <text x=\"28\" y=\"{:.1}\">{}</text>",
            y - 4.0,
            y + 1.0,
            esc(&v.label)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"8\" y=\"{:.1}\" font-size=\"9\" fill=\"#666\">{}</text>",
        height - 6.0,
        esc(&fig.footer)
    );
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_is_well_formed_xml_with_every_layer() {
        let fig = Figure {
            title: "Fig. 11 <routes>".into(),
            obstacles: vec![vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]],
            buffers: vec![vec![[-5.0, -5.0], [15.0, -5.0], [15.0, 15.0]]],
            roadmap: vec![vec![[-20.0, -20.0], [40.0, -20.0]]],
            vehicles: vec![VehicleLayer {
                label: "UAV 1".into(),
                line: vec![[-20.0, -20.0], [40.0, -20.0], [40.0, 30.0]],
                targets: vec![[40.0, -20.0]],
            }],
            base: Some([-20.0, -20.0]),
            marks: vec![([0.0, 20.0], "conflict 1".into())],
            footer: "© OpenStreetMap contributors".into(),
        };
        let s = render(&fig, 600.0);
        assert!(s.contains("Fig. 11 &lt;routes&gt;"));
        let mut r = quick_xml::Reader::from_str(&s);
        let mut depth = 0i32;
        let mut paths = 0;
        loop {
            match r.read_event().unwrap() {
                quick_xml::events::Event::Start(_) => depth += 1,
                quick_xml::events::Event::End(_) => depth -= 1,
                quick_xml::events::Event::Empty(e) if e.name().0 == "path" => paths += 1,
                quick_xml::events::Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(depth, 0);
        assert!(paths >= 5);
    }
}
