//! Issue 17, through the binary: bad input is an error (exit 2) naming the file and field,
//! never a panic, an unbounded run or a file outside the output folder; a killed run leaves
//! nothing that the next one does not clean.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

use common::multiaxle;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("robust", name)
}

fn refused(o: &Output, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for w in words {
        assert!(stderr.contains(w), "`{w}` missing from: {stderr}");
    }
}

const SHORT: &str = "name = \"short\"\nduration_s = 1.0\ninitial_speed_kmh = 40.0\n[road]\n\
                     mu = 0.8\n[maneuver]\nkind = \"step_steer\"\nangle_deg = 2.0\n\
                     start_time_s = 0.3\n";

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn vehicle_check_refuses_what_simulate_would() {
    let dir = temp_dir("check");
    let car = multiaxle_vehicle::BUILTINS[1].source;
    // A huge track used to panic in the linear model.
    let f = write(
        &dir,
        "track.toml",
        &car.replacen("track_m = 1.55", "track_m = 1e300", 1),
    );
    refused(&multiaxle(&["vehicle", "check", &f]), &["track.toml"]);
    // Soft springs ×1000: passed the check, then blew up.
    let f = write(
        &dir,
        "stiff.toml",
        &car.replace("spring_n_per_m = 28000.0", "spring_n_per_m = 28000000.0"),
    );
    refused(
        &multiaxle(&["vehicle", "check", &f]),
        &["stiff.toml", "wheel-hop"],
    );
    // An undriven axle used to pass the check and then fail in `simulate` without naming
    // the file; undriven axles are now allowed, and the check and a run agree on it.
    let second_motor = car.rfind("motor = \"wheel\"").unwrap();
    let undriven = format!("{}{}", &car[..second_motor], &car[second_motor + 15..]);
    let f = write(&dir, "undriven.toml", &undriven);
    let o = multiaxle(&["vehicle", "check", &f]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unbounded_requests_are_refused_before_any_work() {
    let dir = temp_dir("limits");
    let sc = write(&dir, "short.toml", SHORT);
    let out = dir.join("out");
    let o = multiaxle(&[
        "simulate",
        &sc,
        "--vehicle",
        "car-2axle",
        "--plant-step",
        "1e-9",
        "--out",
        out.to_str().unwrap(),
    ]);
    refused(&o, &["plant step"]);
    assert!(!out.exists(), "nothing written");
    let long = write(
        &dir,
        "long.toml",
        &SHORT.replace("duration_s = 1.0", "duration_s = 1e9"),
    );
    refused(
        &multiaxle(&["simulate", &long]),
        &["long.toml", "duration_s"],
    );
    let loads: Vec<String> = (1..=10_000).map(|i| (i * 10).to_string()).collect();
    let o = multiaxle(&[
        "tire",
        "curves",
        "--fz",
        &loads.join(","),
        "--out",
        out.to_str().unwrap(),
    ]);
    refused(&o, &["--fz", "at most"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scenario_names_cannot_leave_the_output_folder() {
    let dir = temp_dir("names");
    for name in ["../../x", "/abs/x", ""] {
        let sc = write(
            &dir,
            "bad.toml",
            &SHORT.replace("\"short\"", &format!("\"{name}\"")),
        );
        refused(
            &multiaxle(&["simulate", &sc, "--vehicle", "car-2axle"]),
            &["bad.toml", "field `name`"],
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_reused_out_folder_is_replaced_whole_and_leftovers_are_cleaned() {
    let dir = temp_dir("reuse");
    let sc = write(&dir, "short.toml", SHORT);
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    // A folder of other files is refused, not replaced.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let args = [
        "simulate",
        &sc,
        "--vehicle",
        "car-2axle",
        "--out",
        out.to_str().unwrap(),
    ];
    refused(
        &multiaxle(&args),
        &["not an earlier output", "summary.json"],
    );
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    // A file of an earlier run of another scenario, and what a run killed with -9 leaves.
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    std::fs::write(out.join("timeseries_mdrive.csv"), "stale").unwrap();
    let killed = dir.join(".run.staging-4294967295");
    std::fs::create_dir_all(&killed).unwrap();
    std::fs::write(killed.join(".timeseries.csv.4294967295.tmp"), "half").unwrap();
    let o = multiaxle(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").exists());
    assert!(
        !out.join("timeseries_mdrive.csv").exists(),
        "no mix of old and new files"
    );
    let hidden: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "leftovers: {hidden:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
