//! Sweeps give the same table whatever the threads, interruptions and shards.

use std::path::{Path, PathBuf};

use multiaxle_sweep::store::{self, Chunk};
use multiaxle_sweep::{merge, run_sweep, Chunking, Plan, Shard, SweepOptions, SweepReport};

fn plan() -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny.toml");
    Plan::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("multiaxle-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn options(out: &Path, jobs: usize, shard: Shard, max_runs: Option<usize>) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        jobs,
        shard,
        max_runs,
        chunking: Chunking::default(),
    }
}

fn sweep(
    plan: &Plan,
    out: &Path,
    jobs: usize,
    shard: Shard,
    max_runs: Option<usize>,
) -> SweepReport {
    run_sweep(plan, &options(out, jobs, shard, max_runs), &|_, _| {})
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A sweep in chunks of at most `rows` rows.
fn sweep_chunked(
    plan: &Plan,
    out: &Path,
    jobs: usize,
    rows: usize,
    max_runs: Option<usize>,
) -> SweepReport {
    let mut o = options(out, jobs, Shard::ALL, max_runs);
    o.chunking.rows = rows;
    run_sweep(plan, &o, &|_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

/// The index lines of folder `dir`, as chunks.
fn index(dir: &Path) -> Vec<Chunk> {
    let text = std::fs::read_to_string(dir.join("index.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(store::INDEX_HEADER));
    lines
        .map(|l| Chunk::parse(l, 1000).unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect()
}

/// The run ids in the rows of the chunk files of `dir` (read as plain CSV, not through the
/// store), in file order.
fn chunk_row_ids(dir: &Path) -> Vec<usize> {
    let mut ids = Vec::new();
    for c in index(dir) {
        let text = std::fs::read_to_string(dir.join("chunks").join(c.file_name())).unwrap();
        for line in text.lines().skip(1) {
            ids.push(line.split(',').next().unwrap().parse().unwrap());
        }
    }
    ids
}

fn table(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("results.csv")).unwrap()
}

#[test]
fn tables_are_identical_for_one_and_two_threads_after_an_interruption_and_from_shards() {
    let plan = plan();
    let n = plan.run_count();
    assert_eq!(n, 12);

    // Determinism: 1 thread against 2 threads.
    let one = temp_dir("jobs1");
    let two = temp_dir("jobs2");
    let r1 = sweep(&plan, &one, 1, Shard::ALL, None);
    assert_eq!((r1.ran, r1.already_done, r1.slice_runs), (12, 0, 12));
    sweep(&plan, &two, 2, Shard::ALL, None);
    let reference = table(&one);
    assert_eq!(reference, table(&two), "jobs 1 and jobs 2 differ");
    let text = String::from_utf8(reference.clone()).unwrap();
    assert_eq!(text.lines().count(), 1 + n);
    for (i, line) in text.lines().skip(1).enumerate() {
        assert!(
            line.starts_with(&format!("{i},")),
            "sorted by run id: {line}"
        );
    }

    // Resume: 5 runs, then the rest. Chunk files of the first call are not rewritten.
    let part = temp_dir("resume");
    let r = sweep(&plan, &part, 2, Shard::ALL, Some(5));
    assert_eq!((r.ran, r.already_done, r.chunks_written), (5, 0, 1));
    assert!(r.table.is_none(), "no table before the slice is complete");
    assert!(!part.join("results.csv").exists());
    let first = part.join("chunks").join(store::chunk_name(0, 1, 5));
    let written = std::fs::metadata(&first).unwrap().modified().unwrap();
    let r = sweep(&plan, &part, 1, Shard::ALL, None);
    assert_eq!(
        (r.already_done, r.ran),
        (5, 7),
        "finished runs are not redone"
    );
    assert_eq!(
        std::fs::metadata(&first).unwrap().modified().unwrap(),
        written
    );
    assert_eq!(reference, table(&part), "resumed table differs");
    let r = sweep(&plan, &part, 2, Shard::ALL, None);
    assert_eq!(
        (r.already_done, r.ran),
        (12, 0),
        "a finished sweep runs nothing"
    );

    // Shards 1/3, 2/3, 3/3 (different thread counts), merged.
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let d = temp_dir(&format!("shard{k}"));
            let r = sweep(&plan, &d, k % 2 + 1, Shard { index: k, count: 3 }, None);
            assert_eq!(r.slice_runs, 4);
            let t = String::from_utf8(table(&d)).unwrap();
            for line in t.lines().skip(1) {
                let id: usize = line.split(',').next().unwrap().parse().unwrap();
                assert_eq!(id % 3, k - 1, "shard {k}/3 holds run {id}");
            }
            d
        })
        .collect();
    let merged = temp_dir("merged");
    let (_, rows) = merge(&shards, &merged).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rows, n);
    assert_eq!(
        reference,
        table(&merged),
        "merged shards differ from the unsharded table"
    );
    // A merged folder merges again to the same table.
    let again = temp_dir("merged-again");
    merge(std::slice::from_ref(&merged), &again).unwrap();
    assert_eq!(reference, table(&again));
    // A missing shard is an error naming the missing runs.
    let e = merge(&shards[..2], &temp_dir("merged-missing"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("4 of 12 runs"), "{e}");

    // Shards of one chunk each: a 12-run sweep in three shards is 3 chunk files in all.
    for d in &shards {
        assert_eq!(index(d).len(), 1, "{d:?}");
    }

    for d in [one, two, part, merged, again].iter().chain(&shards) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_folder_of_another_plan_is_refused() {
    let plan = plan();
    let dir = temp_dir("other-plan");
    sweep(&plan, &dir, 1, Shard::ALL, Some(1));
    let text = plan.text.replace("stop = 0.7", "stop = 0.5");
    let other = Plan::from_source(
        &plan.file,
        &text,
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .as_path(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let e = run_sweep(&other, &options(&dir, 1, Shard::ALL, None), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("another plan"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_errors_name_the_field() {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let text = std::fs::read_to_string(base.join("tiny.toml")).unwrap();
    let cases = [
        ("step = 0.2", "step = -0.2", "grid[1].step"),
        (
            "\"edrive\", \"mdrive\"",
            "\"edrive\", \"xdrive\"",
            "grid[0].values[1]",
        ),
        ("param = \"mu\"", "param = \"muu\"", "grid[1].param"),
        ("n = 2", "n = 0", "sample.n"),
        ("seed = 11", "sed = 11", "sample.sed"),
        ("body.mass_kg", "body.mas_kg", "sample.ranges[0]"),
        ("max = 0.8", "max = 1.8", "sample.ranges[2].max"),
        (
            "\"scenario.duration_s\" = 1.5",
            "\"scenario.duration_s\" = -1.5",
            "fixed.scenario.duration_s",
        ),
        // Issue 17: unbounded requests, refused before any sampling or run.
        ("n = 2", "n = 1000000000000", "sample.n"),
        (
            "\"scenario.duration_s\" = 1.5",
            "\"scenario.duration_s\" = 1e7",
            "fixed.scenario.duration_s",
        ),
        (
            "\"scenario.duration_s\" = 1.5",
            "\"scenario.duration_s\" = 1e300",
            "fixed.scenario.duration_s",
        ),
        // Issue 17: names that would leave the output folder.
        ("name = \"tiny\"", "name = \"../../x\"", "name"),
        ("name = \"tiny\"", "name = \"/abs/x\"", "name"),
        ("name = \"tiny\"", "name = \"\"", "name"),
    ];
    for (from, to, field) in cases {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let e = Plan::from_source("bad.toml", &bad, &base).unwrap_err();
        assert_eq!(e.field, field, "{to}: {e}");
        assert!(e.position.is_some(), "{e}");
    }
}

#[test]
fn shards_parse_one_based() {
    assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 1, count: 4 });
    for bad in ["0/4", "5/4", "1/0", "x", "1/", "2"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    let s = Shard { index: 2, count: 3 };
    assert_eq!(s.ids(8).collect::<Vec<_>>(), vec![1, 4, 7]);
}

/// Issue 17: `--jobs 100000` is refused before anything is written.
#[test]
fn too_many_jobs_are_refused_before_any_work() {
    let dir = temp_dir("jobs");
    let e = run_sweep(
        &plan(),
        &options(&dir, 100_000, Shard::ALL, None),
        &|_, _| {},
    )
    .expect_err("refused")
    .to_string();
    assert!(e.contains("--jobs") && e.contains("1024"), "{e}");
    assert!(!dir.exists(), "nothing written");
}

/// Issue 17: a row with an extra field made a ragged `results.csv`; merge and resume refuse
/// it, naming the file and line.
#[test]
fn a_row_with_an_extra_field_is_refused_by_merge_and_resume() {
    let plan = plan();
    let dir = temp_dir("ragged");
    // A finished folder of the real plan, built by hand: one chunk of every run's row with
    // the header's number of fields, one with an extra field; the index line matches the
    // file, as if a faulty version had written it.
    let manifest = multiaxle_sweep::manifest(&plan);
    let fields = manifest.header.split(',').count();
    std::fs::create_dir_all(dir.join("chunks")).unwrap();
    std::fs::write(dir.join("plan.toml"), &plan.text).unwrap();
    std::fs::write(dir.join("sweep.toml"), toml::to_string(&manifest).unwrap()).unwrap();
    let mut text = format!("{}\n", manifest.header);
    for id in 0..manifest.runs {
        let extra = if id == 3 { ",surplus" } else { "" };
        text.push_str(&format!("{id}{}{extra}\n", ",0".repeat(fields - 1)));
    }
    let chunk = Chunk {
        first: 0,
        stride: 1,
        rows: manifest.runs,
        not_completed: 0,
        bytes: text.len() as u64,
        hash: store::fnv_of(text.as_bytes()),
    };
    std::fs::write(dir.join("chunks").join(chunk.file_name()), &text).unwrap();
    std::fs::write(
        dir.join("index.csv"),
        format!("{}\n{}", store::INDEX_HEADER, chunk.index_line()),
    )
    .unwrap();
    let e = merge(std::slice::from_ref(&dir), &dir.join("merged"))
        .unwrap_err()
        .to_string();
    // Line 5: the header, then runs 0, 1, 2, 3.
    assert!(
        e.contains("000000000-1-12.csv:5:") && e.contains("fields"),
        "{e}"
    );
    let e = run_sweep(&plan, &options(&dir, 1, Shard::ALL, Some(0)), &|_, _| {})
        .expect_err("resume refuses")
        .to_string();
    assert!(e.contains("000000000-1-12.csv:5:"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 15: a kill between a chunk's rename and its index line, or during the index line,
/// loses only that chunk's runs; everything else is kept and nothing is done twice.
#[test]
fn a_resume_redoes_only_the_chunk_that_was_not_recorded() {
    let plan = plan();
    let whole = temp_dir("chunk-ref");
    sweep(&plan, &whole, 2, Shard::ALL, None);
    let reference = table(&whole);

    // 12 runs in chunks of 4, stopped after 8: chunks of runs 0–3 and 4–7.
    let dir = temp_dir("chunk-resume");
    let r = sweep_chunked(&plan, &dir, 2, 4, Some(8));
    assert_eq!((r.ran, r.chunks_written), (8, 2));
    let chunks = index(&dir);
    assert_eq!(
        chunks
            .iter()
            .map(|c| (c.first, c.stride, c.rows))
            .collect::<Vec<_>>(),
        vec![(0, 1, 4), (4, 1, 4)]
    );
    assert_eq!(chunk_row_ids(&dir), (0..8).collect::<Vec<_>>());

    // As if killed after renaming chunk 4–7 into place but before its index line was whole:
    // the line is torn. A temporary file of an interrupted write and an unrecorded chunk file
    // of runs 8–11 (renamed, then killed before the append) lie in chunks/ too, and one of
    // runs 8–10 (as if an earlier call had chunked them otherwise).
    let text = std::fs::read_to_string(dir.join("index.csv")).unwrap();
    let torn = &text[..text.len() - 10];
    std::fs::write(dir.join("index.csv"), torn).unwrap();
    let chunks_dir = dir.join("chunks");
    std::fs::write(chunks_dir.join(".000000008-1-4.csv.999.tmp"), "8,0,half").unwrap();
    std::fs::write(chunks_dir.join(store::chunk_name(8, 1, 4)), "stale").unwrap();
    std::fs::write(chunks_dir.join(store::chunk_name(8, 1, 3)), "stale").unwrap();
    std::fs::write(chunks_dir.join("notes.txt"), "a user's file").unwrap();
    std::fs::write(dir.join(".results.csv.999.tmp"), "run_id,half a table").unwrap();
    let kept = chunks_dir.join(store::chunk_name(0, 1, 4));
    let kept_time = std::fs::metadata(&kept).unwrap().modified().unwrap();

    let status = multiaxle_sweep::status(&plan, &dir, Shard::ALL)
        .unwrap()
        .unwrap();
    assert_eq!((status.done, status.chunks, status.torn), (4, 1, true));

    let r = sweep_chunked(&plan, &dir, 2, 4, None);
    assert_eq!((r.already_done, r.ran, r.chunks_dropped), (4, 8, 1));
    assert_eq!(
        std::fs::metadata(&kept).unwrap().modified().unwrap(),
        kept_time
    );
    assert_eq!(reference, table(&dir));
    // Each run once in the chunks; no temporary or unrecorded chunk file left, a user's
    // file left alone.
    assert_eq!(chunk_row_ids(&dir), (0..12).collect::<Vec<_>>());
    let mut names: Vec<String> = std::fs::read_dir(&chunks_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "000000000-1-4.csv",
            "000000004-1-4.csv",
            "000000008-1-4.csv",
            "notes.txt"
        ]
    );
    assert!(!dir.join(".results.csv.999.tmp").exists());

    // A chunk file deleted by hand: its runs are done again; one changed in place is an
    // error of merge naming it.
    std::fs::remove_file(chunks_dir.join(store::chunk_name(4, 1, 4))).unwrap();
    let merged = temp_dir("chunk-merge");
    let e = merge(std::slice::from_ref(&dir), &merged)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("000000004-1-4.csv") && e.contains("missing"),
        "{e}"
    );
    let r = sweep_chunked(&plan, &dir, 1, 4, None);
    assert_eq!((r.already_done, r.ran, r.chunks_dropped), (8, 4, 1));
    assert_eq!(reference, table(&dir));
    let path = chunks_dir.join(store::chunk_name(0, 1, 4));
    let bytes = std::fs::read(&path).unwrap();
    let changed = String::from_utf8(bytes)
        .unwrap()
        .replacen("completed", "completeD", 1);
    std::fs::write(&path, changed).unwrap();
    let e = merge(std::slice::from_ref(&dir), &merged)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("000000000-1-4.csv") && e.contains("changed"),
        "{e}"
    );

    for d in [whole, dir, merged] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Chunks close when their time is up, not only when full: with a limit shorter than a run,
/// each row of a one-thread sweep is a chunk of its own. The table does not change.
#[test]
fn a_chunk_closes_when_its_time_is_up() {
    let plan = plan();
    let dir = temp_dir("chunk-time");
    let mut o = options(&dir, 1, Shard::ALL, None);
    o.chunking = Chunking {
        rows: 1000,
        seconds: 1e-9,
    };
    let r = run_sweep(&plan, &o, &|_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.chunks_written, 12);
    let whole = temp_dir("chunk-time-ref");
    let r = sweep(&plan, &whole, 1, Shard::ALL, None);
    assert_eq!(r.chunks_written, 1);
    assert_eq!(table(&whole), table(&dir));
    for bad in [
        Chunking {
            rows: 0,
            seconds: 1.0,
        },
        Chunking {
            rows: 10,
            seconds: 0.0,
        },
        Chunking {
            rows: 10,
            seconds: f64::NAN,
        },
    ] {
        let mut o = options(&temp_dir("chunk-bad"), 1, Shard::ALL, None);
        o.chunking = bad;
        let e = run_sweep(&plan, &o, &|_, _| {}).unwrap_err().to_string();
        assert!(e.contains("--chunk-"), "{e}");
    }
    for d in [whole, dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A folder written by the older layout (a file per run, no `store` in sweep.toml), or with
/// an edited index line, is refused with the file named, not half-read.
#[test]
fn an_old_layout_folder_and_an_edited_index_are_refused() {
    let plan = plan();
    let dir = temp_dir("old-layout");
    let m = multiaxle_sweep::manifest(&plan);
    std::fs::create_dir_all(dir.join("runs")).unwrap();
    let old = toml::to_string(&m).unwrap().replace("store = 2\n", "");
    assert!(!old.contains("store"));
    std::fs::write(dir.join("sweep.toml"), old).unwrap();
    let e = run_sweep(&plan, &options(&dir, 1, Shard::ALL, None), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("sweep.toml") && e.contains("runs/"), "{e}");
    let e = merge(std::slice::from_ref(&dir), &temp_dir("old-merge"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("another version"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);

    let dir = temp_dir("edited-index");
    sweep_chunked(&plan, &dir, 1, 5, None);
    let text = std::fs::read_to_string(dir.join("index.csv")).unwrap();
    std::fs::write(dir.join("index.csv"), text.replacen(",5,0,", ",5,7,", 1)).unwrap();
    let e = run_sweep(&plan, &options(&dir, 1, Shard::ALL, None), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("index.csv:2:"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The count of runs not completed is the same from the index (before the slice is complete)
/// and from the table, and matches the statuses in the rows, read with a CSV reader.
#[test]
fn runs_not_completed_are_counted_from_the_index_and_the_table() {
    // 40–120 km/h step steers on μ 0.2 and 0.8: the fast ones spin.
    let text = r#"
name = "spins"
vehicle = "paper-8x8"
scenario = "scenarios/step-steer-40kmh-mu08.toml"
[fixed]
"scenario.duration_s" = 4.0
[[grid]]
param = "speed_kmh"
values = [40.0, 90.0, 120.0]
[[grid]]
param = "mu"
values = [0.2, 0.8]
"#;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let plan = Plan::from_source("spins.toml", text, &root).unwrap_or_else(|e| panic!("{e}"));
    let dir = temp_dir("not-completed");
    let statuses = |csv_text: &str| -> Vec<String> {
        let mut r = csv::Reader::from_reader(csv_text.as_bytes());
        let col = r
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "status")
            .unwrap();
        r.records()
            .map(|rec| rec.unwrap()[col].to_string())
            .collect()
    };
    let r = sweep_chunked(&plan, &dir, 2, 2, Some(4));
    let mut first_four = Vec::new();
    for c in index(&dir) {
        let t = std::fs::read_to_string(dir.join("chunks").join(c.file_name())).unwrap();
        first_four.extend(statuses(&t));
    }
    assert_eq!(first_four.len(), 4);
    let failed = first_four.iter().filter(|s| *s != "completed").count();
    assert_eq!(r.not_completed, failed);
    let r = sweep_chunked(&plan, &dir, 2, 2, None);
    let all = statuses(&String::from_utf8(table(&dir)).unwrap());
    let failed = all.iter().filter(|s| *s != "completed").count();
    assert!(failed > 0 && failed < all.len(), "{all:?}");
    assert_eq!(r.not_completed, failed);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run found in two folders must have the same row in both: the same folder twice merges to
/// the table, a folder whose row differs (rewritten consistently with its index, as another
/// program version would write it) is refused naming the run and both chunk files.
#[test]
fn a_run_with_two_different_rows_is_refused_by_merge() {
    let plan = plan();
    let a = temp_dir("dup-a");
    sweep_chunked(&plan, &a, 2, 5, None);
    let reference = table(&a);
    let merged = temp_dir("dup-merged");
    merge(&[a.clone(), a.clone()], &merged).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(reference, table(&merged));

    let b = temp_dir("dup-b");
    std::fs::create_dir_all(b.join("chunks")).unwrap();
    for f in ["sweep.toml", "plan.toml"] {
        std::fs::copy(a.join(f), b.join(f)).unwrap();
    }
    let mut lines = vec![store::INDEX_HEADER.to_string()];
    for c in index(&a) {
        let mut text = std::fs::read_to_string(a.join("chunks").join(c.file_name())).unwrap();
        if c.first == 5 {
            // Run 7's friction value, in the row only.
            let row7 = text
                .lines()
                .find(|l| l.starts_with("7,"))
                .unwrap()
                .to_string();
            text = text.replace(&row7, &row7.replacen(",0.", ",9.", 1));
        }
        let c = Chunk {
            bytes: text.len() as u64,
            hash: store::fnv_of(text.as_bytes()),
            ..c
        };
        std::fs::write(b.join("chunks").join(c.file_name()), &text).unwrap();
        lines.push(c.index_line().trim_end().to_string());
    }
    std::fs::write(b.join("index.csv"), lines.join("\n") + "\n").unwrap();
    let bad = temp_dir("dup-bad");
    let e = merge(&[a.clone(), b.clone()], &bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("run 7 has two different rows") && e.contains("000000005-1-5.csv"),
        "{e}"
    );
    for d in [a, b, merged, bad] {
        let _ = std::fs::remove_dir_all(d);
    }
}
