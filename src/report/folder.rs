//! The results folder of a run, written so that results are never mixed.
//!
//! A run writes into a fresh temporary folder beside `--out` (`.<name>.partial-<pid>`), created for it
//! and holding nothing else, so no file in it can be a symbolic link planted in advance. When the run
//! ends well, [`ResultsFolder::commit`] records the files written in [`MARKER`] and moves the folder into
//! place; an earlier results folder is moved aside first and removed afterwards. When it fails, the
//! previous results stay exactly as they were and the partial output stays in the temporary folder,
//! which the error names.
//!
//! An existing `--out` is replaced only if this program wrote it: it must be a real folder (not a
//! symbolic link) that is empty or holds only the files its [`MARKER`] lists. Anything else is refused
//! unless `--force` is given, so a mistyped `--out` cannot delete a user's files.

use std::path::{Path, PathBuf};

use crate::report::ReportError;

/// The file in a results folder that lists, one per line, the files the run wrote.
pub const MARKER: &str = ".vdc-results";

/// A run's results folder: where it writes now, and where the results go when it succeeds.
#[derive(Debug)]
pub struct ResultsFolder {
    target: PathBuf,
    staging: PathBuf,
}

fn output_error(path: &Path, source: std::io::Error) -> ReportError {
    ReportError::Output {
        path: path.display().to_string(),
        source,
    }
}

fn refused(path: &Path, message: String) -> ReportError {
    output_error(path, std::io::Error::other(message))
}

impl ResultsFolder {
    /// Checks that `target` may be replaced (see the module documentation) and creates the temporary
    /// folder beside it.
    pub fn prepare(target: &Path, force: bool) -> Result<ResultsFolder, ReportError> {
        let name = target
            .file_name()
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| {
                refused(
                    target,
                    "give the results folder by its name (not `.`, `..` or a root)".to_string(),
                )
            })?;
        if !force {
            check_replaceable(target)?;
        } else if let Ok(meta) = std::fs::symlink_metadata(target)
            && !meta.is_dir()
        {
            return Err(refused(
                target,
                "exists and is not a folder (a file or a symbolic link); it is never replaced"
                    .to_string(),
            ));
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| output_error(&parent, e))?;
        let staging = parent.join(format!(
            ".{}.partial-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        if std::fs::symlink_metadata(&staging).is_ok() {
            // Left by an earlier run that had this process id: ours to clear (never followed).
            remove_path(&staging).map_err(|e| output_error(&staging, e))?;
        }
        std::fs::create_dir(&staging).map_err(|e| output_error(&staging, e))?;
        Ok(ResultsFolder {
            target: target.to_path_buf(),
            staging,
        })
    }

    /// Where the run writes its files.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// Where the results go.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Records the files written and moves the folder into place, replacing an earlier one.
    pub fn commit(self) -> Result<(), ReportError> {
        let mut names = Vec::new();
        for entry in std::fs::read_dir(&self.staging).map_err(|e| output_error(&self.staging, e))? {
            let entry = entry.map_err(|e| output_error(&self.staging, e))?;
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
        names.sort();
        let marker = self.staging.join(MARKER);
        let mut listing = names.join("\n");
        listing.push('\n');
        std::fs::write(&marker, listing).map_err(|e| output_error(&marker, e))?;
        let previous = std::fs::symlink_metadata(&self.target).is_ok();
        let aside = self.staging.with_file_name(format!(
            ".{}.previous-{}",
            self.target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            std::process::id()
        ));
        if previous {
            std::fs::rename(&self.target, &aside).map_err(|e| output_error(&self.target, e))?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if previous {
                let _ = std::fs::rename(&aside, &self.target);
            }
            return Err(output_error(&self.target, e));
        }
        if previous {
            remove_path(&aside).map_err(|e| output_error(&aside, e))?;
        }
        Ok(())
    }

    /// The error of a failed run, naming where its partial output is (or removing the temporary folder
    /// when the run wrote nothing). `E` is the caller's error type, which carries a [`ReportError`].
    pub fn fail<E>(self, error: E) -> E
    where
        E: From<ReportError> + std::error::Error + Send + Sync + 'static,
    {
        let empty = std::fs::read_dir(&self.staging).map_or(true, |mut d| d.next().is_none());
        if empty {
            let _ = std::fs::remove_dir(&self.staging);
            return error;
        }
        E::from(ReportError::PartialRun {
            error: Box::new(error),
            partial: self.staging.display().to_string(),
            target: self.target.display().to_string(),
        })
    }
}

/// Refuses a `target` that this program did not write: a symbolic link, a file, or a folder holding
/// anything its marker does not list.
fn check_replaceable(target: &Path) -> Result<(), ReportError> {
    let meta = match std::fs::symlink_metadata(target) {
        Ok(meta) => meta,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(output_error(target, e)),
    };
    if meta.file_type().is_symlink() {
        return Err(refused(
            target,
            "is a symbolic link; give the folder itself (links are never followed)".to_string(),
        ));
    }
    if !meta.is_dir() {
        return Err(refused(target, "exists and is not a folder".to_string()));
    }
    let listed: Vec<String> = match std::fs::read_to_string(target.join(MARKER)) {
        Ok(text) => text.lines().map(str::to_string).collect(),
        Err(_) => Vec::new(),
    };
    for entry in std::fs::read_dir(target).map_err(|e| output_error(target, e))? {
        let entry = entry.map_err(|e| output_error(target, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let file_type = entry.file_type().map_err(|e| output_error(target, e))?;
        let ours = file_type.is_file() && (name == MARKER || listed.contains(&name));
        if !ours {
            return Err(refused(
                target,
                format!(
                    "holds '{name}', which an earlier run of this program did not write; choose another folder, or pass --force to replace the folder and everything in it"
                ),
            ));
        }
    }
    Ok(())
}

/// Removes a file, a symbolic link (not its target) or a folder with everything in it.
fn remove_path(path: &Path) -> std::io::Result<()> {
    let meta = std::fs::symlink_metadata(path)?;
    if meta.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::CliError;

    struct Scratch(PathBuf);

    impl Scratch {
        fn new(name: &str) -> Scratch {
            let dir =
                std::env::temp_dir().join(format!("vdc-folder-test-{}-{name}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            Scratch(dir)
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn run_writing(target: &Path, files: &[&str], force: bool) -> Result<(), ReportError> {
        let folder = ResultsFolder::prepare(target, force)?;
        for f in files {
            std::fs::write(folder.staging().join(f), f).unwrap();
        }
        folder.commit()
    }

    #[test]
    fn a_second_run_replaces_the_first_entirely() {
        let scratch = Scratch::new("replace");
        let out = scratch.0.join("out");
        run_writing(&out, &["a.csv", "old.png"], false).unwrap();
        run_writing(&out, &["a.csv"], false).unwrap();
        let mut names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, [MARKER, "a.csv"]);
        // Nothing is left beside it.
        assert_eq!(std::fs::read_dir(&scratch.0).unwrap().count(), 1);
    }

    #[test]
    fn a_failed_run_keeps_the_previous_results_and_names_its_partial_output() {
        let scratch = Scratch::new("fail");
        let out = scratch.0.join("out");
        run_writing(&out, &["summary.json"], false).unwrap();
        let folder = ResultsFolder::prepare(&out, false).unwrap();
        std::fs::write(folder.staging().join("trajectory.csv"), "t\n").unwrap();
        let partial = folder.staging().to_path_buf();
        let e = folder.fail(CliError::Write(std::io::Error::other("boom")));
        assert_eq!(
            e.to_string(),
            format!(
                "cannot write the output: boom (the partial output is in {}; {} is unchanged)",
                partial.display(),
                out.display()
            )
        );
        assert_eq!(
            std::fs::read_to_string(out.join("summary.json")).unwrap(),
            "summary.json"
        );
        assert!(!out.join("trajectory.csv").exists());
        // A run that wrote nothing leaves nothing behind.
        let folder = ResultsFolder::prepare(&out, false).unwrap();
        let staging = folder.staging().to_path_buf();
        let _ = folder.fail(CliError::Write(std::io::Error::other("early")));
        assert!(!staging.exists());
    }

    #[test]
    fn foreign_folders_files_and_links_are_refused() {
        let scratch = Scratch::new("foreign");
        let mine = scratch.0.join("thesis");
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(mine.join("chapter1.tex"), "precious").unwrap();
        let e = run_writing(&mine, &["a.csv"], false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("holds 'chapter1.tex'") && e.contains("--force"),
            "{e}"
        );
        assert_eq!(
            std::fs::read_to_string(mine.join("chapter1.tex")).unwrap(),
            "precious"
        );
        // A results folder with an extra file in it is no longer entirely ours.
        let out = scratch.0.join("out");
        run_writing(&out, &["a.csv"], false).unwrap();
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let e = run_writing(&out, &["a.csv"], false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("holds 'notes.txt'"), "{e}");
        run_writing(&out, &["a.csv"], true).unwrap();
        assert!(!out.join("notes.txt").exists());
        let file = scratch.0.join("plain");
        std::fs::write(&file, "x").unwrap();
        let e = run_writing(&file, &[], false).unwrap_err().to_string();
        assert!(e.contains("is not a folder"), "{e}");
        let e = run_writing(&file, &[], true).unwrap_err().to_string();
        assert!(e.contains("is not a folder"), "{e}");
        #[cfg(unix)]
        {
            let link = scratch.0.join("link");
            std::os::unix::fs::symlink(&out, &link).unwrap();
            let e = run_writing(&link, &["a.csv"], false)
                .unwrap_err()
                .to_string();
            assert!(e.contains("symbolic link"), "{e}");
            let e = run_writing(&link, &["a.csv"], true)
                .unwrap_err()
                .to_string();
            assert!(e.contains("symbolic link"), "{e}");
            // A link inside a results folder is not ours either, and is never followed.
            let victim = scratch.0.join("victim.txt");
            std::fs::write(&victim, "keep").unwrap();
            std::os::unix::fs::symlink(&victim, out.join("a.csv.link")).unwrap();
            let e = run_writing(&out, &["a.csv"], false)
                .unwrap_err()
                .to_string();
            assert!(e.contains("holds 'a.csv.link'"), "{e}");
            run_writing(&out, &["a.csv"], true).unwrap();
            assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        }
    }
}
