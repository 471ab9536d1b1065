//! An undriven axle in the vehicle file: the 2-axle car with only its rear axle driven runs a
//! step steer with the E-drive (paper's rules and the optimal allocation) and the M-drive;
//! the front wheels roll freely (no torque), the rear wheels carry the drive and, for the
//! E-drive, the yaw moment.

use std::path::Path;

use multiaxle_control::Allocation;
use multiaxle_scenario::Scenario;
use multiaxle_sim::assemble::{check_buildable, controller_params};
use multiaxle_sim::run::{run, run_with_params, ControllerKind, Outcome, RunOptions, RunResult};
use multiaxle_vehicle::{Vehicle, BUILTINS};

/// The built-in car with the front axle's `motor = "wheel"` line removed.
fn rear_driven_car() -> Vehicle {
    let car = BUILTINS
        .iter()
        .find(|b| b.name == "car-2axle")
        .unwrap()
        .source;
    let line = "motor = \"wheel\"\n";
    let first = car.find(line).expect("the front axle names its motor");
    let text = format!("{}{}", &car[..first], &car[first + line.len()..]);
    assert_eq!(
        text.matches(line).count(),
        1,
        "only the rear axle is driven"
    );
    Vehicle::from_source("rear-driven.toml", &text, Path::new(".")).unwrap()
}

const STEP: &str = "name = \"undriven\"\nduration_s = 3.0\ninitial_speed_kmh = 40.0\n\
                    [road]\nmu = 0.8\n[maneuver]\nkind = \"step_steer\"\nangle_deg = 3.0\n\
                    start_time_s = 0.5\n";

fn check(r: &RunResult, what: &str) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(r.summary.outcome, Outcome::Completed, "{what}");
    let col = |c: &str| r.timeseries.column(c).unwrap();
    for front in ["torque_nm_1l", "torque_nm_1r"] {
        assert!(col(front).iter().all(|t| *t == 0.0), "{what}: {front}");
    }
    let (rl, rr) = (col("torque_nm_2l"), col("torque_nm_2r"));
    assert!(
        rl.iter().any(|t| t.abs() > 10.0),
        "{what}: the rear wheels drive"
    );
    let yaw = col("yaw_rate_radps");
    assert!(
        *yaw.last().unwrap() > 0.05,
        "{what}: a left step turns left"
    );
    (rl, rr)
}

#[test]
fn a_rear_driven_car_runs_a_step_steer_with_both_drives() {
    let v = rear_driven_car();
    check_buildable("rear-driven.toml", &v).unwrap();
    let params = controller_params(&v).unwrap();
    assert_eq!(params.wheels()[0].motor, None);
    assert!(params.wheels()[2].motor.is_some());
    let s = Scenario::from_source("undriven.toml", STEP, Path::new(".")).unwrap();
    let opts = RunOptions::default();

    let m = run(&s, &v, ControllerKind::Mdrive, &opts).unwrap();
    let (rl, rr) = check(&m, "M-drive");
    // The mechanical driveline splits evenly over the two driven wheels.
    for (l, r) in rl.iter().zip(&rr) {
        assert!((l - r).abs() <= 1e-9 * l.abs().max(1.0), "{l} vs {r}");
    }

    let e = run(&s, &v, ControllerKind::Edrive, &opts).unwrap();
    let mut wls = params;
    wls.allocation = Allocation::wls();
    let o = run_with_params(&s, &v, &wls, ControllerKind::Edrive, &opts, &mut |_| {}).unwrap();
    for (r, what) in [(&e, "E-drive rules"), (&o, "E-drive WLS")] {
        let (rl, rr) = check(r, what);
        // The yaw moment comes from the rear pair alone: their torques differ.
        let diff = rl
            .iter()
            .zip(&rr)
            .map(|(l, r)| (l - r).abs())
            .fold(0.0, f64::max);
        assert!(diff > 10.0, "{what}: rear torque difference {diff}");
        let mz = r.timeseries.column("mz_nm").unwrap();
        assert!(
            mz.iter().any(|m| m.abs() > 10.0),
            "{what}: a yaw moment is asked for"
        );
    }
}

#[test]
fn a_vehicle_without_any_motor_is_refused_naming_the_field() {
    let car = BUILTINS
        .iter()
        .find(|b| b.name == "car-2axle")
        .unwrap()
        .source;
    let text = car.replace("motor = \"wheel\"\n", "");
    let v = Vehicle::from_source("nomotor.toml", &text, Path::new(".")).unwrap();
    let e = check_buildable("nomotor.toml", &v).unwrap_err();
    assert_eq!(e.file, "nomotor.toml");
    assert_eq!(e.field, "axles");
    assert!(e.message.contains("motor"), "{}", e.message);
}
