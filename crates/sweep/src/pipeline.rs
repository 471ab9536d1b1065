//! Runs on worker threads, their rows gathered in run order into chunks by one writer.
//!
//! Workers take the runs in order from a shared counter, so runs finish roughly in order and
//! a chunk is complete soon after its last run; the writer (the calling thread) puts the rows
//! back in order and hands each chunk to `commit` as soon as it is full, its time is up, or
//! the run ids stop being evenly spaced. A worker does not start a run more than a window
//! ahead of the first unwritten one, which bounds the rows held in memory when one run is
//! much slower than the others.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use multiaxle_sim::DesignCache;

use crate::plan::Plan;
use crate::{exec, SweepError};

/// When a chunk is closed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chunking {
    /// Rows per chunk at most (≥ 1).
    pub rows: usize,
    /// Seconds at most between a chunk's first row and its commit (> 0): bounds the work a
    /// kill loses when runs are slow.
    pub seconds: f64,
}

impl Default for Chunking {
    /// 1000 rows or 5 minutes: with cheap runs, a file per 1000 runs; with slow runs, at most
    /// 5 minutes of work lost per process killed.
    fn default() -> Self {
        Self {
            rows: 1000,
            seconds: 300.0,
        }
    }
}

/// Most rows a chunk may be asked to hold (`--chunk-rows`): its rows are in memory until
/// written (about 0.5 kB each).
pub const MAX_CHUNK_ROWS: usize = 1_000_000;

impl Chunking {
    /// An error naming the option unless the settings are usable.
    pub fn check(&self) -> Result<(), SweepError> {
        if !(1..=MAX_CHUNK_ROWS).contains(&self.rows) {
            return Err(SweepError::Args(format!(
                "--chunk-rows {}: give 1 to {MAX_CHUNK_ROWS}",
                self.rows
            )));
        }
        if !(self.seconds.is_finite() && self.seconds > 0.0 && self.seconds <= 1.0e6) {
            return Err(SweepError::Args(format!(
                "--chunk-seconds {}: give a number of seconds in (0, 1e6]",
                self.seconds
            )));
        }
        Ok(())
    }
}

/// What receives each chunk: `commit(first_run_id, rows)`.
pub type Commit<'a> = dyn FnMut(usize, &[String]) -> Result<(), SweepError> + 'a;

/// State shared by the workers and the writer.
struct Shared {
    next: AtomicUsize,
    stop: AtomicBool,
    /// Position (in `todo`) of the first row not yet handed to `commit`.
    written: Mutex<usize>,
    moved: Condvar,
    window: usize,
}

impl Shared {
    /// Waits until position `p` is within the window; false if the sweep stops.
    fn admit(&self, p: usize) -> bool {
        let mut w = self.written.lock().unwrap_or_else(|e| e.into_inner());
        while p >= *w + self.window && !self.stop.load(Ordering::Relaxed) {
            w = self.moved.wait(w).unwrap_or_else(|e| e.into_inner());
        }
        !self.stop.load(Ordering::Relaxed)
    }

    fn advance(&self, to: usize) {
        *self.written.lock().unwrap_or_else(|e| e.into_inner()) = to;
        self.moved.notify_all();
    }

    fn halt(&self) {
        self.stop.store(true, Ordering::Relaxed);
        let _w = self.written.lock().unwrap_or_else(|e| e.into_inner());
        self.moved.notify_all();
    }
}

/// Runs `todo` (run ids of `plan`, ascending) on `threads` workers and hands the rows to
/// `commit(first_id, rows)` in chunks of ids `first, first + stride, …` as set by `chunking`.
/// `on_row` is called as each run finishes. On an error of `commit` no new run starts and the
/// error is returned once the runs under way have ended.
pub fn run_in_chunks(
    plan: &Plan,
    todo: &[usize],
    threads: usize,
    stride: usize,
    chunking: Chunking,
    on_row: &(dyn Fn() + Sync),
    commit: &mut Commit<'_>,
) -> Result<(), SweepError> {
    let threads = threads.max(1).min(todo.len().max(1));
    let shared = Shared {
        next: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
        written: Mutex::new(0),
        moved: Condvar::new(),
        window: (64 * threads).max(4096),
    };
    let (tx, rx) = sync_channel::<Done>(4 * threads);
    // One cache of the driver's gain designs for all the workers of this call (the runs are
    // of one vehicle); bounded, and dropped when the sweep ends.
    let designs = Arc::new(DesignCache::default());
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let shared = &shared;
            let designs = &designs;
            s.spawn(move || loop {
                let p = shared.next.fetch_add(1, Ordering::Relaxed);
                if p >= todo.len() || !shared.admit(p) {
                    break;
                }
                // A panic of the simulation is a row already (see `exec`); one anywhere else
                // is reported, not left to block the writer waiting for this row.
                let row = catch_unwind(AssertUnwindSafe(|| {
                    exec::execute_cached(plan, todo[p], designs)
                }))
                .map_err(|e| exec::panic_message(&*e));
                if tx.send((p, row)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        let result = write_in_order(rx, todo, stride, chunking, &shared, on_row, commit);
        if result.is_err() {
            shared.halt();
        }
        result
    })
}

/// A finished run: its position in `todo` and its row, or the message of a panic.
type Done = (usize, Result<String, String>);

/// The writer: puts rows back in `todo` order and commits them in chunks. Takes the receiver
/// so that returning drops it and unblocks any worker waiting to send.
fn write_in_order(
    rx: Receiver<Done>,
    todo: &[usize],
    stride: usize,
    chunking: Chunking,
    shared: &Shared,
    on_row: &(dyn Fn() + Sync),
    commit: &mut Commit<'_>,
) -> Result<(), SweepError> {
    let limit = Duration::from_secs_f64(chunking.seconds);
    let mut pending: BTreeMap<usize, String> = BTreeMap::new();
    let mut chunk: Vec<String> = Vec::new();
    let mut first = 0;
    let mut deadline: Option<Instant> = None;
    let mut cursor = 0;
    let mut flush = |chunk: &mut Vec<String>, first: usize| -> Result<(), SweepError> {
        if chunk.is_empty() {
            return Ok(());
        }
        commit(first, chunk)?;
        chunk.clear();
        Ok(())
    };
    while cursor < todo.len() {
        let got = match deadline {
            Some(d) => rx.recv_timeout(d.saturating_duration_since(Instant::now())),
            None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
        };
        match got {
            Ok((p, Ok(row))) => {
                pending.insert(p, row);
                on_row();
            }
            Ok((p, Err(message))) => {
                return Err(SweepError::Worker(format!(
                    "run {}: internal error (a bug; please report it): {message}",
                    todo[p]
                )))
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => {
                return Err(SweepError::Worker(
                    "the worker threads ended before every run was done".into(),
                ))
            }
        }
        while let Some(row) = pending.remove(&cursor) {
            let id = todo[cursor];
            // A chunk holds evenly spaced run ids, so its index line can name them all.
            if !chunk.is_empty() && id != first + chunk.len() * stride {
                flush(&mut chunk, first)?;
            }
            if chunk.is_empty() {
                first = id;
                deadline = Some(Instant::now() + limit);
            }
            chunk.push(row);
            cursor += 1;
            if chunk.len() >= chunking.rows {
                flush(&mut chunk, first)?;
            }
        }
        if deadline.is_some_and(|d| Instant::now() >= d) || chunk.is_empty() {
            flush(&mut chunk, first)?;
            deadline = None;
        }
        shared.advance(cursor);
    }
    flush(&mut chunk, first)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_hold_evenly_spaced_runs_in_order_and_at_most_the_row_limit() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny.toml");
        let plan = Plan::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        // Runs 3 and 4 done earlier: the chunk must not run across the gap.
        let todo = [0, 1, 2, 5, 6, 7, 8];
        let mut chunks: Vec<(usize, Vec<usize>)> = Vec::new();
        let chunking = Chunking {
            rows: 3,
            seconds: 1e6,
        };
        run_in_chunks(&plan, &todo, 2, 1, chunking, &|| {}, &mut |first, rows| {
            let ids = rows
                .iter()
                .map(|r| r.split(',').next().unwrap().parse().unwrap())
                .collect();
            chunks.push((first, ids));
            Ok(())
        })
        .unwrap();
        assert_eq!(
            chunks,
            vec![(0, vec![0, 1, 2]), (5, vec![5, 6, 7]), (8, vec![8])]
        );
    }

    #[test]
    fn an_error_of_commit_stops_the_sweep() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny.toml");
        let plan = Plan::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let todo: Vec<usize> = (0..12).collect();
        let mut calls = 0;
        let chunking = Chunking {
            rows: 2,
            seconds: 1e6,
        };
        let e = run_in_chunks(&plan, &todo, 2, 1, chunking, &|| {}, &mut |_, _| {
            calls += 1;
            Err(SweepError::Io {
                path: "chunk.csv".into(),
                source: std::io::Error::other("disk full"),
            })
        })
        .unwrap_err();
        assert_eq!(calls, 1);
        let SweepError::Io { source, .. } = e else {
            panic!("not the commit's error: {e}")
        };
        assert_eq!(source.to_string(), "disk full");
    }
}
