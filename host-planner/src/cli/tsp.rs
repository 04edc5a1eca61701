//! `sortie tsp` (scaffolding: replaced by the issue that builds it).

/// Arguments of `sortie tsp`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sortie tsp`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sortie tsp` is not built yet")
}
