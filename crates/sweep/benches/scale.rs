//! Scale of the result store (issue 15): a sweep of 10⁵ runs on 2 worker threads, then its
//! merge. Prints the files the sweep left on disk (target ≤ runs / 500), the peak resident
//! memory of this process during the sweep (target ≤ 200 MB) and the wall time of
//! `sweep merge` of the 10⁵ rows (target ≤ 10 s).
//!
//! ```sh
//! cargo bench -p multiaxle-sweep --bench scale
//! MULTIAXLE_SCALE_RUNS=1000000 cargo bench -p multiaxle-sweep --bench scale   # other sizes
//! ```
//!
//! The runs are real closed-loop runs made cheap: the 40 km/h step steer of the default
//! vehicle cut to 0.05 s (25 plant steps, 5 controller samples), on a grid of speed × friction,
//! so each run still builds its vehicle and controller, runs, and writes a full row. That
//! stand-in makes the store, not the physics, the larger cost.

use std::path::{Path, PathBuf};
use std::time::Instant;

use multiaxle_sweep::{run_sweep, Chunking, Plan, Shard, SweepOptions};

/// A plan of `speeds × 100` runs of 0.05 s: speed_kmh from 20 in steps of 0.01, μ from 0.3
/// in steps of 0.005.
fn plan(runs: usize) -> Plan {
    let speeds = runs.div_ceil(100);
    let text = format!(
        r#"name = "scale"
vehicle = "paper-8x8"
scenario = "scenarios/step-steer-40kmh-mu08.toml"

[fixed]
"scenario.duration_s" = 0.05
"scenario.maneuver.start_time_s" = 0.01
"scenario.speed.hold_at_t_s" = 0.01

[[grid]]
param = "speed_kmh"
start = 20.0
stop = {stop}
step = 0.01

[[grid]]
param = "mu"
start = 0.3
stop = 0.7951
step = 0.005
"#,
        stop = 20.0 + 0.01 * (speeds as f64 - 1.0) + 0.001
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Plan::from_source("scale.toml", &text, &root).unwrap_or_else(|e| panic!("{e}"))
}

/// Files under `dir`, recursively.
fn count_files(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| {
                    let p = e.path();
                    if p.is_dir() {
                        count_files(&p)
                    } else {
                        1
                    }
                })
                .sum()
        })
        .unwrap_or(0)
}

/// A field of `/proc/self/status` in kB (Linux), e.g. `VmHWM`, the peak resident memory.
fn proc_status_kb(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resets the peak-memory mark, so that the next phase is measured on its own (Linux ≥ 4.0).
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn mb(kb: Option<u64>) -> String {
    kb.map_or("n/a".into(), |k| format!("{:.1} MB", k as f64 / 1024.0))
}

fn main() {
    // `cargo test --benches` runs bench targets without `--bench`: do not run 10⁵ runs then.
    if !std::env::args().any(|a| a == "--bench") {
        println!("scale: skipped (run it with `cargo bench -p multiaxle-sweep --bench scale`)");
        return;
    }
    let runs: usize = std::env::var("MULTIAXLE_SCALE_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let base = std::env::temp_dir().join(format!("multiaxle-scale-{}", std::process::id()));
    let out: PathBuf = base.join("sweep");
    let merged = base.join("merged");
    let _ = std::fs::remove_dir_all(&base);

    reset_peak();
    let t = Instant::now();
    let plan = plan(runs);
    let options = SweepOptions {
        out: out.clone(),
        jobs: 2,
        shard: Shard::ALL,
        max_runs: None,
        chunking: Chunking::default(),
    };
    let report = run_sweep(&plan, &options, &|_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let sweep_s = t.elapsed().as_secs_f64();
    let sweep_peak = proc_status_kb("VmHWM");
    assert!(report.table.is_some(), "the sweep is complete");
    let n = plan.run_count();
    let files = count_files(&out);

    let mut merge_s = Vec::new();
    reset_peak();
    for _ in 0..3 {
        let t = Instant::now();
        let (_, rows) = multiaxle_sweep::merge(std::slice::from_ref(&out), &merged)
            .unwrap_or_else(|e| panic!("{e}"));
        merge_s.push(t.elapsed().as_secs_f64());
        assert_eq!(rows, n);
    }
    let merge_peak = proc_status_kb("VmHWM");
    let same = std::fs::read(out.join("results.csv")).ok()
        == std::fs::read(merged.join("results.csv")).ok();
    merge_s.sort_by(f64::total_cmp);

    println!(
        "scale: {n} runs of 0.05 s (step steer), 2 worker threads, chunks of {} rows",
        options.chunking.rows
    );
    println!(
        "  sweep wall time          {sweep_s:.1} s ({:.0} runs/s)",
        n as f64 / sweep_s
    );
    println!("  files in the folder      {files} (target ≤ {})", n / 500);
    println!(
        "  peak memory, sweep       {} (target ≤ 200 MB)",
        mb(sweep_peak)
    );
    println!(
        "  merge wall time          {:.2} s best, {:.2} s median of 3 (target ≤ 10 s)",
        merge_s[0], merge_s[1]
    );
    println!("  peak memory, merge       {}", mb(merge_peak));
    println!("  merged table = sweep's   {same}");
    let _ = std::fs::remove_dir_all(&base);
}
