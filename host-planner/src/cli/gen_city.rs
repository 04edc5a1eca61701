//! `sortie gen-city --seed N --out FILE`: writes the generated city of seed `N`
//! ([`sortie_planner::map::citygen`]) as a GeoJSON map that `sortie plan --map FILE` reads, so
//! that a city a test or a benchmark reports can be planned and flown with the plain commands.
//!
//! An existing FILE is refused unless `--force`; the file is written to a temporary name and
//! renamed into place.

use std::path::PathBuf;

use anyhow::{Context, bail};
use sortie_planner::map::citygen;

/// Arguments of `sortie gen-city`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Seed of the city.
    #[arg(long)]
    seed: u64,
    /// GeoJSON file to write.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Overwrite an existing FILE.
    #[arg(long)]
    force: bool,
}

/// Runs `sortie gen-city`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let shown = args.out.display();
    match std::fs::metadata(&args.out) {
        Ok(m) if m.is_dir() => bail!("--out {shown}: is a directory, not a file"),
        Ok(_) if !args.force => bail!(
            "--out {shown}: the file already exists; refusing to overwrite it (pass --force to \
             replace it)"
        ),
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => bail!("--out {shown}: {e}"),
    }
    let Some(name) = args
        .out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
    else {
        bail!("--out {shown}: not a file name");
    };
    let city = citygen::generate(args.seed);
    let tmp = args
        .out
        .with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, city.to_geojson())
        .with_context(|| format!("--out: cannot write {}", tmp.display()))?;
    if let Err(e) = std::fs::rename(&tmp, &args.out) {
        let _ = std::fs::remove_file(&tmp);
        bail!("--out {shown}: cannot rename into place: {e}");
    }
    let s = &city.summary;
    println!(
        "city {}: {} buildings over {:.0} m × {:.0} m around {:.5}, {:.5}; {} district(s), {} \
         curved street(s), {} dead end(s), {} square(s), {} courtyard(s), {} U/L block(s), \
         streets {:.1}–{:.1} m wide; written to {shown}",
        s.seed,
        s.buildings,
        s.size_m[0],
        s.size_m[1],
        s.origin[0],
        s.origin[1],
        s.districts.len(),
        s.arcs,
        s.dead_ends,
        s.squares,
        s.courtyards,
        s.open_courtyards,
        s.street_width_m[0],
        s.street_width_m[1],
    );
    Ok(())
}
