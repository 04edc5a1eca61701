//! KML for Google Earth, as the paper draws its trajectories: one styled path per vehicle with
//! absolute altitude (ground elevation at the origin + the vehicle's altitude layer), the
//! original obstacles and the buffered obstacles as polygons, and the base as a placemark.
//!
//! Input is already in WGS84 (lon, lat); the plan stage converts from the local frame.

use std::fmt::Write;

/// A ring of `[lon, lat]` vertices (closed or not; it is closed on output).
pub type Ring = Vec<[f64; 2]>;

/// One polygon: outer ring then holes.
pub type Polygon = Vec<Ring>;

/// One vehicle's route for KML.
#[derive(Debug, Clone, PartialEq)]
pub struct KmlRoute {
    /// Placemark name, e.g. `vehicle 1`.
    pub name: String,
    /// Free text shown in the balloon (tour time, length, layer...).
    pub description: String,
    /// `[lon, lat, altitude above the origin's ground]`.
    pub coords: Vec<[f64; 3]>,
}

/// Everything the KML document shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KmlPlan {
    /// Document name.
    pub name: String,
    /// Ground elevation at the mission origin, metres above mean sea level (added to route
    /// altitudes for `absolute` altitude mode).
    pub ground_elevation_m: f64,
    /// Routes, one per vehicle.
    pub routes: Vec<KmlRoute>,
    /// Original obstacles.
    pub obstacles: Vec<Polygon>,
    /// Buffered obstacles.
    pub buffers: Vec<Polygon>,
    /// The base `[lon, lat]`.
    pub base: Option<[f64; 2]>,
    /// Attribution line for the map data.
    pub attribution: String,
}

/// Distinct route colours, KML `aabbggrr` order (opaque).
const COLOURS: [&str; 8] = [
    "ff1f77b4", "ff0e7fff", "ff2ca02c", "ff2827d6", "ffbd6794", "ff4b568c", "ffc277e3", "ff22bdbc",
];

/// Escapes text for XML character data and attribute values.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn ring_coords(out: &mut String, ring: &Ring) {
    for p in ring {
        let _ = write!(out, "{:.7},{:.7},0 ", p[0], p[1]);
    }
    if let (Some(first), Some(last)) = (ring.first(), ring.last())
        && first != last
    {
        let _ = write!(out, "{:.7},{:.7},0", first[0], first[1]);
    }
}

fn polygon(out: &mut String, name: &str, style: &str, poly: &Polygon) {
    let Some((outer, holes)) = poly.split_first() else {
        return;
    };
    let _ = write!(
        out,
        "<Placemark><name>{}</name><styleUrl>#{style}</styleUrl><Polygon><tessellate>1</tessellate>\
         <outerBoundaryIs><LinearRing><coordinates>",
        esc(name)
    );
    ring_coords(out, outer);
    out.push_str("</coordinates></LinearRing></outerBoundaryIs>");
    for h in holes {
        out.push_str("<innerBoundaryIs><LinearRing><coordinates>");
        ring_coords(out, h);
        out.push_str("</coordinates></LinearRing></innerBoundaryIs>");
    }
    out.push_str("</Polygon></Placemark>\n");
}

/// Renders the KML document.
pub fn render(plan: &KmlPlan) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str("<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n");
    let _ = writeln!(out, "<name>{}</name>", esc(&plan.name));
    let _ = writeln!(out, "<description>{}</description>", esc(&plan.attribution));
    out.push_str(
        "<Style id=\"obstacle\"><LineStyle><color>ff303030</color><width>1</width></LineStyle>\
         <PolyStyle><color>b0606060</color></PolyStyle></Style>\n\
         <Style id=\"buffer\"><LineStyle><color>ff3c3cff</color><width>1</width></LineStyle>\
         <PolyStyle><color>403c3cff</color></PolyStyle></Style>\n",
    );
    for (i, c) in COLOURS.iter().enumerate() {
        let _ = writeln!(
            out,
            "<Style id=\"route{i}\"><LineStyle><color>{c}</color><width>3</width></LineStyle>\
             <PolyStyle><color>40{}</color></PolyStyle></Style>",
            &c[2..]
        );
    }
    out.push_str("<Folder><name>routes</name>\n");
    for (i, r) in plan.routes.iter().enumerate() {
        let _ = write!(
            out,
            "<Placemark><name>{}</name><description>{}</description><styleUrl>#route{}</styleUrl>\
             <LineString><extrude>1</extrude><tessellate>0</tessellate>\
             <altitudeMode>absolute</altitudeMode><coordinates>",
            esc(&r.name),
            esc(&r.description),
            i % COLOURS.len()
        );
        for c in &r.coords {
            let _ = write!(
                out,
                "{:.7},{:.7},{:.2} ",
                c[0],
                c[1],
                c[2] + plan.ground_elevation_m
            );
        }
        out.push_str("</coordinates></LineString></Placemark>\n");
    }
    out.push_str("</Folder>\n<Folder><name>buffered obstacles</name>\n");
    for (i, p) in plan.buffers.iter().enumerate() {
        polygon(&mut out, &format!("buffer {i}"), "buffer", p);
    }
    out.push_str("</Folder>\n<Folder><name>obstacles</name>\n");
    for (i, p) in plan.obstacles.iter().enumerate() {
        polygon(&mut out, &format!("obstacle {i}"), "obstacle", p);
    }
    out.push_str("</Folder>\n");
    if let Some(b) = plan.base {
        let _ = writeln!(
            out,
            "<Placemark><name>base</name><Point><coordinates>{:.7},{:.7},0</coordinates></Point></Placemark>",
            b[0], b[1]
        );
    }
    out.push_str("</Document>\n</kml>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kml_is_well_formed_and_uses_absolute_altitude() {
        let plan = KmlPlan {
            name: "plan <test> & co".into(),
            ground_elevation_m: 200.0,
            routes: vec![KmlRoute {
                name: "vehicle 1".into(),
                description: "tour 100 s".into(),
                coords: vec![[14.4, 50.1, 30.0], [14.41, 50.1, 30.0]],
            }],
            obstacles: vec![vec![vec![[14.4, 50.1], [14.401, 50.1], [14.401, 50.101]]]],
            buffers: vec![],
            base: Some([14.4, 50.1]),
            attribution: "© OpenStreetMap contributors".into(),
        };
        let k = render(&plan);
        assert!(k.contains("plan &lt;test&gt; &amp; co"));
        assert!(k.contains("<altitudeMode>absolute</altitudeMode>"));
        assert!(k.contains("14.4100000,50.1000000,230.00"));
        // The open ring is closed on output.
        assert!(k.contains("14.4010000,50.1010000,0 14.4000000,50.1000000,0</coordinates>"));
        // Well-formed XML.
        let mut reader = quick_xml::Reader::from_str(&k);
        let mut depth = 0i32;
        loop {
            match reader.read_event().unwrap() {
                quick_xml::events::Event::Start(_) => depth += 1,
                quick_xml::events::Event::End(_) => depth -= 1,
                quick_xml::events::Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(depth, 0);
    }
}
