//! A small SVG writer for figures in ENU metres: a canvas mapping a metric box to pixels (north
//! up), with polygons (holes drawn by the even-odd rule), polylines, circles and text.

use geo::{MultiPolygon, Polygon};
use std::fmt::Write as _;

/// Drawing style of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Fill colour (`none` for no fill).
    pub fill: &'static str,
    /// Stroke colour (`none` for no stroke).
    pub stroke: &'static str,
    /// Stroke width, pixels.
    pub stroke_width: f64,
    /// Opacity, 0..1.
    pub opacity: f64,
}

impl Style {
    /// A filled shape without outline.
    pub const fn fill(colour: &'static str) -> Self {
        Style {
            fill: colour,
            stroke: "none",
            stroke_width: 0.0,
            opacity: 1.0,
        }
    }

    /// A stroked line without fill.
    pub const fn stroke(colour: &'static str, width: f64) -> Self {
        Style {
            fill: "none",
            stroke: colour,
            stroke_width: width,
            opacity: 1.0,
        }
    }

    /// The same style with another opacity.
    pub const fn with_opacity(mut self, opacity: f64) -> Self {
        self.opacity = opacity;
        self
    }

    fn attrs(&self) -> String {
        format!(
            r#"fill="{}" stroke="{}" stroke-width="{:.2}" opacity="{:.2}""#,
            self.fill, self.stroke, self.stroke_width, self.opacity
        )
    }
}

/// An SVG document being drawn.
#[derive(Debug, Clone)]
pub struct Canvas {
    bounds: [f64; 4],
    scale: f64,
    width: f64,
    height: f64,
    body: String,
}

impl Canvas {
    /// A canvas showing `bounds = [west, south, east, north]` (metres), `width_px` wide.
    pub fn new(bounds: [f64; 4], width_px: f64) -> Self {
        let w = (bounds[2] - bounds[0]).max(1e-9);
        let h = (bounds[3] - bounds[1]).max(1e-9);
        let scale = width_px / w;
        Canvas {
            bounds,
            scale,
            width: width_px,
            height: (h * scale).ceil(),
            body: String::new(),
        }
    }

    /// Pixels per metre.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (
            (p[0] - self.bounds[0]) * self.scale,
            (self.bounds[3] - p[1]) * self.scale,
        )
    }

    fn path_ring(&self, d: &mut String, ring: impl Iterator<Item = [f64; 2]>) {
        for (i, p) in ring.enumerate() {
            let (x, y) = self.px(p);
            let _ = write!(d, "{}{x:.2},{y:.2} ", if i == 0 { "M" } else { "L" });
        }
        d.push('Z');
    }

    /// Draws a polygon with its holes.
    pub fn polygon(&mut self, poly: &Polygon<f64>, style: Style) {
        let mut d = String::new();
        for ring in std::iter::once(poly.exterior()).chain(poly.interiors()) {
            self.path_ring(&mut d, ring.coords().map(|c| [c.x, c.y]));
        }
        let _ = writeln!(
            self.body,
            r#"<path d="{d}" fill-rule="evenodd" {}/>"#,
            style.attrs()
        );
    }

    /// Draws every polygon of a multipolygon.
    pub fn multipolygon(&mut self, mp: &MultiPolygon<f64>, style: Style) {
        for p in mp {
            self.polygon(p, style);
        }
    }

    /// Draws an open polyline.
    pub fn polyline(&mut self, pts: &[[f64; 2]], style: Style) {
        if pts.len() < 2 {
            return;
        }
        let mut d = String::new();
        for p in pts {
            let (x, y) = self.px(*p);
            let _ = write!(d, "{x:.2},{y:.2} ");
        }
        let _ = writeln!(
            self.body,
            r#"<polyline points="{}" {} stroke-linejoin="round"/>"#,
            d.trim_end(),
            style.attrs()
        );
    }

    /// Draws a circle of radius `r_px` pixels at `p`.
    pub fn circle(&mut self, p: [f64; 2], r_px: f64, style: Style) {
        let (x, y) = self.px(p);
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r_px:.2}" {}/>"#,
            style.attrs()
        );
    }

    /// Draws the outline of the box `[w, s, e, n]`.
    pub fn rect(&mut self, b: [f64; 4], style: Style) {
        self.polyline(
            &[
                [b[0], b[1]],
                [b[2], b[1]],
                [b[2], b[3]],
                [b[0], b[3]],
                [b[0], b[1]],
            ],
            style,
        );
    }

    /// Writes text at pixel position (`x`, `y`) from the top left.
    pub fn text_px(&mut self, x: f64, y: f64, size: f64, text: &str) {
        let esc = text
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.1}" y="{y:.1}" font-family="sans-serif" font-size="{size:.1}">{esc}</text>"#
        );
    }

    /// The finished document.
    pub fn finish(&self) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn north_is_up_and_document_is_closed() {
        let mut c = Canvas::new([0.0, 0.0, 100.0, 50.0], 200.0);
        c.polyline(&[[0.0, 0.0], [100.0, 50.0]], Style::stroke("black", 1.0));
        let s = c.finish();
        assert!(s.contains("0.00,100.00 200.00,0.00"), "{s}");
        assert!(s.trim_end().ends_with("</svg>"));
    }
}
