//! Exports: GeoJSON layers and SVG figures (KML lives with the plan exports).

pub mod geojson;
pub mod svg;
