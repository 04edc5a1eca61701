//! `sortie plan` (scaffolding: replaced by the issue that builds it).

/// Arguments of `sortie plan`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sortie plan`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sortie plan` is not built yet")
}
