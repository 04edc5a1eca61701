//! `cargo xtask fuzz [TARGET|all|list] [--time S] [--runs N]`: run the cargo-fuzz targets of
//! `fuzz/` one after the other, each for a bounded time and number of executions, and print a
//! table of what each did.
//!
//! Not part of `cargo xtask ci`: a meaningful run takes minutes per target. The tools are
//! installed when missing (a nightly toolchain through rustup, `cargo-fuzz` through cargo),
//! since libFuzzer's instrumentation needs `-Z` flags that only nightly accepts.
//!
//! Each target's corpus is `fuzz/corpus/TARGET/` (not committed: libFuzzer grows it). Before a
//! run it is seeded from the committed excerpts in `fuzz/seeds/TARGET/` and from the real files
//! under `data/` that are small enough to mutate quickly, so every run starts from inputs that
//! reach deep into the reader rather than from nothing. Crash inputs land in
//! `fuzz/artifacts/TARGET/`; the full libFuzzer log of each run in `fuzz/logs/TARGET.log`.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{Context, Result, bail};

/// One fuzz target: its name (the `[[bin]]` of `fuzz/Cargo.toml`), where its real-file seeds
/// come from, and the largest input libFuzzer makes for it.
#[derive(Debug, Clone, Copy)]
struct Target {
    name: &'static str,
    /// `(directory under the repository root, file-name suffix)` of real files copied as seeds.
    data: &'static [(&'static str, &'static str)],
    /// `-max_len`, bytes: big enough for a few features (or a small PBF block), small enough
    /// that an execution stays cheap. Longer seeds (the whole real maps) are truncated by
    /// libFuzzer, which still tries the readers on cut-off files.
    max_len: usize,
    about: &'static str,
}

const TARGETS: &[Target] = &[
    Target {
        name: "blob_decode",
        data: &[],
        max_len: 4096,
        about: "the vehicle's mission-blob decoder on raw bytes",
    },
    Target {
        name: "blob_payload",
        data: &[],
        max_len: 4096,
        about: "the blob's section decoders behind a valid header and CRC",
    },
    Target {
        name: "geojson",
        data: &[("data/maps", ".geojson")],
        max_len: 8192,
        about: "GeoJSON map reader (parse_geojson_bytes)",
    },
    Target {
        name: "osm_xml",
        data: &[("data/maps", ".osm")],
        max_len: 8192,
        about: "OpenStreetMap XML map reader (parse_osm_xml_bytes)",
    },
    Target {
        name: "osm_pbf",
        data: &[("data/maps", ".osm.pbf")],
        max_len: 16384,
        about: "OpenStreetMap PBF map reader (parse_osm_pbf_bytes)",
    },
    Target {
        name: "tsplib",
        data: &[("data/tsplib", ".tsp")],
        max_len: 4096,
        about: "TSPLIB reader (tours::tsplib::parse)",
    },
    Target {
        name: "config",
        data: &[("host-planner/profiles", ".toml")],
        max_len: 4096,
        about: "plan configuration and vehicle profile TOML readers",
    },
];

/// Real files larger than this are not copied as seeds (the committed excerpts stand in for
/// them): libFuzzer would truncate them to `max_len` anyway, into text that no longer parses.
const MAX_DATA_SEED_BYTES: u64 = 160 * 1024;

/// Default bounds of one target's run.
const DEFAULT_TIME_S: u64 = 60;

/// What one run did, from libFuzzer's final `stat::` lines.
#[derive(Debug, Default)]
struct RunStats {
    executions: u64,
    exec_per_s: u64,
    seconds: f64,
    corpus: usize,
    crashes: usize,
    peak_rss_mb: u64,
}

/// Entry point of `cargo xtask fuzz`.
pub fn run(args: &[String]) -> Result<()> {
    let mut which = "all".to_string();
    let mut time_s = DEFAULT_TIME_S;
    let mut runs: Option<u64> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--time" => time_s = number(it.next(), "--time")?,
            "--runs" => runs = Some(number(it.next(), "--runs")?),
            "list" => {
                for t in TARGETS {
                    println!("{:<13} {}", t.name, t.about);
                }
                return Ok(());
            }
            name if !name.starts_with('-') => which = name.to_string(),
            other => {
                bail!("unknown option {other}: expected [TARGET|all|list] [--time S] [--runs N]")
            }
        }
    }
    let targets: Vec<&Target> = if which == "all" {
        TARGETS.iter().collect()
    } else {
        let t = TARGETS.iter().find(|t| t.name == which).with_context(|| {
            format!("unknown fuzz target {which} (`cargo xtask fuzz list` lists them)")
        })?;
        vec![t]
    };
    crate::setup::ensure_fuzz_tools()?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let fuzz_dir = root.join("fuzz");
    let mut rows = Vec::new();
    for t in targets {
        eprintln!("\n=== fuzz {} ({}) ===", t.name, t.about);
        let stats = run_target(&root, &fuzz_dir, t, time_s, runs)?;
        rows.push((t.name, stats));
    }
    print_table(&rows, time_s, runs);
    let crashed: Vec<&str> = rows
        .iter()
        .filter(|(_, s)| s.crashes > 0)
        .map(|(n, _)| *n)
        .collect();
    if !crashed.is_empty() {
        bail!(
            "crashes in {} (inputs under fuzz/artifacts/; reproduce with `cargo +nightly fuzz run TARGET FILE`)",
            crashed.join(", ")
        );
    }
    Ok(())
}

fn number(v: Option<&String>, flag: &str) -> Result<u64> {
    v.with_context(|| format!("{flag} needs a number"))?
        .parse()
        .with_context(|| format!("{flag} needs a whole number"))
}

/// Seeds the corpus, runs the target once with libFuzzer's bounds and reads its final stats.
fn run_target(
    root: &Path,
    fuzz_dir: &Path,
    t: &Target,
    time_s: u64,
    runs: Option<u64>,
) -> Result<RunStats> {
    let corpus = fuzz_dir.join("corpus").join(t.name);
    std::fs::create_dir_all(&corpus).with_context(|| format!("creating {}", corpus.display()))?;
    seed_from_data(root, t, &corpus)?;
    let seeds = fuzz_dir.join("seeds").join(t.name);
    let artifacts = fuzz_dir.join("artifacts").join(t.name);
    let crashes_before = count_files(&artifacts);
    let logs = fuzz_dir.join("logs");
    std::fs::create_dir_all(&logs)?;
    let log_path = logs.join(format!("{}.log", t.name));
    let mut cmd = Command::new("cargo");
    // Safe Rust end to end (`unsafe_code = "deny"`), so AddressSanitizer would find nothing the
    // panics do not, at half the speed: the runs are uninstrumented except for coverage.
    cmd.current_dir(fuzz_dir)
        .args(["+nightly", "fuzz", "run", "--sanitizer", "none", t.name])
        .arg(&corpus);
    if seeds.is_dir() {
        cmd.arg(&seeds);
    }
    cmd.arg("--")
        .arg(format!("-max_total_time={time_s}"))
        .arg(format!("-max_len={}", t.max_len))
        .arg("-print_final_stats=1");
    if let Some(n) = runs {
        cmd.arg(format!("-runs={n}"));
    }
    // The workspace's target directory is for the stable toolchain; the fuzz crate builds into
    // its own `fuzz/target`.
    cmd.env_remove("CARGO_TARGET_DIR")
        .env_remove("RUSTUP_TOOLCHAIN")
        .stderr(Stdio::piped());
    eprintln!("$ {cmd:?}");
    let start = Instant::now();
    let mut child = cmd
        .spawn()
        .with_context(|| format!("could not start {cmd:?}"))?;
    let stderr = child.stderr.take().context("no stderr pipe")?;
    let mut log = std::fs::File::create(&log_path)
        .with_context(|| format!("creating {}", log_path.display()))?;
    let mut stats = RunStats::default();
    let mut fuzz_seconds = None;
    for line in BufReader::new(stderr).lines() {
        let line = line?;
        writeln!(log, "{line}")?;
        read_stat(&line, &mut stats);
        fuzz_seconds = fuzz_seconds.or_else(|| read_done_seconds(&line));
        // New-unit and dictionary lines are many and say little; the log keeps them.
        let noise = (line.starts_with('#')
            && (line.contains(" NEW ") || line.contains(" REDUCE ")))
            || line.contains("# Uses: ");
        if !noise {
            eprintln!("{line}");
        }
    }
    let status = child.wait()?;
    stats.seconds = fuzz_seconds.unwrap_or_else(|| start.elapsed().as_secs_f64());
    stats.corpus = count_files(&corpus);
    stats.crashes = count_files(&artifacts).saturating_sub(crashes_before);
    if !status.success() && stats.crashes == 0 {
        bail!(
            "fuzz target {} failed with {status} and left no crash input (log: {})",
            t.name,
            log_path.display()
        );
    }
    Ok(stats)
}

/// Reads one `stat::name: value` line of libFuzzer's final stats.
fn read_stat(line: &str, stats: &mut RunStats) {
    let Some((key, value)) = line.strip_prefix("stat::").and_then(|l| l.split_once(':')) else {
        return;
    };
    let Ok(v) = value.trim().parse::<u64>() else {
        return;
    };
    match key {
        "number_of_executed_units" => stats.executions = v,
        "average_exec_per_sec" => stats.exec_per_s = v,
        "peak_rss_mb" => stats.peak_rss_mb = v,
        _ => {}
    }
}

/// The fuzzing time of libFuzzer's closing `Done N runs in S second(s)` line (the wall clock
/// of the whole command also counts the build).
fn read_done_seconds(line: &str) -> Option<f64> {
    let rest = line.strip_prefix("Done ")?;
    let (_, after) = rest.split_once(" runs in ")?;
    after.split_whitespace().next()?.parse().ok()
}

/// Copies the target's real files from `data/` into its corpus (`data-NAME`), skipping any
/// above [`MAX_DATA_SEED_BYTES`].
fn seed_from_data(root: &Path, t: &Target, corpus: &Path) -> Result<()> {
    for (dir, suffix) in t.data {
        let dir = root.join(dir);
        let entries =
            std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))?;
        for e in entries {
            let path = e?.path();
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
            let Some(name) = name.filter(|n| n.ends_with(suffix)) else {
                continue;
            };
            // `.osm` must not take the `.osm.pbf` files.
            if *suffix == ".osm" && name.ends_with(".osm.pbf") {
                continue;
            }
            if std::fs::metadata(&path)?.len() > MAX_DATA_SEED_BYTES {
                continue;
            }
            let to: PathBuf = corpus.join(format!("data-{name}"));
            std::fs::copy(&path, &to)
                .with_context(|| format!("copying {} to {}", path.display(), to.display()))?;
        }
    }
    Ok(())
}

fn count_files(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |d| d.filter_map(Result::ok).count())
}

fn print_table(rows: &[(&str, RunStats)], time_s: u64, runs: Option<u64>) {
    let bound = match runs {
        Some(n) => format!("{time_s} s or {n} runs per target"),
        None => format!("{time_s} s per target"),
    };
    println!("\nfuzz runs ({bound}, sanitizer none):\n");
    println!("| target | executions | time (s) | exec/s | corpus | crashes | peak RSS (MB) |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    for (name, s) in rows {
        println!(
            "| {name} | {} | {:.0} | {} | {} | {} | {} |",
            s.executions, s.seconds, s.exec_per_s, s.corpus, s.crashes, s.peak_rss_mb
        );
    }
}
