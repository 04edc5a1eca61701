//! The output directory of `sortie plan` and `sortie demo`.
//!
//! A plan is written only into a directory that does not exist, is empty, or holds nothing but
//! files a previous plan wrote (the names below). Anything else there is refused before any work
//! is done, so nothing of the user's is ever overwritten. Files are written to a temporary name
//! and renamed into place.

use std::path::{Path, PathBuf};

/// Whether `name` is a file `sortie plan` writes.
pub fn is_plan_file(name: &str) -> bool {
    const FIXED: [&str; 6] = [
        "plan.geojson",
        "plan.kml",
        "report.json",
        "timings.json",
        "summary.txt",
        ".sortie-plan",
    ];
    if FIXED.contains(&name) {
        return true;
    }
    let numbered = |prefix: &str, suffix: &str| {
        name.strip_prefix(prefix)
            .and_then(|r| r.strip_suffix(suffix))
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    };
    numbered("vehicle-", ".sortie") || (name.starts_with("fig") && name.ends_with(".svg"))
}

/// An output directory that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The path exists and is not a directory.
    #[error("output {0} exists and is not a directory")]
    NotADirectory(PathBuf),
    /// The directory holds files that are not ours.
    #[error(
        "output directory {dir} already holds files sortie did not write ({names}); \
         refusing to write there: choose another --out or empty it"
    )]
    Foreign {
        /// The directory.
        dir: PathBuf,
        /// Up to five foreign names.
        names: String,
    },
    /// An I/O error, with the path.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Checks that `dir` may be written by a plan; `allowed` says which names count as ours.
pub fn check_dir(dir: &Path, allowed: &dyn Fn(&str) -> bool) -> Result<(), OutputError> {
    match std::fs::metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io(dir)(e)),
        Ok(m) if !m.is_dir() => return Err(OutputError::NotADirectory(dir.to_path_buf())),
        Ok(_) => {}
    }
    let mut foreign: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let entry = entry.map_err(io(dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        if !is_file || !allowed(&name) {
            foreign.push(name);
        }
    }
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let more = foreign.len().saturating_sub(5);
    let mut names = foreign.into_iter().take(5).collect::<Vec<_>>().join(", ");
    if more > 0 {
        names.push_str(&format!(" and {more} more"));
    }
    Err(OutputError::Foreign {
        dir: dir.to_path_buf(),
        names,
    })
}

/// Writes `files` (name, bytes) into `dir` (created if needed), each via a temporary file and a
/// rename, after removing stale plan files (e.g. a `vehicle-5.sortie` from a bigger fleet).
pub fn write_files(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), OutputError> {
    write_files_allowing(dir, files, &is_plan_file)
}

/// As [`write_files`], with `allowed` naming the files that count as ours.
pub fn write_files_allowing(
    dir: &Path,
    files: &[(String, Vec<u8>)],
    allowed: &dyn Fn(&str) -> bool,
) -> Result<(), OutputError> {
    check_dir(dir, allowed)?;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let keep: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let entry = entry.map_err(io(dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_plan_file(&name) && !keep.contains(&name.as_str()) {
            let p = entry.path();
            std::fs::remove_file(&p).map_err(io(&p))?;
        }
    }
    for (name, bytes) in files {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, bytes).map_err(io(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(io(&path))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_file_names() {
        for n in [
            "vehicle-1.sortie",
            "vehicle-16.sortie",
            "report.json",
            "fig11-routes.svg",
        ] {
            assert!(is_plan_file(n), "{n}");
        }
        for n in [
            "vehicle-.sortie",
            "vehicle-a.sortie",
            "notes.txt",
            "plan.geojson.bak",
        ] {
            assert!(!is_plan_file(n), "{n}");
        }
    }

    #[test]
    fn foreign_files_are_refused_and_left_alone() {
        let dir = std::env::temp_dir().join(format!("sortie-out-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        write_files(&dir, &[("report.json".into(), b"{}".to_vec())]).unwrap();
        // Rewriting our own files is fine and drops stale ones.
        std::fs::write(dir.join("vehicle-9.sortie"), b"old").unwrap();
        write_files(&dir, &[("report.json".into(), b"{1}".to_vec())]).unwrap();
        assert!(!dir.join("vehicle-9.sortie").exists());
        std::fs::write(dir.join("mine.txt"), b"precious").unwrap();
        let e = write_files(&dir, &[("report.json".into(), b"{2}".to_vec())]).unwrap_err();
        assert!(e.to_string().contains("mine.txt"), "{e}");
        assert_eq!(std::fs::read(dir.join("report.json")).unwrap(), b"{1}");
        assert_eq!(std::fs::read(dir.join("mine.txt")).unwrap(), b"precious");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
