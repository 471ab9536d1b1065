//! The one parallel job runner of the paper's experiments and studies: a fixed list of
//! independent runs shared out to worker threads, the results kept in list order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use multiaxle_sim::run::RunOptions;
use multiaxle_sim::DesignCache;

use crate::experiments::ExperimentError;

/// Run options whose driver gain designs come from and go to `designs`, shared by every run
/// they are given to: the paper's runs are of one vehicle and one driver, so most designs
/// repeat, across the experiments and the allocation study alike ([`crate::build`] makes
/// one cache for both). A cached design is bit for bit a fresh one, so the paper's numbers
/// do not depend on it (nor on which runs, in which order and on which threads, filled it).
pub(crate) fn shared_designs(designs: &Arc<DesignCache>) -> RunOptions {
    RunOptions {
        design_cache: Some(Arc::clone(designs)),
        ..RunOptions::default()
    }
}

/// Worker threads for `threads` (0: one per core), at most one per job.
fn workers(threads: usize, jobs: usize) -> usize {
    let n = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    };
    n.min(jobs.max(1))
}

/// Runs `work` on every job of `jobs` on `threads` worker threads (0: one per core); `start`
/// is told the index of each job as it begins (from several threads). The results come back
/// in the order of `jobs`, so what a caller builds from them does not depend on the number of
/// threads or their timing. A worker that panics takes the caller with it (as a run would).
pub(crate) fn run_jobs<J: Sync, T: Send>(
    jobs: &[J],
    threads: usize,
    start: &(dyn Fn(usize, &J) + Sync),
    work: &(dyn Fn(&J) -> T + Sync),
) -> Result<Vec<T>, ExperimentError> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..workers(threads, jobs.len()) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(job) = jobs.get(i) else { break };
                start(i, job);
                let out = work(job);
                if let Ok(mut r) = results.lock() {
                    r[i] = Some(out);
                }
            });
        }
    });
    results
        .into_inner()
        .map_err(|_| ExperimentError::Input("a worker thread panicked".into()))?
        .into_iter()
        .map(|r| r.ok_or_else(|| ExperimentError::Input("a run did not finish".into())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every job runs once and its result lands at its own index, whatever the threads.
    #[test]
    fn results_in_job_order_for_any_thread_count() {
        let jobs: Vec<u64> = (0..37).collect();
        let started = AtomicUsize::new(0);
        for threads in [0, 1, 3, 64] {
            started.store(0, Ordering::SeqCst);
            let out = run_jobs(
                &jobs,
                threads,
                &|_, _| {
                    started.fetch_add(1, Ordering::SeqCst);
                },
                &|&j| j * j,
            )
            .unwrap();
            assert_eq!(out, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
            assert_eq!(started.load(Ordering::SeqCst), jobs.len());
        }
    }

    #[test]
    fn no_jobs_no_results() {
        let out = run_jobs::<u8, u8>(&[], 0, &|_, _| {}, &|&j| j).unwrap();
        assert!(out.is_empty());
    }
}
