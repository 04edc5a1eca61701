//! Output folders owned by a marker, shared by `sortie plan`, `sortie roadmap`, `sortie demo`
//! and the single-file outputs of `sortie simulate`.
//!
//! A command writes only into a folder it owns: one that did not exist (it creates it), one
//! that was empty, or one that carries its marker file `.sortie-<command>` (written when the
//! folder is claimed) and holds nothing but the command's own files. Anything else — a folder
//! of the user's, even one that holds only a `report.json` — is refused before any work is
//! done, unless the user passes `--force`; then only the command's own file names are written
//! and nothing else in the folder is removed. The folder is claimed (checked, created, marked)
//! before the work starts, so an unusable `--out` fails at once; files are written at the end,
//! each to a temporary name and renamed into place. An input file is never an output.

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

/// The command that owns an output folder and the names it writes there.
#[derive(Debug, Clone, Copy)]
pub struct Owner {
    /// The subcommand (`plan`, `roadmap`, `demo`); its marker is `.sortie-<command>`.
    pub command: &'static str,
    /// Whether a file name is one the command writes (its marker need not be included).
    pub ours: fn(&str) -> bool,
}

/// `sortie plan`'s folders.
pub const PLAN: Owner = Owner {
    command: "plan",
    ours: is_plan_file,
};

impl Owner {
    /// The marker file's name.
    pub fn marker(&self) -> String {
        format!(".sortie-{}", self.command)
    }

    fn owns(&self, name: &str) -> bool {
        name == self.marker() || (self.ours)(name)
    }
}

/// An output that cannot be used, naming the folder or file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The path exists and is not a directory.
    #[error("output {0} exists and is not a directory")]
    NotADirectory(PathBuf),
    /// A non-empty folder without the command's marker.
    #[error(
        "output folder {dir} was not created by `sortie {command}` (no {marker} marker) and is \
         not empty ({names}); refusing to write there: choose another --out, empty it, or pass \
         --force to write the {command} files into it anyway"
    )]
    NotOurs {
        /// The folder.
        dir: PathBuf,
        /// The command.
        command: &'static str,
        /// Its marker.
        marker: String,
        /// Up to five names found there.
        names: String,
    },
    /// The command's own folder, holding files the command does not write.
    #[error(
        "output folder {dir} holds files `sortie {command}` did not write ({names}); refusing \
         to write there: choose another --out, move them away, or pass --force"
    )]
    Foreign {
        /// The folder.
        dir: PathBuf,
        /// The command.
        command: &'static str,
        /// Up to five foreign names.
        names: String,
    },
    /// An input would be overwritten.
    #[error(
        "{flag} {} is also the output {}: an input is never overwritten; choose another output",
        input.display(),
        output.display()
    )]
    InputIsOutput {
        /// The option (or argument) that names the input.
        flag: String,
        /// The input as given.
        input: PathBuf,
        /// The output it would be.
        output: PathBuf,
    },
    /// The folder cannot be created.
    #[error("cannot create the output folder {path}")]
    Create {
        /// The folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The folder cannot be listed.
    #[error("cannot list the output folder {path}")]
    List {
        /// The folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file cannot be written.
    #[error("cannot write {path}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A stale file of an earlier run cannot be removed.
    #[error("cannot remove the stale {path}")]
    Remove {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// A folder the command may write into (see the module docs).
#[derive(Debug)]
pub struct OutputDir {
    dir: PathBuf,
    owner: Owner,
    /// Owned through the marker (else written into under `--force`).
    marked: bool,
    /// Created by [`OutputDir::claim`].
    created: bool,
    /// `--force`: foreign files in the folder are left alone, not refused.
    force: bool,
}

/// Names in `dir` that `keep` refuses, sorted, as `a, b, c and k more`; empty when none.
fn names_not(dir: &Path, keep: &dyn Fn(&str, bool) -> bool) -> Result<String, OutputError> {
    let list = |source| OutputError::List {
        path: dir.to_path_buf(),
        source,
    };
    let mut found: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(list)? {
        let entry = entry.map_err(list)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        if !keep(&name, is_file) {
            found.push(name);
        }
    }
    found.sort();
    let more = found.len().saturating_sub(5);
    let mut names = found.into_iter().take(5).collect::<Vec<_>>().join(", ");
    if more > 0 {
        names.push_str(&format!(" and {more} more"));
    }
    Ok(names)
}

/// Where `path` is (or would be, for a file not yet there): canonical when it can be resolved.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match (std::fs::canonicalize(parent), path.file_name()) {
        (Ok(p), Some(name)) => p.join(name),
        _ => path.to_path_buf(),
    }
}

/// Refuses an output file that is one of the inputs (`(flag, path)`), comparing canonical
/// paths, so `simulate B.sortie --trace ./B.sortie --force` cannot replace its own input.
pub fn check_not_input(output: &Path, inputs: &[(&str, &Path)]) -> Result<(), OutputError> {
    let out = resolved(output);
    for (flag, input) in inputs {
        if resolved(input) == out {
            return Err(OutputError::InputIsOutput {
                flag: (*flag).to_string(),
                input: input.to_path_buf(),
                output: output.to_path_buf(),
            });
        }
    }
    Ok(())
}

impl OutputDir {
    /// Checks `dir` for `owner` and claims it before any work: refuses an input that would be
    /// overwritten (an input in the folder under one of the command's file names), a
    /// non-empty folder without the marker and a marked folder with foreign files (both
    /// unless `force`); creates the folder if needed and writes the marker (not into a foreign
    /// folder written under `force`).
    pub fn claim(
        dir: &Path,
        owner: Owner,
        force: bool,
        inputs: &[(&str, &Path)],
    ) -> Result<OutputDir, OutputError> {
        let exists = match std::fs::metadata(dir) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
            Err(source) => {
                return Err(OutputError::Create {
                    path: dir.to_path_buf(),
                    source,
                });
            }
            Ok(m) if !m.is_dir() => return Err(OutputError::NotADirectory(dir.to_path_buf())),
            Ok(_) => true,
        };
        if exists {
            let canonical = resolved(dir);
            for (flag, input) in inputs {
                let p = resolved(input);
                let inside = p.parent() == Some(canonical.as_path());
                let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
                if inside && name.is_some_and(|n| owner.owns(&n)) {
                    return Err(OutputError::InputIsOutput {
                        flag: (*flag).to_string(),
                        input: input.to_path_buf(),
                        output: dir.join(p.file_name().unwrap_or_default()),
                    });
                }
            }
        }
        let mut out = OutputDir {
            dir: dir.to_path_buf(),
            owner,
            marked: true,
            created: !exists,
            force,
        };
        if exists {
            let marker = owner.marker();
            let marked = dir.join(&marker).is_file();
            let others = names_not(dir, &|_, _| false)?;
            if !marked && !others.is_empty() {
                if !force {
                    return Err(OutputError::NotOurs {
                        dir: dir.to_path_buf(),
                        command: owner.command,
                        marker,
                        names: others,
                    });
                }
                out.marked = false;
                return Ok(out);
            }
            out.check_foreign()?;
        } else {
            std::fs::create_dir_all(dir).map_err(|source| OutputError::Create {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        let marker = dir.join(owner.marker());
        let text = format!(
            "written by `sortie {}`, which writes into this folder only while this file is \
             here; safe to delete\n",
            owner.command
        );
        std::fs::write(&marker, text).map_err(|source| OutputError::Write {
            path: marker,
            source,
        })?;
        Ok(out)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    fn check_foreign(&self) -> Result<(), OutputError> {
        if self.force || !self.marked {
            return Ok(());
        }
        let owner = self.owner;
        let foreign = names_not(&self.dir, &|n, is_file| is_file && owner.owns(n))?;
        if foreign.is_empty() {
            return Ok(());
        }
        Err(OutputError::Foreign {
            dir: self.dir.clone(),
            command: owner.command,
            names: foreign,
        })
    }

    /// Writes `files` (name, bytes), each via a temporary file and a rename. In an owned
    /// folder, files of an earlier run that this one does not write (e.g. a `vehicle-5.sortie`
    /// from a bigger fleet) are removed first; in a folder written under `--force`, nothing
    /// but `files` is touched.
    pub fn write(&self, files: &[(String, Vec<u8>)]) -> Result<(), OutputError> {
        // Checked when claimed; checked again in case files appeared meanwhile.
        self.check_foreign()?;
        let dir = &self.dir;
        if self.marked {
            let keep: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
            let marker = self.owner.marker();
            let list = |source| OutputError::List {
                path: dir.clone(),
                source,
            };
            for entry in std::fs::read_dir(dir).map_err(list)? {
                let entry = entry.map_err(list)?;
                let name = entry.file_name().to_string_lossy().into_owned();
                let stale = (self.owner.ours)(&name)
                    && is_plan_file(&name)
                    && name != marker
                    && !keep.contains(&name.as_str());
                if stale {
                    let path = entry.path();
                    std::fs::remove_file(&path)
                        .map_err(|source| OutputError::Remove { path, source })?;
                }
            }
        }
        for (name, bytes) in files {
            let path = dir.join(name);
            let tmp = dir.join(format!(".{name}.sortie-tmp-{}", std::process::id()));
            std::fs::write(&tmp, bytes).map_err(|source| OutputError::Write {
                path: tmp.clone(),
                source,
            })?;
            if let Err(source) = std::fs::rename(&tmp, &path) {
                let _ = std::fs::remove_file(&tmp);
                return Err(OutputError::Write { path, source });
            }
        }
        Ok(())
    }

    /// [`OutputDir::claim`]s `dir`, runs `work` in it, and [`OutputDir::abandon`]s the folder
    /// if the work fails: what `plan`, `roadmap` and `demo` do with their output.
    pub fn claim_for<T, E: From<OutputError>>(
        dir: &Path,
        owner: Owner,
        force: bool,
        inputs: &[(&str, &Path)],
        work: impl FnOnce(&OutputDir) -> Result<T, E>,
    ) -> Result<T, E> {
        let out = Self::claim(dir, owner, force, inputs)?;
        let result = work(&out);
        if result.is_err() {
            out.abandon();
        }
        result
    }

    /// Gives the folder up after a failed run: a folder [`OutputDir::claim`] created is removed
    /// again when it holds nothing but the marker; otherwise it is left as it is.
    pub fn abandon(self) {
        if self.created {
            let _ = std::fs::remove_file(self.dir.join(self.owner.marker()));
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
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

    fn temp(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sortie-out-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_folder_is_written_only_when_ours_or_forced() {
        let dir = temp("owned");
        let out = OutputDir::claim(&dir, PLAN, false, &[]).unwrap();
        assert!(dir.join(".sortie-plan").is_file());
        out.write(&[("report.json".into(), b"{}".to_vec())])
            .unwrap();
        // Rewriting our own files is fine and drops stale ones.
        std::fs::write(dir.join("vehicle-9.sortie"), b"old").unwrap();
        let out = OutputDir::claim(&dir, PLAN, false, &[]).unwrap();
        out.write(&[("report.json".into(), b"{1}".to_vec())])
            .unwrap();
        assert!(!dir.join("vehicle-9.sortie").exists());
        // A foreign file in our folder is refused and left alone.
        std::fs::write(dir.join("mine.txt"), b"precious").unwrap();
        let e = OutputDir::claim(&dir, PLAN, false, &[]).unwrap_err();
        assert!(e.to_string().contains("mine.txt"), "{e}");
        assert_eq!(std::fs::read(dir.join("report.json")).unwrap(), b"{1}");
        let _ = std::fs::remove_dir_all(&dir);

        // A folder of the user's holding only a `report.json` is not ours.
        let user = temp("user");
        std::fs::create_dir_all(&user).unwrap();
        std::fs::write(user.join("report.json"), b"mine").unwrap();
        let e = OutputDir::claim(&user, PLAN, false, &[]).unwrap_err();
        assert!(matches!(e, OutputError::NotOurs { .. }), "{e}");
        assert!(e.to_string().contains("--force"), "{e}");
        // Forced: our names are written, nothing else is touched, no marker is left.
        std::fs::write(user.join("vehicle-7.sortie"), b"the user's").unwrap();
        let out = OutputDir::claim(&user, PLAN, true, &[]).unwrap();
        out.write(&[("report.json".into(), b"{2}".to_vec())])
            .unwrap();
        assert_eq!(std::fs::read(user.join("report.json")).unwrap(), b"{2}");
        assert_eq!(
            std::fs::read(user.join("vehicle-7.sortie")).unwrap(),
            b"the user's"
        );
        assert!(!user.join(".sortie-plan").exists());
        let _ = std::fs::remove_dir_all(&user);
    }

    #[test]
    fn inputs_are_never_outputs_and_an_abandoned_new_folder_goes() {
        let dir = temp("inputs");
        let out = OutputDir::claim(&dir, PLAN, false, &[]).unwrap();
        out.write(&[("plan.geojson".into(), b"{}".to_vec())])
            .unwrap();
        let map = dir.join("plan.geojson");
        let e = OutputDir::claim(&dir, PLAN, true, &[("--map", &map)]).unwrap_err();
        assert!(matches!(e, OutputError::InputIsOutput { .. }), "{e}");
        let e = check_not_input(&dir.join("./plan.geojson"), &[("BLOB", &map)]).unwrap_err();
        assert!(e.to_string().contains("is also the output"), "{e}");
        assert!(check_not_input(&dir.join("other.geojson"), &[("BLOB", &map)]).is_ok());
        let _ = std::fs::remove_dir_all(&dir);

        let fresh = temp("fresh");
        OutputDir::claim(&fresh, PLAN, false, &[])
            .unwrap()
            .abandon();
        assert!(!fresh.exists());
    }
}
