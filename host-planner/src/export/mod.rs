//! Exports: GeoJSON, KML, SVG figures.

pub mod kml;
pub mod plan_geojson;
pub mod plan_svg;
