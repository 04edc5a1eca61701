//! The mission blob, linked into its own flash section at build time.
//!
//! `build.rs` copies the file named by `SORTIE_BLOB` to `$OUT_DIR/mission.blob`; it is placed in
//! `.mission_blob` (see `memory.x`), so the flash figure of the size check counts it separately.
//! The bytes stay in flash: the core decodes them once at pre-flight (checking magic, version and
//! CRC) and may decode rarely used sections on demand.

/// The blob file, as bytes.
const BYTES: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/mission.blob"));

// `link_section` places a symbol by name, which the `unsafe_code` lint counts as unsafe: the
// section is declared in memory.x as read-only flash, and this is the only symbol placed there.
#[allow(unsafe_code)]
#[unsafe(link_section = ".mission_blob")]
#[used]
static MISSION_BLOB: [u8; BYTES.len()] = {
    let mut out = [0u8; BYTES.len()];
    let mut i = 0;
    while i < BYTES.len() {
        out[i] = BYTES[i];
        i += 1;
    }
    out
};

/// The mission blob in flash.
pub fn bytes() -> &'static [u8] {
    &MISSION_BLOB
}
