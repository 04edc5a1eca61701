//! `cargo xtask ci`: the same checks locally and in CI.

use anyhow::Result;

use crate::cargo;

/// Target triple of the companion MCU (Cortex-M4F).
pub const MCU_TARGET: &str = "thumbv7em-none-eabihf";

/// Seed of the property tests in CI.
const PROPTEST_SEED: &str = "20261214";

/// Runs every CI step in order, stopping at the first failure.
pub fn run() -> Result<()> {
    eprintln!("\n=== tools (installed when missing) ===");
    crate::setup::ensure_tools()?;
    step("fmt", cargo().args(["fmt", "--all", "--check"]))?;
    // `cargo-machete DIR` directly: run as `cargo machete`, 0.9 takes the word `machete` for
    // the directory to scan.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    step(
        "unused dependencies (cargo-machete)",
        std::process::Command::new("cargo-machete").arg(&root),
    )?;
    eprintln!("\n=== function length (host-planner) ===");
    crate::lint::long_functions(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../host-planner/src"),
        crate::lint::MAX_FN_LINES,
    )?;
    step(
        "clippy (host crates)",
        cargo().args([
            "clippy",
            "--workspace",
            "--exclude",
            "sortie-firmware",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]),
    )?;
    step(
        "clippy (firmware)",
        cargo().args([
            "clippy",
            "-p",
            "sortie-firmware",
            "--target",
            MCU_TARGET,
            "--",
            "-D",
            "warnings",
        ]),
    )?;
    // Property tests draw from a fixed seed in CI so a run is reproducible; set
    // PROPTEST_RNG_SEED yourself to explore other seeds (proptest prints failing inputs).
    let mut tests = cargo();
    tests.args(["test", "--workspace", "--exclude", "sortie-firmware"]);
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        tests.env("PROPTEST_RNG_SEED", PROPTEST_SEED);
    }
    step("tests", &mut tests)?;
    step(
        "core for the MCU",
        cargo().args([
            "build",
            "-p",
            "sortie-core",
            "--target",
            MCU_TARGET,
            "--no-default-features",
        ]),
    )?;
    step(
        "firmware",
        cargo().args([
            "build",
            "-p",
            "sortie-firmware",
            "--target",
            MCU_TARGET,
            "--profile",
            "firmware",
        ]),
    )?;
    // The firmware's own checks (firmware engineer): the ELF of the build above (empty blob),
    // then the firmware in the loop on a real plan, which rebuilds with vehicle 1's blob of
    // `sortie plan`, repeats both checks on that ELF, adds the measured stack to the RAM figure
    // and flies it in QEMU against the pure-host simulation.
    let elf = crate::firmware::elf_path();
    eprintln!("\n=== firmware: no panic paths ===");
    crate::firmware::panic_check_task(&elf)?;
    eprintln!("\n=== firmware: RAM and flash budgets ===");
    crate::firmware::size_check(&elf, None)?;
    eprintln!("\n=== firmware in the loop (QEMU mps2-an386) ===");
    crate::firmware::ci_flight()?;
    eprintln!("xtask ci: all steps passed");
    Ok(())
}

fn step(name: &str, cmd: &mut std::process::Command) -> Result<()> {
    eprintln!("\n=== {name} ===");
    crate::run(cmd)
}
