//! Build script of the firmware: linker scripts, and the mission blob.
//!
//! The blob is read from the file named by the `SORTIE_BLOB` environment variable and copied to
//! `$OUT_DIR/mission.blob`, which `src/blob.rs` links into the `.mission_blob` flash section.
//! Without `SORTIE_BLOB` the firmware is built with an empty blob, which it rejects at pre-flight
//! (that build is what `cargo clippy` and the size checks of an empty firmware use).

use std::path::PathBuf;
use std::{env, fs};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));

    fs::copy(manifest.join("memory.x"), out.join("memory.x")).expect("copy memory.x to OUT_DIR");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");

    println!("cargo:rerun-if-env-changed=SORTIE_BLOB");
    let blob = match env::var_os("SORTIE_BLOB") {
        Some(path) => {
            let path = PathBuf::from(path);
            println!("cargo:rerun-if-changed={}", path.display());
            match fs::read(&path) {
                Ok(bytes) => bytes,
                Err(e) => panic!(
                    "SORTIE_BLOB={}: cannot read the mission blob: {e}",
                    path.display()
                ),
            }
        }
        None => {
            println!(
                "cargo:warning=SORTIE_BLOB not set: building with an empty mission blob (rejected at pre-flight)"
            );
            Vec::new()
        }
    };
    fs::write(out.join("mission.blob"), &blob).expect("write mission.blob to OUT_DIR");

    // Only for the MCU target: the host never links this crate's binary.
    if env::var("TARGET").is_ok_and(|t| t.starts_with("thumbv")) {
        println!("cargo:rustc-link-arg-bins=-Tlink.x");
        println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
        println!("cargo:rustc-link-arg-bins=--nmagic");
    }
}
