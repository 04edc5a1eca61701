//! `cargo xtask bench NAME | all | list`: run a benchmark, show the table it prints, and record
//! that table in `docs/benchmarks.md`.
//!
//! Each benchmark is a `harness = false` bench target that prints its table on stdout. The
//! table is echoed line by line while the bench runs and, when the bench succeeds, replaces the
//! bench's section of `docs/benchmarks.md`: the lines between `<!-- bench:NAME -->` and
//! `<!-- /bench:NAME -->`. The section is headed by the exact command (with every
//! `SORTIE_BENCH_*` variable that was set, since they change what runs), the UTC date, the
//! commit and the machine (`nproc`, CPU model, load average at the start), so every number in the
//! file says how to reproduce it. Other sections and the text around them are left as they are.
//!
//! `cargo xtask bench NAME --no-record [ARGS...]` runs without touching the file (for runs
//! whose output is not a table, such as `step --callgrind N`); `ARGS` go to the bench.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};

use crate::cargo;

/// One benchmark: the name on the command line, the package and bench target it runs, and a
/// line saying what it measures.
#[derive(Debug, Clone, Copy)]
struct Bench {
    name: &'static str,
    package: &'static str,
    target: &'static str,
    about: &'static str,
}

/// Every benchmark, in the order of `docs/benchmarks.md` and of `cargo xtask bench all`.
const BENCHES: &[Bench] = &[
    Bench {
        name: "step",
        package: "sortie-core",
        target: "step",
        about: "the onboard core: one control step, decoding a full blob, return-to-base Dijkstra, RAM",
    },
    Bench {
        name: "sim",
        package: "sortie-sim",
        target: "sim",
        about: "simulation speed: vehicle-steps per second for fleets of 1, 4 and 16",
    },
    Bench {
        name: "roadmap",
        package: "sortie-planner",
        target: "roadmap",
        about: "map -> buffer -> Voronoi -> filter on every real map: stage times, counts, memory",
    },
    Bench {
        name: "paths",
        package: "sortie-planner",
        target: "paths",
        about: "turn-aware all-pairs travel times on Karhula roadmaps and synthetic grids",
    },
    Bench {
        name: "tsp",
        package: "sortie-planner",
        target: "tsp",
        about: "TSP and min-max mTSP on TSPLIB instances, gaps to the optima / best-known values",
    },
    Bench {
        name: "plan",
        package: "sortie-planner",
        target: "plan",
        about: "`sortie plan` stage times on every real map, and simulation runs per second",
    },
    Bench {
        name: "regions",
        package: "sortie-planner",
        target: "regions",
        about: "URD, KVRD, KVRD + NEA and min-max tours on the Karhula roadmap for 2, 4, 8 vehicles",
    },
    Bench {
        name: "wind",
        package: "sortie-planner",
        target: "wind",
        about: "plans in steady wind × 8 directions × 3 maps, both profiles: refused, or flown 20 times",
    },
    Bench {
        name: "verify",
        package: "sortie-planner",
        target: "verify",
        about: "`sortie verify` at S = 1 (10^5 vehicle-flights over the real maps), 1.5 and 2",
    },
    Bench {
        name: "cities",
        package: "sortie-planner",
        target: "cities",
        about: "4-vehicle plans over 300 generated cities, both profiles: refused, or flown 10 times",
    },
];

/// Prefix of the environment variables the benches read.
const ENV_PREFIX: &str = "SORTIE_BENCH_";

/// Path of the benchmark record, relative to the workspace root.
pub const DOC: &str = "docs/benchmarks.md";

/// Entry point of `cargo xtask bench ...`.
pub fn run(args: &[String]) -> Result<()> {
    let Some(name) = args.first() else {
        bail!("usage: cargo xtask bench <NAME|all|list> [--no-record] [ARGS...]")
    };
    let (record, rest) = match args.get(1).map(String::as_str) {
        Some("--no-record") => (false, &args[2..]),
        _ => (true, &args[1..]),
    };
    match name.as_str() {
        "list" => {
            for b in BENCHES {
                println!("{:8} {:15} {}", b.name, b.package, b.about);
            }
            println!("{:8} {:15} every benchmark above, in this order", "all", "");
            Ok(())
        }
        "all" => {
            if !rest.is_empty() {
                bail!("`cargo xtask bench all` takes no bench arguments");
            }
            let failed: Vec<&str> = BENCHES
                .iter()
                .filter_map(|b| match run_one(b, &[], record) {
                    Ok(()) => None,
                    Err(e) => {
                        eprintln!("bench {}: {e:#}", b.name);
                        Some(b.name)
                    }
                })
                .collect();
            if !failed.is_empty() {
                bail!("benchmarks failed: {}", failed.join(", "));
            }
            Ok(())
        }
        _ => {
            let Some(bench) = BENCHES.iter().find(|b| b.name == name) else {
                bail!("no benchmark named {name:?}; `cargo xtask bench list` lists them")
            };
            run_one(bench, rest, record)
        }
    }
}

/// Runs one bench, echoing its stdout, and records the output unless `record` is false.
fn run_one(bench: &Bench, args: &[String], record: bool) -> Result<()> {
    let header = Header::now(bench, args);
    let mut cmd = cargo();
    cmd.args(["bench", "-p", bench.package, "--bench", bench.target, "--"])
        .args(args)
        .stdout(Stdio::piped());
    eprintln!("$ {}", header.command);
    let mut child = cmd
        .spawn()
        .with_context(|| format!("could not start {cmd:?}"))?;
    let stdout = child
        .stdout
        .take()
        .context("the bench's stdout was not captured")?;
    let mut output = String::new();
    let mut echo = std::io::stdout().lock();
    for line in BufReader::new(stdout).lines() {
        let line = line.context("reading the bench's output")?;
        writeln!(echo, "{line}")?;
        echo.flush()?;
        output.push_str(&line);
        output.push('\n');
    }
    drop(echo);
    let status = child.wait().context("waiting for the bench")?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}; {DOC} left unchanged");
    }
    if record {
        let path = workspace_root().join(DOC);
        let old = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        let new = replace_section(&old, bench.name, &header.render(&output))?;
        std::fs::write(&path, new).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("recorded in {DOC}, section `{}`", bench.name);
    }
    Ok(())
}

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// What heads a recorded section: how to reproduce it and where it ran.
#[derive(Debug, Clone, PartialEq)]
struct Header {
    name: &'static str,
    about: &'static str,
    /// The command as a user types it, with the `SORTIE_BENCH_*` variables that were set.
    command: String,
    /// `YYYY-MM-DD HH:MM UTC`.
    date: String,
    /// The commit measured, if git answers (see [`git_commit`]).
    commit: Option<String>,
    /// `nproc`, CPU model and the 1-minute load average when the bench started.
    machine: String,
}

impl Header {
    fn now(bench: &Bench, args: &[String]) -> Self {
        let mut env: Vec<(String, String)> = std::env::vars()
            .filter(|(k, _)| k.starts_with(ENV_PREFIX))
            .collect();
        env.sort();
        let secs = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Header {
            name: bench.name,
            about: bench.about,
            command: command_line(&env, bench.name, args),
            date: utc_date(secs),
            commit: git_commit(),
            machine: machine(),
        }
    }

    /// The whole section body for `output` (the bench's stdout).
    fn render(&self, output: &str) -> String {
        let mut s = format!("## {}\n\n{}.\n\n", self.name, capitalise(self.about));
        s.push_str(&format!("Command: `{}`  \n", self.command));
        s.push_str(&format!("Run: {}", self.date));
        if let Some(c) = &self.commit {
            s.push_str(&format!(", commit `{c}`"));
        }
        s.push_str(&format!("  \nMachine: {}\n\n", self.machine));
        s.push_str("```text\n");
        s.push_str(output.trim_end_matches('\n'));
        s.push_str("\n```\n");
        s
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// `VAR=value ... cargo xtask bench NAME ARGS...`, each word quoted if it needs it.
fn command_line(env: &[(String, String)], name: &str, args: &[String]) -> String {
    let quote = |w: &str| {
        if !w.is_empty()
            && w.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.,/=:+".contains(c))
        {
            w.to_string()
        } else {
            format!("'{}'", w.replace('\'', r"'\''"))
        }
    };
    let mut words: Vec<String> = env
        .iter()
        .map(|(k, v)| format!("{k}={}", quote(v)))
        .collect();
    words.extend(["cargo", "xtask", "bench", name].map(String::from));
    words.extend(args.iter().map(|a| quote(a)));
    words.join(" ")
}

/// The short commit hash, with `-dirty` when tracked files other than [`DOC`] differ from it
/// (the record itself changes with every run, and says nothing about the code measured).
fn git_commit() -> Option<String> {
    let git = |args: &[&str]| -> Option<String> {
        let out = Command::new("git")
            .args(args)
            .current_dir(workspace_root())
            .output()
            .ok()?;
        out.status
            .success()
            .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    let hash = git(&["rev-parse", "--short", "HEAD"]).filter(|h| !h.is_empty())?;
    let exclude = format!(":(exclude){DOC}");
    let status = git(&[
        "status",
        "--porcelain",
        "--untracked-files=no",
        "--",
        ".",
        &exclude,
    ])?;
    Some(if status.is_empty() {
        hash
    } else {
        format!("{hash}-dirty")
    })
}

/// `nproc N, CPU model, load average L at the start` from what the OS tells.
fn machine() -> String {
    let nproc = std::thread::available_parallelism().map_or(0, |n| n.get());
    let mut s = format!("nproc {nproc}");
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    });
    if let Some(cpu) = cpu {
        s.push_str(&format!(", {cpu}"));
    }
    if let Some(load) = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().map(str::to_string))
    {
        s.push_str(&format!(", load average {load} at the start"));
    }
    s
}

/// `YYYY-MM-DD HH:MM UTC` for seconds since the Unix epoch (proleptic Gregorian calendar).
fn utc_date(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Days since 1970-01-01 to a civil date (H. Hinnant's `civil_from_days`).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02} UTC",
        rem / 3_600,
        (rem % 3_600) / 60
    )
}

/// `text` with the section of bench `name` replaced by `body`: the lines strictly between the
/// markers `<!-- bench:NAME -->` and `<!-- /bench:NAME -->`. A missing section is appended at
/// the end. An opening marker without its closing one (or the reverse, or either twice) is an
/// error, so a hand-edited file is never silently mangled.
fn replace_section(text: &str, name: &str, body: &str) -> Result<String> {
    let open = format!("<!-- bench:{name} -->");
    let close = format!("<!-- /bench:{name} -->");
    let at = |marker: &str| -> Result<Option<usize>> {
        let mut found = text
            .match_indices(marker)
            .filter(|(i, _)| *i == 0 || text.as_bytes()[i - 1] == b'\n')
            .map(|(i, _)| i);
        let first = found.next();
        if found.next().is_some() {
            bail!("{DOC}: the marker `{marker}` appears more than once");
        }
        Ok(first)
    };
    let body = body.trim_end_matches('\n');
    match (at(&open)?, at(&close)?) {
        (Some(a), Some(b)) if a < b => {
            let start = a + open.len();
            Ok(format!("{}\n{body}\n{}", &text[..start], &text[b..]))
        }
        (None, None) => {
            let mut out = text.to_string();
            if !out.is_empty() && !out.ends_with('\n') {
                out.push('\n');
            }
            if !out.is_empty() {
                out.push('\n');
            }
            out.push_str(&format!("{open}\n{body}\n{close}\n"));
            Ok(out)
        }
        _ => bail!("{DOC}: the markers `{open}` and `{close}` do not enclose a section"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC_TEXT: &str = "# Benchmarks\n\nintro\n\n<!-- bench:step -->\nold step\n<!-- /bench:step -->\n\n<!-- bench:sim -->\nold sim\n<!-- /bench:sim -->\n";

    #[test]
    fn a_section_is_replaced_and_the_rest_is_kept_byte_for_byte() {
        let new = replace_section(DOC_TEXT, "step", "new step\n").unwrap();
        assert_eq!(
            new,
            "# Benchmarks\n\nintro\n\n<!-- bench:step -->\nnew step\n<!-- /bench:step -->\n\n<!-- bench:sim -->\nold sim\n<!-- /bench:sim -->\n"
        );
        // Replacing again with the same body changes nothing.
        assert_eq!(replace_section(&new, "step", "new step").unwrap(), new);
    }

    #[test]
    fn a_missing_section_is_appended_and_an_empty_file_gets_one() {
        let new = replace_section(DOC_TEXT, "plan", "plan table").unwrap();
        assert!(new.starts_with(DOC_TEXT));
        assert!(new.ends_with("\n\n<!-- bench:plan -->\nplan table\n<!-- /bench:plan -->\n"));
        assert_eq!(
            replace_section("", "tsp", "t").unwrap(),
            "<!-- bench:tsp -->\nt\n<!-- /bench:tsp -->\n"
        );
    }

    #[test]
    fn broken_markers_are_refused() {
        assert!(replace_section("<!-- bench:step -->\nx\n", "step", "y").is_err());
        assert!(
            replace_section("<!-- /bench:step -->\n<!-- bench:step -->\n", "step", "y").is_err()
        );
        let twice = format!("{DOC_TEXT}<!-- bench:step -->\n<!-- /bench:step -->\n");
        assert!(replace_section(&twice, "step", "y").is_err());
        // A marker quoted inside a line is not a marker.
        let quoted = "see `<!-- bench:step -->` below\n";
        assert!(
            replace_section(quoted, "step", "y")
                .unwrap()
                .starts_with(quoted)
        );
    }

    #[test]
    fn dates_are_utc_civil_dates() {
        assert_eq!(utc_date(0), "1970-01-01 00:00 UTC");
        // 2000-02-29 12:34:56 UTC (a leap day of a year divisible by 400).
        assert_eq!(utc_date(951_827_696), "2000-02-29 12:34 UTC");
        // 2026-12-18 22:40 UTC.
        assert_eq!(utc_date(1_797_633_600), "2026-12-18 22:40 UTC");
    }

    #[test]
    fn the_command_names_the_bench_variables_and_quotes_what_needs_it() {
        let env = vec![
            ("SORTIE_BENCH_LIMITS".to_string(), "1,10".to_string()),
            ("SORTIE_BENCH_MAP".to_string(), "my map.osm".to_string()),
        ];
        assert_eq!(
            command_line(&env, "tsp", &["--x".to_string()]),
            "SORTIE_BENCH_LIMITS=1,10 SORTIE_BENCH_MAP='my map.osm' cargo xtask bench tsp --x"
        );
        assert_eq!(command_line(&[], "step", &[]), "cargo xtask bench step");
    }

    #[test]
    fn every_bench_has_a_distinct_name_and_none_is_a_subcommand() {
        for (i, a) in BENCHES.iter().enumerate() {
            assert!(!["all", "list"].contains(&a.name));
            assert!(BENCHES[i + 1..].iter().all(|b| b.name != a.name));
        }
    }
}
