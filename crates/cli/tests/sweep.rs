//! `multiaxle sweep` and `multiaxle bench` as a user runs them: a sweep killed mid-way and
//! restarted, shards and their merge, all giving the table of one uninterrupted run.

use std::path::{Path, PathBuf};
use std::time::Duration;

mod common;

use common::{bin, multiaxle, ok};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("cli-sweep", name)
}

/// A plan of `n` 1 s step steers (a grid over speed, 0.5 km/h apart), written into `dir`.
fn write_plan(dir: &Path, n: usize) -> PathBuf {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/step-steer-40kmh-mu08.toml")
        .display()
        .to_string()
        .replace('\\', "/");
    let text = format!(
        r#"name = "cli-test"
vehicle = "paper-8x8"
scenario = "{scenario}"

[fixed]
"scenario.duration_s" = 1.0
"scenario.maneuver.start_time_s" = 0.2
"scenario.speed.hold_at_t_s" = 0.2

[[grid]]
param = "speed_kmh"
start = 30.0
stop = {stop}
step = 0.5
"#,
        stop = 30.0 + 0.5 * (n as f64 - 1.0)
    );
    let path = dir.join("plan.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_killed_sweep_resumes_and_shards_merge_to_the_unsharded_table() {
    let dir = temp_dir("main");
    let plan = write_plan(&dir, 200);
    let plan_s = plan.to_str().unwrap();
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();

    let stdout = ok(&multiaxle(&[
        "sweep",
        plan_s,
        "--check",
        "--out",
        &out("one"),
    ]));
    assert!(
        stdout.contains("200 runs") && stdout.contains("nothing run yet"),
        "{stdout}"
    );

    ok(&multiaxle(&[
        "sweep",
        plan_s,
        "--jobs",
        "1",
        "--out",
        &out("one"),
    ]));
    let reference = std::fs::read(dir.join("one/results.csv")).unwrap();
    ok(&multiaxle(&[
        "sweep",
        plan_s,
        "--jobs",
        "2",
        "--out",
        &out("two"),
    ]));
    assert_eq!(
        reference,
        std::fs::read(dir.join("two/results.csv")).unwrap()
    );

    // Kill -9 in the middle of a chunk (chunks of 5 rows), then resume.
    kill_mid_chunk_and_resume(plan_s, &dir.join("killed"), &reference);

    // Shards 1/2 and 2/2, merged.
    for k in ["1/2", "2/2"] {
        let name = format!("shard{}", &k[..1]);
        ok(&multiaxle(&[
            "sweep",
            plan_s,
            "--shard",
            k,
            "--out",
            &out(&name),
        ]));
    }
    let stdout = ok(&multiaxle(&[
        "sweep",
        "merge",
        &out("shard1"),
        &out("shard2"),
        "--out",
        &out("merged"),
    ]));
    assert!(stdout.contains("200 runs"), "{stdout}");
    assert_eq!(
        reference,
        std::fs::read(dir.join("merged/results.csv")).unwrap()
    );

    // The check before a merge reads the indexes only.
    let stdout = ok(&multiaxle(&[
        "sweep",
        "merge",
        "--check",
        &out("shard1"),
        &out("shard2"),
    ]));
    assert!(stdout.contains("all 200 runs"), "{stdout}");
    let stdout = ok(&multiaxle(&[
        "sweep",
        plan_s,
        "--check",
        "--shard",
        "1/2",
        "--out",
        &out("shard1"),
    ]));
    assert!(
        stdout.contains("100 of 100 runs done, in 1 chunks"),
        "{stdout}"
    );
    let o = multiaxle(&["sweep", "merge", "--check", &out("shard1")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("100 of 200 runs"));

    // Merging an incomplete set fails with a message, not a panic.
    let o = multiaxle(&["sweep", "merge", &out("shard1"), "--out", &out("bad")]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("100 of 200 runs") && !stderr.contains("panicked"),
        "{stderr}"
    );

    let o = multiaxle(&["sweep", plan_s, "--shard", "3/2"]);
    assert!(!o.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Ids of the rows of the chunk files that the whole lines of `dir/index.csv` list, read as
/// plain CSV.
fn committed_ids(dir: &Path) -> Vec<usize> {
    let index = std::fs::read_to_string(dir.join("index.csv")).unwrap_or_default();
    let mut ids = Vec::new();
    for line in index
        .split_inclusive('\n')
        .skip(1)
        .filter(|l| l.ends_with('\n'))
    {
        let name = line.split(',').next().unwrap();
        let text = std::fs::read_to_string(dir.join("chunks").join(name)).unwrap();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        let listed: usize = line.split(',').nth(3).unwrap().parse().unwrap();
        assert_eq!(rows.len(), listed, "{name}: a chunk on disk is whole");
        ids.extend(
            rows.iter()
                .map(|r| r.split(',').next().unwrap().parse::<usize>().unwrap()),
        );
    }
    ids
}

/// The number before `what` in `text` ("12 done before").
fn count_before(text: &str, what: &str) -> usize {
    let head = &text[..text.find(what).unwrap_or_else(|| panic!("{what}: {text}"))];
    head.split_whitespace().last().unwrap().parse().unwrap()
}

/// Issue 15: SIGKILL while a sweep fills a chunk loses only that chunk's unfinished runs.
/// Counts rows: every row in a recorded chunk before the kill is kept (not run again), the
/// resumed call runs exactly the others, and the final table has each run once.
fn kill_mid_chunk_and_resume(plan: &str, out: &Path, reference: &[u8]) {
    let out_s = out.to_str().unwrap();
    let args = [
        "sweep",
        plan,
        "--jobs",
        "2",
        "--chunk-rows",
        "5",
        "--out",
        out_s,
    ];
    let mut child = bin().args(args).spawn().unwrap();
    // Wait for three finished chunks, so that the kill falls in the middle of the sweep.
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    while committed_ids(out).len() < 15 && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !out.join("results.csv").exists(),
        "the sweep ended before it was killed; give the test plan more runs"
    );
    let before = committed_ids(out);
    assert!(before.len() >= 15, "no chunk within 60 s");
    assert_eq!(before.len() % 5, 0, "only whole chunks of 5 are recorded");
    assert_eq!(
        before,
        (0..before.len()).collect::<Vec<_>>(),
        "chunks in run order"
    );

    let stdout = ok(&multiaxle(&args));
    assert!(stdout.contains("wrote"), "{stdout}");
    let kept = count_before(&stdout, "done before");
    let ran = count_before(&stdout, "run now");
    assert_eq!(kept, before.len(), "every recorded row is kept: {stdout}");
    assert_eq!(
        ran,
        200 - kept,
        "only the unrecorded runs are run again: {stdout}"
    );
    let after = committed_ids(out);
    assert_eq!(
        after,
        (0..200).collect::<Vec<_>>(),
        "each run once in the chunks"
    );
    let table = std::fs::read(out.join("results.csv")).unwrap();
    let text = String::from_utf8(table.clone()).unwrap();
    let ids: Vec<usize> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(ids, (0..200).collect::<Vec<_>>(), "no run lost or doubled");
    assert_eq!(reference, &table[..]);
}

#[test]
fn bench_json_lists_the_standard_runs() {
    let stdout = ok(&multiaxle(&["bench", "--json", "--repeat", "1"]));
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let list = v.as_array().unwrap();
    assert!(list.len() >= 3);
    let names: Vec<&str> = list.iter().map(|o| o["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"dlc-80kmh-mu04/edrive"), "{names:?}");
    for o in list {
        for key in [
            "sim_seconds",
            "wall_seconds",
            "real_time_factor",
            "ns_per_tire_step",
            "step_seconds",
        ] {
            let x = o[key].as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite() && x > 0.0, "{key} of {o}");
        }
    }
}

#[test]
fn the_shipped_plan_of_the_slurm_example_checks() {
    // The job-array script (which README and docs/sweeps.md submit, and CI runs on a real
    // Slurm cluster) defaults to a shipped plan; it must exist and be valid, with the run
    // count docs/sweeps.md states for it.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let script = std::fs::read_to_string(root.join("scripts/slurm-array.sh")).unwrap();
    let default_plan = script
        .lines()
        .find_map(|l| l.strip_prefix("plan=${1:-"))
        .and_then(|l| l.strip_suffix('}'))
        .expect("slurm-array.sh sets plan=${1:-PLAN}");
    assert_eq!(default_plan, "plans/mu-speed-mass.toml");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(
        readme.contains("sbatch --array=1-16 scripts/slurm-array.sh plans/mu-speed-mass.toml"),
        "README submits the shipped script"
    );
    let out = multiaxle(&[
        "sweep",
        root.join(default_plan).to_str().unwrap(),
        "--check",
    ]);
    let text = ok(&out);
    assert!(text.contains("672 runs"), "{text}");
}
