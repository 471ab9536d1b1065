//! The binary as a user runs it: outputs where it says, errors with non-zero exit and no panic.

use std::path::PathBuf;
use std::process::Command;

mod common;

use common::multiaxle;

fn temp_dir(name: &str) -> PathBuf {
    common::fresh_path("cli", name)
}

#[test]
fn gains_writes_csv_and_svg_for_the_default_vehicle() {
    let out = temp_dir("gains");
    let o = multiaxle(&[
        "gains",
        "--speeds",
        "10:120:10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("gains.csv") && stdout.contains("gains.svg"),
        "says what it wrote: {stdout}"
    );
    let csv = std::fs::read_to_string(out.join("gains.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "speed_kmh",
        "yaw_gain",
        "sideslip_gain",
        "yaw_gain_neutral",
        "g_ff1",
        "g_ff2",
    ] {
        assert!(header.contains(&col), "column {col}");
    }
    assert_eq!(lines.count(), 12);
    assert!(std::fs::read_to_string(out.join("gains.svg"))
        .unwrap()
        .contains("<svg"));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_vehicle_file_fails_cleanly() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let src = multiaxle_vehicle::BUILTINS[0]
        .source
        .replacen("track_m = 2.9", "track_m = 0.0", 1);
    let file = dir.join("bad.toml");
    std::fs::write(&file, src).unwrap();
    for args in [
        vec!["vehicle", "check", file.to_str().unwrap()],
        vec!["gains", "--vehicle", file.to_str().unwrap()],
    ] {
        let o = multiaxle(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("bad.toml") && stderr.contains("axles[0].track_m"),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let o = multiaxle(&["gains", "--speeds", "0:10:1"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn check_and_show_the_builtins() {
    let o = multiaxle(&["vehicle", "check", "paper-8x8"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(
        stdout.contains("oversteer") && stdout.contains("critical speed"),
        "{stdout}"
    );
    let o = multiaxle(&["vehicle", "show", "car-2axle"]);
    let shown = String::from_utf8_lossy(&o.stdout).into_owned();
    // What `show` prints is a valid vehicle file.
    multiaxle_vehicle::Vehicle::from_source("shown.toml", &shown, std::path::Path::new("."))
        .unwrap();
    let o = multiaxle(&["vehicle", "show"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("paper-8x8"));
}

#[test]
fn tire_curves_for_a_builtin_and_a_tir_file() {
    let out = temp_dir("tire");
    let tir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tires/heavy-mf52.tir");
    for (tire, sub) in [("heavy-ua", "ua"), (tir, "mf")] {
        let dir = out.join(sub);
        let o = multiaxle(&[
            "tire",
            "curves",
            "--tire",
            tire,
            "--fz",
            "30000,50000",
            "--mu",
            "0.6",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(dir.join("tire_curves.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        for col in ["fz_n", "kappa", "alpha_rad", "fx_n", "fy_n", "mz_nm"] {
            assert!(header.split(',').any(|h| h == col), "{col} in {header}");
        }
        // Every force stays within the friction limit μ F_z (with a small margin for the
        // models' own peak definitions).
        let cols: Vec<&str> = header.split(',').collect();
        let idx = |c: &str| cols.iter().position(|h| *h == c).unwrap();
        for line in csv.lines().skip(1) {
            let v: Vec<&str> = line.split(',').collect();
            let num = |c: &str| v[idx(c)].parse::<f64>().unwrap();
            let f = num("fx_n").hypot(num("fy_n"));
            assert!(f <= 0.6 * num("fz_n") * 1.1, "{line}");
        }
        assert!(std::fs::read_to_string(dir.join("tire_curves.svg"))
            .unwrap()
            .contains("<svg"));
    }
    let o = multiaxle(&["tire", "curves", "--tire", "no-such-tire"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn simulate_both_writes_every_output() {
    let out = temp_dir("simulate");
    std::fs::create_dir_all(&out).unwrap();
    let scenario = out.join("short.toml");
    std::fs::write(
        &scenario,
        "name = \"short\"\nduration_s = 2.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
         [maneuver]\nkind = \"step_steer\"\nangle_deg = 5.0\nstart_time_s = 0.3\n",
    )
    .unwrap();
    let dir = out.join("run");
    let o = multiaxle(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--controller",
        "both",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "timeseries_edrive.csv",
        "timeseries_mdrive.csv",
        "wear_edrive.csv",
        "wear_mdrive.csv",
        "fig11.svg",
        "wear_outer.svg",
        "summary.json",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let header = std::fs::read_to_string(dir.join("timeseries_edrive.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    for col in [
        "t_s",
        "x_m",
        "y_m",
        "psi_rad",
        "u_mps",
        "v_mps",
        "yaw_rate_radps",
        "beta_rad",
        "ay_mps2",
        "delta1_rad",
        "yaw_rate_ref_radps",
        "beta_ref_rad",
        "mz_nm",
        "fz_n_3l",
        "fx_n_8r",
        "alpha_rad_1l",
    ] {
        assert!(header.split(',').any(|h| h == col), "{col}");
    }
    let wear = std::fs::read_to_string(dir.join("wear_edrive.csv")).unwrap();
    assert_eq!(
        wear.lines().next(),
        Some("axle,side,friction_work_j,wear_index,mean_fz_n,distance_m")
    );
    assert_eq!(wear.lines().count(), 1 + 16);
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"comparison\"") && summary.contains("\"edrive_better\""));
    // A bad scenario file is a clear error.
    std::fs::write(&scenario, "name = \"short\"\nduration_s = -2.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n[maneuver]\nkind = \"step_steer\"\nangle_deg = 5.0\n").unwrap();
    let o = multiaxle(&["simulate", scenario.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("short.toml") && stderr.contains("duration_s"),
        "{stderr}"
    );
    // A plant step that does not divide the 10 ms sample periods, or is not positive, is
    // refused before anything runs.
    for bad in ["--plant-step=0.003", "--plant-step=-1", "--plant-step=0"] {
        let step_steer = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/step-steer-40kmh-mu08.toml"
        );
        let o = multiaxle(&["simulate", step_steer, bad]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {stderr}");
        assert!(stderr.contains("plant"), "{bad}: {stderr}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// `simulate` into the folder of an earlier output replaces it whole: the folder then holds
/// exactly the files the command says it wrote (none of the earlier run's, no temporary
/// file), and nothing is left beside it (no staging or old folder), for one run and for two.
#[test]
fn simulate_replaces_an_earlier_output_whole_with_exactly_the_files_it_lists() {
    let out = temp_dir("simulate-replace");
    std::fs::create_dir_all(&out).unwrap();
    let scenario = out.join("short.toml");
    std::fs::write(
        &scenario,
        "name = \"short\"\nduration_s = 1.5\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
         [maneuver]\nkind = \"step_steer\"\nangle_deg = 5.0\nstart_time_s = 0.3\n",
    )
    .unwrap();
    let dir = out.join("run");
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let one = [
        "fig11.svg",
        "scenario.toml",
        "summary.json",
        "timeseries.csv",
        "wear.csv",
        "wear_outer.svg",
    ];
    let both = [
        "fig11.svg",
        "scenario.toml",
        "summary.json",
        "timeseries_edrive.csv",
        "timeseries_mdrive.csv",
        "wear_edrive.csv",
        "wear_mdrive.csv",
        "wear_outer.svg",
    ];
    for (controller, expected) in [("edrive", &one[..]), ("both", &both[..])] {
        // An earlier output (it has the marker file) with a file this run does not write.
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("summary.json"), "{}").unwrap();
        std::fs::write(dir.join("earlier-only.csv"), "x\n").unwrap();
        let o = multiaxle(&[
            "simulate",
            scenario.to_str().unwrap(),
            "--controller",
            controller,
            "--out",
            dir.to_str().unwrap(),
        ]);
        let stdout = common::ok(&o);
        let mut listed: Vec<String> = stdout
            .lines()
            .filter_map(|l| l.strip_prefix("wrote "))
            .map(|p| {
                let p = std::path::Path::new(p);
                assert_eq!(
                    p.parent(),
                    Some(dir.as_path()),
                    "{controller}: {p:?} is in --out"
                );
                p.file_name().unwrap().to_string_lossy().into_owned()
            })
            .collect();
        listed.sort();
        assert_eq!(listed, expected, "{controller}: {stdout}");
        assert_eq!(
            names(&dir),
            listed,
            "{controller}: the folder is what was listed"
        );
        for f in &listed {
            assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0, "{f}");
        }
        assert_eq!(
            names(&out),
            ["run", "short.toml"],
            "{controller}: nothing beside"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn replay_writes_a_page_and_refuses_a_bad_run_folder() {
    let out = temp_dir("replay");
    std::fs::create_dir_all(&out).unwrap();
    let scenario = out.join("short-replay.toml");
    std::fs::write(
        &scenario,
        "name = \"short-replay\"\nduration_s = 1.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
         [maneuver]\nkind = \"step_steer\"\nangle_deg = 5.0\nstart_time_s = 0.3\n",
    )
    .unwrap();
    let dir = out.join("run");
    let o = multiaxle(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The vehicle comes from the built-in name in summary.json.
    let page = out.join("page.html");
    let o = multiaxle(&[
        "replay",
        dir.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("\"label\":\"E-drive\""));
    assert!(html.contains("\"path\":[[") && html.contains("\"axles\":[["));
    // Missing folder, missing summary, ragged CSV, unknown vehicle: exit 2, no panic, the
    // file and the fault named.
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![out.join("nope").display().to_string()], "not a folder"),
        (vec![out.display().to_string()], "summary.json"),
        (
            vec![
                dir.display().to_string(),
                "--vehicle".into(),
                "no-such-truck".into(),
            ],
            "no-such-truck",
        ),
    ];
    for (args, expect) in &cases {
        let mut a = vec!["replay"];
        a.extend(args.iter().map(String::as_str));
        let o = multiaxle(&a);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(expect) && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
    let csv = dir.join("timeseries.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&csv, format!("{text}1,2,3\n")).unwrap();
    let o = multiaxle(&["replay", dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("timeseries.csv") && stderr.contains("ragged"),
        "{stderr}"
    );
    std::fs::remove_file(&csv).unwrap();
    let o = multiaxle(&["replay", dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("timeseries.csv"), "{stderr}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// The reference path's lateral position \[m\] at the drawn point nearest to world `x`, from
/// the `"path":[[x,y],…]` of a replay page.
fn page_path_y_at(html: &str, x: f64) -> f64 {
    let from = html.find("\"path\":[[").expect("a drawn path") + "\"path\":[[".len();
    let body = &html[from..from + html[from..].find("]]").unwrap()];
    body.split("],[")
        .map(|p| {
            let (a, b) = p.split_once(',').unwrap();
            (a.parse::<f64>().unwrap(), b.parse::<f64>().unwrap())
        })
        .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))
        .unwrap()
        .1
}

#[test]
fn replay_draws_the_course_the_run_was_made_on() {
    let out = temp_dir("replay-copy");
    std::fs::create_dir_all(&out).unwrap();
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // The repository's lane change, copied under the same name but to the right first and
    // shorter (the first transition only).
    let text = std::fs::read_to_string(repo.join("scenarios/dlc-80kmh-mu04.toml")).unwrap();
    assert!(text.contains("left_first = true") && text.contains("duration_s = 14.0"));
    let text = text
        .replace("left_first = true", "left_first = false")
        .replace("duration_s = 14.0", "duration_s = 7.0");
    let scenario = out.join("dlc-80kmh-mu04.toml");
    std::fs::write(&scenario, text).unwrap();
    let dir = out.join("run");
    let o = multiaxle(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        dir.join("scenario.toml").is_file(),
        "simulate copies the scenario"
    );
    std::fs::remove_file(&scenario).unwrap();
    // From the repository (where scenarios/ has a file of that name, left first) and from an
    // unrelated folder.
    let elsewhere = out.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    for cwd in [repo.as_path(), elsewhere.as_path()] {
        let page = out.join("page.html");
        let o = Command::new(env!("CARGO_BIN_EXE_multiaxle"))
            .args([
                "replay",
                dir.to_str().unwrap(),
                "--out",
                page.to_str().unwrap(),
            ])
            .current_dir(cwd)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains(&format!(
                "scenario: {}",
                dir.join("scenario.toml").display()
            )),
            "says which scenario it used: {stdout}"
        );
        let html = std::fs::read_to_string(&page).unwrap();
        // Past the middle of the first transition (100 m + ~46 m): to the right, as run.
        let y = page_path_y_at(&html, 140.0);
        assert!(
            y < -1.0,
            "from {}: path at x = 140 m is at y = {y} m",
            cwd.display()
        );
    }
    // An explicit --scenario wins, and is named.
    let page = out.join("page.html");
    let repo_sc = repo.join("scenarios/dlc-80kmh-mu04.toml");
    let o = multiaxle(&[
        "replay",
        dir.to_str().unwrap(),
        "--scenario",
        repo_sc.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(--scenario)"));
    let y = page_path_y_at(&std::fs::read_to_string(&page).unwrap(), 140.0);
    assert!(y > 1.0, "--scenario: path at x = 140 m is at y = {y} m");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn replay_of_a_scenario_with_a_relative_table_falls_back_with_a_note() {
    let out = temp_dir("replay-table");
    let src = out.join("src");
    std::fs::create_dir_all(&src).unwrap();
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(repo.join("scenarios/open-loop-example.toml")).unwrap();
    assert!(text.contains("duration_s = 8.0"));
    let scenario = src.join("open-loop-table.toml");
    std::fs::write(
        &scenario,
        text.replace("duration_s = 8.0", "duration_s = 1.0")
            .replace("name = \"open-loop-example\"", "name = \"open-loop-table\""),
    )
    .unwrap();
    std::fs::copy(
        repo.join("scenarios/open-loop-example.csv"),
        src.join("open-loop-example.csv"),
    )
    .unwrap();
    let dir = out.join("run");
    let o = multiaxle(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The copy names the table relative to a folder it is not in: a note, then the name
    // lookup (which finds nothing here), and a page without the course.
    let o = Command::new(env!("CARGO_BIN_EXE_multiaxle"))
        .args(["replay", dir.to_str().unwrap()])
        .current_dir(&out)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("does not load here"), "{stdout}");
    assert!(stderr.contains("not drawn"), "{stderr}");
    assert!(dir.join("replay.html").is_file());
    std::fs::remove_dir_all(&out).unwrap();
}

/// An error with a cause prints `error: <message>` and then the cause on a `caused by:` line
/// of its own (exit code 2 as for every error), here the JSON parser's error under the
/// replay's message.
#[test]
fn an_error_with_a_cause_prints_the_chain() {
    let dir = common::temp_dir("cli", "chain-json");
    let summary = dir.join("summary.json");
    std::fs::write(&summary, "{ not json").unwrap();
    let o = multiaxle(&["replay", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let cause = serde_json::from_str::<serde_json::Value>("{ not json")
        .unwrap_err()
        .to_string();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        stderr.trim_end(),
        format!(
            "error: {}: not valid JSON\ncaused by: {cause}",
            summary.display()
        )
    );
}

/// A library error that keeps its source (a sweep folder's unreadable description and the
/// TOML parser's error) prints the source as its cause, and does not repeat it on the first
/// line.
#[test]
fn a_library_error_prints_its_source_as_the_cause() {
    let dir = common::temp_dir("cli", "chain-sweep");
    let manifest = dir.join("sweep.toml");
    std::fs::write(&manifest, "runs = [").unwrap();
    let out = common::fresh_path("cli", "chain-sweep-out");
    let o = multiaxle(&[
        "sweep",
        "merge",
        dir.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines.first().copied(),
        Some(format!("error: {}: not a sweep description", manifest.display()).as_str()),
        "{stderr}"
    );
    assert!(
        lines.get(1).is_some_and(|l| l.starts_with("caused by: ")),
        "{stderr}"
    );
}
