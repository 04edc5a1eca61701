//! `cargo xtask <task>`: the one script that runs the same locally and in CI.
//!
//! Tasks:
//! * `ci` — fmt check, clippy `-D warnings`, every test, the core for thumbv7em, the firmware.
//! * `bench <NAME|all>` — run benchmarks that print tables and record them in
//!   `docs/benchmarks.md` (`cargo xtask bench list` lists them).
//! * `fuzz [TARGET|all|list] [--time S] [--runs N]` — run the cargo-fuzz targets of `fuzz/`
//!   for a bounded time each and print a table (executions, exec/s, corpus, crashes).
//! * `firmware-test [--plan MAP | --blob FILE] [--seed N] [--timeout SECS]` — the firmware in
//!   the loop (QEMU).
//! * `panic-check [ELF]`, `size-check [ELF]` — the firmware ELF checks alone.

use std::process::Command;

use anyhow::{Context, Result, bail};

mod bench;
mod ci;
mod firmware;
mod fuzz;
mod lint;
mod setup;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("ci") => ci::run(),
        Some("bench") => bench::run(&args[1..]),
        Some("fuzz") => fuzz::run(&args[1..]),
        Some("firmware-test") => {
            setup::ensure_firmware_tools()?;
            firmware::test(&args[1..])
        }
        Some("panic-check") => firmware::panic_check_task(&firmware::elf_task(&args[1..])?),
        Some("size-check") => {
            firmware::size_check(&firmware::elf_task(&args[1..])?, None).map(|_| ())
        }
        _ => {
            eprintln!(
                "usage: cargo xtask <ci | bench NAME|all [ARGS...] | fuzz [TARGET|all|list] [--time S] [--runs N] | firmware-test [--plan MAP | --blob FILE] | panic-check [ELF] | size-check [ELF]>"
            );
            bail!("unknown or missing task")
        }
    }
}

/// A `cargo` command using the same cargo that runs xtask.
pub fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// Runs a command, echoing it, and fails if it fails.
pub fn run(cmd: &mut Command) -> Result<()> {
    eprintln!("$ {cmd:?}");
    let status = cmd
        .status()
        .with_context(|| format!("could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}
