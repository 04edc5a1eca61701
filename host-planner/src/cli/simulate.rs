//! `sortie simulate` (scaffolding: replaced by the issue that builds it).

/// Arguments of `sortie simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sortie simulate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sortie simulate` is not built yet")
}
