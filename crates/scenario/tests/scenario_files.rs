//! Every scenario shipped parses and means what its name says; every kind of bad file gets
//! an error that names the offending field.

use std::path::{Path, PathBuf};

use multiaxle_driver::{SteerProgram, Steering};
use multiaxle_scenario::scenario::{Maneuver, G};
use multiaxle_scenario::{DriverContext, Scenario, SteeringLaw};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn ctx() -> DriverContext {
    DriverContext {
        linear: multiaxle_vehicle::Vehicle::builtin("paper-8x8")
            .unwrap()
            .linear(),
        steering_lag_s: 0.05,
        mass_kg: 48_000.0,
        wheelbase_m: 6.15,
        max_road_wheel_rad: 35f64.to_radians(),
        min_step_s: 0.001,
        angle_at_0_3g_rad: Some(0.05),
        yaw_feedforward: None,
    }
}

#[test]
fn every_scenario_parses_and_builds_a_driver() {
    let mut n = 0;
    for entry in std::fs::read_dir(scenarios_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let stem = path.file_stem().unwrap().to_str().unwrap();
        assert_eq!(s.name, stem, "the name matches the file");
        s.build_driver(&ctx())
            .unwrap_or_else(|e| panic!("{stem}: {e}"));
        n += 1;
    }
    assert!(n >= 11, "found {n} scenario files");
}

#[test]
fn dlc_scenario_is_demanding_but_feasible() {
    let s = Scenario::from_file(&scenarios_dir().join("dlc-80kmh-mu04.toml")).unwrap();
    let Maneuver::DoubleLaneChange(d) = s.maneuver else {
        panic!("not a DLC")
    };
    assert!((s.target_speed_mps - 80.0 / 3.6).abs() < 1e-12);
    let ay = d.peak_lateral_accel_mps2(s.target_speed_mps);
    let mug = s.road.min_mu() * G;
    assert!(
        ay > 0.6 * mug && ay < 0.8 * mug,
        "peak a_y {ay} vs mu g {mug}"
    );
    assert!(s.is_closed_loop_steering());
    assert!(d.end_x_m() < s.duration_s * s.target_speed_mps);
}

#[test]
fn step_steer_files_carry_the_papers_angles() {
    for (kmh, deg) in [(20, 30.0), (40, 15.0), (60, 10.0)] {
        for mu in ["08", "04"] {
            let p = scenarios_dir().join(format!("step-steer-{kmh}kmh-mu{mu}.toml"));
            let s = Scenario::from_file(&p).unwrap();
            assert!((s.initial_speed_mps * 3.6 - kmh as f64).abs() < 1e-9);
            let want_mu = if mu == "08" { 0.8 } else { 0.4 };
            assert_eq!(s.road.mu(0.0, 0.0), want_mu);
            match s.steer_program(None).unwrap() {
                Some(SteerProgram::Step { angle_rad, .. }) => {
                    assert!((angle_rad.to_degrees() - deg).abs() < 1e-9)
                }
                other => panic!("{other:?}"),
            }
        }
    }
}

#[test]
fn open_loop_table_is_read_relative_to_the_file() {
    let s = Scenario::from_file(&scenarios_dir().join("open-loop-example.toml")).unwrap();
    let p = s.steer_program(None).unwrap().unwrap();
    assert!((p.at(3.0) - 0.05236).abs() < 1e-12);
    assert!((p.at(1.5) - 0.02618).abs() < 1e-12);
    assert_eq!(p.at(7.0), 0.0);
}

#[test]
fn sine_with_dwell_needs_the_vehicle_angle() {
    let s = Scenario::from_file(&scenarios_dir().join("sine-with-dwell-60kmh.toml")).unwrap();
    assert!(s.steer_program(None).is_err());
    match s.steer_program(Some(0.05)).unwrap() {
        Some(SteerProgram::SineWithDwell { amplitude_rad, .. }) => {
            assert!((amplitude_rad - 0.25).abs() < 1e-12)
        }
        other => panic!("{other:?}"),
    }
}

const BASE: &str = r#"
name = "t"
duration_s = 5.0
initial_speed_kmh = 40.0

[road]
mu = 0.8

[maneuver]
kind = "step_steer"
angle_deg = 10.0
"#;

fn parse(text: &str) -> Result<Scenario, multiaxle_scenario::FileError> {
    Scenario::from_source("bad.toml", text, &scenarios_dir())
}

/// Asserts the error names `field` (in the field path and the rendered message).
fn fails_on(text: &str, field: &str) -> String {
    let e = parse(text).expect_err("must fail");
    assert_eq!(e.field, field, "{e}");
    let shown = e.to_string();
    assert!(shown.contains(field), "{shown}");
    assert!(shown.starts_with("bad.toml"), "{shown}");
    shown
}

#[test]
fn base_is_valid() {
    parse(BASE).unwrap();
}

#[test]
fn unknown_maneuver_names_the_kind_and_suggests() {
    let m = fails_on(
        &BASE.replace("\"step_steer\"", "\"step_ster\""),
        "maneuver.kind",
    );
    assert!(m.contains("did you mean `step_steer`"), "{m}");
    fails_on(
        &BASE.replace("kind = \"step_steer\"\n", ""),
        "maneuver.kind",
    );
}

#[test]
fn negative_speed_names_the_field() {
    fails_on(
        &BASE.replace("initial_speed_kmh = 40.0", "initial_speed_kmh = -5.0"),
        "initial_speed_kmh",
    );
    fails_on(
        &BASE.replace(
            "initial_speed_kmh = 40.0",
            "initial_speed_kmh = 40.0\ntarget_speed_kmh = -1.0",
        ),
        "target_speed_kmh",
    );
}

#[test]
fn mu_out_of_range_names_the_field() {
    for bad in ["0.0", "-0.3", "1.6", "nan"] {
        fails_on(&BASE.replace("mu = 0.8", &format!("mu = {bad}")), "road.mu");
    }
    parse(&BASE.replace("mu = 0.8", "mu = 1.5")).unwrap();
    let patch = BASE.replace(
        "mu = 0.8",
        "mu = 0.8\n[[road.patches]]\nmu = 2.0\nx_min_m = 10.0",
    );
    fails_on(&patch, "road.patches[0].mu");
    let split = BASE.replace("mu = 0.8", "[road.split]\nleft_mu = 0.2\nright_mu = 0.0");
    fails_on(&split, "road.split.right_mu");
    fails_on(&BASE.replace("mu = 0.8", ""), "road.mu");
}

#[test]
fn missing_table_path_names_the_field() {
    let ol = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"open_loop_steer\"",
    );
    fails_on(&ol, "maneuver.file");
    let m = fails_on(
        &ol.replace(
            "open_loop_steer\"",
            "open_loop_steer\"\nfile = \"no-such.csv\"",
        ),
        "maneuver.file",
    );
    assert!(m.contains("no-such.csv"), "{m}");
    let trace = BASE.replace("[maneuver]", "[speed]\nmode = \"trace\"\n[maneuver]");
    fails_on(&trace, "speed.file");
}

#[test]
fn bad_step_angle_names_the_field() {
    for bad in ["0.0", "60.0", "-50.0"] {
        fails_on(
            &BASE.replace("angle_deg = 10.0", &format!("angle_deg = {bad}")),
            "maneuver.angle_deg",
        );
    }
    parse(&BASE.replace("angle_deg = 10.0", "angle_deg = -30.0")).unwrap();
    fails_on(
        &BASE.replace("angle_deg = 10.0\n", ""),
        "maneuver.angle_deg",
    );
}

#[test]
fn non_positive_duration_names_the_field() {
    fails_on(
        &BASE.replace("duration_s = 5.0", "duration_s = 0.0"),
        "duration_s",
    );
    fails_on(
        &BASE.replace("duration_s = 5.0", "duration_s = -1.0"),
        "duration_s",
    );
    fails_on(&BASE.replace("duration_s = 5.0\n", ""), "duration_s");
}

#[test]
fn unknown_and_mistyped_fields_name_the_field() {
    let m = fails_on(
        &BASE.replace("angle_deg = 10.0", "angle_deg = 10.0\nangle_dg = 3.0"),
        "maneuver.angle_dg",
    );
    assert!(m.contains("did you mean `angle_deg`"), "{m}");
    fails_on(&BASE.replace("mu = 0.8", "mu = 0.8\nmuu = 1.0"), "road.muu");
    fails_on(
        &BASE.replace("duration_s = 5.0", "duration_s = \"long\""),
        "duration_s",
    );
    fails_on(
        &BASE.replace("[maneuver]", "[speed]\nmode = \"cruise\"\n[maneuver]"),
        "speed.mode",
    );
    fails_on(
        &BASE.replace("[maneuver]", "[driver]\npreview_time_s = -1.0\n[maneuver]"),
        "driver.preview_time_s",
    );
    fails_on(
        &BASE.replace("[maneuver]", "[speed]\nfile = \"x.csv\"\n[maneuver]"),
        "speed.file",
    );
}

#[test]
fn maneuver_specific_ranges_name_the_field() {
    let dlc = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"double_lane_change\"\nlateral_offset_m = -2.0",
    );
    fails_on(&dlc, "maneuver.lateral_offset_m");
    let both = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"double_lane_change\"\ntransition_length_m = 40.0\npeak_ay_mu_fraction = 0.7",
    );
    fails_on(&both, "maneuver.peak_ay_mu_fraction");
    let circle = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"steady_state_circle\"\nradius_m = 1.0",
    );
    fails_on(&circle, "maneuver.radius_m");
    let sine = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"sine_with_dwell\"\nfrequency_hz = 0.0",
    );
    fails_on(&sine, "maneuver.frequency_hz");
    let iso = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"iso3888_double_lane_change\"\nvehicle_width_m = 0.0",
    );
    fails_on(&iso, "maneuver.vehicle_width_m");
    fails_on(
        &BASE.replace(
            "initial_speed_kmh = 40.0",
            "initial_speed_kmh = 40.0\noutput_interval_s = 0.0",
        ),
        "output_interval_s",
    );
}

#[test]
fn errors_carry_line_and_column() {
    let e = parse(&BASE.replace("mu = 0.8", "mu = 3.0")).unwrap_err();
    let (line, _) = e.position.expect("located");
    assert_eq!(line, 7);
}

#[test]
fn the_optimal_preview_law_is_the_default_and_pure_pursuit_is_selectable() {
    let dlc = BASE.replace(
        "kind = \"step_steer\"\nangle_deg = 10.0",
        "kind = \"double_lane_change\"\ntransition_length_m = 40.0",
    );
    let s = parse(&dlc).unwrap();
    assert_eq!(s.steering_law, SteeringLaw::OptimalPreview);
    let d = s.build_driver(&ctx()).unwrap();
    assert!(matches!(d.steering, Steering::OptimalPreview(_)));

    let with = |lines: &str| dlc.replace("[maneuver]", &format!("[driver]\n{lines}\n[maneuver]"));
    let s = parse(&with(
        "law = \"optimal_preview\"\npreview_time_s = 2.5\nsample_time_s = 0.02",
    ))
    .unwrap();
    assert_eq!(s.optimal.preview_time_s, 2.5);
    assert_eq!(s.optimal.sample_time_s, 0.02);
    let s = parse(&with(
        "law = \"pure_pursuit\"\npreview_time_s = 0.9\nmin_preview_m = 5.0",
    ))
    .unwrap();
    assert_eq!(s.steering_law, SteeringLaw::PurePursuit);
    assert_eq!(s.steering.preview_time_s, 0.9);
    assert_eq!(s.steering.min_preview_m, 5.0);
    let d = s.build_driver(&ctx()).unwrap();
    assert!(matches!(d.steering, Steering::Preview(_)));
}

#[test]
fn driver_law_fields_name_the_field() {
    let with = |lines: &str| BASE.replace("[maneuver]", &format!("[driver]\n{lines}\n[maneuver]"));
    fails_on(&with("law = \"pure_pursit\""), "driver.law");
    let m = fails_on(&with("min_preview_m = 5.0"), "driver.min_preview_m");
    assert!(m.contains("pure_pursuit"), "{m}");
    fails_on(&with("path_gain = 1.2"), "driver.path_gain");
    fails_on(&with("wheelbase_m = 4.0"), "driver.wheelbase_m");
    let m = fails_on(
        &with("law = \"pure_pursuit\"\nsample_time_s = 0.02"),
        "driver.sample_time_s",
    );
    assert!(m.contains("optimal_preview"), "{m}");
    fails_on(
        &with("law = \"pure_pursuit\"\naccel_weight_s4_per_m2 = 0.01"),
        "driver.accel_weight_s4_per_m2",
    );
    fails_on(
        &with("accel_weight_s4_per_m2 = 0.0"),
        "driver.accel_weight_s4_per_m2",
    );
    fails_on(&with("sample_time_s = 0.5"), "driver.sample_time_s");
    fails_on(&with("preview_time_s = 0.0"), "driver.preview_time_s");
    fails_on(&with("min_speed_mps = -1.0"), "driver.min_speed_mps");
}

#[test]
fn the_dry_lane_change_has_the_geometry_of_the_wet_one() {
    let read = |name: &str| Scenario::from_file(&scenarios_dir().join(name)).unwrap();
    let (wet, dry) = (read("dlc-80kmh-mu04.toml"), read("dlc-80kmh-mu08.toml"));
    let (Maneuver::DoubleLaneChange(a), Maneuver::DoubleLaneChange(b)) =
        (&wet.maneuver, &dry.maneuver)
    else {
        panic!("both are double lane changes");
    };
    assert!((a.transition_length_m - b.transition_length_m).abs() < 1e-3);
    assert_eq!(
        (a.start_x_m, a.lateral_offset_m, a.hold_length_m),
        (b.start_x_m, b.lateral_offset_m, b.hold_length_m)
    );
    assert_eq!(wet.target_speed_mps, dry.target_speed_mps);
    assert_eq!(dry.road.min_mu(), 0.8);
}

/// Issue 17: sizes beyond the documented limits, speeds too small to mean anything and names
/// that would leave the output folder are refused, naming the file and field.
#[test]
fn unbounded_or_escaping_values_are_refused() {
    let base = "name = \"t\"\nduration_s = 3.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
                [maneuver]\nkind = \"step_steer\"\nangle_deg = 4.0\nstart_time_s = 0.5\n";
    Scenario::from_source("s.toml", base, Path::new(".")).unwrap();
    for (from, to, field) in [
        ("duration_s = 3.0", "duration_s = 1e300", "duration_s"),
        ("duration_s = 3.0", "duration_s = 1e9", "duration_s"),
        (
            "duration_s = 3.0",
            "duration_s = 500.0\noutput_interval_s = 0.002",
            "output_interval_s",
        ),
        (
            "initial_speed_kmh = 40.0",
            "initial_speed_kmh = 40.0\ntarget_speed_kmh = 1e-300",
            "target_speed_kmh",
        ),
        ("name = \"t\"", "name = \"../../x\"", "name"),
        ("name = \"t\"", "name = \"/abs/x\"", "name"),
        ("name = \"t\"", "name = \"a\\\\b\"", "name"),
    ] {
        let text = base.replacen(from, to, 1);
        let e = Scenario::from_source("s.toml", &text, Path::new("."))
            .err()
            .unwrap_or_else(|| panic!("{to} accepted"));
        assert_eq!(e.field, field, "{to}: {e}");
        assert!(e.to_string().starts_with("s.toml:"), "{e}");
    }
}
