//! What `cargo xtask ci` needs besides the workspace, installed when missing: the MCU target
//! and the clippy/rustfmt components (through rustup), `cargo-machete` (through cargo), and
//! `qemu-system-arm` (through apt-get when running as root; otherwise the error says how); and
//! for `cargo xtask fuzz`, a nightly toolchain and `cargo-fuzz`.

use std::process::{Command, Stdio};

use anyhow::{Context, Result, bail};

use crate::ci::MCU_TARGET;

/// Rust components the checks use.
const COMPONENTS: [&str; 2] = ["clippy", "rustfmt"];

/// Installs every missing tool of `cargo xtask ci`, or fails saying how to get it.
pub fn ensure_tools() -> Result<()> {
    for c in COMPONENTS {
        ensure_rustup_item("component", c)?;
    }
    ensure_cargo_machete()?;
    ensure_firmware_tools()
}

/// The MCU target and QEMU, for building the firmware and flying it in the loop.
pub fn ensure_firmware_tools() -> Result<()> {
    ensure_rustup_item("target", MCU_TARGET)?;
    ensure_qemu()
}

/// `rustup target|component add NAME` unless `rustup … list --installed` shows it.
fn ensure_rustup_item(kind: &str, name: &str) -> Result<()> {
    let out = Command::new("rustup")
        .args([kind, "list", "--installed"])
        .output()
        .with_context(|| {
            format!("running `rustup {kind} list --installed` (is rustup installed?)")
        })?;
    let listed = String::from_utf8_lossy(&out.stdout);
    // Components are listed with their host triple (`clippy-x86_64-unknown-linux-gnu`).
    if out.status.success()
        && listed
            .lines()
            .any(|l| l.trim() == name || l.trim().starts_with(&format!("{name}-")))
    {
        return Ok(());
    }
    eprintln!("xtask: installing the Rust {kind} {name}");
    crate::run(Command::new("rustup").args([kind, "add", name]))
}

/// What `cargo xtask fuzz` needs: a nightly toolchain (libFuzzer's coverage instrumentation
/// takes `-Z` flags) and `cargo-fuzz`. Nightly is installed with the minimal profile beside the
/// pinned stable, which stays the default for everything else.
pub fn ensure_fuzz_tools() -> Result<()> {
    if !quiet(Command::new("rustup").args(["run", "nightly", "rustc", "--version"])) {
        eprintln!("xtask: installing the nightly toolchain (minimal profile) for cargo-fuzz");
        crate::run(Command::new("rustup").args([
            "toolchain",
            "install",
            "nightly",
            "--profile",
            "minimal",
        ]))?;
    }
    if quiet(Command::new("cargo-fuzz").arg("--version")) {
        return Ok(());
    }
    eprintln!("xtask: installing cargo-fuzz");
    crate::run(crate::cargo().args(["install", "cargo-fuzz", "--locked"]))
}

fn ensure_cargo_machete() -> Result<()> {
    if quiet(Command::new("cargo-machete").arg("--version")) {
        return Ok(());
    }
    eprintln!("xtask: installing cargo-machete (unused-dependency check)");
    // Pinned: later releases need a newer Rust than rust-toolchain.toml's stable.
    crate::run(crate::cargo().args(["install", "cargo-machete", "--version", "0.9.1", "--locked"]))
}

fn ensure_qemu() -> Result<()> {
    if quiet(Command::new("qemu-system-arm").arg("--version")) {
        return Ok(());
    }
    if !is_root() {
        bail!(
            "qemu-system-arm is needed for the firmware-in-the-loop test and is not installed; \
             install it (Debian/Ubuntu: `sudo apt-get install qemu-system-arm`, Fedora: \
             `sudo dnf install qemu-system-arm`, macOS: `brew install qemu`) and run again"
        );
    }
    eprintln!("xtask: installing qemu-system-arm with apt-get");
    crate::run(Command::new("apt-get").args(["update", "-qq"]))?;
    crate::run(
        Command::new("apt-get")
            .args(["install", "-y", "-qq", "qemu-system-arm"])
            .env("DEBIAN_FRONTEND", "noninteractive"),
    )
}

/// Whether the command runs and succeeds (its output discarded).
fn quiet(cmd: &mut Command) -> bool {
    cmd.stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}
