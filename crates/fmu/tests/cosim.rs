//! The two FMUs driven through their C functions: coupled, they reproduce the native closed
//! loop bit for bit; the controller FMU is the controller; the vehicle FMU follows a
//! caller's steering as `Simulation::step_with` does.

mod common;

use common::*;
use multiaxle_control::{Controller, Measurements};
use multiaxle_fmu::variables::Causality;
use multiaxle_fmu::FmuKind;
use multiaxle_scenario::Scenario;
use multiaxle_sim::assemble::controller_params;
use multiaxle_sim::run::{run, ControllerKind, RunOptions};
use multiaxle_sim::{ExternalInputs, Simulation, Status};
use multiaxle_vehicle::Vehicle;

const CONTROL: [&str; 6] = [
    "yaw_rate_ref_radps",
    "beta_ref_rad",
    "mz_nm",
    "mz_ff_nm",
    "mz_fb_nm",
    "weight_a",
];

fn step_steer(duration_s: f64) -> Scenario {
    let mut s = Scenario::from_file(&scenarios().join("step-steer-40kmh-mu08.toml")).unwrap();
    s.duration_s = duration_s;
    s
}

/// The master loop of docs/fmu.md at the controller's period `h`; the vehicle's output
/// rows (t first) at every communication point.
fn cosimulate(veh: &Fmu, ctl: &Fmu, stop: f64, h: f64) -> (Vec<String>, Vec<Vec<f64>>) {
    let outputs = veh.names(Causality::Output);
    let inputs = ctl.names(Causality::Input);
    let torques: Vec<String> = veh.names(Causality::Input)[1..].to_vec();
    let (out_vr, in_vr) = (veh.vrs(&outputs), ctl.vrs(&inputs));
    let feed: Vec<usize> = inputs
        .iter()
        .map(|n| outputs.iter().position(|o| o == n).unwrap())
        .collect();
    let (tq_ctl, tq_veh) = (ctl.vrs(&torques), veh.vrs(&torques));
    let steps = (stop / h).round() as usize;
    let mut rows = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * h;
        let (s, y) = veh.get_real(&out_vr);
        assert_eq!(s, OK);
        rows.push(std::iter::once(t).chain(y.iter().copied()).collect());
        if k == steps {
            break;
        }
        let m: Vec<f64> = feed.iter().map(|&i| y[i]).collect();
        assert_eq!(ctl.set_real(&in_vr, &m), OK);
        let (s, tq) = ctl.get_real(&tq_ctl);
        assert_eq!(s, OK);
        assert_eq!(veh.set_real(&tq_veh, &tq), OK);
        assert_eq!(ctl.do_step(t, h), OK, "controller step at {t}");
        assert_eq!(veh.do_step(t, h), OK, "vehicle step at {t}");
    }
    let mut names = vec!["t_s".to_string()];
    names.extend(outputs);
    (names, rows)
}

#[test]
fn the_coupled_fmus_reproduce_the_native_edrive_run_bit_for_bit() {
    let stop = 3.0;
    let veh = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
    let ctl = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    veh.start(Some(stop));
    ctl.start(Some(stop));
    let (names, rows) = cosimulate(&veh, &ctl, stop, 0.01);
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let native = run(
        &step_steer(stop),
        &v,
        ControllerKind::Edrive,
        &RunOptions::default(),
    )
    .unwrap();
    let ts = &native.timeseries;
    assert_eq!(ts.rows.len(), rows.len());
    let mut compared = 0;
    for (j, col) in ts.columns.iter().enumerate() {
        let c = names.iter().position(|n| n == col).unwrap();
        // The built-in controller's channels show its last sample: at t the FMU has not yet
        // run the sample at t, the native row has (docs/fmu.md).
        // The period that reaches the end runs the final sample itself, so the last row has
        // no lag.
        let lag = usize::from(CONTROL.contains(&col.as_str()));
        let last = ts.rows.len() - 1;
        let pairs = (0..last.saturating_sub(lag))
            .map(|k| (k, k + lag))
            .chain([(last, last)]);
        for (k, fmu_row) in pairs {
            let (a, b) = (ts.rows[k][j], rows[fmu_row][c]);
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{col} at row {k}: native {a}, FMU {b}"
            );
            compared += 1;
        }
    }
    assert!(compared > 40_000, "{compared}");
    let r = ts.column("yaw_rate_radps").unwrap();
    assert!(
        r.iter().fold(0.0f64, |m, x| m.max(x.abs())) > 0.2,
        "the step steer turns"
    );
}

#[test]
fn the_controller_fmu_is_the_controller_sampled_at_its_period() {
    let v = Vehicle::builtin("car-2axle").unwrap();
    let params = controller_params(&v).unwrap();
    let mut reference = Controller::new(&params).unwrap();
    let ctl = Fmu::new(FmuKind::Controller, "car-2axle", None);
    ctl.start(None);
    let inputs = ctl.names(Causality::Input);
    let in_vr = ctl.vrs(&inputs);
    let tq_vr: Vec<u32> = (0..4)
        .map(|j| {
            ctl.vr(&format!(
                "torque_command_nm_{}",
                ["1l", "1r", "2l", "2r"][j]
            ))
        })
        .collect();
    let ts = params.sample_time_s;
    let mut t = 0.0;
    for k in 0..60 {
        let x = k as f64;
        let mut m = Measurements::new(4);
        m.speed_mps = 20.0 + 0.1 * x;
        m.sideslip_rad = 0.01 * (0.3 * x).sin();
        m.yaw_rate_rad_s = 0.2 * (0.2 * x).sin();
        m.steer_rad = 0.05 * (0.1 * x).sin();
        m.drive_force_demand_n = 800.0;
        for (j, w) in m.wheels.iter_mut().take(4).enumerate() {
            w.steer_rad = if j < 2 { m.steer_rad } else { 0.0 };
            w.normal_load_n = 3500.0 + 100.0 * j as f64;
            w.lateral_force_n = 500.0 * (0.2 * x).sin();
            w.spin_rad_s = m.speed_mps / 0.3;
            w.road_mu = 0.9;
        }
        let mut values = vec![
            m.speed_mps,
            m.sideslip_rad,
            m.yaw_rate_rad_s,
            m.steer_rad,
            m.drive_force_demand_n,
        ];
        for block in 0..5 {
            for w in m.wheels.iter().take(4) {
                values.push(
                    [
                        w.steer_rad,
                        w.normal_load_n,
                        w.lateral_force_n,
                        w.spin_rad_s,
                        w.road_mu,
                    ][block],
                );
            }
        }
        assert_eq!(ctl.set_real(&in_vr, &values), OK);
        // Every third communication step spans three samples: the later two see the same
        // (held) inputs.
        let samples = if k % 3 == 0 { 3 } else { 1 };
        let want = reference.step(&m);
        let (s, got) = ctl.get_real(&tq_vr);
        assert_eq!(s, OK);
        assert_eq!(got.len(), 4);
        for (j, (g, w)) in got.iter().zip(want.as_slice()).enumerate() {
            assert_eq!(g.to_bits(), w.to_bits(), "sample {k}, wheel {j}");
        }
        assert_eq!(
            ctl.real("mz_nm").to_bits(),
            reference.last_step().m_z_nm.to_bits()
        );
        assert_eq!(ctl.get_int("faults"), (OK, want.faults.0 as i32));
        assert_eq!(ctl.do_step(t, samples as f64 * ts), OK);
        for _ in 1..samples {
            reference.step(&m);
        }
        t += samples as f64 * ts;
    }
    assert!(
        reference.last_step().m_z_nm.abs() > 0.0,
        "the yaw moment is exercised"
    );
}

#[test]
fn reading_outputs_at_a_sample_does_not_advance_the_controller() {
    // A master may set inputs and read outputs several times at one point (an iteration):
    // only the inputs present at fmi2DoStep count, once.
    let a = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    let b = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    a.start(None);
    b.start(None);
    let (yaw, u) = (a.vr("yaw_rate_radps"), a.vr("u_mps"));
    let mz = a.vr("mz_nm");
    for k in 0..20 {
        let t = k as f64 * 0.01;
        for (r, fmu) in [(0.3, &a), (0.1, &b)] {
            assert_eq!(fmu.set_real(&[u, yaw], &[15.0, r]), OK);
            fmu.get_real(&[mz]);
        }
        // `a` is corrected to b's inputs before its step.
        assert_eq!(a.set_real(&[yaw], &[0.1]), OK);
        let (ma, mb) = (a.get_real(&[mz]).1[0], b.get_real(&[mz]).1[0]);
        assert_eq!(ma.to_bits(), mb.to_bits(), "at {t}");
        assert_eq!(a.do_step(t, 0.01), OK);
        assert_eq!(b.do_step(t, 0.01), OK);
    }
    assert!(a.real("mz_nm").abs() > 1.0);
}

#[test]
fn the_vehicle_fmu_steered_by_its_input_matches_step_with() {
    let stop = 2.0;
    let veh = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
    assert_eq!(veh.setup(0.0, Some(stop)), OK);
    assert_eq!(veh.set_bool("steer_from_input", true), OK);
    assert_eq!(veh.set_bool("torques_from_input", false), OK);
    assert_eq!(veh.enter_init(), OK);
    assert_eq!(veh.exit_init(), OK);
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let mut sim = Simulation::new(
        &step_steer(stop),
        &v,
        ControllerKind::Edrive,
        &RunOptions::default(),
    )
    .unwrap();
    let steer = veh.vr("delta1_command_rad");
    let outputs = veh.names(Causality::Output);
    let out_vr = veh.vrs(&outputs);
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let delta = 0.05 * (3.0 * t).sin();
        assert_eq!(veh.set_real(&[steer], &[delta]), OK);
        assert_eq!(veh.do_step(t, 0.01), OK);
        sim.step_with(&ExternalInputs {
            steer_rad: Some(delta),
            torques_nm: None,
        })
        .unwrap();
        let mut row = Vec::new();
        sim.signals().write_row(&mut row);
        let (_, y) = veh.get_real(&out_vr);
        assert_eq!(&row[1..], &y[..row.len() - 1], "at {t}");
    }
    // The 200th period reaches the scenario's end and ends the run.
    assert_eq!(
        sim.status(),
        &Status::Ended(multiaxle_sim::run::Outcome::Completed)
    );
    assert!(veh.real("yaw_rate_radps").abs() > 0.0);
}

#[test]
fn a_saved_state_replays_the_same_step() {
    for kind in [FmuKind::Vehicle, FmuKind::Controller] {
        let f = Fmu::new(kind, "paper-8x8", None);
        f.start(Some(2.0));
        let probe = f.vr(if kind == FmuKind::Vehicle {
            "yaw_rate_radps"
        } else {
            "mz_nm"
        });
        for k in 0..120 {
            if kind == FmuKind::Controller {
                let vr = [f.vr("u_mps"), f.vr("yaw_rate_radps")];
                assert_eq!(f.set_real(&vr, &[12.0, 0.002 * k as f64]), OK);
            }
            assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK);
        }
        let mut state = std::ptr::null_mut();
        // SAFETY: a live component and a state slot holding null.
        assert_eq!(
            unsafe { multiaxle_fmu::ffi::fmi2GetFMUstate(f.c, &mut state) },
            OK
        );
        assert_eq!(f.do_step(1.2, 0.1), OK);
        let first = f.get_real(&[probe]).1[0];
        // SAFETY: the state from fmi2GetFMUstate, not yet freed.
        assert_eq!(
            unsafe { multiaxle_fmu::ffi::fmi2SetFMUstate(f.c, state) },
            OK
        );
        assert_eq!(f.do_step(1.2, 0.1), OK);
        let again = f.get_real(&[probe]).1[0];
        // SAFETY: as above; it is freed and nulled.
        assert_eq!(
            unsafe { multiaxle_fmu::ffi::fmi2FreeFMUstate(f.c, &mut state) },
            OK
        );
        assert!(state.is_null());
        assert_eq!(first.to_bits(), again.to_bits(), "{kind:?}");
        assert!(first != 0.0, "{kind:?}");
    }
}
