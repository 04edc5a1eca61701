//! Any byte string given to the OpenStreetMap PBF reader (`.osm.pbf` maps, read from memory
//! here as the file reader streams it) gives a sane map or a `MapError`; it never panics.
//! Mutations inside the zlib-compressed blocks mostly fail the inflate, so the seeds also carry
//! raw (uncompressed) blocks whose protobuf the mutations reach.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sortie_planner::map::parse_osm_pbf_bytes;
use std::path::Path;
use std::sync::Once;

static HOOK: Once = Once::new();

fuzz_target!(|data: &[u8]| {
    // libFuzzer's panic hook aborts at once, before the reader's catch_unwind can turn the
    // known osmpbf 0.3.8 panics (an unknown relation member type) into `OsmError`. Panics raised
    // inside osmpbf or its protobuf runtime unwind to the reader; every other panic still
    // aborts and is reported.
    HOOK.call_once(|| {
        let abort = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let file = info.location().map_or("", |l| l.file());
            if !(file.contains("/osmpbf-") || file.contains("/protobuf-")) {
                abort(info);
            }
        }));
    });
    let opts = sortie_fuzz::options();
    sortie_fuzz::check_map(parse_osm_pbf_bytes(data, Path::new("<fuzz>"), &opts), &opts);
});
