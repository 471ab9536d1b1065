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

/// Bit-identical rows, or a message naming the first row and column that differ.
fn same_rows(a: &[Vec<f64>], b: &[Vec<f64>]) {
    assert_eq!(a.len(), b.len(), "row count");
    let cols = multiaxle_sim::signals::columns(16);
    for (k, (ra, rb)) in a.iter().zip(b).enumerate() {
        assert_eq!(ra.len(), rb.len(), "row {k} length");
        for (c, (x, y)) in ra.iter().zip(rb).enumerate() {
            assert!(
                x.to_bits() == y.to_bits(),
                "row {k} column {}: {x} vs {y}",
                cols.get(c).map_or("?", |s| s.as_str())
            );
        }
    }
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
    assert_eq!(external.timeseries.columns, builtin.timeseries.columns);
    same_rows(&external.timeseries.rows, &builtin.timeseries.rows);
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
        // The command of the period that contains t: set at the period's first tick. The
        // final instant belongs to no period and shows the driver's own command.
        if (t[k] - 0.5).abs() > 0.011 && k + 1 < t.len() {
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

#[test]
fn caller_torques_are_what_the_plant_gets() {
    // Zero wheel torques from the caller: the motors deliver none and the vehicle coasts down
    // faster than under the built-in controller, which holds the pedal.
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = shipped("dlc-80kmh-mu08.toml", 3.0);
    let mut sim = Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let zero = vec![0.0; sim.wheel_count()];
    while sim.status() == &Status::Running {
        sim.step_with(&ExternalInputs {
            steer_rad: None,
            torques_nm: Some(&zero),
        })
        .unwrap();
    }
    let coast = sim.finish();
    let held = run(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let u =
        |r: &multiaxle_sim::run::RunResult| *r.timeseries.column("u_mps").unwrap().last().unwrap();
    assert!(u(&coast) < u(&held) - 0.05, "{} vs {}", u(&coast), u(&held));
    let t = coast.timeseries.column("t_s").unwrap();
    for name in multiaxle_sim::signals::columns(16)
        .iter()
        .filter(|c| c.starts_with("torque_nm_"))
    {
        let col = coast.timeseries.column(name).unwrap();
        for (k, x) in col.iter().enumerate().filter(|(k, _)| t[*k] > 0.5) {
            assert!(x.abs() < 1e-6, "{name} = {x} N·m at {} s", t[k]);
        }
    }
}

/// The 40 km/h step of `STEP_40`, recorded every plant step.
fn step_40_fine() -> Scenario {
    scenario(&STEP_40.replace("output_interval_s = 0.01", "output_interval_s = 0.002"))
}

#[test]
fn a_caller_steering_override_lasts_one_period() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let mut sim = Simulation::new(
        &step_40_fine(),
        &v,
        ControllerKind::Edrive,
        &RunOptions::default(),
    )
    .unwrap();
    sim.advance_to(0.6);
    sim.step_with(&ExternalInputs {
        steer_rad: Some(0.0),
        torques_nm: None,
    })
    .unwrap();
    sim.step();
    let r = sim.finish();
    let (t, cmd) = (
        r.timeseries.column("t_s").unwrap(),
        r.timeseries.column("delta1_rad").unwrap(),
    );
    // The step program holds 6° from 0.5 s on: the override holds for [0.60, 0.61) only.
    let step = 6f64.to_radians();
    for k in 0..t.len() {
        let want = if (0.6 - 1e-9..0.61 - 1e-9).contains(&t[k]) {
            0.0
        } else if t[k] >= 0.5 {
            step
        } else {
            cmd[k]
        };
        assert!(
            (cmd[k] - want).abs() < 1e-12,
            "δ₁ = {} at {} s, want {want}",
            cmd[k],
            t[k]
        );
    }
}

#[test]
fn stepping_to_the_end_is_the_run_and_stopping_early_says_so() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = step_40_fine();
    let whole = run(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    let mut sim = Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    assert_eq!(
        sim.advance_to(sc.duration_s),
        &Status::Ended(Outcome::Completed)
    );
    let stepped = sim.finish();
    assert_eq!(stepped.summary, whole.summary);
    same_rows(&stepped.timeseries.rows, &whole.timeseries.rows);

    let mut sim = Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    sim.advance_to(0.2);
    let early = sim.finish();
    assert_eq!(early.summary.outcome, Outcome::Stopped { time_s: 0.2 });
    let t = early.timeseries.column("t_s").unwrap();
    assert_eq!(*t.last().unwrap(), 0.2, "the instant reached is recorded");
    same_rows(&early.timeseries.rows, &whole.timeseries.rows[..t.len()]);
}

/// `STEP_40` with one fault at 0.8 s on wheel 3L.
fn with_fault(kind: &str, detected: bool) -> Scenario {
    scenario(&format!(
        "{STEP_40}[[faults]]\nwheel = \"3l\"\nat_s = 0.8\n{kind}\ndetected = {detected}\n"
    ))
}

#[test]
fn a_scenario_fault_acts_on_the_plant_from_its_time_and_the_controller_is_told() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let wheel = 4; // 3L
    for detected in [true, false] {
        let sc = with_fault("kind = \"zero_torque\"", detected);
        let mut sim =
            Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
        sim.advance_to(0.79);
        assert!(sim.plant().outputs().wheels[wheel].torque_nm.abs() > 1.0);
        assert_eq!(
            sim.motor_health()[wheel],
            multiaxle_control::MotorHealth::Healthy
        );
        sim.advance_to(0.81);
        let told = sim.motor_health()[wheel];
        assert_eq!(
            told == multiaxle_control::MotorHealth::Failed,
            detected,
            "detected {detected}"
        );
        if detected {
            assert_eq!(
                sim.torques_nm()[wheel],
                0.0,
                "the controller commands nothing there"
            );
        } else {
            assert!(
                sim.torques_nm()[wheel].abs() > 1.0,
                "an untold controller still commands it"
            );
        }
        let r = {
            sim.advance_to(10.0);
            sim.finish()
        };
        let (t, tq) = (
            r.timeseries.column("t_s").unwrap(),
            r.timeseries.column("torque_nm_3l").unwrap(),
        );
        for k in 0..t.len() {
            if t[k] > 0.8 + 1e-9 {
                assert_eq!(tq[k], 0.0, "torque at {} s", t[k]);
            } else if t[k] > 0.1 {
                assert!(tq[k].abs() > 1.0, "torque at {} s", t[k]);
            }
        }
    }
}

#[test]
fn a_stuck_motor_holds_its_torque_and_a_fault_off_the_vehicle_is_refused() {
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let sc = with_fault("kind = \"stuck\"", true);
    let mut sim = Simulation::new(&sc, &v, ControllerKind::Edrive, &RunOptions::default()).unwrap();
    sim.advance_to(0.8);
    sim.step();
    let stuck = sim.plant().outputs().wheels[4].torque_nm;
    assert!(matches!(
        sim.motor_health()[4],
        multiaxle_control::MotorHealth::Stuck { torque_nm } if torque_nm.abs() > 1.0
    ));
    sim.advance_to(1.4);
    assert_eq!(sim.plant().outputs().wheels[4].torque_nm, stuck);

    let car = Vehicle::builtin("car-2axle").unwrap();
    let off = scenario(&format!(
        "{STEP_40}[[faults]]\nwheel = \"5r\"\nat_s = 0.8\nkind = \"zero_torque\"\n"
    ));
    let e =
        Simulation::new(&off, &car, ControllerKind::Edrive, &RunOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("faults[0].wheel") && text.contains("test.toml"),
        "{text}"
    );
}
