//! `sortie demo` (scaffolding: replaced by the issue that builds it).

/// Arguments of `sortie demo`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sortie demo`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sortie demo` is not built yet")
}
