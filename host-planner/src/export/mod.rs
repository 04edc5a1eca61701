//! Exports: GeoJSON, KML, SVG figures.

pub mod kml;
