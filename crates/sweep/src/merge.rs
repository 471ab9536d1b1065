//! Joining rows into one table by run id: a folder's own `results.csv`, and `sweep merge`
//! over shard folders.
//!
//! Sources are chunks (from a folder's index) and whole tables (the `results.csv` of a merged
//! folder, which has no chunks). Each yields rows in increasing run id, so the table is a
//! k-way merge that holds only the chunks that can contain the next run id: with N shards
//! about N chunks at a time, whatever the number of runs.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::BufRead;
use std::path::{Path, PathBuf};

use multiaxle_output::write_atomic;

use crate::store::{
    self, check_fields, csv_fields, io_err, is_row_of, read_chunk, read_index, read_manifest,
    AtomicFile, Chunk, Manifest, RunSet, MANIFEST, RESULTS,
};
use crate::SweepError;

/// Where rows come from.
#[derive(Clone, Debug)]
pub enum Source {
    /// A chunk of folder `dir`.
    Chunk {
        /// The folder.
        dir: PathBuf,
        /// The chunk, as the folder's index lists it.
        chunk: Chunk,
    },
    /// A results table (header and rows by run id), e.g. of a merged folder.
    Table {
        /// The file.
        path: PathBuf,
    },
}

impl Source {
    /// The smallest run id it can hold.
    fn first(&self) -> usize {
        match self {
            Source::Chunk { chunk, .. } => chunk.first,
            Source::Table { .. } => 0,
        }
    }

    fn label(&self) -> String {
        match self {
            Source::Chunk { dir, chunk } => dir
                .join(store::CHUNKS)
                .join(chunk.file_name())
                .display()
                .to_string(),
            Source::Table { path } => path.display().to_string(),
        }
    }

    fn open(&self, header: &str) -> Result<Rows, SweepError> {
        match self {
            Source::Chunk { dir, chunk } => Ok(Box::new(
                read_chunk(dir, chunk, header)?.into_iter().map(Ok),
            )),
            Source::Table { path } => table_rows(path, header),
        }
    }
}

type Rows = Box<dyn Iterator<Item = Result<(usize, String), SweepError>>>;

/// A source being read: its remaining rows, its name for messages, and its next row.
struct Open {
    rows: Rows,
    label: String,
    head: Option<(usize, String)>,
}

/// The rows of table `path`, streamed: its header must be `header`, then whole rows with the
/// header's number of fields, in strictly increasing run id.
fn table_rows(path: &Path, header: &str) -> Result<Rows, SweepError> {
    let file = std::fs::File::open(path).map_err(|e| io_err(path, e))?;
    let mut lines = std::io::BufReader::with_capacity(1 << 16, file).lines();
    let first = lines.next().transpose().map_err(|e| io_err(path, e))?;
    if first.as_deref() != Some(header) {
        return Err(SweepError::Folder(format!(
            "{}:1: the header differs from {MANIFEST}'s",
            path.display()
        )));
    }
    let want = csv_fields(header);
    let path = path.to_path_buf();
    let mut prev: Option<usize> = None;
    Ok(Box::new(lines.enumerate().map(move |(i, line)| {
        let line = line.map_err(|e| io_err(&path, e))? + "\n";
        let id = line
            .split(',')
            .next()
            .and_then(|s| s.parse::<usize>().ok())
            .filter(|&id| is_row_of(&line, id) && prev.is_none_or(|p| id > p))
            .ok_or_else(|| {
                SweepError::Folder(format!(
                    "{}:{}: not a row in run-id order",
                    path.display(),
                    i + 2
                ))
            })?;
        check_fields(&path, i + 2, &line, want)?;
        prev = Some(id);
        Ok((id, line))
    })))
}

/// Streams the rows of `sources` in run-id order to `emit`, each run once. A run found in
/// two sources must have the same row in both. Only the sources that can hold the next run id
/// are open at a time.
pub fn merged_rows(
    mut sources: Vec<Source>,
    header: &str,
    emit: &mut dyn FnMut(usize, &str) -> Result<(), SweepError>,
) -> Result<(), SweepError> {
    sources.sort_by_key(Source::first);
    let mut pending = sources.into_iter().peekable();
    let mut open: Vec<Open> = Vec::new();
    let mut heap: BinaryHeap<Reverse<(usize, usize)>> = BinaryHeap::new();
    // The last row emitted, with the source it came from.
    let mut last: Option<(usize, String, usize)> = None;
    loop {
        while let Some(s) = pending.next_if(|s| heap.peek().is_none_or(|r| s.first() <= r.0 .0)) {
            let mut rows = s.open(header)?;
            let head = rows.next().transpose()?;
            if let Some((id, _)) = &head {
                heap.push(Reverse((*id, open.len())));
            }
            open.push(Open {
                rows,
                label: s.label(),
                head,
            });
        }
        let Some(Reverse((id, k))) = heap.pop() else {
            break;
        };
        let o = &mut open[k];
        let (_, row) = o.head.take().unwrap_or_default();
        o.head = o.rows.next().transpose()?;
        match &o.head {
            Some((next, _)) => heap.push(Reverse((*next, k))),
            // Drained: let go of what the source holds.
            None => o.rows = Box::new(std::iter::empty()),
        }
        match &last {
            Some((prev, prev_row, from)) if *prev == id => {
                if *prev_row != row {
                    return Err(SweepError::Folder(format!(
                        "run {id} has two different rows (in {} and {}); were the shards run \
                         with different versions of the program?",
                        open[*from].label, open[k].label
                    )));
                }
            }
            _ => {
                emit(id, &row)?;
                last = Some((id, row, k));
            }
        }
    }
    Ok(())
}

/// Runs missing from a table, for the error message.
#[derive(Default)]
struct Missing {
    count: usize,
    shown: Vec<usize>,
}

impl Missing {
    fn add(&mut self, id: usize) {
        self.count += 1;
        if self.shown.len() < 10 {
            self.shown.push(id);
        }
    }

    fn error(&self, total: usize) -> SweepError {
        let shown: Vec<String> = self.shown.iter().map(|i| i.to_string()).collect();
        SweepError::Folder(format!(
            "{} of {total} runs are in none of the folders (run ids {}{}); run the missing shards \
             first",
            self.count,
            shown.join(", "),
            if self.count > shown.len() {
                ", …"
            } else {
                ""
            }
        ))
    }
}

/// What [`write_table`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Table {
    /// The file.
    pub path: PathBuf,
    /// Its rows.
    pub rows: usize,
    /// Rows whose status is not `completed`.
    pub not_completed: usize,
}

/// Writes `dir/results.csv`: the header and the rows of runs `ids` (ascending) from `sources`,
/// by run id; rows of other runs in the sources are left out. Written atomically, and not at
/// all if a run of `ids` is in none of the sources.
pub fn write_table(
    dir: &Path,
    header: &str,
    sources: Vec<Source>,
    ids: impl Iterator<Item = usize>,
) -> Result<Table, SweepError> {
    let path = dir.join(RESULTS);
    let mut file = AtomicFile::create(&path)?;
    file.write(header.as_bytes())?;
    file.write(b"\n")?;
    let status_col = header.split(',').position(|c| c == "status");
    let mut ids = ids.peekable();
    let mut missing = Missing::default();
    let (mut rows, mut not_completed, mut total) = (0, 0, 0);
    merged_rows(sources, header, &mut |id, row| {
        while let Some(want) = ids.next_if(|&want| want < id) {
            missing.add(want);
            total += 1;
        }
        if ids.next_if_eq(&id).is_some() {
            total += 1;
            rows += 1;
            if status_col.and_then(|c| store::field(row, c)) != Some("completed") {
                not_completed += 1;
            }
            file.write(row.as_bytes())?;
        }
        Ok(())
    })?;
    for want in ids {
        missing.add(want);
        total += 1;
    }
    if missing.count > 0 {
        return Err(missing.error(total));
    }
    file.commit()?;
    Ok(Table {
        path,
        rows,
        not_completed,
    })
}

/// What a set of folders holds of a plan, from their manifests and indexes (`merge --check`).
#[derive(Debug)]
pub struct Coverage {
    /// The plan's manifest (the same in every folder).
    pub manifest: Manifest,
    /// The runs found.
    pub present: RunSet,
    /// Where the rows are.
    pub sources: Vec<Source>,
}

impl Coverage {
    /// Run ids of the plan in none of the folders, for the error message; `None` if complete.
    fn missing(&self) -> Option<SweepError> {
        let mut m = Missing::default();
        (0..self.manifest.runs)
            .filter(|&id| !self.present.contains(id))
            .for_each(|id| m.add(id));
        (m.count > 0).then(|| m.error(self.manifest.runs))
    }
}

/// The sources of `dir`: the chunks of its index (each file checked for its recorded size),
/// or, without an index, its `results.csv` (a merged folder).
fn folder_sources(
    dir: &Path,
    m: &Manifest,
    present: &mut RunSet,
) -> Result<Vec<Source>, SweepError> {
    let index = read_index(dir, m.runs)?;
    if index.exists {
        let mut sources = Vec::with_capacity(index.chunks.len());
        for chunk in index.chunks {
            let path = dir.join(store::CHUNKS).join(chunk.file_name());
            let size = std::fs::metadata(&path).map(|md| md.len()).ok();
            if size != Some(chunk.bytes) {
                return Err(SweepError::Folder(format!(
                    "{}: {}; {} lists it: run the sweep on {} again to redo its runs",
                    path.display(),
                    size.map_or("missing".into(), |s| format!(
                        "{s} bytes, not {}",
                        chunk.bytes
                    )),
                    store::INDEX,
                    dir.display()
                )));
            }
            chunk.ids().for_each(|id| present.insert(id));
            sources.push(Source::Chunk {
                dir: dir.to_path_buf(),
                chunk,
            });
        }
        return Ok(sources);
    }
    let table = dir.join(RESULTS);
    if !table.exists() {
        return Ok(Vec::new());
    }
    // Run ids only; the rows themselves are checked when merged.
    let file = std::fs::File::open(&table).map_err(|e| io_err(&table, e))?;
    for line in std::io::BufReader::new(file).lines().skip(1) {
        let line = line.map_err(|e| io_err(&table, e))?;
        if let Some(id) = line.split(',').next().and_then(|s| s.parse::<usize>().ok()) {
            present.insert(id);
        }
    }
    Ok(vec![Source::Table { path: table }])
}

/// Reads the manifests and indexes of `dirs`, which must hold the same plan.
pub fn coverage(dirs: &[PathBuf]) -> Result<Coverage, SweepError> {
    let mut first: Option<(Manifest, &Path)> = None;
    let mut present = RunSet::default();
    let mut sources = Vec::new();
    if dirs.is_empty() {
        return Err(SweepError::Folder(
            "give at least one folder to merge".into(),
        ));
    }
    for dir in dirs {
        let m = read_manifest(dir)?.ok_or_else(|| {
            SweepError::Folder(format!(
                "{} has no {MANIFEST}: not the output folder of a sweep",
                dir.display()
            ))
        })?;
        store::check_store(dir, &m)?;
        match &first {
            Some((f, f_dir)) if *f != m => {
                return Err(SweepError::Folder(format!(
                    "{} and {} hold different plans (`{}` {} against `{}` {})",
                    f_dir.display(),
                    dir.display(),
                    f.plan,
                    f.fingerprint,
                    m.plan,
                    m.fingerprint
                )))
            }
            Some(_) => {}
            None => {
                present = RunSet::new(m.runs);
                first = Some((m.clone(), dir));
            }
        }
        sources.extend(folder_sources(dir, &m, &mut present)?);
    }
    let Some((manifest, _)) = first else {
        return Err(SweepError::Folder("nothing to merge".into()));
    };
    Ok(Coverage {
        manifest,
        present,
        sources,
    })
}

/// Checks that `dirs` together hold every run of one plan, reading only their manifests and
/// indexes; returns the coverage, or the error naming the missing runs.
pub fn check(dirs: &[PathBuf]) -> Result<Coverage, SweepError> {
    let c = coverage(dirs)?;
    match c.missing() {
        Some(e) => Err(e),
        None => Ok(c),
    }
}

/// Joins the rows of shard folders `dirs` into `out/results.csv`, the table an unsharded run
/// of the same plan writes. Every folder must be of the same plan (same fingerprint), every
/// run must be present in at least one folder (checked from the indexes before any row is
/// read), and a run present twice must have the same row. A folder's rows come from its
/// chunks, or from its `results.csv` if it has none, so a merged folder can itself be merged.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(PathBuf, usize), SweepError> {
    let c = check(dirs)?;
    let m = c.manifest;
    if let Some(found) = read_manifest(out)? {
        if found != m {
            return Err(SweepError::Folder(format!(
                "{} holds results of another plan; merge into another folder",
                out.display()
            )));
        }
    }
    let text = toml::to_string(&m).map_err(SweepError::Manifest)?;
    write_atomic(
        &out.join(MANIFEST),
        format!("# Written by `multiaxle sweep merge`; do not edit.\n{text}").as_bytes(),
    )?;
    let table = write_table(out, &m.header, c.sources, 0..m.runs)?;
    Ok((table.path, table.rows))
}
