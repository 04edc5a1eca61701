//! Any byte string given to the GeoJSON map reader (what `sortie plan`/`roadmap` run on a
//! `.geojson` file) gives a sane map or a `MapError`; it never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sortie_planner::map::parse_geojson_bytes;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let opts = sortie_fuzz::options();
    sortie_fuzz::check_map(parse_geojson_bytes(data, Path::new("<fuzz>"), &opts), &opts);
});
