//! Closed-loop runs on the default vehicle: determinism, the M-drive following the E-drive's
//! speed, failure reported as an outcome, and the output invariants.

use std::path::Path;

use multiaxle_scenario::Scenario;
use multiaxle_sim::run::{run, run_both, ControllerKind, Outcome, RunOptions};
use multiaxle_vehicle::Vehicle;

fn scenario(text: &str) -> Scenario {
    Scenario::from_source("test.toml", text, Path::new(".")).unwrap()
}

const STEP: &str = "name = \"t\"\nduration_s = 3.0\ninitial_speed_kmh = 40.0\n[road]\nmu = 0.8\n\
                    [maneuver]\nkind = \"step_steer\"\nangle_deg = 4.0\nstart_time_s = 0.5\n";

#[test]
fn reruns_are_bit_identical() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let s = scenario(STEP);
    let a = run(&s, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let b = run(&s, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    assert_eq!(a.timeseries.rows.len(), b.timeseries.rows.len());
    for (ra, rb) in a.timeseries.rows.iter().zip(&b.timeseries.rows) {
        assert!(ra.iter().zip(rb).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(a.summary, b.summary);
}

#[test]
fn step_steer_turns_left_and_reports_iso7401_metrics() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let r = run(
        &scenario(STEP),
        &v,
        ControllerKind::Mdrive,
        &RunOptions::default(),
    )
    .unwrap();
    assert_eq!(r.summary.outcome, Outcome::Completed);
    let yaw = r.timeseries.column("yaw_rate_radps").unwrap();
    assert!(*yaw.last().unwrap() > 0.0, "a positive δ₁ turns left (ISO)");
    let m = r.summary.step_response.expect("step metrics");
    assert!(m.response_time_s > 0.0 && m.response_time_s < 2.0, "{m:?}");
    // The M-drive commands no yaw moment.
    assert!(r
        .timeseries
        .column("mz_nm")
        .unwrap()
        .iter()
        .all(|&mz| mz == 0.0));
    // Wear: every tire rolled the distance the vehicle travelled (within the turn's spread).
    let x = r.timeseries.column("x_m").unwrap();
    let travelled = x.last().unwrap() - x[0];
    for w in &r.wear {
        assert!(
            (w.distance_m - travelled).abs() < 0.1 * travelled,
            "{w:?} vs {travelled}"
        );
        assert!(w.friction_work_j >= 0.0);
    }
}

#[test]
fn mdrive_follows_the_edrive_speed() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let text = STEP.replace("angle_deg = 4.0", "angle_deg = 10.0");
    let (e, m, _) = run_both(&scenario(&text), &v, &RunOptions::default(), &mut |_| {}).unwrap();
    let ue = e.timeseries.column("u_mps").unwrap();
    let um = m.timeseries.column("u_mps").unwrap();
    let worst = ue
        .iter()
        .zip(&um)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // The trace follower (PI with m·du/dt feed-forward) holds the E-drive speed within
    // 1 km/h; the E-drive loses more speed to tire slip while it makes a yaw moment.
    assert!(worst < 1.0 / 3.6, "speeds differ by {worst} m/s");
}

#[test]
fn a_spin_ends_the_run_with_a_reason_not_a_crash() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    // 30° of first-axle steer at 70 km/h on ice: far beyond what the tires can hold.
    let text = "name = \"spin\"\nduration_s = 8.0\ninitial_speed_kmh = 70.0\n[road]\nmu = 0.2\n\
                [maneuver]\nkind = \"step_steer\"\nangle_deg = 30.0\nstart_time_s = 0.2\n";
    let r = run(
        &scenario(text),
        &v,
        ControllerKind::Mdrive,
        &RunOptions::default(),
    )
    .unwrap();
    match &r.summary.outcome {
        Outcome::Failed { time_s, reason, .. } => {
            assert!(*time_s > 0.2 && *time_s < 8.0);
            assert!(
                reason.contains("spun") || reason.contains("course"),
                "{reason}"
            );
        }
        other => panic!(
            "expected a spin, got {other:?}: max β {}",
            r.summary.max_abs_sideslip_rad
        ),
    }
    // What was recorded before the failure is kept, and is finite.
    assert!(!r.timeseries.rows.is_empty());
    assert!(r.timeseries.rows.iter().flatten().all(|v| v.is_finite()));
}

/// SPEC §6 check 6 for the closed loop: the E-drive double lane change of the default vehicle
/// (driver, controller, plant) at the default plant step and at a quarter of it. Driver and
/// controller keep their 100 Hz, so the step only changes the integration.
#[test]
fn closed_loop_lane_change_converges_in_the_plant_step() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let s = scenario(include_str!("../../../scenarios/dlc-80kmh-mu04.toml"));
    let h = multiaxle_plant::PlantParams::from_vehicle(&v)
        .integration
        .step_s;
    let at = |step: f64| {
        let options = RunOptions {
            plant_step_s: Some(step),
            ..RunOptions::default()
        };
        run(&s, &v, ControllerKind::Edrive, &options).unwrap()
    };
    let (a, b) = (at(h), at(0.25 * h));
    assert_eq!(a.summary.outcome, Outcome::Completed);
    // Trajectories y(x), compared at the same x (the fine run interpolated linearly between
    // its 10 ms samples): a longitudinal shift (the held pedal latches at a slightly
    // different speed) is a difference in speed, which is compared separately.
    let col = |r: &multiaxle_sim::run::RunResult, name: &str| r.timeseries.column(name).unwrap();
    let (xa, ya) = (col(&a, "x_m"), col(&a, "y_m"));
    let (xb, yb) = (col(&b, "x_m"), col(&b, "y_m"));
    assert_eq!(xa.len(), xb.len());
    let y_fine = |x: f64| {
        let k = xb.partition_point(|&v| v < x).clamp(1, xb.len() - 1);
        let w = (x - xb[k - 1]) / (xb[k] - xb[k - 1]);
        yb[k - 1] + w * (yb[k] - yb[k - 1])
    };
    let offset = ya.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let worst = xa
        .iter()
        .zip(&ya)
        .filter(|(x, _)| **x > xb[0] && **x < xb[xb.len() - 1])
        .map(|(x, y)| (y - y_fine(*x)).abs())
        .fold(0.0, f64::max);
    let dx = xa
        .iter()
        .zip(&xb)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let du = col(&a, "u_mps")
        .iter()
        .zip(col(&b, "u_mps"))
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let (ea, eb) = (&a.summary, &b.summary);
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    println!(
        "step {} ms vs {} ms: lateral offset {offset:.3} m, max |Δy(x)| {worst:.2e} m \
         ({:.4} %), max |Δx(t)| {dx:.2e} m, max |Δu| {du:.2e} m/s; max yaw-rate error {:.5} vs \
         {:.5} rad/s, max lateral error {:.4} vs {:.4} m",
        h * 1e3,
        0.25 * h * 1e3,
        100.0 * worst / offset,
        ea.max_yaw_rate_error_radps,
        eb.max_yaw_rate_error_radps,
        ea.max_lateral_error_m.unwrap(),
        eb.max_lateral_error_m.unwrap()
    );
    assert!(offset > 2.0);
    assert!(worst < 1e-3 * offset);
    assert!(du < 1e-3 * 80.0 / 3.6);
    assert!(rel(ea.max_yaw_rate_error_radps, eb.max_yaw_rate_error_radps) < 1e-3);
    assert!(
        rel(
            ea.max_lateral_error_m.unwrap(),
            eb.max_lateral_error_m.unwrap()
        ) < 1e-3
    );
    assert!(rel(ea.max_abs_sideslip_rad, eb.max_abs_sideslip_rad) < 1e-3);
}

#[test]
fn a_plant_step_that_does_not_divide_the_sample_times_is_refused() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let options = RunOptions {
        plant_step_s: Some(0.003),
        ..RunOptions::default()
    };
    let e = run(&scenario(STEP), &v, ControllerKind::Edrive, &options).unwrap_err();
    assert!(e.to_string().contains("does not divide"), "{e}");
}

/// Issue 17: `duration_s = 1e300` panicked with "capacity overflow" while preallocating rows;
/// a tiny plant step ran for ever. Both are refused before any work.
#[test]
fn unbounded_runs_are_refused_before_any_work() {
    let v = Vehicle::builtin("car-2axle").unwrap();
    let mut s = scenario(STEP);
    s.duration_s = 1e300;
    let r =
        std::panic::catch_unwind(|| run(&s, &v, ControllerKind::Edrive, &RunOptions::default()));
    let e = r.expect("no panic").expect_err("refused").to_string();
    assert!(e.contains("duration_s"), "{e}");
    let s = scenario(STEP);
    let options = RunOptions {
        plant_step_s: Some(1e-9),
        ..RunOptions::default()
    };
    let e = run(&s, &v, ControllerKind::Edrive, &options)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("plant step"), "{e}");
}

/// Issue 17: a blow-up of the integration (a_y 9e55 m/s², NaN lateral error) is a numerical
/// failure, never a spin or a completed run.
#[test]
fn a_blow_up_is_a_numerical_failure_not_a_spin() {
    use multiaxle_sim::run::implausible_state;
    let v = Vehicle::builtin("car-2axle").unwrap();
    let r = run(
        &scenario(STEP),
        &v,
        ControllerKind::Edrive,
        &RunOptions::default(),
    )
    .unwrap();
    assert_eq!(r.summary.outcome, Outcome::Completed);
    // The believable states of a real run pass ...
    let mut plant =
        multiaxle_plant::Plant::new(multiaxle_plant::PlantParams::from_vehicle(&v)).unwrap();
    plant.set_forward_speed(20.0);
    let good = plant.outputs().body;
    assert_eq!(implausible_state(&good, 0.1), None);
    // ... a blown-up one does not, whatever β says.
    let mut bad = good;
    bad.ay_mps2 = 9e55;
    bad.beta_rad = 1.0;
    assert!(implausible_state(&bad, 0.0).is_some());
    assert!(implausible_state(&good, f64::NAN).is_some());
    let mut bad = good;
    bad.r_radps = f64::INFINITY;
    assert!(implausible_state(&bad, 0.0)
        .unwrap()
        .contains("numerical failure"));
}
