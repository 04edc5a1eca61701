//! Exports: GeoJSON, KML, SVG figures.
