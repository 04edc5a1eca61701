//! `sortie inspect <BLOB>`: print what a mission blob holds. Thin: decoding is `sortie_core`, the
//! summary and its text form are `sortie_sim::summary` / `sortie_sim::report`.

use std::path::PathBuf;

/// Arguments of `sortie inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The mission blob.
    #[arg(value_name = "BLOB")]
    blob: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `sortie inspect`.
pub fn run(args: Args) -> anyhow::Result<()> {
    // At most the largest blob (+ 1 byte) is read: `inspect /dev/zero` is refused at once.
    let (bytes, mission) = sortie_planner::plan::fly::read_blob(&args.blob)?;
    let summary = sortie_sim::summary::summarize(&mission, &bytes);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", sortie_sim::report::summary_text(&summary));
    }
    Ok(())
}
