//! Output folders that lose nothing. downwash writes into a folder only when it is new, empty,
//! or holds nothing but what downwash wrote there before: every run lists the files it leaves
//! in `DIR/.downwash-files` (paths relative to `DIR`, one per line), and a folder holding any
//! other file is refused, naming it, unless the user forces it (`--force`). The files a run
//! keeps open while it works (the sweep's store and SQLite's side files) count as downwash's
//! before the list is written, so a killed run can be resumed.
//!
//! Decision where the issue is silent: a forced run lists the foreign files too (the user has
//! handed the folder over), and `--dump-problems` folders are not checked (they are scratch).
//!
//! **Kills.** A long run ([`Manifest`]) lists each file in the manifest before it writes it,
//! and writes the manifest itself atomically (a temporary file renamed over it), so a kill at
//! any moment leaves only files the manifest lists: a half-written output is downwash's, and
//! the resumed run writes it again.
//!
//! **One run per folder.** [`Lock`] holds an exclusive lock on `DIR/.downwash-lock` for as
//! long as a run writes there (the operating system's advisory lock: it ends with the process,
//! however that ends). A second run on the folder is refused, naming the process that holds
//! it, which the lock file records.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The list of what downwash wrote in a folder.
pub const MANIFEST: &str = ".downwash-files";

/// The manifest being written (renamed over [`MANIFEST`] once whole).
const MANIFEST_NEXT: &str = ".downwash-files.next";

/// The lock file of a folder a run is writing ([`Lock`]).
pub const LOCK: &str = ".downwash-lock";

/// Why a folder cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("holds {}, which downwash did not write", .0.display())]
    Foreign(PathBuf),
    #[error("is in use by another downwash run ({0}): wait for it to end, or stop it")]
    Locked(String),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Every file under `folder` (relative paths, sorted), the manifest and the lock left out.
fn files(folder: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let mut pending = vec![PathBuf::new()];
    while let Some(relative) = pending.pop() {
        for entry in std::fs::read_dir(folder.join(&relative))? {
            let entry = entry?;
            let path = relative.join(entry.file_name());
            if entry.file_type()?.is_dir() {
                pending.push(path);
            } else if ![MANIFEST, MANIFEST_NEXT, LOCK]
                .iter()
                .any(|own| path == Path::new(own))
            {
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
    write_manifest(folder, &files(folder)?.into_iter().collect())
}

/// Writes `listed` as `folder`'s manifest, whole or not at all.
fn write_manifest(folder: &Path, listed: &BTreeSet<PathBuf>) -> std::io::Result<()> {
    let mut text = String::new();
    for file in listed {
        text.push_str(&file.to_string_lossy());
        text.push('\n');
    }
    let next = folder.join(MANIFEST_NEXT);
    std::fs::write(&next, text)?;
    std::fs::rename(&next, folder.join(MANIFEST))
}

/// A folder's manifest while a run writes there: each file is listed before it is written.
pub struct Manifest {
    folder: PathBuf,
    listed: BTreeSet<PathBuf>,
}

impl Manifest {
    /// The manifest of `folder` as it stands (a claimed folder), with `working` (the files a
    /// run keeps open, its store) listed.
    pub fn open(folder: &Path, working: &[&str]) -> std::io::Result<Self> {
        let mut listed = listed(folder)?;
        listed.extend(working.iter().map(PathBuf::from));
        let manifest = Self {
            folder: folder.to_path_buf(),
            listed,
        };
        write_manifest(&manifest.folder, &manifest.listed)?;
        Ok(manifest)
    }

    /// Lists `files` (relative to the folder) before they are written.
    pub fn announce<P: AsRef<Path>>(&mut self, files: &[P]) -> std::io::Result<()> {
        let before = self.listed.len();
        self.listed
            .extend(files.iter().map(|f| f.as_ref().to_path_buf()));
        if self.listed.len() == before {
            return Ok(());
        }
        write_manifest(&self.folder, &self.listed)
    }

    /// Writes `bytes` to `relative` in the folder, listed first.
    pub fn write(&mut self, relative: &str, bytes: impl AsRef<[u8]>) -> std::io::Result<()> {
        self.announce(&[relative])?;
        let path = self.folder.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(path, bytes)
    }
}

/// The exclusive lock of a folder a run writes ([`LOCK`]); released when dropped, or when the
/// process ends.
#[derive(Debug)]
pub struct Lock {
    _file: std::fs::File,
    /// False where the folder's file system has no locks (a cluster's parallel file system
    /// mounted without them): the run goes on unguarded, and its caller says so.
    pub held: bool,
}

impl Lock {
    /// Locks `folder` (created if needed) for this process, describing it as `what` (the
    /// command) in the lock file; refused while another run holds it.
    pub fn acquire(folder: &Path, what: &str) -> Result<Self, FolderError> {
        use std::io::{Read, Seek, Write};
        std::fs::create_dir_all(folder)?;
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(folder.join(LOCK))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                return Ok(Self {
                    _file: file,
                    held: false,
                });
            }
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                file.read_to_string(&mut holder)?;
                let holder = holder.trim();
                return Err(FolderError::Locked(if holder.is_empty() {
                    "a process that has not said which".into()
                } else {
                    holder.to_string()
                }));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(e.into()),
        }
        file.set_len(0)?;
        file.rewind()?;
        write!(file, "process {}: {what}", std::process::id())?;
        file.flush()?;
        Ok(Self {
            _file: file,
            held: true,
        })
    }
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
    fn a_second_run_on_a_locked_folder_is_refused_naming_the_first() {
        let dir = scratch("lock");
        let held = Lock::acquire(&dir, "downwash sweep a.toml").unwrap();
        let error = Lock::acquire(&dir, "downwash sweep b.toml")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains(&format!(
                "process {}: downwash sweep a.toml",
                std::process::id()
            )),
            "{error}"
        );
        drop(held);
        Lock::acquire(&dir, "downwash sweep b.toml").unwrap();
        // The lock file is downwash's own: no foreign file.
        claim(&dir, &[], false).unwrap();
    }

    #[test]
    fn a_file_is_listed_before_it_is_written() {
        let dir = scratch("announce");
        claim(&dir, &[], false).unwrap();
        let mut manifest = Manifest::open(&dir, &["results.sqlite"]).unwrap();
        manifest.announce(&["results.csv"]).unwrap();
        // Killed here: results.csv is listed, not yet written, and the folder is still ours.
        assert!(listed(&dir).unwrap().contains(Path::new("results.csv")));
        std::fs::write(dir.join("results.csv"), "half").unwrap();
        std::fs::write(dir.join("results.sqlite"), "").unwrap();
        claim(&dir, &[], false).unwrap();
        manifest.write("nets/fp1.csv", "a\n").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("nets/fp1.csv")).unwrap(),
            "a\n"
        );
        assert!(!dir.join(MANIFEST_NEXT).exists());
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
