//! Parameter sweeps over vehicle, scenario and controller settings: plans ([`plan`]), runs in
//! parallel ([`pipeline`]), stored in chunk files with an index so that a sweep resumes after
//! an interruption and scales to millions of runs ([`store`]), split into shards for a cluster
//! and joined again ([`mod@merge`]).
//!
//! Every run has a run id, its index in the full plan, and its row depends only on the plan
//! and that id. That is what makes the results table the same bytes whatever the number of
//! threads, the interruptions, the chunk sizes and the shards.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod exec;
pub mod merge;
pub mod pipeline;
pub mod plan;
pub mod sample;
pub mod store;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

pub use merge::Coverage;
pub use pipeline::{Chunking, MAX_CHUNK_ROWS};
pub use plan::{Plan, PlanError};
pub use store::{FolderStatus, Manifest};

/// Why a sweep could not be run or merged (a run that fails is a row, not an error).
///
/// A variant that wraps another error keeps it as its [`std::error::Error::source`] and does
/// not repeat its text, so that the command line can print the cause on a line of its own.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The plan file is wrong.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The output folder does not fit (another plan, missing runs, …).
    #[error("{0}")]
    Folder(String),
    /// A file of the output folder is there but cannot be used; `source` says why (the I/O
    /// error reading it, the TOML error parsing it).
    #[error("{message}")]
    FolderFile {
        /// Which file, and what to do about it.
        message: String,
        /// The error reading or parsing the file.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// Reading or writing a file failed.
    #[error("{}: cannot read or write the file", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The sweep description (`sweep.toml`) could not be written as TOML.
    #[error("cannot write the sweep description as TOML")]
    Manifest(#[source] toml::ser::Error),
    /// A worker thread failed or ended before its runs were done (a bug).
    #[error("{0}")]
    Worker(String),
    /// Writing an output file failed.
    #[error(transparent)]
    Output(#[from] multiaxle_output::OutputError),
    /// Bad arguments (`--shard`, `--jobs`).
    #[error("{0}")]
    Args(String),
}

/// Most worker threads a sweep starts (`--jobs`): a run is CPU-bound, so more threads than
/// cores only cost memory (each holds a plant and its time series); 1024 covers any node.
pub const MAX_JOBS: usize = 1024;

/// One of N disjoint slices of a plan: the runs whose id mod N is K − 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1-based slice number K, 1 ≤ K ≤ N.
    pub index: usize,
    /// Number of slices N ≥ 1.
    pub count: usize,
}

impl Shard {
    /// The whole plan.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` (1-based K), e.g. the Slurm array task id over the array size.
    pub fn parse(s: &str) -> Result<Self, SweepError> {
        let bad = || {
            SweepError::Args(format!(
                "--shard takes K/N with 1 ≤ K ≤ N (1-based: the first of four is 1/4), got `{s}`"
            ))
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether run `id` belongs to this slice.
    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index - 1
    }

    /// The run ids of this slice of a plan of `runs` runs, ascending.
    pub fn ids(&self, runs: usize) -> impl Iterator<Item = usize> + '_ {
        (self.index - 1..runs).step_by(self.count)
    }
}

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads; 0: one per core.
    pub jobs: usize,
    /// Which slice of the plan.
    pub shard: Shard,
    /// Stop after this many new runs (to fit a time limit; rerun to go on).
    pub max_runs: Option<usize>,
    /// When a chunk of rows is written.
    pub chunking: Chunking,
}

/// What a call of [`run_sweep`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SweepReport {
    /// Runs in the full plan.
    pub plan_runs: usize,
    /// Runs in this slice.
    pub slice_runs: usize,
    /// Runs of the slice found finished from an earlier call.
    pub already_done: usize,
    /// Runs done by this call.
    pub ran: usize,
    /// Runs of the slice whose status is not `completed` (failed, error, panic), of those
    /// finished so far.
    pub not_completed: usize,
    /// The results table, once the slice is complete.
    pub table: Option<PathBuf>,
    /// Chunks written by this call.
    pub chunks_written: usize,
    /// Index lines dropped on opening the folder, whose runs were done again: a chunk file
    /// missing or of another size, a line torn by a kill.
    pub chunks_dropped: usize,
}

/// The header line of `plan`'s results table.
pub fn header_line(plan: &Plan) -> String {
    exec::csv_line(&exec::header(plan)).trim_end().to_string()
}

/// Fingerprint of `plan` as run: its base files, its header and every run's settings, so
/// that a folder's rows are only ever joined with rows of the same runs.
pub fn fingerprint(plan: &Plan) -> String {
    let mut h = store::Fnv::default();
    h.feed(plan.vehicle.text.as_bytes());
    h.feed(plan.scenario.text.as_bytes());
    h.feed(header_line(plan).as_bytes());
    for id in 0..plan.run_count() {
        for (p, v) in plan.assignment(id) {
            h.feed(p.name.as_bytes());
            h.feed(plan::show(&v).as_bytes());
            // The type too: 1 and 1.0 are different TOML values to a vehicle file.
            h.feed(v.type_str().as_bytes());
        }
    }
    h.hex()
}

/// The manifest of `plan`'s output folder.
pub fn manifest(plan: &Plan) -> Manifest {
    Manifest {
        plan: plan.name.clone(),
        fingerprint: fingerprint(plan),
        runs: plan.run_count(),
        header: header_line(plan),
        store: store::STORE_VERSION,
    }
}

/// The rows of runs `ids` of `plan`, computed in parallel on the current rayon pool, in the
/// order of `ids`; nothing is written (for benchmarks and checks).
pub fn rows(plan: &Plan, ids: &[usize]) -> Vec<String> {
    let designs = std::sync::Arc::new(multiaxle_sim::DesignCache::default());
    ids.par_iter()
        .map(|&id| exec::execute_cached(plan, id, &designs))
        .collect()
}

/// Worker threads for `jobs` (0: one per core).
fn threads(jobs: usize) -> usize {
    if jobs > 0 {
        return jobs;
    }
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs the slice `options.shard` of `plan` into `options.out`, skipping runs finished by an
/// earlier call, and writes `results.csv` once the slice is complete. `progress(done, total)`
/// is called as runs finish (done counts the earlier ones too).
pub fn run_sweep(
    plan: &Plan,
    options: &SweepOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SweepReport, SweepError> {
    if options.jobs > MAX_JOBS {
        return Err(SweepError::Args(format!(
            "--jobs {}: at most {MAX_JOBS} worker threads (0 = one per core)",
            options.jobs
        )));
    }
    options.chunking.check()?;
    let m = manifest(plan);
    let mut folder = store::Folder::open(&options.out, &m, &plan.text)?;
    let shard = options.shard;
    let slice_runs = shard.ids(m.runs).count();
    let mut todo: Vec<usize> = shard
        .ids(m.runs)
        .filter(|&id| !folder.is_done(id))
        .collect();
    let already_done = slice_runs - todo.len();
    if let Some(limit) = options.max_runs {
        todo.truncate(limit);
    }
    let done = AtomicUsize::new(already_done);
    progress(already_done, slice_runs);
    let before = folder.chunks().len();
    pipeline::run_in_chunks(
        plan,
        &todo,
        threads(options.jobs),
        shard.count,
        options.chunking,
        &|| progress(done.fetch_add(1, Ordering::Relaxed) + 1, slice_runs),
        &mut |first, rows| folder.commit(first, shard.count, rows),
    )?;
    let chunks_written = folder.chunks().len() - before;
    let complete = shard.ids(m.runs).all(|id| folder.is_done(id));
    let (table, not_completed) = if complete {
        let sources = folder
            .chunks()
            .iter()
            .map(|c| merge::Source::Chunk {
                dir: options.out.clone(),
                chunk: c.clone(),
            })
            .collect();
        let t = merge::write_table(&options.out, &m.header, sources, shard.ids(m.runs))?;
        (Some(t.path), t.not_completed)
    } else {
        (None, not_completed_so_far(folder.chunks(), shard))
    };
    Ok(SweepReport {
        plan_runs: m.runs,
        slice_runs,
        already_done,
        ran: todo.len(),
        not_completed,
        table,
        chunks_written,
        chunks_dropped: folder.dropped(),
    })
}

/// Rows not completed in the chunks of `shard`, from the index counts (no chunk is read).
/// A chunk belongs to the slice if all its runs do; the same chunk listed twice counts once.
fn not_completed_so_far(chunks: &[store::Chunk], shard: Shard) -> usize {
    let mine: std::collections::BTreeMap<String, usize> = chunks
        .iter()
        .filter(|c| shard.contains(c.first) && c.stride % shard.count == 0)
        .map(|c| (c.file_name(), c.not_completed))
        .collect();
    mine.values().sum()
}

/// What `dir` holds of `plan`'s slice `shard`, from its index alone; `None` if it holds no
/// sweep yet.
pub fn status(plan: &Plan, dir: &Path, shard: Shard) -> Result<Option<FolderStatus>, SweepError> {
    let m = manifest(plan);
    store::folder_status(dir, &m, shard.ids(m.runs))
}

/// Merges shard folders into `out` (see [`merge::merge`]); returns the table and its rows.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(PathBuf, usize), SweepError> {
    merge::merge(dirs, out)
}

/// Checks, from their indexes alone, that `dirs` hold every run of one plan (see
/// [`merge::check`]).
pub fn merge_check(dirs: &[PathBuf]) -> Result<Coverage, SweepError> {
    merge::check(dirs)
}
