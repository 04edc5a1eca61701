//! `sortie inspect` (scaffolding: replaced by the issue that builds it).

/// Arguments of `sortie inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sortie inspect`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sortie inspect` is not built yet")
}
