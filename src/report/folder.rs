//! Output folders that lose nothing. downwash writes into a folder only when it is new, empty,
//! or holds nothing but what downwash wrote there before: every run lists the files it leaves
//! in `DIR/.downwash-files` (paths relative to `DIR`, one per line), and a folder holding any
//! other file is refused, naming it, unless the user forces it (`--force`). The files a run
//! keeps open while it works (the sweep's store and SQLite's side files) count as downwash's
//! before the list is written, so a killed run can be resumed.
//!
//! Decision where the issue is silent: a forced run lists the foreign files too (the user has
//! handed the folder over), and `--dump-problems` folders are not checked (they are scratch).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The list of what downwash wrote in a folder.
pub const MANIFEST: &str = ".downwash-files";

/// Why a folder cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("holds {}, which downwash did not write", .0.display())]
    Foreign(PathBuf),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Every file under `folder` (relative paths, sorted), the manifest left out.
fn files(folder: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let mut pending = vec![PathBuf::new()];
    while let Some(relative) = pending.pop() {
        for entry in std::fs::read_dir(folder.join(&relative))? {
            let entry = entry?;
            let path = relative.join(entry.file_name());
            if entry.file_type()?.is_dir() {
                pending.push(path);
            } else if path != Path::new(MANIFEST) {
                found.push(path);
            }
        }
    }
    found.sort();
    Ok(found)
}

/// What the manifest of `folder` lists (nothing when it has none).
fn listed(folder: &Path) -> std::io::Result<BTreeSet<PathBuf>> {
    match std::fs::read_to_string(folder.join(MANIFEST)) {
        Ok(text) => Ok(text.lines().map(PathBuf::from).collect()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(BTreeSet::new()),
        Err(e) => Err(e),
    }
}

/// Creates `folder` if needed and checks that it holds only files downwash wrote (those in its
/// manifest, or named in `working`, the files of a run in progress); `force` skips the check.
pub fn claim(folder: &Path, working: &[&str], force: bool) -> Result<(), FolderError> {
    std::fs::create_dir_all(folder)?;
    if force {
        return Ok(());
    }
    let listed = listed(folder)?;
    let foreign = files(folder)?
        .into_iter()
        .find(|f| !listed.contains(f) && !working.iter().any(|w| Path::new(w) == f));
    match foreign {
        Some(file) => Err(FolderError::Foreign(folder.join(file))),
        None => Ok(()),
    }
}

/// Lists every file now under `folder` as downwash's (at the end of a run that claimed it).
pub fn record(folder: &Path) -> std::io::Result<()> {
    let mut text = String::new();
    for file in files(folder)? {
        text.push_str(&file.to_string_lossy());
        text.push('\n');
    }
    std::fs::write(folder.join(MANIFEST), text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("downwash-folder-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_new_folder_and_downwash_s_own_files_are_accepted() {
        let dir = scratch("own");
        claim(&dir, &[], false).unwrap();
        std::fs::create_dir_all(dir.join("nets")).unwrap();
        std::fs::write(dir.join("results.csv"), "a\n").unwrap();
        std::fs::write(dir.join("nets/fp1.csv"), "b\n").unwrap();
        record(&dir).unwrap();
        claim(&dir, &[], false).unwrap();
        std::fs::write(dir.join("results.sqlite"), "").unwrap();
        claim(&dir, &["results.sqlite"], false).unwrap();
    }

    #[test]
    fn a_user_file_is_refused_by_name_unless_forced() {
        let dir = scratch("foreign");
        std::fs::create_dir_all(dir.join("mine")).unwrap();
        std::fs::write(dir.join("mine/results.csv"), "my data\n").unwrap();
        let error = claim(&dir, &[], false).unwrap_err().to_string();
        assert!(error.contains("mine/results.csv"), "{error}");
        claim(&dir, &[], true).unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("mine/results.csv")).unwrap(),
            "my data\n"
        );
    }
}
