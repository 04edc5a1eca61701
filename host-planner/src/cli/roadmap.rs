//! `sortie roadmap` (scaffolding: replaced by the issue that builds it).

/// Arguments of `sortie roadmap`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sortie roadmap`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sortie roadmap` is not built yet")
}
