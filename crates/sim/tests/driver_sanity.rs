//! The driver must stand for a competent human, not decide the comparison (SPEC §7, issue
//! 11): with the uncontrolled M-drive on a dry road (μ 0.8) it completes the paper's 80 km/h
//! double lane change close to the path, within the vehicle's steering limit and without
//! asking for much more lateral acceleration than the path itself has.
//!
//! The limits are the issue's: max lateral path error 0.5 m for the car and 1.0 m for the
//! 8-axle vehicle, |δ₁| within the vehicle's limit, peak |a_y| at most 1.3 × the path's
//! peak u²κ. The path is that of `dlc-80kmh-mu04` (transition length sized for 0.7 μg on
//! μ 0.4), shipped as `dlc-80kmh-mu08`.
//!
//! `report_tables` (ignored by default; run with `--ignored --nocapture`) prints the
//! numbers asked for alongside: μ 0.4 for both controllers, the pure-pursuit law, and the
//! preview-horizon sensitivity.

use std::path::Path;

use multiaxle_scenario::{Maneuver, Scenario};
use multiaxle_sim::run::{run, run_both, ControllerKind, Outcome, RunOptions, RunResult};
use multiaxle_vehicle::Vehicle;

const DRY: &str = include_str!("../../../scenarios/dlc-80kmh-mu08.toml");
const WET: &str = include_str!("../../../scenarios/dlc-80kmh-mu04.toml");

/// The scenario text with `lines` added to a `[driver]` table.
fn scenario(text: &str, lines: &str) -> Scenario {
    let text = text.replace("[maneuver]", &format!("[driver]\n{lines}\n\n[maneuver]"));
    Scenario::from_source("test.toml", &text, Path::new(".")).unwrap()
}

/// Peak u²κ of the reference lane change at the scenario's target speed \[m/s²\].
fn path_peak_ay(s: &Scenario) -> f64 {
    match &s.maneuver {
        Maneuver::DoubleLaneChange(d) => d.peak_lateral_accel_mps2(s.target_speed_mps),
        _ => panic!("a double lane change"),
    }
}

fn max_abs_column(r: &RunResult, name: &str) -> f64 {
    r.timeseries
        .column(name)
        .unwrap()
        .iter()
        .fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn uncontrolled_vehicles_complete_the_dry_lane_change_like_a_competent_driver() {
    let s = scenario(DRY, "");
    let peak_path = path_peak_ay(&s);
    // The path asks for about 0.7 × 0.4 g: far inside the grip of μ 0.8.
    assert!((peak_path - 2.75).abs() < 0.1, "{peak_path}");
    for (name, max_error_m) in [("car-2axle", 0.5), ("paper-8x8", 1.0)] {
        let v = Vehicle::builtin(name).unwrap();
        let r = run(&s, &v, ControllerKind::Mdrive, &RunOptions::default()).unwrap();
        let sm = &r.summary;
        let limit = v.spec.steering.max_angle_deg.to_radians();
        let delta = max_abs_column(&r, "delta1_rad");
        println!(
            "{name}: max lateral error {:.3} m (limit {max_error_m}), peak |a_y| {:.2} m/s² \
             ({:.2} of the path's {peak_path:.2}), max |δ₁| {:.2}° (limit {:.0}°)",
            sm.max_lateral_error_m.unwrap(),
            sm.peak_lateral_accel_mps2,
            sm.peak_lateral_accel_mps2 / peak_path,
            delta.to_degrees(),
            limit.to_degrees()
        );
        assert_eq!(sm.outcome, Outcome::Completed, "{name}");
        assert!(sm.max_lateral_error_m.unwrap() <= max_error_m, "{name}");
        assert!(delta <= limit, "{name}");
        assert!(sm.peak_lateral_accel_mps2 <= 1.3 * peak_path, "{name}");
        // The driver did steer through the maneuver (not a trivially passing straight run).
        assert!(
            sm.peak_lateral_accel_mps2 > 0.3 * peak_path,
            "{name}: peak a_y {}",
            sm.peak_lateral_accel_mps2
        );
    }
}

fn row(label: &str, r: &RunResult) -> String {
    let s = &r.summary;
    let outcome = match &s.outcome {
        Outcome::Completed => "completed".to_string(),
        Outcome::Stopped { time_s } => format!("stopped at {time_s:.1} s"),
        Outcome::Failed { kind, time_s, .. } => format!("{kind:?} at {time_s:.1} s"),
    };
    format!(
        "{label:<44} {outcome:<18} {:>7.3} {:>8.4} {:>8.4} {:>6.2}",
        s.max_lateral_error_m.unwrap_or(f64::NAN),
        s.max_abs_sideslip_rad,
        s.rms_yaw_rate_error_radps,
        s.peak_lateral_accel_mps2
    )
}

#[test]
#[ignore = "report: prints the issue's tables; run with --ignored --nocapture"]
fn report_tables() {
    let header = format!(
        "{:<44} {:<18} {:>7} {:>8} {:>8} {:>6}",
        "run", "outcome", "lat m", "|β| rad", "rms r", "a_y"
    );
    let vehicles = ["car-2axle", "paper-8x8"];
    let mut lines = vec![header.clone()];
    for (road, text) in [("mu0.8", DRY), ("mu0.4", WET)] {
        for law in ["optimal_preview", "pure_pursuit"] {
            let s = scenario(text, &format!("law = \"{law}\""));
            for name in vehicles {
                let v = Vehicle::builtin(name).unwrap();
                let m = run(&s, &v, ControllerKind::Mdrive, &RunOptions::default()).unwrap();
                lines.push(row(&format!("{road} {law} {name} mdrive(own speed)"), &m));
                let (e, m, _) = run_both(&s, &v, &RunOptions::default(), &mut |_| {}).unwrap();
                lines.push(row(&format!("{road} {law} {name} edrive"), &e));
                lines.push(row(&format!("{road} {law} {name} mdrive(E speed)"), &m));
                for r in [&e, &m] {
                    assert!(r.summary.max_lateral_error_m.unwrap().is_finite());
                }
            }
        }
    }
    lines.push(String::new());
    lines.push("preview-horizon sensitivity, mu 0.4, optimal preview".into());
    lines.push(header);
    let base = multiaxle_driver::OptimalPreviewParams::default().preview_time_s;
    for scale in [0.7, 1.0, 1.3] {
        let tp = base * scale;
        let s = scenario(WET, &format!("preview_time_s = {tp}"));
        for name in vehicles {
            let v = Vehicle::builtin(name).unwrap();
            let (e, m, _) = run_both(&s, &v, &RunOptions::default(), &mut |_| {}).unwrap();
            lines.push(row(&format!("T_p {tp:.2} s {name} edrive"), &e));
            lines.push(row(&format!("T_p {tp:.2} s {name} mdrive(E speed)"), &m));
        }
    }
    println!("{}", lines.join("\n"));
}
