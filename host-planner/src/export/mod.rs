//! Exports: GeoJSON layers and SVG figures (roadmap), KML and the plan's GeoJSON and figures,
//! the flown tracks of `sortie simulate --trace`, and the report of `sortie verify`.

pub mod geojson;
pub mod kml;
pub mod plan_geojson;
pub mod plan_svg;
pub mod svg;
pub mod trace_geojson;
pub mod verify_report;
