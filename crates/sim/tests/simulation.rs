//! The steppable `Simulation`: a caller's own controller or steering in the loop, inputs
//! refused before anything advances, and the loop's clock.

use std::path::Path;

use multiaxle_control::{Controller, DriveController, MDrive};
use multiaxle_scenario::Scenario;
use multiaxle_sim::assemble::controller_params;
use multiaxle_sim::run::{run, ControllerKind, Outcome, RunOptions};
use multiaxle_sim::{ExternalInputs, InputError, Simulation, Status};
use multiaxle_vehicle::Vehicle;

fn scenario(text: &str) -> Scenario {
    Scenario::from_source("test.toml", text, Path::new(".")).unwrap()
}

fn shipped(name: &str, duration_s: f64) -> Scenario {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut s = Scenario::from_file(&dir.join(name)).unwrap();
    s.duration_s = duration_s;
    s
}

const STEP_40: &str = "name = \"t\"\nduration_s = 1.5\ninitial_speed_kmh = 40.0\n\
    output_interval_s = 0.01\n[road]\nmu = 0.8\n[maneuver]\nkind = \"step_steer\"\n\
    angle_deg = 6.0\nstart_time_s = 0.3\nramp_time_s = 0.2\n";

/// A caller that runs its own copy of the built-in controller on the simulation's
/// measurements and hands its torques in through `step_with` must reproduce `step()` bit for
/// bit: the measurements it is shown are the ones the built-in controller uses, and external
/// torques are held and applied exactly as the built-in ones.
fn own_controller_reproduces_step(kind: ControllerKind, sc: &Scenario) {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let params = controller_params(&v).unwrap();
    let mut own = match kind {
        ControllerKind::Edrive => DriveController::EDrive(Controller::new(&params).unwrap()),
        ControllerKind::Mdrive => DriveController::MDrive(MDrive::new(&params).unwrap()),
    };
    let mut sim = Simulation::new(sc, &v, kind, &RunOptions::default()).unwrap();
    let mut periods = 0;
    while sim.status() == &Status::Running {
        let torques = own.step(&sim.measurements());
        sim.step_with(&ExternalInputs {
            steer_rad: None,
            torques_nm: Some(torques.as_slice()),
        })
        .unwrap();
        periods += 1;
    }
    assert!(periods > 100, "{periods} controller periods");
    let external = sim.finish();
    let builtin = run(sc, &v, kind, &RunOptions::default()).unwrap();
    assert_eq!(external.summary, builtin.summary);
    assert_eq!(external.timeseries, builtin.timeseries);
}

#[test]
fn own_edrive_in_the_loop_reproduces_step() {
    own_controller_reproduces_step(ControllerKind::Edrive, &shipped("dlc-80kmh-mu04.toml", 6.0));
}

#[test]
fn own_mdrive_in_the_loop_reproduces_step() {
    own_controller_reproduces_step(ControllerKind::Mdrive, &scenario(STEP_40));
}

#[test]
fn a_non_finite_or_misshaped_input_is_refused_before_anything_moves() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let mut sim = Simulation::new(
        &scenario(STEP_40),
        &v,
        ControllerKind::Edrive,
        &RunOptions::default(),
    )
    .unwrap();
    sim.step();
    let before = (sim.time_s(), sim.timeseries().rows.len());
    let mut torques = vec![100.0; 16];
    torques[5] = f64::NAN;
    let e = sim
        .step_with(&ExternalInputs {
            steer_rad: None,
            torques_nm: Some(&torques),
        })
        .unwrap_err();
    assert!(
        matches!(e, InputError::TorqueNotFinite { wheel: 5, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("torques_nm[5]"), "{e}");
    let e = sim
        .step_with(&ExternalInputs {
            steer_rad: None,
            torques_nm: Some(&[0.0; 4]),
        })
        .unwrap_err();
    assert_eq!(
        e,
        InputError::TorqueCount {
            given: 4,
            wheels: 16
        }
    );
    let e = sim
        .step_with(&ExternalInputs {
            steer_rad: Some(f64::INFINITY),
            torques_nm: None,
        })
        .unwrap_err();
    assert!(matches!(e, InputError::SteerNotFinite(_)), "{e}");
    assert_eq!(before, (sim.time_s(), sim.timeseries().rows.len()));
    // A good input still goes through after the refusals.
    sim.step_with(&ExternalInputs::default()).unwrap();
    assert!(sim.time_s() > before.0);
}

#[test]
fn caller_steering_mirrors_and_overrides_the_driver() {
    // The vehicle and its controller are left/right symmetric: a caller's +δ and −δ give
    // mirrored paths (y, yaw rate), and the recorded command is the caller's.
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = shipped("dlc-80kmh-mu08.toml", 2.0);
    let drive = |delta: f64| {
        let mut sim =
            Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
        while sim.status() == &Status::Running {
            let t = sim.time_s();
            let steer = if t > 0.5 { delta } else { 0.0 };
            sim.step_with(&ExternalInputs {
                steer_rad: Some(steer),
                torques_nm: None,
            })
            .unwrap();
        }
        sim.finish()
    };
    let (left, right) = (drive(0.02), drive(-0.02));
    assert_eq!(left.summary.outcome, Outcome::Completed);
    let col = |r: &multiaxle_sim::run::RunResult, c: &str| r.timeseries.column(c).unwrap();
    let (yl, yr) = (col(&left, "y_m"), col(&right, "y_m"));
    let (rl, rr) = (col(&left, "yaw_rate_radps"), col(&right, "yaw_rate_radps"));
    let last = yl.len() - 1;
    assert!(
        yl[last] > 0.1,
        "a left command turns left: y = {} m",
        yl[last]
    );
    for k in 0..yl.len() {
        assert!(
            (yl[k] + yr[k]).abs() <= 1e-9 * (1.0 + yl[k].abs()),
            "y at row {k}"
        );
        assert!(
            (rl[k] + rr[k]).abs() <= 1e-9 * (1.0 + rl[k].abs()),
            "r at row {k}"
        );
    }
    let cmd = col(&left, "delta1_rad");
    let t = col(&left, "t_s");
    for k in 0..t.len() {
        let want = if t[k] > 0.5 + 1e-9 { 0.02 } else { 0.0 };
        // The command of the period that contains t: set at the period's first tick.
        if (t[k] - 0.5).abs() > 0.011 {
            assert_eq!(cmd[k], want, "command at t = {}", t[k]);
        }
    }
}

#[test]
fn advance_to_stops_at_the_communication_point_and_the_run_ends_on_time() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = scenario(STEP_40);
    let mut sim = Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    assert_eq!(sim.period_s(), 0.01);
    sim.advance_to(0.25);
    assert!((sim.time_s() - 0.25).abs() < 1e-12, "{}", sim.time_s());
    assert_eq!(sim.status(), &Status::Running);
    sim.advance_to(10.0);
    assert_eq!(sim.status(), &Status::Ended(Outcome::Completed));
    assert!((sim.time_s() - sc.duration_s).abs() < 1e-12);
    let e = sim.step_with(&ExternalInputs::default()).unwrap_err();
    assert!(matches!(e, InputError::Ended(Outcome::Completed)));
    let r = sim.finish();
    assert_eq!(r.summary.simulated_s, sc.duration_s);
    assert_eq!(r.timeseries.rows.len(), 151);
}

#[test]
fn an_open_loop_table_step_gets_the_step_metrics_and_no_path_metrics() {
    // The same 3° ramp-and-hold given as a step steer and as an open-loop table: the ISO 7401
    // metrics come from the recorded input either way, so they must agree; neither run has
    // a path, so neither reports a lateral path error.
    let dir = std::env::temp_dir().join(format!("multiaxle-ol-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let angle = 3f64.to_radians();
    std::fs::write(
        dir.join("step.csv"),
        format!("t_s,delta1_rad\n0,0\n1.0,0\n1.2,{angle}\n6.0,{angle}\n"),
    )
    .unwrap();
    let head = "duration_s = 6.0\ninitial_speed_kmh = 40.0\noutput_interval_s = 0.01\n\
                [road]\nmu = 0.8\n[speed]\nmode = \"pedal_hold\"\nhold_at_t_s = 1.0\n";
    let table = Scenario::from_source(
        "table.toml",
        &format!(
            "name = \"table\"\n{head}[maneuver]\nkind = \"open_loop_steer\"\nfile = \"step.csv\"\n"
        ),
        &dir,
    )
    .unwrap();
    let step = Scenario::from_source(
        "step.toml",
        &format!(
            "name = \"step\"\n{head}[maneuver]\nkind = \"step_steer\"\nangle_deg = 3.0\n\
             start_time_s = 1.0\nramp_time_s = 0.2\n"
        ),
        &dir,
    )
    .unwrap();
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let a = run(&table, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let b = run(&step, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let (sa, sb) = (
        a.summary.step_response.clone().expect("table step metrics"),
        b.summary.step_response.clone().expect("step steer metrics"),
    );
    assert!(sa.steady_yaw_gain_per_s > 0.0);
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-12);
    assert!(
        rel(sa.steady_yaw_gain_per_s, sb.steady_yaw_gain_per_s) < 0.01,
        "{sa:?} {sb:?}"
    );
    assert!(
        (sa.response_time_s - sb.response_time_s).abs() < 0.02,
        "{sa:?} {sb:?}"
    );
    for s in [&a.summary, &b.summary] {
        assert_eq!(s.max_lateral_error_m, None);
        assert_eq!(s.rms_lateral_error_m, None);
    }
    let json = serde_json::to_string(&a.summary).unwrap();
    assert!(!json.contains("lateral_error"), "{json}");
}
