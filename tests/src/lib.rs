//! End-to-end tests across the sortie crates live in `tests/tests/`; this library holds shared helpers.

use std::path::PathBuf;

/// Absolute path of a file in the repository's `data/` folder.
pub fn data_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("data")
        .join(relative)
}
