//! Atomic file output: write to a temporary file beside the target, then rename, so that a
//! crash never leaves a half-written file that looks whole.

use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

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
/// that the next [`StagedDir::new`] for the same target clears. Killed in
/// the instant between the commit's two renames, it leaves no target and the previous folder
/// under its hidden old name, until that next `new` moves it back. Dropping an uncommitted
/// `StagedDir` (an error on the way) removes its staging folder.
///
/// Files written with [`StagedDir::write`] (whole) or [`StagedDir::create`] (piece by
/// piece, see [`StagedFile`]) are plain files of the staging folder (no temporary file and
/// rename each: nobody sees the staging folder, and the folder rename is the atomic step).
/// Each one's last sync to the disk starts on a thread of its own as soon as it is complete
/// (a piece-by-piece file also starts syncs as it grows), so that the syncs overlap each
/// other and the work that produces the next files; [`StagedDir::commit`] waits for them all
/// and for a sync of the staging folder before the rename, then syncs the parent folder, and
/// refuses to commit while a created file has not been handed back. When `commit` returns,
/// the new folder and every file in it are on the disk.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
    /// The syncs under way of the files written or finished, each with the final path of
    /// its file (for the error message).
    syncs: Mutex<Vec<(PathBuf, PendingSync)>>,
    /// Files created and not yet finished (their final paths): the commit cannot vouch for
    /// them.
    open_files: Mutex<Vec<PathBuf>>,
}

/// A file's sync to the disk, running on its own thread.
type PendingSync = std::thread::JoinHandle<std::io::Result<()>>;

/// Starts `sync` on a thread of its own; `None` if no thread can be started (the caller
/// then syncs in place, or leaves it to a later sync).
fn start_sync(sync: impl FnOnce() -> std::io::Result<()> + Send + 'static) -> Option<PendingSync> {
    std::thread::Builder::new()
        .name("output-sync".into())
        .spawn(sync)
        .ok()
}

/// Waits for a sync [`start_sync`] started; a panic of its thread is an error.
fn wait(sync: PendingSync) -> std::io::Result<()> {
    sync.join()
        .unwrap_or_else(|_| Err(std::io::Error::other("the sync thread panicked")))
}

impl StagedDir {
    /// Prepares a staging folder for `target`, first clearing what killed processes left
    /// beside it (see `recover_stale`), then checking that an existing `target` may be
    /// replaced at the commit: only if it is empty or holds `marker` (a file every complete
    /// output has, e.g. `summary.json`); a folder of other files is refused, never deleted.
    /// One `StagedDir` per target and process at a time: a second one for the same target
    /// would take over the first one's staging folder.
    pub fn new(target: &Path, marker: &str) -> Result<Self, OutputError> {
        let io = |source| OutputError::Io {
            path: target.to_path_buf(),
            source,
        };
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
        // Only a folder target can be recovered or replaced; a file is refused below.
        if !target.exists() || target.is_dir() {
            recover_stale(target, &parent, &name).map_err(io)?;
        }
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
        let staging = parent.join(format!(".{name}.staging-{}", std::process::id()));
        std::fs::create_dir_all(&staging).map_err(io)?;
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            committed: false,
            syncs: Mutex::new(Vec::new()),
            open_files: Mutex::new(Vec::new()),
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

    /// Writes `bytes` as the file `name` of the folder and starts its sync to the disk in
    /// the background; returns where the file will be once committed. `name` is a plain file
    /// name (one component, no `..`, not absolute), so that nothing lands outside the folder;
    /// a name already written is refused rather than overwritten. The file is not synced
    /// when this returns: [`StagedDir::commit`] waits for it. May be called from several
    /// threads at once.
    pub fn write(&self, name: impl AsRef<Path>, bytes: &[u8]) -> Result<PathBuf, OutputError> {
        let mut file = self.create(name)?;
        file.append(bytes)?;
        self.finish(file)
    }

    /// Creates the file `name` of the folder to be written piece by piece ([`StagedFile`]),
    /// e.g. a table whose rows come while a run goes on; [`StagedDir::finish`] hands it back.
    /// `name` as for [`StagedDir::write`].
    pub fn create(&self, name: impl AsRef<Path>) -> Result<StagedFile, OutputError> {
        let name = name.as_ref();
        let final_path = self.target.join(name);
        let mut parts = name.components();
        if !matches!(
            (parts.next(), parts.next()),
            (Some(Component::Normal(_)), None)
        ) {
            return Err(OutputError::Io {
                path: final_path,
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "an output file of a folder needs a plain file name",
                ),
            });
        }
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(self.staging.join(name))
        {
            Ok(file) => {
                self.open_files
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(final_path.clone());
                Ok(StagedFile {
                    file,
                    final_path,
                    unsynced_bytes: 0,
                    sync: None,
                    syncs_started: 0,
                })
            }
            Err(source) => Err(OutputError::Io {
                path: final_path,
                source,
            }),
        }
    }

    /// Ends a file made with [`StagedDir::create`]: starts its last sync in the background
    /// and returns where the file will be once committed. [`StagedDir::commit`] waits for
    /// this sync and for any the file still has under way.
    pub fn finish(&self, file: StagedFile) -> Result<PathBuf, OutputError> {
        let StagedFile {
            file,
            final_path,
            sync,
            ..
        } = file;
        let io = |source| OutputError::Io {
            path: final_path.clone(),
            source,
        };
        let mut open = self.open_files.lock().unwrap_or_else(|e| e.into_inner());
        let Some(index) = open.iter().position(|p| *p == final_path) else {
            return Err(io(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a file of this output folder (made by another one's `create`)",
            )));
        };
        let handle = file
            .try_clone()
            .ok()
            .and_then(|f| start_sync(move || f.sync_all()));
        // Without a thread the sync is done here (a failure leaves the file open, so that the
        // commit refuses it too).
        let last = match handle {
            Some(handle) => Some(handle),
            None => {
                file.sync_all().map_err(io)?;
                None
            }
        };
        open.swap_remove(index);
        drop(open);
        let mut syncs = self.syncs.lock().unwrap_or_else(|e| e.into_inner());
        for pending in [sync, last].into_iter().flatten() {
            syncs.push((final_path.clone(), pending));
        }
        Ok(final_path)
    }

    /// Syncs under way (started and not yet waited for by the commit).
    #[cfg(test)]
    fn pending_syncs(&self) -> usize {
        self.syncs.lock().map(|s| s.len()).unwrap_or(0)
    }

    /// Moves the staging folder into place as the target, replacing a previous one whole,
    /// once its files and the folder itself are on the disk; returns after the parent folder
    /// (which holds the new name) is synced too, so the new folder survives a crash from
    /// then on. A file whose sync failed fails the commit, naming the file, and the previous
    /// folder stays. A failed sync of the parent folder is reported too, though the rename
    /// has happened by then: the new folder is in place and complete, only its name may not
    /// survive a crash, which an error (not a silent success) is the honest report of.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let io = |source| OutputError::Io {
            path: self.target.clone(),
            source,
        };
        let open = std::mem::take(&mut *self.open_files.lock().unwrap_or_else(|e| e.into_inner()));
        if let Some(first) = open.first() {
            return Err(OutputError::Io {
                path: first.clone(),
                source: std::io::Error::other(format!(
                    "created but not finished ({} such file(s) in the folder): the folder is \
                     not committed",
                    open.len()
                )),
            });
        }
        // The staging folder's own entries sync alongside the files' data.
        let staging = self.staging.clone();
        let folder_sync = start_sync(move || sync_dir(&staging));
        let pending = std::mem::take(&mut *self.syncs.lock().unwrap_or_else(|e| e.into_inner()));
        for (path, handle) in pending {
            wait(handle).map_err(|source| OutputError::Io { path, source })?;
        }
        match folder_sync {
            Some(handle) => wait(handle),
            None => sync_dir(&self.staging),
        }
        .map_err(io)?;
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
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            // The previous output back into place: a failed commit leaves it as it was.
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(io(e));
        }
        self.committed = true;
        let parent = self
            .target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let synced = sync_dir(parent);
        if had_old {
            let _ = std::fs::remove_dir_all(&old);
        }
        synced.map_err(io)?;
        Ok(self.target.clone())
    }
}

/// Clears the hidden folders of `target` (named `name`, in `parent`) that killed processes
/// left: `.NAME.staging-PID` and `.NAME.old-PID` of a process that no longer runs (on Linux,
/// by `/proc`; elsewhere every such folder counts as stale, and so does one of this very
/// process, whose PID a dead process may have had before a restart). A staging folder and
/// an old folder of the same dead PID while `target` is missing are a commit killed between
/// its two renames: the old folder is the previous complete output and is moved back into
/// place (if several commits were killed so, the one renamed last, by its change time).
/// Everything else stale is removed. An old folder without its staging partner is never
/// restored: it may be one whose removal was cut short, or an output the user deleted.
pub(crate) fn recover_stale(target: &Path, parent: &Path, name: &str) -> std::io::Result<()> {
    let mut staging_pids = Vec::new();
    let mut old = Vec::new();
    for entry in std::fs::read_dir(parent)?.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        for (kind, list) in [(".staging-", &mut staging_pids), (".old-", &mut old)] {
            let pid = file
                .strip_prefix(&format!(".{name}{kind}"))
                .filter(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()));
            if let Some(pid) = pid {
                let alive =
                    Path::new("/proc").join(pid).exists() && pid != std::process::id().to_string();
                if !alive {
                    list.push((pid.to_string(), entry.path()));
                }
            }
        }
    }
    let staging_pids: Vec<String> = staging_pids
        .into_iter()
        .map(|(pid, path)| {
            let _ = std::fs::remove_dir_all(path);
            pid
        })
        .collect();
    let mut restorable: Vec<(i128, PathBuf)> = Vec::new();
    for (pid, path) in old {
        if !target.exists() && staging_pids.contains(&pid) {
            restorable.push((change_time_ns(&path), path));
        } else {
            let _ = std::fs::remove_dir_all(path);
        }
    }
    restorable.sort();
    if let Some((_, newest)) = restorable.pop() {
        match std::fs::rename(&newest, target) {
            Ok(()) => {}
            // Another process restored or committed first: its folder stands.
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound
                        | std::io::ErrorKind::AlreadyExists
                        | std::io::ErrorKind::DirectoryNotEmpty
                ) => {}
            Err(e) => return Err(e),
        }
    }
    for (_, path) in restorable {
        let _ = std::fs::remove_dir_all(path);
    }
    Ok(())
}

/// When `path`'s inode last changed \[ns since the epoch\] (a rename changes it), or its
/// modification time where there is no change time; 0 if unknown.
fn change_time_ns(path: &Path) -> i128 {
    let Ok(meta) = std::fs::metadata(path) else {
        return 0;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        i128::from(meta.ctime()) * 1_000_000_000 + i128::from(meta.ctime_nsec())
    }
    #[cfg(not(unix))]
    {
        meta.modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_nanos() as i128)
    }
}

/// Syncs a folder's entries (names created, renamed or removed in it) to the disk. Where
/// folders cannot be opened or synced as files (not on Unix), there is nothing to do.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    if cfg!(unix) {
        std::fs::File::open(dir)?.sync_all()
    } else {
        Ok(())
    }
}

/// A file of a [`StagedDir`] written piece by piece ([`StagedDir::create`]). Every
/// [`SYNC_EVERY_BYTES`] appended with [`StagedFile::write_all`], a sync of what is written so
/// far starts on a thread of its own (one at a time), so that a file written during a long
/// computation is mostly on the disk when the computation ends and the commit waits for its
/// tail only. Hand it back with [`StagedDir::finish`]: a file dropped instead makes the
/// folder's commit fail (it would hold a file nobody synced).
#[derive(Debug)]
pub struct StagedFile {
    file: std::fs::File,
    final_path: PathBuf,
    unsynced_bytes: usize,
    sync: Option<PendingSync>,
    /// Early syncs started so far.
    syncs_started: usize,
}

/// Bytes a [`StagedFile`] takes between the syncs it starts \[B\]: a few syncs over a
/// 4 MB time series, each small enough to be done before the next is due.
pub const SYNC_EVERY_BYTES: usize = 1 << 20;

impl StagedFile {
    /// Where the file will be once its folder is committed.
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// Appends `bytes`, starting a background sync when [`SYNC_EVERY_BYTES`] have come since
    /// the last one started and it has finished. A failed write, or a failed earlier sync,
    /// is an error naming the file.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.append(bytes)?;
        self.unsynced_bytes += bytes.len();
        let idle = self.sync.as_ref().is_none_or(|s| s.is_finished());
        if self.unsynced_bytes < SYNC_EVERY_BYTES || !idle {
            return Ok(());
        }
        if let Some(done) = self.sync.take() {
            wait(done).map_err(|source| self.error(source))?;
        }
        // Without a thread, no early sync: the last one (at `finish`) covers everything.
        self.sync = self
            .file
            .try_clone()
            .ok()
            .and_then(|f| start_sync(move || f.sync_data()));
        self.syncs_started += usize::from(self.sync.is_some());
        self.unsynced_bytes = 0;
        Ok(())
    }

    /// Appends `bytes` without starting a sync: for the last piece (or a file written
    /// whole), which the sync that [`StagedDir::finish`] starts covers anyway.
    pub fn append(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        self.file
            .write_all(bytes)
            .map_err(|source| self.error(source))
    }

    fn error(&self, source: std::io::Error) -> OutputError {
        OutputError::Io {
            path: self.final_path.clone(),
            source,
        }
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

    /// The names in `dir`, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn fresh_root(name: &str) -> PathBuf {
        let root = std::env::temp_dir().join(format!("multiaxle-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        root
    }

    #[test]
    fn a_committed_folder_holds_exactly_the_files_written_from_several_threads() {
        let root = fresh_root("staged-threads");
        let target = root.join("run");
        let staged = StagedDir::new(&target, "summary.json").unwrap();
        let texts: Vec<(String, Vec<u8>)> = (0..8)
            .map(|i| (format!("f{i}.csv"), vec![b'0' + i as u8; 1000 * (i + 1)]))
            .collect();
        let finals: Vec<PathBuf> = std::thread::scope(|s| {
            let staged = &staged;
            let handles: Vec<_> = texts
                .iter()
                .map(|(name, bytes)| s.spawn(move || staged.write(name, bytes).unwrap()))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        // Not visible before the commit.
        assert!(!target.exists());
        assert_eq!(staged.commit().unwrap(), target);
        for ((name, bytes), p) in texts.iter().zip(&finals) {
            assert_eq!(p, &target.join(name), "the final path is inside the target");
            assert_eq!(&std::fs::read(p).unwrap(), bytes, "{name}");
        }
        let mut expected: Vec<String> = texts.iter().map(|(n, _)| n.clone()).collect();
        expected.sort();
        assert_eq!(names(&target), expected, "no temporary or other file");
        assert_eq!(names(&root), ["run"], "no staging or old folder left");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_staged_file_name_cannot_leave_the_folder_or_overwrite_a_file() {
        let root = fresh_root("staged-names");
        let target = root.join("run");
        let staged = StagedDir::new(&target, "summary.json").unwrap();
        let outside = root.join("escaped.csv");
        for bad in [
            "../escaped.csv",
            outside.to_str().unwrap(),
            "sub/escaped.csv",
            "",
            ".",
            "..",
        ] {
            assert!(staged.write(bad, b"x").is_err(), "{bad:?} refused");
            assert!(staged.create(bad).is_err(), "{bad:?} refused");
        }
        staged.write("a.csv", b"first").unwrap();
        assert!(staged.create("a.csv").is_err(), "no second file of a name");
        let again = staged.write("a.csv", b"second").unwrap_err();
        assert!(again.to_string().contains("a.csv"), "{again}");
        staged.commit().unwrap();
        assert_eq!(names(&root), ["run"], "nothing written beside the folder");
        assert_eq!(names(&target), ["a.csv"]);
        assert_eq!(std::fs::read(target.join("a.csv")).unwrap(), b"first");
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// A file written in pieces of uneven size across early syncs holds every byte in order
    /// once committed, and the commit waits for its syncs.
    #[test]
    fn a_file_written_piece_by_piece_holds_its_pieces_in_order() {
        let root = fresh_root("staged-pieces");
        let target = root.join("run");
        let staged = StagedDir::new(&target, "summary.json").unwrap();
        let mut file = staged.create("timeseries.csv").unwrap();
        assert_eq!(file.final_path(), target.join("timeseries.csv"));
        let mut expected = Vec::new();
        let mut seed = 1u32;
        while expected.len() < 3 * SYNC_EVERY_BYTES + 12_345 {
            // Pieces of 1 to ~200 kB, each of one repeated byte that changes piece by piece.
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let piece = vec![b'a' + (seed >> 16) as u8 % 26; 1 + (seed >> 8) as usize % 200_000];
            file.write_all(&piece).unwrap();
            expected.extend_from_slice(&piece);
        }
        assert!(file.syncs_started >= 1, "an early sync was started");
        let path = staged.finish(file).unwrap();
        // The early sync still under way (the last one started is never joined by a write)
        // and the last one.
        assert_eq!(
            staged.pending_syncs(),
            2,
            "the commit has both syncs to wait for"
        );
        staged.write("summary.json", b"{}").unwrap();
        staged.commit().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), expected);
        assert_eq!(names(&target), ["summary.json", "timeseries.csv"]);
        assert_eq!(names(&root), ["run"]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// A process killed between its commit's two renames leaves no target and the previous
    /// output as a hidden old folder: the next run into the folder puts it back (and, if
    /// that run fails too, the previous output is still there).
    #[test]
    fn a_commit_killed_between_its_renames_loses_nothing() {
        let root = fresh_root("staged-killed");
        let target = root.join("run");
        let old = root.join(".run.old-4294967295");
        write_atomic(&old.join("summary.json"), b"{\"run\": 1}").unwrap();
        let stale_staging = root.join(".run.staging-4294967295");
        write_atomic(&stale_staging.join("summary.json"), b"{\"run\": 2}").unwrap();
        let staged = StagedDir::new(&target, "summary.json").unwrap();
        assert_eq!(
            names(&target),
            ["summary.json"],
            "the previous output is back"
        );
        assert_eq!(
            std::fs::read(target.join("summary.json")).unwrap(),
            b"{\"run\": 1}"
        );
        drop(staged);
        assert_eq!(
            names(&root),
            ["run"],
            "stale folders gone, the output stays"
        );
        let again = StagedDir::new(&target, "summary.json").unwrap();
        again.write("summary.json", b"{\"run\": 3}").unwrap();
        again.commit().unwrap();
        assert_eq!(
            std::fs::read(target.join("summary.json")).unwrap(),
            b"{\"run\": 3}"
        );
        assert_eq!(names(&root), ["run"]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_file_of_another_folder_is_refused() {
        let root = fresh_root("staged-foreign");
        let x = StagedDir::new(&root.join("x"), "summary.json").unwrap();
        let y = StagedDir::new(&root.join("y"), "summary.json").unwrap();
        let theirs = y.create("b.csv").unwrap();
        let err = x.finish(theirs).unwrap_err().to_string();
        assert!(err.contains("b.csv") && err.contains("another"), "{err}");
        drop((x, y));
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// Only a commit killed between its renames (an old folder and a staging folder of the
    /// same dead process, no target) is undone; of several, the one renamed last. A lone
    /// old folder (a removal cut short, an output the user deleted) is removed, and so is
    /// every stale folder once the target stands.
    #[test]
    fn only_a_commit_killed_between_its_renames_is_undone() {
        let root = fresh_root("staged-recover");
        let target = root.join("run");
        let dead = |pid: u32, kind: &str, text: &[u8]| {
            let dir = root.join(format!(".run.{kind}-{pid}"));
            write_atomic(&dir.join("summary.json"), text).unwrap();
        };
        // A lone old folder: not restored.
        dead(4_294_967_201, "old", b"lone");
        drop(StagedDir::new(&target, "summary.json").unwrap());
        assert!(
            !target.exists(),
            "a lone old folder is not an output to bring back"
        );
        assert!(names(&root).is_empty(), "{:?}", names(&root));
        // Two commits killed between their renames: the later one's old folder wins.
        dead(4_294_967_202, "staging", b"new 1");
        dead(4_294_967_202, "old", b"older");
        std::thread::sleep(std::time::Duration::from_millis(50));
        dead(4_294_967_203, "staging", b"new 2");
        dead(4_294_967_203, "old", b"newer");
        let staged = StagedDir::new(&target, "summary.json").unwrap();
        assert_eq!(
            std::fs::read(target.join("summary.json")).unwrap(),
            b"newer"
        );
        drop(staged);
        assert_eq!(names(&root), ["run"], "the other stale folders are gone");
        // With the target in place, a stale pair is removed, not restored over it.
        dead(4_294_967_204, "staging", b"stale");
        dead(4_294_967_204, "old", b"stale");
        drop(StagedDir::new(&target, "summary.json").unwrap());
        assert_eq!(
            std::fs::read(target.join("summary.json")).unwrap(),
            b"newer"
        );
        assert_eq!(names(&root), ["run"]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_created_file_not_handed_back_fails_the_commit_and_the_old_folder_stays() {
        let root = fresh_root("staged-open");
        let target = root.join("run");
        let first = StagedDir::new(&target, "summary.json").unwrap();
        first.write("summary.json", b"{}").unwrap();
        first.commit().unwrap();
        let second = StagedDir::new(&target, "summary.json").unwrap();
        let mut file = second.create("timeseries.csv").unwrap();
        file.write_all(b"t_s\n").unwrap();
        drop(file);
        let err = second.commit().unwrap_err().to_string();
        assert!(err.contains("not finished"), "{err}");
        assert!(
            err.contains("timeseries.csv"),
            "the error names the file: {err}"
        );
        assert_eq!(
            names(&target),
            ["summary.json"],
            "the previous folder stays"
        );
        assert_eq!(names(&root), ["run"], "the staging folder is removed");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_failed_piece_names_the_file() {
        let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
            return; // not a Linux machine: no device that is always full
        };
        let mut file = StagedFile {
            file: full,
            final_path: PathBuf::from("out/timeseries.csv"),
            unsynced_bytes: 0,
            sync: None,
            syncs_started: 0,
        };
        let err = file.write_all(&[b'x'; 4096]).unwrap_err().to_string();
        assert!(err.contains("timeseries.csv"), "{err}");
    }

    #[test]
    fn an_uncommitted_folder_leaves_the_previous_output_as_it_was_and_nothing_else() {
        let root = fresh_root("staged-error");
        let target = root.join("run");
        let first = StagedDir::new(&target, "summary.json").unwrap();
        first.write("summary.json", b"{\"run\": 1}").unwrap();
        first.write("timeseries.csv", b"t_s\n0\n").unwrap();
        first.commit().unwrap();
        // A second run fails after writing part of its files (here: it is dropped).
        let second = StagedDir::new(&target, "summary.json").unwrap();
        second.write("timeseries.csv", b"t_s\n0\n1\n").unwrap();
        second.write("fig11.svg", b"<svg/>").unwrap();
        drop(second);
        assert_eq!(names(&root), ["run"], "the staging folder is removed");
        assert_eq!(names(&target), ["summary.json", "timeseries.csv"]);
        assert_eq!(
            std::fs::read(target.join("timeseries.csv")).unwrap(),
            b"t_s\n0\n"
        );
        // Without an earlier output there is no folder at all after a failure.
        let fresh = root.join("fresh");
        let third = StagedDir::new(&fresh, "summary.json").unwrap();
        third.write("timeseries.csv", b"t_s\n").unwrap();
        drop(third);
        assert!(!fresh.exists());
        assert_eq!(names(&root), ["run"]);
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
