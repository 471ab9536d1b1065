//! Sweep throughput at 1 and 2 worker threads, to record how a sweep scales with cores
//! (target: ≥ 1.8× from 1 to 2). Each iteration runs the same 8 short runs: `sweep_throughput`
//! computes the rows only, `sweep_into_folder` is the whole `run_sweep` (ordered workers, the
//! chunk, the index and `results.csv`, into a fresh folder).
//!
//! ```sh
//! cargo bench -p multiaxle-sweep
//! ```

use std::path::Path;

use divan::counter::ItemsCount;
use divan::Bencher;
use multiaxle_sweep::{run_sweep, Chunking, Plan, Shard, SweepOptions};

fn main() {
    divan::main();
}

/// 8 runs of 1 s: a step steer at 40 km/h on four friction levels, E-drive and M-drive.
const PLAN: &str = r#"
name = "bench-throughput"
vehicle = "paper-8x8"
scenario = "scenarios/step-steer-40kmh-mu08.toml"

[fixed]
"scenario.duration_s" = 1.0
"scenario.maneuver.start_time_s" = 0.2
"scenario.speed.hold_at_t_s" = 0.2

[[grid]]
param = "controller"
values = ["edrive", "mdrive"]

[[grid]]
param = "mu"
values = [0.3, 0.5, 0.7, 0.9]
"#;

fn plan() -> Plan {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    match Plan::from_source("bench-throughput.toml", PLAN, &root) {
        Ok(p) => p,
        Err(e) => panic!("the benchmark plan is wrong: {e}"),
    }
}

#[divan::bench(args = [1, 2], sample_count = 5, sample_size = 1)]
fn sweep_throughput(bencher: Bencher, threads: usize) {
    let plan = plan();
    let ids: Vec<usize> = (0..plan.run_count()).collect();
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => panic!("cannot start {threads} threads: {e}"),
    };
    bencher
        .counter(ItemsCount::new(ids.len()))
        .bench(|| pool.install(|| multiaxle_sweep::rows(&plan, &ids)));
}

#[divan::bench(args = [1, 2], sample_count = 5, sample_size = 1)]
fn sweep_into_folder(bencher: Bencher, threads: usize) {
    let plan = plan();
    let base = std::env::temp_dir().join(format!("multiaxle-bench-sweep-{}", std::process::id()));
    let mut i = 0;
    bencher
        .counter(ItemsCount::new(plan.run_count()))
        .with_inputs(|| {
            i += 1;
            let out = base.join(format!("{threads}-{i}"));
            let _ = std::fs::remove_dir_all(&out);
            SweepOptions {
                out,
                jobs: threads,
                shard: Shard::ALL,
                max_runs: None,
                chunking: Chunking::default(),
            }
        })
        .bench_local_values(|options| match run_sweep(&plan, &options, &|_, _| {}) {
            Ok(r) => r,
            Err(e) => panic!("{e}"),
        });
    let _ = std::fs::remove_dir_all(&base);
}
