//! Atomic file output: write to a temporary file beside the target, then rename, so that a
//! crash never leaves a half-written file that looks whole.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A failure to write an output file, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Creating, writing or renaming failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file that was being written.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// Producing the content failed (e.g. a plot could not be drawn).
    #[error("cannot produce {path}: {message}")]
    Content {
        /// The file that was being produced.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder (same file
/// system, so the rename is atomic), flushed and synced, then renamed over `path`. The parent
/// folder is created if missing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(io)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = parent.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// An output folder written as a whole: its files go into a fresh staging folder beside it
/// (`.NAME.staging-PID` in the same parent, so the same file system), and
/// [`StagedDir::commit`] renames that into place, replacing the previous folder. A process
/// killed at any moment thus leaves either the previous complete folder or the new complete
/// one, never a mix; what it leaves behind is a hidden staging (or `.NAME.old-PID`) folder
/// that the next [`StagedDir::new`] for the same target removes. Dropping an uncommitted
/// `StagedDir` (an error on the way) removes its staging folder.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Prepares a staging folder for `target`, first removing stale staging and old folders
    /// of `target` left by killed processes (on Linux, one whose process still runs is left
    /// alone). An existing `target` is replaced at the commit only if it is empty or holds
    /// `marker` (a file every complete output has, e.g. `summary.json`): a folder of other
    /// files is refused, never deleted.
    pub fn new(target: &Path, marker: &str) -> Result<Self, OutputError> {
        let io = |source| OutputError::Io {
            path: target.to_path_buf(),
            source,
        };
        if target.exists() {
            let replaceable = target.is_dir()
                && (target.join(marker).is_file()
                    || std::fs::read_dir(target)
                        .map(|mut d| d.next().is_none())
                        .unwrap_or(false));
            if !replaceable {
                return Err(io(std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    format!(
                        "exists and is not an earlier output (no {marker}); it would be \
                         replaced whole: choose another output folder or remove it"
                    ),
                )));
            }
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| n != "." && n != "..")
            .ok_or_else(|| {
                io(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "an output folder needs a name (not `.` or `..`)",
                ))
            })?;
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        std::fs::create_dir_all(&parent).map_err(io)?;
        for entry in std::fs::read_dir(&parent).map_err(io)?.flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            let pid = [".staging-", ".old-"].iter().find_map(|kind| {
                file.strip_prefix(&format!(".{name}{kind}"))
                    .filter(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
            });
            if let Some(pid) = pid {
                let alive =
                    Path::new("/proc").join(pid).exists() && pid != std::process::id().to_string();
                if !alive {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
        }
        let staging = parent.join(format!(".{name}.staging-{}", std::process::id()));
        std::fs::create_dir_all(&staging).map_err(io)?;
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// The staging folder to write the files into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Where file `p` (inside [`StagedDir::path`]) will be once committed.
    pub fn final_path(&self, p: &Path) -> PathBuf {
        p.strip_prefix(&self.staging)
            .map(|rel| self.target.join(rel))
            .unwrap_or_else(|_| p.to_path_buf())
    }

    /// Moves the staging folder into place as the target, replacing a previous one whole.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let io = |source| OutputError::Io {
            path: self.target.clone(),
            source,
        };
        let old = self.staging.with_file_name(format!(
            ".{}.old-{}",
            self.target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            std::process::id()
        ));
        let had_old = match std::fs::rename(&self.target, &old) {
            Ok(()) => true,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
            Err(e) => return Err(io(e)),
        };
        std::fs::rename(&self.staging, &self.target).map_err(io)?;
        self.committed = true;
        if had_old {
            let _ = std::fs::remove_dir_all(&old);
        }
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staged_folder_replaces_the_old_one_whole_and_stale_staging_is_removed() {
        let root = std::env::temp_dir().join(format!("multiaxle-staged-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let target = root.join("run");
        write_atomic(&target.join("old-only.csv"), b"old").unwrap();
        // A folder that is not an earlier output is refused, not replaced.
        assert!(StagedDir::new(&target, "summary.json").is_err());
        write_atomic(&target.join("summary.json"), b"{}").unwrap();
        // What a killed run leaves: a staging folder of a process that no longer runs.
        let stale = root.join(".run.staging-4294967295");
        write_atomic(&stale.join("x.csv"), b"half").unwrap();
        let staged = StagedDir::new(&target, "summary.json").unwrap();
        assert!(!stale.exists(), "stale staging removed");
        let f = staged.path().join("new.csv");
        write_atomic(&f, b"new").unwrap();
        assert_eq!(staged.final_path(&f), target.join("new.csv"));
        // Until the commit, the old folder is untouched.
        assert!(target.join("old-only.csv").exists());
        staged.commit().unwrap();
        assert!(target.join("new.csv").exists());
        assert!(
            !target.join("old-only.csv").exists(),
            "no mix of old and new"
        );
        let hidden: Vec<_> = std::fs::read_dir(&root)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "{hidden:?}");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn writes_whole_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("multiaxle-atomic-{}", std::process::id()));
        let path = dir.join("sub").join("a.csv");
        write_atomic(&path, b"x,y\n1,2\n").unwrap();
        write_atomic(&path, b"x,y\n3,4\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "x,y\n3,4\n");
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_target_names_the_file() {
        let err = write_atomic(Path::new("/proc/definitely/not/here.csv"), b"x").unwrap_err();
        assert!(err.to_string().contains("here.csv"), "{err}");
    }
}
