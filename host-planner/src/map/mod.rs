//! Map ingest: GeoJSON, OSM XML/PBF → obstacles in local ENU metres.
