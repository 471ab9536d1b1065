//! The output folder of a sweep: rows in chunk files listed in an index, so that resuming,
//! checking and merging a sweep of a million runs touch a few thousand files, not a million.
//!
//! ```text
//! DIR/sweep.toml        what the folder holds: plan name, fingerprint, run count, header, store
//! DIR/plan.toml         a copy of the plan
//! DIR/index.csv         the finished chunks, one line each, appended as they finish
//! DIR/chunks/F-S-R.csv  one chunk: the header, then R rows, run ids F, F + S, …, F + (R − 1)·S
//! DIR/results.csv       header + the rows of the slice, by run id; written once all are done
//! ```
//!
//! A chunk is written to a temporary file, synced and renamed, so it is on disk whole or not
//! at all; then its line is appended to the index and synced. The index is the record of
//! what is finished. A chunk file without its line (killed between the rename and the
//! append) is removed at the next start and its runs are done again; so is a torn last line
//! (killed during the append), and a line whose file is missing or has another size. A
//! process killed at any moment thus loses only the runs of the chunk it was filling.
//!
//! Rows are keyed by run id, the index in the full plan, so the table assembled from the
//! chunks is the same bytes whatever the number of threads, the interruptions, the chunk
//! sizes or the shards that made them; `merge` is the union of several folders' chunks.
//!
//! Every chunk file is a CSV table of its own (header and rows), so the chunks can be read
//! without this program; the index line of a chunk records its size and its FNV-1a 64 hash,
//! which `merge` checks before using it.

use std::collections::BTreeSet;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use multiaxle_output::write_atomic;
use serde::{Deserialize, Serialize};

use crate::SweepError;

/// Name of the folder's description file.
pub const MANIFEST: &str = "sweep.toml";
/// Name of the results table.
pub const RESULTS: &str = "results.csv";
/// Name of the chunk index.
pub const INDEX: &str = "index.csv";
/// Name of the folder of chunk files.
pub const CHUNKS: &str = "chunks";
/// Layout version of the folders this build writes: 2 = chunk files and an index. Version 1
/// (a file per run under `runs/`, no `store` field in `sweep.toml`) is refused by name.
pub const STORE_VERSION: u32 = 2;
/// The header line of `index.csv`.
pub const INDEX_HEADER: &str = "chunk,first_run,stride,rows,not_completed,bytes,fnv1a64";

/// What an output folder holds (`DIR/sweep.toml`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Plan name.
    pub plan: String,
    /// Fingerprint of the expanded plan and its base files (hex FNV-1a 64).
    pub fingerprint: String,
    /// Number of runs in the full plan.
    pub runs: usize,
    /// The results table's header line, without newline.
    pub header: String,
    /// Folder layout version ([`STORE_VERSION`]); 1 when the field is missing (older builds).
    #[serde(default = "legacy_store")]
    pub store: u32,
}

fn legacy_store() -> u32 {
    1
}

/// FNV-1a, 64 bit: a fixed, documented hash, so fingerprints are the same in every build
/// (std's hasher is not guaranteed stable between Rust versions).
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Feeds `bytes`, then a separator, so that ("ab", "c") and ("a", "bc") differ.
    pub fn feed(&mut self, bytes: &[u8]) {
        self.feed_raw(bytes);
        self.feed_raw(&[0xff]);
    }

    /// Feeds `bytes` as they are (the hash of a file is its bytes fed raw).
    pub fn feed_raw(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash value.
    pub fn value(self) -> u64 {
        self.0
    }

    /// The hash as 16 hex digits.
    pub fn hex(self) -> String {
        format!("{:016x}", self.0)
    }
}

/// FNV-1a 64 of `bytes`.
pub fn fnv_of(bytes: &[u8]) -> u64 {
    let mut h = Fnv::default();
    h.feed_raw(bytes);
    h.value()
}

pub(crate) fn io_err(path: &Path, e: std::io::Error) -> SweepError {
    SweepError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// A set of run ids of a plan, one bit per run (a million runs: 125 kB).
#[derive(Clone, Debug, Default)]
pub struct RunSet {
    words: Vec<u64>,
    len: usize,
}

impl RunSet {
    /// An empty set for the ids `0..runs`.
    pub fn new(runs: usize) -> Self {
        Self {
            words: vec![0; runs.div_ceil(64)],
            len: 0,
        }
    }

    /// Adds `id` (ignored beyond the plan's runs).
    pub fn insert(&mut self, id: usize) {
        if let Some(w) = self.words.get_mut(id / 64) {
            let bit = 1u64 << (id % 64);
            if *w & bit == 0 {
                *w |= bit;
                self.len += 1;
            }
        }
    }

    /// Whether `id` is in the set.
    pub fn contains(&self, id: usize) -> bool {
        self.words
            .get(id / 64)
            .is_some_and(|w| w & (1u64 << (id % 64)) != 0)
    }

    /// Number of ids in the set.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// One finished chunk, as its index line describes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chunk {
    /// Run id of its first row.
    pub first: usize,
    /// Step between the run ids of consecutive rows (the shard count N).
    pub stride: usize,
    /// Number of rows.
    pub rows: usize,
    /// Rows whose status is not `completed`.
    pub not_completed: usize,
    /// Size of the file \[bytes\].
    pub bytes: u64,
    /// FNV-1a 64 of the file's bytes.
    pub hash: u64,
}

impl Chunk {
    /// The chunk's file name in `DIR/chunks/`: first run id, stride and rows, so that two
    /// chunks of different runs never share a name.
    pub fn file_name(&self) -> String {
        chunk_name(self.first, self.stride, self.rows)
    }

    /// The run ids of its rows, ascending.
    pub fn ids(&self) -> impl Iterator<Item = usize> {
        let (first, stride) = (self.first, self.stride);
        (0..self.rows).map(move |i| first + i * stride)
    }

    /// Its index line, with newline.
    pub fn index_line(&self) -> String {
        format!(
            "{},{},{},{},{},{},{:016x}\n",
            self.file_name(),
            self.first,
            self.stride,
            self.rows,
            self.not_completed,
            self.bytes,
            self.hash
        )
    }

    /// Parses an index line (without newline) of a plan of `runs` runs. The file name must be
    /// the one the numbers give, so an index can never point outside `chunks/`.
    pub fn parse(line: &str, runs: usize) -> Result<Self, String> {
        let f: Vec<&str> = line.split(',').collect();
        let [name, first, stride, rows, not_completed, bytes, hash] = f[..] else {
            return Err(format!("{} fields, want 7 ({INDEX_HEADER})", f.len()));
        };
        let num = |what: &str, s: &str| -> Result<usize, String> {
            s.parse()
                .map_err(|_| format!("`{what}` is not a whole number: `{s}`"))
        };
        let c = Chunk {
            first: num("first_run", first)?,
            stride: num("stride", stride)?,
            rows: num("rows", rows)?,
            not_completed: num("not_completed", not_completed)?,
            bytes: bytes
                .parse()
                .map_err(|_| format!("`bytes` is not a whole number: `{bytes}`"))?,
            hash: u64::from_str_radix(hash, 16)
                .map_err(|_| format!("`fnv1a64` is not 16 hex digits: `{hash}`"))?,
        };
        if c.stride == 0 || c.rows == 0 || c.not_completed > c.rows {
            return Err("need stride ≥ 1, rows ≥ 1 and not_completed ≤ rows".into());
        }
        let last = (c.rows - 1)
            .checked_mul(c.stride)
            .and_then(|d| d.checked_add(c.first));
        if last.is_none_or(|l| l >= runs) {
            return Err(format!("its runs go beyond the plan's {runs} runs"));
        }
        if name != c.file_name() {
            return Err(format!(
                "the file of these runs is `{}`, not `{name}`",
                c.file_name()
            ));
        }
        Ok(c)
    }
}

/// The file name of the chunk of `rows` rows from run `first` in steps of `stride`.
pub fn chunk_name(first: usize, stride: usize, rows: usize) -> String {
    format!("{first:09}-{stride}-{rows}.csv")
}

/// Reads `DIR/sweep.toml`, `None` if the folder has none.
pub fn read_manifest(dir: &Path) -> Result<Option<Manifest>, SweepError> {
    let path = dir.join(MANIFEST);
    match std::fs::read_to_string(&path) {
        Ok(text) => toml::from_str(&text)
            .map(Some)
            .map_err(|e| SweepError::FolderFile {
                message: format!("{}: not a sweep description", path.display()),
                source: Box::new(e),
            }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io_err(&path, e)),
    }
}

/// An error unless folder `dir`'s manifest `m` is of this build's layout.
pub fn check_store(dir: &Path, m: &Manifest) -> Result<(), SweepError> {
    if m.store == STORE_VERSION {
        return Ok(());
    }
    Err(SweepError::Folder(format!(
        "{}: written by another version of multiaxle (store layout {}, this version writes \
         {STORE_VERSION}: {}); finish or merge it with the version that wrote it, or use another \
         --out folder",
        dir.join(MANIFEST).display(),
        m.store,
        if m.store == 1 {
            "that one wrote a file per run under runs/"
        } else {
            "unknown layout"
        }
    )))
}

/// What `index.csv` says, read without changing anything.
#[derive(Debug, Default)]
pub struct IndexRead {
    /// The chunks of its whole lines, in file order.
    pub chunks: Vec<Chunk>,
    /// Whether its last line was torn (no newline: killed during the append).
    pub torn: bool,
    /// Whether the file exists.
    pub exists: bool,
}

/// Reads `DIR/index.csv` of a plan of `runs` runs. A whole line that is not a chunk line is an
/// error naming the file and line (the index was edited); a torn last line is reported.
pub fn read_index(dir: &Path, runs: usize) -> Result<IndexRead, SweepError> {
    let path = dir.join(INDEX);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(IndexRead::default()),
        Err(e) => return Err(io_err(&path, e)),
    };
    let mut read = IndexRead {
        exists: true,
        ..IndexRead::default()
    };
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let Some(line) = line.strip_suffix('\n') else {
            read.torn = true;
            break;
        };
        if i == 0 {
            if line != INDEX_HEADER {
                return Err(SweepError::Folder(format!(
                    "{}:1: not a chunk index (want the header `{INDEX_HEADER}`)",
                    path.display()
                )));
            }
            continue;
        }
        let chunk = Chunk::parse(line, runs).map_err(|m| {
            SweepError::Folder(format!(
                "{}:{}: {m}; the index was edited: remove the line to run its runs again",
                path.display(),
                i + 1
            ))
        })?;
        read.chunks.push(chunk);
    }
    Ok(read)
}

/// Whether chunk `c`'s file in `dir` exists with the size its index line records (a stat, not
/// a read: what resume and `--check` trust; `merge` also checks the hash).
fn chunk_file_ok(dir: &Path, c: &Chunk) -> bool {
    std::fs::metadata(dir.join(CHUNKS).join(c.file_name())).is_ok_and(|m| m.len() == c.bytes)
}

/// Prepares `dir` for `manifest`: creates it, or checks that the results already there are of
/// the same plan (a changed plan, vehicle or scenario would mix rows of two sweeps).
pub fn prepare(dir: &Path, manifest: &Manifest, plan_text: &str) -> Result<(), SweepError> {
    match read_manifest(dir)? {
        Some(m) => {
            check_store(dir, &m)?;
            if m != *manifest {
                return Err(another_plan(dir, &m, manifest));
            }
        }
        None => {
            let text = toml::to_string(manifest).map_err(SweepError::Manifest)?;
            write_atomic(&dir.join("plan.toml"), plan_text.as_bytes())?;
            write_atomic(
                &dir.join(MANIFEST),
                format!("# Written by `multiaxle sweep`; do not edit.\n{text}").as_bytes(),
            )?;
        }
    }
    let chunks = dir.join(CHUNKS);
    std::fs::create_dir_all(&chunks).map_err(|e| io_err(&chunks, e))
}

fn another_plan(dir: &Path, found: &Manifest, want: &Manifest) -> SweepError {
    SweepError::Folder(format!(
        "{} holds results of another plan or another version of it (`{}`, fingerprint {}; this \
         plan: `{}`, {}); use another --out folder or remove it",
        dir.display(),
        found.plan,
        found.fingerprint,
        want.plan,
        want.fingerprint
    ))
}

/// What a folder holds of a slice, from its index alone (`sweep --check`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FolderStatus {
    /// Runs of the slice in finished chunks.
    pub done: usize,
    /// Finished chunks.
    pub chunks: usize,
    /// Index lines whose chunk file is missing or has another size (redone on the next run).
    pub damaged: usize,
    /// Whether the last index line was torn (dropped on the next run).
    pub torn: bool,
}

/// The state of `dir` for `manifest`'s plan and slice `ids`, reading only `sweep.toml` and
/// `index.csv` (and one stat per chunk); `None` if the folder holds no sweep yet.
pub fn folder_status(
    dir: &Path,
    manifest: &Manifest,
    ids: impl Iterator<Item = usize>,
) -> Result<Option<FolderStatus>, SweepError> {
    let Some(m) = read_manifest(dir)? else {
        return Ok(None);
    };
    check_store(dir, &m)?;
    if m != *manifest {
        return Err(another_plan(dir, &m, manifest));
    }
    let index = read_index(dir, m.runs)?;
    let mut done = RunSet::new(m.runs);
    let mut damaged = 0;
    for c in &index.chunks {
        if chunk_file_ok(dir, c) {
            c.ids().for_each(|id| done.insert(id));
        } else {
            damaged += 1;
        }
    }
    Ok(Some(FolderStatus {
        done: ids.filter(|&id| done.contains(id)).count(),
        chunks: index.chunks.len() - damaged,
        damaged,
        torn: index.torn,
    }))
}

/// An output folder open for a sweep: its finished chunks and an index to append to.
#[derive(Debug)]
pub struct Folder {
    dir: PathBuf,
    header: String,
    status_col: Option<usize>,
    chunks: Vec<Chunk>,
    done: RunSet,
    dropped: usize,
}

impl Folder {
    /// Opens `dir` for `manifest` (see [`prepare`]) and puts it in order: index lines whose
    /// file is missing or damaged and a torn last line are dropped (their runs will be done
    /// again), and files in `chunks/` that no line names (a chunk renamed into place just
    /// before a kill, temporary files) are removed.
    pub fn open(dir: &Path, manifest: &Manifest, plan_text: &str) -> Result<Self, SweepError> {
        prepare(dir, manifest, plan_text)?;
        let index = read_index(dir, manifest.runs)?;
        let (chunks, bad): (Vec<Chunk>, Vec<Chunk>) = index
            .chunks
            .into_iter()
            .partition(|c| chunk_file_ok(dir, c));
        let mut done = RunSet::new(manifest.runs);
        for c in &chunks {
            c.ids().for_each(|id| done.insert(id));
        }
        if !index.exists || index.torn || !bad.is_empty() {
            let mut text = format!("{INDEX_HEADER}\n");
            chunks.iter().for_each(|c| text.push_str(&c.index_line()));
            write_atomic(&dir.join(INDEX), text.as_bytes())?;
        }
        remove_strays(dir, &chunks)?;
        remove_temporaries(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            header: manifest.header.clone(),
            status_col: manifest.header.split(',').position(|c| c == "status"),
            chunks,
            done,
            dropped: bad.len() + usize::from(index.torn),
        })
    }

    /// Whether run `id` is in a finished chunk.
    pub fn is_done(&self, id: usize) -> bool {
        self.done.contains(id)
    }

    /// The finished chunks, in index order.
    pub fn chunks(&self) -> &[Chunk] {
        &self.chunks
    }

    /// Index lines dropped on opening (missing or damaged chunk files, a torn last line).
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Writes the rows of runs `first`, `first + stride`, … as one chunk and records it in
    /// the index: the chunk file atomically, then its index line, each synced.
    pub fn commit(
        &mut self,
        first: usize,
        stride: usize,
        rows: &[String],
    ) -> Result<(), SweepError> {
        let mut text = String::with_capacity(
            self.header.len() + 1 + rows.iter().map(String::len).sum::<usize>(),
        );
        text.push_str(&self.header);
        text.push('\n');
        rows.iter().for_each(|r| text.push_str(r));
        let status_col = self.status_col;
        let chunk = Chunk {
            first,
            stride,
            rows: rows.len(),
            not_completed: rows
                .iter()
                .filter(|r| status_col.and_then(|c| field(r, c)) != Some("completed"))
                .count(),
            bytes: text.len() as u64,
            hash: fnv_of(text.as_bytes()),
        };
        let path = self.dir.join(CHUNKS).join(chunk.file_name());
        let mut f = AtomicFile::create(&path)?;
        f.write(text.as_bytes())?;
        f.commit()?;
        let index = self.dir.join(INDEX);
        let append = || -> std::io::Result<()> {
            let mut file = std::fs::OpenOptions::new().append(true).open(&index)?;
            // One write of the whole line: a kill leaves it whole or torn at the end, never
            // interleaved with another line.
            file.write_all(chunk.index_line().as_bytes())?;
            file.sync_data()
        };
        append().map_err(|e| io_err(&index, e))?;
        chunk.ids().for_each(|id| self.done.insert(id));
        self.chunks.push(chunk);
        Ok(())
    }
}

/// Field `col` of CSV line `row`, when it needs no unquoting (a status never does).
pub(crate) fn field(row: &str, col: usize) -> Option<&str> {
    let mut quoted = false;
    let mut start = 0;
    let mut n = 0;
    for (i, c) in row.char_indices() {
        match c {
            '"' => quoted = !quoted,
            ',' | '\n' if !quoted => {
                if n == col {
                    return Some(&row[start..i]);
                }
                if c == '\n' {
                    return None;
                }
                n += 1;
                start = i + 1;
            }
            _ => {}
        }
    }
    (n == col).then(|| &row[start..])
}

/// Removes the files of `dir/chunks/` that are chunks or temporary files but not named by
/// `keep`; anything else a user put there is left alone.
fn remove_strays(dir: &Path, keep: &[Chunk]) -> Result<(), SweepError> {
    let folder = dir.join(CHUNKS);
    let keep: BTreeSet<String> = keep.iter().map(Chunk::file_name).collect();
    let entries = std::fs::read_dir(&folder).map_err(|e| io_err(&folder, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| io_err(&folder, e))?;
        let Some(name) = entry.file_name().to_str().map(str::to_string) else {
            continue;
        };
        let temporary = name.starts_with('.') && name.ends_with(".tmp");
        let chunk_like = name.strip_suffix(".csv").is_some_and(|n| {
            n.split('-').count() == 3 && n.bytes().all(|b| b.is_ascii_digit() || b == b'-')
        });
        if (temporary || chunk_like) && !keep.contains(&name) {
            let path = entry.path();
            std::fs::remove_file(&path).map_err(|e| io_err(&path, e))?;
        }
    }
    Ok(())
}

/// Removes temporary files that a kill left in `dir` itself (of `results.csv`, the index,
/// the manifest or the plan copy); the folder holds only a few files, so listing it is cheap.
fn remove_temporaries(dir: &Path) -> Result<(), SweepError> {
    let entries = std::fs::read_dir(dir).map_err(|e| io_err(dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| io_err(dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            continue;
        };
        let ours = [RESULTS, INDEX, MANIFEST, "plan.toml"]
            .iter()
            .any(|f| name.starts_with(&format!(".{f}.")));
        if ours && name.ends_with(".tmp") {
            let path = entry.path();
            std::fs::remove_file(&path).map_err(|e| io_err(&path, e))?;
        }
    }
    Ok(())
}

/// Number of fields of one CSV line, commas inside double quotes not counting.
pub(crate) fn csv_fields(line: &str) -> usize {
    let mut quoted = false;
    let mut n = 1;
    for c in line.trim_end_matches(['\n', '\r']).chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => n += 1,
            _ => {}
        }
    }
    n
}

/// An error naming `file` and 1-based `line` unless `row` has `want` fields.
pub(crate) fn check_fields(
    file: &Path,
    line: usize,
    row: &str,
    want: usize,
) -> Result<(), SweepError> {
    let got = csv_fields(row);
    if got == want {
        Ok(())
    } else {
        Err(SweepError::Folder(format!(
            "{}:{line}: the row has {got} fields, the header has {want}: the file was edited or \
             written by another version",
            file.display()
        )))
    }
}

/// Whether `line` is one whole row line of run `id`.
pub(crate) fn is_row_of(line: &str, id: usize) -> bool {
    line.ends_with('\n')
        && line.matches('\n').count() == 1
        && line.split(',').next() == Some(id.to_string().as_str())
}

/// Reads chunk `c` of folder `dir` and checks it against its index line and `header`: size,
/// hash, header line, and one whole row of each of its run ids with the header's number of
/// fields. Returns its rows with their ids.
pub fn read_chunk(dir: &Path, c: &Chunk, header: &str) -> Result<Vec<(usize, String)>, SweepError> {
    let path = dir.join(CHUNKS).join(c.file_name());
    let bytes = std::fs::read(&path).map_err(|e| SweepError::FolderFile {
        message: format!(
            "{}: cannot be read; {INDEX} lists it: run the sweep on {} again to redo its runs",
            path.display(),
            dir.display()
        ),
        source: Box::new(e),
    })?;
    if bytes.len() as u64 != c.bytes || fnv_of(&bytes) != c.hash {
        return Err(SweepError::Folder(format!(
            "{}: its content is not what {INDEX} recorded ({} bytes, hash {:016x}): the file was \
             changed after it was written; remove it and run the sweep on {} again to redo its runs",
            path.display(),
            c.bytes,
            c.hash,
            dir.display()
        )));
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| SweepError::Folder(format!("{}: not UTF-8 text", path.display())))?;
    let mut lines = text.split_inclusive('\n');
    if lines.next().map(|l| l.trim_end_matches('\n')) != Some(header) {
        return Err(SweepError::Folder(format!(
            "{}:1: the header differs from {MANIFEST}'s",
            path.display()
        )));
    }
    let want = csv_fields(header);
    let mut rows = Vec::with_capacity(c.rows);
    let mut ids = c.ids();
    for (i, line) in lines.enumerate() {
        let Some(id) = ids.next().filter(|&id| is_row_of(line, id)) else {
            return Err(SweepError::Folder(format!(
                "{}:{}: not the row of the run {INDEX} lists there",
                path.display(),
                i + 2
            )));
        };
        check_fields(&path, i + 2, line, want)?;
        rows.push((id, line.to_string()));
    }
    if rows.len() != c.rows {
        return Err(SweepError::Folder(format!(
            "{}: {} rows, {INDEX} lists {}",
            path.display(),
            rows.len(),
            c.rows
        )));
    }
    Ok(rows)
}

/// A file written through a temporary file beside it and renamed into place on
/// [`AtomicFile::commit`]; dropped uncommitted, the temporary file is removed. Unlike
/// `write_atomic` it streams, so a table of a million rows is never whole in memory.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (its folder must exist).
    pub fn create(path: &Path) -> Result<Self, SweepError> {
        let parent = path.parent().unwrap_or(Path::new("."));
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = parent.join(format!(".{name}.{}.tmp", std::process::id()));
        let file = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// Appends `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), SweepError> {
        match &mut self.file {
            Some(f) => f.write_all(bytes).map_err(|e| io_err(&self.tmp, e)),
            None => Ok(()),
        }
    }

    /// Flushes, syncs and renames the file into place, then syncs its folder so the rename
    /// survives a crash of the machine too.
    pub fn commit(mut self) -> Result<(), SweepError> {
        let Some(w) = self.file.take() else {
            return Ok(());
        };
        let tmp = self.tmp.clone();
        let done = (|| -> std::io::Result<()> {
            let f = w.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()?;
            std::fs::rename(&tmp, &self.path)?;
            if let Some(parent) = self.path.parent() {
                // Directory fsync is not possible everywhere (Windows); the rename stands anyway.
                let _ = File::open(parent).and_then(|d| d.sync_all());
            }
            Ok(())
        })();
        if done.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        done.map_err(|e| io_err(&self.path, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_lines_read_back_and_bad_ones_are_refused() {
        let c = Chunk {
            first: 3,
            stride: 4,
            rows: 5,
            not_completed: 1,
            bytes: 1234,
            hash: 0xdead_beef,
        };
        let line = c.index_line();
        assert_eq!(line, "000000003-4-5.csv,3,4,5,1,1234,00000000deadbeef\n");
        assert_eq!(Chunk::parse(line.trim_end(), 100), Ok(c.clone()));
        assert_eq!(c.ids().collect::<Vec<_>>(), vec![3, 7, 11, 15, 19]);
        // The last run, 19, must be in the plan.
        assert!(Chunk::parse(line.trim_end(), 19).is_err());
        for bad in [
            "../../x.csv,3,4,5,1,1234,00000000deadbeef",
            "000000003-4-5.csv,3,0,5,1,1234,00000000deadbeef",
            "000000003-4-5.csv,3,4,5,6,1234,00000000deadbeef",
            "000000003-4-5.csv,3,4,5,1,x,00000000deadbeef",
            "000000003-4-5.csv,3,4,5,1,1234",
        ] {
            assert!(Chunk::parse(bad, 100).is_err(), "{bad}");
        }
        assert!(
            Chunk::parse(
                "000000000-1-18446744073709551615.csv,0,1,18446744073709551615,0,1,00",
                100
            )
            .is_err(),
            "overflow"
        );
    }

    #[test]
    fn the_run_set_counts_each_id_once() {
        let mut s = RunSet::new(130);
        for id in [0, 63, 64, 129, 64, 500] {
            s.insert(id);
        }
        assert_eq!(s.len(), 4);
        assert!(s.contains(129) && s.contains(0) && !s.contains(1) && !s.contains(500));
    }

    #[test]
    fn a_field_is_found_past_quoted_commas() {
        let row = "1,\"a, b\",completed,x\n";
        assert_eq!(field(row, 0), Some("1"));
        assert_eq!(field(row, 2), Some("completed"));
        assert_eq!(field(row, 3), Some("x"));
        assert_eq!(field(row, 4), None);
    }

    #[test]
    fn fnv_matches_the_published_test_vector() {
        // FNV-1a 64 of "a" (Fowler–Noll–Vo reference test vectors).
        assert_eq!(fnv_of(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv_of(b""), 0xcbf2_9ce4_8422_2325);
    }
}
